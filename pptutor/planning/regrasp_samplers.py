"""Grasp and temporary-place samples on a completed object cloud (Gualtieri 2021, Alg 6.1 lines 3-4).

The regrasp planner never sees a mesh: it gets one completed point cloud per
object (points on the whole surface with outward normals, world frame, the
object at its start pose) and proposes two kinds of samples on it.

* **Grasps** (Def 2.4). Two cloud points whose joining segment lies inside
  both friction cones (half-angle :data:`~pptutor.geometry.antipodal.REGRASP_CONE_HALF_ANGLE`,
  the 24 degree cone of Sec. 6.4.2) fix the hand's closing axis; the hand is
  centred between them, turned by a random angle about that axis and slid by
  a random offset along its approach direction. A sample is kept only when
  the hand's boxes (:mod:`pptutor.grasping.hand`) hold no cloud point, and the
  points the pads would actually touch (the extremes along the closing
  axis) contain an antipodal pair: the first pair is a guess, the contacts
  are checked again at the final pose.
* **Temporary places** (Def 2.5). A face of the cloud's convex hull can rest
  on the table when the ray from the centre of mass along gravity (the face
  normal once the face points down) passes through the face's interior. A
  place turns such a face to point down, adds a random yaw about gravity and
  puts the object on the table with its centre of mass above a chosen spot.

Conventions. The hand frame is the one of :mod:`pptutor.grasping.hand`
(z approach, y closing, TCP at the pad centre). Grasp poses are world TCP
poses for the object at its start pose. A place is the 4x4 transform that
moves the start cloud to its new pose, so the hand at place ``X`` is
``X @ grasp``. Lengths in metres, angles in radians.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError, cKDTree

from pptutor.checks import (accepts, as_rng, finite_array, finite_float, instance, int_array, nonneg_int, point_cloud,
                            positive_float, sequence, unit_rows)
from pptutor.geometry.antipodal import REGRASP_CONE_HALF_ANGLE, contact_angles
from pptutor.geometry.placement import RELATIVE_TOLERANCE, HullFace, support_margin
from pptutor.geometry.transforms import check_poses, rotation_about_z
from pptutor.grasping.hand import HandGeometry, hand_collides, in_box

#: narrowest contact pair the planner grasps (m): rims and thin handles are left alone
MIN_GRASP_WIDTH = 0.012
#: contacts are the cloud points within this distance (m) of a pad's first touch
CONTACT_TOLERANCE = 0.003
#: a support face is used when the centre of mass projects this far (m) inside its border
MIN_SUPPORT_MARGIN = 0.005
#: most cloud points :func:`antipodal_pairs` takes (it tests all N^2 / 2 pairs at once; the planner keeps 400)
MAX_PAIR_POINTS = 5000

_FRICTIONLESS = "a zero half-angle is the frictionless cone (only exactly opposed contacts count)"
_NO_MIN_WIDTH = "min_width 0 sets no narrowest width (coincident points are never a pair)"
_EXTREMES_ONLY = "contact_tol 0 keeps only the extreme points along the closing axis as contacts"
_SAMPLES_ARE_A_CONTAINER = ("a container of samples (tests fill it with placeholder matrices): rigidity is checked "
                            "where poses are made (grasp_pose, place_on_face, the arrangement goals) and where a "
                            "place is judged (shape_checks)")


def _hand(hand) -> HandGeometry:
    return HandGeometry() if hand is None else instance("hand", hand, HandGeometry)


@accepts(_SAMPLES_ARE_A_CONTAINER, poses="pose")
@dataclass(frozen=True)
class GraspSamples:
    """Grasps on one object: ``poses`` (M, 4, 4) world TCP poses at the start pose, and the
    cloud indices ``contacts`` (M, 2) of the (left, right) pad contacts used for their costs."""

    poses: np.ndarray
    contacts: np.ndarray

    def __post_init__(self) -> None:
        poses = finite_array("poses", self.poses, (None, 4, 4))
        contacts = int_array("contacts", self.contacts, (None, 2), low=0)
        if len(contacts) != len(poses):
            raise ValueError(f"contacts must hold one (left, right) pair per row of poses ({len(poses)}), "
                             f"got {len(contacts)}")
        object.__setattr__(self, "poses", poses)
        object.__setattr__(self, "contacts", contacts)

    def __len__(self) -> int:
        return len(self.poses)

    def select(self, index) -> "GraspSamples":
        """Subset by boolean mask or index array."""
        return GraspSamples(self.poses[index], self.contacts[index])

    @staticmethod
    def empty() -> "GraspSamples":
        return GraspSamples(np.zeros((0, 4, 4)), np.zeros((0, 2), dtype=np.int64))

    def concat(self, other: "GraspSamples") -> "GraspSamples":
        instance("other", other, GraspSamples)
        return GraspSamples(np.concatenate([self.poses, other.poses]),
                            np.concatenate([self.contacts, other.contacts]))


@accepts(_SAMPLES_ARE_A_CONTAINER, transforms="pose")
@dataclass(frozen=True)
class PlaceSamples:
    """Places of one object: ``transforms`` (K, 4, 4) moving the start cloud to each place, and
    for each the cloud indices of the hull face it rests on (``support`` tuples, for place costs)."""

    transforms: np.ndarray
    support: tuple[tuple[int, ...], ...]

    def __post_init__(self) -> None:
        X = finite_array("transforms", self.transforms, (None, 4, 4))
        support = instance("support", self.support, tuple, "tuple of index tuples (one per transform)")
        if len(support) != len(X):
            raise ValueError(f"support must hold one index tuple per row of transforms ({len(X)}), "
                             f"got {len(support)}")
        for k, face in enumerate(support):
            instance(f"support[{k}]", face, tuple, "tuple of cloud indices")
            if face and int_array(f"support[{k}]", face, (None,)).min() < 0:
                raise ValueError(f"support[{k}] must hold cloud indices >= 0, got {face!r}")
        object.__setattr__(self, "transforms", X)

    def __len__(self) -> int:
        return len(self.transforms)

    @staticmethod
    def empty() -> "PlaceSamples":
        return PlaceSamples(np.zeros((0, 4, 4)), ())


@accepts(_FRICTIONLESS, half_angle="zero")
@accepts(_NO_MIN_WIDTH, min_width="zero")
def antipodal_pairs(points, normals, half_angle: float = REGRASP_CONE_HALF_ANGLE,
                    max_width: float | None = None, min_width: float = MIN_GRASP_WIDTH) -> np.ndarray:
    """Index pairs (K, 2), i < j, of cloud points that could be antipodal contacts (Def 2.4).

    The segment from point i to point j must lie within ``half_angle`` of both
    inward normals, and the points must be between ``min_width`` and
    ``max_width`` apart (default: the open hand, 2 x 42.5 mm). All N^2 pairs
    are tested at once, so keep clouds to a few hundred points.
    """
    pts = point_cloud("points", points, 2)
    if len(pts) > MAX_PAIR_POINTS:
        raise ValueError(f"points must hold at most {MAX_PAIR_POINTS} points (all pairs are tested at once), "
                         f"got {len(pts)}")
    nrm = unit_rows("normals", normals, shape=(None, 3))
    if nrm.shape != pts.shape:
        raise ValueError(f"normals must have the shape of points {pts.shape}, got {nrm.shape}")
    a = finite_float("half_angle", half_angle, 0.0, np.pi / 2)
    hi = 2 * HandGeometry().max_half_opening if max_width is None else finite_float("max_width", max_width, 0.0)
    lo = finite_float("min_width", min_width, 0.0)
    i, j = np.triu_indices(len(pts), k=1)
    d = pts[j] - pts[i]
    dist = np.linalg.norm(d, axis=1)
    c = np.cos(a) - 1e-12
    ok = (dist >= max(lo, 1e-9)) & (dist <= hi)
    ok &= -np.einsum("ij,ij->i", d, nrm[i]) >= c * dist
    ok &= np.einsum("ij,ij->i", d, nrm[j]) >= c * dist
    return np.stack([i[ok], j[ok]], axis=1).astype(np.int64)


def grasp_pose(p_left, p_right, angle, offset) -> np.ndarray:
    """TCP pose closing along ``p_right - p_left``, approach turned by ``angle`` about that axis,
    centre moved ``offset`` m along the approach from the contacts' midpoint.

    Broadcasts: points (..., 3) and angles/offsets (...) give poses (..., 4, 4)."""
    pl, pr = finite_array("p_left", p_left, (..., 3)), finite_array("p_right", p_right, (..., 3))
    angle, offset = finite_array("angle", angle), finite_array("offset", offset)
    try:
        batch = np.broadcast_shapes(pl.shape[:-1], pr.shape[:-1], angle.shape, offset.shape)
    except ValueError:
        raise ValueError(f"p_left {pl.shape}, p_right {pr.shape}, angle {angle.shape} and offset {offset.shape} "
                         "must broadcast (points (..., 3), angles and offsets (...))") from None
    if np.any(np.linalg.norm(pr - pl, axis=-1) < 1e-12):
        raise ValueError("p_left and p_right must be distinct points (they fix the closing axis)")
    y = np.broadcast_to(pr - pl, batch + (3,))
    y = y / np.linalg.norm(y, axis=-1, keepdims=True)
    helper = np.eye(3)[np.argmin(np.abs(y), axis=-1)]
    z0 = np.cross(y, helper)
    z0 /= np.linalg.norm(z0, axis=-1, keepdims=True)
    ang = np.asarray(angle, float)[..., None]
    z = np.cos(ang) * z0 + np.sin(ang) * np.cross(y, z0)
    T = np.zeros(y.shape[:-1] + (4, 4))
    T[..., :3, 0], T[..., :3, 1], T[..., :3, 2] = np.cross(y, z), y, z
    T[..., :3, 3] = 0.5 * (pl + pr) + np.asarray(offset, float)[..., None] * z
    T[..., 3, 3] = 1.0
    return T


@accepts(_FRICTIONLESS, half_angle="zero")
@accepts(_NO_MIN_WIDTH, min_width="zero")
@accepts(_EXTREMES_ONLY, contact_tol="zero")
def grasp_contacts(poses, points, normals, half_angle: float = REGRASP_CONE_HALF_ANGLE,
                   hand: HandGeometry | None = None, contact_tol: float = CONTACT_TOLERANCE,
                   min_width: float = MIN_GRASP_WIDTH) -> tuple[np.ndarray, np.ndarray]:
    """(ok (M,), contacts (M, 2)) for hand ``poses`` (M, 4, 4) closing on the cloud.

    A hand is ok when no point lies in a finger or the palm, the closing
    region holds points at least ``min_width`` apart along y, and among the
    points within ``contact_tol`` of the two pads' first touch some (left,
    right) pair is antipodal. ``contacts`` is that pair with the smallest
    worse contact angle (the most centred in both cones); -1 where not ok.
    """
    poses = check_poses(finite_array("poses", poses, (None, 4, 4)), "poses")
    pts = point_cloud("points", points, 2)
    nrm = unit_rows("normals", normals, shape=(None, 3))
    if nrm.shape != pts.shape:
        raise ValueError(f"normals must have the shape of points {pts.shape}, got {nrm.shape}")
    half_angle = finite_float("half_angle", half_angle, 0.0, np.pi / 2)
    hand = _hand(hand)
    contact_tol = finite_float("contact_tol", contact_tol, 0.0)
    min_width = finite_float("min_width", min_width, 0.0)
    lo, hi = hand.boxes()["closing"]
    reach = float(np.linalg.norm(hand.corners(), axis=1).max())
    tree = cKDTree(pts)
    ok = np.zeros(len(poses), dtype=bool)
    contacts = -np.ones((len(poses), 2), dtype=np.int64)
    for m, T in enumerate(poses):
        idx = np.asarray(tree.query_ball_point(T[:3, 3], r=reach), dtype=np.int64)
        if idx.size < 2:
            continue
        local = (pts[idx] - T[:3, 3]) @ T[:3, :3]
        if hand_collides(local[None], hand)[0]:
            continue
        inside = in_box(local, lo, hi)
        y = local[inside, 1]
        if y.size < 2 or y.max() - y.min() < min_width:
            continue
        chosen = idx[inside]
        left, right = chosen[y <= y.min() + contact_tol], chosen[y >= y.max() - contact_tol]
        t1, t2 = contact_angles(pts[left][:, None], nrm[left][:, None], pts[right][None], nrm[right][None])
        worst = np.maximum(t1, t2)
        k = np.unravel_index(int(np.argmin(worst)), worst.shape)
        if worst[k] <= half_angle + 1e-12:
            ok[m] = True
            contacts[m] = (left[k[0]], right[k[1]])
    return ok, contacts


@accepts(_FRICTIONLESS, half_angle="zero")
@accepts(_NO_MIN_WIDTH, min_width="zero")
@accepts(_EXTREMES_ONLY, contact_tol="zero")
@accepts("zero samples is an empty set", n_samples="zero")
def sample_grasps(points, normals, rng, n_samples: int, half_angle: float = REGRASP_CONE_HALF_ANGLE,
                  pairs=None, hand: HandGeometry | None = None, min_width: float = MIN_GRASP_WIDTH,
                  contact_tol: float = CONTACT_TOLERANCE, com=None,
                  max_com_offset: float | None = None) -> GraspSamples:
    """Up to ``n_samples`` antipodal, collision-free grasps on the cloud (Alg 6.1 line 3).

    For each sample: a random pair from :func:`antipodal_pairs` (pass
    ``pairs`` to reuse them across iterations), a rotation about the closing
    axis uniform in [0, 2 pi) and an approach offset uniform in
    [-finger_length/2, finger_length/2]; then :func:`grasp_contacts` keeps the
    samples whose real contacts are antipodal, the hand is moved along its
    closing axis to the middle of those contacts, and the check is repeated.
    With ``max_com_offset`` (m), grasps whose closing axis passes farther
    than that from the centre of mass ``com`` are dropped as well: pads that
    touch the object in small patches cannot stop it from pivoting about that
    axis under its own weight (a physics concern the geometric conditions of
    Def. 2.4 do not see). Uses only ``rng``.
    """
    rng = as_rng("rng", rng)
    n = nonneg_int("n_samples", n_samples, 100_000)
    pts = point_cloud("points", points, 2)
    hand = _hand(hand)
    finite_float("half_angle", half_angle, 0.0, np.pi / 2)
    finite_float("min_width", min_width, 0.0)
    finite_float("contact_tol", contact_tol, 0.0)
    if com is not None:
        finite_array("com", com, (3,))
    if max_com_offset is not None:
        max_com_offset = finite_float("max_com_offset", max_com_offset, 0.0)
    if pairs is None:
        pairs = antipodal_pairs(pts, normals, half_angle, min_width=min_width)
    pairs = int_array("pairs", pairs, low=0, high=len(pts) - 1)
    if pairs.size == 0:
        pairs = pairs.reshape(0, 2)
    if pairs.ndim != 2 or pairs.shape[1] != 2:
        raise ValueError(f"pairs must be (K, 2) index pairs into points, got shape {pairs.shape}")
    half = 0.5 * hand.finger_length
    if n == 0 or len(pairs) == 0:
        return GraspSamples.empty()
    pick = rng.integers(0, len(pairs), size=n)
    angles = rng.uniform(0.0, 2 * np.pi, size=n)
    offsets = rng.uniform(-half, half, size=n)
    poses = grasp_pose(pts[pairs[pick, 0]], pts[pairs[pick, 1]], angles, offsets)
    if max_com_offset is not None:    # (centring along the closing axis below keeps the axis)
        d = centre_of_mass(pts, com) - poses[:, :3, 3]
        along = np.einsum("mi,mi->m", d, poses[:, :3, 1])
        off = np.linalg.norm(d - along[:, None] * poses[:, :3, 1], axis=1)
        poses = poses[off <= max_com_offset]
    ok, contacts = grasp_contacts(poses, pts, normals, half_angle, hand, contact_tol, min_width)
    poses, contacts = poses[ok], contacts[ok]
    # centre the hand between the real contacts: pads close symmetrically and would push the
    # object sideways otherwise; then check the moved hand again
    for m, (T, (l, r)) in enumerate(zip(poses, contacts)):
        mid = 0.5 * ((pts[l] - T[:3, 3]) @ T[:3, 1] + (pts[r] - T[:3, 3]) @ T[:3, 1])
        poses[m, :3, 3] = T[:3, 3] + mid * T[:3, 1]
    ok, contacts = grasp_contacts(poses, pts, normals, half_angle, hand, contact_tol, min_width)
    return GraspSamples(poses[ok], contacts[ok])


@dataclass(frozen=True)
class SupportFace:
    """A hull face the object can rest on: outward unit ``normal``, the cloud indices of its
    ``vertices`` and the ``margin`` (m) by which the COM's projection lies inside it."""

    normal: np.ndarray
    vertices: tuple[int, ...]
    margin: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "normal", unit_rows("normal", self.normal, shape=(3,)))
        instance("vertices", self.vertices, tuple, "tuple of cloud indices")
        if len(self.vertices) < 3 or int_array("vertices", self.vertices, (None,)).min() < 0:
            raise ValueError(f"vertices must hold at least 3 cloud indices >= 0, got {self.vertices!r}")
        positive_float("margin", self.margin)


def centre_of_mass(points, com=None) -> np.ndarray:
    """``com`` when given, else the cloud mean: uniform density over a surface sampled
    uniformly by area (the planner's estimate from a completed cloud)."""
    pts = point_cloud("points", points, 1)
    return pts.mean(axis=0) if com is None else finite_array("com", com, (3,))


@accepts("min_margin 0 keeps every face under the centre of mass", min_margin="zero")
def support_faces(points, com=None, min_margin: float = MIN_SUPPORT_MARGIN,
                  flat_tol: float = 0.0) -> list[SupportFace]:
    """Hull faces of the cloud hit by the COM ray along their outward normal (Def 2.5).

    Faces are hull faces with coplanar triangles merged, as in
    :func:`pptutor.geometry.placement.hull_faces` (only those under the COM's
    projection are assembled); a face is kept when the COM projects at least
    ``min_margin`` m inside its border, so thin slivers of a curved hull, on
    which a real object would roll, are left out. With ``flat_tol`` > 0 (m) a
    face is every hull vertex within that distance of the triangle's plane:
    a noisy cloud (a learned completion, chapter 10) has no exactly coplanar
    triangles, but its flat sides are flat to within a few millimetres.
    """
    pts = point_cloud("points", points, 4)
    c = centre_of_mass(pts, com)
    m = finite_float("min_margin", min_margin, 0.0)
    flat_tol = finite_float("flat_tol", flat_tol, 0.0)
    try:
        hull = ConvexHull(pts)
    except QhullError as err:
        raise ValueError(f"points are degenerate (all on a line or plane): {err}") from None
    # only faces with a hull triangle under the COM's projection can hold it (barycentric test,
    # all triangles at once); merge coplanar neighbours of those and measure the margin
    tri = pts[hull.simplices]
    n, off = hull.equations[:, :3], hull.equations[:, 3]
    q = c[None] - (np.einsum("ij,j->i", n, c) + off)[:, None] * n
    a, b = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    w = q - tri[:, 0]
    aa, ab, bb = np.einsum("ij,ij->i", a, a), np.einsum("ij,ij->i", a, b), np.einsum("ij,ij->i", b, b)
    wa, wb = np.einsum("ij,ij->i", w, a), np.einsum("ij,ij->i", w, b)
    den = np.where(np.abs(aa * bb - ab * ab) > 0, aa * bb - ab * ab, np.inf)
    u, v = (bb * wa - ab * wb) / den, (aa * wb - ab * wa) / den
    hit = np.flatnonzero((u >= -1e-9) & (v >= -1e-9) & (u + v <= 1 + 1e-9))
    tol = RELATIVE_TOLERANCE * max(float(np.ptp(pts, axis=0).max()), 1e-12)
    out, done = [], set()
    for t in hit:
        if t in done:
            continue
        same = np.flatnonzero((n @ n[t] > 1.0 - 1e-9) & (np.abs(off - off[t]) <= tol))
        done.update(int(k) for k in same)
        verts = {int(i) for i in hull.simplices[same].ravel()}
        if flat_tol > 0:       # thick face: hull vertices near the plane; hit triangles made of them are done
            near = hull.vertices[pts[hull.vertices] @ n[t] + off[t] >= -flat_tol]
            verts |= {int(i) for i in near}
            done.update(int(k) for k in hit if set(hull.simplices[k].tolist()) <= verts)
        face = HullFace(n[t] / np.linalg.norm(n[t]), float(off[t]), tuple(sorted(verts)))
        margin = support_margin(pts, c, face)
        if margin > m:
            out.append(SupportFace(face.normal.copy(), face.vertices, float(margin)))
    return out


def place_on_face(points, normal, yaw: float, position_xy, com=None, table_z: float = 0.0) -> np.ndarray:
    """Transform (4, 4) resting the cloud on the face with outward ``normal``: the normal turned
    to point down, then ``yaw`` rad about gravity, the COM above ``position_xy``, the lowest
    point on the plane ``z = table_z``."""
    pts = point_cloud("points", points, 1)
    n = unit_rows("normal", normal, shape=(3,))
    c = centre_of_mass(pts, com)
    xy = finite_array("position_xy", position_xy, (2,))
    yaw, table_z = finite_float("yaw", yaw), finite_float("table_z", table_z)
    # rotation taking n to -z (Rodrigues about n x -z; a half turn about x when n = +z)
    down = np.array([0.0, 0.0, -1.0])
    v, cos = np.cross(n, down), float(n @ down)
    if np.linalg.norm(v) < 1e-12:
        R = np.eye(3) if cos > 0 else np.diag([1.0, -1.0, -1.0])
    else:
        K = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
        R = np.eye(3) + K + K @ K / (1.0 + cos)
    R = rotation_about_z(float(yaw))[:3, :3] @ R
    moved = (pts - c) @ R.T
    X = np.eye(4)
    X[:3, :3] = R
    X[:3, 3] = np.array([xy[0], xy[1], float(table_z) - moved[:, 2].min()]) - R @ c
    return X


@accepts("min_margin 0 keeps every face under the centre of mass", min_margin="zero")
@accepts("zero samples is an empty set", n_samples="zero")
def sample_temporary_places(points, rng, n_samples: int, position_xy, com=None,
                            faces: list[SupportFace] | None = None,
                            min_margin: float = MIN_SUPPORT_MARGIN, table_z: float = 0.0) -> PlaceSamples:
    """``n_samples`` stable places at ``position_xy`` (Alg 6.1 line 4, Def 2.5).

    Each picks a support face uniformly at random (pass ``faces`` from
    :func:`support_faces` to reuse them) and a yaw uniform in [0, 2 pi); the
    lowest point goes to height ``table_z`` (a small clearance above the table).
    Uses only ``rng``. Returns an empty set when the cloud has no support face.
    """
    rng = as_rng("rng", rng)
    n = nonneg_int("n_samples", n_samples, 100_000)
    pts = point_cloud("points", points, 4)
    finite_array("position_xy", position_xy, (2,))
    centre_of_mass(pts, com)
    finite_float("min_margin", min_margin, 0.0)
    finite_float("table_z", table_z)
    if faces is None:
        faces = support_faces(pts, com, min_margin)
    else:
        faces = sequence("faces", faces, of=SupportFace)
    if n == 0 or not faces:
        return PlaceSamples.empty()
    pick = rng.integers(0, len(faces), size=n)
    yaws = rng.uniform(0.0, 2 * np.pi, size=n)
    X = np.array([place_on_face(pts, faces[k].normal, y, position_xy, com, table_z) for k, y in zip(pick, yaws)])
    return PlaceSamples(X, tuple(faces[k].vertices for k in pick))
