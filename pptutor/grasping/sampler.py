"""Step 1 of grasp pose detection: sample hand poses from a point cloud (Gualtieri 2021, Alg 4.1).

GPD does not search all of SE(3). It proposes hands where the cloud suggests
a grasp could work, with three heuristics (Sec. 4.1.1):

1. pick a random point of the cloud as the hand's position;
2. use the estimated surface normal there, reversed, as the approach
   direction (the hand's z axis) and the axis of least curvature as the
   hand's up direction (x axis, see :mod:`pptutor.grasping.hand`);
3. slide the hand along the approach: start with the point deep between the
   fingers, next to the palm, and back off in small steps until no point of
   the cloud lies inside a finger or the palm. Keep the hand if its closing
   region then holds enough points and (optionally) the hand stays above the
   table.

Only points the sensor saw are used here: the candidates are guesses that
step 2 (:mod:`pptutor.grasping.classifier`) accepts or rejects.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from pptutor.checks import as_rng, finite_array, instance, finite_float, int_array, point_cloud, positive_float, \
    positive_int, unit_rows
from pptutor.geometry.pointcloud import curvature_axes
from pptutor.geometry.transforms import check_poses, rotation_about_z
from pptutor.grasping.hand import HandGeometry, _in_box, hand_frame


#: most points one sample_grasps call may grow hands from
MAX_SAMPLES = 100_000


@dataclass
class GraspCandidates:
    """Sampled hands: ``poses`` (M, 4, 4) hand-to-world, the cloud row each grew from (M,)."""

    poses: np.ndarray
    point_index: np.ndarray

    def __post_init__(self) -> None:
        poses = check_poses(self.poses, "poses")
        if poses.ndim != 3:
            raise ValueError(f"poses must have shape (M, 4, 4), got {poses.shape}")
        if int_array("point_index", self.point_index, None, 0).shape != (len(poses),):
            raise ValueError(f"point_index must have one entry per hand of poses ({len(poses)}), "
                             f"got {np.shape(self.point_index)}")

    def __len__(self) -> int:
        return len(self.poses)

    def select(self, mask) -> "GraspCandidates":
        """Subset by boolean mask or index array."""
        return GraspCandidates(self.poses[mask], self.point_index[mask])


def _cloud_and_normals(points, normals) -> tuple[np.ndarray, np.ndarray]:
    pts = point_cloud("points", points)
    nrm = unit_rows("normals", normals, shape=(None, 3))
    if nrm.shape != pts.shape:
        raise ValueError(f"normals must have the shape of points {pts.shape}, got {nrm.shape}")
    return pts, nrm


#: most hand offsets one back-off may test (finger_length / step)
MAX_OFFSETS = 100_000


def _step(step, hand: HandGeometry) -> float:
    step = positive_float("step", step)
    if hand.finger_length / step > MAX_OFFSETS:
        raise ValueError(f"step must leave at most {MAX_OFFSETS} offsets along the fingers "
                         f"(finger_length {hand.finger_length:g} m), got {step:g} m")
    return step


def back_off(local: np.ndarray, hand: HandGeometry, step: float = 0.005) -> float | None:
    """Smallest retreat making the hand collision-free, for points ``local`` (N, 3) in the hand frame.

    The hand frame here is centred on the sampled point. Offsets s run from
    ``finger_length/2`` (sampled point against the palm) down to
    ``-finger_length/2`` (point at the fingertips); the hand centre is then at
    ``s`` along the approach axis. Returns the first collision-free s, or None.
    Same test as :func:`pptutor.grasping.hand.hand_collides` on the shifted
    points, written per axis so that all offsets are checked at once.
    ``local`` holds at least the sampled point; ``step`` > 0 (m) leaves at most
    :data:`MAX_OFFSETS` offsets.
    """
    local = finite_array("local", local, (None, 3), min_rows=1)
    hand = instance("hand", hand, HandGeometry)
    return _back_off(local, hand, _step(step, hand))


def _back_off(local: np.ndarray, hand: HandGeometry, step: float) -> float | None:
    L = 0.5 * hand.finger_length
    h, t, w, p = hand.max_half_opening, hand.pad_thickness, 0.5 * hand.pad_width, hand.palm_depth
    eps = 1e-9
    offsets = np.arange(L, -L - 1e-12, -step)
    pts = local[np.abs(local[:, 0]) < w - eps]
    ay = np.abs(pts[:, 1])
    in_finger = (ay > h + eps) & (ay < h + t - eps)
    in_palm_band = ay < h + t - eps
    z = pts[None, :, 2] - offsets[:, None]                              # (K, N) depth in each hand
    finger_hit = in_finger & (z > -L + eps) & (z < L - eps)
    palm_hit = in_palm_band & (z > -L - p + eps) & (z < -L - eps)
    free = ~np.any(finger_hit | palm_hit, axis=1)
    if not free.any():
        return None
    return float(offsets[int(np.argmax(free))])


def sample_grasps(points, normals, rng: np.random.Generator | int, n_samples: int = 100,
                  hand: HandGeometry | None = None, curvature_radius: float = 0.01,
                  min_points: int = 10, table_z: float | None = 0.0, step: float = 0.005,
                  rotations=(0.0,)) -> GraspCandidates:
    """Sample up to ``n_samples * len(rotations)`` hand poses on a cloud (Alg 4.1, step 1).

    ``points`` (N, 3) in the world frame (m), ``normals`` (N, 3) outward unit
    normals facing the sensor (:func:`pptutor.geometry.pointcloud.estimate_normals`).
    ``rotations`` are extra turns (rad) of the hand about its approach axis
    (0 keeps the least-curvature axis as "up"). A candidate survives when the
    backed-off hand is collision-free, its closing region holds at least
    ``min_points`` points and, when ``table_z`` is given, every corner of the
    hand stays above that height. Deterministic for a given ``rng`` state (a
    Generator, or an int seed).
    """
    rng = as_rng("rng", rng)
    n_samples = positive_int("n_samples", n_samples, MAX_SAMPLES)
    min_points = positive_int("min_points", min_points, 100_000)
    curvature_radius = positive_float("curvature_radius", curvature_radius)
    if table_z is not None:
        table_z = finite_float("table_z", table_z)
    rotations = finite_array("rotations", rotations, (None,), min_rows=1)
    pts, nrm = _cloud_and_normals(points, normals)
    hand = HandGeometry() if hand is None else instance("hand", hand, HandGeometry)
    step = _step(step, hand)
    seeds = rng.choice(len(pts), size=min(int(n_samples), len(pts)), replace=False)
    frame = curvature_axes(pts, nrm, radius=curvature_radius, query=seeds)
    tree = cKDTree(pts)
    # farthest a point can be from the sampled point and still meet the hand at some offset
    reach = float(np.linalg.norm([0.5 * hand.pad_width, hand.max_half_opening + hand.pad_thickness,
                                  hand.finger_length + hand.palm_depth])) + 1e-6
    lo, hi = hand.boxes()["closing"]
    corners = np.c_[hand.corners(), np.ones(8)]
    poses, origin = [], []
    for row, i in enumerate(seeds):
        near = pts[tree.query_ball_point(pts[i], r=reach)]
        base = hand_frame(pts[i], -nrm[i], frame.minor[row])
        for angle in rotations:
            T = base @ rotation_about_z(float(angle))
            local = (near - pts[i]) @ T[:3, :3]
            local = local[np.abs(local[:, 0]) <= 0.5 * hand.pad_width]   # every hand box spans this x slab
            s = _back_off(local, hand, step)
            if s is None:
                continue
            T = T.copy()
            T[:3, 3] = pts[i] + s * T[:3, 2]
            if np.count_nonzero(_in_box(local - [0.0, 0.0, s], lo, hi)) < min_points:
                continue
            if table_z is not None and np.any((corners @ T.T)[:, 2] < table_z):
                continue
            poses.append(T)
            origin.append(i)
    return GraspCandidates(np.array(poses).reshape(-1, 4, 4), np.array(origin, dtype=np.int64))
