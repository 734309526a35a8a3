"""A small gridworld as a FiniteMDP, for learning curves of tabular RL (Gualtieri 2021, App. A.3).

The world is drawn as text, one string per row:

* ``.`` free cell, ``#`` wall (not a state), ``S`` start, ``G`` goal
  (terminal), ``X`` pit (terminal, pays ``pit_reward`` on entry), a digit
  ``1``-``9``: a treasure (terminal, pays that many points on entry).

Actions are 0 up, 1 right, 2 down, 3 left. A move into a wall or off the
grid leaves the agent in place. With probability ``slip`` the agent moves
in one of the two perpendicular directions instead (half each). Every step
pays ``step_reward`` (default -1, so the return counts steps to the goal);
entering a pit pays ``pit_reward`` instead. Episodes last at most
``horizon`` steps; the time limit is hidden from the agent
(``FiniteMDPEnv(..., time_in_obs=False)``), so the target of learning is the
stationary :func:`~pptutor.rl.finite_mdp.value_iteration` solution.

The default layout is a short "cliff": the shortest path runs along a row
of pits, which separates on-policy Sarsa (which learns a safer detour while
it explores) from off-policy Q-learning (which learns the edge).
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from pptutor.checks import finite_array, finite_float, probability
from pptutor.rl.finite_mdp import FiniteMDP
from pptutor.rl.mdp_env import FiniteMDPEnv

#: Default layout: 4 x 7 with a cliff of pits between start and goal.
CLIFF = (".......", ".......", ".......", "SXXXXXG")

#: (row, col) change of each action: up, right, down, left.
MOVES = np.array([[-1, 0], [0, 1], [1, 0], [0, -1]])
ACTION_NAMES = ["up", "right", "down", "left"]
ARROWS = ["\u2191", "\u2192", "\u2193", "\u2190"]
_TERMINAL = "GX123456789"

#: Two treasures: 1 point two steps away, 9 points behind a long wall.
TREASURES = ("1.S......", "#######..", "9........")


class GridWorld:
    """A text-drawn gridworld and its FiniteMDP (see the module docstring for the rules)."""

    def __init__(self, layout: Sequence[str] = CLIFF, slip: float = 0.0, step_reward: float = -1.0,
                 pit_reward: float = -20.0, horizon: int = 100) -> None:
        rows = list(layout) if isinstance(layout, (list, tuple)) else None
        if rows is None or not all(isinstance(r, str) for r in rows):
            raise ValueError(f"layout must be a list or tuple of strings (one per row), got {layout!r}")
        if not rows or len({len(r) for r in rows}) != 1 or len(rows[0]) == 0:
            raise ValueError("layout must be a non-empty list of equally long strings")
        chars = set("".join(rows))
        allowed = set(".#SGX123456789")
        if not chars <= allowed:
            raise ValueError(f"layout may only contain '.#SGX' and digits, found {sorted(chars - allowed)}")
        if "".join(rows).count("S") != 1 or not chars & set("G123456789"):
            raise ValueError("layout needs exactly one 'S' and at least one 'G' or treasure digit")
        slip = probability("slip", slip)
        step_reward, pit_reward = finite_float("step_reward", step_reward), finite_float("pit_reward", pit_reward)
        self.layout = rows
        self.shape = (len(rows), len(rows[0]))
        self.slip = float(slip)
        self.cells = [(r, c) for r in range(self.shape[0]) for c in range(self.shape[1]) if rows[r][c] != "#"]
        self.index = {cell: i for i, cell in enumerate(self.cells)}
        n = len(self.cells)
        kind = [rows[r][c] for r, c in self.cells]
        T = np.zeros((n, 4, n))
        R = np.zeros((n, 4, n))
        for s, (r, c) in enumerate(self.cells):
            if kind[s] in _TERMINAL:
                T[s, :, s] = 1.0                       # absorbing
                continue
            for a in range(4):
                side = [(a + 1) % 4, (a + 3) % 4]
                for move, p in [(a, 1.0 - slip), (side[0], slip / 2), (side[1], slip / 2)]:
                    if p == 0:
                        continue
                    s2 = self._move(r, c, move)
                    T[s, a, s2] += p
                    k2 = kind[s2]
                    R[s, a, s2] = pit_reward if k2 == "X" else float(k2) if k2.isdigit() else step_reward
        start = kind.index("S")
        initial = np.eye(n)[start]
        terminal = [i for i, k in enumerate(kind) if k in _TERMINAL]
        self.start = start
        self.goals = [i for i, k in enumerate(kind) if k == "G"]
        self.pits = [i for i, k in enumerate(kind) if k == "X"]
        self.mdp = FiniteMDP(T, R, horizon, initial=initial, terminal=terminal,
                             state_names=[f"({r},{c})" for r, c in self.cells], action_names=ACTION_NAMES)

    def _move(self, r: int, c: int, a: int) -> int:
        r2, c2 = r + MOVES[a][0], c + MOVES[a][1]
        if 0 <= r2 < self.shape[0] and 0 <= c2 < self.shape[1] and self.layout[r2][c2] != "#":
            return self.index[(r2, c2)]
        return self.index[(r, c)]

    @property
    def n_states(self) -> int:
        """Number of non-wall cells."""
        return len(self.cells)

    def env(self) -> FiniteMDPEnv:
        """A gymnasium env of this world; observation = cell index, time limit hidden."""
        return FiniteMDPEnv(self.mdp, time_in_obs=False)

    def grid_values(self, values) -> np.ndarray:
        """Per-state ``values`` laid out as a ``shape`` float array, NaN on walls (for pictures)."""
        values = finite_array("values", values)
        if values.shape != (self.n_states,):
            raise ValueError(f"values must have shape ({self.n_states},), got {values.shape}")
        out = np.full(self.shape, np.nan)
        for s, (r, c) in enumerate(self.cells):
            out[r, c] = values[s]
        return out

    def policy_arrows(self, q) -> list[str]:
        """One text row per grid row: the greedy action's arrow, ``G``/``X`` at terminals, ``#`` at walls."""
        q = finite_array("q", q)
        if q.shape != (self.n_states, 4):
            raise ValueError(f"q must have shape ({self.n_states}, 4), got {q.shape}")
        lines = []
        for r in range(self.shape[0]):
            row = ""
            for c in range(self.shape[1]):
                ch = self.layout[r][c]
                row += ch if ch in "#" + _TERMINAL else ARROWS[int(np.argmax(q[self.index[(r, c)]]))]
            lines.append(row)
        return lines
