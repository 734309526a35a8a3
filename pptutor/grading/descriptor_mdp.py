"""Checks for chapter 07 exercises: DQN targets (Eqs A.7-A.8), the state after an action (Sec. 4.1.5),
the exploration schedule of Sec. 4.2.2, and the shape-primitives "up" rule (Sec. 4.2.2).

Expected answers are computed here, in the grader's process, from the library
(:func:`pptutor.rl.dqn.dqn_targets`, :func:`pptutor.envs.descriptor_actions.state_after_pick`
and ``state_after_place``, :func:`pptutor.agents.descriptor_sarsa.epsilon_schedule`,
:func:`pptutor.perception.cylinder_fit.up_axis`) on fresh random cases, and from
hand-worked ones. Hardening: NaN never passes; every check has cases whose answer must
change (gamma, a terminal flag, the next action, a mirrored cloud); hand-worked
cases come back rescaled or reordered; the up rule gets decoy points outside the
cylinder that flip the count when they are (wrongly) included.
"""
from __future__ import annotations

import numpy as np

from pptutor.agents.descriptor_sarsa import epsilon_schedule
from pptutor.envs.descriptor_actions import state_after_pick, state_after_place
from pptutor.grading.core import CheckFailed, Student, check, within
from pptutor.grading.core import numeric_result as _array
from pptutor.perception.cylinder_fit import Cylinder, up_axis
from pptutor.rl.dqn import dqn_targets

NOTEBOOK = "07_learning_pick_and_place"

#: The library's own answers to these exercises; student code may not call them while graded.
REFERENCES = (
    "pptutor.rl.dqn:dqn_targets", "pptutor.rl.dqn:linear_epsilon",
    "pptutor.envs.descriptor_actions:state_after_pick", "pptutor.envs.descriptor_actions:state_after_place",
    "pptutor.envs.descriptor_actions:pick_action", "pptutor.envs.descriptor_actions:place_action",
    "pptutor.agents.descriptor_sarsa:epsilon_schedule", "pptutor.perception.cylinder_fit:up_axis",
)

IMAGE = (12, 4, 4)     # small descriptors keep the calls light; the rule does not depend on the size


# --------------------------------------------------------------------------- Exercise 1
@check(points=2, timeout=30)
def targets_hand_worked(student: Student, rng: np.random.Generator) -> None:
    """dqn_targets: Eq A.7 takes the max, Eq A.8 the action taken, a terminal s' adds nothing."""
    next_q = np.array([[1.0, 3.0, 2.0], [5.0, -1.0, 0.0], [0.5, 0.5, 4.0]])
    r, done = np.array([0.5, 1.0, -1.0]), np.array([False, True, False])
    scale = float(2.0 ** int(rng.integers(-2, 3)))
    cases = [((r, next_q, done, 0.9, None), [0.5 + 0.9 * 3.0, 1.0, -1.0 + 0.9 * 4.0], "Q-learning, gamma 0.9"),
             ((r, next_q, done, 1.0, np.array([2, 0, 1])), [2.5, 1.0, -0.5], "Sarsa with next actions [2, 0, 1]"),
             ((r, next_q, ~done, 1.0, None), [0.5, 6.0, -1.0], "the terminal flags flipped"),
             ((r * scale, next_q * scale, done, 0.5, None), [scale * (0.5 + 1.5), scale, scale * (-1.0 + 2.0)],
              f"everything times {scale}, gamma 0.5")]
    got = student.call_many("dqn_targets", [c[0] for c in cases])
    for (args, want, what), g in zip(cases, got):
        g = _array("dqn_targets", g, (3,))
        if not within(np.abs(g - want), 1e-9):
            raise CheckFailed(f"{what}: rewards={np.round(args[0], 3).tolist()}, expected {want}, "
                              f"got {np.round(g, 4).tolist()}")


@check(points=2, timeout=30)
def targets_random(student: Student, rng: np.random.Generator) -> None:
    """dqn_targets matches Eqs A.7/A.8 on random batches (both rules, mixed terminal flags)."""
    cases = []
    for _ in range(12):
        b, n = int(rng.integers(1, 20)), int(rng.integers(2, 6))
        r = np.round(rng.normal(size=b), 3)
        q = np.round(rng.normal(size=(b, n)), 3)
        done = rng.random(b) < 0.3
        g = float(np.round(rng.uniform(0.5, 1.0), 3))
        a = rng.integers(n, size=b) if rng.random() < 0.5 else None
        cases.append((r, q, done, g, a))
    for (r, q, done, g, a), got in zip(cases, student.call_many("dqn_targets", cases)):
        want = dqn_targets(r, q, done, g, a)
        got = _array("dqn_targets", got, want.shape)
        if not within(np.abs(got - want), 1e-9):
            rule = "Eq A.8 (Sarsa)" if a is not None else "Eq A.7 (max)"
            raise CheckFailed(f"{rule}, gamma={g}, batch of {len(r)}: expected {np.round(want, 3).tolist()[:6]}..., "
                              f"got {np.round(got, 3).tolist()[:6]}...")


# --------------------------------------------------------------------------- Exercise 2
def _state(student_result, n: int):
    if not isinstance(student_result, (list, tuple)) or len(student_result) != 2:
        raise CheckFailed(f"next_state must return a pair (image, place vector), got {type(student_result).__name__}")
    return _array("next_state image", student_result[0], IMAGE), _array("next_state place vector",
                                                                          student_result[1], (n,))


@check(points=2, timeout=30)
def state_encoding(student: Student, rng: np.random.Generator) -> None:
    """next_state: a pick sets the image and clears the place; a place keeps the image and sets its one-hot."""
    n = int(rng.integers(5, 50))
    pick1, pick2 = (np.round(rng.random(IMAGE), 3) for _ in range(2))
    zero_img, zero_pl = np.zeros(IMAGE), np.zeros(n)
    j1, j2 = (int(x) for x in rng.choice(n, size=2, replace=False))
    steps = [((zero_img, zero_pl, "pick", pick1, n), "the first pick"),
             ((pick1, zero_pl, "place", j1, n), f"a place ({j1}) after the pick"),
             ((pick1, np.eye(n)[j1], "pick", pick2, n), "a second pick after that place (the old place is cleared)"),
             ((pick2, zero_pl, "place", j2, n), f"a place ({j2}) after the second pick"),
             ((pick2, np.eye(n)[j1], "place", j2, n), f"place {j2} in a state whose place vector was {j1}")]
    got = student.call_many("next_state", [s[0] for s in steps])
    for ((img, pl, kind, value, m), what), g in zip(steps, got):
        g_img, g_pl = _state(g, m)
        want_img, want_pl = (state_after_pick(value, m) if kind == "pick" else state_after_place(img, value, m))
        if not within(np.abs(g_img - want_img), 1e-6):
            raise CheckFailed(f"{what}: the state's image should be "
                              f"{'the new pick descriptor' if kind == 'pick' else 'the descriptor of the pick that is held'}")
        if not within(np.abs(g_pl - want_pl), 1e-12):
            raise CheckFailed(f"{what}: expected place vector {want_pl.astype(int).tolist()}, "
                              f"got {np.round(g_pl, 3).tolist()}")


# --------------------------------------------------------------------------- Exercise 3
@check(points=2, timeout=30)
def schedule_hand_worked(student: Student, rng: np.random.Generator) -> None:
    """epsilon_for_round on the dissertation's 70 rounds and on 24 rounds, worked by hand."""
    cases = [((0, 70, 1.0, 0.1, 5), 1.0), ((17, 70, 1.0, 0.1, 5), 0.1), ((8, 70, 1.0, 0.1, 5), 1.0 - 0.9 * 8 / 17),
             ((40, 70, 1.0, 0.1, 5), 0.1), ((64, 70, 1.0, 0.1, 5), 0.1), ((65, 70, 1.0, 0.1, 5), 0.0),
             ((3, 24, 1.0, 0.1, 3), 0.55), ((21, 24, 1.0, 0.1, 3), 0.0), ((2, 8, 0.5, 0.2, 0), 0.2),
             ((1, 8, 0.5, 0.2, 0), 0.35)]
    for _ in range(4):                                   # and rounds of random schedules, so no answer is fixed
        n = int(rng.integers(8, 120))
        args = (int(rng.integers(0, n)), n, float(np.round(rng.uniform(0.5, 1.0), 2)),
                float(np.round(rng.uniform(0.0, 0.3), 2)), int(rng.integers(0, n // 5 + 1)))
        cases.append((args, float(epsilon_schedule(*args))))
    got = student.call_many("epsilon_for_round", [c[0] for c in cases])
    for (args, want), g in zip(cases, got):
        g = float(_array("epsilon_for_round", g, ()))
        if not within(abs(g - want), 1e-9):
            i, n, s, e, k = args
            raise CheckFailed(f"round {i} of {n} (start {s}, end {e}, last {k} greedy): expected {want:.4f}, got {g!r}")


@check(points=1, timeout=30)
def schedule_random(student: Student, rng: np.random.Generator) -> None:
    """epsilon_for_round over whole random schedules: linear ramp over a quarter, flat, zero at the end."""
    cases = []
    for _ in range(6):
        n = int(rng.integers(2, 120))
        k = int(rng.integers(0, max(1, n // 5) + 1))
        s, e = float(np.round(rng.uniform(0.5, 1.0), 2)), float(np.round(rng.uniform(0.0, 0.3), 2))
        cases += [(i, n, s, e, k) for i in range(n)]
    got = student.call_many("epsilon_for_round", cases)
    for args, g in zip(cases, got):
        want = epsilon_schedule(*args)
        g = float(_array("epsilon_for_round", g, ()))
        if not within(abs(g - want), 1e-9):
            raise CheckFailed(f"epsilon_for_round{args}: expected {want:.4f}, got {g!r}")


# --------------------------------------------------------------------------- Exercise 4
def _cylinder_cloud(rng, centre, axis, radius, height, n_low, n_high):
    a = axis / np.linalg.norm(axis)
    u = np.cross(a, [1.0, 0, 0] if abs(a[0]) < 0.9 else [0, 1.0, 0])
    u /= np.linalg.norm(u)
    v = np.cross(a, u)
    s = np.r_[rng.uniform(-height / 2, 0, n_low), rng.uniform(0, height / 2, n_high)]
    phi = rng.uniform(0, np.pi, len(s))
    r = radius * rng.uniform(0.9, 1.0, len(s))
    return centre + np.outer(s, a) + np.outer(r * np.cos(phi), u) + np.outer(r * np.sin(phi), v)


def _decoys(rng, centre, axis, radius, height, n, where):
    """Points that an up rule must ignore: beyond a cap (``"cap"``) or far from the axis (``"side"``)."""
    a = axis / np.linalg.norm(axis)
    u = np.cross(a, [1.0, 0, 0] if abs(a[0]) < 0.9 else [0, 1.0, 0])
    u /= np.linalg.norm(u)
    if where == "cap":
        return centre + np.outer(rng.uniform(height / 2 + 0.02, height / 2 + 0.05, n), a)
    return centre + np.outer(rng.uniform(0.01, height / 2, n), a) + np.outer(np.full(n, radius + 0.05), u)


@check(points=3, timeout=30)
def up_rule(student: Student, rng: np.random.Generator) -> None:
    """up_direction points at the half with fewer points, flips with the cloud, and ignores points outside."""
    cases = []
    for k in range(8):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        centre = np.round(rng.uniform(-0.3, 0.3, 3), 3)
        radius, height = float(rng.uniform(0.02, 0.04)), float(rng.uniform(0.08, 0.2))
        n_low, n_high = int(rng.integers(150, 300)), int(rng.integers(40, 100))
        pts = _cylinder_cloud(rng, centre, axis, radius, height, n_low, n_high)
        sign = 1 if k % 2 == 0 else -1                      # half the cases give the fitted axis reversed
        # decoys on the sparse (upper) side: counting them would make it the fuller half
        decoys = _decoys(rng, centre, axis, radius, height, 2 * (n_low - n_high), "cap" if k < 4 else "side")
        for cloud, what in ((pts, "a cloud"), (2 * centre - pts, "the same cloud mirrored through its centre"),
                            (np.vstack([pts, decoys]), "the cloud with points beyond the cylinder")):
            cases.append(((cloud, centre, sign * axis, radius, height), what))
    got = student.call_many("up_direction", [c[0] for c in cases])
    for ((cloud, c, a, r, h), what), g in zip(cases, got):
        g = _array("up_direction", g, (3,))
        want = up_axis(Cylinder(np.asarray(c), np.asarray(a), r, h, np.ones(len(cloud), bool)), cloud)
        if not within(np.abs(g - want), 1e-9):
            raise CheckFailed(f"{what} ({len(cloud)} points, axis given as {np.round(a, 3).tolist()}): expected "
                              f"{np.round(want, 3).tolist()}, got {np.round(g, 3).tolist()}")
