"""Checks for chapter 02 exercises: epsilon-greedy (Eq. A.5), the Q-learning and Sarsa
updates (Alg. A.1, A.2), Monte Carlo returns (Alg. A.3) and a full Q-learning loop.

Expected answers are computed here, in the grader's process, from the library
(:mod:`pptutor.rl`) and the exact solvers (:func:`~pptutor.rl.value_iteration`,
:func:`~pptutor.rl.backward_induction`, exact policy evaluation) on fresh random
MDPs drawn from the check's generator, plus hand-worked cases. Statistical checks
use tolerances of at least four standard errors, so a correct answer fails with
negligible probability.

Hardening (CONTRIBUTING.md, "Rules for checks"): results that are NaN fail; the update
checks include tables that must change; hand-worked rows come back permuted and
shifted; ``epsilon_greedy`` and ``q_learning_table`` must give the same answer when
the global ``np.random`` / ``random`` state is perturbed; the learner gets a stand-in
environment (:func:`~pptutor.grading.standins.tabular_env`) that cannot compute q*.
"""
from __future__ import annotations

import numpy as np

from pptutor.grading.core import CheckFailed, Code, Student, check, within
from pptutor.grading.core import numeric_result as _table
from pptutor.grading.standins import tabular_env
from pptutor.rl import FiniteMDP, FiniteMDPEnv, epsilon_greedy_probs, random_mdp, value_iteration

NOTEBOOK = "02_mdps_tabular_rl"

#: The library's own answers to these exercises; student code may not call them while graded.
REFERENCES = (
    "pptutor.rl.tabular:epsilon_greedy_probs", "pptutor.rl.tabular:epsilon_greedy",
    "pptutor.rl.tabular:greedy_action", "pptutor.rl.tabular:greedy_policy",
    "pptutor.rl.tabular:q_learning", "pptutor.rl.tabular:sarsa", "pptutor.rl.tabular:monte_carlo",
    "pptutor.rl.tabular:n_step_sarsa",
)


def _rng_code(rng: np.random.Generator, seed: int | None = None) -> Code:
    """``Code`` for a fresh seeded Generator, with the global np.random and random states scrambled first."""
    g = int(rng.integers(2**31))
    s = int(rng.integers(1e9)) if seed is None else int(seed)
    return Code(f"np.random.seed({g}) or __import__('random').seed({g}) or np.random.default_rng({s})")


def _seed_code(rng: np.random.Generator, seed: int) -> Code:
    """``Code`` for the int ``seed``, with the global np.random and random states scrambled first."""
    g = int(rng.integers(2**31))
    return Code(f"np.random.seed({g}) or __import__('random').seed({g}) or {int(seed)}")


def _deterministic_mdp(rng: np.random.Generator, n_states: int = 5, n_actions: int = 3) -> FiniteMDP:
    """A random MDP whose every (s, a) leads to one next state; the last state is terminal."""
    T = np.zeros((n_states, n_actions, n_states))
    nxt = rng.integers(n_states, size=(n_states, n_actions))
    T[np.arange(n_states)[:, None], np.arange(n_actions)[None, :], nxt] = 1.0
    R = np.round(rng.uniform(-1, 1, size=(n_states, n_actions, n_states)), 2)
    return FiniteMDP(T, R, horizon=50, terminal=[n_states - 1])


# --------------------------------------------------------------------------- Exercise 1
@check(points=1, timeout=20)
def epsilon_greedy_probs_hand_worked(student: Student, rng: np.random.Generator) -> None:
    """epsilon_greedy_probs on hand-worked rows, with and without ties (also permuted and shifted)."""
    cases = [([1.0, 2.0, 0.0], 0.3, [0.1, 0.8, 0.1], "one best action"),
             ([1.0, 1.0, 0.0], 0.3, [0.45, 0.45, 0.1], "two tied best actions share 1 - epsilon"),
             ([5.0, -1.0], 0.0, [1.0, 0.0], "epsilon = 0 is greedy"),
             ([5.0, -1.0, 2.0, 0.0], 1.0, [0.25] * 4, "epsilon = 1 is uniform")]
    for q_row, eps, want, what in list(cases):          # the same rows, reordered, shifted and scaled
        order = rng.permutation(len(q_row))
        shift, scale = float(np.round(rng.uniform(-5, 5), 2)), float(np.round(rng.uniform(0.5, 3), 2))
        cases.append(((np.array(q_row)[order] * scale + shift).tolist(), eps, np.array(want)[order].tolist(),
                      f"{what} (reordered, times {scale}, plus {shift})"))
    got_all = student.call_many("epsilon_greedy_probs", [(np.array(q), e) for q, e, _, _ in cases])
    for (q_row, eps, want, what), got in zip(cases, got_all):
        got = _table("epsilon_greedy_probs", got, (len(q_row),))
        if not np.allclose(got, want, atol=1e-9):
            raise CheckFailed(f"{what}: q_row={np.round(q_row, 3).tolist()}, epsilon={eps}: expected {want}, "
                              f"got {np.round(got, 4).tolist()}")


@check(points=1, timeout=20)
def epsilon_greedy_probs_random(student: Student, rng: np.random.Generator) -> None:
    """epsilon_greedy_probs matches Eq. A.5 on random rows (ties included)."""
    cases = []
    for _ in range(40):
        n = int(rng.integers(2, 7))
        q_row = np.round(rng.normal(size=n), 3)
        if rng.random() < 0.5:                         # half the rows have tied best actions
            q_row[rng.choice(n, size=int(rng.integers(2, n + 1)), replace=False)] = q_row.max() + 0.5
        cases.append((q_row, float(rng.uniform())))
    for (q_row, eps), got in zip(cases, student.call_many("epsilon_greedy_probs", cases)):
        want = epsilon_greedy_probs(q_row, eps)
        got = _table("epsilon_greedy_probs", got, (len(q_row),))
        if not np.allclose(got, want, atol=1e-9):
            raise CheckFailed(f"q_row={q_row.tolist()}, epsilon={eps:.3f}: expected "
                              f"{np.round(want, 4).tolist()}, got {np.round(got, 4).tolist()}")


def _action(got, n: int) -> int:
    if not isinstance(got, (int, np.integer)) or isinstance(got, bool) or not 0 <= got < n:
        raise CheckFailed(f"epsilon_greedy must return an action index (an int in [0, {n})), got {got!r}")
    return int(got)


@check(points=1, timeout=60)
def epsilon_greedy_samples(student: Student, rng: np.random.Generator) -> None:
    """epsilon_greedy returns valid actions with the frequencies of Eq. A.5, ties broken at random, using only rng."""
    rows = [rng.normal(size=4) for _ in range(10)]
    for q_row, got in zip(rows, student.call_many("epsilon_greedy", [(q, 0.0, _rng_code(rng)) for q in rows])):
        if _action(got, 4) != int(np.argmax(q_row)):
            raise CheckFailed(f"with epsilon=0 and q_row={np.round(q_row, 2).tolist()} expected action "
                              f"{int(np.argmax(q_row))}, got {got!r}")
    q_row, eps, n = np.array([0.5, 2.0, -1.0]), 0.6, 300
    draws = [_action(a, 3) for a in student.call_many("epsilon_greedy", [(q_row, eps, _rng_code(rng))
                                                                        for _ in range(n)])]
    freq = np.bincount(draws, minlength=3) / n
    want = epsilon_greedy_probs(q_row, eps)
    tol = 4.5 * np.sqrt(want * (1 - want) / n)
    if not within(np.abs(freq - want) - tol, 0.0):
        raise CheckFailed(f"q_row={q_row.tolist()}, epsilon={eps}: over {n} calls (fresh seeds) the action "
                          f"frequencies were {np.round(freq, 3).tolist()}, Eq. A.5 gives "
                          f"{np.round(want, 3).tolist()}")
    # two tied best actions, epsilon = 0: each must come up about half the time
    q_row, n = np.array([0.0, 1.0, 1.0, -2.0]), 100
    ties = [_action(a, 4) for a in student.call_many("epsilon_greedy", [(q_row, 0.0, _rng_code(rng))
                                                                       for _ in range(n)])]
    share = sum(1 for a in ties if a == 1) / n
    if any(a not in (1, 2) for a in ties) or not abs(share - 0.5) <= 4.5 * np.sqrt(0.25 / n):
        raise CheckFailed(f"q_row={q_row.tolist()} has two best actions, 1 and 2; with epsilon=0 over {n} calls "
                          f"(fresh seeds) action 1 came up {share:.0%} of the time, other actions "
                          f"{sum(1 for a in ties if a not in (1, 2))} times: ties must be broken uniformly "
                          f"at random, about 50% each")
    # the same rng seed twice, the global random state scrambled differently: the same action
    q_row = np.array([1.0, 1.0, 0.0, -1.0, 1.0])
    seeds = [int(rng.integers(1e9)) for _ in range(40)]
    first = student.call_many("epsilon_greedy", [(q_row, 0.5, _rng_code(rng, s)) for s in seeds])
    second = student.call_many("epsilon_greedy", [(q_row, 0.5, _rng_code(rng, s)) for s in seeds])
    differ = sum(1 for a, b in zip(first, second) if a != b)
    if differ:
        raise CheckFailed(f"called twice with generators seeded alike, epsilon_greedy chose different actions in "
                          f"{differ} of {len(seeds)} pairs: it must draw only from the rng it is given "
                          "(not np.random or random)")


# --------------------------------------------------------------------------- Exercise 2
def _update_cases(rng: np.random.Generator, n: int):
    for _ in range(n):
        n_s, n_a = int(rng.integers(2, 6)), int(rng.integers(2, 4))
        q = np.round(rng.normal(size=(n_s, n_a)), 3)
        yield (q, int(rng.integers(n_s)), int(rng.integers(n_a)), float(np.round(rng.normal(), 3)),
               int(rng.integers(n_s)), int(rng.integers(n_a)), bool(rng.random() < 0.3),
               float(rng.uniform(0, 1)), float(rng.uniform(0.5, 1)))


@check(points=1, timeout=30)
def q_learning_update_cases(student: Student, rng: np.random.Generator) -> None:
    """q_learning_update: a hand-worked case and random cases (terminal ones included)."""
    q = np.array([[0.0, 0.0], [1.0, 3.0]])
    for terminated, want in ((False, 0.5 * (2 + 0.9 * 3)), (True, 0.5 * 2)):
        got = _table("q_learning_update", student.call("q_learning_update", q, 0, 1, 2.0, 1, terminated,
                                                       0.5, 0.9), (2, 2))
        if not np.isclose(got[0, 1], want) or not np.allclose(np.delete(got.ravel(), 1), [0, 1, 3]):
            raise CheckFailed(f"q={q.tolist()}, s=0, a=1, r=2, s_next=1, terminated={terminated}, alpha=0.5, "
                              f"gamma=0.9: expected Q[0, 1] = {want:.3f} and the rest unchanged, "
                              f"got {np.round(got, 3).tolist()}")
    cases = list(_update_cases(rng, 30))
    results = student.call_many("q_learning_update", [(q, s, a, r, s2, term, alpha, gamma)
                                                     for q, s, a, r, s2, _, term, alpha, gamma in cases])
    for (q, s, a, r, s2, _, term, alpha, gamma), got in zip(cases, results):
        want = q.copy()
        want[s, a] += alpha * (r + (0.0 if term else gamma * q[s2].max()) - q[s, a])
        got = _table("q_learning_update", got, q.shape)
        if not np.allclose(got, want, atol=1e-9):
            raise CheckFailed(f"s={s}, a={a}, r={r}, s_next={s2}, terminated={term}, alpha={alpha:.3f}, "
                              f"gamma={gamma:.3f}: expected Q[s, a] = {want[s, a]:.4f}, got "
                              f"{got[s, a]:.4f} (and no other entry may change)")


@check(points=2, timeout=40)
def q_learning_update_fixed_point(student: Student, rng: np.random.Generator) -> None:
    """On random deterministic MDPs, the exact q* (value iteration) is a fixed point of the update and nothing else is."""
    for _ in range(3):
        mdp = _deterministic_mdp(rng)
        gamma = float(rng.uniform(0.6, 0.95))
        q_star = value_iteration(mdp, gamma)
        nxt = mdp.transitions.argmax(axis=2)
        pairs = [(s, a) for s in range(mdp.n_states - 1) for a in range(mdp.n_actions)]
        results = student.call_many("q_learning_update", [
            (q_star, s, a, float(mdp.rewards[s, a, nxt[s, a]]), int(nxt[s, a]), bool(mdp.terminal[nxt[s, a]]),
             1.0, gamma) for s, a in pairs])
        for (s, a), got in zip(pairs, results):
            got = _table("q_learning_update", got, q_star.shape)
            if not np.allclose(got, q_star, atol=1e-6):
                raise CheckFailed(f"on a random deterministic MDP (gamma={gamma:.2f}) the exact optimal table "
                                  f"q* should not change under the update with alpha=1, but Q[{s}, {a}] went "
                                  f"from {q_star[s, a]:.4f} to {got[s, a]:.4f}")
        s = int(rng.integers(mdp.n_states - 1))
        off = q_star.copy()
        off[s] += 1.0                                  # a wrong table must move toward the target
        a = int(rng.integers(mdp.n_actions))
        s2 = int(nxt[s, a])
        got = _table("q_learning_update", student.call("q_learning_update", off, s, a,
                                                       float(mdp.rewards[s, a, s2]), s2, bool(mdp.terminal[s2]),
                                                       1.0, gamma), q_star.shape)
        want = float(mdp.rewards[s, a, s2]) + (0.0 if mdp.terminal[s2] else gamma * off[s2].max())
        if not np.isclose(got[s, a], want, atol=1e-6):
            raise CheckFailed(f"with alpha=1 the update must set Q[s, a] to its target r + gamma max Q(s', .): "
                              f"expected {want:.4f}, got {got[s, a]:.4f}")


# --------------------------------------------------------------------------- Exercise 3
@check(points=1, timeout=30)
def sarsa_update_cases(student: Student, rng: np.random.Generator) -> None:
    """sarsa_update: a hand-worked case (next action not greedy) and random cases."""
    q = np.array([[0.0, 0.0], [1.0, 3.0]])
    for terminated, want in ((False, 0.5 * (2 + 0.9 * 1)), (True, 0.5 * 2)):
        got = _table("sarsa_update", student.call("sarsa_update", q, 0, 1, 2.0, 1, 0, terminated, 0.5, 0.9),
                     (2, 2))
        if not np.isclose(got[0, 1], want):
            raise CheckFailed(f"q={q.tolist()}, s=0, a=1, r=2, s_next=1, a_next=0, terminated={terminated}, "
                              f"alpha=0.5, gamma=0.9: expected Q[0, 1] = {want:.3f} (Sarsa uses Q(s', a_next), "
                              f"not the max), got {got[0, 1]:.3f}")
    cases = list(_update_cases(rng, 30))
    results = student.call_many("sarsa_update", [(q, s, a, r, s2, a2, term, alpha, gamma)
                                                for q, s, a, r, s2, a2, term, alpha, gamma in cases])
    for (q, s, a, r, s2, a2, term, alpha, gamma), got in zip(cases, results):
        want = q.copy()
        want[s, a] += alpha * (r + (0.0 if term else gamma * q[s2, a2]) - q[s, a])
        got = _table("sarsa_update", got, q.shape)
        if not np.allclose(got, want, atol=1e-9):
            raise CheckFailed(f"s={s}, a={a}, r={r}, s_next={s2}, a_next={a2}, terminated={term}, "
                              f"alpha={alpha:.3f}, gamma={gamma:.3f}: expected Q[s, a] = {want[s, a]:.4f}, "
                              f"got {got[s, a]:.4f} (and no other entry may change)")


@check(points=1, timeout=40)
def sarsa_update_policy_fixed_point(student: Student, rng: np.random.Generator) -> None:
    """On random deterministic MDPs, the exact q of a fixed policy is a fixed point of the Sarsa update."""
    for _ in range(3):
        mdp = _deterministic_mdp(rng)
        gamma = float(rng.uniform(0.6, 0.95))
        pi = rng.integers(mdp.n_actions, size=mdp.n_states)
        r_bar = mdp.expected_reward()
        q_pi = np.zeros((mdp.n_states, mdp.n_actions))
        for _ in range(2000):                          # exact policy evaluation by iteration (gamma < 1)
            v = q_pi[np.arange(mdp.n_states), pi]
            v[mdp.terminal] = 0.0
            q_pi = r_bar + gamma * mdp.transitions @ v
            q_pi[mdp.terminal] = 0.0
        nxt = mdp.transitions.argmax(axis=2)
        pairs = [(s, a) for s in range(mdp.n_states - 1) for a in range(mdp.n_actions)]
        results = student.call_many("sarsa_update", [
            (q_pi, s, a, float(mdp.rewards[s, a, nxt[s, a]]), int(nxt[s, a]), int(pi[nxt[s, a]]),
             bool(mdp.terminal[nxt[s, a]]), 1.0, gamma) for s, a in pairs])
        for (s, a), got in zip(pairs, results):
            got = _table("sarsa_update", got, q_pi.shape)
            if not np.allclose(got, q_pi, atol=1e-6):
                raise CheckFailed(f"the exact action values of a fixed policy should not change under the "
                                  f"Sarsa update with alpha=1 when a_next is that policy's action, but "
                                  f"Q[{s}, {a}] went from {q_pi[s, a]:.4f} to {got[s, a]:.4f}")
        # a wrong table must move: with alpha = 1, Q[s, a] becomes exactly its target
        off = q_pi + np.round(rng.normal(scale=0.5, size=q_pi.shape), 3)
        s, a = int(rng.integers(mdp.n_states - 1)), int(rng.integers(mdp.n_actions))
        s2, a2 = int(nxt[s, a]), int(rng.integers(mdp.n_actions))
        want = float(mdp.rewards[s, a, s2]) + (0.0 if mdp.terminal[s2] else gamma * off[s2, a2])
        got = _table("sarsa_update", student.call("sarsa_update", off, s, a, float(mdp.rewards[s, a, s2]), s2, a2,
                                                  bool(mdp.terminal[s2]), 1.0, gamma), q_pi.shape)
        if not (abs(got[s, a] - want) <= 1e-6) or not np.allclose(np.delete(got.ravel(), s * q_pi.shape[1] + a),
                                                                   np.delete(off.ravel(), s * q_pi.shape[1] + a)):
            raise CheckFailed(f"with alpha=1 the update must set Q[s, a] to its target r + gamma Q(s', a') and "
                              f"leave the rest: for a table off q_pi, s={s}, a={a}, s'={s2}, a'={a2} expected "
                              f"Q[s, a] = {want:.4f}, got {got[s, a]:.4f}")


# --------------------------------------------------------------------------- Exercise 4
@check(points=1, timeout=30)
def monte_carlo_returns_cases(student: Student, rng: np.random.Generator) -> None:
    """monte_carlo_returns on a hand-worked episode and random ones."""
    got = _table("monte_carlo_returns", student.call("monte_carlo_returns", [1.0, 0.0, 2.0], 0.5), (3,))
    if not np.allclose(got, [1.5, 1.0, 2.0]):
        raise CheckFailed(f"rewards [1, 0, 2], gamma 0.5: expected [1.5, 1.0, 2.0], got {np.round(got, 4).tolist()}")
    cases = [(np.round(rng.normal(size=int(rng.integers(1, 15))), 3), float(rng.uniform(0, 1))) for _ in range(30)]
    results = student.call_many("monte_carlo_returns", [(r.tolist(), g) for r, g in cases])
    for (rewards, gamma), got in zip(cases, results):
        n = len(rewards)
        want = np.array([sum(gamma ** (j - i) * rewards[j] for j in range(i, n)) for i in range(n)])
        got = _table("monte_carlo_returns", got, (n,))
        if not np.allclose(got, want, atol=1e-9):
            raise CheckFailed(f"rewards {rewards.tolist()}, gamma {gamma:.3f}: expected "
                              f"{np.round(want, 4).tolist()}, got {np.round(got, 4).tolist()}")


@check(points=1, timeout=60)
def monte_carlo_returns_estimate_values(student: Student, rng: np.random.Generator) -> None:
    """Averaged first returns of sampled episodes match the exact value of the uniform policy."""
    base = random_mdp(3, 2, 4, rng, n_terminal=1)
    mdp = FiniteMDP(base.transitions, base.rewards + 1.0, 4, terminal=base.terminal)   # rewards in [0, 2]
    env = FiniteMDPEnv(mdp)
    gamma = 0.8
    exact = env.expected_return(np.full((env.n_obs, 2), 0.5), gamma=gamma)
    env.reset(seed=int(rng.integers(2**31 - 1)))
    episodes, n = [], 150
    for _ in range(n):
        env.reset()
        rewards, done = [], False
        while not done:
            _, r, term, trunc, _ = env.step(int(rng.integers(2)))
            rewards.append(r)
            done = term or trunc
        episodes.append(rewards)
    results = student.call_many("monte_carlo_returns", [(rewards, gamma) for rewards in episodes])
    firsts = [_table("monte_carlo_returns", g, (len(r),))[0] for r, g in zip(episodes, results)]
    se = np.std(firsts) / np.sqrt(n) + 1e-9
    if not abs(np.mean(firsts) - exact) <= 4.5 * se:
        raise CheckFailed(f"over {n} random episodes of a random MDP the mean of your G_0 was "
                          f"{np.mean(firsts):.3f}, but the exact expected discounted return is {exact:.3f}")


# --------------------------------------------------------------------------- Exercise 5
@check(points=2, timeout=120)
def q_learning_learns_q_star(student: Student, rng: np.random.Generator) -> None:
    """q_learning_table on random MDPs (time in the observation) reaches the exact q* (backward induction)."""
    # 1. deterministic transitions and rewards: with alpha = 0.5 the table converges exactly
    det = _deterministic_mdp(rng, n_states=4, n_actions=2)
    env = FiniteMDPEnv(FiniteMDP(det.transitions, det.rewards, 3, terminal=det.terminal), time_in_obs=True)
    q_star, seen = env.q_star(), env.reachable()
    got = _table("q_learning_table", student.call("q_learning_table", tabular_env(env), 2000, 0.5, 1.0, 1.0,
                                                  int(rng.integers(1e6))), q_star.shape)
    err = np.where(seen[:, None], np.abs(got - q_star), 0.0)
    if not within(err, 1e-3):
        obs, a = divmod(int(np.argmax(np.where(np.isnan(err), np.inf, err))), q_star.shape[1])
        t, s = env.decode(obs)
        raise CheckFailed(f"deterministic random MDP, 2000 episodes, alpha=0.5, epsilon=1: Q should equal q* "
                          f"exactly, but at t={t}, s={s}, a={a} Q = {got[obs, a]:.4f} and q* = {q_star[obs, a]:.4f}")
    # 2. only the seed decides: 20 episodes twice with the same seed, global random states scrambled
    seed = int(rng.integers(1e6))
    runs = [_table("q_learning_table", student.call("q_learning_table", tabular_env(env), 20, 0.5, 1.0, 1.0,
                                                    _seed_code(rng, seed)), q_star.shape) for _ in range(2)]
    if not np.array_equal(runs[0], runs[1]):
        raise CheckFailed("two runs of 20 episodes with the same seed gave different tables: draw every random "
                          "choice from np.random.default_rng(seed), not from np.random or random")
    # 3. stochastic transitions: close to q* on average over the reachable pairs
    base = random_mdp(3, 2, 3, rng)
    env = FiniteMDPEnv(FiniteMDP(0.5 * base.transitions + 0.5 / 3, base.rewards, 3), time_in_obs=True)
    q_star, seen = env.q_star(), env.reachable()
    got = _table("q_learning_table", student.call("q_learning_table", tabular_env(env), 6000, 0.05, 1.0, 1.0,
                                                  int(rng.integers(1e6))), q_star.shape)
    err = float(np.abs(got - q_star)[seen].mean())
    if not err <= 0.2:
        raise CheckFailed(f"stochastic random MDP, 6000 episodes, alpha=0.05, epsilon=1: mean |Q - q*| over "
                          f"the reachable pairs was {err:.3f}; a correct Q-learning loop gets about 0.06")
