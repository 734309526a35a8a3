"""Surface normals and principal curvature axes of a point cloud (Gualtieri 2021, Sec. 4.1.1).

GPD's sampler (Alg 4.1, step 1) needs two local quantities at a point of the
cloud: the surface normal, used as the gripper's approach direction, and the
axis of least curvature, used as the hand's "up" direction.

* Normals come from principal component analysis of the k nearest
  neighbours: the direction in which the neighbourhood is thinnest, i.e. the
  eigenvector of the neighbourhood's covariance with the smallest eigenvalue.
  PCA cannot tell inside from outside, so each normal is flipped to face the
  sensor that saw the point.
* Curvature axes come from the normals of the neighbours within a radius:
  on a cylinder all those normals are perpendicular to the cylinder axis, so
  the eigenvector of ``sum n n^T`` with the smallest eigenvalue is the
  direction along which the surface does not bend (least curvature); the
  largest one is the averaged normal and the middle one the direction of
  greatest bending.

Points are (N, 3) rows in metres; normals and axes are unit (N, 3) rows.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.spatial import cKDTree

from pptutor.checks import accepts, finite_array, integer, point_cloud, positive_float, unit_rows


class _Frame(NamedTuple):
    normal: np.ndarray       # averaged outward normal
    major: np.ndarray        # axis of greatest curvature (the surface bends most along it)
    minor: np.ndarray        # axis of least curvature (GPD's hand "up" direction)


class CurvatureFrame(_Frame):
    """Local frame at each query point: unit (M, 3) rows, right-handed (normal, major, minor)."""

    __slots__ = ()

    def __new__(cls, normal, major, minor):
        normal = unit_rows("normal", normal, shape=(None, 3))
        if len(normal) == 0:
            raise ValueError("normal needs at least one row (one query point)")
        major = unit_rows("major", major, shape=(len(normal), 3))
        minor = unit_rows("minor", minor, shape=(len(normal), 3))
        return super().__new__(cls, normal, major, minor)


def _cloud(name: str, points, min_rows: int = 0) -> np.ndarray:
    return point_cloud(name, points, min_points=min_rows)


@accepts("only the sign of each normal changes: any vectors may be oriented", normals="unit")
def orient_toward(normals, points, viewpoint) -> np.ndarray:
    """Flip each normal so it points toward ``viewpoint`` (3,) or per-point viewpoints (N, 3), in m."""
    nrm = _cloud("normals", normals)
    pts = _cloud("points", points)
    view = finite_array("viewpoint", viewpoint)
    if view.shape not in ((3,), pts.shape):
        raise ValueError(f"viewpoint must be a (3,) or {pts.shape} array, got shape {view.shape}")
    if nrm.shape != pts.shape:
        raise ValueError(f"normals must have the shape of points {pts.shape}, got {nrm.shape}")
    flip = np.einsum("ij,ij->i", nrm, view - pts) < 0
    out = nrm.copy()
    out[flip] *= -1.0
    return out


@accepts("a k beyond the cloud's size uses every point (documented)", k="huge")
def estimate_normals(points, k: int = 20, viewpoint=None) -> np.ndarray:
    """Unit surface normals (N, 3) by PCA over each point's ``k`` nearest neighbours (itself included).

    A cloud with fewer than ``k`` points uses all of them for every point.

    ``viewpoint`` is the sensor position (3,) or one position per point (N, 3)
    (for registered views); normals are flipped to face it. Without it the
    sign of each normal is arbitrary.
    """
    k = integer("k", k, 3)
    pts = _cloud("points", points, min_rows=3)
    k = min(int(k), len(pts))
    _, nbr = cKDTree(pts).query(pts, k=k)
    local = pts[nbr] - pts[nbr].mean(axis=1, keepdims=True)        # (N, k, 3)
    cov = np.einsum("nki,nkj->nij", local, local)
    _, vecs = np.linalg.eigh(cov)                                    # ascending eigenvalues
    normals = vecs[:, :, 0]
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    if viewpoint is not None:
        normals = orient_toward(normals, pts, viewpoint)
    return normals


def curvature_axes(points, normals, radius: float = 0.01, query=None) -> CurvatureFrame:
    """Principal curvature frame at the points indexed by ``query`` (all points when None).

    For each query point the normals of the cloud's points within ``radius``
    metres form ``M = sum n n^T``. Its eigenvectors, largest eigenvalue first,
    are the averaged normal (given the sign of the query point's own normal),
    the axis of greatest curvature, and the axis of least curvature. The minor
    axis is then the cross product of the other two, so each frame is
    right-handed.
    """
    pts = _cloud("points", points, min_rows=1)
    nrm = unit_rows("normals", normals, shape=(None, 3))
    if nrm.shape != pts.shape:
        raise ValueError(f"normals must have the shape of points {pts.shape}, got {nrm.shape}")
    radius = positive_float("radius", radius)
    idx = np.arange(len(pts)) if query is None else np.asarray(query)
    if idx.ndim != 1 or idx.dtype.kind not in "iu" or (idx.size and (idx.min() < 0 or idx.max() >= len(pts))):
        raise ValueError(f"query must be a 1-D array of point indices in [0, {len(pts)})")
    tree = cKDTree(pts)
    M = np.empty((len(idx), 3, 3))
    for row, nbrs in enumerate(tree.query_ball_point(pts[idx], r=radius)):
        n = nrm[nbrs]
        M[row] = n.T @ n
    _, vecs = np.linalg.eigh(M)                                      # ascending eigenvalues
    normal = vecs[:, :, 2]
    flip = np.einsum("ij,ij->i", normal, nrm[idx]) < 0
    normal[flip] *= -1.0
    major = vecs[:, :, 1]
    minor = np.cross(normal, major)
    return CurvatureFrame(normal=normal, major=major, minor=minor)
