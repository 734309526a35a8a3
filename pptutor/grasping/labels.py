"""Ground-truth grasp labels from the complete object surface (Gualtieri 2021, Sec. 4.1.1, Def 2.4).

The classifier of GPD sees only the partial cloud a sensor returns, but its
training labels come from the whole surface ("full-view" cloud with outward
normals, :func:`pptutor.objects.sampling.full_view_cloud`). A candidate hand
(:mod:`pptutor.grasping.hand` frame: z approach, y closing) is labelled
antipodal when

1. no surface point lies inside a finger or the palm of the open hand (the
   unseen back of an object can block a hand that looked free);
2. the closing region holds surface points, and closing the pads along y
   makes them touch the points of least and greatest y; the *contacts* are
   the surface points within ``contact_tol`` of those two extremes;
3. some left contact and some right contact form an antipodal pair
   (:func:`pptutor.geometry.antipodal.is_antipodal`, friction half-angle
   ``arctan(mu)``), and the jaws would stop at least ``min_width`` apart.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from pptutor.geometry.antipodal import friction_half_angle, is_antipodal
from pptutor.geometry.transforms import check_pose
from pptutor.grasping.hand import HandGeometry, hand_collides, in_box


def antipodal_labels(poses, surface_points, surface_normals, hand: HandGeometry | None = None,
                     mu: float = 0.5, contact_tol: float = 0.003, min_width: float = 0.003) -> np.ndarray:
    """Boolean label (M,) per hand pose ``poses`` (M, 4, 4) against a complete surface cloud.

    ``surface_points`` (N, 3) and outward unit ``surface_normals`` (N, 3) in
    the world frame (m); ``mu`` the friction coefficient; ``contact_tol`` and
    ``min_width`` in metres (see the module docstring for the rule).
    """
    poses = np.asarray(poses, dtype=float)
    if poses.shape == (4, 4):
        poses = poses[None]
    elif poses.size == 0:
        poses = poses.reshape(0, 4, 4)
    if poses.ndim != 3 or poses.shape[1:] != (4, 4):
        raise ValueError(f"poses must have shape (M, 4, 4), got {poses.shape}")
    for T in poses:
        check_pose(T, "poses[i]")
    pts = np.asarray(surface_points, dtype=float)
    nrm = np.asarray(surface_normals, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 3 or nrm.shape != pts.shape:
        raise ValueError(f"surface_points and surface_normals must both be (N, 3), got {pts.shape}, {nrm.shape}")
    if not (np.all(np.isfinite(pts)) and np.all(np.isfinite(nrm))):
        raise ValueError("surface_points and surface_normals must be finite")
    if not contact_tol > 0 or not min_width >= 0:
        raise ValueError(f"contact_tol must be > 0 and min_width >= 0, got {contact_tol}, {min_width}")
    hand = HandGeometry() if hand is None else hand
    half_angle = friction_half_angle(mu)
    lo, hi = hand.boxes()["closing"]
    reach = float(np.linalg.norm(hand.corners(), axis=1).max())
    tree = cKDTree(pts) if len(pts) else None
    labels = np.zeros(len(poses), dtype=bool)
    for m, T in enumerate(poses):
        if tree is None:
            break
        idx = np.asarray(tree.query_ball_point(T[:3, 3], r=reach), dtype=np.int64)
        if idx.size == 0:
            continue
        local = (pts[idx] - T[:3, 3]) @ T[:3, :3]
        if hand_collides(local[None], hand)[0]:
            continue
        inside = in_box(local, lo, hi)
        if not inside.any():
            continue
        y = local[inside, 1]
        if y.max() - y.min() < min_width:
            continue
        chosen = idx[inside]
        left = chosen[y <= y.min() + contact_tol]
        right = chosen[y >= y.max() - contact_tol]
        ok = is_antipodal(pts[left][:, None, :], nrm[left][:, None, :],
                          pts[right][None, :, :], nrm[right][None, :, :], half_angle)
        labels[m] = bool(np.any(ok))
    return labels
