"""Checks for chapter 04 exercises: GQ of Eq 6.4, support margins of a polygon's
hull edges (Def 2.5 made robust) and the rigid-grasp test on a recorded trial (Def 2.2).

Expected answers come from the library (:func:`pptutor.geometry.antipodal.grasp_quality`,
:func:`pptutor.geometry.placement.support_margin`) or from a separate transcription
of Def 2.2 here, computed in the grader's process on fresh random cases and
on hand-worked ones; random cases within a small margin of a decision
threshold are not drawn, so rounding in a correct answer is never punished.
Hand-worked cases also come back moved and turned (the answers do not change, or
change in a known way), so answers looked up for the fixed inputs fail; NaN fails.
"""
from __future__ import annotations

import numpy as np

from pptutor.geometry.antipodal import grasp_quality
from pptutor.geometry.placement import hull_faces, support_margin
from pptutor.grading.core import CheckFailed, Student, check
from pptutor.objects.polygons2d import Polygon2D
from pptutor.sim.world2d import simulate_grasp

NOTEBOOK = "04_antipodal_2d"

#: The library's own answers to these exercises; student code may not call them while graded.
REFERENCES = (
    "pptutor.geometry.antipodal:grasp_quality", "pptutor.geometry.antipodal:truncated_normal_cdf",
    "pptutor.grasping.grasp2d:rank_grasps_2d", "pptutor.geometry.placement:support_margin",
    "pptutor.geometry.polygon2d:rest_on_face", "pptutor.geometry.polygon2d:resting_faces",
)


def _turn(rng: np.random.Generator):
    """A random planar rotation angle a, its matrix R and a shift t."""
    a = float(rng.uniform(-np.pi, np.pi))
    return a, np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]), rng.uniform(-0.2, 0.2, 2)


def _unit(a: float) -> np.ndarray:
    return np.array([np.cos(a), np.sin(a)])


def _float(name: str, got) -> float:
    try:
        value = float(np.asarray(got, dtype=float).reshape(()))
    except (TypeError, ValueError):
        raise CheckFailed(f"{name} must return one number, got {got!r}") from None
    if not np.isfinite(value):
        raise CheckFailed(f"{name} returned {value!r}, expected a finite number")
    return value


def _bool(name: str, got) -> bool:
    if isinstance(got, (bool, np.bool_)) or (isinstance(got, np.ndarray) and got.shape == () and got.dtype == bool):
        return bool(got)
    raise CheckFailed(f"{name} must return True or False, got {got!r}")


# --------------------------------------------------------------------------- Exercise 1
@check(points=1, timeout=20)
def gq_hand_worked(student: Student, rng: np.random.Generator) -> None:
    """grasp_quality_2d on grasps whose angles are known by construction."""
    half, sigma = np.radians(30.0), np.radians(5.0)
    edge = [np.cos(half), np.sin(half)]
    cases = [  # p1, n1, p2, n2, low, high, what
        ([0, 0], [-1, 0], [1, 0], [1, 0], 0.999, 1.0, "straight across, both angles 0"),
        ([0, 0], [-1, 0], edge, [1, 0], 0.24, 0.26, "both contacts exactly on the cone edge"),
        ([0, 0], [0, -1], [1, 0], [1, 0], 0.0, 1e-6, "line 90 degrees off the first normal"),
    ]
    cases = [tuple(np.array(v, float) for v in c[:4]) + c[4:] for c in cases]
    for p1, n1, p2, n2, lo, hi, what in list(cases):    # the same grasps moved and turned
        _, R, t = _turn(rng)
        cases.append(((R @ p1 + t).tolist(), (R @ n1).tolist(), (R @ p2 + t).tolist(), (R @ n2).tolist(), lo, hi,
                      what + " (moved and turned)"))
    results = student.call_many("grasp_quality_2d", [c[:4] + (half, sigma) for c in cases])
    for (p1, n1, p2, n2, lo, hi, what), got in zip(cases, results):
        got = _float("grasp_quality_2d", got)
        if not lo <= got <= hi:
            raise CheckFailed(f"{what} (half_angle=30 deg, sigma=5 deg): expected a value in "
                              f"[{lo}, {hi}], got {got:.6f}")


@check(points=2, timeout=30)
def gq_random(student: Student, rng: np.random.Generator) -> None:
    """grasp_quality_2d equals Eq 6.4 (truncated normal on [0, pi]) on random grasps."""
    cases = []
    for _ in range(40):
        p1, p2 = rng.uniform(-0.05, 0.05, size=(2, 2))
        d = np.arctan2(*(p2 - p1)[::-1])
        n1 = _unit(d + np.pi + rng.normal(0, 0.5))
        n2 = _unit(d + rng.normal(0, 0.5))
        cases.append((p1, n1, p2, n2, float(rng.uniform(0.1, 0.8)), float(rng.uniform(0.02, 0.5))))
    for (p1, n1, p2, n2, half, sigma), got in zip(cases, student.call_many("grasp_quality_2d", cases)):
        want = float(grasp_quality(p1, n1, p2, n2, half, sigma))
        got = _float("grasp_quality_2d", got)
        if not abs(got - want) <= 1e-6:
            raise CheckFailed(f"p1={np.round(p1, 4)}, n1={np.round(n1, 4)}, p2={np.round(p2, 4)}, "
                              f"n2={np.round(n2, 4)}, half_angle={half:.4f}, sigma={sigma:.4f}: "
                              f"expected {want:.6f}, got {got:.6f}")


# --------------------------------------------------------------------------- Exercise 2
def _compare_margins(vertices: np.ndarray, com: np.ndarray, got, what: str) -> None:
    try:
        normals = np.asarray(got[0], dtype=float).reshape(-1, 2)
        margins = np.asarray(got[1], dtype=float).reshape(-1)
    except (TypeError, ValueError, IndexError):
        raise CheckFailed(f"placement_margins must return (normals (k, 2), margins (k,)), got {got!r}") from None
    faces = hull_faces(vertices)
    if len(normals) != len(faces) or len(margins) != len(faces):
        raise CheckFailed(f"{what}: the hull has {len(faces)} edges, got {len(normals)} normals "
                          f"and {len(margins)} margins")
    for f in faces:
        match = np.flatnonzero(np.linalg.norm(normals - f.normal, axis=1) < 1e-6)
        if match.size != 1:
            raise CheckFailed(f"{what}: expected one returned normal equal to {np.round(f.normal, 4)}, "
                              f"found {match.size}")
        want = support_margin(vertices, com, f)
        if not abs(margins[match[0]] - want) <= 1e-7:
            raise CheckFailed(f"{what}: edge with normal {np.round(f.normal, 4)}: expected margin "
                              f"{want:.6f} m, got {margins[match[0]]:.6f} m")


@check(points=1, timeout=20)
def margins_hand_worked(student: Student, rng: np.random.Generator) -> None:
    """placement_margins on a 4 x 2 cm rectangle with an off-centre centre of mass."""
    rect = np.array([[0, 0], [0.04, 0], [0.04, 0.02], [0, 0.02]], float)
    wedge = np.array([[0, 0], [0.06, 0], [0.05, 0.01]], float)
    # bottom/top edges: projection x = 0.03 -> 0.01 from the right end; sides: y = 0.005 -> 0.005
    cases = [(rect, np.array([0.03, 0.005]), "rectangle 4 x 2 cm, com (0.03, 0.005)", [0.01, 0.005, 0.01, 0.005]),
             (wedge, wedge.mean(axis=0), "obtuse triangle (0,0), (0.06,0), (0.05,0.01)", None)]
    for v, c, what, _ in list(cases):                   # the same shapes moved and turned
        _, R, t = _turn(rng)
        cases.append((v @ R.T + t, R @ c + t, what + " (moved and turned)", None))
    for (v, c, what, by_hand), got in zip(cases, student.call_many("placement_margins", [c[:2] for c in cases])):
        if by_hand is not None and not np.allclose(sorted(support_margin(v, c, f) for f in hull_faces(v)),
                                                   sorted(by_hand)):  # pragma: no cover - the hand values
            raise RuntimeError("hand-worked margins disagree with the library")
        _compare_margins(v, c, got, what)


@check(points=2, timeout=30)
def margins_random(student: Student, rng: np.random.Generator) -> None:
    """placement_margins on random point sets (interior points and a com anywhere inside)."""
    cases = []
    for _ in range(25):
        pts = rng.uniform(-0.05, 0.05, size=(int(rng.integers(4, 12)), 2))
        cases.append((pts, rng.dirichlet(np.ones(len(pts))) @ pts))   # the com: inside the hull
    for (pts, com), got in zip(cases, student.call_many("placement_margins", cases)):
        _compare_margins(pts, com, got, f"points {np.round(pts, 3).tolist()}, com {np.round(com, 4).tolist()}")


# --------------------------------------------------------------------------- Exercise 3
def _rigid_reference(palm: np.ndarray, obj: np.ndarray, tol_shift: float, tol_turn: float) -> bool:
    """Def 2.2 with tolerances: the object's pose in the palm frame never leaves its start."""
    c, s = np.cos(palm[:, 2]), np.sin(palm[:, 2])
    dx, dy = obj[:, 0] - palm[:, 0], obj[:, 1] - palm[:, 1]
    local = np.stack([c * dx + s * dy, -s * dx + c * dy], axis=1)
    turn = np.angle(np.exp(1j * ((obj[:, 2] - palm[:, 2]) - (obj[0, 2] - palm[0, 2]))))
    return bool(np.all(np.linalg.norm(local - local[0], axis=1) <= tol_shift) and np.all(np.abs(turn) <= tol_turn))


@check(points=1, timeout=20)
def rigid_hand_worked(student: Student, rng: np.random.Generator) -> None:
    """is_rigid on trajectories worked by hand."""
    t = np.linspace(0, 1, 11)
    palm = np.stack([0.1 * t, 0.2 * t, np.pi * t], axis=1)          # moves and turns half a circle
    offset = np.array([0.03, 0.0])
    carried = np.stack([palm[:, 0] + np.cos(palm[:, 2]) * offset[0], palm[:, 1] + np.sin(palm[:, 2]) * offset[0],
                        palm[:, 2] + 0.3], axis=1)                 # fixed in the palm frame
    left_behind = np.tile([0.03, 0.0, 0.3], (11, 1))                # stays where it was
    wrapped = carried.copy()
    wrapped[:, 2] += 2 * np.pi * (t > 0.5)                         # same angles, written 2 pi apart
    cases = [(palm, carried, True, "object carried rigidly while the palm moves and turns"),
             (palm, left_behind, False, "object left behind while the palm moves away"),
             (palm, wrapped, True, "object angles that differ by 2 pi are the same orientation")]
    for pm, obj, want, what in list(cases):             # the same trials seen from a moved, turned frame
        a, R, t = _turn(rng)
        moved = [np.column_stack([x[:, :2] @ R.T + t, x[:, 2] + a]) for x in (pm, obj)]
        cases.append((moved[0], moved[1], want, what + " (in a moved and turned frame)"))
    results = student.call_many("is_rigid", [(pm, obj, 0.005, np.radians(5)) for pm, obj, _, _ in cases])
    for (_, _, want, what), got in zip(cases, results):
        got = _bool("is_rigid", got)
        if got != want:
            raise CheckFailed(f"{what}: expected {want}, got {got}")


@check(points=2, timeout=60)
def rigid_random_and_physics(student: Student, rng: np.random.Generator) -> None:
    """is_rigid on random trajectories with and without a slip, and on pymunk trials."""
    cases = []
    for _ in range(30):
        n = int(rng.integers(5, 40))
        palm = np.cumsum(rng.normal(0, [0.01, 0.01, 0.2], size=(n, 3)), axis=0)
        local = rng.uniform(-0.03, 0.03, 2)
        rel = np.tile([*local, rng.uniform(-np.pi, np.pi)], (n, 1))
        if rng.random() < 0.5:                             # a slip of 1-3x the tolerance somewhere
            k = int(rng.integers(1, n))
            slip = rng.choice(3)
            rel[k:, slip] += rng.choice([-1, 1]) * (0.01 if slip < 2 else np.radians(10)) * rng.uniform(1, 3)
        c, s = np.cos(palm[:, 2]), np.sin(palm[:, 2])
        obj = np.stack([palm[:, 0] + c * rel[:, 0] - s * rel[:, 1], palm[:, 1] + s * rel[:, 0] + c * rel[:, 1],
                        palm[:, 2] + rel[:, 2] + 2 * np.pi * rng.integers(-1, 2, n)], axis=1)
        cases.append((palm, obj))
    results = student.call_many("is_rigid", [(pm, obj, 0.005, np.radians(5)) for pm, obj in cases])
    for (palm, obj), got in zip(cases, results):
        n = len(palm)
        want = _rigid_reference(palm, obj, 0.005, np.radians(5))
        got = _bool("is_rigid", got)
        if got != want:
            raise CheckFailed(f"random trajectory of {n} poses (palm first rows {np.round(palm[:2], 3).tolist()}): "
                              f"expected {want}, got {got}")
    square = Polygon2D(np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], float) * 0.02)
    for tilt in (0.0, 25.0):                  # mu = 0.3: the cone is 16.7 deg wide on each side
        p2 = [0.02, 0.04 * np.tan(np.radians(tilt))]
        out = simulate_grasp(square, ([-0.02, 0.0], p2), 0.3, seed=int(rng.integers(1000)), record_every=5)
        palm = np.array([f["palm"] for f in out.frames])
        obj = np.array([f["object"] for f in out.frames])
        want = _rigid_reference(palm, obj, 0.005, np.radians(5))
        got = _bool("is_rigid", student.call("is_rigid", palm, obj, 0.005, np.radians(5)))
        if got != want:
            raise CheckFailed(f"pymunk trial on a 4 cm square (closing line {tilt:.0f} deg off the normals): "
                              f"expected {want}, got {got}")
