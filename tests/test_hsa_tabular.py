"""Vectorized tabular HSA learners (Sec. 5.3.1): correctness of the batched updates and learning."""
import numpy as np
import pytest

from pptutor.hsa.abstraction import observation_codes, scene_batch
from pptutor.hsa.qstar import ground_q_tables
from pptutor.hsa.tables import ValueTable, optimistic_values
from pptutor.hsa.tabular import PegsTrainResult, greedy_return, train_pegs_on_disks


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
    assert greedy_return(res, 2000, seed=5) == pytest.approx(1.0)


@pytest.mark.parametrize("learner", ["q_learning", "monte_carlo"])
def test_other_learners_also_learn(learner):
    res = train_pegs_on_disks(4, 1, "lookahead", n_episodes=3000, seed=1, learner=learner)
    assert greedy_return(res, 1000, seed=2) == pytest.approx(1.0)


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
            scene = scene_batch(layouts[ks], np.broadcast_to(disks, (len(ks), 1)), m)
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
        greedy_return({"returns": []}, 10, 0)


def _reference_sarsa(m, n, n_episodes, seed, alpha, learner="sarsa"):
    """One episode at a time, a dict keyed by the observation tuple of :func:`observe`, plain Python updates.

    It draws from the generator in the trainer's order (layout, then one uniform draw per action at each
    decision for tie-breaking), so with ``batch=1`` both must play the very same episodes.
    """
    from pptutor.envs.pegs_tabular import sample_initial_states, step_batch
    from pptutor.hsa.abstraction import cell_of_actions, observe, refine_focus

    rng = np.random.default_rng(seed)
    L, T = int(np.log2(m)), 2 * n
    init = [float(np.ceil((T - t) / 2)) for t in range(T)]
    Q, returns = {}, []
    for _ in range(n_episodes):
        pegs, disks = sample_initial_states(rng, 1, m, n)
        pegs, disks = pegs[0], disks[0]
        prev, total = None, 0.0
        for t in range(T):
            focus, keys, acts = np.zeros(3, dtype=np.int64), [], []
            for level in range(L):
                obs = observe(pegs, disks, t, focus, level, m)
                row = [Q.setdefault(obs + (a,), init[t]) for a in range(8)]
                top = max(row)
                a = int(np.argmax(np.where(np.array(row) >= top - 1e-12, rng.random(8), -1.0)))
                keys.append(obs + (a,))
                acts.append(a)
                focus = refine_focus(focus, level, a, m)
            new, r = step_batch(pegs[None], disks[None], np.array([cell_of_actions(acts, m)]), m)
            pegs = new[0]
            if prev is not None:
                _reference_stage(Q, prev, keys, alpha, learner)
            prev = (keys, float(r[0]))
            total += float(r[0])
        _reference_stage(Q, prev, None, alpha, learner)
        returns.append(total)
    return np.array(returns), Q


def _reference_stage(Q, prev, next_keys, alpha, learner):
    keys, reward = prev
    if next_keys is None:
        nxt = 0.0
    elif learner == "sarsa":
        nxt = Q[next_keys[0]]
    else:
        nxt = max(Q[next_keys[0][:-1] + (a,)] for a in range(8))
    targets = []
    for level in range(len(keys)):
        if level < len(keys) - 1:
            follow = keys[level + 1]
            targets.append(Q[follow] if learner == "sarsa" else max(Q[follow[:-1] + (a,)] for a in range(8)))
        else:
            targets.append(reward + nxt)
    for k, y in zip(keys, targets):
        Q[k] += alpha * (y - Q[k])


@pytest.mark.parametrize("learner", ["sarsa", "q_learning"])
def test_batch_of_one_equals_a_plain_one_episode_at_a_time_learner(learner):
    m, n, episodes = 4, 2, 150
    ref_returns, ref_q = _reference_sarsa(m, n, episodes, seed=7, alpha=0.5, learner=learner)
    res = train_pegs_on_disks(m, n, n_episodes=episodes, seed=7, alpha=0.5, batch=1, learner=learner)
    assert (res.returns == ref_returns).all() and ref_returns.sum() > 0
    checked = 0
    for (level, t, h, code, a), v in ref_q.items():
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
