"""A* over the regrasp graph (Sec. 6.3.1) against exhaustive search, with a consistent heuristic."""
import numpy as np
import pytest

from pptutor.planning.regrasp_graph import GOAL, START, TEMPORARY
from pptutor.planning.search import (exhaustive_search, heuristic_tables, is_valid_plan, plan_cost,
                                     regrasp_search)


def random_graph(rng):
    M = int(rng.integers(1, 5))
    kinds = np.array([START] + [TEMPORARY] * int(rng.integers(0, 3)) + [GOAL] * int(rng.integers(1, 3)))
    F = rng.random((M, len(kinds))) < rng.uniform(0.2, 0.9)
    if rng.random() < 0.3:                                     # step cost: many ties
        gc, pc = np.ones(M), np.ones(len(kinds))
    else:
        gc, pc = rng.random(M) * rng.choice([0.0, 1.0, 3.0]), rng.random(len(kinds)) * rng.choice([0.0, 1.0])
    pc[0] = 0.0
    return F, kinds, gc, pc


def test_fig_6_3_example():
    # grasps G1..G3 (rows), places P1 start, P2 temporary, P3 goal (columns)
    F = np.array([[1, 0, 0],      # G1 reachable only at the start
                  [1, 1, 0],      # G2 at start and at P2
                  [0, 1, 1]], bool)  # G3 at P2 and at the goal
    kinds = np.array([START, TEMPORARY, GOAL])
    res = regrasp_search(F, kinds, np.ones(3), np.array([0.0, 1.0, 1.0]))
    assert res.found and res.steps == [(1, 1), (2, 2)]   # G2 to P2, regrasp with G3, place at P3
    assert res.cost == 4.0


def test_a_star_is_optimal_on_random_graphs():
    rng = np.random.default_rng(0)
    checked = 0
    for _ in range(300):
        F, kinds, gc, pc = random_graph(rng)
        a = regrasp_search(F, kinds, gc, pc)
        e = exhaustive_search(F, kinds, gc, pc, max_steps=6)
        if a.found:
            assert is_valid_plan(a.steps, F, kinds)
            assert a.cost == pytest.approx(plan_cost(a.steps, gc, pc), abs=1e-12)  # cost agrees with edges
            assert a.cost <= e.cost + 1e-12
            if len(a.steps) <= 6:
                assert a.cost == pytest.approx(e.cost, abs=1e-12)
                checked += 1
        else:
            assert not e.found
    assert checked > 100


def test_uniform_cost_finds_the_same_cost_and_expands_at_least_as_much():
    rng = np.random.default_rng(1)
    a_total = u_total = 0
    for _ in range(300):
        F, kinds, gc, pc = random_graph(rng)
        a = regrasp_search(F, kinds, gc, pc)
        u = regrasp_search(F, kinds, gc, pc, use_heuristic=False)
        assert a.found == u.found
        if a.found:
            assert a.cost == pytest.approx(u.cost, abs=1e-12)
            a_total += a.expanded
            u_total += u.expanded
    assert a_total < u_total


def _edges(F, kinds, gc, pc):
    """Every edge (state, cost, next state) of the search space, states as tuples."""
    M, P = F.shape
    start = int(np.flatnonzero(kinds == START)[0])
    yield from ((("root",), gc[g], ("held", g, start)) for g in range(M) if F[g, start])
    for g in range(M):
        for p in range(P):
            for q in range(P):
                if F[g, q] and kinds[q] != START and q != p:
                    yield ("held", g, p), pc[q], ("rest", g, q)
        for q in np.flatnonzero(kinds == TEMPORARY):
            for r in range(M):
                if r != g and F[r, q]:
                    yield ("rest", g, q), gc[r], ("held", r, q)


def test_heuristic_is_consistent_and_zero_at_goals():
    rng = np.random.default_rng(2)
    for _ in range(200):
        F, kinds, gc, pc = random_graph(rng)
        h = heuristic_tables(F, kinds, gc, pc)

        def hv(s):
            return h["root"] if s[0] == "root" else (h["held"][s[1]] if s[0] == "held" else h["rest"][s[2]])

        assert np.all(h["rest"][kinds == GOAL] == 0.0)
        for s, c, t in _edges(F, kinds, gc, pc):
            assert hv(s) <= c + hv(t) + 1e-12


def test_no_goal_reachable_means_no_plan():
    F = np.array([[1, 1, 0], [0, 1, 0]], bool)
    res = regrasp_search(F, np.array([START, TEMPORARY, GOAL]), np.ones(2), np.ones(3))
    assert not res.found and res.cost == np.inf and res.steps == []


def test_zero_costs_search_breadth_first():
    # with every cost 0 the plan found is a shortest one (first in, first out among ties)
    F = np.array([[1, 1, 0, 1], [1, 1, 1, 0], [0, 1, 1, 0]], bool)
    kinds = np.array([START, TEMPORARY, TEMPORARY, GOAL])
    res = regrasp_search(F, kinds, np.zeros(3), np.zeros(4))
    assert res.steps == [(0, 3)]


def test_bad_graphs_are_refused():
    with pytest.raises(ValueError, match="feasible"):
        regrasp_search(np.ones((2, 2)), [START, GOAL], np.ones(2), np.ones(2))
    with pytest.raises(ValueError, match="START"):
        regrasp_search(np.ones((2, 2), bool), [GOAL, GOAL], np.ones(2), np.ones(2))
    with pytest.raises(ValueError, match=">= 0"):
        regrasp_search(np.ones((2, 2), bool), [START, GOAL], -np.ones(2), np.ones(2))
