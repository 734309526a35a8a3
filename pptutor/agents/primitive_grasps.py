"""Grasp candidates on fitted shape primitives and the place poses they imply (Gualtieri 2021, Sec. 4.1, 6.2).

Candidates come in the hand frame of :mod:`pptutor.grasping.hand` (TCP at
the pad centre; z approach, y closing), from one of three sources:

* :func:`geometric_grasps` -- a small sampler for cylinders (bottles, pegs):
  for an upright one, horizontal approaches toward the fitted axis at several
  heights and yaws; for a lying one, top-down grasps across the axis.
* :func:`box_grasps` -- top-down grasps across a fitted box's shorter side.
* :func:`gpd_grasps` -- the GPD-style sampler of the perception chapter
  (:func:`pptutor.grasping.sampler.sample_grasps`) on the same cloud.

Either set is filtered by an antipodal check on the visible points
(:func:`pptutor.grasping.labels.antipodal_labels`, the rule of Def. 2.4 with
estimated normals) and by the task: the jaws must fit the bottle, the grasp
must sit at least 4 cm above the bottom (Sec. 5.3.3: bottom grasps cannot be
placed), and the hand must not come from below.

The place pose keeps the hand-object transform of the grasp (Def. 2.2): if
the object is at ``T_obj`` and the hand at ``T_grasp``, the hand holds the
object at ``T_obj^-1 T_grasp`` in the object's frame, and putting the object at
``T_goal`` needs the hand at ``T_place = T_goal T_obj^-1 T_grasp`` (static
pick-and-place, Sec. 2.2; :func:`place_poses`). Bottles are symmetric about
their axis, so the goal's yaw is free and is chosen for reachability.
"""
from __future__ import annotations

import numpy as np

from pptutor.checks import accepts, finite_array, finite_float, instance, positive_float, positive_int, unit_rows
from pptutor.geometry.transforms import check_pose, check_poses, invert_pose, rotation_about_z, translation
from pptutor.grasping.hand import HandGeometry, hand_frame
from pptutor.grasping.labels import antipodal_labels
from pptutor.grasping.sampler import sample_grasps
from pptutor.perception.primitives import BottleEstimate, BoxEstimate

MIN_GRASP_HEIGHT = 0.04   # m above the bottom (Sec. 5.3.3)
JAW_CLEARANCE = 0.008     # m: bottle diameter + this must fit the 85 mm opening
PAD_FRICTION = 0.8        # pybullet's friction between pad (1.0) and objects (0.8): the physics' own cone


@accepts("min_height 0 drops the bottom limit and spreads the heights over the whole body", min_height="zero")
def geometric_grasps(est: BottleEstimate, n_yaw: int = 16, n_heights: int = 4,
                     hand: HandGeometry | None = None, min_height: float = MIN_GRASP_HEIGHT) -> np.ndarray:
    """Candidate TCP poses (M, 4, 4) around an estimated cylinder, best-first within each height.

    Grasps sit at least ``min_height`` m above the bottom (Sec. 5.3.3's 4 cm for bottles).
    """
    instance("est", est, BottleEstimate)
    hand = HandGeometry() if hand is None else instance("hand", hand, HandGeometry)
    n_yaw, n_heights = positive_int("n_yaw", n_yaw, 360), positive_int("n_heights", n_heights, 100)
    min_height = finite_float("min_height", min_height, 0.0)
    max_r = hand.max_half_opening - JAW_CLEARANCE / 2
    out = []
    if est.upright:
        c = est.pose[:3, 3]
        lo = max(min_height + 0.005, 0.25 * est.length) if min_height > 0 else 0.25 * est.length
        hi = 0.65 * est.length if min_height > 0 else 0.8 * est.length
        heights = np.linspace(lo, max(lo, hi), n_heights)
        for z in heights:
            r = est.radius_at(z)
            if r > max_r:
                continue
            # back the hand off so the palm face stays 6 mm outside the surface
            back = max(0.0, r + 0.006 - 0.5 * hand.finger_length)
            for phi in np.linspace(0, 2 * np.pi, n_yaw, endpoint=False):
                a = np.array([np.cos(phi), np.sin(phi), 0.0])
                for up in (np.array([0, 0, 1.0]), np.array([0, 0, -1.0])):
                    out.append(hand_frame(c + [0, 0, z] - back * a, a, up))
    else:
        T = est.pose
        u = T[:3, 2]
        for frac in np.linspace(0.3, 0.8, 2 * n_heights + 3):
            s = frac * est.length
            if s < min_height or est.radius_at(s) > max_r:
                continue
            if est.radius_at(s) < 0.75 * est.max_radius:
                continue  # the neck: a lifted horizontal bottle pivots between the pads there
            # the palm spans +-25 mm along the axis: clear the widest part under it
            near = np.abs(est.slab_s - s) <= 0.025
            r = float(est.slab_r[near].max()) if np.any(near) else est.radius_at(s)
            p = T[:3, 3] + s * u
            # palm face 6 mm above the top of the bottle, fingertips 6 mm above the table
            p[2] = max(p[2] + r + 0.006 - 0.5 * hand.finger_length, 0.5 * hand.finger_length + 0.006)
            for tilt in np.radians([0.0, 20.0, -20.0]):
                # approach down, tilted about the bottle axis
                v = np.cross(u, [0, 0, 1.0])
                a = np.cos(tilt) * np.array([0, 0, -1.0]) + np.sin(tilt) * v
                for up in (u, -u):
                    out.append(hand_frame(p, a, up))
    return np.array(out).reshape(-1, 4, 4)


def box_grasps(est: BoxEstimate, n_yaw: int = 2, hand: HandGeometry | None = None) -> np.ndarray:
    """Top-down TCP poses (M, 4, 4) closing across a fitted box, pads 1.5 cm below its top face.

    The jaws close along the box's shorter horizontal side when it fits the
    opening, else along the longer one; both hand turns (closing +-) are listed.
    """
    instance("est", est, BoxEstimate)
    hand = HandGeometry() if hand is None else instance("hand", hand, HandGeometry)
    n_yaw = positive_int("n_yaw", n_yaw, 8)
    ext = est.extents
    axes = [1, 0] if ext[1] <= ext[0] else [0, 1]      # pose axis to close along, shorter first
    down = np.array([0.0, 0.0, -1.0])
    depth = min(0.015, 0.5 * ext[2])
    centre = est.top - [0.0, 0.0, depth - 0.5 * hand.finger_length]   # TCP is mid-pad
    out = []
    for k in axes:
        if ext[k] + JAW_CLEARANCE > 2 * hand.max_half_opening:
            continue
        closing = est.pose[:3, k]
        up = np.cross(closing, down)            # hand x = y cross z ... chosen so that y = closing
        for sign in (1.0, -1.0)[:n_yaw]:
            out.append(hand_frame(centre, down, sign * up))
    return np.array(out).reshape(-1, 4, 4)


def gpd_grasps(points, normals, rng: np.random.Generator, n_samples: int = 200) -> np.ndarray:
    """Candidate TCP poses from the GPD-style sampler of :mod:`pptutor.grasping.sampler`."""
    cands = sample_grasps(points, normals, rng, n_samples=n_samples,
                          rotations=(0.0, np.pi / 2), table_z=0.002)
    return cands.poses


def antipodal_filter(poses, points, normals, mu: float = PAD_FRICTION) -> np.ndarray:
    """Boolean mask: which ``poses`` pass the antipodal check on the visible cloud (Def 2.4).

    ``mu`` = 0.8 is the friction coefficient pybullet applies between pad (1.0) and bottle (0.8).
    """
    poses = _pose_batch(poses)
    points = finite_array("points", points, (None, 3), min_rows=1)
    normals = unit_rows("normals", normals, shape=(None, 3))
    if normals.shape != points.shape:
        raise ValueError(f"normals must have the shape of points {points.shape}, got {normals.shape}")
    mu = positive_float("mu", mu)
    if len(poses) == 0:
        return np.zeros(0, bool)
    return np.asarray(antipodal_labels(poses, points, normals, mu=mu, contact_tol=0.004), bool)


def _pose_batch(poses) -> np.ndarray:
    """``poses`` as an (M, 4, 4) batch of rigid poses (M may be 0)."""
    if isinstance(poses, (list, tuple)) and len(poses) == 0:
        return np.zeros((0, 4, 4))
    T = check_poses(poses, "poses")
    if T.ndim != 3:
        raise ValueError(f"poses must have shape (M, 4, 4), got {T.shape}")
    return T


@accepts("min_height 0: no limit above the bottom", min_height="zero")
def task_filter(poses, est: BottleEstimate, hand: HandGeometry | None = None,
                min_height: float = MIN_GRASP_HEIGHT) -> np.ndarray:
    """Boolean mask of grasps usable for an upright place: high enough, fitting, not from below."""
    instance("est", est, BottleEstimate)
    hand = HandGeometry() if hand is None else instance("hand", hand, HandGeometry)
    min_height = finite_float("min_height", min_height, 0.0)
    poses = _pose_batch(poses)
    T_inv = invert_pose(est.pose)
    local = np.einsum("ij,mj->mi", T_inv[:3, :3], poses[:, :3, 3]) + T_inv[:3, 3]
    s = local[:, 2]
    radii = np.array([est.radius_at(v) for v in s]) if len(s) else np.zeros(0)
    approach_up = poses[:, 2, 2] > 0.3  # hand moving upward = coming from below
    # after the place the bottle axis is vertical: the hand's approach must not point down into the coaster
    approach_obj = np.einsum("ij,mj->mi", T_inv[:3, :3], poses[:, :3, 2])
    return ((s >= min_height) & (s <= est.length - 0.01)
            & (radii <= hand.max_half_opening - JAW_CLEARANCE / 2) & ~approach_up
            & (approach_obj[:, 2] < 0.5))


def rank_bottle_grasps(poses, est: BottleEstimate, robot_base_xy) -> np.ndarray:
    """Order of ``poses`` on a cylinder: approach pointing away from the robot base first, then near mid-height.

    Returns indices into ``poses`` (M,), best first.
    """
    poses = _pose_batch(poses)
    instance("est", est, BottleEstimate)
    axis_pt = est.pose[:3, 3]
    out_dir = axis_pt[:2] - finite_array("robot_base_xy", robot_base_xy, (2,))
    out_dir = out_dir / max(np.linalg.norm(out_dir), 1e-9)
    a_xy = poses[:, :2, 2]
    away = a_xy @ out_dir
    s = np.einsum("j,mj->m", est.pose[:3, 2], poses[:, :3, 3] - axis_pt)
    mid = -np.abs(s - 0.45 * est.length) / max(est.length, 1e-6)
    score = away + 0.5 * mid
    return np.argsort(-score, kind="stable")


@accepts("clearance 0 sets the base exactly at the goal point", clearance="zero")
def place_poses(T_grasp, object_pose, goal_point, clearance: float = 0.008, n_yaw: int = 12) -> np.ndarray:
    """TCP poses (n_yaw, 4, 4) that set the grasped object upright with its base centre ``clearance`` m
    above ``goal_point`` (3,), one per goal yaw about gravity.

    ``object_pose`` is the object's estimated pose when grasped at TCP pose
    ``T_grasp``; each place is ``T_goal @ inv(object_pose) @ T_grasp``.
    """
    hand_in_obj = invert_pose(check_pose(object_pose, "object_pose")) @ check_pose(T_grasp, "T_grasp")
    c = finite_array("goal_point", goal_point, (3,))
    n_yaw = positive_int("n_yaw", n_yaw, 360)
    clearance = finite_float("clearance", clearance, 0.0, 0.5)
    out = []
    for yaw in np.linspace(0, 2 * np.pi, n_yaw, endpoint=False):
        T_goal = translation([c[0], c[1], c[2] + clearance]) @ rotation_about_z(yaw)
        out.append(T_goal @ hand_in_obj)
    return np.array(out)
