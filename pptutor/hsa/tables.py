"""Dense value tables for tabular HSA agents on pegs on disks (Gualtieri 2021, Sec. 5.3.1).

Every decision of every variant is reduced to integer *keys*: one flat index
into a float array of action values per available action. The learner then
only gathers ``values[keys]``, picks a column and remembers the chosen key;
no Python dictionaries or tuples are built per step.

* standard / faulty: the observation code (24 bits of G_p, G_d, G_e) goes
  through a lookup array of 2**24 int32 (lazily paged by the OS, so only the
  codes ever seen cost memory) to a compact id; (id, level, t, h) then maps to
  a row of 8 action values, created on first sight with the optimistic value.
* lookahead: a dense (h, level, t, octant code) array, 2 L t_max 8 values.
* deictic: a dense (h, t, cell code) array, 2 t_max 8 values.
"""
from __future__ import annotations

import numpy as np

from pptutor.checks import integer, positive_int
from pptutor.hsa.pegs_grid import MAX_M, validate_grid
from pptutor.hsa.abstraction import GridContents, _cell_codes, _observation_codes, check_variant, n_levels

#: longest episode (overt steps) :func:`optimistic_values` takes: t_max = 2 n <= m**3 cells
MAX_T_MAX = MAX_M ** 3


def optimistic_values(t_max: int) -> np.ndarray:
    """Initial value for a decision in overt step t = 0 .. t_max-1: ceil((t_max - t) / 2).

    It is the most reward the remaining steps can still earn (one +1 per grasp-place
    pair, a held peg needing one step), so it bounds Q* from above and no smaller
    bound is valid for every state: optimistic, yet as tight as possible.
    """
    t_max = positive_int("t_max", t_max, MAX_T_MAX)
    return np.ceil((t_max - np.arange(t_max)) / 2.0)


class ValueTable:
    """Action values of one HSA variant, addressed by integer keys (see module docstring)."""

    def __init__(self, m: int, n: int, variant: str = "standard"):
        check_variant(variant)
        validate_grid(m, n)
        self.m, self.n, self.variant = int(m), int(n), variant
        self.L, self.t_max = n_levels(m, variant), 2 * int(n)
        self.init = optimistic_values(self.t_max)
        self.n_actions = self.m ** 3 if variant == "deictic" else 8
        if variant in ("standard", "faulty"):
            self._cols = self.L * self.t_max * 2
            self._lut = np.zeros(2 ** 24, dtype=np.int32)      # code -> 1 + compact id (0: unseen)
            self._rows = np.zeros((1024, self._cols), dtype=np.int32)  # (id, col) -> 1 + row
            self.n_codes = 0
            # rows 0 .. t_max-1 are never-updated stand-ins for unseen observations at time t
            self._store = np.empty(8 * 4096)
            self._store[: 8 * self.t_max] = np.repeat(self.init, 8)
            self.values = self._store[: 8 * self.t_max]  # a view; grows with the store
            self.n_rows = self.t_max
        else:
            lead = (2, self.L, self.t_max) if variant == "lookahead" else (2, self.t_max)
            vals = np.broadcast_to(self.init[:, None], lead + (8,)) if variant == "deictic" else \
                np.broadcast_to(self.init[None, None, :, None], lead + (8,))
            self.values = np.array(vals, dtype=np.float64).reshape(-1)

    # ------------------------------------------------------------------ keys
    def keys(self, scene: GridContents, prefix: np.ndarray, level: int, t: int, create: bool = True) -> np.ndarray:
        """(B, n_actions) flat indices into :attr:`values` for the decision at (level, t).

        ``prefix`` (B,) is the focus as the octant choices made so far (see
        :func:`~pptutor.hsa.abstraction.observation_codes`); ignored for deictic.
        """
        h = scene.holding.astype(np.int64)
        if self.variant == "deictic":
            return (h * self.t_max + t)[:, None] * 8 + _cell_codes(scene)
        code = _observation_codes(scene, prefix, level)
        if self.variant == "lookahead":
            a = np.arange(8)
            octant = ((code[:, None] >> a) & 1) | (((code[:, None] >> (8 + a)) & 1) << 1) \
                | (((code[:, None] >> (16 + a)) & 1) << 2)
            return (((h * self.L + level) * self.t_max + t) * 8)[:, None] + octant
        rows = self._grid_rows(code, (level * self.t_max + t) * 2 + h, t, create)
        return rows[:, None] * 8 + np.arange(8)

    def _grid_rows(self, codes: np.ndarray, cols: np.ndarray, t: int, create: bool) -> np.ndarray:
        ids = self._lut[codes]
        if create and not ids.all():
            new = np.unique(codes[ids == 0])
            self._lut[new] = np.arange(self.n_codes + 1, self.n_codes + 1 + len(new), dtype=np.int32)
            self.n_codes += len(new)
            if self.n_codes > len(self._rows):
                grown = np.zeros((2 * self.n_codes, self._cols), dtype=np.int32)
                grown[: len(self._rows)] = self._rows
                self._rows = grown
            ids = self._lut[codes]
        seen = ids > 0
        rows = np.zeros(len(codes), dtype=np.int64)
        rows[seen] = self._rows[ids[seen] - 1, cols[seen]]
        if create and not (rows > 0).all():
            miss = rows == 0
            combo = np.unique((ids[miss] - 1).astype(np.int64) * self._cols + cols[miss])
            first = self.n_rows + 1
            self._rows[combo // self._cols, combo % self._cols] = np.arange(first, first + len(combo))
            self.n_rows += len(combo)
            need = 8 * self.n_rows
            if need > len(self._store):
                grown = np.empty(max(2 * len(self._store), need))
                grown[: len(self._store)] = self._store
                self._store = grown
            self._store[need - 8 * len(combo): need] = self.init[t]
            self.values = self._store[:need]
            rows = self._rows[ids - 1, cols].astype(np.int64)
        out = rows - 1
        out[rows == 0] = t  # unseen (evaluation only): the optimistic stand-in row
        return out

    # --------------------------------------------------------------- updates
    def update(self, keys: np.ndarray, targets: np.ndarray, alpha: float) -> None:
        """Move each keyed value a step ``alpha`` toward the mean of its targets in this batch."""
        keys, targets = keys.reshape(-1), targets.reshape(-1)
        uniq, inv = np.unique(keys, return_inverse=True)
        delta = targets - self.values[keys]
        self.values[uniq] += alpha * np.bincount(inv, delta) / np.bincount(inv)

    def lookup(self, code: int, level: int, t: int, h: int) -> np.ndarray | None:
        """Stored action values (8,) of one standard/faulty observation, or None if never seen."""
        if self.variant not in ("standard", "faulty"):
            raise ValueError(f"lookup is for the standard/faulty tables, not {self.variant!r}")
        code = integer("code", code, 0, 2 ** 24 - 1)
        level = integer("level", level, 0, self.L - 1)
        t = integer("t", t, 0, self.t_max - 1)
        h = integer("h", h, 0, 1)
        self.restore()
        gid = int(self._lut[int(code)])
        row = int(self._rows[gid - 1, (level * self.t_max + t) * 2 + h]) if gid else 0
        return self.values[8 * (row - 1): 8 * row].copy() if row else None

    @property
    def n_learned(self) -> int:
        """Number of stored state-action values (the dissertation's Q-table size)."""
        if self.variant in ("standard", "faulty"):
            return 8 * (self.n_rows - self.t_max)
        return int(self.values.size)

    def compact(self) -> None:
        """Drop the 2**24 lookup pages that are no longer needed after training (kept: codes, ids)."""
        if self.variant in ("standard", "faulty") and self._lut is not None:
            codes = np.flatnonzero(self._lut)
            self._codes, self._ids = codes, self._lut[codes].copy()
            self._lut = None

    def restore(self) -> None:
        """Rebuild the lookup array dropped by :meth:`compact`."""
        if self.variant in ("standard", "faulty") and self._lut is None:
            self._lut = np.zeros(2 ** 24, dtype=np.int32)
            self._lut[self._codes] = self._ids
