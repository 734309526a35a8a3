"""Sense-move-effect abstraction of tabular pegs on disks with standard HSA (Gualtieri 2021, Sec. 5.2-5.3.1).

Before each ``move-effect`` the robot takes L = log2(m) ``sense`` decisions
(Def 5.4). At level ``l`` (0-based here, 1-based in the text) the sensor looks
at a cube of side ``m / 2**l`` whose lowest corner is the *focus*; it reports
that cube as 2 x 2 x 2 octants, each summarized by three bits:

* ``G_p`` -- the octant holds a peg that is not on a disk (an unplaced peg),
* ``G_d`` -- the octant holds a disk without a peg (an unoccupied disk),
* ``G_e`` -- the octant holds at least one empty cell.

Choosing octant ``a`` moves the focus to that octant's corner; after the last
level the focus is a single cell, the target of ``move-effect``. Octants are
numbered ``a = (4 i + 2 j + k)`` for offsets ``(i, j, k)`` in {0, 1}^3.

Variants (the ``variant`` argument everywhere):

* ``"standard"`` -- the observation (l, t, h, G_p, G_d, G_e) of Sec. 5.3.1;
* ``"faulty"`` -- G_p marks any peg on the grid and G_d any disk, placed or not
  (the broken sensor of Fig 5.7, left); G_e is unchanged;
* ``"lookahead"`` -- Sec. 5.2.3: the state is only (l, t, h) and each of the 8
  actions is described by what sensing it would show, here the octant's own
  3-bit summary ``p + 2 d + 4 e``;
* ``"deictic"`` -- Sec. 5.2.4: lookahead with a single level, so every grid cell
  is an action, described by the 3-bit code of that cell.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from pptutor.checks import bool_array, boolean, instance, int_array, integer, one_of, positive_int, sequence
from pptutor.hsa.pegs_grid import (_cell_coords, _cell_index, _placed_mask, cell_coords, grid_side, _layout_arrays,
                                   validate_grid, validate_layout)

VARIANTS = ("standard", "faulty", "lookahead", "deictic")
OCTANT_OFFSETS = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)], dtype=np.int64)


def check_variant(variant: str) -> str:
    """Return ``variant`` if it is one of :data:`VARIANTS`, else raise ValueError."""
    return one_of("variant", variant, VARIANTS)


def n_levels(m: int, variant: str = "standard") -> int:
    """Number of sense levels per overt step: log2(m), or 1 for deictic image mapping."""
    check_variant(variant)
    return 1 if variant == "deictic" else validate_grid(m, 1)


def octant_side(m: int, level: int) -> int:
    """Side (cells) of an octant seen at 0-based ``level``: m / 2**(level + 1)."""
    m = grid_side(m)
    return m >> (_level(level, m) + 1)


def _level(level, m: int) -> int:
    """``level`` as an int in 0 .. log2(m) - 1 (``m`` already checked)."""
    return integer("level", level, 0, m.bit_length() - 2)


def refine_focus(focus: np.ndarray, level: int, action, m: int) -> np.ndarray:
    """Focus corner(s) after choosing octant ``action`` at ``level``; ``focus`` is (..., 3)."""
    m = grid_side(m)
    side = m >> (_level(level, m) + 1)
    action = int_array("action", action, None, 0, 7)
    focus = int_array("focus", focus, (..., 3), 0, m - 1)
    return focus + side * OCTANT_OFFSETS[action]


def actions_to_cell(cell: int, m: int) -> list[int]:
    """The L octant choices that bring the focus from the whole grid down to ``cell``."""
    L = validate_grid(m, 1)
    cell = integer("cell", cell, 0, m ** 3 - 1)
    xyz = cell_coords(cell, m)
    out = []
    for level in range(L):
        bit = (xyz >> (L - 1 - level)) & 1  # the level-th most significant bit of each coordinate
        out.append(int(bit[0] * 4 + bit[1] * 2 + bit[2]))
    return out


def cell_of_actions(actions, m: int) -> int:
    """Inverse of :func:`actions_to_cell`: the cell reached by L octant choices."""
    m = grid_side(m)
    L = validate_grid(m, 1)
    actions = sequence("actions", actions)
    if len(actions) != L:
        raise ValueError(f"actions must hold L={L} octant choices, got {len(actions)}")
    acts = []
    for i, a in enumerate(actions):
        if isinstance(a, np.ndarray) and a.shape == ():
            a = a[()]
        acts.append(integer(f"actions[{i}]", a, 0, 7))
    focus = np.zeros(3, dtype=np.int64)
    for level, a in enumerate(acts):
        focus = focus + (m >> (level + 1)) * OCTANT_OFFSETS[a]
    return int(_cell_index(focus, m))


@dataclass
class GridContents:
    """The objects on the grid of a batch of ground states, flagged the way the sensor reads them (one overt step).

    (Not a camera scene: that is :class:`pptutor.grasping.dataset.Scene`.)
    """

    xyz: np.ndarray       # (B, 2n, 3) coordinates of pegs then disks (a held peg gets -m)
    on_grid: np.ndarray   # (B, 2n) object is on the grid (held pegs are not)
    shows_p: np.ndarray   # (B, 2n) object lights G_p (unplaced peg; any grid peg if faulty)
    shows_d: np.ndarray   # (B, 2n) object lights G_d (unoccupied disk; any disk if faulty)
    shared: np.ndarray    # (B, 2n) a peg that shares its cell with a disk (counted once in G_e)
    holding: np.ndarray   # (B,) a peg is in the hand
    morton: np.ndarray    # (B, 2n) octant path of each object's cell (-1: held), see :func:`morton_code`
    m: int
    n: int

    def __post_init__(self) -> None:
        self.m = grid_side(self.m)
        self.n = positive_int("n", self.n, self.m ** 3 // 2)
        B = _scene_array("holding", self.holding, "b", 1).shape[0]
        if B < 1:
            raise ValueError("holding must hold one flag per state of the batch, got none")
        shape = (B, 2 * self.n)
        _scene_array("xyz", self.xyz, "iu", 3, shape + (3,))
        for name in ("on_grid", "shows_p", "shows_d", "shared"):
            _scene_array(name, getattr(self, name), "b", 2, shape)
        _scene_array("morton", self.morton, "iu", 2, shape)
        m, on = self.m, self.on_grid
        if not np.all(np.where(on[..., None], (self.xyz >= 0) & (self.xyz < m), self.xyz == -m)):
            raise ValueError(f"xyz must hold cell coordinates in 0..{m - 1} for objects on the grid and -{m} "
                             "for a held peg")
        if not np.all(np.where(on, (self.morton >= 0) & (self.morton < m ** 3), self.morton == -1)):
            raise ValueError(f"morton must hold codes in 0..{m ** 3 - 1} for objects on the grid and -1 "
                             "for a held peg")


def _scene_array(name: str, value, kinds: str, ndim: int, shape: tuple | None = None) -> np.ndarray:
    """A :class:`GridContents` field: a numpy array of dtype kind ``kinds`` with ``ndim`` axes (and ``shape``)."""
    what = "bool" if kinds == "b" else "int"
    if not isinstance(value, np.ndarray) or value.dtype.kind not in kinds:
        raise TypeError(f"{name} must be a numpy {what} array, got {type(value).__name__} "
                        f"{getattr(value, 'dtype', '')}".rstrip())
    if value.ndim != ndim or (shape is not None and value.shape != shape):
        want = shape if shape is not None else f"{ndim} axes"
        raise ValueError(f"{name} must have shape {want}, got {value.shape}")
    return value


def _unchecked_contents(**fields) -> GridContents:
    """A :class:`GridContents` built by :func:`grid_contents` itself (its fields are right by construction)."""
    scene = object.__new__(GridContents)
    scene.__dict__.update(fields)
    return scene


def grid_contents(pegs: np.ndarray, disks: np.ndarray, m: int, faulty: bool = False) -> GridContents:
    """Per-object coordinates and sensor flags (:class:`GridContents`) of (B, n) pegs and disks."""
    m = grid_side(m)
    pegs, disks = _layout_arrays(pegs, disks, m, rows=False)
    return _grid_contents(pegs, disks, m, boolean("faulty", faulty))


def _grid_contents(pegs: np.ndarray, disks: np.ndarray, m: int, faulty: bool = False) -> GridContents:
    pegs, disks = np.atleast_2d(pegs).astype(np.int64), np.atleast_2d(disks).astype(np.int64)
    n = pegs.shape[1]
    hand = m ** 3
    peg_on_disk, disk_has_peg = _placed_mask(pegs, disks)
    peg_on_grid = pegs != hand
    cells = np.concatenate([np.where(peg_on_grid, pegs, 0), disks], axis=1)
    xyz = _cell_coords(cells, m)
    xyz[:, :n][~peg_on_grid] = -m  # outside every focus cube
    ones = np.ones_like(disks, dtype=bool)
    zeros = np.zeros_like(disks, dtype=bool)
    shows_p = peg_on_grid if faulty else peg_on_grid & ~peg_on_disk
    shows_d = ones if faulty else ~disk_has_peg
    return _unchecked_contents(xyz=xyz, on_grid=np.concatenate([peg_on_grid, ones], axis=1),
                        shows_p=np.concatenate([shows_p, zeros], axis=1),
                        shows_d=np.concatenate([zeros, shows_d], axis=1),
                        shared=np.concatenate([peg_on_disk, zeros], axis=1),
                        holding=~peg_on_grid.all(axis=1),
                        morton=np.where(np.concatenate([peg_on_grid, ones], axis=1), morton_of_cell(m)[cells], -1),
                        m=int(m), n=n)


def morton_code(xyz, m: int) -> np.ndarray:
    """The octant choices leading to cell(s) ``xyz`` (..., 3), packed 3 bits per level, level 0 highest.

    ``(code >> 3 * (L - 1 - l)) & 7`` is the octant chosen at level ``l``; this is
    :func:`actions_to_cell` as one integer (a Morton / Z-order code).
    """
    m = grid_side(m)
    return _morton_code(int_array("xyz", xyz, (..., 3), 0, m - 1), m)


def _morton_code(xyz, m: int) -> np.ndarray:
    xyz = np.asarray(xyz, dtype=np.int64)
    L = int(np.log2(m))
    code = np.zeros(xyz.shape[:-1], dtype=np.int64)
    for bit in range(L - 1, -1, -1):
        b = (xyz >> bit) & 1
        code = (code << 3) | (b[..., 0] << 2) | (b[..., 1] << 1) | b[..., 2]
    return code


@lru_cache(maxsize=16)
def morton_of_cell(m: int) -> np.ndarray:
    """(m**3,) Morton code of every flat cell index (read-only, cached)."""
    m = grid_side(m)
    out = _morton_code(_cell_coords(np.arange(m ** 3), m), m)
    out.flags.writeable = False
    return out


@lru_cache(maxsize=16)
def cell_of_morton(m: int) -> np.ndarray:
    """(m**3,) flat cell index of every Morton code: the inverse of :func:`morton_of_cell`."""
    m = grid_side(m)
    out = np.empty(m ** 3, dtype=np.int64)
    out[morton_of_cell(m)] = np.arange(m ** 3)
    out.flags.writeable = False
    return out


def observation_codes(scene: GridContents, prefix: np.ndarray, level: int) -> np.ndarray:
    """Fast :func:`pack_grids` of :func:`octant_summaries`, with the focus given as its octant path.

    ``prefix`` (B,) holds the ``level`` octant choices made so far, packed as in
    :func:`morton_code` (0 at level 0). Same result, a few integer operations on (B, 2n).
    """
    instance("scene", scene, GridContents)
    level = _level(level, scene.m)
    prefix = int_array("prefix", prefix, (len(scene.holding),), 0, 8 ** level - 1)
    return _observation_codes(scene, prefix, level)


def _observation_codes(scene: GridContents, prefix: np.ndarray, level: int) -> np.ndarray:
    L = int(np.log2(scene.m))
    shift = 3 * (L - 1 - level)
    inside = (scene.morton >= 0) & ((scene.morton >> (shift + 3)) == np.asarray(prefix)[:, None])
    octant = (scene.morton >> shift) & 7
    bit = np.left_shift(1, octant)
    vals = np.where(inside & scene.shows_p, bit, 0) | np.where(inside & scene.shows_d, bit << 8, 0)
    code = np.bitwise_or.reduce(vals, axis=1)
    volume = 8 ** (L - 1 - level)
    if volume > 2 * scene.n:  # too big to be filled by the objects: every octant has empty space
        return code | (0xFF << 16)
    B = len(code)
    counted = inside & ~scene.shared
    flat = (np.arange(B)[:, None] * 8 + octant)[counted]
    full = np.bincount(flat, minlength=B * 8).reshape(B, 8) >= volume
    return code | ((~full).astype(np.int64) << (16 + np.arange(8))).sum(axis=1)


def octant_summaries(scene: GridContents, focus: np.ndarray, level: int) -> np.ndarray:
    """(B, 8, 3) bools [G_p, G_d, G_e] of the 8 octants of the focus cube at ``level``."""
    instance("scene", scene, GridContents)
    level = _level(level, scene.m)
    B = len(scene.holding)
    focus = int_array("focus", focus, (..., 3), 0, scene.m - 1)
    if focus.shape not in ((3,), (1, 3), (B, 3)):
        raise ValueError(f"focus must have shape (3,) or (B, 3) with B={B} (the scene's batch), got {focus.shape}")
    focus = np.broadcast_to(focus, (B, 3))
    side = scene.m >> (level + 1)
    rel = scene.xyz - focus[:, None, :]
    inside = scene.on_grid & np.all((rel >= 0) & (rel < 2 * side), axis=2)
    octant = np.where(inside, ((rel // max(side, 1)) * np.array([4, 2, 1])).sum(axis=2), 0)
    B = len(focus)
    flat = np.arange(B)[:, None] * 8 + octant
    out = np.zeros((B * 8, 3), dtype=bool)
    out[flat[inside & scene.shows_p], 0] = True
    out[flat[inside & scene.shows_d], 1] = True
    occupied = np.bincount(flat[inside & ~scene.shared], minlength=B * 8)
    out[:, 2] = occupied < side ** 3
    return out.reshape(B, 8, 3)


def pack_grids(summaries: np.ndarray) -> np.ndarray:
    """Integer code of (..., 8, 3) summaries: bit a = G_p[a], bit 8+a = G_d[a], bit 16+a = G_e[a]."""
    s = bool_array("summaries", summaries, (..., 8, 3)).astype(np.int64)
    weights = np.left_shift(1, np.arange(8)[:, None] + 8 * np.arange(3)[None, :])
    return (s * weights).sum(axis=(-2, -1))


def unpack_grids(code) -> np.ndarray:
    """(..., 8, 3) bool summaries of an integer code from :func:`pack_grids`."""
    code = int_array("code", code, None, 0, 2 ** 24 - 1)[..., None, None]
    shifts = np.arange(8)[:, None] + 8 * np.arange(3)[None, :]
    return ((code >> shifts) & 1).astype(bool)


def octant_codes(summaries: np.ndarray) -> np.ndarray:
    """Lookahead action codes p + 2 d + 4 e, one per octant: (..., 8) ints in 0..7."""
    s = bool_array("summaries", summaries, (..., 8, 3)).astype(np.int64)
    return s[..., 0] + 2 * s[..., 1] + 4 * s[..., 2]


def cell_codes(scene: GridContents) -> np.ndarray:
    """Deictic action codes: (B, m**3) ints, the 3-bit code p + 2 d + 4 e of every single cell."""
    return _cell_codes(instance("scene", scene, GridContents))


def _cell_codes(scene: GridContents) -> np.ndarray:
    B, m = len(scene.holding), scene.m
    codes = np.full((B, m ** 3), 4, dtype=np.int64)  # empty unless an object is there
    idx = _cell_index(np.where(scene.on_grid[..., None], scene.xyz, 0), m)
    rows = np.broadcast_to(np.arange(B)[:, None], idx.shape)
    g = scene.on_grid
    codes[rows[g], idx[g]] = 0  # occupied: nothing shows unless flagged below
    np.bitwise_or.at(codes, (rows[g & scene.shows_p], idx[g & scene.shows_p]), 1)
    np.bitwise_or.at(codes, (rows[g & scene.shows_d], idx[g & scene.shows_d]), 2)
    return codes


def observe(pegs, disks, t: int, focus, level: int, m: int, variant: str = "standard") -> tuple:
    """The abstract observation of one ground state at ``level`` with corner ``focus``.

    ``standard``/``faulty``: ``(level, t, h, code)`` with ``code`` from :func:`pack_grids`.
    ``lookahead``: ``(level, t, h, codes)`` with the 8 octant codes as a tuple.
    ``deictic``: ``(t, h, codes)`` with all m**3 cell codes as a tuple.
    """
    check_variant(variant)
    pegs, disks = validate_layout(pegs, disks, m)
    n = len(pegs)
    t = integer("t", t, 0, 2 * n)
    if variant != "deictic":
        L = validate_grid(m, n)
        level = integer("level", level, 0, L - 1)
        focus = np.asarray(focus)
        cube = int(m) >> int(level)
        if focus.shape != (3,) or not np.issubdtype(focus.dtype, np.integer) or \
                np.any((focus < 0) | (focus >= m) | (focus % cube != 0)):
            raise ValueError(f"focus must be 3 int coordinates, multiples of {cube} in 0..{m - 1} at level "
                             f"{level}, got {focus.tolist() if focus.ndim else focus!r}")
    scene = grid_contents(pegs[None], disks[None], m, faulty=variant == "faulty")
    h = int(scene.holding[0])
    if variant == "deictic":
        return (int(t), h, tuple(cell_codes(scene)[0].tolist()))
    summ = octant_summaries(scene, np.asarray(focus)[None], level)
    if variant == "lookahead":
        return (int(level), int(t), h, tuple(octant_codes(summ)[0].tolist()))
    return (int(level), int(t), h, int(pack_grids(summ)[0]))
