"""The levels of hierarchical spatial attention: what each sense decision may choose (Gualtieri 2021, Def. 5.4, fn. 2).

Def. 5.4 constrains the robot to ``L`` sense actions before each
move-effect. Level ``i`` looks through a box of size ``z_i`` at the
current sensor pose ``T_s^i`` and picks one of a fixed set of *offsets*
from it; the offset chosen at level ``i`` gives ``T_s^{i+1}``, and the one
chosen at level ``L`` gives the effector pose ``T_e``. Footnote 2 reads
``d_i = [x, y, z, theta, phi, rho]`` as ranges ``+-x/2, +-y/2, ...``; here a
level moves either the position or the orientation, never both, as in the
dissertation's implementations (Sec. 5.2.5: position levels first, then
one level per Euler angle).

:class:`Level` holds the offsets as 4x4 poses in the sensor frame, in the
order of the level's network outputs, so that the action index ``a`` of a
network means ``T_next = T_s @ level.offsets[a]``:

* :func:`position_level` -- an ``nx x ny x nz`` grid of translations filling
  the box ``d`` (cell centres, ``-d/2 + (k + 1/2) d/n``); network outputs are
  ordered (z, x, y), the channels of a fully convolutional network over an
  ``nx x ny`` grid;
* :func:`rotation_level` -- ``n`` rotations about one sensor axis spread over
  ``+-range/2`` (cell centres);
* :func:`choice_level` -- an explicit list of orientations (the three place
  orientations of the bottles domain).

:class:`Hierarchy` is one list of levels per effector status (grasp
networks when the hand is empty, place networks when it holds something)
plus the first sensor pose ``T_s^1`` and the image settings.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pptutor.checks import (boolean, finite_array, finite_float, instance, integer, one_of, positive_float,
                            positive_int, sequence)
from pptutor.geometry.transforms import check_pose, check_poses, rotation_about_x, rotation_about_y, rotation_about_z
from pptutor.hsa.sense import _view_directions

KINDS = ("position", "orientation")
_ROTATIONS = {"x": rotation_about_x, "y": rotation_about_y, "z": rotation_about_z}
#: most samples per axis (position) or rotations (orientation) one level offers
MAX_SAMPLES = 4096


def cell_centres(length: float, n: int) -> np.ndarray:
    """``n`` evenly spaced cell centres covering ``[-length/2, length/2]``: ``-length/2 + (k + 1/2) length/n``."""
    length = positive_float("length", length)
    n = positive_int("n", n, MAX_SAMPLES)
    return -0.5 * length + (np.arange(n) + 0.5) * length / n


@dataclass(frozen=True, eq=False)
class Level:
    """One HSA level: sensor box ``z`` (m), the offsets it may choose and the network's output shape.

    ``d`` is the position range (m, 3) of a position level or the angle range
    (rad, 1) of a rotation level; ``output_shape`` is (nz, nx, ny) for
    position levels and (n,) for orientation levels; ``offsets`` (n_actions, 4, 4).
    """

    kind: str
    z: np.ndarray
    d: np.ndarray
    output_shape: tuple[int, ...]
    offsets: np.ndarray = field(repr=False)
    axis: str | None = None

    def __post_init__(self) -> None:
        one_of("kind", self.kind, KINDS)
        z = finite_array("z", self.z, (3,))
        if np.any(z <= 0):
            raise ValueError(f"z must hold three positive side lengths (m), got {z}")
        position = self.kind == "position"
        d = finite_array("d", self.d, (3,) if position else (1,))
        if np.any(d <= 0):
            raise ValueError(f"d must hold positive {'lengths (m)' if position else 'angle ranges (rad)'}, got {d}")
        shape = self.output_shape
        if not isinstance(shape, tuple) or len(shape) != (3 if position else 1):
            raise TypeError(f"output_shape must be a tuple of {3 if position else 1} ints for a {self.kind} level, "
                            f"got {shape!r}")
        for i, k in enumerate(shape):
            positive_int(f"output_shape[{i}]", k, MAX_SAMPLES)
        check_poses(finite_array("offsets", self.offsets, (int(np.prod(shape)), 4, 4)), "offsets")
        if self.axis is not None:
            one_of("axis", self.axis, tuple(_ROTATIONS))

    @property
    def n_actions(self) -> int:
        return int(np.prod(self.output_shape))

    @property
    def spacing(self) -> np.ndarray:
        """Distance between neighbouring samples: (x, y, z) in m, or the angle step in rad."""
        if self.kind == "position":
            nz, nx, ny = self.output_shape
            return self.d / np.array([nx, ny, nz])
        return self.d / self.output_shape[0]

    def pose(self, T_s: np.ndarray, action: int) -> np.ndarray:
        """The pose reached from sensor pose ``T_s`` by choosing ``action``: ``T_s @ offsets[action]``."""
        return T_s @ self.offsets[int(action)]


def _size(name: str, z) -> np.ndarray:
    arr = finite_array(name, z)
    if arr.shape not in ((), (1,), (3,)):
        raise ValueError(f"{name} must be one length or three (m), got shape {arr.shape}")
    arr = np.broadcast_to(arr, (3,)).astype(float)
    if np.any(arr <= 0):
        raise ValueError(f"{name} must be positive lengths (m), got {arr}")
    return arr


def position_level(z, d, samples=(4, 4, 4)) -> Level:
    """A level choosing a translation on an ``nx x ny x nz`` grid filling the box ``d`` (m) around ``T_s``."""
    z, d = _size("z", z), _size("d", d)
    samples = sequence("samples", samples)
    if len(samples) != 3:
        raise ValueError(f"samples must hold three counts (nx, ny, nz), got {len(samples)}")
    nx, ny, nz = (positive_int(f"samples[{i}]", s, MAX_SAMPLES) for i, s in enumerate(samples))
    xs, ys, zs = cell_centres(d[0], nx), cell_centres(d[1], ny), cell_centres(d[2], nz)
    gz, gx, gy = np.meshgrid(zs, xs, ys, indexing="ij")           # output order (z, x, y)
    offsets = np.tile(np.eye(4), (nz * nx * ny, 1, 1))
    offsets[:, :3, 3] = np.stack([gx.ravel(), gy.ravel(), gz.ravel()], axis=1)
    return Level("position", z, d, (nz, nx, ny), offsets)


def rotation_level(z, axis: str, angle_range: float, n: int) -> Level:
    """A level choosing one of ``n`` rotations about sensor axis ``axis`` spread over ``+-angle_range/2`` (rad)."""
    z = _size("z", z)
    axis = one_of("axis", axis, tuple(_ROTATIONS))
    rng_ = positive_float("angle_range", angle_range, 2 * np.pi)
    angles = cell_centres(rng_, positive_int("n", n, MAX_SAMPLES))
    offsets = np.stack([_ROTATIONS[axis](a) for a in angles])
    return Level("orientation", z, np.array([rng_]), (len(angles),), offsets, axis)


def choice_level(z, rotations) -> Level:
    """A level choosing one of the given 3x3 (or 4x4) ``rotations``, relative to the sensor frame."""
    z = _size("z", z)
    R = finite_array("rotations", rotations)
    if R.ndim != 3 or R.shape[1:] not in ((3, 3), (4, 4)) or not 1 <= len(R) <= MAX_SAMPLES:
        raise ValueError(f"rotations must have shape (n, 3, 3) or (n, 4, 4) with 1 <= n <= {MAX_SAMPLES}, "
                         f"got {R.shape}")
    offsets = np.tile(np.eye(4), (len(R), 1, 1))
    offsets[:, :3, :3] = R[:, :3, :3]
    for k, T in enumerate(offsets):
        check_pose(T, f"rotations[{k}]")
    return Level("orientation", z, np.array([2 * np.pi]), (len(R),), offsets)


@dataclass(frozen=True, eq=False)
class Hierarchy:
    """The HSA constraints of Def. 5.4 for both effector statuses.

    ``grasp`` and ``place``: the level lists used with an empty hand and
    while holding (equal lengths L); ``T1``: the first sensor pose (4x4);
    ``n_px``: image side (pixels); ``directions``: the views of each image
    (:mod:`pptutor.hsa.sense`); ``table_z``: the table plane added to images.
    """

    grasp: tuple[Level, ...]
    place: tuple[Level, ...]
    T1: np.ndarray
    n_px: int = 32
    directions: tuple[str, ...] = ("z",)
    table_z: float | None = 0.0

    def __post_init__(self) -> None:
        for name in ("grasp", "place"):
            levels = sequence(name, getattr(self, name), 1)
            for i, level in enumerate(levels):
                instance(f"{name}[{i}]", level, Level)
        if len(self.grasp) != len(self.place) or not self.grasp:
            raise ValueError(f"grasp and place need the same, positive number of levels, got "
                             f"{len(self.grasp)} and {len(self.place)}")
        check_pose(self.T1, "T1")
        positive_int("n_px", self.n_px, 1024)
        if not isinstance(self.directions, tuple):
            raise TypeError(f"directions must be a tuple of view names, got {type(self.directions).__name__}")
        _view_directions(self.directions)
        if self.table_z is not None:
            finite_float("table_z", self.table_z)

    @property
    def L(self) -> int:
        return len(self.grasp)

    def levels(self, holding: bool) -> tuple[Level, ...]:
        return self.place if holding else self.grasp

    def n_outputs(self, holding: bool = False) -> int:
        """Network outputs evaluated per overt stage: the sum of the levels' action counts (Sec. 5.3.2)."""
        return sum(level.n_actions for level in self.levels(holding))

    def effector_pose(self, actions, holding: bool = False) -> np.ndarray:
        """``T_e`` reached from ``T1`` by one action per level (the composition of the offsets)."""
        levels = self.levels(boolean("holding", holding))
        actions = sequence("actions", actions)
        if len(actions) != len(levels):
            raise ValueError(f"actions must hold one index per level ({len(levels)}), got {len(actions)}")
        actions = [integer(f"actions[{i}]", a, 0, lv.n_actions - 1) for i, (a, lv) in enumerate(zip(actions, levels))]
        T = np.array(self.T1, dtype=float)
        for level, a in zip(levels, actions):
            T = level.pose(T, a)
        return T
