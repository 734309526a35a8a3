"""Stable placements of a rigid object on a horizontal plane (Gualtieri 2021, Def 2.5).

An object resting on a table touches it with a face of its convex hull. It
stays put when gravity, acting at the centre of mass, pulls straight down
through the interior of that face: the support reaction can then balance the
weight without a net torque. This module finds those faces for 2D polygons
(hull edges) and 3D meshes (hull facets, with coplanar triangles merged so a
box has 6 faces, not 12).

Units: metres. Normals are OUTWARD unit vectors; placing the object on face
``n`` means turning it so that ``n`` points straight down (along gravity).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from pptutor.checks import check_fields, finite_array, unit_rows

#: Relative tolerance (times the object's extent) for coplanarity and "strictly inside".
RELATIVE_TOLERANCE = 1e-9


@dataclass(frozen=True)
class HullFace:
    """One face of a convex hull: outward unit ``normal``, ``offset`` (metres),
    so that points x of the face satisfy ``normal @ x + offset = 0``, and the
    ``vertices`` (indices into the input array) that span it."""

    normal: np.ndarray
    offset: float
    vertices: tuple[int, ...]

    def __post_init__(self) -> None:
        check_fields(self)
        unit_rows("normal", self.normal, shape=(None,))
        if len(self.normal) not in (2, 3):
            raise ValueError(f"normal must have 2 or 3 entries, got shape {np.shape(self.normal)}")
        if len(self.vertices) < len(self.normal) or min(self.vertices) < 0:
            raise ValueError(f"vertices must hold at least {len(self.normal)} indices >= 0, got {self.vertices}")


def _vertices(vertices) -> np.ndarray:
    v = finite_array("vertices", vertices, (None, None))
    if v.shape[1] not in (2, 3):
        raise ValueError(f"vertices must have shape (N, 2) or (N, 3), got {v.shape}")
    if v.shape[0] < v.shape[1] + 1:
        raise ValueError(f"vertices needs at least {v.shape[1] + 1} points in {v.shape[1]}D, "
                         f"got {v.shape[0]}")
    return v


def _com(com, dim: int) -> np.ndarray:
    return finite_array("com", com, (dim,))


def _tolerance(v: np.ndarray) -> float:
    return RELATIVE_TOLERANCE * max(float(np.ptp(v, axis=0).max()), 1e-12)


def hull_faces(vertices) -> list[HullFace]:
    """Faces of the convex hull of ``vertices`` ((N, 2) or (N, 3)), coplanar pieces merged.

    In 2D a face is a hull edge (collinear edges merged); in 3D it is a planar
    convex polygon made of one or more hull triangles. Faces come in the order
    qhull first reports them, which is deterministic for a given input.
    """
    v = _vertices(vertices)
    try:
        hull = ConvexHull(v)
    except QhullError as err:
        raise ValueError(f"vertices are degenerate (all on a line or plane): {err}") from None
    tol = _tolerance(v)
    faces: list[tuple[np.ndarray, float, set[int]]] = []
    for eq, simplex in zip(hull.equations, hull.simplices):
        n, off = eq[:-1], float(eq[-1])
        for fn, foff, idx in faces:
            if np.dot(fn, n) > 1.0 - 1e-9 and abs(foff - off) <= tol:
                idx.update(int(i) for i in simplex)
                break
        else:
            faces.append((n / np.linalg.norm(n), off, {int(i) for i in simplex}))
    # Input points lying on a face but not hull vertices do not change the face's extent.
    return [HullFace(n, off, tuple(sorted(idx))) for n, off, idx in faces]


def _face_basis(normal: np.ndarray) -> np.ndarray:
    """Two orthonormal in-plane axes (rows) for a 3D face with unit ``normal``."""
    helper = np.eye(3)[int(np.argmin(np.abs(normal)))]
    u = np.cross(normal, helper)
    u /= np.linalg.norm(u)
    return np.stack([u, np.cross(normal, u)])


def support_margin(vertices, com, face: HullFace) -> float:
    """Signed distance (metres) from the COM's projection onto ``face`` to the face's border.

    Positive: the projection is inside the face by that much; zero or negative:
    on or outside the border. In 2D the border of an edge is its two endpoints.
    """
    v = _vertices(vertices)
    c = _com(com, v.shape[1])
    if not isinstance(face, HullFace):
        raise TypeError(f"face must be a HullFace from hull_faces(vertices), got {type(face).__name__}")
    q = c - (face.normal @ c + face.offset) * face.normal
    pts = v[list(face.vertices)]
    if v.shape[1] == 2:
        direction = np.array([-face.normal[1], face.normal[0]])
        s = pts @ direction
        t = q @ direction
        return float(min(t - s.min(), s.max() - t))
    basis = _face_basis(face.normal)
    flat = pts @ basis.T
    q2 = basis @ q
    poly = ConvexHull(flat)
    # equations: outward unit normals and offsets; inside means A q + b < 0
    return float(-(poly.equations[:, :2] @ q2 + poly.equations[:, 2]).max())


def face_is_stable(vertices, com, face: HullFace) -> bool:
    """Def 2.5 for one face: the com's projection lies inside ``face`` by more than
    ``RELATIVE_TOLERANCE`` times the object's extent (see :func:`support_margin`)."""
    v = _vertices(vertices)
    return support_margin(v, com, face) > _tolerance(v)


def stable_placements(vertices, com) -> np.ndarray:
    """Outward unit normals, shape (k, D), of the hull faces the object rests on stably.

    A face is stable when the projection of ``com`` along the face normal
    falls strictly inside the face (Def 2.5), with a tolerance of
    ``RELATIVE_TOLERANCE`` times the object's extent. ``vertices`` is (N, 2) or
    (N, 3) in metres; ``com`` is (D,) and must lie inside the hull.
    """
    v = _vertices(vertices)
    c = _com(com, v.shape[1])
    faces = hull_faces(v)
    outside = max(float(f.normal @ c + f.offset) for f in faces)
    if outside > _tolerance(v):
        raise ValueError(f"com lies outside the convex hull of vertices (by {outside:.3g} m)")
    normals = [f.normal for f in faces if face_is_stable(v, c, f)]
    return np.array(normals, dtype=float).reshape(len(normals), v.shape[1])
