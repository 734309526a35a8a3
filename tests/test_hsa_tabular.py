"""Vectorized tabular HSA learners (Sec. 5.3.1): correctness of the batched updates and learning."""
import numpy as np
import pytest

from pptutor.hsa.abstraction import observation_codes, grid_contents
from pptutor.hsa.plain_sarsa import plain_sarsa
from pptutor.hsa.qstar import ground_q_tables
from pptutor.hsa.tables import ValueTable, optimistic_values
from pptutor.hsa.tabular import PegsTrainResult, evaluate_greedy, train_pegs_on_disks


def test_optimistic_values_are_the_largest_reachable_returns():
    assert optimistic_values(6).tolist() == [3, 3, 2, 2, 1, 1]


def test_grouped_update_moves_each_value_toward_the_mean_of_its_targets():
    table = ValueTable(4, 1, "lookahead")
    table.values[:] = 0.0
    table.update(np.array([3, 3, 5]), np.array([1.0, 3.0, -2.0]), alpha=0.5)
    assert table.values[3] == pytest.approx(1.0)   # 0 + 0.5 * (mean(1, 3) - 0)
    assert table.values[5] == pytest.approx(-1.0)
    assert table.values[[0, 1, 2, 4]].tolist() == [0, 0, 0, 0]


@pytest.mark.parametrize("variant", ["standard", "lookahead", "deictic"])
def test_learners_reach_the_optimum_on_a_small_grid(variant):
    res = train_pegs_on_disks(4, 1, variant, n_episodes=20_000, seed=0)
    assert isinstance(res, PegsTrainResult) and res.returns.shape == (20_000,)
    assert res.returns[:200].mean() < 0.9          # it did have to learn
    assert evaluate_greedy(res, 2000, seed=5) == pytest.approx(1.0)


@pytest.mark.parametrize("learner", ["q_learning", "monte_carlo"])
def test_other_learners_also_learn(learner):
    res = train_pegs_on_disks(4, 1, "lookahead", n_episodes=3000, seed=1, learner=learner)
    assert evaluate_greedy(res, 1000, seed=2) == pytest.approx(1.0)


def test_same_seed_same_returns_and_different_seed_differs():
    a = train_pegs_on_disks(4, 2, n_episodes=1500, seed=3).returns
    b = train_pegs_on_disks(4, 2, n_episodes=1500, seed=3).returns
    c = train_pegs_on_disks(4, 2, n_episodes=1500, seed=4).returns
    assert (a == b).all() and not (a == c).all()


def test_learned_values_stay_optimistic_bounds_of_exact_q_star():
    """Every Sarsa target built from optimistic values is optimistic (module docstring of tabular)."""
    m, n = 4, 1
    res = train_pegs_on_disks(m, n, n_episodes=1500, seed=2, alpha=0.5)
    checked = 0
    for disks in ([0], [21], [63]):
        layouts, Q, reach = ground_q_tables(m, n, disks)
        for t in range(2):
            ks = np.flatnonzero(reach[t])
            scene = grid_contents(layouts[ks], np.broadcast_to(disks, (len(ks), 1)), m)
            codes = observation_codes(scene, np.zeros(len(ks), int), 0)
            for i, k in enumerate(ks):
                row = res.table.lookup(codes[i], 0, t, int(scene.holding[i]))
                if row is not None:
                    assert (row >= Q[t][0][k, 0] - 1e-9).all()
                    checked += 1
    assert checked > 50


def test_target_return_stops_training_at_the_first_good_window():
    res = train_pegs_on_disks(4, 1, "deictic", n_episodes=20_000, seed=0, target_return=0.95, window=500)
    e = res.episodes_to_target
    assert e is not None and len(res.returns) < 20_000
    assert res.returns[e - 500: e].mean() >= 0.95
    assert res.returns[e - 501: e - 1].mean() < 0.95 or e == 500


@pytest.mark.parametrize("kwargs", [dict(learner="td"), dict(alpha=0.0), dict(alpha=2.0), dict(n_episodes=0),
                                    dict(variant="x"), dict(batch=-1), dict(epsilon=1.5)])
def test_bad_arguments_raise(kwargs):
    args = dict(m=4, n=1)
    args.update(kwargs)
    with pytest.raises(ValueError):
        train_pegs_on_disks(**args)


def test_greedy_return_rejects_non_results():
    with pytest.raises(TypeError):
        evaluate_greedy({"returns": []}, 10, 0)


@pytest.mark.parametrize("learner,variant", [("sarsa", "standard"), ("q_learning", "standard"),
                                             ("sarsa", "faulty")])
def test_batch_of_one_equals_the_plain_one_episode_at_a_time_learner(learner, variant):
    m, n, episodes = 4, 2, 150
    plain = plain_sarsa(m, n, episodes, seed=7, alpha=0.5, variant=variant, learner=learner)
    ref_returns, ref_q = plain.returns, plain.q
    res = train_pegs_on_disks(m, n, variant, n_episodes=episodes, seed=7, alpha=0.5, batch=1, learner=learner)
    assert (res.returns == ref_returns).all() and ref_returns.sum() > 0
    checked = 0
    for ((level, t, h, code), a), v in ref_q.items():
        row = res.table.lookup(code, level, t, h)
        assert row is not None and row[a] == pytest.approx(v, abs=1e-12)
        checked += 1
    assert checked == res.n_values   # the dense table holds exactly the values the dict learned


@pytest.mark.parametrize("kwargs,err", [(dict(alpha="0.5"), TypeError), (dict(epsilon=None), TypeError),
                                        (dict(target_return=float("nan")), ValueError)])
def test_non_numbers_raise_naming_the_argument(kwargs, err):
    name = next(iter(kwargs))
    with pytest.raises(err, match=name):
        train_pegs_on_disks(4, 1, **kwargs)


def test_value_table_rejects_a_grid_that_is_not_a_power_of_two():
    with pytest.raises(ValueError, match="m must"):
        ValueTable(6, 1)


def test_plain_sarsa_learns_a_one_peg_grid_and_rejects_bad_arguments():
    res = plain_sarsa(2, 1, 3000, seed=0)      # L = 1: every layout is its own observation, so it takes a while
    assert res.returns[:300].mean() < 0.1 and res.returns[-500:].mean() == 1.0   # one peg, one disk: optimum 1
    with pytest.raises(ValueError, match="variant"):
        plain_sarsa(4, 1, 10, variant="lookahead")
    with pytest.raises(ValueError, match="alpha"):
        plain_sarsa(4, 1, 10, alpha=0.0)
    with pytest.raises(TypeError, match="n_episodes"):
        plain_sarsa(4, 1, 10.0)
