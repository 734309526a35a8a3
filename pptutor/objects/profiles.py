"""Mesh building blocks for the procedural objects: revolved profiles, tubes, convex parts.

The novel objects of the course (Gualtieri 2021, Sec. 4.2, 5.3.3, 6.4.2) are
mostly solids of revolution: a bottle or a coaster is a 2D radius profile
``r(z)`` spun about the z axis. This module turns such profiles into closed
(watertight) triangle meshes and cuts them into convex pieces for the physics
engine, which only collides convex shapes efficiently.

Units are metres. Profiles are (M, 2) arrays of ``(r, z)`` rows that start and
end on the axis (``r = 0``), so the revolved surface is closed.

Collision approximation used for all revolved shapes (documented here once):
the solid is sliced into horizontal slabs and each slab is replaced by the
convex hull of its revolved profile points. A union of such slabs follows a
bottle's shoulder and neck, which a single convex hull would fill in; a slab
over-fills only where the profile bends inside it (a few tenths of a mm for
the slab heights used). Hollow shapes (mugs) use :func:`ring_sectors`, and
handles :func:`tube_segments`.
"""
from __future__ import annotations

import numpy as np
import trimesh

from pptutor.checks import accepts, finite_array, finite_float, instance, integer, point_cloud, positive_float, \
    positive_int

#: most samples per turn, slabs, sectors or segments a mesh may ask for (a finer mesh only slows the physics)
MAX_SAMPLES = 4096


def convex_hull(points) -> trimesh.Trimesh:
    """Convex hull of (K, 3) ``points`` as a closed mesh with outward faces (scipy Qhull).

    A lighter version of ``trimesh.convex.convex_hull`` (no repair pass),
    which is most of the cost of building an object otherwise.
    """
    from scipy.spatial import ConvexHull

    from scipy.spatial import QhullError

    pts = point_cloud("points", points, min_points=4)
    try:
        hull = ConvexHull(pts)
    except QhullError:
        raise ValueError(f"points must span a volume (not all on one plane), got {len(pts)} points with "
                         f"extents {np.ptp(pts, axis=0)}") from None
    used, faces = np.unique(hull.simplices, return_inverse=True)
    faces = faces.reshape(-1, 3)
    verts = pts[used]
    # Qhull's facet planes point outward: flip triangles whose winding disagrees
    tri = verts[faces]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    flip = np.einsum("ij,ij->i", n, hull.equations[:, :3]) < 0
    faces[flip] = faces[flip][:, ::-1]
    return trimesh.Trimesh(verts, faces, process=False)


def check_profile(profile) -> np.ndarray:
    """Return ``profile`` as a float (M, 2) array of (r, z) rows after validation."""
    prof = finite_array("profile", profile, (None, 2), min_rows=3)
    if np.any(prof[:, 0] < 0):
        raise ValueError("profile radii must be >= 0")
    if prof[0, 0] != 0.0 or prof[-1, 0] != 0.0:
        raise ValueError("profile must start and end on the axis (r = 0) to close the solid")
    return prof


def revolve_profile(profile, sections: int = 48) -> trimesh.Trimesh:
    """Closed mesh swept by the (r, z) ``profile`` around the z axis.

    The profile must run counter-clockwise in the (r, z) plane seen from +y,
    i.e. from the bottom of the axis outwards and up (as all profiles built in
    :mod:`pptutor.objects.categories` do), so that face normals point out.
    """
    prof = check_profile(profile)
    sections = integer("sections", sections, 8, MAX_SAMPLES)
    mesh = trimesh.creation.revolve(prof, sections=int(sections))
    mesh.merge_vertices()
    if not mesh.is_volume:
        mesh.fix_normals()
    return mesh


def profile_radius_at(profile, z: float) -> float:
    """Largest radius of the profile's outline at height ``z`` (m), by linear interpolation."""
    prof = check_profile(profile)
    z = finite_float("z", z)
    best = 0.0
    for (r0, z0), (r1, z1) in zip(prof[:-1], prof[1:]):
        lo, hi = min(z0, z1), max(z0, z1)
        if lo <= z <= hi:
            r = r0 if hi == lo else r0 + (r1 - r0) * (z - z0) / (z1 - z0)
            best = max(best, max(r0, r1) if hi == lo else r)
    return best


def revolved_slabs(profile, n_slabs: int, sections: int = 24, max_rows: int = 3) -> list[trimesh.Trimesh]:
    """Convex parts covering a solid of revolution: one hull per horizontal slab.

    ``n_slabs`` slabs of equal height span the profile's z range. Each slab's
    points are the profile vertices inside it plus the profile's radius at the
    two cut heights, revolved with ``sections`` samples per turn; at most
    ``max_rows`` interior vertices (plus the widest) are kept per slab, which
    keeps each hull to a few dozen vertices (cheap contacts in pybullet).
    """
    prof = check_profile(profile)
    n_slabs = positive_int("n_slabs", n_slabs, MAX_SAMPLES)
    sections = integer("sections", sections, 3, MAX_SAMPLES)
    max_rows = positive_int("max_rows", max_rows, MAX_SAMPLES)
    z_lo, z_hi = prof[:, 1].min(), prof[:, 1].max()
    cuts = np.linspace(z_lo, z_hi, n_slabs + 1)
    angles = np.linspace(0.0, 2 * np.pi, sections, endpoint=False)
    parts = []
    for a, b in zip(cuts[:-1], cuts[1:]):
        rz = [(profile_radius_at(prof, a), a), (profile_radius_at(prof, b), b)]
        inside = prof[(prof[:, 1] > a) & (prof[:, 1] < b)]
        if len(inside) > max_rows:  # a few rows keep the hull small; keep the widest one
            keep = set(np.linspace(0, len(inside) - 1, max_rows).round().astype(int))
            keep.add(int(np.argmax(inside[:, 0])))
            inside = inside[sorted(keep)]
        rz.extend(map(tuple, inside))
        rz = np.array(rz)
        # circumscribed polygon (contains the round surface); keep the hull 3D on the axis
        r = np.maximum(rz[:, 0], 1e-4) / np.cos(np.pi / sections)
        pts = np.stack([
            np.outer(r, np.cos(angles)).ravel(),
            np.outer(r, np.sin(angles)).ravel(),
            np.repeat(rz[:, 1], len(angles)),
        ], axis=1)
        parts.append(convex_hull(pts))
    return parts


def ring_sectors(r_in: float, r_out: float, z0: float, z1: float, n_sectors: int = 16,
                 arc_points: int = 4) -> list[trimesh.Trimesh]:
    """Convex wedges covering the annular wall r_in <= r <= r_out, z0 <= z <= z1 (m).

    Each wedge is the hull of its outer and inner arcs; the inner face becomes
    chords, which intrude into the hollow by r_in (1 - cos(pi / n_sectors)).
    """
    r_in, r_out = positive_float("r_in", r_in), positive_float("r_out", r_out)
    z0, z1 = finite_float("z0", z0), finite_float("z1", z1)
    if not r_in < r_out:
        raise ValueError(f"need 0 < r_in < r_out, got r_in={r_in}, r_out={r_out}")
    if not z1 > z0:
        raise ValueError(f"need z1 > z0, got z0={z0}, z1={z1}")
    n_sectors = integer("n_sectors", n_sectors, 3, MAX_SAMPLES)
    arc_points = integer("arc_points", arc_points, 2, MAX_SAMPLES)
    parts = []
    step = 2 * np.pi / n_sectors
    for k in range(n_sectors):
        th = np.linspace(k * step, (k + 1) * step, arc_points)
        pts = [(r * np.cos(t), r * np.sin(t), z) for r in (r_in, r_out) for t in th for z in (z0, z1)]
        parts.append(convex_hull(np.array(pts)))
    return parts


def _tube_rings(c: np.ndarray, radius: float, sides: int) -> np.ndarray:
    """(K, sides, 3) circle points around each centreline point, perpendicular to the curve."""
    tangents = np.gradient(c, axis=0)
    tangents /= np.linalg.norm(tangents, axis=1, keepdims=True)
    y = np.array([0.0, 1.0, 0.0])
    normals = np.cross(y, tangents)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    phi = np.linspace(0.0, 2 * np.pi, sides, endpoint=False)
    ring = (np.cos(phi)[None, :, None] * normals[:, None, :]
            + np.sin(phi)[None, :, None] * y[None, None, :])
    return c[:, None, :] + radius * ring


def _centerline(centerline) -> np.ndarray:
    c = finite_array("centerline", centerline, (None, 3), min_rows=2)
    if np.any(np.linalg.norm(np.diff(c, axis=0), axis=1) < 1e-9):
        raise ValueError("centerline must not repeat a point (consecutive points coincide)")
    if np.any(np.abs(c[:, 1]) > 1e-9):
        raise ValueError("centerline must lie in the plane y = 0")
    return c


def tube_mesh(centerline, radius: float, sides: int = 16) -> trimesh.Trimesh:
    """Closed tube of ``radius`` (m) around a planar ``centerline`` (K, 3) in the xz plane.

    Cross-sections are circles perpendicular to the centreline; the two ends
    are closed by flat caps. The centreline must lie in the plane y = 0.
    """
    c = _centerline(centerline)
    radius = positive_float("radius", radius)
    sides = integer("sides", sides, 3, MAX_SAMPLES)
    verts = _tube_rings(c, radius, sides).reshape(-1, 3)
    faces = []
    K = len(c)
    for i in range(K - 1):
        for j in range(sides):
            a, b = i * sides + j, i * sides + (j + 1) % sides
            a2, b2 = a + sides, b + sides
            faces += [[a, b, b2], [a, b2, a2]]
    start, end = len(verts), len(verts) + 1
    verts = np.vstack([verts, c[0], c[-1]])
    for j in range(sides):
        faces.append([start, (j + 1) % sides, j])
        last = (K - 1) * sides
        faces.append([end, last + j, last + (j + 1) % sides])
    mesh = trimesh.Trimesh(verts, np.array(faces), process=True)
    if mesh.volume < 0:
        mesh.invert()
    mesh.fix_normals()
    return mesh


def tube_segments(centerline, radius: float, n_segments: int, sides: int = 12) -> list[trimesh.Trimesh]:
    """Convex parts covering a tube: hulls of ``n_segments`` consecutive stretches of it."""
    c = _centerline(centerline)
    radius = positive_float("radius", radius)
    n_segments = positive_int("n_segments", n_segments)
    sides = integer("sides", sides, 3, MAX_SAMPLES)
    if n_segments >= len(c):
        raise ValueError(f"n_segments must be in [1, {len(c) - 1}], got {n_segments}")
    cuts = np.linspace(0, len(c) - 1, n_segments + 1).round().astype(int)
    rings = _tube_rings(c, radius / np.cos(np.pi / sides), sides)  # circumscribed polygons
    return [convex_hull(rings[a:b + 1].reshape(-1, 3)) for a, b in zip(cuts[:-1], cuts[1:])]


def box_at_base(extents) -> trimesh.Trimesh:
    """Axis-aligned box with ``extents`` (m) whose bottom face is centred on the origin."""
    e = finite_array("extents", extents, (3,))
    if not np.all(e > 0):
        raise ValueError(f"extents must be three positive lengths, got {extents!r}")
    return trimesh.creation.box(extents=e, transform=trimesh.transformations.translation_matrix([0, 0, e[2] / 2]))


@accepts("margin 0 returns a copy of the mesh (no shrinking)", margin="zero")
def shrink_convex(mesh: trimesh.Trimesh, margin: float) -> trimesh.Trimesh:
    """Convex mesh whose face planes are moved ``margin`` (m) inwards.

    Bullet pads every convex collision shape with a collision margin (1 mm
    for URDF meshes); colliding with the shrunk hull plus that padding puts
    contacts back on the true surface, so objects rest at z = 0, not 1 mm up.
    """
    from scipy.spatial import HalfspaceIntersection

    instance("mesh", mesh, trimesh.Trimesh)
    margin = finite_float("margin", margin, 0.0)
    if margin == 0:
        return mesh.copy()
    hull = convex_hull(mesh.vertices)
    n = np.asarray(hull.face_normals)
    offsets = -np.einsum("ij,ij->i", n, hull.triangles[:, 0]) + margin
    inner = hull.vertices.mean(axis=0)
    if np.any(n @ inner + offsets >= 0):
        raise ValueError(f"margin {margin} m is too large for a part of extents {hull.extents}")
    pts = HalfspaceIntersection(np.column_stack([n, offsets]), inner).intersections
    return convex_hull(pts)
