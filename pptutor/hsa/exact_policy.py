"""The exact return of a policy that sees only HSA observations, over every initial layout (Gualtieri 2021, Sec. 5.3.1).

Theorem 5.2 says the standard sensor loses nothing: some policy over its
observations is optimal. For the faulty sensor of Fig. 5.7 (left) the
theorem's argument fails, which by itself does not say how much a policy over
faulty observations must lose. This module answers that for small grids by
computation instead of proof:

* :func:`initial_layouts` lists every initial layout of ``n`` pegs and ``n``
  disks on an ``m``-grid (distinct cells, no peg in the hand);
* :func:`policy_returns` plays a deterministic policy from every layout at
  once; the policy gets nothing but what the agent would see, the 24-bit
  observation code (G_p, G_d, G_e of the 8 octants), the level, the step and
  the holding bit;
* :func:`exact_policy_return` averages the returns over all layouts. The
  optimum of the ground MDP is ``n`` on every layout (``t_max = 2 n`` leaves
  time for one grasp and one place per peg), so a policy whose exact mean is
  ``n`` proves that the best achievable return over those observations is the
  optimum itself.
* :func:`sampled_policy_return` does the same on random layouts, for grids
  whose layouts are too many to list;
* :func:`two_peg_policy` is such a policy for ``n = 2``, written by hand.
"""
from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations
from math import comb
from typing import Callable

import numpy as np

from pptutor.checks import (bool_array, check_fields, finite_float, function, int_array, integer, nonneg_int,
                            one_of, positive_int)
from pptutor.checks import seed as seed_check
from pptutor.hsa.pegs_grid import MAX_BATCH, grid_side, _layout_arrays, sample_initial_states, validate_grid
from pptutor.hsa.pegs_grid import _step_batch
from pptutor.hsa.abstraction import VARIANTS, _grid_contents, _observation_codes, cell_of_morton

#: ``policy(codes, level, t, holding) -> octants``: (B,) observation codes and holding bits in, (B,) octants out.
ObservationPolicy = Callable[[np.ndarray, int, int, np.ndarray], np.ndarray]

MAX_LAYOUTS = 20_000_000  # above this the enumeration would not fit comfortably in memory
#: deepest 0-based sense level a policy is asked about: log2(MAX_M) - 1
MAX_LEVEL = 6


def n_initial_layouts(m: int, n: int) -> int:
    """``C(m^3, n) C(m^3 - n, n)``: the number of ways to put n pegs and then n disks on distinct cells."""
    validate_grid(m, n)
    cells = int(m) ** 3
    return comb(cells, int(n)) * comb(cells - int(n), int(n))


def initial_layouts(m: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Every initial layout: ``(pegs, disks)``, two (K, n) int arrays, sorted within each row."""
    validate_grid(m, n)
    if n_initial_layouts(m, n) > MAX_LAYOUTS:
        raise ValueError(f"m={m}, n={n} has {n_initial_layouts(m, n):,} initial layouts, more than "
                         f"{MAX_LAYOUTS:,}; use a smaller grid")
    sets = np.array(list(combinations(range(int(m) ** 3), int(n))), dtype=np.int64)
    i, j = np.meshgrid(np.arange(len(sets)), np.arange(len(sets)), indexing="ij")
    pegs, disks = sets[i.ravel()], sets[j.ravel()]
    apart = ~(pegs[:, :, None] == disks[:, None, :]).any(axis=(1, 2))
    return pegs[apart], disks[apart]


def policy_returns(policy: ObservationPolicy, pegs, disks, m: int, variant: str = "standard") -> np.ndarray:
    """(K,) returns of ``policy`` played from each layout, seeing the ``variant`` sensor's observations."""
    function("policy", policy)
    one_of("variant", variant, ("standard", "faulty"))
    m = grid_side(m)
    pegs, disks = _layout_arrays(pegs, disks, m)
    L = validate_grid(m, pegs.shape[1])
    B = len(pegs)
    total = np.zeros(B)
    for t in range(2 * pegs.shape[1]):
        grid = _grid_contents(pegs, disks, m, faulty=variant == "faulty")
        prefix = np.zeros(B, dtype=np.int64)
        for level in range(L):
            codes = _observation_codes(grid, prefix, level)
            octant = int_array("policy's octants", policy(codes, level, t, grid.holding), (B,), 0, 7)
            prefix = (prefix << 3) | octant
        pegs, reward = _step_batch(pegs, disks, cell_of_morton(m)[prefix], m)
        total += reward
    return total


@dataclass
class PolicyReturn:
    """Result of :func:`exact_policy_return`."""

    m: int
    n: int
    variant: str
    n_layouts: int          # initial layouts played (every one, or a sample)
    mean_return: float      # exact mean over them (the initial distribution is uniform)
    n_below_optimum: int    # layouts where the policy earns less than n

    def __post_init__(self) -> None:
        check_fields(self)
        validate_grid(self.m, self.n)
        one_of("variant", self.variant, VARIANTS)
        positive_int("n_layouts", self.n_layouts, MAX_LAYOUTS)
        # a return is the number of pegs left on disks: 0 .. n
        finite_float("mean_return", self.mean_return, 0.0, self.n)
        nonneg_int("n_below_optimum", self.n_below_optimum, self.n_layouts)
        # layouts at the optimum earn n, the others at most n - 1
        k, below = self.n_layouts, self.n_below_optimum
        low, high = self.n * (k - below) / k, self.n - below / k
        if not low - 1e-9 <= self.mean_return <= high + 1e-9:
            raise ValueError(f"mean_return {self.mean_return:g} does not fit n_below_optimum={below} of "
                             f"n_layouts={k} (it must lie in [{low:g}, {high:g}])")

    @property
    def reaches_optimum(self) -> bool:
        """True when the policy earns the optimum n from every initial layout."""
        return self.n_below_optimum == 0


def exact_policy_return(policy: ObservationPolicy, m: int, n: int, variant: str = "standard",
                        chunk: int = 500_000) -> PolicyReturn:
    """Play ``policy`` from every initial layout of (m, n) and report its exact mean return."""
    function("policy", policy)
    chunk = positive_int("chunk", chunk, MAX_LAYOUTS)
    pegs, disks = initial_layouts(m, n)
    below, total = 0, 0.0
    for start in range(0, len(pegs), chunk):
        r = policy_returns(policy, pegs[start:start + chunk], disks[start:start + chunk], m, variant)
        below += int((r < n - 1e-9).sum())
        total += float(r.sum())
    return PolicyReturn(m=int(m), n=int(n), variant=variant, n_layouts=len(pegs), mean_return=total / len(pegs),
                        n_below_optimum=below)


def sampled_policy_return(policy: ObservationPolicy, m: int, n: int, n_layouts: int, seed: int,
                          variant: str = "standard") -> PolicyReturn:
    """Like :func:`exact_policy_return`, on ``n_layouts`` random initial layouts (for grids too big to list)."""
    function("policy", policy)
    n_layouts = positive_int("n_layouts", n_layouts, MAX_BATCH)
    pegs, disks = sample_initial_states(np.random.default_rng(seed_check("seed", seed)), n_layouts, m, n)
    r = policy_returns(policy, pegs, disks, m, variant)
    return PolicyReturn(m=int(m), n=int(n), variant=variant, n_layouts=n_layouts, mean_return=float(r.mean()),
                        n_below_optimum=int((r < n - 1e-9).sum()))


def octant_flags(codes) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The grids G_p, G_d, G_e of observation codes as (B,) 8-bit masks (bit a: octant a)."""
    codes = int_array("codes", codes, (None,), 0, 2 ** 24 - 1)
    if codes.size == 0:
        raise ValueError("codes must hold at least one observation code, got none")
    return codes & 0xFF, (codes >> 8) & 0xFF, (codes >> 16) & 0xFF


_LOWEST_BIT = np.array([0] + [(x & -x).bit_length() - 1 for x in range(1, 256)], dtype=np.int64)


def first_octant(*preferences: np.ndarray) -> np.ndarray:
    """Per row, the lowest octant in the first of the (B,) 8-bit ``preferences`` masks that is not empty; else 0."""
    if not preferences:
        raise ValueError("preferences must hold at least one (B,) mask, got none")
    preferences = [int_array(f"preferences[{i}]", p, (None,), 0, 255) for i, p in enumerate(preferences)]
    if len({p.shape for p in preferences}) > 1:
        raise ValueError(f"preferences must all have one shape (B,), got {[p.shape for p in preferences]}")
    return _first_octant(*preferences)


def _first_octant(*preferences: np.ndarray) -> np.ndarray:
    choice = _LOWEST_BIT[preferences[-1]]
    for mask in reversed(preferences[:-1]):
        choice = np.where(mask != 0, _LOWEST_BIT[mask], choice)
    return choice


def two_peg_policy(codes, level: int, t: int, holding) -> np.ndarray:
    """A policy over observations that earns the optimum 2 with n = 2, with the standard or the faulty sensor.

    It never needs to tell a placed peg from a loose one, because it arranges
    never to have to:

    * empty hand: go to an octant that shows a peg and no disk; if there is
      none, to one that shows a peg (a loose peg can only hide behind a disk
      flag if the octant holds a disk too);
    * holding, before anything is placed (t < 2): go to an octant that shows a
      peg *and* a disk, else to one that shows a disk; so the first peg lands
      on the disk that shares the most levels of octants with the other peg;
    * holding later: go to an octant that shows a disk and no peg, else to one
      that shows a disk.

    Why the empty-hand rule then finds the loose peg: at the level where the
    placed pair and the loose peg part, the free disk has already parted from
    the loose peg (the first placement chose the disk that stays with it
    longest), so the loose peg's octant shows a peg and no disk.
    """
    p, d, e = octant_flags(codes)
    integer("level", level, 0, MAX_LEVEL)
    t = integer("t", t, 0, 3)  # n = 2: t_max = 4 overt steps
    holding = bool_array("holding", holding, p.shape)
    if t < 2:
        held = _first_octant(p & d, d, e & ~p & 0xFF)           # before any placement: next to the loose peg
    else:
        held = _first_octant(d & ~p & 0xFF, d, e & ~p & 0xFF)   # later: the disk that shows no peg
    empty = _first_octant(p & ~d & 0xFF, p, e & ~p & 0xFF)
    return np.where(holding, held, empty)
