"""Q*-irrelevance of the sense-move-effect abstraction, checked exactly (Gualtieri 2021, Def 5.5, Thm 5.2).

Following the proof of Theorem 5.2, the ground MDP is given the HSA actions:
its state is (pegs, disks, t, level, focus) and its actions are the 8
octants. It is deterministic and finite, so Q* follows by backward induction
over the overt steps:

* ``W_t(s, c)`` = reward of ``move-effect`` at cell ``c`` plus ``V_{t+1}`` of the result,
* at level ``l`` with focus cube ``F``, ``Q*(s, a) = max`` of ``W_t(s, c)`` over the
  cells ``c`` of octant ``a`` of ``F`` (sense steps earn nothing and the agent can
  still reach any cell of the octant), and ``V_t(s) = max_c W_t(s, c)``.

Disks never move, so the computation runs one disk layout at a time over all
peg layouts. :func:`check_q_irrelevance` then groups the ground states by
their abstract observation and reports any group whose Q* rows differ.
Only states reachable from the initial distribution are compared unless
``reachable_only=False`` (the theorem's proof uses that all pegs start unplaced).
"""
from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations
from math import comb

import numpy as np

from pptutor.checks import boolean, check_fields, integer, one_of, positive_int
from pptutor.checks import seed as seed_check
from pptutor.hsa.pegs_grid import _cell_coords, _step_batch, grid_side, validate_grid, validate_layout
from pptutor.hsa.abstraction import VARIANTS, _grid_contents, _observation_codes, cell_of_morton


@dataclass
class IrrelevanceReport:
    """Result of :func:`check_q_irrelevance`."""

    m: int
    n: int
    variant: str
    n_disk_layouts: int
    n_states: int            # ground states (with level and focus) compared
    n_observations: int      # distinct abstract observations among them
    n_conflicting: int       # observations whose ground states disagree on Q*
    counterexample: dict | None  # two ground states with one observation and different Q*

    def __post_init__(self) -> None:
        check_fields(self)
        grid_side(self.m)
        L = validate_grid(self.m, self.n)
        one_of("variant", self.variant, VARIANTS)
        cells = self.m ** 3
        positive_int("n_disk_layouts", self.n_disk_layouts, comb(cells, self.n))
        # every disk layout, peg layout (pegs anywhere or in the hand), step, level and focus prefix
        most = self.n_disk_layouts * comb(cells + 1, self.n) * 2 * self.n * (8 ** L - 1) // 7
        positive_int("n_states", self.n_states, most)
        positive_int("n_observations", self.n_observations)
        if self.n_observations > self.n_states:
            raise ValueError(f"n_observations ({self.n_observations}) cannot exceed n_states ({self.n_states})")
        integer("n_conflicting", self.n_conflicting, 0)
        if self.n_conflicting > self.n_observations:
            raise ValueError(f"n_conflicting ({self.n_conflicting}) cannot exceed n_observations "
                             f"({self.n_observations})")

    @property
    def holds(self) -> bool:
        """True when every observation determines Q* for every action."""
        return self.n_conflicting == 0


def peg_layouts(m: int, n: int) -> np.ndarray:
    """All sorted n-tuples of distinct peg locations (cells and the hand ``m**3``): (K, n) ints."""
    m = grid_side(m)
    validate_grid(m, n)
    if comb(m ** 3 + 1, n) > MAX_TABLE_ENTRIES:
        raise ValueError(f"m={m}, n={n} has {comb(m ** 3 + 1, n):,} peg layouts, more than "
                         f"{MAX_TABLE_ENTRIES:,}; use a smaller grid")
    return np.array(list(combinations(range(m ** 3 + 1), n)), dtype=np.int64).reshape(-1, n)


class _LayoutIndex:
    """Dense index of sorted peg layouts, key = sum p_i (M+1)^i."""

    def __init__(self, layouts: np.ndarray, m: int):
        self.base = m ** 3 + 1
        self.weights = self.base ** np.arange(layouts.shape[1])
        self.lookup = np.full(self.base ** layouts.shape[1], -1, dtype=np.int64)
        self.lookup[layouts @ self.weights] = np.arange(len(layouts))

    def __call__(self, pegs: np.ndarray) -> np.ndarray:
        return self.lookup[np.sort(pegs, axis=1) @ self.weights]


MAX_TABLE_ENTRIES = 20_000_000  # K peg layouts x m**3 cells x t_max: about 1 GB of working memory


def _check_size(m: int, n: int) -> None:
    """ValueError if the exact tables of (m, n) would not fit in memory (see :data:`MAX_TABLE_ENTRIES`)."""
    entries = comb(int(m) ** 3 + 1, int(n)) * int(m) ** 3 * 2 * int(n)
    if entries > MAX_TABLE_ENTRIES:
        raise ValueError(f"exact Q* for m={m}, n={n} needs {entries:,} table entries per disk layout, more than "
                         f"{MAX_TABLE_ENTRIES:,}; use a smaller grid (m=2 or 4, or m=8 with n=1)")


def ground_q_tables(m: int, n: int, disks) -> tuple[np.ndarray, list[np.ndarray], list[np.ndarray]]:
    """Exact ground values for one disk layout.

    Returns ``(layouts, Q, reachable)``: ``layouts`` (K, n) peg layouts;
    ``Q[t][l]`` of shape (K, 8**l, 8) the Q* rows at level ``l`` for every focus prefix
    (see :func:`q_star`); ``reachable[t]`` a (K,) bool mask of layouts reachable at step t.
    """
    L = validate_grid(m, n)
    _check_size(m, n)
    _, disks = validate_layout(np.arange(n), disks, m, n)
    disks = np.sort(disks.reshape(1, n), axis=1)
    M, T = m ** 3, 2 * n
    layouts = peg_layouts(m, n)
    K = len(layouts)
    index = _LayoutIndex(layouts, m)
    cells = np.tile(np.arange(M), K)
    rep = np.repeat(layouts, M, axis=0)
    nxt_pegs, reward = _step_batch(rep, np.broadcast_to(disks, (len(rep), n)), cells, m)
    nxt = index(nxt_pegs).reshape(K, M)
    reward = reward.reshape(K, M)
    reach = [~np.isin(layouts, np.append(disks, M)).any(axis=1)]
    for t in range(T - 1):
        mask = np.zeros(K, dtype=bool)
        mask[np.unique(nxt[reach[t]])] = True
        reach.append(mask)
    V = np.zeros(K)
    Q: list[list[np.ndarray]] = [[] for _ in range(T)]
    order = cell_of_morton(m)
    for t in range(T - 1, -1, -1):
        W = (reward + V[nxt])[:, order]          # (K, 8**L) in octant-path order
        Q[t] = [W.reshape(K, 8 ** (level + 1), 8 ** (L - 1 - level)).max(axis=2).reshape(K, 8 ** level, 8)
                for level in range(L)]
        V = W.max(axis=1)
    return layouts, Q, reach


def q_star(m: int, n: int, pegs, disks, t: int, level: int, prefix: int = 0) -> np.ndarray:
    """Exact Q* (8,) of one ground state; ``prefix`` is the focus as packed octant choices.

    ``t`` in 0 .. 2n - 1 (steps taken), ``level`` in 0 .. log2(m) - 1 and ``prefix`` in
    0 .. 8**level - 1 (the ``level`` octant choices made so far, 3 bits each, first choice highest).
    """
    L = validate_grid(m, n)
    pegs, _ = validate_layout(pegs, disks, m, n)
    t, level = integer("t", t, 0, 2 * n - 1), integer("level", level, 0, L - 1)
    prefix = integer("prefix", prefix, 0, 8 ** level - 1)
    layouts, Q, _ = ground_q_tables(m, n, disks)
    k = _LayoutIndex(layouts, m)(pegs.reshape(1, n))[0]
    return Q[int(t)][int(level)][k, int(prefix)].copy()


def _disk_layouts(m: int, n: int, max_layouts: int | None, rng: np.random.Generator) -> np.ndarray:
    all_layouts = np.array(list(combinations(range(m ** 3), n)), dtype=np.int64)
    if max_layouts is None or max_layouts >= len(all_layouts):
        return all_layouts
    return all_layouts[np.sort(rng.choice(len(all_layouts), max_layouts, replace=False))]


def check_q_irrelevance(m: int = 4, n: int = 1, variant: str = "standard", reachable_only: bool = True,
                        max_disk_layouts: int | None = None, seed: int = 0) -> IrrelevanceReport:
    """Group exact ground Q* rows by abstract observation (standard or faulty sensor) and compare.

    Every disk layout is used unless ``max_disk_layouts`` caps them (a random
    subset drawn with ``seed``); every peg layout, step, level and focus is used.
    """
    one_of("variant", variant, ("standard", "faulty"))
    m = grid_side(m)
    validate_grid(m, n)
    _check_size(m, n)
    reachable_only = boolean("reachable_only", reachable_only)
    if max_disk_layouts is not None:
        max_disk_layouts = positive_int("max_disk_layouts", max_disk_layouts)
    disk_sets = _disk_layouts(m, n, max_disk_layouts, np.random.default_rng(seed_check("seed", seed)))
    # one representative (key, Q* row, state) per observation seen so far; merged layout by layout
    seen_keys = np.zeros(0, dtype=np.int64)
    seen_rows = np.zeros((0, 8), dtype=np.int8)
    seen_where = np.zeros((0, 5), dtype=np.int64)
    conflicting: set[int] = set()
    example, n_states = None, 0
    for di, disks in enumerate(disk_sets):
        keys, rows, where = _layout_entries(m, n, disks, di, variant, reachable_only)
        n_states += len(keys)
        uniq, first, inv = np.unique(keys, return_index=True, return_inverse=True)
        pos = np.searchsorted(seen_keys, uniq)
        known = pos < len(seen_keys)
        known[known] = seen_keys[pos[known]] == uniq[known]
        ref_rows, ref_where = rows[first].copy(), where[first].copy()
        ref_rows[known], ref_where[known] = seen_rows[pos[known]], seen_where[pos[known]]
        differs = (rows != ref_rows[inv]).any(axis=1)
        if differs.any():
            conflicting.update(uniq[np.unique(inv[differs])].tolist())
            if example is None:
                j = int(np.flatnonzero(differs)[0])
                example = {"states": [_describe(w, disk_sets, m, n) for w in (ref_where[inv[j]], where[j])],
                           "q_star": [ref_rows[inv[j]].astype(int).tolist(), rows[j].astype(int).tolist()],
                           "observation": decode_key(int(keys[j]), m, n)}
        new = ~known
        seen_keys = np.concatenate([seen_keys, uniq[new]])
        order = np.argsort(seen_keys, kind="stable")
        seen_keys = seen_keys[order]
        seen_rows = np.concatenate([seen_rows, ref_rows[new]])[order]
        seen_where = np.concatenate([seen_where, ref_where[new]])[order]
    return IrrelevanceReport(m=m, n=n, variant=variant, n_disk_layouts=len(disk_sets), n_states=n_states,
                             n_observations=len(seen_keys), n_conflicting=len(conflicting),
                             counterexample=example)


def _layout_entries(m, n, disks, di, variant, reachable_only):
    """Observation keys, exact Q* rows and state descriptors of all states of one disk layout."""
    L, T = int(np.log2(m)), 2 * n
    layouts, Q, reach = ground_q_tables(m, n, disks)
    keys, rows, where = [], [], []
    for t in range(T):
        ks = np.flatnonzero(reach[t]) if reachable_only else np.arange(len(layouts))
        for level in range(L):
            prefixes = np.arange(8 ** level)
            kk = np.repeat(ks, len(prefixes))
            pp = np.tile(prefixes, len(ks))
            scene = _grid_contents(layouts[kk], np.broadcast_to(disks, (len(kk), n)), m,
                                faulty=variant == "faulty")
            code = _observation_codes(scene, pp, level)
            keys.append(((code * 2 + scene.holding) * T + t) * L + level)
            rows.append(np.rint(Q[t][level][kk, pp]).astype(np.int8))
            where.append(np.stack([np.full(len(kk), di), kk, np.full(len(kk), t),
                                   np.full(len(kk), level), pp], axis=1))
    return np.concatenate(keys), np.concatenate(rows), np.concatenate(where)


def decode_key(key: int, m: int, n: int) -> dict:
    """The observation (level, t, h, G_p, G_d, G_e) behind an observation key, as plain data."""
    m = grid_side(m)
    L, T = validate_grid(m, n), 2 * n
    key = integer("key", key, 0, 2 ** 25 * T * L - 1)
    level, key = key % L, key // L
    t, key = key % T, key // T
    h, code = key % 2, key // 2
    bits = [[(code >> (8 * g + a)) & 1 for a in range(8)] for g in range(3)]
    return {"level": level, "t": t, "h": h, "G_p": bits[0], "G_d": bits[1], "G_e": bits[2]}


def _describe(w: np.ndarray, disk_sets: np.ndarray, m: int, n: int) -> dict:
    """A ground state as plain data: pegs, disks, t, level and focus corner."""
    di, k, t, level, prefix = (int(v) for v in w)
    pegs = peg_layouts(m, n)[k]
    L = int(np.log2(m))
    focus = _cell_coords(cell_of_morton(m)[prefix << (3 * (L - level))], m) if level else np.zeros(3, int)
    return {"pegs": pegs.tolist(), "disks": disk_sets[di].tolist(), "t": t, "level": level,
            "focus": [int(v) for v in focus]}
