"""Checks for chapter 08 exercises: the Sec. 5.2.5 parameter rule, the height map of sense(T_s, z), the pose
a level's choice leads to, Eq. 5.3's top-n ranking and the per-level Monte Carlo targets.

Expected answers come from the library (:mod:`pptutor.hsa.parameters`,
:mod:`pptutor.hsa.sense`, :mod:`pptutor.hsa.levels`) or from a few lines
written here (the exhaustive ranking of Eq. 5.3, the targets), computed in
the grader's process on fresh random cases drawn from the check's ``rng``,
beside cases worked by hand that also come back moved or scaled.
"""
from __future__ import annotations

import itertools

import numpy as np

from pptutor.geometry.transforms import rotation_about_x, rotation_about_z, translation
from pptutor.grading.core import CheckFailed, Student, check, finite_result, within
from pptutor.hsa.levels import position_level
from pptutor.hsa.parameters import hsa_parameters
from pptutor.hsa.sense import sense

NOTEBOOK = "08_deep_hsa"

#: The library's own answers to these exercises; student code may not call them while graded.
REFERENCES = (
    "pptutor.hsa.parameters:hsa_parameters", "pptutor.hsa.sense:sense", "pptutor.hsa.sense:sense_fast",
    "pptutor.hsa.sense:project", "pptutor.hsa.levels:position_level", "pptutor.hsa.levels:Level.pose",
    "pptutor.hsa.levels:Hierarchy.effector_pose", "pptutor.hsa.sampling:top_n",
    "pptutor.hsa.sampling:eq53_factor", "pptutor.hsa.deep:monte_carlo_targets",
)


def _random_pose(rng: np.random.Generator) -> np.ndarray:
    return (translation(rng.uniform(-0.2, 0.2, 3)) @ rotation_about_z(rng.uniform(-np.pi, np.pi))
            @ rotation_about_x(rng.uniform(-np.pi, np.pi)))


# --------------------------------------------------------------------------- Exercise 1
def _levels_answer(student: Student, args) -> tuple[int, np.ndarray, np.ndarray]:
    got = student.call("hsa_levels", *args)
    if not isinstance(got, (list, tuple)) or len(got) != 3:
        raise CheckFailed(f"hsa_levels{tuple(args)} must return (L, z, d), got {got!r}")
    L = got[0]
    if isinstance(L, bool) or not isinstance(L, (int, float)) or not float(L).is_integer():
        raise CheckFailed(f"hsa_levels{tuple(args)}: L must be a whole number, got {L!r}")
    return int(L), np.asarray(got[1], float), np.asarray(got[2], float)


@check(points=2, timeout=20)
def hsa_levels_pegs_and_random(student: Student, rng: np.random.Generator) -> None:
    """hsa_levels(workspace, precision, n, min_view) follows Sec. 5.2.5 (pegs worked by hand, then random)."""
    scale = float(rng.uniform(0.5, 2.0))
    cases = [([0.36, 0.36, 0.36], [0.005625] * 3, 4, [0.09, 0.09, 0.0]),           # Table 5.3 "ideal"
             ([0.36 * scale] * 3, [0.005625 * scale] * 3, 4, [0.09 * scale, 0.09 * scale, 0.0])]
    for _ in range(8):
        n = int(rng.integers(2, 7))
        w = np.round(rng.uniform(0.1, 1.0, 3), 3)
        p = np.round(w / rng.uniform(1.5, n ** 4, 3), 5)
        cases.append((w.tolist(), p.tolist(), n, np.round(rng.uniform(0.0, 0.2, 3), 3).tolist()))
    for args in cases:
        want = hsa_parameters(*args)
        L, z, d = _levels_answer(student, args)
        if L != want.L:
            raise CheckFailed(f"hsa_levels{tuple(args)}: expected L = {want.L} levels, got {L}")
        for name, got, exp in (("z", z, want.z), ("d", d, want.d)):
            if got.shape != exp.shape or not within(np.abs(got - exp), 1e-9):
                raise CheckFailed(f"hsa_levels{tuple(args)}: expected {name} =\n{np.round(exp, 6)}\n"
                                  f"got\n{np.round(got, 6) if got.size < 100 else got.shape}")


# --------------------------------------------------------------------------- Exercise 2
@check(points=3, timeout=30)
def height_map_hand_worked_and_random(student: Student, rng: np.random.Generator) -> None:
    """height_map(points, T_s, z, n): the "z" view of sense(T_s, z) -- crop, nearest point, 1 - s/depth."""
    down = translation([0.0, 0.0, 0.1]) @ rotation_about_x(np.pi)
    cases = [([[0.012, 0.003, 0.05]], down, [0.1, 0.1, 0.2], 10)]          # value 0.25 at row 6, column 4
    M = _random_pose(rng)
    pts = np.array([[0.012, 0.003, 0.05], [0.012, 0.003, 0.02], [0.3, 0.0, 0.05]])
    cases.append(((pts @ M[:3, :3].T + M[:3, 3]).tolist(), M @ down, [0.1, 0.1, 0.2], 10))   # moved together
    for _ in range(6):
        T = _random_pose(rng)
        z = rng.uniform(0.05, 0.3, 3)
        local = rng.uniform(-0.6, 0.6, (int(rng.integers(5, 300)), 3)) * z
        cases.append(((local @ T[:3, :3].T + T[:3, 3]).tolist(), T, z.tolist(), int(rng.integers(4, 33))))
    results = student.call_many("height_map", [(p, T.tolist(), z, n) for p, T, z, n in cases])
    for (p, T, z, n), got in zip(cases, results):
        want = sense(p, T, z, n)[0].astype(float)
        got = finite_result("height_map", got, (n, n))
        if not within(np.abs(got - want), 1e-5):
            bad = np.argwhere(np.abs(got - want) > 1e-5)[0].tolist()
            raise CheckFailed(f"height_map with {len(p)} points, z={np.round(z, 3).tolist()}, n={n}: pixel {bad} "
                              f"should be {want[tuple(bad)]:.4f}, got {got[tuple(bad)]:.4f}")


# --------------------------------------------------------------------------- Exercise 3
@check(points=2, timeout=20)
def choice_pose_random(student: Student, rng: np.random.Generator) -> None:
    """choice_pose(T_s, d, samples, action): T_s moved to the chosen cell centre, outputs ordered (z, x, y)."""
    T1 = translation([0.02, 0.0, 0.08]) @ rotation_about_x(np.pi)
    cases = [(T1, [0.36, 0.36, 0.16], [4, 4, 4], (2 * 4 + 1) * 4 + 3)]     # worked in the chapter
    for _ in range(12):
        samples = rng.integers(2, 7, 3).tolist()
        a = int(rng.integers(0, int(np.prod(samples))))
        cases.append((_random_pose(rng), np.round(rng.uniform(0.01, 0.4, 3), 4).tolist(), samples, a))
    results = student.call_many("choice_pose", [(T.tolist(), d, s, a) for T, d, s, a in cases])
    for (T, d, s, a), got in zip(cases, results):
        want = position_level(1.0, d, s).pose(T, a)
        got = finite_result("choice_pose", got, (4, 4))
        if not within(np.abs(got - want), 1e-9):
            raise CheckFailed(f"choice_pose(T_s, d={d}, samples={s}, action={a}): expected the position "
                              f"{np.round(want[:3, 3], 5).tolist()}, got {np.round(got[:3, 3], 5).tolist()}")


# --------------------------------------------------------------------------- Exercise 4
def _ranked(q1, q2, n, q_min, q_max) -> list[list]:
    f = lambda q: min(max((q - q_min) / (q_max - q_min), 0.0), 1.0)  # noqa: E731
    paths = [(f(q1[a]) * f(q2[a][b]), a, b) for a, b in itertools.product(range(len(q1)), range(len(q2[0])))]
    paths.sort(key=lambda x: (-x[0], x[1], x[2]))
    return [[a, b, p] for p, a, b in paths[:n]]


@check(points=2, timeout=20)
def top_n_paths_random(student: Student, rng: np.random.Generator) -> None:
    """top_n_paths(q1, q2, n, q_min, q_max): the n best two-level paths by Eq. 5.3's product p_2."""
    cases = [([0.9, 0.2], [[0.5, 0.8], [1.5, -0.3]], 3, 0.0, 1.0)]          # p = 0.72, 0.45, 0.2 ...
    for _ in range(10):
        A1, A2 = int(rng.integers(2, 7)), int(rng.integers(2, 7))
        lo = float(rng.choice([0.0, -1.0]))
        hi = float(rng.choice([1.0, 4.0]))
        q1 = np.round(rng.uniform(lo - 0.3, hi + 0.3, A1), 3).tolist()
        q2 = np.round(rng.uniform(lo - 0.3, hi + 0.3, (A1, A2)), 3).tolist()
        cases.append((q1, q2, int(rng.integers(1, A1 * A2 + 1)), lo, hi))
    for (q1, q2, n, lo, hi), got in zip(cases, student.call_many("top_n_paths", cases)):
        want = _ranked(q1, q2, n, lo, hi)
        if not isinstance(got, (list, tuple)) or len(got) != len(want):
            raise CheckFailed(f"top_n_paths(q1={q1}, q2={q2}, n={n}) must return {n} [a1, a2, p] rows, got {got!r}")
        for w, g in zip(want, got):
            g = finite_result("top_n_paths row", g, (3,))
            if int(g[0]) != w[0] or int(g[1]) != w[1] or not within(abs(g[2] - w[2]), 1e-9):
                raise CheckFailed(f"top_n_paths(q1={q1}, q2={q2}, n={n}, q_min={lo}, q_max={hi}): expected "
                                  f"{[[a, b, round(p, 4)] for a, b, p in want]}, got {got!r}")


# --------------------------------------------------------------------------- Exercise 5
@check(points=1, timeout=20)
def level_targets_random(student: Student, rng: np.random.Generator) -> None:
    """level_targets(rewards, L, gamma): every level of overt stage t gets G_t = sum_i gamma^(i-t) r_i."""
    cases = [([1.0, 0.0, -1.0, 1.0], 3, 0.0), ([1.0, 0.0, -1.0, 1.0], 2, 0.5)]
    for _ in range(8):
        T = int(rng.integers(1, 7))
        cases.append((rng.choice([-1.0, 0.0, 0.5, 1.0], T).tolist(), int(rng.integers(1, 6)),
                      float(rng.choice([0.0, 0.5, 0.9, 1.0]))))
    for (r, L, g), got in zip(cases, student.call_many("level_targets", cases)):
        G = np.array([sum(g ** (i - t) * r[i] for i in range(t, len(r))) for t in range(len(r))])
        want = np.repeat(G[:, None], L, axis=1)
        got = finite_result("level_targets", got, want.shape)
        if not within(np.abs(got - want), 1e-9):
            raise CheckFailed(f"level_targets({r}, L={L}, gamma={g}): expected\n{want}\ngot\n{got}")
