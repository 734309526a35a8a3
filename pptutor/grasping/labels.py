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
   the surface points within ``contact_tol`` of those two extremes, and the
   jaws stop at least ``min_width`` apart;
3. some left contact and some right contact form an antipodal pair: both
   contact angles (:func:`pptutor.geometry.antipodal.contact_angles`, the
   angle between the squeeze line and each inward normal) are at most the
   friction cone's half-angle.

Rule 3 is a threshold on one number per candidate,
:func:`required_half_angle` -- the smallest half-angle at which the grasp is
antipodal -- so the labels of every cone come from one pass over the surface.

Which cone: Sec. 4.1.1 checks "the antipodal conditions of Def 2.4" on the
complete view but states no cone for GPD's labels (it refers to the GPD
papers), and Table 5.6, the GPD grasp rates chapter 05 compares with, names
only Def 2.4. The dissertation's stated cone for the same bottle grasps is
the 30-degree cone of Sec. 5.3.3, footnote 7
(:data:`pptutor.geometry.antipodal.BOTTLE_CONE_HALF_ANGLE`), which is
:data:`GPD_LABEL_HALF_ANGLE`.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from pptutor.checks import accepts, finite_array, finite_float, instance, point_cloud, unit_rows
from pptutor.geometry.antipodal import BOTTLE_CONE_HALF_ANGLE, contact_angles, friction_half_angle
from pptutor.geometry.transforms import check_pose
from pptutor.grasping.hand import HandGeometry, hand_collides, in_box

#: Friction-cone half-angle (rad) of the detector's training labels: the 30-degree cone
#: (15-degree half-angle) of Sec. 5.3.3, footnote 7 (see the module docstring for why).
GPD_LABEL_HALF_ANGLE = BOTTLE_CONE_HALF_ANGLE


def _poses(poses) -> np.ndarray:
    arr = finite_array("poses", poses)
    if arr.shape == (4, 4):
        arr = arr[None]
    elif arr.size == 0:
        arr = arr.reshape(0, 4, 4)
    if arr.ndim != 3 or arr.shape[1:] != (4, 4):
        raise ValueError(f"poses must have shape (M, 4, 4), got {arr.shape}")
    for T in arr:
        check_pose(T, "poses[i]")
    return arr


@accepts("min_width = 0 lets the jaws close fully", min_width="zero")
def required_half_angle(poses, surface_points, surface_normals, hand: HandGeometry | None = None,
                        contact_tol: float = 0.003, min_width: float = 0.003) -> np.ndarray:
    """Smallest friction-cone half-angle (rad, (M,)) at which each hand pose is antipodal.

    ``poses`` (M, 4, 4) hand-to-world; ``surface_points`` (N, 3) and outward unit
    ``surface_normals`` (N, 3) of the complete surface, world frame (m);
    ``contact_tol`` and ``min_width`` in metres. For a hand that passes rules
    1 and 2 of the module docstring the value is ``min over left/right contact
    pairs of max(theta_left, theta_right)``, in [0, pi]; ``inf`` where the
    open hand collides, the closing region is empty or the jaws would close
    to less than ``min_width``. A pose is antipodal under a cone of
    half-angle a exactly when this value is <= a.
    """
    poses = _poses(poses)
    pts = point_cloud("surface_points", surface_points, min_points=0)
    nrm = unit_rows("surface_normals", surface_normals, shape=(None, 3))
    if nrm.shape != pts.shape:
        raise ValueError(f"surface_normals must have the shape of surface_points {pts.shape}, got {nrm.shape}")
    contact_tol = finite_float("contact_tol", contact_tol, 0.0, open_low=True)
    min_width = finite_float("min_width", min_width, 0.0)
    hand = HandGeometry() if hand is None else instance("hand", hand, HandGeometry)
    lo, hi = hand.boxes()["closing"]
    reach = float(np.linalg.norm(hand.corners(), axis=1).max())
    out = np.full(len(poses), np.inf)
    if len(pts) == 0:
        return out
    tree = cKDTree(pts)
    for m, T in enumerate(poses):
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
        t1, t2 = contact_angles(pts[left][:, None, :], nrm[left][:, None, :],
                                pts[right][None, :, :], nrm[right][None, :, :])
        out[m] = float(np.min(np.maximum(t1, t2)))
    return out


@accepts("min_width = 0 lets the jaws close fully", min_width="zero")
def antipodal_labels(poses, surface_points, surface_normals, hand: HandGeometry | None = None,
                     half_angle: float | None = None, contact_tol: float = 0.003, min_width: float = 0.003,
                     *, mu: float | None = None) -> np.ndarray:
    """Boolean label (M,) per hand pose ``poses`` (M, 4, 4) against a complete surface cloud.

    The cone is ``half_angle`` (rad; default :data:`GPD_LABEL_HALF_ANGLE`, the
    30-degree cone) or, instead, a Coulomb coefficient ``mu`` (half-angle
    ``arctan(mu)``); give at most one. Other arguments as
    :func:`required_half_angle`, whose value this thresholds.
    """
    if half_angle is not None and mu is not None:
        raise ValueError("give half_angle or mu, not both")
    if mu is not None:
        half = friction_half_angle(finite_float("mu", mu, 0.0))
    else:
        half = GPD_LABEL_HALF_ANGLE if half_angle is None else finite_float("half_angle", half_angle, 0.0, np.pi)
    return required_half_angle(poses, surface_points, surface_normals, hand, contact_tol, min_width) <= half
