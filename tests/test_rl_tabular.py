"""Tests for pptutor.rl: finite MDPs, exact solvers, tabular learners, history wrapper (App. A)."""
from __future__ import annotations

import itertools
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from pptutor.rl import (FiniteMDP, FiniteMDPEnv, HistoryWrapper, PartialObservation, backward_induction, fig_a1_mdp,
                        cue_memory_env, cue_memory_pomdp, epsilon_greedy, epsilon_greedy_policy,
                        epsilon_greedy_probs, greedy_policy, greedy_return, monte_carlo, n_step_sarsa, q_learning,
                        random_mdp, sarsa, time_expanded_mdp, value_iteration)

LEARNERS = [q_learning, sarsa, monte_carlo,
            lambda env, *a, **k: n_step_sarsa(env, 3, *a, **k)]
LEARNER_IDS = ["q_learning", "sarsa", "monte_carlo", "n_step_sarsa"]


def chain_mdp(horizon: int = 2) -> FiniteMDP:
    """s0 -a0-> s1 (r=1) or -a1-> s2 (r=3, terminal); s1 -a0-> s2 (r=5), -a1-> s2 (r=0). Deterministic."""
    T = np.zeros((3, 2, 3))
    R = np.zeros((3, 2, 3))
    T[0, 0, 1] = T[0, 1, 2] = T[1, 0, 2] = T[1, 1, 2] = T[2, :, 2] = 1.0
    R[0, 0, 1], R[0, 1, 2], R[1, 0, 2] = 1.0, 3.0, 5.0
    return FiniteMDP(T, R, horizon, terminal=[2])


def uniform_policy_q(mdp: FiniteMDP, gamma: float = 1.0) -> np.ndarray:
    """q of the uniformly random policy, time-indexed, by an independent backward recursion."""
    q = np.zeros((mdp.horizon, mdp.n_states, mdp.n_actions))
    v = np.zeros(mdp.n_states)
    for t in reversed(range(mdp.horizon)):
        for s, a in itertools.product(range(mdp.n_states), range(mdp.n_actions)):
            q[t, s, a] = sum(mdp.transitions[s, a, s2] * (mdp.rewards[s, a, s2] + gamma * v[s2])
                             for s2 in range(mdp.n_states))
        q[t][mdp.terminal] = 0.0
        v = q[t].mean(axis=1)
    return q


# --- exact solvers on hand-worked MDPs ---------------------------------------
def test_backward_induction_on_the_chain_by_hand():
    q = backward_induction(chain_mdp(horizon=2))
    # Two decisions: going via s1 earns 1 + 5 = 6, ending at once earns 3.
    np.testing.assert_allclose(q[0, 0], [6.0, 3.0])
    np.testing.assert_allclose(q[1, 1], [5.0, 0.0])
    np.testing.assert_allclose(q[1, 0], [1.0, 3.0])      # one decision left: only the immediate reward
    np.testing.assert_allclose(q[:, 2], 0.0)             # terminal state
    # With a single decision the best first action flips: time matters (App. A.1).
    assert np.argmax(backward_induction(chain_mdp(horizon=1))[0, 0]) == 1


def test_discount_and_stochastic_transition_by_hand():
    np.testing.assert_allclose(backward_induction(chain_mdp(2), gamma=0.5)[0, 0], [1 + 0.5 * 5, 3.0])
    T = np.zeros((3, 2, 3))
    R = np.zeros((3, 2, 3))
    T[0, 0, 1], T[0, 0, 2] = 0.25, 0.75
    T[0, 1, 2] = 1.0
    T[1:, :, 2] = 1.0
    R[0, 0, 1], R[0, 1, 2] = 4.0, 1.5
    mdp = FiniteMDP(T, R, horizon=1, terminal=[1, 2])
    np.testing.assert_allclose(backward_induction(mdp)[0, 0], [1.0, 1.5])   # 0.25 * 4 = 1 < 1.5


def test_value_iteration_stationary_values_by_hand():
    np.testing.assert_allclose(value_iteration(chain_mdp()), [[6, 3], [5, 0], [0, 0]], atol=1e-9)
    loop = FiniteMDP(np.ones((1, 1, 1)), np.ones((1, 1, 1)), horizon=5)
    np.testing.assert_allclose(value_iteration(loop, gamma=0.9), [[10.0]], atol=1e-8)   # 1 / (1 - 0.9)
    with pytest.raises(RuntimeError):
        value_iteration(loop, gamma=1.0, max_iter=1000)                              # unbounded


def test_backward_induction_matches_value_iteration_for_long_horizons():
    rng = np.random.default_rng(3)
    for _ in range(5):
        mdp = random_mdp(4, 3, 200, rng)
        np.testing.assert_allclose(backward_induction(mdp, 0.8)[0], value_iteration(mdp, 0.8), atol=1e-8)


def test_bellman_optimality_holds_on_random_mdps():
    rng = np.random.default_rng(4)
    for _ in range(10):
        mdp = random_mdp(5, 3, 4, rng, n_terminal=1)
        q = backward_induction(mdp)
        for t in range(mdp.horizon - 1):
            v_next = q[t + 1].max(axis=1)
            v_next[mdp.terminal] = 0
            want = np.einsum("ijk,ijk->ij", mdp.transitions, mdp.rewards + v_next[None, None, :])
            want[mdp.terminal] = 0
            np.testing.assert_allclose(q[t], want, atol=1e-12)


# --- gymnasium wrapper --------------------------------------------------------
@pytest.mark.parametrize("time_in_obs", [True, False])
def test_env_passes_gymnasium_checker(time_in_obs):
    env = FiniteMDPEnv(random_mdp(4, 2, 5, np.random.default_rng(0), n_terminal=1), time_in_obs)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env, skip_render_check=True)


def test_env_time_encoding_and_episode_end():
    env = FiniteMDPEnv(chain_mdp(horizon=2), time_in_obs=True)
    obs, _ = env.reset(seed=0)
    assert obs == 0 and env.decode(obs) == (0, 0)
    obs, r, term, trunc, _ = env.step(0)
    assert (env.decode(obs), r, term, trunc) == ((1, 1), 1.0, False, False)
    obs, r, term, trunc, _ = env.step(0)
    assert (r, term, trunc) == (5.0, True, False)
    hidden = FiniteMDPEnv(FiniteMDP(np.ones((1, 1, 1)), np.ones((1, 1)), horizon=3), time_in_obs=False)
    hidden.reset(seed=0)
    flags = [hidden.step(0)[2:4] for _ in range(3)]
    assert flags == [(False, False), (False, False), (False, True)]           # time limit -> truncated


def test_env_samples_transitions_with_the_right_frequencies():
    T = np.zeros((3, 1, 3))
    T[0, 0] = [0.0, 0.3, 0.7]
    T[1:, 0, 0] = 1.0
    env = FiniteMDPEnv(FiniteMDP(T, np.zeros((3, 1)), horizon=1), time_in_obs=False)
    env.reset(seed=1)
    hits = [env.reset()[0] is not None and env.step(0)[0] for _ in range(20000)]
    assert abs(np.mean(np.array(hits) == 1) - 0.3) < 0.015


def test_expected_return_of_greedy_q_star_is_optimal_value():
    rng = np.random.default_rng(5)
    for _ in range(5):
        env = FiniteMDPEnv(random_mdp(4, 3, 3, rng, n_terminal=1))
        q = env.q_star()
        assert env.expected_return(greedy_policy(q)) == pytest.approx(env.mdp.initial @ q[:4].max(1))
        assert env.expected_return(np.full((env.n_obs, 3), 1 / 3)) <= q[0].max() + 1e-12
        # greedy_return (a simulation) agrees with the exact value
        assert greedy_return(env, q, seed=0, n_episodes=4000) == pytest.approx(q[0].max(), abs=0.1)


# --- epsilon-greedy (Eq. A.5) -------------------------------------------------
def test_epsilon_greedy_probs_follow_eq_a5():
    rng = np.random.default_rng(6)
    for _ in range(50):
        q_row, eps = rng.normal(size=5), rng.uniform()
        p = epsilon_greedy_probs(q_row, eps)
        best = np.argmax(q_row)
        assert p[best] == pytest.approx(1 - eps + eps / 5)
        assert np.allclose(np.delete(p, best), eps / 5)
    np.testing.assert_allclose(epsilon_greedy_probs([1.0, 1.0, 0.0], 0.3), [0.45, 0.45, 0.1])


def test_epsilon_greedy_sample_frequencies_and_uniform_ties():
    rng = np.random.default_rng(7)
    q_row = np.array([0.0, 2.0, 1.0, 2.0])
    draws = np.array([epsilon_greedy(q_row, 0.4, rng) for _ in range(40000)])
    freq = np.bincount(draws, minlength=4) / len(draws)
    np.testing.assert_allclose(freq, epsilon_greedy_probs(q_row, 0.4), atol=0.012)
    greedy_only = np.array([epsilon_greedy(q_row, 0.0, rng) for _ in range(4000)])
    assert set(greedy_only) == {1, 3} and abs(np.mean(greedy_only == 1) - 0.5) < 0.04


# --- learners: hand-worked and exact targets -----------------------------------
def test_q_learning_with_alpha_one_is_exact_on_a_deterministic_mdp():
    env = FiniteMDPEnv(chain_mdp(2))
    res = q_learning(env, 200, alpha=1.0, epsilon=1.0, seed=0)
    reach = env.reachable()
    np.testing.assert_allclose(res.q[reach], env.q_star()[reach])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_q_learning_converges_to_q_star_on_random_mdps(seed):
    env = FiniteMDPEnv(random_mdp(3, 2, 3, np.random.default_rng(seed)))
    res = q_learning(env, 8000, alpha=lambda i: 1 / (1 + i / 50), epsilon=1.0, seed=seed)
    reach = env.reachable()
    assert np.abs(res.q - env.q_star())[reach].max() < 0.15


@pytest.mark.parametrize("learner", LEARNERS, ids=LEARNER_IDS)
@pytest.mark.parametrize("seed", [0, 1])
def test_learners_find_an_optimal_policy_on_random_mdps(learner, seed):
    # every transition has probability >= 1/6, so every (t, s) is visited often
    mdp = random_mdp(3, 2, 3, np.random.default_rng(10 + seed))
    env = FiniteMDPEnv(FiniteMDP(0.5 * mdp.transitions + 0.5 / 3, mdp.rewards, 3))
    res = learner(env, 6000, lambda i: 0.5 / (1 + i / 500), lambda i: max(0.1, 1 - i / 3000), seed=seed)
    q_star = env.q_star()
    optimum = env.expected_return(greedy_policy(q_star))
    assert env.expected_return(greedy_policy(res.q)) >= optimum - 0.06    # exact value of the learned policy
    # on the pairs the optimal policy uses, the estimates are close to q* (step-size noise ~0.1)
    on_path = env.reachable()[:, None] & (q_star == q_star.max(axis=1, keepdims=True))
    assert np.abs(res.q - q_star)[on_path].max() < 0.3


@pytest.mark.parametrize("learner", [sarsa, monte_carlo], ids=["sarsa", "monte_carlo"])
def test_on_policy_learners_with_epsilon_one_estimate_the_uniform_policy(learner):
    mdp = random_mdp(3, 2, 3, np.random.default_rng(20))
    env = FiniteMDPEnv(mdp)
    res = learner(env, 8000, lambda i: 1 / (1 + i / 200), 1.0, seed=3)
    q_pi = np.vstack([uniform_policy_q(mdp).reshape(-1, 2), np.zeros((1, 2))])
    reach = env.reachable()
    assert np.abs(res.q - q_pi)[reach].max() < 0.12


def test_truncation_bootstraps_but_termination_does_not():
    loop = FiniteMDP(np.ones((1, 1, 1)), np.ones((1, 1)), horizon=1)
    hidden = FiniteMDPEnv(loop, time_in_obs=False)       # time limit: q = 1 / (1 - gamma)
    visible = FiniteMDPEnv(loop, time_in_obs=True)       # true end: q = 1
    for learner in (q_learning, sarsa, lambda *a, **k: n_step_sarsa(a[0], 2, *a[1:], **k)):
        assert learner(hidden, 400, 0.2, 0.0, gamma=0.5, seed=0).q[0, 0] == pytest.approx(2.0, abs=1e-6)
        assert learner(visible, 400, 0.2, 0.0, gamma=0.5, seed=0).q[0, 0] == pytest.approx(1.0, abs=1e-6)


# --- learners: properties ------------------------------------------------------
@pytest.mark.parametrize("learner", LEARNERS, ids=LEARNER_IDS)
def test_learners_are_seeded_and_report_undiscounted_returns(learner):
    env = FiniteMDPEnv(chain_mdp(2))
    a = learner(env, 100, 0.3, 0.5, gamma=0.9, seed=11)
    b = learner(env, 100, 0.3, 0.5, gamma=0.9, seed=11)
    c = learner(env, 100, 0.3, 0.5, gamma=0.9, seed=12)
    np.testing.assert_array_equal(a.q, b.q)
    np.testing.assert_array_equal(a.returns, b.returns)
    assert not np.array_equal(a.returns, c.returns)
    assert a.q.shape == (env.n_obs, 2) and a.q.dtype == float
    assert a.returns.shape == (100,) and set(np.unique(a.returns)) <= {0.0, 1.0, 3.0, 6.0}


@pytest.mark.parametrize("learner", [q_learning, sarsa, LEARNERS[3]], ids=["q", "sarsa", "n_step"])
def test_zero_step_size_leaves_q_init(learner):
    env = FiniteMDPEnv(random_mdp(3, 2, 3, np.random.default_rng(1)))
    res = learner(env, 50, 0.0, 0.5, q_init=0.7, seed=0)
    np.testing.assert_array_equal(res.q, 0.7)


def test_n_step_sarsa_with_n_one_is_sarsa():
    rng = np.random.default_rng(8)
    for seed in range(4):
        env = FiniteMDPEnv(random_mdp(4, 3, 4, rng, n_terminal=1), time_in_obs=bool(seed % 2))
        r1 = sarsa(env, 200, 0.2, 0.3, gamma=0.9, seed=seed)
        r2 = n_step_sarsa(env, 1, 200, 0.2, 0.3, gamma=0.9, seed=seed)
        np.testing.assert_array_equal(r1.q, r2.q)
        np.testing.assert_array_equal(r1.returns, r2.returns)


def test_n_step_sarsa_update_by_hand():
    # chain, always a0: rewards 1 then 5. One episode, alpha=1, n=2: Q(t0,s0,a0) <- 1 + 5 = 6.
    env = FiniteMDPEnv(chain_mdp(2))
    res = n_step_sarsa(env, 2, 1, 1.0, 0.0, q_init=np.array([[0, -1]] * env.n_obs, float), seed=0)
    assert res.q[0, 0] == 6.0 and res.q[env.encode(1, 1), 0] == 5.0


def test_monte_carlo_averages_returns_and_ignores_alpha():
    env = FiniteMDPEnv(chain_mdp(2))
    a = monte_carlo(env, 300, 0.0, 1.0, seed=2)
    b = monte_carlo(env, 300, 0.9, 1.0, seed=2)   # any step size in [0, 1]: unused
    np.testing.assert_array_equal(a.q, b.q)
    # deterministic MDP: every return after (s, a) under the random policy from t=1 is the same number
    assert a.q[env.encode(1, 1), 0] == 5.0 and a.q[0, 1] == 3.0
    # Q(t0, s0, a0) averages 1 + 5 and 1 + 0 over the random second action
    assert a.q[0, 0] == pytest.approx(3.5, abs=0.6)


def test_monte_carlo_is_every_visit_averaging_as_alg_a3():
    # One state, one action, reward 1 per step, time hidden: the pair (s, a) is visited
    # three times per episode, with returns 3, 2, 1 (gamma = 1) or 1.75, 1.5, 1 (gamma = 0.5).
    # Alg. A.3 adds every one of them to U and C: Q = 2 (a first-visit method would give 3).
    env = FiniteMDPEnv(FiniteMDP(np.ones((1, 1, 1)), np.ones((1, 1)), horizon=3), time_in_obs=False)
    for n_episodes in (1, 5):
        assert monte_carlo(env, n_episodes, 0.5, 0.0, seed=0).q[0, 0] == pytest.approx(2.0)
        assert monte_carlo(env, n_episodes, 0.5, 0.0, gamma=0.5, seed=0).q[0, 0] == pytest.approx(4.25 / 3)
    assert monte_carlo(env, 5, 0.5, 0.0, seed=0).returns.tolist() == [3.0] * 5     # undiscounted


class ActionLog(gym.Wrapper):
    """Records every action passed to ``step``."""

    def __init__(self, env):
        super().__init__(env)
        self.actions = []

    def step(self, action):
        self.actions.append(int(action))
        return self.env.step(action)


@pytest.mark.parametrize("learner", LEARNERS, ids=LEARNER_IDS)
def test_learners_break_ties_uniformly_at_random(learner):
    # A one-step bandit with three actions and no reward: with epsilon = 0 the table stays
    # at zero, so every greedy choice is a three-way tie and each action is taken ~1/3 of the time.
    T = np.zeros((2, 3, 2))
    T[:, :, 1] = 1.0
    env = ActionLog(FiniteMDPEnv(FiniteMDP(T, np.zeros((2, 3)), horizon=1, terminal=[1]), time_in_obs=False))
    res = learner(env, 3000, 0.5, 0.0, seed=4)
    np.testing.assert_array_equal(res.q, 0.0)
    freq = np.bincount(env.actions, minlength=3) / len(env.actions)
    assert len(env.actions) == 3000
    np.testing.assert_allclose(freq, 1 / 3, atol=0.04)


def test_epsilon_schedule_is_called_with_episode_index():
    seen = []
    env = FiniteMDPEnv(chain_mdp(2))
    q_learning(env, 5, 0.1, lambda i: seen.append(i) or 0.5, seed=0)
    assert seen == [0, 1, 2, 3, 4]


# --- bad input ----------------------------------------------------------------
@pytest.mark.parametrize("learner", LEARNERS, ids=LEARNER_IDS)
def test_learners_reject_bad_arguments(learner):
    env = FiniteMDPEnv(chain_mdp(2))
    for kwargs, name in [({"alpha": -0.1}, "alpha"), ({"epsilon": 1.5}, "epsilon"),
                         ({"epsilon": -0.01}, "epsilon"), ({"epsilon": lambda i: 2.0}, "epsilon"),
                         ({"gamma": 1.2}, "gamma"), ({"n_episodes": -1}, "n_episodes"),
                         ({"max_steps": 0}, "max_steps"), ({"q_init": np.zeros(3)}, "q_init"),
                         ({"alpha": np.inf}, "alpha"), ({"alpha": np.nan}, "alpha"),
                         ({"q_init": np.nan}, "q_init")]:
        args = {"n_episodes": 3, "alpha": 0.1, "epsilon": 0.1, **kwargs}
        with pytest.raises(ValueError, match=name):
            learner(env, args.pop("n_episodes"), args.pop("alpha"), args.pop("epsilon"), **args)
    with pytest.raises(ValueError, match="observation_space"):
        learner(gym.make("CartPole-v1"), 3, 0.1, 0.1)
    with pytest.raises(TypeError, match="gamma"):
        learner(env, 3, 0.1, 0.1, gamma=None)
    with pytest.raises(TypeError, match="seed"):
        learner(env, 3, 0.1, 0.1, seed="zero")
    with pytest.raises(TypeError, match="epsilon"):
        learner(env, 3, 0.1, "0.1")


def test_bad_mdp_and_policy_inputs():
    T = np.full((2, 1, 2), 0.5)
    with pytest.raises(ValueError, match="transitions"):
        FiniteMDP(T * 1.1, np.zeros((2, 1)), 2)
    with pytest.raises(ValueError, match="transitions"):
        FiniteMDP(np.ones((2, 1, 3)), np.zeros((2, 1)), 2)
    with pytest.raises(ValueError, match="rewards"):
        FiniteMDP(T, np.zeros(3), 2)
    with pytest.raises(ValueError, match="horizon"):
        FiniteMDP(T, np.zeros((2, 1)), 0)
    with pytest.raises(ValueError, match="initial"):
        FiniteMDP(T, np.zeros((2, 1)), 2, initial=[0.5, 0.5], terminal=[1])
    with pytest.raises(ValueError, match="epsilon"):
        epsilon_greedy(np.zeros(2), 1.01, np.random.default_rng())
    with pytest.raises(ValueError, match="q_row"):
        epsilon_greedy(np.zeros((2, 2)), 0.1, np.random.default_rng())
    with pytest.raises(ValueError, match="n"):
        n_step_sarsa(FiniteMDPEnv(chain_mdp()), 0, 3, 0.1, 0.1)
    with pytest.raises(ValueError, match="k"):
        HistoryWrapper(FiniteMDPEnv(chain_mdp()), -1)
    with pytest.raises(ValueError, match="q"):
        greedy_return(FiniteMDPEnv(chain_mdp()), np.zeros((2, 2)), seed=0)
    env = FiniteMDPEnv(chain_mdp())
    with pytest.raises(ValueError, match="q must be finite"):
        greedy_return(env, np.full((env.n_obs, 2), np.nan), seed=0)
    with pytest.raises(ValueError, match="max_steps"):
        greedy_return(env, np.zeros((env.n_obs, 2)), seed=0, max_steps=0)
    with pytest.raises(ValueError, match="q_row"):
        epsilon_greedy(np.array([1.0, np.nan]), 0.0, np.random.default_rng())   # NaN is never an argmax
    with pytest.raises(ValueError, match="q_row"):
        epsilon_greedy_probs([np.nan, 1.0], 0.1)
    with pytest.raises(TypeError, match="epsilon"):
        epsilon_greedy(np.zeros(2), None, np.random.default_rng())
    with pytest.raises(TypeError, match="rng"):
        epsilon_greedy(np.zeros(2), 0.1, 0)
    with pytest.raises(ValueError, match="q"):
        greedy_policy(np.zeros(3))
    with pytest.raises(ValueError, match="terminal"):
        FiniteMDP(T, np.zeros((2, 1)), 2, terminal=[1.7])
    with pytest.raises(TypeError, match="transitions"):
        FiniteMDP("T", np.zeros((2, 1)), 2)
    with pytest.raises(TypeError, match="gamma"):
        backward_induction(chain_mdp(), gamma="0.9")
    with pytest.raises(ValueError, match="max_iter"):
        value_iteration(chain_mdp(), max_iter=0)


# --- history wrapper (Eq. A.9) -------------------------------------------------
def test_history_encoding_round_trips():
    env = cue_memory_env(k=2)
    obs, _ = env.reset(seed=0)
    cue = env.decode(obs)[-1]
    assert env.decode(obs)[:-1] == (None, None, None, None) and cue in (0, 1)
    obs, *_ = env.step(1)
    assert env.decode(obs) == (None, None, cue, 1, 2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")          # the checker warns that the env is wrapped
        for k in (0, 1, 2):
            check_env(cue_memory_env(k), skip_render_check=True)


def test_no_memoryless_policy_solves_the_cue_pomdp():
    mdp, labels = cue_memory_pomdp()
    env = FiniteMDPEnv(mdp, time_in_obs=False)
    for choice in itertools.product(range(2), repeat=labels.max() + 1):   # every deterministic policy
        policy = np.eye(2)[np.array(choice)[labels]]
        assert env.expected_return(policy) <= 1e-12
    assert env.expected_return(greedy_policy(env.q_star())) == pytest.approx(1.0)   # seeing the state: 1


def test_history_of_one_step_lets_q_learning_solve_the_cue_pomdp():
    got = {}
    for k in (0, 1, 2):
        env = cue_memory_env(k)
        res = q_learning(env, 3000, 0.1, 0.3, seed=k)
        got[k] = greedy_return(env, res.q, seed=0, n_episodes=1000)
    assert abs(got[0]) < 0.15                     # guessing: +1 or -1 with equal odds
    assert got[1] == 1.0 and got[2] == 1.0


def test_partial_observation_rejects_bad_labels():
    with pytest.raises(ValueError, match="labels"):
        PartialObservation(FiniteMDPEnv(chain_mdp(), time_in_obs=False), [0, 1])


def test_fig_a1_mdp_values_worked_by_hand():
    q = backward_induction(fig_a1_mdp())
    # last step: immediate expected rewards only
    np.testing.assert_allclose(q[2, :2], [[0.9, 0.5], [2.0, 1.5]])
    # one step before: s1,a1 = 0.9 * (1 + 2); s1,a2 = 0.5 * (0 + 0.9) + 0.5 * 1; s2,a2 = 1.5 + 0.9
    np.testing.assert_allclose(q[1, :2], [[2.7, 0.95], [2.0, 2.4]])
    # first step: s1,a1 = 0.9 * (1 + 2.4); s1,a2 = 0.5 * 2.7 + 0.5
    np.testing.assert_allclose(q[0, 0], [3.06, 1.85])
    # without a horizon the loop s1 -> s2 -> s1 (2.5 per lap, kept with prob 0.9) is worth
    # v1 = 0.9 (1 + 1.5 + v1) = 22.5, v2 = 1.5 + v1 = 24: the stationary answer is another problem
    np.testing.assert_allclose(value_iteration(fig_a1_mdp()), [[22.5, 11.75], [2.0, 24.0], [0, 0]], atol=1e-6)


def test_n_step_sarsa_with_long_n_and_alpha_one_stores_the_last_return():
    env = FiniteMDPEnv(chain_mdp(2))
    for seed in range(8):
        res = n_step_sarsa(env, 5, 1, 1.0, 1.0, seed=seed)
        # the first pair of the episode holds its full return, the other first-step action is untouched
        assert res.q[0].sum() == res.returns[0] and (res.q[0] == 0).sum() >= 1
        assert res.returns[0] in (1.0, 3.0, 6.0)


# --- discounting, absorbing end state, exact values of a policy ----------------
def test_discounting_by_hand_on_the_chain():
    # via s1: 1 + gamma * 5, straight to the end: 3. gamma = 0.5 makes the short way better.
    q = backward_induction(chain_mdp(horizon=2), gamma=0.5)
    assert q[0, 0].tolist() == [3.5, 3.0]
    q = backward_induction(chain_mdp(horizon=2), gamma=0.2)
    assert q[0, 0].tolist() == pytest.approx([2.0, 3.0])


@pytest.mark.parametrize("gamma", [1.0, 0.9, 0.3])
def test_time_expanded_mdp_solved_by_value_iteration_equals_backward_induction(gamma):
    rng = np.random.default_rng(5)
    for mdp in (fig_a1_mdp(), chain_mdp(3), random_mdp(5, 3, 4, rng, n_terminal=1),
                random_mdp(4, 2, 6, rng, sparsity=0.5)):
        big = time_expanded_mdp(mdp)
        assert big.n_states == mdp.horizon * mdp.n_states + 1 and big.terminal.sum() == 1
        np.testing.assert_allclose(value_iteration(big, gamma), FiniteMDPEnv(mdp).q_star(gamma), atol=1e-9)


def test_q_values_of_a_policy_by_hand_and_against_an_independent_recursion():
    env = FiniteMDPEnv(chain_mdp(horizon=2))
    always_a0 = np.tile([1.0, 0.0], (env.n_obs, 1))
    q = env.q_values(always_a0)
    assert q[env.encode(0, 0)].tolist() == [6.0, 3.0] and q[env.encode(1, 1)].tolist() == [5.0, 0.0]
    mdp = random_mdp(4, 3, 3, np.random.default_rng(2), n_terminal=1)
    env = FiniteMDPEnv(mdp)
    uniform = np.full((env.n_obs, 3), 1 / 3)
    np.testing.assert_allclose(env.q_values(uniform, 0.8)[:-1], uniform_policy_q(mdp, 0.8).reshape(-1, 3))
    # the greedy policy of q* has q* as its values, and its expected return is the optimum
    q_star = env.q_star()
    np.testing.assert_allclose(env.q_values(greedy_policy(q_star)), q_star, atol=1e-12)
    assert env.expected_return(greedy_policy(q_star)) == pytest.approx(mdp.initial @ q_star[:4].max(axis=1))


def test_epsilon_greedy_policy_rows_follow_eq_a5():
    pi = epsilon_greedy_policy(np.array([[0.0, 2.0, 1.0], [1.0, 1.0, 0.0]]), 0.3)
    np.testing.assert_allclose(pi, [[0.1, 0.8, 0.1], [0.45, 0.45, 0.1]])
    with pytest.raises(ValueError, match="epsilon"):
        epsilon_greedy_policy(np.zeros((2, 2)), 1.5)


def test_final_tables_are_the_tables_each_seed_learns():
    from pptutor.rl.studies import final_tables
    tables = final_tables(lambda: FiniteMDPEnv(chain_mdp()), {"q": q_learning}, 20, seeds=[4, 5],
                          alpha=0.5, epsilon=0.2)
    assert tables["q"].shape == (2, FiniteMDPEnv(chain_mdp()).n_obs, 2)
    np.testing.assert_array_equal(tables["q"][1], q_learning(FiniteMDPEnv(chain_mdp()), 20, 0.5, 0.2, seed=5).q)
