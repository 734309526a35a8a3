"""Tabular pegs on disks as a gymnasium environment: the ground MDP of Gualtieri 2021, Sec. 5.3.1.

The grid, its encoding and the batched dynamics live in :mod:`pptutor.hsa.pegs_grid`
(re-exported here, so ``from pptutor.envs.pegs_tabular import step_batch`` keeps working).
"""
from __future__ import annotations

import gymnasium as gym
import numpy as np

from pptutor.checks import integer
from pptutor.hsa.pegs_grid import (validate_grid, validate_layout, as_action, ground_state_count, hsa_state_bound, cell_index, cell_coords, sample_initial_states, step_batch, placed_mask)
from pptutor.envs._args import reset_args

__all__ = ["PegsOnDisksEnv", "validate_grid", "validate_layout", "as_action", "ground_state_count", "hsa_state_bound", "cell_index", "cell_coords", "sample_initial_states", "step_batch", "placed_mask"]


class PegsOnDisksEnv(gym.Env):
    """The ground MDP of Sec. 5.3.1 as a gymnasium environment.

    Observation: ``[sorted pegs..., sorted disks..., t]`` (ints; a peg equal to
    ``m**3`` is in the hand). Action: a flat cell index in ``0 .. m**3 - 1``.
    The episode terminates after ``t_max = 2 n`` steps.
    """

    metadata = {"render_modes": []}

    def __init__(self, m: int = 8, n: int = 1):
        validate_grid(m, n)
        self.m, self.n, self.t_max = int(m), int(n), 2 * int(n)
        cells = self.m ** 3
        self.action_space = gym.spaces.Discrete(cells)
        self.observation_space = gym.spaces.MultiDiscrete(
            [cells + 1] * self.n + [cells] * self.n + [self.t_max + 1])
        self.pegs = np.zeros(self.n, dtype=np.int64)
        self.disks = np.zeros(self.n, dtype=np.int64)
        self.t = 0

    def _obs(self) -> np.ndarray:
        return np.concatenate([np.sort(self.pegs), np.sort(self.disks), [self.t]]).astype(np.int64)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        reset_args(seed, options)
        super().reset(seed=seed)
        pegs, disks = sample_initial_states(self.np_random, 1, self.m, self.n)
        self.pegs, self.disks, self.t = pegs[0], disks[0], 0
        return self._obs(), {}

    def set_state(self, pegs, disks, t: int = 0) -> None:
        """Put the environment in a given state (for examples and tests)."""
        pegs, disks = validate_layout(pegs, disks, self.m, self.n)
        t = integer("t", t, 0, self.t_max)
        self.pegs, self.disks, self.t = pegs.copy(), disks.copy(), t

    def step(self, action):
        action = as_action(action, self.m ** 3)
        if self.t >= self.t_max:
            raise RuntimeError("episode is over; call reset()")
        pegs, r = step_batch(self.pegs[None], self.disks[None], np.array([action]), self.m)
        self.pegs = pegs[0]
        self.t += 1
        return self._obs(), float(r[0]), self.t >= self.t_max, False, {}
