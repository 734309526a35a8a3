"""From a POMDP to an (approximate) MDP by remembering history (Gualtieri 2021, App. A.4, Def. A.2, Eq. A.9).

When the agent sees an observation ``o`` instead of the state ``s``, the
observation alone need not be Markov. Eq. A.9 restores the Markov property
by making the whole history ``(o_1, ..., o_t, a_1, ..., a_{t-1})`` the state;
in practice one keeps only the last ``k`` steps.

* :class:`PartialObservation` hides the state of a Discrete env behind a
  deterministic observation map ``o = labels[s]`` (a POMDP with a
  deterministic ``O``).
* :class:`HistoryWrapper` makes the observation the tuple
  ``(o_{t-k}, a_{t-k}, ..., o_{t-1}, a_{t-1}, o_t)``, encoded as one
  ``Discrete`` index so that tabular learners apply. Slots before the start
  of the episode hold a "nothing yet" symbol. ``k = 0`` is the bare
  observation.
* :func:`cue_memory_pomdp` is the smallest example where memory matters: a
  cue shown at the first step must be acted on one step later, when the
  observation is blank. With ``k = 0`` no policy beats an expected return
  of 0; with ``k >= 1`` the optimum, 1, is reachable.
"""
from __future__ import annotations

import math
from collections import deque

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from pptutor.checks import accepts, finite_float, instance, int_array, integer, nonneg_int
from pptutor.rl.finite_mdp import FiniteMDP
from pptutor.rl.mdp_env import FiniteMDPEnv
from pptutor.rl.tabular import discrete_sizes


class PartialObservation(gym.ObservationWrapper):
    """Show ``labels[obs]`` instead of ``obs``: a POMDP with a deterministic observation function."""

    def __init__(self, env: gym.Env, labels) -> None:
        instance("env", env, gym.Env, "gymnasium.Env")
        super().__init__(env)
        n_obs, _ = discrete_sizes(env)
        lab = int_array("labels", labels, None, 0)
        if lab.shape != (n_obs,):
            raise ValueError(f"labels must be {n_obs} non-negative ints (one per underlying observation), "
                             f"got shape {lab.shape}")
        self.labels = lab.astype(int)
        self.observation_space = spaces.Discrete(int(lab.max()) + 1)

    def observation(self, observation):
        return int(self.labels[int(observation)])


@accepts("k = 0 is the bare observation (documented)", k="zero")
class HistoryWrapper(gym.Wrapper):
    """Observation = the last ``k`` (observation, action) pairs and the current observation (Eq. A.9, truncated).

    The tuple is encoded in mixed radix: the current observation has
    ``n_obs`` values; each remembered observation ``n_obs + 1`` and each
    remembered action ``n_actions + 1`` values (the extra value is "before the
    episode started"). The space has ``n_obs * ((n_obs + 1) * (n_actions + 1)) ** k``
    elements. :meth:`decode` turns an index back into the tuple.
    """

    def __init__(self, env: gym.Env, k: int) -> None:
        instance("env", env, gym.Env, "gymnasium.Env")
        super().__init__(env)
        n_obs, n_act = discrete_sizes(env)
        k = nonneg_int("k", k)
        k_max = int((62 * math.log(2) - math.log(n_obs)) / math.log((n_obs + 1) * (n_act + 1)))
        if k > k_max:
            raise ValueError(f"k must be at most {k_max} here: the history space "
                             f"n_obs * ((n_obs + 1) * (n_actions + 1))**k would exceed 2**62 elements, got {k}")
        self.k, self._n_obs, self._n_act = int(k), n_obs, n_act
        self._pair = (n_obs + 1) * (n_act + 1)
        self.observation_space = spaces.Discrete(n_obs * self._pair ** self.k)
        self._past: deque[tuple[int, int]] = deque(maxlen=max(self.k, 1))
        self._obs = 0

    def _encode(self) -> int:
        code = 0
        past = [(self._n_obs, self._n_act)] * (self.k - len(self._past)) + list(self._past)
        for o, a in past[-self.k:] if self.k else []:
            code = code * self._pair + o * (self._n_act + 1) + a
        return code * self._n_obs + self._obs

    def decode(self, index: int) -> tuple:
        """``(o_{t-k}, a_{t-k}, ..., o_t)`` of an index, with ``None`` for slots before the episode began."""
        index = integer("index", index, 0, int(self.observation_space.n) - 1)
        current = index % self._n_obs
        index //= self._n_obs
        pairs = []
        for _ in range(self.k):
            index, pa = divmod(index, self._pair)
            o, a = divmod(pa, self._n_act + 1)
            pairs.append((None if o == self._n_obs else o, None if a == self._n_act else a))
        flat = [x for pair in reversed(pairs) for x in pair]
        return tuple(flat) + (current,)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        self._past.clear()
        self._obs = int(obs)
        return self._encode(), info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        if self.k:
            self._past.append((self._obs, int(action)))
        self._obs = int(obs)
        return self._encode(), reward, terminated, truncated, info


def cue_memory_pomdp(wrong_reward: float = -1.0) -> tuple[FiniteMDP, np.ndarray]:
    """A two-step POMDP where the first observation is a cue that must be remembered.

    States: 0 "cue L", 1 "cue R" (start, equally likely), 2 "wait after L",
    3 "wait after R", 4 "done" (terminal). Actions: 0 "left", 1 "right".
    Step 1 pays nothing whatever the action; step 2 pays +1 for the action that
    matches the cue and ``wrong_reward`` otherwise. Observations (the returned
    ``labels``): 0 "cue L", 1 "cue R", 2 "blank" (both wait states), 3 "done".
    Best memoryless expected return: ``max(0, (1 + wrong_reward) / 2)``
    (0 by default); with one step of memory: 1.
    """
    wrong_reward = finite_float("wrong_reward", wrong_reward)
    T = np.zeros((5, 2, 5))
    R = np.zeros((5, 2, 5))
    T[0, :, 2] = 1.0
    T[1, :, 3] = 1.0
    T[2, :, 4] = 1.0
    T[3, :, 4] = 1.0
    T[4, :, 4] = 1.0
    R[2, 0, 4], R[2, 1, 4] = 1.0, wrong_reward
    R[3, 1, 4], R[3, 0, 4] = 1.0, wrong_reward
    mdp = FiniteMDP(T, R, horizon=2, initial=[0.5, 0.5, 0, 0, 0], terminal=[4],
                    state_names=["cue L", "cue R", "wait L", "wait R", "done"],
                    action_names=["left", "right"])
    return mdp, np.array([0, 1, 2, 2, 3])


@accepts("k = 0 is the memoryless case the example contrasts", k="zero")
def cue_memory_env(k: int, wrong_reward: float = -1.0) -> gym.Env:
    """The :func:`cue_memory_pomdp` as a gymnasium env seen through a history of ``k`` steps."""
    mdp, labels = cue_memory_pomdp(wrong_reward)
    return HistoryWrapper(PartialObservation(FiniteMDPEnv(mdp, time_in_obs=False), labels), k)
