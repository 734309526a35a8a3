"""Checks for chapter 03 exercises: HSA octant observations, the state counts of Eq 5.1/5.2,
the octant choices that lead to a cell, and the Sarsa update across the levels of one overt step.

Expected answers come from the library (:mod:`pptutor.hsa.abstraction`,
:mod:`pptutor.envs.pegs_tabular`) or a few lines written here, computed in the
grader's process on fresh random cases. The hand-worked scene also comes back mirrored
(a different input with a known answer), so a looked-up answer fails.
"""
from __future__ import annotations

import numpy as np

from pptutor.envs.pegs_tabular import cell_index, ground_state_count, hsa_state_bound, sample_initial_states, \
    step_batch
from pptutor.grading.core import CheckFailed, Student, check
from pptutor.grading.core import numeric_result as _as_array
from pptutor.hsa.abstraction import actions_to_cell, octant_summaries, refine_focus, grid_contents

NOTEBOOK = "03_pegs_on_disks_hsa"

#: The library's own answers to these exercises; student code may not call them while graded.
REFERENCES = (
    "pptutor.hsa.abstraction:octant_summaries", "pptutor.hsa.abstraction:observation_codes",
    "pptutor.hsa.abstraction:observe", "pptutor.hsa.abstraction:cell_codes",
    "pptutor.envs.pegs_hsa:SenseMoveEffectEnv.summaries",
    "pptutor.hsa.abstraction:actions_to_cell", "pptutor.hsa.abstraction:morton_code",
    "pptutor.hsa.abstraction:morton_of_cell",
    "pptutor.envs.pegs_tabular:ground_state_count", "pptutor.envs.pegs_tabular:hsa_state_bound",
)


def _shown(got: np.ndarray) -> np.ndarray:
    """A student's (8, 3) result as ints for a message (non-finite entries shown as -1)."""
    return np.where(np.isfinite(got), got, -1).astype(int).T


def _random_state(rng: np.random.Generator, m: int, n: int):
    """A ground state after a few aimed moves, so held and placed pegs occur."""
    pegs, disks = sample_initial_states(rng, 1, m, n)
    for _ in range(int(rng.integers(0, 2 * n))):
        objs = np.concatenate([pegs, disks], axis=1)[0] % m ** 3
        pegs, _ = step_batch(pegs, disks, np.array([rng.choice(objs)]), m)
    return pegs[0], disks[0]


# --------------------------------------------------------------------------- Exercise 1
@check(points=1, timeout=20)
def octant_observation_hand_worked(student: Student, rng: np.random.Generator) -> None:
    """octant_observation on a 4-grid with one peg in a corner and one disk in the opposite corner."""
    flip = rng.integers(0, 2, 3).astype(bool)
    if not flip.any():
        flip[int(rng.integers(3))] = True
    cases = []
    for mirrored in (np.zeros(3, bool), flip):         # as worked by hand, then mirrored along some axes
        peg_xyz, disk_xyz = np.where(mirrored, 3, 0), np.where(mirrored, 0, 3)
        peg, disk = int(cell_index(peg_xyz, 4)), int(cell_index(disk_xyz, 4))
        tag = f" (mirrored along {''.join(a for a, f in zip('xyz', mirrored) if f)})" if mirrored.any() else ""
        cases += [([peg], [disk], [0, 0, 0], 0, "level 0, whole grid" + tag),
                  ([peg], [disk], np.where(mirrored, 0, 2).tolist(), 1, "level 1, focus on the disk's octant" + tag)]
    pegs, disks = _random_state(rng, 4, 2)              # and two pegs and two disks anywhere
    cases.append((pegs.tolist(), disks.tolist(), [0, 0, 0], 0, "level 0, whole grid, two pegs and two disks"))
    results = student.call_many("octant_observation", [c[:4] + (4,) for c in cases])
    for (pegs, disks, focus, level, what), got in zip(cases, results):
        want = octant_summaries(grid_contents(np.array([pegs]), np.array([disks]), 4),
                                np.array([focus]), level)[0].astype(float)
        got = _as_array("octant_observation", got, (8, 3))
        if not np.array_equal(got, want):
            raise CheckFailed(f"{what}: pegs={pegs}, disks={disks}, focus={focus}: expected columns "
                              f"G_p, G_d, G_e =\n{want.astype(int).T}\ngot\n{_shown(got)}")


@check(points=2, timeout=40)
def octant_observation_random(student: Student, rng: np.random.Generator) -> None:
    """octant_observation matches the sensor on random states, foci and levels."""
    cases = []
    for _ in range(25):
        m = int(rng.choice([2, 4, 8]))
        n = int(rng.integers(1, 4))
        pegs, disks = _random_state(rng, m, n)
        level = int(rng.integers(0, int(np.log2(m))))
        focus = np.zeros(3, dtype=np.int64)
        for lv in range(level):
            focus = refine_focus(focus, lv, int(rng.integers(0, 8)), m)
        cases.append((pegs, disks, focus, level, m))
    results = student.call_many("octant_observation", [(p.tolist(), d.tolist(), f.tolist(), lv, m)
                                                       for p, d, f, lv, m in cases])
    for (pegs, disks, focus, level, m), got in zip(cases, results):
        want = octant_summaries(grid_contents(pegs[None], disks[None], m), focus[None], level)[0].astype(float)
        got = _as_array("octant_observation", got, (8, 3))
        if not np.array_equal(got, want):
            raise CheckFailed(f"m={m}, pegs={pegs.tolist()}, disks={disks.tolist()}, focus={focus.tolist()}, "
                              f"level={level}: expected (G_p, G_d, G_e) rows\n{want.astype(int).T}\n"
                              f"got\n{_shown(got)}")


# --------------------------------------------------------------------------- Exercise 2
@check(points=2, timeout=20)
def state_counts_exact(student: Student, rng: np.random.Generator) -> None:
    """state_counts(m, n) returns Eq 5.1 and Eq 5.2 as exact integers."""
    cases = [(2, 1), (16, 3)] + [(int(2 ** rng.integers(1, 7)), int(rng.integers(1, 5))) for _ in range(6)]
    for (m, n), got in zip(cases, student.call_many("state_counts", cases)):
        want = [ground_state_count(m, n), hsa_state_bound(m, n)]
        if not isinstance(got, (list, tuple)) or len(got) != 2:
            raise CheckFailed(f"state_counts({m}, {n}) must return two numbers, got {got!r}")
        exact = all(isinstance(g, int) and not isinstance(g, bool) for g in got)
        if not exact or list(got) != want:
            raise CheckFailed(f"state_counts({m}, {n}): expected exact ints {want}, got {got!r}")


# --------------------------------------------------------------------------- Exercise 3
@check(points=2, timeout=20)
def actions_for_cell_random(student: Student, rng: np.random.Generator) -> None:
    """actions_for_cell(cell, m) gives the L octant choices whose nested octants end at cell."""
    cases = []
    for _ in range(20):
        m = int(2 ** rng.integers(1, 6))
        cases.append((int(rng.integers(0, m ** 3)), m))
    for (cell, m), got in zip(cases, student.call_many("actions_for_cell", cases)):
        want = actions_to_cell(cell, m)
        if not isinstance(got, (list, tuple)) or [int(a) for a in got] != want:
            raise CheckFailed(f"actions_for_cell({cell}, {m}) (cell at {np.unravel_index(cell, (m,) * 3)}): "
                              f"expected {want}, got {got!r}")


# --------------------------------------------------------------------------- Exercise 4
def _stage_update(q_rows, actions, reward, next_value, alpha):
    q = np.array(q_rows, dtype=float)
    L = len(actions)
    old = [q[lv, actions[lv]] for lv in range(L)]
    for lv in range(L):
        target = old[lv + 1] if lv < L - 1 else reward + next_value
        q[lv, actions[lv]] = old[lv] + alpha * (target - old[lv])
    return q


@check(points=3, timeout=20)
def sarsa_stage_update_random(student: Student, rng: np.random.Generator) -> None:
    """sarsa_stage_update: levels bootstrap from the next level, the last one from reward + next stage."""
    cases = [(np.zeros((2, 8)) + 3.0, [1, 6], 1.0, 0.0, 0.5)]
    for _ in range(12):
        L = int(rng.integers(1, 5))
        cases.append((np.round(rng.uniform(-1, 3, (L, 8)), 2), rng.integers(0, 8, L).tolist(),
                      float(rng.choice([-1.0, 0.0, 1.0])), float(np.round(rng.uniform(0, 3), 2)),
                      float(rng.choice([0.02, 0.1, 0.5, 1.0]))))
    for (q, acts, r, nv, alpha), got in zip(cases, student.call_many("sarsa_stage_update", cases)):
        want = _stage_update(q, acts, r, nv, alpha)
        got = _as_array("sarsa_stage_update", got, q.shape)
        if not np.allclose(got, want, atol=1e-9):
            raise CheckFailed(f"q_rows=\n{q}\nactions={acts}, reward={r}, next_value={nv}, alpha={alpha}: "
                              f"expected\n{np.round(want, 4)}\ngot\n{np.round(got, 4)}")
