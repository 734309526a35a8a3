"""The chapter 02 checks pass correct answers (library-based) and catch typical wrong ones.

Students are plain namespaces run through the in-process LocalStudent; the
notebook-level grading (separate kernel) is covered by tests/test_grading_notebooks.py.
"""
import numpy as np
import pytest

from pptutor.grading import tabular_rl
from pptutor.grading.local import grade_namespace
from pptutor.rl import epsilon_greedy, epsilon_greedy_probs, q_learning


def good_q_update(q, s, a, r, s_next, terminated, alpha, gamma):
    q = np.array(q, dtype=float)
    q[s, a] += alpha * ((r if terminated else r + gamma * q[s_next].max()) - q[s, a])
    return q


def good_sarsa_update(q, s, a, r, s_next, a_next, terminated, alpha, gamma):
    q = np.array(q, dtype=float)
    q[s, a] += alpha * ((r if terminated else r + gamma * q[s_next, a_next]) - q[s, a])
    return q


def good_returns(rewards, gamma):
    g, out = 0.0, []
    for r in reversed(rewards):
        g = r + gamma * g
        out.append(g)
    return np.array(out[::-1])


def good_table(env, n_episodes, alpha, epsilon, gamma, seed):
    return q_learning(env, n_episodes, alpha, epsilon, gamma=gamma, seed=seed).q


GOOD = {"epsilon_greedy_probs": epsilon_greedy_probs, "epsilon_greedy": epsilon_greedy,
        "q_learning_update": good_q_update, "sarsa_update": good_sarsa_update,
        "monte_carlo_returns": good_returns, "q_learning_table": good_table}


def scores(namespace, seed=0):
    results = grade_namespace(tabular_rl, namespace, seed=seed)
    return {r.name: r.points for r in results}, {r.name: r.message for r in results}


@pytest.mark.parametrize("seed", [0, 1])
def test_correct_answers_score_full_marks(seed):
    got, msgs = scores(dict(GOOD), seed)
    assert sum(got.values()) == 12, msgs
    assert tabular_rl.NOTEBOOK == "02_mdps_tabular_rl"


def _with(**overrides):
    ns = dict(GOOD)
    ns.update(overrides)
    return scores(ns)[0]


def test_ties_not_shared_loses_the_probability_checks():
    def first_argmax_probs(q_row, epsilon):
        q_row = np.asarray(q_row, float)
        p = np.full(q_row.size, epsilon / q_row.size)
        p[np.argmax(q_row)] += 1 - epsilon
        return p
    got = _with(epsilon_greedy_probs=first_argmax_probs)
    assert got["epsilon_greedy_probs_hand_worked"] == 0 and got["epsilon_greedy_probs_random"] == 0


def test_wrong_exploration_rate_is_caught_by_sampling():
    def too_greedy(q_row, epsilon, rng):
        return epsilon_greedy(q_row, epsilon / 2, rng)
    assert _with(epsilon_greedy=too_greedy)["epsilon_greedy_samples"] == 0


def test_first_argmax_instead_of_random_ties_is_caught():
    def first_argmax(q_row, epsilon, rng):
        q_row = np.asarray(q_row, float)
        return int(rng.integers(q_row.size)) if rng.random() < epsilon else int(np.argmax(q_row))
    assert _with(epsilon_greedy=first_argmax)["epsilon_greedy_samples"] == 0


def test_q_update_ignoring_termination_or_discount_fails():
    def no_terminal(q, s, a, r, s_next, terminated, alpha, gamma):
        return good_q_update(q, s, a, r, s_next, False, alpha, gamma)

    def no_gamma(q, s, a, r, s_next, terminated, alpha, gamma):
        return good_q_update(q, s, a, r, s_next, terminated, alpha, 1.0)
    assert _with(q_learning_update=no_terminal)["q_learning_update_cases"] == 0
    got = _with(q_learning_update=no_gamma)
    assert got["q_learning_update_cases"] == 0 and got["q_learning_update_fixed_point"] == 0


def test_sarsa_update_using_the_max_fails():
    def sarsa_as_q(q, s, a, r, s_next, a_next, terminated, alpha, gamma):
        return good_q_update(q, s, a, r, s_next, terminated, alpha, gamma)
    got = _with(sarsa_update=sarsa_as_q)
    assert got["sarsa_update_cases"] == 0 and got["sarsa_update_policy_fixed_point"] == 0


def test_undiscounted_or_forward_returns_fail():
    def forward(rewards, gamma):
        return np.cumsum(rewards)
    got = _with(monte_carlo_returns=forward)
    assert got["monte_carlo_returns_cases"] == 0 and got["monte_carlo_returns_estimate_values"] == 0


def test_q_learning_table_without_bootstrapping_fails():
    def bandit_only(env, n_episodes, alpha, epsilon, gamma, seed):
        return q_learning(env, n_episodes, alpha, epsilon, gamma=0.0, seed=seed).q
    assert _with(q_learning_table=bandit_only)["q_learning_learns_q_star"] == 0
