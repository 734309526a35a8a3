"""Procedural novel 2D objects: simple polygons, convex and non-convex.

The 2D stand-in for the "novel objects" of Gualtieri 2021 (Sec. 1, Def 2.1):
every integer seed gives a new shape, and the seed range decides whether a
shape belongs to the training or the test set, so that a method tuned on
training shapes is judged on shapes it has never seen.

Shapes are star-shaped polygons around their centroid (never self-
intersecting); 40 % are replaced by their convex hull, and with the star
shapes that come out convex anyway about 60 % of all shapes are convex (the
``convex`` flag says which). Vertices are
counter-clockwise, in metres, in the object frame whose origin is the centre
of mass (uniform density). Diameters lie in [4, 8] cm so that every shape fits
a parallel-jaw gripper that opens to 10 cm.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull

from pptutor.checks import accepts, boolean, finite_array, integer, nonneg_int, one_of
from pptutor.geometry.polygon2d import as_polygon, edge_normals, polygon_area_centroid

#: Seeds of training shapes and of held-out test shapes.
TRAIN_SEEDS = range(0, 100_000)
TEST_SEEDS = range(100_000, 200_000)
#: Smallest and largest diameter (metres) of a generated shape.
DIAMETER_RANGE = (0.04, 0.08)


@dataclass(frozen=True)
class Polygon2D:
    """A rigid 2D object: CCW ``vertices`` (N, 2) in metres around its centre of mass."""

    vertices: np.ndarray
    seed: int = -1
    convex: bool = False

    def __post_init__(self) -> None:
        v = np.array(as_polygon("vertices", self.vertices))
        integer("seed", self.seed, -1)
        boolean("convex", self.convex)
        area, _ = polygon_area_centroid(v)
        if area < 0:
            v = v[::-1].copy()
        v.setflags(write=False)
        object.__setattr__(self, "vertices", v)

    @property
    def area(self) -> float:
        """Area in m^2."""
        return polygon_area_centroid(self.vertices)[0]

    @property
    def com(self) -> np.ndarray:
        """Centre of mass (uniform density), metres; (0, 0) for generated shapes."""
        return polygon_area_centroid(self.vertices)[1]

    @property
    def edges(self) -> tuple[np.ndarray, np.ndarray]:
        """Edge start points ``a`` and end points ``b``, each (N, 2); edge i runs a[i] -> b[i]."""
        return self.vertices, np.roll(self.vertices, -1, axis=0)

    @property
    def edge_normals(self) -> np.ndarray:
        """Outward unit normal of every edge, (N, 2) (right of the CCW direction)."""
        return edge_normals(self.vertices)

    @property
    def edge_lengths(self) -> np.ndarray:
        a, b = self.edges
        return np.linalg.norm(b - a, axis=1)

    @property
    def diameter(self) -> float:
        """Largest distance between two vertices (metres)."""
        d = self.vertices[:, None, :] - self.vertices[None, :, :]
        return float(np.sqrt((d ** 2).sum(-1)).max())

    def boundary_point(self, s) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Points, outward normals and edge indices at arc lengths ``s`` (metres, wrapped).

        ``s`` may be an array; arc length starts at vertex 0 and runs CCW.
        """
        lengths = self.edge_lengths
        cum = np.concatenate([[0.0], np.cumsum(lengths)])
        s = np.mod(finite_array("s", s), cum[-1])
        idx = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(lengths) - 1)
        a, b = self.edges
        t = (s - cum[idx]) / lengths[idx]
        pts = a[idx] + t[..., None] * (b[idx] - a[idx])
        return pts, self.edge_normals[idx], idx

    def line_hits(self, origin, direction) -> tuple[np.ndarray, np.ndarray]:
        """Where the line ``origin + t * direction`` crosses the boundary.

        Returns the parameters ``t`` (sorted) and the index of the edge hit at each.
        """
        o = finite_array("origin", origin, (2,))
        u = finite_array("direction", direction, (2,))
        a, b = self.edges
        e = b - a
        denom = u[0] * e[:, 1] - u[1] * e[:, 0]
        ok = np.abs(denom) > 1e-15
        w = a - o
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (w[:, 0] * e[:, 1] - w[:, 1] * e[:, 0]) / denom
            s = (w[:, 0] * u[1] - w[:, 1] * u[0]) / denom
        hit = np.flatnonzero(ok & (s >= -1e-12) & (s <= 1 + 1e-12))
        order = np.argsort(t[hit], kind="stable")
        return t[hit][order], hit[order]

    def contains(self, points) -> np.ndarray:
        """True for points strictly inside the polygon (even-odd rule), shape (...,)."""
        p = np.asarray(points, dtype=float)
        a, b = self.edges
        x, y = p[..., 0:1], p[..., 1:2]
        cond = (a[:, 1] > y) != (b[:, 1] > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xint = a[:, 0] + (y - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
        return (np.sum(cond & (x < xint), axis=-1) % 2) == 1


def split_of(seed: int) -> str:
    """``"train"`` or ``"test"``: which shape set a seed belongs to."""
    seed = integer("seed", seed)
    if seed in TRAIN_SEEDS:
        return "train"
    if seed in TEST_SEEDS:
        return "test"
    raise ValueError(f"seed must be in [0, {TEST_SEEDS.stop}), got {seed!r}")


def novel_polygon(seed: int) -> Polygon2D:
    """The novel 2D object of integer ``seed``: deterministic, convex or not, 4-8 cm across."""
    seed = integer("seed", seed)
    split_of(seed)
    rng = np.random.default_rng([int(seed), 4])
    while True:
        n = int(rng.integers(5, 11))
        gaps = rng.uniform(0.5, 1.5, n)
        ang = np.cumsum(gaps) / gaps.sum() * 2 * np.pi + rng.uniform(0, 2 * np.pi)
        radii = rng.uniform(0.35, 1.0, n)
        v = np.stack([radii * np.cos(ang), radii * np.sin(ang)], axis=1)
        convex = bool(rng.random() < 0.4)
        if convex:
            v = v[ConvexHull(v).vertices]
        v = v * rng.uniform(*DIAMETER_RANGE) / Polygon2D(v).diameter
        v = v - polygon_area_centroid(v)[1]
        d = np.roll(v, -1, axis=0) - v
        turns = d[:, 0] * np.roll(d[:, 1], -1) - d[:, 1] * np.roll(d[:, 0], -1)
        poly = Polygon2D(v, seed=int(seed), convex=bool(np.all(turns > 0)))
        # reject slivers: the shape must be at least 1.5 cm thick in every direction
        width = min(np.ptp(poly.vertices @ np.array([np.cos(t), np.sin(t)]))
                    for t in np.linspace(0, np.pi, 36, endpoint=False))
        if width >= 0.015 and poly.edge_lengths.min() >= 0.004:
            return poly


@accepts("zero shapes is an empty list", n="zero")
def polygon_set(split: str, n: int, start: int = 0) -> list[Polygon2D]:
    """``n`` consecutive shapes of the ``"train"`` or ``"test"`` set, from offset ``start``."""
    seeds = {"train": TRAIN_SEEDS, "test": TEST_SEEDS}[one_of("split", split, ("train", "test"))]
    n, start = nonneg_int("n", n), nonneg_int("start", start)
    if start + n > len(seeds):
        raise ValueError(f"n={n}, start={start} out of range for {split!r}")
    return [novel_polygon(seeds[start + i]) for i in range(n)]
