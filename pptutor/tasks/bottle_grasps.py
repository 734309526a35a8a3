"""Grasp candidates on a sensed bottle and the place poses they imply (Gualtieri 2021, Sec. 4.1, 6.2).

Two sources of grasp candidates, both in the hand frame of
:mod:`pptutor.grasping.hand` (TCP at the pad centre; z approach, y closing):

* :func:`geometric_grasps` -- a small sampler specific to bottles: for an
  upright bottle, horizontal approaches toward the fitted axis at several
  heights and yaws; for a lying bottle, top-down grasps across the axis.
* :func:`gpd_grasps` -- the GPD-style sampler of the perception chapter
  (:func:`pptutor.grasping.sampler.sample_grasps`) on the same cloud.

Either set is filtered by an antipodal check on the visible points
(:func:`pptutor.grasping.labels.antipodal_labels`, the rule of Def. 2.4 with
estimated normals) and by the task: the jaws must fit the bottle, the grasp
must sit at least 4 cm above the bottom (Sec. 5.3.3: bottom grasps cannot be
placed), and the hand must not come from below.

The place pose keeps the hand-object transform of the grasp: if the bottle
is at ``T_obj`` and the hand at ``T_grasp``, putting the bottle at ``T_goal``
needs the hand at ``T_goal @ inv(T_obj) @ T_grasp`` (static pick-and-place,
Sec. 2.2). Bottles are symmetric about their axis, so the goal's yaw is free
and is chosen for reachability.
"""
from __future__ import annotations

import numpy as np

from pptutor.geometry.transforms import invert_pose, rotation_about_z, translation
from pptutor.grasping.hand import HandGeometry, hand_frame
from pptutor.tasks.bottle_estimates import BottleEstimate

MIN_GRASP_HEIGHT = 0.04   # m above the bottom (Sec. 5.3.3)
JAW_CLEARANCE = 0.008     # m: bottle diameter + this must fit the 85 mm opening


def geometric_grasps(est: BottleEstimate, n_yaw: int = 16, n_heights: int = 4,
                     hand: HandGeometry | None = None) -> np.ndarray:
    """Candidate TCP poses (M, 4, 4) around the estimated bottle, best-first within each height."""
    hand = HandGeometry() if hand is None else hand
    max_r = hand.max_half_opening - JAW_CLEARANCE / 2
    out = []
    if est.upright:
        c = est.pose[:3, 3]
        lo, hi = max(MIN_GRASP_HEIGHT + 0.005, 0.25 * est.length), 0.65 * est.length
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
            if s < MIN_GRASP_HEIGHT or est.radius_at(s) > max_r:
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


def gpd_grasps(points, normals, rng: np.random.Generator, n_samples: int = 200) -> np.ndarray:
    """Candidate TCP poses from the GPD-style sampler of :mod:`pptutor.grasping.sampler`."""
    from pptutor.grasping.sampler import sample_grasps

    cands = sample_grasps(points, normals, rng, n_samples=n_samples,
                          rotations=(0.0, np.pi / 2), table_z=0.002)
    return cands.poses


def antipodal_filter(poses, points, normals, mu: float = 0.8) -> np.ndarray:
    """Boolean mask: which ``poses`` pass the antipodal check on the visible cloud (Def 2.4).

    ``mu`` = 0.8 is the friction coefficient pybullet applies between pad (1.0) and bottle (0.8).
    """
    from pptutor.grasping.labels import antipodal_labels

    if len(poses) == 0:
        return np.zeros(0, bool)
    return np.asarray(antipodal_labels(poses, points, normals, mu=mu, contact_tol=0.004), bool)


def task_filter(poses, est: BottleEstimate, hand: HandGeometry | None = None) -> np.ndarray:
    """Boolean mask of grasps usable for an upright place: high enough, fitting, not from below."""
    hand = HandGeometry() if hand is None else hand
    poses = np.asarray(poses, float).reshape(-1, 4, 4)
    T_inv = invert_pose(est.pose)
    local = np.einsum("ij,mj->mi", T_inv[:3, :3], poses[:, :3, 3]) + T_inv[:3, 3]
    s = local[:, 2]
    radii = np.array([est.radius_at(v) for v in s]) if len(s) else np.zeros(0)
    approach_up = poses[:, 2, 2] > 0.3  # hand moving upward = coming from below
    # after the place the bottle axis is vertical: the hand's approach must not point down into the coaster
    approach_obj = np.einsum("ij,mj->mi", T_inv[:3, :3], poses[:, :3, 2])
    return ((s >= MIN_GRASP_HEIGHT) & (s <= est.length - 0.01)
            & (radii <= hand.max_half_opening - JAW_CLEARANCE / 2) & ~approach_up
            & (approach_obj[:, 2] < 0.5))


def rank_grasps(poses, est: BottleEstimate, robot_base_xy) -> np.ndarray:
    """Order of ``poses``: approach pointing away from the robot base first, then grasp near mid-height."""
    poses = np.asarray(poses, float).reshape(-1, 4, 4)
    axis_pt = est.pose[:3, 3]
    out_dir = axis_pt[:2] - np.asarray(robot_base_xy, float)
    out_dir = out_dir / max(np.linalg.norm(out_dir), 1e-9)
    a_xy = poses[:, :2, 2]
    away = a_xy @ out_dir
    s = np.einsum("j,mj->m", est.pose[:3, 2], poses[:, :3, 3] - axis_pt)
    mid = -np.abs(s - 0.45 * est.length) / max(est.length, 1e-6)
    score = away + 0.5 * mid
    return np.argsort(-score, kind="stable")


def place_poses(T_grasp, est: BottleEstimate, coaster_top, clearance: float = 0.008,
                n_yaw: int = 12) -> np.ndarray:
    """TCP poses (n_yaw, 4, 4) that set the grasped bottle upright with its bottom ``clearance`` m
    above the coaster's top-face centre ``coaster_top`` (3,), one per goal yaw about gravity."""
    hand_in_obj = invert_pose(est.pose) @ np.asarray(T_grasp, float)
    c = np.asarray(coaster_top, float)
    out = []
    for yaw in np.linspace(0, 2 * np.pi, n_yaw, endpoint=False):
        T_goal = translation([c[0], c[1], c[2] + clearance]) @ rotation_about_z(yaw)
        out.append(T_goal @ hand_in_obj)
    return np.array(out)
