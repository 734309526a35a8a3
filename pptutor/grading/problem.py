"""Checks for chapter 01 exercises: the antipodal test (Def 2.4), stable edges of
a polygon (Def 2.5) and the shortest regrasp sequence (Defs 2.6-2.7, Fig 2.2).

Expected answers come from the library's reference implementations
(:mod:`pptutor.geometry.antipodal`, :mod:`pptutor.geometry.placement`) and an
independent reachability count, computed here in the grader's process on
fresh random cases; cases within a small margin of a decision boundary are
not drawn, so rounding in a correct answer is never punished.

Hand-worked cases come back moved, turned and scaled (and the regrasp tables with
grasps and placements reordered), so an answer looked up for the fixed inputs fails.
"""
from __future__ import annotations

import numpy as np

from pptutor.geometry.antipodal import contact_angles, friction_half_angle, is_antipodal
from pptutor.geometry.placement import stable_placements
from pptutor.grading.core import CheckFailed, Student, check
from pptutor.geometry.polygon2d import hull_face_normals, rest_on_face
from pptutor.planning.regrasp_example import (Block, block_grasps, feasibility_table,
                                              fig22_placements)

NOTEBOOK = "01_the_problem"

#: The library's own answers to these exercises; student code may not call them while graded.
REFERENCES = (
    "pptutor.geometry.antipodal:is_antipodal", "pptutor.geometry.antipodal:contact_angles",
    "pptutor.viz.problem2d:grasp_is_antipodal", "pptutor.grasping.grasp2d:label_grasps_2d",
    "pptutor.geometry.placement:stable_placements", "pptutor.geometry.placement:face_is_stable",
    "pptutor.geometry.placement:support_margin", "pptutor.geometry.polygon2d:rest_on_face",
    "pptutor.geometry.polygon2d:resting_faces",
    "pptutor.planning.regrasp_example:shortest_regrasp_sequence",
    "pptutor.planning.regrasp_example:most_probable_regrasp_sequence",
    "pptutor.planning.search:regrasp_search", "pptutor.planning.search:exhaustive_search",
)

_SQUARE = [[0.0, 0.0], [0.1, 0.0], [0.1, 0.1], [0.0, 0.1]]
_LEAN = [[0.0, 0.0], [0.1, 0.0], [0.25, 0.1], [0.15, 0.1]]


def _as_bool(name: str, got) -> bool:
    if isinstance(got, bool):
        return got
    if isinstance(got, np.ndarray) and got.shape == () and got.dtype == bool:
        return bool(got)
    raise CheckFailed(f"{name} must return True or False, got {got!r}")


def _motion(rng: np.random.Generator):
    """A random rotation R (2x2), shift t and scale k: a point p goes to k R p + t, a normal n to R n."""
    a = rng.uniform(0, 2 * np.pi)
    R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    return R, rng.uniform(-0.5, 0.5, 2), float(rng.uniform(0.5, 3.0))


def _unit(rng: np.random.Generator) -> np.ndarray:
    a = rng.uniform(0, 2 * np.pi)
    return np.array([np.cos(a), np.sin(a)])


# --------------------------------------------------------------------------- Exercise 1
@check(points=1, timeout=20)
def antipodal_hand_worked(student: Student, rng: np.random.Generator) -> None:
    """is_antipodal_2d on hand-worked square grasps."""
    up, down, right = [0.0, 1.0], [0.0, -1.0], [1.0, 0.0]
    cases = [  # (p1, n1, p2, n2, mu, expected, what)
        ([0.05, 0.0], down, [0.05, 0.1], up, 0.0, True, "opposite faces, straight across, mu=0"),
        ([0.05, 0.0], down, [0.1, 0.05], right, 0.8, False, "adjacent sides of a square, mu=0.8"),
        ([0.05, 0.0], down, [0.1, 0.05], right, 1.5, True,
         "adjacent sides, 45 deg off both normals, mu=1.5 (cone half-angle 56 deg)"),
        ([0.05, 0.0], down, [0.07, 0.1], up, 0.25, True, "line 11.3 deg off the normals, mu=0.25"),
        ([0.05, 0.0], down, [0.07, 0.1], up, 0.15, False, "line 11.3 deg off the normals, mu=0.15"),
        ([0.05, 0.1], up, [0.05, 0.0], down, 0.5, True, "the same grasp with fingers swapped"),
        ([0.05, 0.0], up, [0.05, 0.1], down, 0.5, False, "normals pointing inward (wrong side)"),
    ]
    for p1, n1, p2, n2, mu, want, what in list(cases):  # the same grasps moved, turned and scaled
        if mu == 0:
            continue                                    # on the cone's edge: exact only as written
        R, t, k = _motion(rng)
        moved = [(k * R @ np.array(v) + t) if i in (0, 2) else R @ np.array(v)
                 for i, v in enumerate((p1, n1, p2, n2))]
        cases.append(tuple(np.round(v, 9).tolist() for v in moved) + (mu, want, what + " (moved, turned, scaled)"))
    results = student.call_many("is_antipodal_2d", [c[:5] for c in cases])
    for (p1, n1, p2, n2, mu, want, what), got in zip(cases, results):
        got = _as_bool("is_antipodal_2d", got)
        if got != want:
            raise CheckFailed(f"{what}: p1={p1}, n1={n1}, p2={p2}, n2={n2}, mu={mu}: "
                              f"expected {want}, got {got}")


@check(points=2, timeout=30)
def antipodal_random(student: Student, rng: np.random.Generator) -> None:
    """is_antipodal_2d agrees with the friction-cone test on random contacts."""
    n_true = n_done = 0
    while n_done < 60:
        p1, p2 = rng.uniform(-0.1, 0.1, size=(2, 2))
        d = (p2 - p1) / np.linalg.norm(p2 - p1)
        # half of the cases near the antipodal configuration, so both answers occur
        if rng.random() < 0.5:
            n1, n2 = _unit(rng), _unit(rng)
        else:
            jitter = rng.normal(scale=0.4, size=2)
            n1 = -np.array([np.cos(jitter[0]) * d[0] - np.sin(jitter[0]) * d[1],
                            np.sin(jitter[0]) * d[0] + np.cos(jitter[0]) * d[1]])
            n2 = np.array([np.cos(jitter[1]) * d[0] - np.sin(jitter[1]) * d[1],
                           np.sin(jitter[1]) * d[0] + np.cos(jitter[1]) * d[1]])
        mu = float(rng.uniform(0.05, 1.5))
        half = friction_half_angle(mu)
        t1, t2 = contact_angles(p1, n1, p2, n2)
        if min(abs(float(t1) - half), abs(float(t2) - half)) < 1e-3:
            continue                                    # too close to the cone's edge to grade
        want = bool(is_antipodal(p1, n1, p2, n2, half))
        got = _as_bool("is_antipodal_2d", student.call(
            "is_antipodal_2d", p1.tolist(), n1.tolist(), p2.tolist(), n2.tolist(), mu))
        if got != want:
            raise CheckFailed(
                f"p1={np.round(p1, 4).tolist()}, n1={np.round(n1, 4).tolist()}, "
                f"p2={np.round(p2, 4).tolist()}, n2={np.round(n2, 4).tolist()}, mu={mu:.3f}: "
                f"the contact line makes {np.degrees(t1):.1f} and {np.degrees(t2):.1f} deg with "
                f"the inward normals, cone half-angle {np.degrees(half):.1f} deg: expected {want}, "
                f"got {got}")
        n_true += want
        n_done += 1
    if not 0 < n_true < n_done:                         # pragma: no cover - sampler sanity
        raise RuntimeError("random cases were all of one kind")


# --------------------------------------------------------------------------- Exercise 2
def _normal_set(name: str, got, dim: int = 2) -> np.ndarray:
    try:
        arr = np.asarray(got, dtype=float)
        arr = np.zeros((0, dim)) if arr.size == 0 and arr.ndim >= 1 else arr
        if arr.ndim != 2 or arr.shape[1] != dim:
            raise ValueError
    except (TypeError, ValueError):
        raise CheckFailed(f"{name} must return a (k, 2) array of normals, got {got!r}") from None
    if not np.all(np.isfinite(arr)) or np.any(np.abs(np.linalg.norm(arr, axis=1) - 1) > 1e-6):
        raise CheckFailed(f"{name} must return unit normals, got {np.round(arr, 4).tolist()}")
    return arr


def _same_normals(a: np.ndarray, b: np.ndarray) -> bool:
    if len(a) != len(b):
        return False
    used: set[int] = set()
    for n in a:
        hits = [j for j in range(len(b)) if j not in used and np.linalg.norm(b[j] - n) < 1e-6]
        if not hits:
            return False
        used.add(hits[0])
    return True


def _compare_edges(student: Student, vertices: np.ndarray, com: np.ndarray) -> None:
    want = stable_placements(vertices, com)
    got = _normal_set("stable_edges", student.call("stable_edges", vertices, com))
    if not _same_normals(got, want):
        raise CheckFailed(f"vertices={np.round(vertices, 4).tolist()}, com={np.round(com, 4).tolist()}: "
                          f"expected the stable normals {np.round(want, 3).tolist()} (any order), "
                          f"got {np.round(got, 3).tolist()}")


@check(points=1, timeout=20)
def stable_edges_hand_worked(student: Student, rng: np.random.Generator) -> None:
    """stable_edges on a square and a leaning parallelogram worked by hand."""
    sq = np.array(_SQUARE)
    cases = [
        (sq, np.array([0.05, 0.05]), 4),
        # com near the right side: a square still rests on every side
        (sq, np.array([0.095, 0.05]), 4),
        # the leaning parallelogram's centroid (0.125, 0.05) overhangs its bottom and top edges
        (np.array(_LEAN), np.array([0.125, 0.05]), 2),
        # an obtuse triangle: its centroid (4/3, 1/3) overhangs the short bottom edge only
        (np.array([[0.0, 0.0], [1.0, 0.0], [3.0, 1.0]]), np.array([4 / 3, 1 / 3]), 2),
        # a point inside the square is not a vertex of the hull: same answer with it added
        (np.vstack([sq, [[0.05, 0.02]]]), np.array([0.05, 0.05]), 4),
    ]
    for vertices, com, n_stable in list(cases):          # the same shapes moved, turned and scaled
        R, t, k = _motion(rng)
        cases.append((vertices @ (k * R).T + t, k * R @ com + t, n_stable))
    for vertices, com, n_stable in cases:
        if len(stable_placements(vertices, com)) != n_stable:  # pragma: no cover - the hand count
            raise RuntimeError("hand-worked stable edge count disagrees with the library")
        _compare_edges(student, vertices, com)


@check(points=2, timeout=30)
def stable_edges_random(student: Student, rng: np.random.Generator) -> None:
    """stable_edges agrees with the convex-hull test on random point sets."""
    done = 0
    while done < 25:
        n = int(rng.integers(3, 12))
        pts = rng.uniform(-1, 1, size=(n, 2)) * rng.uniform(0.02, 0.2) + rng.uniform(-1, 1, 2)
        com = rng.dirichlet(np.ones(n)) @ pts
        size = float(np.ptp(pts, axis=0).max())
        margins = []
        for nrm in hull_face_normals(pts):
            pose = rest_on_face(pts, com, nrm)
            lo, hi = pose.support
            margins.append(min(abs(pose.com[0] - lo), abs(hi - pose.com[0])))
        if min(margins) < 1e-3 * size:
            continue                                    # com too close to an edge's end
        _compare_edges(student, pts, com)
        done += 1


# --------------------------------------------------------------------------- Exercise 3
def _min_steps(table: np.ndarray, start: int, goal: int) -> int | None:
    """Fewest pick-places, by growing the reachable set one step at a time."""
    t = table.astype(int)
    adj = (t.T @ t) > 0
    reach = np.zeros(table.shape[1], dtype=bool)
    reach[start] = True
    for k in range(table.shape[1]):
        if reach[goal]:
            return k
        reach = reach | adj[reach].any(axis=0)
    return None


def _check_plan(table: np.ndarray, start: int, goal: int, got) -> None:
    want = _min_steps(table, start, goal)
    where = f"table={table.astype(int).tolist()}, start={start}, goal={goal}"
    if want is None:
        if got is not None:
            raise CheckFailed(f"{where}: the goal cannot be reached, expected None, got {got!r}")
        return
    if not isinstance(got, list):
        raise CheckFailed(f"{where}: expected a list of (grasp, placement) pairs, got {got!r}")
    here = start
    for step in got:
        if (not isinstance(step, list) or len(step) != 2
                or not all(isinstance(i, int) and not isinstance(i, bool) for i in step)):
            raise CheckFailed(f"{where}: each step must be a (grasp, placement) pair of ints, "
                              f"got {step!r}")
        g, q = step
        if not (0 <= g < table.shape[0] and 0 <= q < table.shape[1]):
            raise CheckFailed(f"{where}: step {step} has an index out of range")
        if not (table[g, here] and table[g, q]):
            raise CheckFailed(f"{where}: step {step} uses grasp {g}, which is not feasible at "
                              f"both placement {here} and placement {q}")
        here = q
    if here != goal:
        raise CheckFailed(f"{where}: the sequence {got} ends at placement {here}, not the goal")
    if len(got) != want:
        raise CheckFailed(f"{where}: the sequence {got} is valid but has {len(got)} pick-places; "
                          f"{want} suffice")


@check(points=1, timeout=20)
def regrasp_block_example(student: Student, rng: np.random.Generator) -> None:
    """shortest_regrasp solves the Fig 2.2 block table (one regrasp) and trivial cases."""
    block = Block()
    fig22 = feasibility_table(block, block_grasps(), fig22_placements(block))
    # two routes from 0 to 1: 0-2-1 (two steps) and 0-4-3-1 (three); one grasp per link
    routes = np.zeros((5, 5), dtype=bool)
    for g, (a, b) in enumerate([(0, 2), (2, 1), (0, 4), (4, 3), (3, 1)]):
        routes[g, [a, b]] = True
    single = np.array([[True, True, False], [False, True, True]])
    cases = [(fig22, 0, 1), (routes, 0, 1), (single, 0, 1), (single, 0, 2)]
    for table, start, goal in list(cases):               # the same tables, rows and columns reordered
        rows, cols = rng.permutation(table.shape[0]), rng.permutation(table.shape[1])
        where = np.argsort(cols)
        cases.append((table[rows][:, cols], int(where[start]), int(where[goal])))
    got = student.call("shortest_regrasp", fig22, 1, 1)
    if got != []:
        raise CheckFailed(f"start == goal needs no pick-place: expected [], got {got!r}")
    results = student.call_many("shortest_regrasp", cases)
    for (table, start, goal), got in zip(cases, results):
        _check_plan(table, start, goal, got)


@check(points=2, timeout=30)
def regrasp_random_tables(student: Student, rng: np.random.Generator) -> None:
    """shortest_regrasp returns a valid, shortest sequence (or None) on random tables."""
    cases = []
    for _ in range(40):
        n_g, n_p = int(rng.integers(1, 9)), int(rng.integers(2, 13))
        table = rng.random((n_g, n_p)) < rng.uniform(0.15, 0.5)
        start, goal = (int(v) for v in rng.choice(n_p, size=2, replace=False))
        cases.append((table, start, goal))
    for (table, start, goal), got in zip(cases, student.call_many("shortest_regrasp", cases)):
        _check_plan(table, start, goal, got)
