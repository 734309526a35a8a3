"""The part of a scene cloud that perception must explain: objects on the table, fixtures cut out.

Before segmentation (Gualtieri 2021, Sec. 6.2.1) a modular system keeps
only the points that can belong to movable objects. Two things are known to
the robot without learning and are removed here, as the original system did
with a workspace box:

* the table: every point less than :data:`TABLE_CROP_Z` above the table top
  (z = 0) is dropped (a few millimetres of each object's base go with it);
* fixtures: the goal pad, the packing box and anything else the task fixes
  in place are given as axis-aligned :class:`Footprint` rectangles in the
  table plane; points above them are dropped (objects already packed into
  the box go with them and are treated as obstacles by the planner).

:func:`resample` draws a fixed-size subset (with replacement only when the
cloud is smaller), as point networks need a fixed input size.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pptutor.checks import accepts, as_rng, finite_array, finite_float, positive_int, sequence
from pptutor.sim.camera import PointCloud

#: m: points lower than this above the table top are the table
TABLE_CROP_Z = 0.005
#: m: margin added around each fixture's footprint
FIXTURE_MARGIN = 0.01
#: most indices :func:`resample` draws, and the largest cloud it indexes
MAX_RESAMPLE = 100_000_000


@dataclass(frozen=True)
class Footprint:
    """A fixture's rectangle in the table plane: ``centre`` (x, y) and ``half`` extents (m)."""

    centre: tuple[float, float]
    half: tuple[float, float]

    def __post_init__(self) -> None:
        c = finite_array("centre", self.centre, (2,))
        h = finite_array("half", self.half, (2,))
        if np.any(h < 0):
            raise ValueError(f"half must be non-negative extents in m, got {h.tolist()}")
        object.__setattr__(self, "centre", (float(c[0]), float(c[1])))
        object.__setattr__(self, "half", (float(h[0]), float(h[1])))

    def contains(self, xy: np.ndarray, margin: float = FIXTURE_MARGIN) -> np.ndarray:
        """Boolean (N,): which of the (N, 2) points lie within ``margin`` m (>= 0) of the rectangle."""
        return self._contains(finite_array("xy", xy, (None, 2)), finite_float("margin", margin, 0.0))

    def _contains(self, xy: np.ndarray, margin: float) -> np.ndarray:
        d = np.abs(np.asarray(xy, float) - np.asarray(self.centre)) - np.asarray(self.half)
        return np.all(d <= margin, axis=1)


def _fixtures(fixtures) -> list:
    fixtures = sequence("fixtures", fixtures)
    for i, f in enumerate(fixtures):
        if not isinstance(f, Footprint):
            raise TypeError(f"fixtures must hold Footprint objects, got {type(f).__name__} at fixtures[{i}]")
    return fixtures


@accepts("a zero margin cuts out the footprints exactly", margin="zero")
def workspace_mask(points, fixtures=(), z_min: float = TABLE_CROP_Z, margin: float = FIXTURE_MARGIN) -> np.ndarray:
    """Boolean (N,): points at least ``z_min`` m above the table and outside every fixture footprint
    grown by ``margin`` (m, >= 0)."""
    pts = finite_array("points", points, (None, 3))
    fixtures = _fixtures(fixtures)
    z_min = finite_float("z_min", z_min)
    margin = finite_float("margin", margin, 0.0)
    keep = pts[:, 2] >= z_min
    for f in fixtures:
        keep &= ~f._contains(pts[:, :2], margin)
    return keep


@accepts("a zero margin cuts out the footprints exactly", margin="zero")
def crop_to_workspace(cloud: PointCloud, fixtures=(), z_min: float = TABLE_CROP_Z,
                      margin: float = FIXTURE_MARGIN) -> PointCloud:
    """The sub-cloud :func:`workspace_mask` keeps (ids and viewpoints travel along)."""
    if not isinstance(cloud, PointCloud):
        raise TypeError(f"cloud must be a PointCloud, got {type(cloud).__name__}")
    return cloud.select(workspace_mask(cloud.points, fixtures, z_min, margin))


def resample(n_have: int, n_want: int, rng) -> np.ndarray:
    """Indices (n_want,) into ``n_have`` points: a subset without replacement when there are
    enough, else every point once plus random repeats. Uses only ``rng``; both counts at most
    :data:`MAX_RESAMPLE`."""
    n_have = positive_int("n_have", n_have, MAX_RESAMPLE)
    n_want = positive_int("n_want", n_want, MAX_RESAMPLE)
    rng = as_rng("rng", rng)
    if n_have >= n_want:
        return np.sort(rng.choice(n_have, n_want, replace=False))
    extra = rng.integers(0, n_have, size=n_want - n_have)
    return np.concatenate([np.arange(n_have), extra])
