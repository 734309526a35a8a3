"""The sense-move-effect MDP of tabular pegs on disks as a gymnasium environment (Gualtieri 2021, Sec. 5.3.1).

One overt step of the ground MDP becomes L sense decisions (Def 5.4): the
first L - 1 only move the attention to an octant (reward 0), the L-th also
executes ``move-effect`` at the cell now in focus and earns the ground
reward. The observation depends on ``variant`` (see
:mod:`pptutor.hsa.abstraction`):

* standard / faulty: ``[level, t, h, code]`` with ``code`` the 24-bit packing of
  (G_p, G_d, G_e) (:func:`~pptutor.hsa.abstraction.unpack_grids` decodes it);
* lookahead: ``[level, t, h, c_0, ..., c_7]``, the 3-bit code of each octant action;
* deictic: ``[t, h, c_0, ..., c_{m^3-1}]``, one code per cell action (L = 1).
"""
from __future__ import annotations

import gymnasium as gym
import numpy as np

from pptutor.envs._args import reset_args
from pptutor.envs.pegs_tabular import PegsOnDisksEnv
from pptutor.hsa.pegs_grid import as_action, cell_index, validate_grid
from pptutor.hsa.abstraction import (cell_codes, check_variant, n_levels, octant_codes, octant_summaries,
                                     pack_grids, refine_focus, grid_contents)


class SenseMoveEffectEnv(gym.Env):
    """Pegs on disks seen through the sense-move-effect abstraction with standard HSA constraints."""

    metadata = {"render_modes": []}

    def __init__(self, m: int = 8, n: int = 1, variant: str = "standard"):
        validate_grid(m, n)
        self.variant = check_variant(variant)
        self.ground = PegsOnDisksEnv(m, n)
        self.m, self.n, self.t_max = int(m), int(n), 2 * int(n)
        self.L = n_levels(m, variant)
        if variant == "deictic":
            self.action_space = gym.spaces.Discrete(self.m ** 3)
            self.observation_space = gym.spaces.MultiDiscrete([self.t_max + 1, 2] + [8] * self.m ** 3)
        else:
            self.action_space = gym.spaces.Discrete(8)
            tail = [8] * 8 if variant == "lookahead" else [2 ** 24]
            self.observation_space = gym.spaces.MultiDiscrete([self.L, self.t_max + 1, 2] + tail)
        self.level = 0
        self.focus = np.zeros(3, dtype=np.int64)

    # --------------------------------------------------------------- helpers
    def _scene(self):
        return grid_contents(self.ground.pegs[None], self.ground.disks[None], self.m,
                           faulty=self.variant == "faulty")

    def summaries(self) -> np.ndarray:
        """(8, 3) bools [G_p, G_d, G_e] of the octants now in view (standard HSA sensor)."""
        return octant_summaries(self._scene(), self.focus[None], self.level)[0]

    def _obs(self) -> np.ndarray:
        scene = self._scene()
        t, h = self.ground.t, int(scene.holding[0])
        if self.variant == "deictic":
            return np.concatenate([[t, h], cell_codes(scene)[0]]).astype(np.int64)
        summ = octant_summaries(scene, self.focus[None], self.level)
        tail = octant_codes(summ)[0] if self.variant == "lookahead" else pack_grids(summ)
        return np.concatenate([[self.level, t, h], np.ravel(tail)]).astype(np.int64)

    # ------------------------------------------------------------ gym API
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        reset_args(seed, options)
        super().reset(seed=seed)
        self.ground.reset(seed=int(self.np_random.integers(2 ** 31)))
        self.level, self.focus = 0, np.zeros(3, dtype=np.int64)
        return self._obs(), {}

    def set_state(self, pegs, disks, t: int = 0) -> None:
        """Put the ground state (pegs, disks, t) in place, with the attention reset to level 0."""
        self.ground.set_state(pegs, disks, t)
        self.level, self.focus = 0, np.zeros(3, dtype=np.int64)

    def step(self, action):
        action = as_action(action, int(self.action_space.n))
        if self.ground.t >= self.t_max:
            raise RuntimeError("episode is over; call reset()")
        if self.variant == "deictic":
            cell = int(action)
        else:
            self.focus = refine_focus(self.focus, self.level, int(action), self.m)
            if self.level < self.L - 1:
                self.level += 1
                return self._obs(), 0.0, False, False, {}
            cell = int(cell_index(self.focus, self.m))
        _, reward, terminated, _, _ = self.ground.step(cell)
        self.level, self.focus = 0, np.zeros(3, dtype=np.int64)
        return self._obs(), float(reward), bool(terminated), False, {"cell": cell}
