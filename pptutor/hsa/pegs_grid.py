"""The ground pegs-on-disks problem on an m x m x m grid (Gualtieri 2021, Sec. 5.3.1, Fig 5.5, Eq 5.1).

An ``m x m x m`` grid holds ``n`` pegs and ``n`` disks. The robot has one
action, ``move-effect(x, y, z)``: it moves the hand to a cell and closes it
when the hand is empty (grasping a peg if one is there) or opens it when the
hand holds a peg (dropping the peg there unless the cell already holds one).
Placing a peg on a disk without a peg earns +1, lifting a peg off a disk
earns -1, everything else 0. An episode lasts ``t_max = 2 n`` overt steps,
exactly enough to grasp and place every peg once.

Encoding (used everywhere in :mod:`pptutor.hsa`): a cell is the flat index
``(x * m + y) * m + z`` of its integer coordinates; the special in-hand
location is the index ``m**3``. A state is ``(pegs, disks, t)`` with
``pegs`` and ``disks`` integer arrays of length ``n`` and ``t`` the number of
overt steps already taken. The batch functions below act on ``(B, n)``
arrays, so that thousands of episodes step at once. The gymnasium environment around
these functions is :class:`pptutor.envs.pegs_tabular.PegsOnDisksEnv`.
"""
from __future__ import annotations

from math import comb, log2

import numpy as np

from pptutor.checks import instance, int_array, integer, positive_int, power_of_two

#: largest grid side the batch helpers accept (they build arrays of m**3 cells: 128**3 = 2.1 M)
MAX_M = 128
#: most episodes one :func:`sample_initial_states` call lays out (each row may cost m**3 random keys)
MAX_BATCH = 1 << 16


def grid_side(m) -> int:
    """``m`` as an int grid side: a power of two in 2 .. :data:`MAX_M` (TypeError/ValueError naming ``m``)."""
    m = power_of_two("m", m, MAX_M)
    if m < 2:
        raise ValueError(f"m must be a power of two >= 2, got {m}")
    return m


def _layout_arrays(pegs, disks, m: int, rows: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Check a batch of layouts: ``pegs`` (B, n) in 0 .. m**3 (m**3 = in hand), ``disks`` (B, n) in 0 .. m**3 - 1.

    ``rows=False`` takes one layout (n,) as well as a batch. Returns both as int64 arrays.
    """
    cells = m ** 3
    shape = (None, None) if rows else None
    pegs = int_array("pegs", pegs, shape, 0, cells)
    disks = int_array("disks", disks, shape, 0, cells - 1)
    if not rows and (pegs.ndim not in (1, 2) or disks.ndim not in (1, 2)):
        raise ValueError(f"pegs and disks must be (n,) or (B, n) arrays, got shapes {pegs.shape} and {disks.shape}")
    if pegs.shape != disks.shape:
        raise ValueError(f"pegs and disks must have the same shape (B, n), got {pegs.shape} and {disks.shape}")
    if pegs.shape[-1] < 1 or (pegs.ndim == 2 and pegs.shape[0] < 1):
        raise ValueError(f"pegs must hold at least one layout of at least one peg, got shape {pegs.shape}")
    return pegs, disks


def validate_grid(m: int, n: int) -> int:
    """Check ``m`` (grid side, a power of two >= 2) and ``n`` (pegs = disks, >= 1); return L = log2(m)."""
    m, n = integer("m", m), integer("n", n)
    if m < 2 or m & (m - 1):
        raise ValueError(f"m must be a power of two >= 2, got {m}")
    n = positive_int("n", n)
    if 2 * n > m ** 3:
        raise ValueError(f"n={n} pegs and n disks need 2n <= m**3 = {m ** 3} distinct cells")
    return int(log2(m))


def _int_array(name: str, values) -> np.ndarray:
    """``values`` as a 1-D int64 array; TypeError/ValueError naming ``name`` if not whole numbers."""
    arr = np.asarray(values)
    if arr.dtype == bool or not (np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)):
        raise TypeError(f"{name} must hold integer cell indices, got {values!r}")
    if np.issubdtype(arr.dtype, np.floating) and not (np.isfinite(arr).all() and (arr == np.round(arr)).all()):
        raise ValueError(f"{name} must hold whole-number cell indices, got {values!r}")
    return arr.astype(np.int64).reshape(-1)


def validate_layout(pegs, disks, m: int, n: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Check one ground layout and return it as two int64 arrays of length n.

    ``pegs``: n distinct locations in 0 .. m**3 (``m**3`` = in the hand, at most one
    peg there); ``disks``: n distinct cells in 0 .. m**3 - 1. ``n`` defaults to
    ``len(pegs)``. Raises ValueError/TypeError naming the argument.
    """
    pegs, disks = _int_array("pegs", pegs), _int_array("disks", disks)
    if n is None and len(pegs) == 0:
        raise ValueError("pegs must hold at least one peg location, got none")
    n = len(pegs) if n is None else integer("n", n)
    validate_grid(m, n)
    cells = int(m) ** 3
    if pegs.shape != (n,) or disks.shape != (n,):
        raise ValueError(f"pegs and disks must each hold n={n} locations, got {len(pegs)} and {len(disks)}")
    if len(set(pegs.tolist())) != n or len(set(disks.tolist())) != n:
        raise ValueError("two pegs (or two disks) cannot share a location")
    if pegs.min() < 0 or pegs.max() > cells:
        raise ValueError(f"pegs must be cells 0..{cells - 1} or {cells} (in hand), got {pegs.tolist()}")
    if disks.min() < 0 or disks.max() >= cells:
        raise ValueError(f"disks must be cells 0..{cells - 1}, got {disks.tolist()}")
    return pegs, disks


def as_action(action, n_actions: int) -> int:
    """``action`` as an int in 0 .. n_actions - 1; TypeError/ValueError naming it otherwise."""
    if isinstance(action, np.ndarray) and action.shape == ():
        action = action[()]
    n_actions = positive_int("n_actions", n_actions, MAX_M ** 3)
    return integer("action", action, 0, n_actions - 1)


def ground_state_count(m: int, n: int) -> int:
    """Number of ground states, Eq 5.1: C(m^3+1, n) C(m^3, n) t_max, as an exact int."""
    validate_grid(m, n)
    cells = int(m) ** 3
    return comb(cells + 1, int(n)) * comb(cells, int(n)) * 2 * int(n)


def hsa_state_bound(m: int, n: int) -> int:
    """Upper bound on sense-move-effect states with standard HSA, Eq 5.2: 2^25 log2(m) t_max.

    2^24 choices of the three 8-bit grids (G_p, G_d, G_e), 2 holding bits, L = log2(m)
    levels and t_max = 2n overt steps.
    """
    L = validate_grid(m, n)
    return 2 ** 25 * L * 2 * int(n)


def cell_index(xyz, m: int) -> np.ndarray:
    """Flat cell index of integer coordinates ``xyz`` (..., 3) on an ``m``-grid."""
    m = grid_side(m)
    return _cell_index(int_array("xyz", xyz, (..., 3), 0, m - 1), m)


def _cell_index(xyz, m: int) -> np.ndarray:
    xyz = np.asarray(xyz, dtype=np.int64)
    return (xyz[..., 0] * m + xyz[..., 1]) * m + xyz[..., 2]


def cell_coords(index, m: int) -> np.ndarray:
    """Integer coordinates (..., 3) of flat cell ``index`` on an ``m``-grid (inverse of :func:`cell_index`)."""
    m = grid_side(m)
    return _cell_coords(int_array("index", index, None, 0, m ** 3 - 1), m)


def _cell_coords(index, m: int) -> np.ndarray:
    index = np.asarray(index, dtype=np.int64)
    return np.stack([index // (m * m), (index // m) % m, index % m], axis=-1)


def sample_initial_states(rng: np.random.Generator, batch: int, m: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    """``batch`` initial layouts: 2n distinct cells, the first n for pegs, the rest for disks.

    Returns ``(pegs, disks)``, int64 arrays of shape (batch, n). No peg starts on a
    disk or in the hand (Sec. 5.3.1).
    """
    m = grid_side(m)
    validate_grid(m, n)
    instance("rng", rng, np.random.Generator, "numpy.random.Generator")
    return _sample_initial_states(rng, positive_int("batch", batch, MAX_BATCH), m, n)


def _sample_initial_states(rng: np.random.Generator, batch: int, m: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    cells = m ** 3
    if cells <= 512 or 2 * n > cells // 4:
        keys = rng.random((batch, cells))
        # the 2n cells with the smallest keys, sorted: argpartition's order differs between numpy's CPU kernels
        chosen = np.sort(np.argpartition(keys, 2 * n - 1, axis=1)[:, : 2 * n], axis=1)
        chosen = np.take_along_axis(chosen, rng.permuted(np.tile(np.arange(2 * n), (batch, 1)), axis=1), 1)
    else:
        chosen = rng.integers(0, cells, size=(batch, 2 * n))
        while True:  # resample rows with a repeated cell (rare when 2n << m^3)
            s = np.sort(chosen, axis=1)
            bad = (s[:, 1:] == s[:, :-1]).any(axis=1)
            if not bad.any():
                break
            chosen[bad] = rng.integers(0, cells, size=(int(bad.sum()), 2 * n))
    chosen = chosen.astype(np.int64)
    return chosen[:, :n].copy(), chosen[:, n:].copy()


def step_batch(pegs: np.ndarray, disks: np.ndarray, cells: np.ndarray, m: int) -> tuple[np.ndarray, np.ndarray]:
    """One ``move-effect`` per episode: returns ``(new_pegs, rewards)`` without changing the inputs.

    ``pegs``/``disks`` are (B, n) cell indices (``m**3`` = in hand), ``cells`` the (B,)
    target cells. Empty hand over a peg: grasp it (-1 if it sat on a disk). Holding
    and the cell has no peg: drop it there (+1 if the cell holds a disk).
    """
    m = grid_side(m)
    pegs, disks = _layout_arrays(pegs, disks, m)
    cells = int_array("cells", cells, (pegs.shape[0],), 0, m ** 3 - 1)
    return _step_batch(pegs, disks, cells, m)


def _step_batch(pegs: np.ndarray, disks: np.ndarray, cells: np.ndarray, m: int) -> tuple[np.ndarray, np.ndarray]:
    hand = m ** 3
    pegs = np.array(pegs, dtype=np.int64, copy=True)
    cells = np.asarray(cells, dtype=np.int64)
    rows = np.arange(len(pegs))
    held = pegs == hand
    holding = held.any(axis=1)
    peg_here = pegs == cells[:, None]
    any_peg_here = peg_here.any(axis=1)
    disk_here = (np.asarray(disks) == cells[:, None]).any(axis=1)
    rewards = np.zeros(len(pegs))
    grasp = ~holding & any_peg_here
    gj = np.argmax(peg_here, axis=1)
    pegs[rows[grasp], gj[grasp]] = hand
    rewards[grasp & disk_here] = -1.0
    place = holding & ~any_peg_here
    hj = np.argmax(held, axis=1)
    pegs[rows[place], hj[place]] = cells[place]
    rewards[place & disk_here] = 1.0
    return pegs, rewards


def placed_mask(pegs: np.ndarray, disks: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Which pegs sit on a disk and which disks carry a peg: two (B, n) bool arrays."""
    pegs = int_array("pegs", pegs, (None, None), 0)
    disks = int_array("disks", disks, (None, None), 0)
    if pegs.shape != disks.shape or pegs.size == 0:
        raise ValueError(f"pegs and disks must have one non-empty shape (B, n), got {pegs.shape} and {disks.shape}")
    return _placed_mask(pegs, disks)


def _placed_mask(pegs: np.ndarray, disks: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    same = np.asarray(pegs)[:, :, None] == np.asarray(disks)[:, None, :]
    return same.any(axis=2), same.any(axis=1)
