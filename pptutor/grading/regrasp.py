"""Checks for chapter 09 exercises: the regrasp graph's feasible cells, an optimal search over
the graph, the A* heuristic for held states, Eq 6.3's plan cost and Def 2.5's centre-of-mass ray.

Expected answers are computed here on fresh random cases: the cells by composing the place and
grasp transforms, plans by :func:`pptutor.planning.search.regrasp_search` (A*, itself tested
against exhaustive search), the heuristic by :func:`pptutor.planning.search.heuristic_tables`,
Eq 6.3 by its formula, the face test by signed distances to the polygon's edges. Hand-worked
cases (Fig. 6.3's graph, a plan worked by hand, a square face) are also relabelled, shifted
or turned at random, every case set includes random ones, and NaN fails. Face and reach cases
keep a clear margin from the decision boundary, so any correct method agrees.
"""
from __future__ import annotations

import numpy as np

from pptutor.grading.core import CheckFailed, Student, check, finite_result, within
from pptutor.planning.regrasp_graph import GOAL, START, TEMPORARY
from pptutor.planning.search import heuristic_tables, is_valid_plan, plan_cost, regrasp_search

NOTEBOOK = "09_regrasp_planning"

#: The library's own answers to these exercises; student code may not call them while graded.
REFERENCES = (
    "pptutor.planning.regrasp_graph:RegraspGraph.add", "pptutor.planning.regrasp_graph:RegraspGraph.check",
    "pptutor.planning.regrasp_graph:RegraspGraph.hand_pose",
    "pptutor.planning.search:regrasp_search", "pptutor.planning.search:exhaustive_search",
    "pptutor.planning.search:heuristic_tables", "pptutor.planning.search:plan_cost",
    "pptutor.planning.regrasp_example:shortest_regrasp_sequence",
    "pptutor.planning.regrasp_example:most_probable_regrasp_sequence",
    "pptutor.planning.regrasp_example:plan_probability",
    "pptutor.planning.costs:RegraspCost.plan_cost", "pptutor.planning.costs:RegraspCost.grasp_costs",
    "pptutor.planning.costs:RegraspCost.place_costs",
    "pptutor.geometry.placement:support_margin", "pptutor.geometry.placement:stable_placements",
    "pptutor.planning.regrasp_samplers:support_faces",
)


def _random_pose(rng: np.random.Generator, scale: float) -> np.ndarray:
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    x, y, z, w = q
    T = np.eye(4)
    T[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                 [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                 [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    T[:3, 3] = rng.uniform(-scale, scale, 3)
    return T


def _bool_matrix(name: str, got, shape) -> np.ndarray:
    arr = np.asarray(got) if got is not None else np.zeros(0)
    if arr.shape != tuple(shape) or arr.dtype != bool:
        raise CheckFailed(f"{name} must return a boolean array of shape {tuple(shape)}, got "
                          f"{getattr(arr, 'dtype', type(got).__name__)} {getattr(arr, 'shape', '')}")
    return arr


# --------------------------------------------------------------------------- Exercise 1
def _reach(poses: np.ndarray, centre, radius: float, z_min: float) -> np.ndarray:
    p = poses[..., :3, 3]
    return (np.linalg.norm(p - centre, axis=-1) <= radius) & (p[..., 2] >= z_min)


def _reach_case(rng: np.random.Generator, n_grasps: int, n_places: int):
    """Grasps, places and a reach ball with every hand position clearly inside or outside (1 cm)."""
    centre, radius, z_min = rng.uniform(-0.2, 0.2, 3), float(rng.uniform(0.4, 0.7)), float(rng.uniform(-0.1, 0.1))
    for _ in range(1000):
        grasps = np.array([_random_pose(rng, 0.15) for _ in range(n_grasps)])
        places = np.array([_random_pose(rng, 0.6) for _ in range(n_places)])
        hands = places[None] @ grasps[:, None]
        p = hands[..., :3, 3]
        d = np.abs(np.linalg.norm(p - centre, axis=-1) - radius)
        if d.min() > 0.01 and np.abs(p[..., 2] - z_min).min() > 0.01:
            want = _reach(hands, centre, radius, z_min)
            if 0 < want.sum() < want.size:
                return grasps, places, centre, radius, z_min, want
    raise RuntimeError("no clear reach case")  # pragma: no cover


@check(points=1, timeout=20)
def feasible_cells_order_of_transforms(student: Student, rng: np.random.Generator) -> None:
    """the hand at place j is places[j] @ grasps[i]: a turned place moves a grasp sideways."""
    h = float(rng.uniform(0.2, 0.4))
    grasps = np.array([np.eye(4)])
    grasps[0, 2, 3] = h                               # the hand h m above the object's origin
    turn = np.eye(4)
    turn[1:3, 1:3] = [[0.0, -1.0], [1.0, 0.0]]        # a quarter turn about x: up becomes -y
    shift = np.eye(4)
    shift[:3, 3] = rng.uniform(-0.05, 0.05, 3)
    places = np.array([shift, shift @ turn])
    centre = shift[:3, 3] + [0.0, 0.0, h]             # a small ball around where the hand is at place 0
    both = student.call_many("feasible_cells", [(grasps, places, centre, 0.05, -1.0),
                                                 (grasps, places[::-1].copy(), centre, 0.05, -1.0)])
    for got, want, which in zip(both, ([[True, False]], [[False, True]]), ("", " (the two places swapped)")):
        got = _bool_matrix("feasible_cells", got, (1, 2))
        if got.tolist() != want:
            raise CheckFailed(f"a hand {h:.3f} m above the object: at the upright place it is inside the reach "
                              f"ball, at the place turned a quarter about x it is {h:.3f} m to the side{which}; "
                              f"expected {want}, got {got.tolist()} (compose places[j] @ grasps[i])")


@check(points=2, timeout=20)
def feasible_cells_random(student: Student, rng: np.random.Generator) -> None:
    """feasible_cells on random grasps, places and reach balls."""
    cases = [_reach_case(rng, int(rng.integers(2, 7)), int(rng.integers(2, 6))) for _ in range(8)]
    got = student.call_many("feasible_cells", [(g, p, c, r, z) for g, p, c, r, z, _ in cases])
    for (g, p, c, r, z, want), out in zip(cases, got):
        arr = _bool_matrix("feasible_cells", out, want.shape)
        if not np.array_equal(arr, want):
            i, j = np.argwhere(arr != want)[0]
            raise CheckFailed(f"{len(g)} grasps x {len(p)} places, ball centre {np.round(c, 3)} radius {r:.3f}, "
                              f"z_min {z:.3f}: cell ({i}, {j}) should be {bool(want[i, j])}, got {bool(arr[i, j])}")


# --------------------------------------------------------------------------- Exercise 2
def _random_graph(rng: np.random.Generator):
    M = int(rng.integers(2, 6))
    n_t, n_g = int(rng.integers(0, 3)), int(rng.integers(1, 3))
    kinds = np.array([START] + [TEMPORARY] * n_t + [GOAL] * n_g)
    F = rng.random((M, len(kinds))) < rng.uniform(0.3, 0.9)
    gc = np.round(rng.uniform(0.1, 2.0, M), 3)
    pc = np.round(rng.uniform(0.1, 2.0, len(kinds)), 3)
    pc[0] = 0.0
    return F, kinds, gc, pc


def _plan_result(got):
    if not (isinstance(got, (list, tuple)) and len(got) == 2):
        raise CheckFailed(f"cheapest_plan must return (steps, cost), got {got!r}")
    steps, cost = got
    try:
        cost = float(cost)
    except (TypeError, ValueError):
        raise CheckFailed(f"cheapest_plan's cost must be a number (inf when there is no plan), got {cost!r}") from None
    if np.isnan(cost):
        raise CheckFailed("cheapest_plan returned a NaN cost")
    try:
        steps = [(int(g), int(q)) for g, q in (steps or [])]
    except (TypeError, ValueError):
        raise CheckFailed(f"cheapest_plan's steps must be a list of (grasp, place) pairs, got {got[0]!r}") from None
    return steps, cost


def _check_plan(got, F, kinds, gc, pc, label: str) -> None:
    want = regrasp_search(F, kinds, gc, pc)
    steps, cost = _plan_result(got)
    if not want.found:
        if steps or not (isinstance(cost, float) and np.isinf(cost)):
            raise CheckFailed(f"{label}: no goal can be reached; expected ([], inf), got ({steps}, {cost})")
        return
    if not is_valid_plan(steps, F, kinds):
        raise CheckFailed(f"{label}: {steps} is not a legal plan (each grasp feasible where it picks and places, "
                          f"regrasps only at temporary places, a new place each step, ending at a goal)")
    edges = plan_cost(steps, gc, pc)
    if not within(abs(cost - edges), 1e-9):
        raise CheckFailed(f"{label}: the cost {cost} disagrees with the plan's edges, which sum to {edges:.6g}")
    if not within(edges - want.cost, 1e-9):
        raise CheckFailed(f"{label}: the plan {steps} costs {edges:.6g}; the cheapest plan costs {want.cost:.6g}")


@check(points=1, timeout=20)
def cheapest_plan_fig_6_3(student: Student, rng: np.random.Generator) -> None:
    """Fig. 6.3's graph (grasps relabelled at random): G2 to P2, regrasp with G3, place at P3."""
    fig = np.array([[1, 0, 0], [1, 1, 0], [0, 1, 1]], bool)
    perm = rng.permutation(3)
    other = perm.copy()                                # a second relabelling: G2 and G3 trade rows
    other[[int(np.flatnonzero(perm == 1)[0]), int(np.flatnonzero(perm == 2)[0])]] = [2, 1]
    gc = np.round(rng.uniform(0.5, 1.5, 3), 3)
    pc = np.array([0.0, *np.round(rng.uniform(0.5, 1.5, 2), 3)])
    kinds = np.array([START, TEMPORARY, GOAL])
    results = student.call_many("cheapest_plan", [(fig[p], kinds, gc, pc) for p in (perm, other)])
    for p, got in zip((perm, other), results):
        F = fig[p]
        _check_plan(got, F, kinds, gc, pc, "Fig. 6.3")
        steps, _ = _plan_result(got)
        g2, g3 = int(np.flatnonzero(p == 1)[0]), int(np.flatnonzero(p == 2)[0])
        if steps != [(g2, 1), (g3, 2)]:
            raise CheckFailed(f"Fig. 6.3 with rows {p.tolist()}: expected [({g2}, 1), ({g3}, 2)], got {steps}")


@check(points=3, timeout=40)
def cheapest_plan_random(student: Student, rng: np.random.Generator) -> None:
    """cheapest_plan is legal, its cost agrees with its edges and is the optimum, on random graphs."""
    graphs = [_random_graph(rng) for _ in range(40)]
    got = student.call_many("cheapest_plan", graphs)
    for k, (g, out) in enumerate(zip(graphs, got)):
        _check_plan(out, *g, f"random graph {k} ({g[0].shape[0]} grasps, kinds {g[1].tolist()})")


# --------------------------------------------------------------------------- Exercise 3
@check(points=2, timeout=20)
def held_heuristic_random(student: Student, rng: np.random.Generator) -> None:
    """held_heuristic = min(O(g), T + G + O) on random graphs (inf where no goal is reachable)."""
    graphs = [_random_graph(rng) for _ in range(20)]
    got = student.call_many("held_heuristic", graphs)
    for (F, kinds, gc, pc), out in zip(graphs, got):
        want = heuristic_tables(F, kinds, gc, pc)["held"]
        arr = np.asarray(out, dtype=float) if out is not None else np.zeros(0)
        if arr.shape != want.shape:
            raise CheckFailed(f"held_heuristic must return one bound per grasp, shape {want.shape}, got {arr.shape}")
        fin = np.isfinite(want)
        same_inf = np.array_equal(np.isinf(arr) & (arr > 0), ~fin)
        if not (same_inf and within(np.abs(arr[fin] - want[fin]), 1e-9)):
            raise CheckFailed(f"feasible {F.astype(int).tolist()}, kinds {kinds.tolist()}, grasp costs {gc.tolist()}, "
                              f"place costs {pc.tolist()}: expected {np.round(want, 4).tolist()}, got "
                              f"{np.round(arr, 4).tolist()}")


# --------------------------------------------------------------------------- Exercise 4
def _eq63(g, p, c, w) -> float:
    return w[0] * (len(g) + len(p)) - w[1] * np.log(g).sum() - w[2] * np.log(p).sum() + w[3] * c


@check(points=1, timeout=20)
def plan_cost_by_hand(student: Student, rng: np.random.Generator) -> None:
    """Eq 6.3 by hand: one pick at g = 1/2, one place at p = 1/4, task cost c, w = (1, 1, 1, w4)."""
    c, w4 = float(rng.uniform(0, 5)), float(rng.uniform(0, 2))
    got = [float(finite_result("plan_cost", g, ())) for g in student.call_many("plan_cost", [
        ([0.5], [0.25], c, [1.0, 1.0, 1.0, w4]), ([0.5, 0.5], [0.25, 1.0], c, [1.0, 1.0, 1.0, w4])])]
    want = [2.0 + np.log(2.0) + np.log(4.0) + w4 * c, 4.0 + 4 * np.log(2.0) + w4 * c]
    what = ["m = 2, -log(1/2) - log(1/4) = 2.079442", "m = 4, -2 log(1/2) - log(1/4) - log(1) = 2.772589"]
    for g, w, text in zip(got, want, what):
        if not within(abs(g - w), 1e-9):
            raise CheckFailed(f"{text}, task cost {c:.4f} x {w4:.4f}: expected {w:.6f}, got {g:.6f}")


@check(points=1, timeout=20)
def plan_cost_random(student: Student, rng: np.random.Generator) -> None:
    """Eq 6.3 on random plans and weights."""
    cases = []
    for _ in range(15):
        n = int(rng.integers(1, 5))
        cases.append((rng.uniform(0.05, 1.0, n).tolist(), rng.uniform(0.05, 1.0, n).tolist(),
                      float(rng.uniform(0, 10)), rng.uniform(0, 2, 4).tolist()))
    for (g, p, c, w), out in zip(cases, student.call_many("plan_cost", cases)):
        got = float(finite_result("plan_cost", out, ()))
        want = _eq63(np.array(g), np.array(p), c, w)
        if not within(abs(got - want), 1e-9 * max(1.0, abs(want))):
            raise CheckFailed(f"grasp probabilities {np.round(g, 3).tolist()}, place probabilities "
                              f"{np.round(p, 3).tolist()}, c = {c:.3f}, w = {np.round(w, 3).tolist()}: expected "
                              f"{want:.6f}, got {got:.6f}")


# --------------------------------------------------------------------------- Exercise 5
def _face_case(rng: np.random.Generator, inside: bool):
    """A convex polygon face in a random pose, outward normal, and a COM clearly in or out (3 mm)."""
    k = int(rng.integers(3, 8))
    ang = np.sort(rng.uniform(0, 2 * np.pi, k))
    while np.max(np.diff(np.r_[ang, ang[0] + 2 * np.pi])) > 0.9 * np.pi:
        ang = np.sort(rng.uniform(0, 2 * np.pi, k))
    r = rng.uniform(0.02, 0.06, k)
    poly = np.c_[r * np.cos(ang), r * np.sin(ang)]
    from scipy.spatial import ConvexHull
    poly = poly[ConvexHull(poly).vertices]              # counter-clockwise, convex
    edges = np.roll(poly, -1, axis=0) - poly
    out_n = np.c_[edges[:, 1], -edges[:, 0]] / np.linalg.norm(edges, axis=1, keepdims=True)
    for _ in range(1000):
        q = rng.uniform(-0.07, 0.07, 2)
        signed = np.max(np.einsum("ij,ij->i", q - poly, out_n))   # > 0 outside, < 0 inside
        if (inside and signed < -0.003) or (not inside and signed > 0.003):
            break
    else:  # pragma: no cover
        raise RuntimeError("no clear face case")
    T = _random_pose(rng, 0.3)
    verts = np.c_[poly, np.zeros(len(poly))] @ T[:3, :3].T + T[:3, 3]
    normal = T[:3, 2]                                  # the object lies on the -normal side
    com = T[:3, :3] @ np.array([q[0], q[1], -rng.uniform(0.01, 0.08)]) + T[:3, 3]
    return verts, normal, com


def _bool(got) -> bool:
    if isinstance(got, (bool, np.bool_)):
        return bool(got)
    raise CheckFailed(f"com_ray_hits_face must return True or False, got {got!r}")


@check(points=1, timeout=20)
def com_ray_square_by_hand(student: Student, rng: np.random.Generator) -> None:
    """a 4 cm square face turned and moved at random: COM over its centre yes, 3 cm to the side no."""
    T = _random_pose(rng, 0.3)
    sq = np.array([[-0.02, -0.02, 0], [0.02, -0.02, 0], [0.02, 0.02, 0], [-0.02, 0.02, 0]])
    verts = sq @ T[:3, :3].T + T[:3, 3]
    below = T[:3, :3] @ np.array([0.0, 0.0, -0.03]) + T[:3, 3]
    side = T[:3, :3] @ np.array([0.03, 0.0, -0.03]) + T[:3, 3]
    got = [_bool(x) for x in student.call_many("com_ray_hits_face", [(verts, T[:3, 2], below), (verts, T[:3, 2], side)])]
    if got != [True, False]:
        raise CheckFailed(f"square face, COM 3 cm straight below its centre, then also 3 cm to the side (1 cm past "
                          f"the edge): expected [True, False], got {got}")


@check(points=2, timeout=20)
def com_ray_random_faces(student: Student, rng: np.random.Generator) -> None:
    """random convex faces in random poses, the COM clearly inside or outside the face's prism."""
    cases = [_face_case(rng, bool(k % 2)) for k in range(16)]
    got = student.call_many("com_ray_hits_face", cases)
    for k, ((v, n, c), out) in enumerate(zip(cases, got)):
        if _bool(out) != bool(k % 2):
            raise CheckFailed(f"face with {len(v)} vertices {np.round(v, 3).tolist()}, normal {np.round(n, 3).tolist()}, "
                              f"COM {np.round(c, 3).tolist()}: the ray along -normal "
                              f"{'hits' if k % 2 else 'misses'} the face, expected {bool(k % 2)}, got {_bool(out)}")
