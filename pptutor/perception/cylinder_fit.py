"""Shape primitives from a cloud: k-means segments and an MLESAC cylinder (Gualtieri 2021, Sec. 4.2.2).

The shape-primitives baseline of Table 4.1 guesses an object's pose without
learning: split the cloud into ``k`` clusters with k-means (``k = 1`` in
isolation, 7 in clutter), keep the *most isolated* cluster (the one whose
nearest other centroid is farthest away, as the original scripts chose it),
fit a cylinder to it with MLESAC, and decide which end is up from where the
points are: the half of the cylinder holding fewer points is taken as the top
(a bottle's neck and a mug's open end show fewer points than the body).

MLESAC (Torr and Zisserman 2000) is RANSAC with a better score: each
hypothesis is rated by the likelihood of all residuals under a mixture of
Gaussian inliers (``sigma``) and uniform outliers (over ``nu`` metres), the
mixing weight found by a few EM steps, instead of by an inlier count. A
cylinder hypothesis comes from two points and their normals: the axis is
perpendicular to both normals, and the centre line is where the two normal
lines meet, seen along the axis. The best hypothesis is refined on its
inliers (axis = the direction all inlier normals are perpendicular to,
centre and radius by a least-squares circle); its height is the inliers'
extent along the axis.

Lengths in metres; ``points`` and outward ``normals`` are (N, 3) world rows.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pptutor.checks import (accepts, as_rng, bool_array, finite_array, finite_float, instance, point_cloud, positive_float,
                            positive_int, unit_rows)

__all__ = ["Cylinder", "kmeans", "most_isolated_cluster", "fit_cylinder", "cylinder_residuals", "up_axis"]


@dataclass(frozen=True)
class Cylinder:
    """A fitted cylinder: centre (3,), unit axis (3,), radius and height (m), inlier mask over the fitted points."""

    centre: np.ndarray
    axis: np.ndarray
    radius: float
    height: float
    inliers: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "centre", finite_array("centre", self.centre, (3,)))
        object.__setattr__(self, "axis", unit_rows("axis", self.axis, _UNIT_ATOL, (3,)))
        object.__setattr__(self, "radius", positive_float("radius", self.radius))
        object.__setattr__(self, "height", positive_float("height", self.height))
        inl = bool_array("inliers", self.inliers, (None,))
        if inl.size == 0:
            raise ValueError("inliers must be a mask over at least one fitted point, got an empty array")
        object.__setattr__(self, "inliers", inl)


#: most MLESAC hypotheses one fit may draw (the chapters use 200)
MAX_HYPOTHESES = 1_000_000
#: most Lloyd iterations of :func:`kmeans` (it stops earlier when the labels settle)
MAX_KMEANS_ITER = 100_000
#: tolerance on the length of a unit axis or normal
_UNIT_ATOL = 1e-4


def kmeans(points, k: int, rng, n_iter: int = 50) -> tuple[np.ndarray, np.ndarray]:
    """Lloyd's k-means with k-means++ seeding: (labels (N,), centroids (k, 3)). Needs N >= k."""
    pts = point_cloud("points", points)
    k = positive_int("k", k, len(pts))
    gen = as_rng("rng", rng)
    n_iter = positive_int("n_iter", n_iter, MAX_KMEANS_ITER)
    centres = [pts[gen.integers(len(pts))]]
    for _ in range(1, k):
        d2 = np.min([np.sum((pts - c) ** 2, axis=1) for c in centres], axis=0)
        total = d2.sum()
        centres.append(pts[gen.choice(len(pts), p=d2 / total)] if total > 0 else pts[gen.integers(len(pts))])
    C = np.array(centres)
    labels = np.zeros(len(pts), dtype=np.int64)
    for _ in range(n_iter):
        d2 = ((pts[:, None, :] - C[None]) ** 2).sum(axis=2)
        new = np.argmin(d2, axis=1)
        for j in range(k):
            members = pts[new == j]
            if len(members):
                C[j] = members.mean(axis=0)
        if np.array_equal(new, labels):
            break
        labels = new
    return labels, C


def most_isolated_cluster(centroids) -> int:
    """Index of the centroid whose nearest other centroid is farthest (0 for a single centroid)."""
    C = finite_array("centroids", centroids, (None, 3), min_rows=1)
    if len(C) == 1:
        return 0
    d = np.linalg.norm(C[:, None] - C[None], axis=2)
    np.fill_diagonal(d, np.inf)
    return int(np.argmax(d.min(axis=1)))


def cylinder_residuals(points, centre, axis, radius: float) -> np.ndarray:
    """Distance of each point (N, 3) from the surface of the infinite cylinder (m): ``centre`` (3,) on
    its axis, unit ``axis`` (3,), ``radius`` > 0 (m)."""
    pts = finite_array("points", points, (None, 3))
    c = finite_array("centre", centre, (3,))
    a = unit_rows("axis", axis, _UNIT_ATOL, (3,))
    return _residuals(pts, c, a / np.linalg.norm(a), positive_float("radius", radius))


def _residuals(pts: np.ndarray, centre: np.ndarray, a: np.ndarray, radius: float) -> np.ndarray:
    rel = pts - centre
    radial = rel - np.outer(rel @ a, a)
    return np.abs(np.linalg.norm(radial, axis=1) - radius)


def _inliers(pts, nrm, c, a, r, dmax: float, max_angle_deg: float) -> np.ndarray:
    """Points within ``dmax`` of the surface whose normal is within ``max_angle_deg`` of the radial direction."""
    rel = pts - c
    radial = rel - np.outer(rel @ a, a)
    norm = np.linalg.norm(radial, axis=1)
    cos = np.einsum("ij,ij->i", radial, nrm) / np.maximum(norm, 1e-12)
    return (np.abs(norm - r) <= dmax) & (cos >= np.cos(np.radians(max_angle_deg)))


def _hypothesis(p1, n1, p2, n2):
    a = np.cross(n1, n2)
    s = np.linalg.norm(a)
    if s < 0.2:                      # nearly parallel normals: the axis is ill-defined
        return None
    a /= s
    u = np.cross(a, np.eye(3)[int(np.argmin(np.abs(a)))])
    u /= np.linalg.norm(u)
    v = np.cross(a, u)
    P = np.stack([u, v])             # projection onto the plane across the axis
    q1, q2, m1, m2 = P @ p1, P @ p2, P @ n1, P @ n2
    A = np.stack([m1, -m2], axis=1)  # q1 - t1 m1 = q2 - t2 m2
    if abs(np.linalg.det(A)) < 1e-9:
        return None
    t1, t2 = np.linalg.solve(A, q1 - q2)
    r = 0.5 * (t1 + t2)
    if not 0.005 < r < 0.2:
        return None
    c2 = q1 - t1 * m1
    centre = c2[0] * u + c2[1] * v
    return centre, a, r


def _mlesac_cost(res: np.ndarray, sigma: float, nu: float, n_em: int = 5) -> float:
    gauss = np.exp(-0.5 * (res / sigma) ** 2) / (np.sqrt(2 * np.pi) * sigma)
    gamma = 0.5
    for _ in range(n_em):
        pin = gamma * gauss
        z = pin / (pin + (1 - gamma) / nu)
        gamma = float(np.clip(z.mean(), 1e-6, 1 - 1e-6))
    return float(-np.sum(np.log(gamma * gauss + (1 - gamma) / nu)))


def _refine(pts, nrm, centre, axis, inliers):
    M = nrm[inliers].T @ nrm[inliers]
    w, V = np.linalg.eigh(M)
    a = V[:, 0] if w[0] < 0.5 * w[1] else axis
    a = a * np.sign(a @ axis) if a @ axis != 0 else a
    u = np.cross(a, np.eye(3)[int(np.argmin(np.abs(a)))])
    u /= np.linalg.norm(u)
    v = np.cross(a, u)
    xy = pts[inliers] @ np.stack([u, v]).T
    A = np.c_[2 * xy, np.ones(len(xy))]
    sol, *_ = np.linalg.lstsq(A, (xy ** 2).sum(axis=1), rcond=None)
    r = float(np.sqrt(max(sol[2] + sol[0] ** 2 + sol[1] ** 2, 0.0)))
    c = sol[0] * u + sol[1] * v
    return c, a, r


def fit_cylinder(points, normals, rng, max_distance: float = 0.01, n_hypotheses: int = 200,
                 max_angle_deg: float = 30.0) -> Cylinder:
    """MLESAC cylinder through ``points`` with outward ``normals``.

    Inliers lie within ``max_distance`` (m) of the surface with a normal within
    ``max_angle_deg`` of the radial direction. ``sigma = max_distance / 2`` and
    ``nu`` = the cloud's diagonal. The height is the extent of the inliers
    along the axis (1st to 99th percentile); the centre returned lies on the
    axis, midway along that extent.
    """
    pts = point_cloud("points", points, min_points=2)
    nrm = unit_rows("normals", normals, _UNIT_ATOL, pts.shape)
    gen = as_rng("rng", rng)
    dmax = positive_float("max_distance", max_distance)
    max_angle_deg = finite_float("max_angle_deg", max_angle_deg, 0.0, 180.0)
    n_hypotheses = positive_int("n_hypotheses", n_hypotheses, MAX_HYPOTHESES)
    sigma, nu = dmax / 2, max(float(np.linalg.norm(np.ptp(pts, axis=0))), dmax)
    best, best_cost = None, np.inf
    for _ in range(n_hypotheses):
        i, j = gen.choice(len(pts), size=2, replace=False)
        h = _hypothesis(pts[i], nrm[i], pts[j], nrm[j])
        if h is None:
            continue
        cost = _mlesac_cost(_residuals(pts, *h), sigma, nu)
        if cost < best_cost:
            best, best_cost = h, cost
    if best is None:                 # degenerate cloud: a vertical axis through the centroid
        c = pts.mean(axis=0)
        best = (c, np.array([0.0, 0.0, 1.0]), float(np.median(np.linalg.norm((pts - c)[:, :2], axis=1))))
    inl = _inliers(pts, nrm, *best, dmax, max_angle_deg)
    if inl.sum() >= 5:
        best = _refine(pts, nrm, best[0], best[1], inl)
        inl = _inliers(pts, nrm, *best, dmax, max_angle_deg)
    c, a, r = best
    s = (pts[inl] - c) @ a if inl.sum() >= 2 else (pts - c) @ a
    lo, hi = (float(v) for v in np.percentile(s, [1, 99]))
    return Cylinder(c + a * 0.5 * (lo + hi), a, float(r), hi - lo, inl)


@accepts("a zero margin counts only the points within the radius", margin="zero")
def up_axis(cyl: Cylinder, points, margin: float = 0.01) -> np.ndarray:
    """The cylinder's axis, signed to point at the half holding fewer points (the guessed top, Sec. 4.2.2).

    Only points between the caps and within ``radius + margin`` (m, >= 0) of the axis count.
    """
    instance("cyl", cyl, Cylinder)
    pts = finite_array("points", points, (None, 3), min_rows=1)
    margin = finite_float("margin", margin, 0.0)
    rel = pts - cyl.centre
    s = rel @ cyl.axis
    radial = np.linalg.norm(rel - np.outer(s, cyl.axis), axis=1)
    near = (np.abs(s) <= 0.5 * cyl.height) & (radial <= cyl.radius + margin)
    upper, lower = int(np.sum(s[near] > 0)), int(np.sum(s[near] < 0))
    return cyl.axis.copy() if lower > upper else -cyl.axis
