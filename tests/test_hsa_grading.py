"""The chapter 03 checks pass correct answers and catch typical wrong ones (in-process students)."""
import numpy as np

from pptutor.envs.pegs_tabular import ground_state_count, hsa_state_bound
from pptutor.grading import pegs_hsa
from pptutor.grading.local import grade_namespace
from pptutor.hsa.abstraction import actions_to_cell, octant_summaries, grid_contents


def good_obs(pegs, disks, focus, level, m):
    scene = grid_contents(np.array([pegs]), np.array([disks]), m)
    return octant_summaries(scene, np.array([focus]), level)[0]


def good_update(q_rows, actions, reward, next_value, alpha):
    q = np.array(q_rows, dtype=float)
    old = [q[lv, a] for lv, a in enumerate(actions)]
    targets = old[1:] + [reward + next_value]
    for lv, a in enumerate(actions):
        q[lv, a] = old[lv] + alpha * (targets[lv] - old[lv])
    return q


GOOD = {"octant_observation": good_obs,
        "state_counts": lambda m, n: [ground_state_count(m, n), hsa_state_bound(m, n)],
        "actions_for_cell": actions_to_cell, "sarsa_stage_update": good_update}


def scores(**overrides):
    ns = dict(GOOD)
    ns.update(overrides)
    results = grade_namespace(pegs_hsa, ns, seed=0)
    return {r.name: r.points for r in results}


def test_correct_answers_score_full_marks():
    got = scores()
    assert sum(got.values()) == 10 and pegs_hsa.NOTEBOOK == "03_pegs_on_disks_hsa"


def test_sensor_that_ignores_placement_fails_the_random_observation_check():
    def faulty(pegs, disks, focus, level, m):
        scene = grid_contents(np.array([pegs]), np.array([disks]), m, faulty=True)
        return octant_summaries(scene, np.array([focus]), level)[0]
    assert scores(octant_observation=faulty)["octant_observation_random"] == 0


def test_float_counts_and_wrong_bound_fail():
    assert scores(state_counts=lambda m, n: [float(ground_state_count(m, n)), float(hsa_state_bound(m, n))])[
        "state_counts_exact"] == 0
    assert scores(state_counts=lambda m, n: [ground_state_count(m, n), 2 ** 24 * int(np.log2(m)) * 2 * n])[
        "state_counts_exact"] == 0


def test_reversed_octant_path_fails():
    assert scores(actions_for_cell=lambda c, m: actions_to_cell(c, m)[::-1])["actions_for_cell_random"] == 0


def test_sequential_update_that_reuses_fresh_values_fails():
    def sequential(q_rows, actions, reward, next_value, alpha):   # updates the last level first, then reuses it
        q = np.array(q_rows, dtype=float)
        L = len(actions)
        for lv in reversed(range(L)):
            target = reward + next_value if lv == L - 1 else q[lv + 1, actions[lv + 1]]
            q[lv, actions[lv]] += alpha * (target - q[lv, actions[lv]])
        return q
    assert scores(sarsa_stage_update=sequential)["sarsa_stage_update_random"] == 0
