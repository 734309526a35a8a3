"""The chapter 01 checks pass a correct answer and catch typical wrong ones.

Each student is a plain namespace run through the in-process LocalStudent, so
these tests are fast; the notebook-level grading (separate kernel) is covered
by tests/test_grading_notebooks.py.
"""
from collections import deque

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from pptutor.geometry.antipodal import friction_half_angle, is_antipodal
from pptutor.geometry.placement import stable_placements
from pptutor.grading import problem
from pptutor.grading.local import grade_namespace
from pptutor.planning.regrasp_example import shortest_regrasp_sequence


def good_antipodal(p1, n1, p2, n2, mu):
    return bool(is_antipodal(p1, n1, p2, n2, friction_half_angle(mu)))


def good_stable(vertices, com):
    return stable_placements(vertices, com)


def good_regrasp(table, start, goal):
    return shortest_regrasp_sequence(np.asarray(table, dtype=bool), start, goal)


GOOD = {"is_antipodal_2d": good_antipodal, "stable_edges": good_stable,
        "shortest_regrasp": good_regrasp}


def scores(namespace, seed=0):
    results = grade_namespace(problem, namespace, seed=seed)
    return {r.name: r.points for r in results}, {r.name: r.message for r in results}


def test_correct_answers_score_full_marks_and_total_is_nine():
    got, msgs = scores(dict(GOOD))
    assert sum(got.values()) == 9, msgs
    assert problem.NOTEBOOK == "01_the_problem"


def _with(**overrides):
    ns = dict(GOOD)
    ns.update(overrides)
    return ns


def test_outward_instead_of_inward_normal_fails_both_antipodal_checks():
    def wrong(p1, n1, p2, n2, mu):   # uses +n as the cone axis
        return good_antipodal(p1, -np.asarray(n1), p2, -np.asarray(n2), mu)
    got, _ = scores(_with(is_antipodal_2d=wrong))
    assert got["antipodal_hand_worked"] == 0 and got["antipodal_random"] == 0


def test_mu_used_as_an_angle_fails_the_random_check():
    def wrong(p1, n1, p2, n2, mu):   # forgets arctan
        return bool(is_antipodal(p1, n1, p2, n2, min(mu, np.pi)))
    got, msgs = scores(_with(is_antipodal_2d=wrong))
    assert got["antipodal_random"] == 0 and "mu=" in msgs["antipodal_random"]


def test_checking_only_one_finger_fails():
    def wrong(p1, n1, p2, n2, mu):
        d = np.asarray(p2, float) - np.asarray(p1, float)
        return bool(-d @ np.asarray(n1) >= np.cos(np.arctan(mu)) * np.linalg.norm(d))
    got, _ = scores(_with(is_antipodal_2d=wrong))
    assert got["antipodal_random"] == 0


def test_stable_edges_over_raw_vertex_order_instead_of_the_hull_fails():
    def wrong(vertices, com):         # treats the input order as the polygon's boundary
        v, c = np.asarray(vertices, float), np.asarray(com, float)
        out = []
        for a, b in zip(v, np.roll(v, -1, axis=0)):
            d = b - a
            t = (c - a) @ d / (d @ d)
            if 0 < t < 1:
                out.append(np.array([d[1], -d[0]]) / np.linalg.norm(d))
        return np.array(out).reshape(-1, 2)
    got, _ = scores(_with(stable_edges=wrong))
    assert got["stable_edges_random"] == 0 or got["stable_edges_hand_worked"] == 0


def test_returning_every_hull_edge_fails():
    def wrong(vertices, com):
        v = np.asarray(vertices, float)
        h = v[ConvexHull(v).vertices]
        d = np.roll(h, -1, axis=0) - h
        return np.stack([d[:, 1], -d[:, 0]], 1) / np.linalg.norm(d, axis=1)[:, None]
    got, msgs = scores(_with(stable_edges=wrong))
    assert got["stable_edges_hand_worked"] == 0 and got["stable_edges_random"] == 0
    assert "expected the stable normals" in msgs["stable_edges_hand_worked"]


def test_inward_normals_fail_stable_edges():
    got, _ = scores(_with(stable_edges=lambda v, c: -good_stable(v, c)))
    assert got["stable_edges_hand_worked"] == 0


def test_depth_first_search_is_valid_but_not_shortest():
    def dfs(table, start, goal):
        table = np.asarray(table, dtype=bool)
        if start == goal:
            return []
        stack, seen = [(start, [])], {start}
        while stack:
            p, path = stack.pop()
            for q in range(table.shape[1]):
                common = np.flatnonzero(table[:, p] & table[:, q])
                if q in seen or common.size == 0:
                    continue
                step = path + [(int(common[0]), q)]
                if q == goal:
                    return step
                seen.add(q)
                stack.append((q, step))
        return None
    got, msgs = scores(_with(shortest_regrasp=dfs))
    assert got["regrasp_block_example"] == 0
    assert "suffice" in msgs["regrasp_block_example"]


def test_regrasp_that_changes_grasp_in_the_air_fails():
    def wrong(table, start, goal):    # BFS over placements reachable by *any* grasp at each end
        table = np.asarray(table, dtype=bool)
        if start == goal:
            return []
        parent, queue = {start: None}, deque([start])
        while queue:
            p = queue.popleft()
            for q in range(table.shape[1]):
                if q in parent or not (table[:, p].any() and table[:, q].any()):
                    continue
                parent[q] = (p, int(np.flatnonzero(table[:, q])[0]))
                if q == goal:
                    steps = []
                    while parent[q] is not None:
                        prev, g = parent[q]
                        steps.append((g, q))
                        q = prev
                    return steps[::-1]
                queue.append(q)
        return None
    got, msgs = scores(_with(shortest_regrasp=wrong))
    assert got["regrasp_block_example"] == 0 and "not feasible" in msgs["regrasp_block_example"]


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_missing_functions_score_zero(seed):
    got, msgs = scores({}, seed=seed)
    assert sum(got.values()) == 0
    assert all("no function named" in m for m in msgs.values())
