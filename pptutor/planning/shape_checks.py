"""Is this grasp antipodal, is this place stable -- on a given shape (Gualtieri 2021, Defs 2.4-2.5, Sec. 6.3.2, 6.4.2).

The uncertainty-aware costs ask the two geometric questions of the
dissertation's simulation (Sec. 6.4.2) about shapes other than the nominal
completion: Monte Carlo shape samples, and, for the success-prediction
labels, the true object.

* :func:`antipodal_on_shape` -- for hand poses and a cloud with outward
  normals: the closing region holds points, and among the points the pads
  touch first (within :data:`CONTACT_WIDTH` of the extremes along the
  closing axis) some left/right pair has its joining line inside both
  friction cones (Def. 2.4). As in the original MC cost, collisions of the
  hand with the shape are not part of this test.
* :func:`stable_on_table` -- for a cloud (already turned to its place
  orientation): the points within :data:`SUPPORT_TOLERANCE` of the lowest
  one stand for the hull face touching the table, and the vertical line
  through the centre of mass must pass inside their convex hull by at least
  ``margin`` (Def. 2.5).
* :func:`place_contacts` -- three support points t1, t2, t3 of such a place,
  the corners of the largest triangle among the support hull's vertices
  (the three contacts of Fig. 6.6, right, used by the CU cost).

Lengths in metres, angles in radians; clouds (N, 3), poses and transforms 4x4.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from pptutor.checks import accepts, finite_array, finite_float, instance, point_cloud, unit_rows
from pptutor.geometry.antipodal import REGRASP_CONE_HALF_ANGLE
from pptutor.geometry.transforms import check_pose, check_poses
from pptutor.grasping.hand import HandGeometry, in_box

CONTACT_WIDTH = 0.003       #: m, points this close to a pad's first touch are its contacts
SUPPORT_TOLERANCE = 0.003   #: m, points this close to the lowest one touch the table


@accepts("a zero half-angle is the frictionless cone (only exactly opposed contacts count)", half_angle="zero")
@accepts("contact_width 0 keeps only the extreme points along the closing axis as contacts", contact_width="zero")
def antipodal_on_shape(poses, points, normals, half_angle: float = REGRASP_CONE_HALF_ANGLE,
                       hand: HandGeometry | None = None, contact_width: float = CONTACT_WIDTH) -> np.ndarray:
    """Boolean (G,): is each hand pose (G, 4, 4) (world TCP, y closing) antipodal on the cloud?"""
    T = check_poses(finite_array("poses", poses, (None, 4, 4)), "poses")
    pts = point_cloud("points", points, 1)
    nrm = unit_rows("normals", normals, atol=1e-4, shape=(len(pts), 3))
    a = finite_float("half_angle", half_angle, 0.0, np.pi / 2)
    w = finite_float("contact_width", contact_width, 0.0)
    hand = HandGeometry() if hand is None else instance("hand", hand, HandGeometry)
    lo, hi = hand.boxes()["closing"]
    c = np.cos(a) - 1e-12
    local = np.einsum("gij,gni->gnj", T[:, :3, :3], pts[None] - T[:, None, :3, 3])   # (G, N, 3)
    lnrm = np.einsum("gij,ni->gnj", T[:, :3, :3], nrm)
    inside = in_box(local, lo, hi)
    out = np.zeros(len(T), dtype=bool)
    for g in range(len(T)):
        k = np.flatnonzero(inside[g])
        if len(k) < 2:
            continue
        y = local[g, k, 1]
        L, R = k[y <= y.min() + w], k[y >= y.max() - w]
        line = local[g, R][None, :, :] - local[g, L][:, None, :]            # left -> right (|L|, |R|, 3)
        dist = np.linalg.norm(line, axis=-1)
        ok = dist > 1e-9
        cos_l = -np.einsum("lrk,lk->lr", line, lnrm[g, L])                   # inside the left cone
        cos_r = np.einsum("lrk,rk->lr", line, lnrm[g, R])                    # inside the right cone
        out[g] = bool(np.any(ok & (cos_l >= c * dist) & (cos_r >= c * dist)))
    return out


def _support(points: np.ndarray, tol: float) -> np.ndarray:
    return np.flatnonzero(points[:, 2] <= points[:, 2].min() + tol)


@accepts("tol 0 takes only the lowest points as the support", tol="zero")
def stable_on_table(points, com=None, tol: float = SUPPORT_TOLERANCE, margin: float = 0.0) -> bool:
    """Def 2.5 for a cloud in its place orientation: the COM's vertical passes ``margin`` m inside
    the hull of the support points (default COM: the cloud mean)."""
    pts = point_cloud("points", points, 1)
    c = pts.mean(0) if com is None else finite_array("com", com, (3,))
    tol = finite_float("tol", tol, 0.0)
    margin = finite_float("margin", margin, 0.0)
    s = _support(pts, tol)
    if len(s) < 3:
        return False
    try:
        hull = ConvexHull(pts[s, :2])
    except QhullError:          # collinear or coincident support points: no face
        return False
    # equations: n . x + d <= 0 inside, n unit
    return bool(np.all(hull.equations[:, :2] @ c[:2] + hull.equations[:, 2] <= -margin))


@accepts("tol 0 takes only the lowest points as the support", tol="zero")
def stable_at(X, points, com=None, tol: float = SUPPORT_TOLERANCE) -> bool:
    """:func:`stable_on_table` for the cloud moved by the 4x4 place transform ``X``."""
    X = check_pose(X, "X")
    pts = point_cloud("points", points, 1)
    c = pts.mean(0) if com is None else finite_array("com", com, (3,))
    return stable_on_table(pts @ X[:3, :3].T + X[:3, 3], X[:3, :3] @ c + X[:3, 3], tol)


@accepts("tol 0 takes only the lowest points as the support", tol="zero")
def place_contacts(X, points, tol: float = SUPPORT_TOLERANCE) -> np.ndarray:
    """Indices (3,) of three support points of the cloud at place ``X`` (fewer if it has fewer):
    the corners of the largest triangle among the support hull's vertices."""
    X = check_pose(X, "X")
    pts = point_cloud("points", points, 1)
    moved = pts @ X[:3, :3].T + X[:3, 3]
    s = _support(moved, finite_float("tol", tol, 0.0))
    if len(s) <= 3:
        return s
    try:
        v = s[ConvexHull(moved[s, :2]).vertices]
    except QhullError:
        v = s
    if len(v) <= 3:
        return v
    q = moved[v, :2]
    i, j, k = np.array([(a, b, c) for a in range(len(v)) for b in range(a + 1, len(v)) for c in range(b + 1, len(v))]).T
    u, w = q[j] - q[i], q[k] - q[i]
    area = np.abs(u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0])
    best = int(np.argmax(area))
    return v[[i[best], j[best], k[best]]]
