"""Tabular value learning: Q-learning, Sarsa, Monte Carlo, n-step Sarsa (Gualtieri 2021, App. A.2-A.3).

Every learner works on any gymnasium environment with ``Discrete``
observation and action spaces, explores with epsilon-greedy (Eq. A.5) and
keeps a table ``Q[obs, action]``. Each is written as one loop, top to
bottom, so that it reads like Algorithms A.1-A.3:

* :func:`q_learning` -- Alg. A.1, target ``r + gamma * max_a' Q(s', a')``;
* :func:`sarsa` -- Alg. A.2, target ``r + gamma * Q(s', a')`` with ``a'`` the
  next action the epsilon-greedy policy actually takes;
* :func:`monte_carlo` -- Alg. A.3, every-visit averages of observed returns;
* :func:`n_step_sarsa` -- Eq. A.6, ``n`` rewards and then ``Q(s', a')``.

Conventions shared by all learners:

* ``alpha`` (step size) and ``epsilon`` (exploration rate) are numbers or
  callables of the 0-based episode index (a decay schedule, the
  ``Decrement`` lines of the algorithms); both must stay in [0, 1].
* ``n_episodes`` is at most :data:`MAX_EPISODES` (more would run for days);
  0 episodes return the initial table.
* ``terminated`` ends bootstrapping (the next state is worth 0);
  ``truncated`` (a time limit) and reaching ``max_steps`` end the episode but
  still bootstrap from the next state, as gymnasium intends.
* ``seed`` seeds one ``numpy.random.Generator`` that makes every choice
  (exploration, ties in argmax, which are broken uniformly at random) and the
  environment's first ``reset``, so a seed fixes the whole run.
* Each returns a :class:`LearningResult` with ``.q`` of shape
  ``(n_obs, n_actions)`` and ``.returns``, the undiscounted return of every
  training episode.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Union

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from pptutor.checks import accepts, check_fields, finite_array, finite_float, function, int_array, nonneg_int, \
    positive_int, probability
from pptutor.checks import seed as seed_check

#: most episodes one call may run (10^7 episodes of a small MDP already take hours in Python)
MAX_EPISODES = 10_000_000
#: most steps per episode
MAX_STEPS = 10_000_000

Schedule = Union[float, Callable[[int], float]]


@accepts("a table of any size", q="shape")
@dataclass
class LearningResult:
    """Outcome of a tabular learner: the table ``q`` and per-episode ``returns`` and ``lengths``."""

    q: np.ndarray
    returns: np.ndarray
    lengths: np.ndarray

    def __post_init__(self) -> None:
        check_fields(self, q=(None, None), returns=(None,), skip=("lengths",))
        finite_array("q", self.q, min_rows=1)
        lengths = int_array("lengths", self.lengths, (None,), 0)
        if len(lengths) != len(self.returns):
            raise ValueError(f"lengths and returns must have one entry per episode, got {len(lengths)} "
                             f"and {len(self.returns)}")


# --- validation ---------------------------------------------------------------
def discrete_sizes(env: gym.Env) -> tuple[int, int]:
    """``(n_obs, n_actions)`` of an env with ``Discrete`` spaces; ``ValueError`` naming ``env`` otherwise."""
    obs_space = getattr(env, "observation_space", None)
    act_space = getattr(env, "action_space", None)
    for name, sp in (("observation_space", obs_space), ("action_space", act_space)):
        if not isinstance(sp, spaces.Discrete):
            raise ValueError(f"env.{name} must be gymnasium.spaces.Discrete, got {type(sp).__name__}")
        if int(sp.start) != 0:
            raise ValueError(f"env.{name} must start at 0, starts at {int(sp.start)}")
    return int(obs_space.n), int(act_space.n)


def _schedule(value: Schedule, name: str, low: float, high: float) -> Callable[[int], float]:
    """Turn a number or callable into a checked function of the episode index."""
    if callable(value):
        return lambda i: finite_float(f"{name} (schedule value at episode {i})", value(i), low, high)
    constant = finite_float(name, value, low, high)
    return lambda i: constant


def _setup(env, n_episodes, alpha, epsilon, gamma, q_init, seed, max_steps):
    n_obs, n_act = discrete_sizes(env)
    nonneg_int("n_episodes", n_episodes, MAX_EPISODES)
    positive_int("max_steps", max_steps, MAX_STEPS)
    alpha_at = _schedule(alpha, "alpha", 0.0, 1.0)
    eps_at = _schedule(epsilon, "epsilon", 0.0, 1.0)
    gamma = probability("gamma", gamma)
    q0 = finite_array("q_init", q_init)
    if q0.shape not in ((), (n_obs, n_act)):
        raise ValueError(f"q_init must be a finite number or an {(n_obs, n_act)} array, got shape {q0.shape}")
    q = np.broadcast_to(q0, (n_obs, n_act)).astype(float)
    rng = _rng_from_seed(seed)
    env_seed = int(rng.integers(2**31 - 1))
    return q, rng, env_seed, alpha_at, eps_at, gamma


def _rng_from_seed(seed) -> np.random.Generator:
    """A generator from a non-negative int ``seed``; ``None`` draws fresh entropy (not reproducible)."""
    return np.random.default_rng(None if seed is None else seed_check("seed", seed))


def _generator(rng) -> np.random.Generator:
    """``rng`` itself; a seed is refused here, since a fresh generator per call would repeat its draws."""
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
    return rng


def _q_row(q_row) -> np.ndarray:
    return finite_array("q_row", q_row, (None,), min_rows=1)


# --- policies -----------------------------------------------------------------
def _greedy(row: list, rng: np.random.Generator) -> int:
    """Index of a maximum of the list of floats ``row``, ties broken uniformly at random with ``rng``."""
    top = max(row)                            # plain floats: faster than numpy for a handful of actions
    best = [i for i, x in enumerate(row) if x == top]
    return best[0] if len(best) == 1 else best[int(rng.integers(len(best)))]


def greedy_action(q_row: np.ndarray, rng: np.random.Generator) -> int:
    """An action maximizing ``q_row``, ties broken uniformly at random with ``rng``."""
    row = _q_row(q_row)
    _generator(rng)
    return _greedy(row.tolist(), rng)


def epsilon_greedy_probs(q_row, epsilon: float) -> np.ndarray:
    """Action probabilities of Eq. A.5: ``epsilon / |A|`` each, plus ``1 - epsilon`` shared by the argmax set."""
    q_row = _q_row(q_row)
    epsilon = probability("epsilon", epsilon)
    best = q_row == q_row.max()
    return epsilon / q_row.size + (1.0 - epsilon) * best / best.sum()


def epsilon_greedy(q_row, epsilon: float, rng: np.random.Generator) -> int:
    """Sample an action from the epsilon-greedy policy of Eq. A.5.

    With probability ``epsilon`` a uniformly random action, otherwise an
    argmax of ``q_row`` (ties broken uniformly at random), so the greedy
    action has probability ``1 - epsilon + epsilon / |A|``.
    """
    q_row = _q_row(q_row)
    epsilon = probability("epsilon", epsilon)
    _generator(rng)
    return _explore(q_row, epsilon, rng)


def _explore(q_row: np.ndarray, epsilon: float, rng: np.random.Generator) -> int:
    """:func:`epsilon_greedy` without argument checks, for the learners' inner loops."""
    if epsilon > 0 and rng.random() < epsilon:
        return int(rng.integers(q_row.size))
    return _greedy(q_row.tolist(), rng)


def _q_table(q, shape=None) -> np.ndarray:
    table = finite_array("q", q, shape if shape is not None else (None, None), min_rows=1)
    if table.shape[1] == 0:
        raise ValueError(f"q must have at least one action column, got shape {table.shape}")
    return table


@accepts("a table of any size", q="shape")
def greedy_policy(q) -> np.ndarray:
    """``(n_obs, n_actions)`` probabilities of the greedy policy of ``q`` (uniform over tied argmax)."""
    q = _q_table(q)
    best = q == q.max(axis=1, keepdims=True)
    return best / best.sum(axis=1, keepdims=True)


@accepts("a table of any size", q="shape")
def epsilon_greedy_policy(q, epsilon: float) -> np.ndarray:
    """``(n_obs, n_actions)`` probabilities of the epsilon-greedy policy of ``q``, Eq. A.5 row by row."""
    q = _q_table(q)
    epsilon = probability("epsilon", epsilon)
    return epsilon / q.shape[1] + (1.0 - epsilon) * greedy_policy(q)


def greedy_return(env: gym.Env, q, seed: int | None = None, n_episodes: int = 1,
                  max_steps: int = 10_000) -> float:
    """Mean undiscounted return of the greedy policy of ``q`` over ``n_episodes`` episodes of ``env``."""
    n_obs, n_act = discrete_sizes(env)
    rows = _q_table(q, (n_obs, n_act)).tolist()
    n_episodes = positive_int("n_episodes", n_episodes, MAX_EPISODES)
    max_steps = positive_int("max_steps", max_steps, MAX_STEPS)
    rng = _rng_from_seed(seed)
    obs, _ = env.reset(seed=int(rng.integers(2**31 - 1)))
    total = 0.0
    for episode in range(n_episodes):
        if episode > 0:
            obs, _ = env.reset()
        for _ in range(max_steps):
            obs, reward, terminated, truncated, _ = env.step(_greedy(rows[obs], rng))
            total += reward
            if terminated or truncated:
                break
    return total / n_episodes


# --- learners -----------------------------------------------------------------
@accepts("0 episodes return the initial table", n_episodes="zero")
def q_learning(env: gym.Env, n_episodes: int, alpha: Schedule, epsilon: Schedule, gamma: float = 1.0,
               q_init=0.0, seed: int | None = None, max_steps: int = 10_000) -> LearningResult:
    """One-step Q-learning (Alg. A.1): off-policy, target ``r + gamma * max_a' Q(s', a')``."""
    q, rng, env_seed, alpha_at, eps_at, gamma = _setup(env, n_episodes, alpha, epsilon, gamma,
                                                       q_init, seed, max_steps)
    returns, lengths = np.zeros(n_episodes), np.zeros(n_episodes, dtype=int)
    for episode in range(n_episodes):
        eps, lr = eps_at(episode), alpha_at(episode)
        obs, _ = env.reset(seed=env_seed if episode == 0 else None)
        for t in range(max_steps):
            action = _explore(q[obs], eps, rng)
            next_obs, reward, terminated, truncated, _ = env.step(action)
            target = reward + (0.0 if terminated else gamma * q[next_obs].max())
            q[obs, action] += lr * (target - q[obs, action])
            returns[episode] += reward
            obs = next_obs
            if terminated or truncated:
                break
        lengths[episode] = t + 1
    return LearningResult(q, returns, lengths)


@accepts("0 episodes return the initial table", n_episodes="zero")
def sarsa(env: gym.Env, n_episodes: int, alpha: Schedule, epsilon: Schedule, gamma: float = 1.0,
          q_init=0.0, seed: int | None = None, max_steps: int = 10_000) -> LearningResult:
    """One-step Sarsa (Alg. A.2): on-policy, target ``r + gamma * Q(s', a')`` with ``a'`` the action taken next."""
    q, rng, env_seed, alpha_at, eps_at, gamma = _setup(env, n_episodes, alpha, epsilon, gamma,
                                                       q_init, seed, max_steps)
    returns, lengths = np.zeros(n_episodes), np.zeros(n_episodes, dtype=int)
    for episode in range(n_episodes):
        eps, lr = eps_at(episode), alpha_at(episode)
        obs, _ = env.reset(seed=env_seed if episode == 0 else None)
        action = _explore(q[obs], eps, rng)
        for t in range(max_steps):
            next_obs, reward, terminated, truncated, _ = env.step(action)
            if terminated:
                target = reward
            else:
                next_action = _explore(q[next_obs], eps, rng)
                target = reward + gamma * q[next_obs, next_action]
            q[obs, action] += lr * (target - q[obs, action])
            returns[episode] += reward
            if terminated or truncated:
                break
            obs, action = next_obs, next_action
        lengths[episode] = t + 1
    return LearningResult(q, returns, lengths)


@accepts("0 episodes return the initial table", n_episodes="zero")
def monte_carlo(env: gym.Env, n_episodes: int, alpha: Schedule, epsilon: Schedule, gamma: float = 1.0,
                q_init=0.0, seed: int | None = None, max_steps: int = 10_000) -> LearningResult:
    """Every-visit Monte Carlo control (Alg. A.3).

    Plays a whole episode with epsilon-greedy, then walks it backwards,
    ``g <- r_t + gamma * g``, and sets ``Q(s_t, a_t)`` to the average of all
    returns observed after ``(s_t, a_t)`` so far (counts ``C`` and sums ``U``
    of Alg. A.3). ``alpha`` is validated but not used: the step size is
    ``1 / C(s, a)``, which is what averaging means. Pairs never visited keep
    ``q_init``. A truncated episode contributes its truncated returns.
    """
    q, rng, env_seed, alpha_at, eps_at, gamma = _setup(env, n_episodes, alpha, epsilon, gamma,
                                                       q_init, seed, max_steps)
    counts = np.zeros_like(q)
    sums = np.zeros_like(q)
    returns, lengths = np.zeros(n_episodes), np.zeros(n_episodes, dtype=int)
    for episode in range(n_episodes):
        eps = eps_at(episode)
        alpha_at(episode)                       # validated for a uniform interface; unused
        obs, _ = env.reset(seed=env_seed if episode == 0 else None)
        visited, rewards = [], []
        for t in range(max_steps):
            action = _explore(q[obs], eps, rng)
            next_obs, reward, terminated, truncated, _ = env.step(action)
            visited.append((obs, action))
            rewards.append(reward)
            obs = next_obs
            if terminated or truncated:
                break
        g = 0.0
        for (s, a), r in zip(reversed(visited), reversed(rewards)):
            g = r + gamma * g
            counts[s, a] += 1
            sums[s, a] += g
            q[s, a] = sums[s, a] / counts[s, a]
        returns[episode] = sum(rewards)
        lengths[episode] = len(rewards)
    return LearningResult(q, returns, lengths)


@accepts("0 episodes return the initial table", n_episodes="zero")
def n_step_sarsa(env: gym.Env, n: int, n_episodes: int, alpha: Schedule, epsilon: Schedule,
                 gamma: float = 1.0, q_init=0.0, seed: int | None = None,
                 max_steps: int = 10_000) -> LearningResult:
    """n-step Sarsa (Eq. A.6): target ``r_{tau+1} + ... + gamma^(n-1) r_{tau+n} + gamma^n Q(s_{tau+n}, a_{tau+n})``.

    The update of step ``tau`` waits until ``n`` more rewards are known (or
    the episode ended). ``n = 1`` is exactly :func:`sarsa`; ``n`` at least the
    episode length gives constant-step-size Monte Carlo.
    """
    n = positive_int("n", n, MAX_STEPS)  # beyond max_steps every update waits for the episode's end
    q, rng, env_seed, alpha_at, eps_at, gamma = _setup(env, n_episodes, alpha, epsilon, gamma,
                                                       q_init, seed, max_steps)
    returns, lengths = np.zeros(n_episodes), np.zeros(n_episodes, dtype=int)
    for episode in range(n_episodes):
        eps, lr = eps_at(episode), alpha_at(episode)
        obs, _ = env.reset(seed=env_seed if episode == 0 else None)
        states, actions, rewards = [obs], [_explore(q[obs], eps, rng)], [0.0]
        end, bootstrap_at_end, t = np.inf, False, 0    # end = T, the episode length once known
        while True:
            if t < end:
                next_obs, reward, terminated, truncated, _ = env.step(actions[t])
                states.append(next_obs)
                rewards.append(reward)
                if terminated or truncated or t + 1 >= max_steps:
                    end, bootstrap_at_end = t + 1, not terminated
                if not terminated:
                    actions.append(_explore(q[next_obs], eps, rng))
            tau = t - n + 1                             # the step whose estimate is updated now
            if tau >= 0:
                last = int(min(tau + n, end))
                g = sum(gamma ** (i - tau - 1) * rewards[i] for i in range(tau + 1, last + 1))
                if tau + n < end or bootstrap_at_end:
                    g += gamma ** (last - tau) * q[states[last], actions[last]]
                q[states[tau], actions[tau]] += lr * (g - q[states[tau], actions[tau]])
            if tau == end - 1:
                break
            t += 1
        returns[episode] = sum(rewards)
        lengths[episode] = int(end)
    return LearningResult(q, returns, lengths)
