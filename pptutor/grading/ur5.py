"""Checks for chapter 06 exercises: DH forward kinematics, the shoulder step of the UR5's
closed-form IK, a straight-line collision check and one RRT extend step.

Expected answers come from :mod:`pptutor.sim.ur5_kinematics` (the DH product,
the theta1 step) and from an exact segment-box intersection
(:meth:`pptutor.planning.motion.BoxWorld.segment_hits`), computed here on
fresh random cases. Collision cases are drawn away from the decision
boundary: a blocked segment runs through a box for much longer than the
sampling resolution, a free one misses every box by a clear margin, so any
correct sampling strategy gets the same answer.

Student code gets the obstacles as a stand-in collision test
(:func:`~pptutor.grading.standins.box_obstacles`: ``is_free(q)`` and nothing else), the
hand-worked base rotation also comes with a random angle, and NaN fails.
"""
from __future__ import annotations

import numpy as np

from pptutor.grading.core import CheckFailed, Student, check
from pptutor.grading.standins import box_obstacles
from pptutor.planning.motion import BoxWorld, steer
from pptutor.sim import ur5_kinematics as kin

NOTEBOOK = "06_ur5_pick_and_place"

#: The library's own answers to these exercises; student code may not call them while graded.
REFERENCES = (
    "pptutor.sim.ur5_kinematics:fk", "pptutor.sim.ur5_kinematics:fk_frames", "pptutor.sim.ur5_kinematics:_fk_fast",
    "pptutor.sim.ur5_kinematics:dh_transform", "pptutor.sim.ur5_kinematics:_dh",
    "pptutor.sim.ur5_kinematics:ik_theta1", "pptutor.sim.ur5_kinematics:ik", "pptutor.sim.ur5_kinematics:ik_closest",
    "pptutor.sim.ur5_ik_batch:fk_batch", "pptutor.sim.ur5_ik_batch:dh_batch", "pptutor.sim.ur5_ik_batch:ik_base",
    "pptutor.sim.ur5_ik_batch:_ik_base", "pptutor.sim.ur5_ik_batch:ik_batch",
    "pptutor.sim.ur5:UR5.fk", "pptutor.sim.ur5:UR5.ik", "pptutor.sim.ur5:UR5.ik_closest",
    "pptutor.planning.motion:segment_is_free", "pptutor.planning.motion:path_is_free",
    "pptutor.planning.motion:interpolate", "pptutor.planning.motion:BoxWorld.segment_hits",
    "pptutor.planning.motion:steer", "pptutor.planning.motion:rrt_extend", "pptutor.planning.motion:rrt_connect",
)


def _pose(name: str, got) -> np.ndarray:
    arr = np.asarray(got, dtype=float) if got is not None else None
    if arr is None or arr.shape != (4, 4):
        raise CheckFailed(f"{name} must return a 4x4 array, got {got!r}")
    return arr


def _free(world: BoxWorld):
    """The collision test a student's code gets: ``is_free(q)`` only, no exact segment test."""
    return box_obstacles(world.lower, world.upper)


def _bool(name: str, got) -> bool:
    if isinstance(got, (bool, np.bool_)):
        return bool(got)
    raise CheckFailed(f"{name} must return True or False, got {got!r}")


# --------------------------------------------------------------------------- Exercise 1
@check(points=1, timeout=20)
def dh_forward_hand_worked(student: Student, rng: np.random.Generator) -> None:
    """dh_forward at q = 0 and with only the base turned."""
    T = _pose("dh_forward", student.call("dh_forward", np.zeros(6)))
    want = [-0.425 - 0.39225, -(0.10915 + 0.0823), 0.089159 - 0.09465]
    if not np.allclose(T[:3, 3], want, atol=1e-6):
        raise CheckFailed(f"at q = 0 the flange should be at {np.round(want, 5)} m, got {np.round(T[:3, 3], 5)}")
    T0 = kin.fk(np.zeros(6))
    for theta in (np.pi / 2, float(rng.uniform(-np.pi, np.pi))):
        c, s = np.cos(theta), np.sin(theta)
        Rz = np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
        T = _pose("dh_forward", student.call("dh_forward", np.array([theta, 0, 0, 0, 0, 0])))
        if not np.allclose(T, Rz @ T0, atol=1e-6):
            raise CheckFailed(f"turning only the base by {theta:.4f} rad should rotate the q = 0 pose about z by "
                              f"that angle; got position {np.round(T[:3, 3], 4)}, expected "
                              f"{np.round((Rz @ T0)[:3, 3], 4)}")


@check(points=2, timeout=20)
def dh_forward_random(student: Student, rng: np.random.Generator) -> None:
    """dh_forward equals the DH product on random joint vectors."""
    qs = [rng.uniform(-np.pi, np.pi, 6) for _ in range(20)]
    for q, got in zip(qs, student.call_many("dh_forward", [(q,) for q in qs])):
        T = _pose("dh_forward", got)
        if not np.allclose(T, kin.fk(q), atol=1e-6):
            raise CheckFailed(f"q = {np.round(q, 3)}: expected position {np.round(kin.fk(q)[:3, 3], 4)}, "
                              f"got {np.round(T[:3, 3], 4)} (and/or a different rotation)")


# --------------------------------------------------------------------------- Exercise 2
def _angles(got) -> np.ndarray:
    arr = np.asarray(got, dtype=float).ravel() if got is not None else np.zeros(0)
    if arr.shape != (2,):
        raise CheckFailed(f"shoulder_angles must return two angles, got {got!r}")
    return arr


def _same_angle_sets(a, b) -> bool:
    d = np.abs(kin.wrap_angle(a[:, None] - b[None, :]))
    return bool((d[0, 0] < 1e-6 and d[1, 1] < 1e-6) or (d[0, 1] < 1e-6 and d[1, 0] < 1e-6))


@check(points=1, timeout=20)
def shoulder_angles_contain_the_true_theta1(student: Student, rng: np.random.Generator) -> None:
    """one of the two shoulder angles is the theta1 the pose came from."""
    for _ in range(10):
        q = rng.uniform(-np.pi, np.pi, 6)
        got = _angles(student.call("shoulder_angles", kin.fk(q)))
        if not np.min(np.abs(kin.wrap_angle(got - q[0]))) <= 1e-6:
            raise CheckFailed(f"pose from q = {np.round(q, 3)}: theta1 = {q[0]:.4f} should be among "
                              f"the answers, got {np.round(got, 4)}")


@check(points=2, timeout=20)
def shoulder_angles_random(student: Student, rng: np.random.Generator) -> None:
    """both shoulder angles match the closed form (any order, modulo 2 pi)."""
    for _ in range(20):
        T = kin.fk(rng.uniform(-np.pi, np.pi, 6))
        want = kin.ik_theta1(T)
        got = _angles(student.call("shoulder_angles", T))
        if not _same_angle_sets(got, want):
            raise CheckFailed(f"expected {np.round(np.sort(want), 4)} (rad, modulo 2 pi), got {np.round(got, 4)}")


# --------------------------------------------------------------------------- Exercise 3
def _world(rng: np.random.Generator, n: int, m: int = 3) -> BoxWorld:
    c = rng.uniform(-1, 1, (m, n))
    h = rng.uniform(0.1, 0.3, (m, n))
    return BoxWorld(c - h, c + h)


def _clear_case(rng: np.random.Generator, world: BoxWorld, n: int, resolution: float, want_free: bool):
    """A segment that is clearly free (misses boxes grown by 2 resolutions) or clearly blocked.

    Blocked segments are built through a box centre; their chord inside the box is longer than
    the largest Euclidean gap between samples (resolution * sqrt(n)), so a sample must land inside.
    """
    grown = BoxWorld(world.lower - 2 * resolution, world.upper + 2 * resolution)
    for _ in range(5000):
        if want_free:
            q0, q1 = rng.uniform(-1.5, 1.5, (2, n))
        else:
            k = int(rng.integers(len(world.lower)))
            c = 0.5 * (world.lower[k] + world.upper[k])
            d = rng.normal(size=n)
            d /= np.linalg.norm(d)
            L = rng.uniform(0.5, 1.5)
            q0, q1 = c - L * d, c + L * d
        if not (grown(q0) and grown(q1)):
            continue
        if want_free and np.all(grown.segment_hits(q0, q1) == 0):
            return q0, q1
        inside = world.segment_hits(q0, q1) * np.linalg.norm(q1 - q0)
        if not want_free and np.max(inside) > 2 * resolution * np.sqrt(n):
            return q0, q1
    raise RuntimeError("could not draw a clear case")  # pragma: no cover


@check(points=2, timeout=30)
def segment_check_random(student: Student, rng: np.random.Generator) -> None:
    """segment_is_free on random box worlds in 2 and 6 dimensions, free and blocked segments."""
    for n in (2, 6):
        for k in range(8):
            world = _world(rng, n)
            want = bool(k % 2)
            q0, q1 = _clear_case(rng, world, n, 0.02, want)
            got = _bool("segment_is_free", student.call("segment_is_free", _free(world), q0, q1, 0.02))
            if got != want:
                hit = "misses every box" if want else "runs through a box"
                raise CheckFailed(f"{n}-D box world, q0 = {np.round(q0, 3)}, q1 = {np.round(q1, 3)}: the segment "
                                  f"{hit}, so expected {want}, got {got}")


@check(points=1, timeout=20)
def segment_check_thin_wall(student: Student, rng: np.random.Generator) -> None:
    """a wall only 5 resolutions thick between two free ends is found; with a gap in it, the segment is free."""
    x = rng.uniform(-0.2, 0.2)
    q0, q1 = [-1.0, float(rng.uniform(-0.3, 0.3))], [1.0, float(rng.uniform(-0.3, 0.3))]
    y = q0[1] + (q1[1] - q0[1]) * (x + 0.05 + 1.0) / 2.0          # where the segment crosses the wall
    wall = BoxWorld([[x, -5.0]], [[x + 0.1, 5.0]])
    gap = BoxWorld([[x, -5.0], [x, y + 0.2]], [[x + 0.1, y - 0.2], [x + 0.1, 5.0]])   # 0.4 wide around it
    got = student.call_many("segment_is_free", [(_free(wall), q0, q1, 0.02), (_free(gap), q0, q1, 0.02)])
    if _bool("segment_is_free", got[0]):
        raise CheckFailed(f"a wall at x in [{x:.3f}, {x + 0.1:.3f}] crosses the segment {np.round(q0, 3).tolist()} -> "
                          f"{np.round(q1, 3).tolist()}: expected False, got True (are the samples spaced by at most "
                          "`resolution`?)")
    if not _bool("segment_is_free", got[1]):
        raise CheckFailed(f"the segment {np.round(q0, 3).tolist()} -> {np.round(q1, 3).tolist()} passes through a "
                          f"0.4-wide gap in the wall at x in [{x:.3f}, {x + 0.1:.3f}]: expected True, got False")


# --------------------------------------------------------------------------- Exercise 4
@check(points=2, timeout=30)
def rrt_extend_random(student: Student, rng: np.random.Generator) -> None:
    """rrt_extend_step: nearest node, a step toward the target, None when that edge is blocked."""
    for case in range(16):
        n = 2 if case % 4 < 2 else 6
        blocked = bool(case % 2)
        for _ in range(1000):
            nodes = rng.uniform(-1.5, 1.5, (6, n))
            target = rng.uniform(-1.5, 1.5, n)
            step = float(rng.uniform(0.3, 0.8))
            d = np.sort(np.linalg.norm(nodes - target, axis=1))
            if d[1] - d[0] < 1e-3:
                continue  # nearest node ambiguous
            i = int(np.argmin(np.linalg.norm(nodes - target, axis=1)))
            q_new = steer(nodes[i], target, step)
            if blocked:  # a box around the middle of the new edge, clear of the nodes
                mid, h = 0.5 * (nodes[i] + q_new), rng.uniform(0.06, 0.1)
                world = BoxWorld([mid - h], [mid + h])
            else:
                world = _world(rng, n)
            grown = BoxWorld(world.lower - 0.04, world.upper + 0.04)
            if not all(grown(q) for q in nodes):
                continue
            inside = world.segment_hits(nodes[i], q_new) * np.linalg.norm(q_new - nodes[i])
            if blocked and np.max(inside) > 0.04 * np.sqrt(n):
                break
            if not blocked and np.all(grown.segment_hits(nodes[i], q_new) == 0):
                break
        else:  # pragma: no cover - the draws above succeed almost surely
            raise RuntimeError("could not draw a clear case")
        got = student.call("rrt_extend_step", nodes, target, step, _free(world))
        if blocked:
            if got is not None:
                raise CheckFailed(f"the step from node {i} toward {np.round(target, 3)} runs into a box: "
                                  f"expected None, got {got!r}")
            continue
        if got is None or len(got) != 2:
            raise CheckFailed(f"expected (parent index, new node) = ({i}, {np.round(q_new, 3)}), got {got!r}")
        j, q = int(got[0]), np.asarray(got[1], float)
        if j != i or q.shape != q_new.shape or not np.allclose(q, q_new, atol=1e-6):
            raise CheckFailed(f"nodes {np.round(nodes, 3).tolist()}, target {np.round(target, 3)}, step {step:.3f}: "
                              f"expected ({i}, {np.round(q_new, 4)}), got ({j}, {np.round(q, 4)})")
