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


class CurvatureFrame(NamedTuple):
    """Local frame at each query point: unit (M, 3) rows, right-handed (normal, major, minor)."""

    normal: np.ndarray       # averaged outward normal
    major: np.ndarray        # axis of greatest curvature (the surface bends most along it)
    minor: np.ndarray        # axis of least curvature (GPD's hand "up" direction)


def _cloud(name: str, points, min_rows: int = 0) -> np.ndarray:
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise ValueError(f"{name} must have shape (N, 3), got {pts.shape}")
    if not np.all(np.isfinite(pts)):
        raise ValueError(f"{name} must not contain NaN or infinite values")
    if len(pts) < min_rows:
        raise ValueError(f"{name} needs at least {min_rows} points, got {len(pts)}")
    return pts


def orient_toward(normals, points, viewpoint) -> np.ndarray:
    """Flip each normal so it points toward ``viewpoint`` (3,) or per-point viewpoints (N, 3), in m."""
    nrm = _cloud("normals", normals)
    pts = _cloud("points", points)
    view = np.asarray(viewpoint, dtype=float)
    if view.shape not in ((3,), pts.shape) or not np.all(np.isfinite(view)):
        raise ValueError(f"viewpoint must be a finite (3,) or (N, 3) array, got shape {view.shape}")
    if nrm.shape != pts.shape:
        raise ValueError(f"normals must have the shape of points {pts.shape}, got {nrm.shape}")
    flip = np.einsum("ij,ij->i", nrm, view - pts) < 0
    out = nrm.copy()
    out[flip] *= -1.0
    return out


def estimate_normals(points, k: int = 20, viewpoint=None) -> np.ndarray:
    """Unit surface normals (N, 3) by PCA over each point's ``k`` nearest neighbours (itself included).

    A cloud with fewer than ``k`` points uses all of them for every point.

    ``viewpoint`` is the sensor position (3,) or one position per point (N, 3)
    (for registered views); normals are flipped to face it. Without it the
    sign of each normal is arbitrary.
    """
    if not isinstance(k, (int, np.integer)) or k < 3:
        raise ValueError(f"k must be an integer >= 3 (neighbours used by the PCA), got {k!r}")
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
    nrm = _cloud("normals", normals)
    if nrm.shape != pts.shape:
        raise ValueError(f"normals must have the shape of points {pts.shape}, got {nrm.shape}")
    if not np.allclose(np.linalg.norm(nrm, axis=1), 1.0, atol=1e-6):
        raise ValueError("normals must be unit vectors")
    if not np.isfinite(radius) or radius <= 0:
        raise ValueError(f"radius must be a positive length in metres, got {radius!r}")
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
