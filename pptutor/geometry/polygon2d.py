"""Plane polygons: area, centroid, normals, contacts and resting poses (Gualtieri 2021, Sec. 2.2).

The one home of 2D polygon geometry in the course: chapter 01's pictures,
chapter 04's objects (:mod:`pptutor.objects.polygons2d`), its pymunk world
(:mod:`pptutor.sim.world2d`) and the graders all compute with these
functions. The stability test itself (Def 2.5, in 2D and 3D) lives in
:mod:`pptutor.geometry.placement`; :func:`rest_on_face` and
:func:`resting_faces` call it, so a resting pose and ``stable_placements``
can never disagree.

Conventions: vertices are an (N, 2) array in metres, in either winding order
unless a function says otherwise; normals are OUTWARD unit vectors; angles are
in radians, counter-clockwise. The table is the line y = 0, gravity along -y.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pptutor.checks import accepts, check_fields, finite_array, finite_float, integer, text, unit_rows
from pptutor.geometry.placement import face_is_stable, hull_faces, support_margin

__all__ = ["as_polygon", "rotation_2d", "rotate_2d", "signed_area", "polygon_area_centroid", "polygon_centroid",
           "edge_normals", "contact_on_edge", "hull_face_normals", "face_down_angle", "RestingPose",
           "rest_on_face", "resting_faces", "triangulate"]


def as_polygon(name: str, vertices) -> np.ndarray:
    """``vertices`` as a finite (N, 2) float array with N >= 3 (metres); errors name ``name``."""
    return finite_array(text("name", name), vertices, (None, 2), min_rows=3)


def rotation_2d(angle: float) -> np.ndarray:
    """The 2 x 2 matrix that turns vectors counter-clockwise by ``angle`` radians."""
    a = finite_float("angle", angle)
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s], [s, c]])


def rotate_2d(vectors, angle) -> np.ndarray:
    """``vectors`` (..., 2) turned counter-clockwise by ``angle`` radians (broadcasts over both)."""
    v = finite_array("vectors", vectors, (..., 2))
    a = finite_array("angle", angle)
    c, s = np.cos(a), np.sin(a)
    return np.stack([c * v[..., 0] - s * v[..., 1], s * v[..., 0] + c * v[..., 1]], axis=-1)


def signed_area(vertices) -> float:
    """Shoelace area (m^2) of a simple polygon, positive when listed counter-clockwise."""
    v = as_polygon("vertices", vertices)
    x, y = v[:, 0], v[:, 1]
    return 0.5 * float((x * np.roll(y, -1) - np.roll(x, -1) * y).sum())


def polygon_area_centroid(vertices) -> tuple[float, np.ndarray]:
    """Signed area (m^2) and centroid (m) of a simple polygon of uniform density (Def 2.1).

    The centroid is the centre of mass of the enclosed area; raises ValueError
    when the vertices enclose no area.
    """
    v = as_polygon("vertices", vertices)
    x, y = v[:, 0], v[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    area = 0.5 * float(cross.sum())
    if abs(area) < 1e-15:
        raise ValueError("vertices enclose no area")
    # elementwise products, then numpy's sum: no BLAS dot, whose rounding depends on the CPU
    return area, np.array([((x + xn) * cross).sum() / (6 * area), ((y + yn) * cross).sum() / (6 * area)])


def polygon_centroid(vertices) -> np.ndarray:
    """Centre of mass (m) of the polygon's area, uniform density."""
    return polygon_area_centroid(vertices)[1]


def edge_normals(vertices) -> np.ndarray:
    """Outward unit normal of every edge, (N, 2); edge i runs from vertex i to vertex i + 1.

    Works for either winding order (the sign follows :func:`signed_area`).
    """
    v = as_polygon("vertices", vertices)
    d = np.roll(v, -1, axis=0) - v
    length = np.linalg.norm(d, axis=1, keepdims=True)
    if np.any(length == 0.0):
        raise ValueError(f"vertices has a zero-length edge (edge {int(np.argmin(length))})")
    n = np.stack([d[:, 1], -d[:, 0]], axis=1) / length              # outward for counter-clockwise order
    return n if signed_area(v) > 0 else -n


def contact_on_edge(vertices, edge: int, t: float) -> tuple[np.ndarray, np.ndarray]:
    """The point a fraction ``t`` in [0, 1] along edge ``edge`` (vertex ``edge`` to ``edge + 1``)
    and that edge's outward unit normal."""
    v = as_polygon("vertices", vertices)
    e = integer("edge", edge, 0, len(v) - 1)
    t = finite_float("t", t, 0.0, 1.0)
    a, b = v[e], v[(e + 1) % len(v)]
    return a + t * (b - a), edge_normals(v)[e]


def hull_face_normals(vertices) -> np.ndarray:
    """Outward unit normals (k, 2) of the convex hull's edges (collinear pieces merged).

    Sorted counter-clockwise by direction, starting with the one that points
    most nearly straight down (-y), so the order does not depend on qhull.
    """
    faces = hull_faces(as_polygon("vertices", vertices))
    normals = np.array([f.normal for f in faces])
    turn = np.mod(np.arctan2(normals[:, 1], normals[:, 0]) + np.pi / 2, 2 * np.pi)
    return normals[np.argsort(turn, kind="stable")]


def face_down_angle(normal) -> float:
    """Rotation (rad) that turns the outward face ``normal`` to point straight down (along -y)."""
    n = finite_array("normal", normal, (2,))
    if abs(np.hypot(*n) - 1.0) > 1e-6:
        raise ValueError(f"normal must be a unit 2D vector, got {normal!r}")
    return float(-np.pi / 2 - np.arctan2(n[1], n[0]))


@accepts("margin is signed: negative (or zero) when the com's vertical misses the face", margin="negative,zero")
@dataclass(frozen=True)
class RestingPose:
    """A polygon turned so that one convex-hull face lies on the table (y = 0).

    ``vertices`` and ``com`` are in the table frame (m); ``normal`` is the face's
    outward normal in the object frame; ``support`` the (x_low, x_high) interval
    the face covers on the table; ``margin`` the signed distance (m) from the
    com's vertical to the nearer end of that interval
    (:func:`pptutor.geometry.placement.support_margin`); ``stable`` the verdict
    of Def 2.5 (:func:`pptutor.geometry.placement.face_is_stable`)."""

    vertices: np.ndarray
    com: np.ndarray
    normal: np.ndarray
    support: tuple[float, float]
    margin: float
    stable: bool

    def __post_init__(self) -> None:
        check_fields(self, vertices=(None, 2), com=(2,))
        as_polygon("vertices", self.vertices)
        unit_rows("normal", self.normal, shape=(2,))
        if not self.support[0] <= self.support[1]:
            raise ValueError(f"support must be an interval (x_low, x_high), got {self.support}")


def rest_on_face(vertices, com, normal) -> RestingPose:
    """Turn the polygon so that its hull face with outward ``normal`` points down onto y = 0.

    ``normal`` must be one of :func:`hull_face_normals` (within 1e-9). The
    rotation takes it to (0, -1); a shift puts the face on the table.
    """
    v = as_polygon("vertices", vertices)
    c = finite_array("com", com, (2,))
    n = finite_array("normal", normal, (2,))
    faces = hull_faces(v)
    match = [f for f in faces if abs(float(f.normal @ n) - 1.0) < 1e-9]
    if len(match) != 1:
        raise ValueError(f"normal must be an outward normal of a convex-hull edge, got {normal!r}")
    face = match[0]
    R = rotation_2d(face_down_angle(face.normal))
    w, cw = v @ R.T, R @ c
    shift = np.array([0.0, -float(w[:, 1].min())])
    w, cw = w + shift, cw + shift
    xs = w[list(face.vertices), 0]
    return RestingPose(w, cw, face.normal, (float(xs.min()), float(xs.max())),
                       support_margin(v, c, face), face_is_stable(v, c, face))


def resting_faces(vertices, com) -> list[RestingPose]:
    """The polygon resting on each of its convex-hull faces, in :func:`hull_face_normals` order."""
    v = as_polygon("vertices", vertices)
    return [rest_on_face(v, com, n) for n in hull_face_normals(v)]


def triangulate(vertices) -> list[np.ndarray]:
    """Ear-clipping triangulation of a simple COUNTER-CLOCKWISE polygon into (3, 2) triangles.

    pymunk's ``Poly`` takes the convex hull of what it is given, so a
    non-convex object is built from convex pieces on one body; these
    triangles are the fallback pieces (:func:`pptutor.sim.world2d.convex_pieces`).
    """
    v = [np.asarray(p, dtype=float) for p in as_polygon("vertices", vertices)]
    idx = list(range(len(v)))
    tris: list[np.ndarray] = []

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    guard = 0
    while len(idx) > 3 and guard < 10_000:
        guard += 1
        for k in range(len(idx)):
            i0, i1, i2 = idx[k - 1], idx[k], idx[(k + 1) % len(idx)]
            a, b, c = v[i0], v[i1], v[i2]
            if cross(a, b, c) <= 1e-18:
                continue                                   # reflex or degenerate corner
            inside = any(cross(a, b, v[j]) >= 0 and cross(b, c, v[j]) >= 0 and cross(c, a, v[j]) >= 0
                         for j in idx if j not in (i0, i1, i2))
            if not inside:
                tris.append(np.array([a, b, c]))
                idx.pop(k)
                break
        else:
            raise ValueError("vertices do not form a simple counter-clockwise polygon")
    tris.append(np.array([v[i] for i in idx]))
    return tris
