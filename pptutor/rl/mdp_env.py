"""A FiniteMDP as a gymnasium environment (Gualtieri 2021, App. A.1).

:class:`FiniteMDPEnv` samples ``s_1 ~ I``, then ``s' ~ T(s, a, .)`` and pays
``r = R(s, a, s')`` at each step, with ``Discrete`` observation and action
spaces so that the tabular learners of :mod:`pptutor.rl.tabular` apply.

Time in the observation (``time_in_obs=True``, the default): the observation
is the index ``t * n_states + s`` of the pair (step, state), and one extra
index ``horizon * n_states`` stands for "the process has ended" -- App. A.1's
remark that termination of a finite-horizon process is itself a state. The
episode *terminates* after ``horizon`` steps or on entering a terminal state,
and the optimal values of this environment are exactly the time-indexed
:func:`~pptutor.rl.finite_mdp.backward_induction` values.

Time hidden (``time_in_obs=False``): the observation is ``s`` and the horizon is
a time limit (``truncated=True``), so learners bootstrap through it and aim at
the stationary :func:`~pptutor.rl.finite_mdp.value_iteration` values.
"""
from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from pptutor.checks import boolean, finite_array, integer, nonneg_int, probability
from pptutor.rl.finite_mdp import FiniteMDP, backward_induction, value_iteration


class FiniteMDPEnv(gym.Env):
    """gymnasium view of a :class:`FiniteMDP`; see the module docstring for how time enters."""

    metadata = {"render_modes": []}

    def __init__(self, mdp: FiniteMDP, time_in_obs: bool = True) -> None:
        if not isinstance(mdp, FiniteMDP):
            raise TypeError(f"mdp must be a FiniteMDP, got {type(mdp).__name__}")
        self.mdp = mdp
        self.time_in_obs = boolean("time_in_obs", time_in_obs)
        n_s, H = mdp.n_states, mdp.horizon
        self.n_obs = H * n_s + 1 if self.time_in_obs else n_s
        self.observation_space = spaces.Discrete(self.n_obs)
        self.action_space = spaces.Discrete(mdp.n_actions)
        self._cum = np.cumsum(mdp.transitions, axis=2)
        self._cum[..., -1] = 2.0                      # u < 1 always lands inside the row
        self._cum_init = np.cumsum(mdp.initial)
        self._cum_init[-1] = 2.0
        self._rewards = mdp.rewards.tolist()
        self._terminal = mdp.terminal.tolist()
        self._n_states, self._n_actions, self._horizon = n_s, mdp.n_actions, H
        self._s = 0
        self._t = 0

    # --- observation encoding -------------------------------------------------
    def encode(self, t: int, s: int) -> int:
        """Observation index of state ``s`` (in [0, n_states)) at step ``t`` >= 0 (0-based)."""
        t, s = nonneg_int("t", t), integer("s", s, 0, self._n_states - 1)
        return self._encode(t, s)

    def _encode(self, t: int, s: int) -> int:
        if not self.time_in_obs:
            return int(s)
        if t >= self._horizon:
            return self._horizon * self._n_states
        return int(t * self._n_states + s)

    def decode(self, obs: int) -> tuple[int, int]:
        """``(t, s)`` of an observation index; ``(horizon, -1)`` for the end index, ``(-1, s)`` if time is hidden."""
        obs = integer("obs", obs, 0, self.n_obs - 1)
        if not self.time_in_obs:
            return -1, obs
        t, s = divmod(obs, self.mdp.n_states)
        return (t, s) if t < self.mdp.horizon else (self.mdp.horizon, -1)

    # --- gymnasium API --------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._s = int(self._cum_init.searchsorted(self.np_random.random(), side="right"))
        self._t = 0
        return self._encode(0, self._s), {"state": self._s, "t": 0}

    def step(self, action):
        try:
            a = int(action)
        except (TypeError, ValueError):
            a = -1
        if a != action or not 0 <= a < self._n_actions:
            raise ValueError(f"action must be an int in [0, {self._n_actions}), got {action!r}")
        s_next = int(self._cum[self._s, a].searchsorted(self.np_random.random(), side="right"))
        reward = self._rewards[self._s][a][s_next]
        self._s, self._t = s_next, self._t + 1
        at_end = self._t >= self._horizon
        terminated = self._terminal[s_next] or (at_end and self.time_in_obs)
        truncated = at_end and not terminated
        return self._encode(self._t, s_next), reward, terminated, truncated, {"state": s_next, "t": self._t}

    # --- exact answers --------------------------------------------------------
    def q_star(self, gamma: float = 1.0) -> np.ndarray:
        """Exact optimal action values indexed like this env's observations, ``(n_obs, n_actions)``."""
        if self.time_in_obs:
            q = backward_induction(self.mdp, gamma)
            return np.vstack([q.reshape(-1, self.mdp.n_actions), np.zeros((1, self.mdp.n_actions))])
        return value_iteration(self.mdp, gamma)

    def reachable(self) -> np.ndarray:
        """Boolean mask of observations that can occur before the episode ends (non-terminal, reached with p > 0)."""
        n_s, H = self.mdp.n_states, self.mdp.horizon
        reach = np.zeros((H, n_s), dtype=bool)
        reach[0] = self.mdp.initial > 0
        can_go = self.mdp.transitions.max(axis=1) > 0          # (s, s')
        for t in range(1, H):
            prev = reach[t - 1] & ~self.mdp.terminal
            reach[t] = can_go[prev].any(axis=0)
        reach[:, self.mdp.terminal] = False
        if self.time_in_obs:
            return np.concatenate([reach.ravel(), [False]])
        return reach.any(axis=0)

    def q_values(self, policy: np.ndarray, gamma: float = 1.0) -> np.ndarray:
        """Exact action values ``q_pi(obs, a)`` of a stochastic ``policy`` (Eq. A.2), indexed like the observations.

        ``policy`` is an ``(n_obs, n_actions)`` array of action probabilities.
        ``q_pi(obs, a)`` is the expected (discounted) sum of rewards from taking
        ``a`` and following ``policy`` afterwards; with time hidden, ``policy`` is
        applied at every step and the values are those of the first step.
        """
        mdp = self.mdp
        pi = finite_array("policy", policy, (self.n_obs, mdp.n_actions))
        if np.any(pi < 0) or not np.allclose(pi.sum(1), 1):
            raise ValueError(f"policy must be an {(self.n_obs, mdp.n_actions)} array of probability rows")
        gamma = probability("gamma", gamma)
        r_bar = mdp.expected_reward()
        q = np.zeros((mdp.horizon, mdp.n_states, mdp.n_actions))
        v = np.zeros(mdp.n_states)
        for t in reversed(range(mdp.horizon)):
            rows = pi[t * mdp.n_states:(t + 1) * mdp.n_states] if self.time_in_obs else pi
            q[t] = r_bar + gamma * mdp.transitions @ v
            q[t][mdp.terminal] = 0.0
            v = (rows * q[t]).sum(axis=1)
        if self.time_in_obs:
            return np.vstack([q.reshape(-1, mdp.n_actions), np.zeros((1, mdp.n_actions))])
        return q[0]

    def expected_return(self, policy: np.ndarray, gamma: float = 1.0) -> float:
        """Exact expected (discounted) return from the start of a stochastic ``policy``.

        ``policy`` is an ``(n_obs, n_actions)`` array of action probabilities.
        With time in the observation the policy may depend on ``t``; without,
        it is applied at every step up to the horizon.
        """
        q = self.q_values(policy, gamma)
        pi = np.asarray(policy, dtype=float)
        first = q[:self.mdp.n_states] * pi[:self.mdp.n_states]      # t = 0 rows (the same rows when time is hidden)
        return float(self.mdp.initial @ first.sum(axis=1))
