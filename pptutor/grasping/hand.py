"""The parallel-jaw hand as boxes: closing region, fingers and palm (Gualtieri 2021, Sec. 4.1.1).

GPD reasons about a grasp with a simple geometric model of the open hand. A
grasp pose ``T`` (4x4, hand-to-world) is the tool-centre point of the
Robotiq-85-like gripper of :mod:`pptutor.sim.ur5_urdf`, with the same axes:

* z: approach direction, from the palm toward the object;
* y: closing direction, the fingers move along +-y;
* x: the hand's "up" axis across the pad width, x = y cross z.

In the hand frame the *closing region* is the box swept by the pads when
they close, centred on the origin: ``|x| <= pad_width/2``,
``|y| <= max_half_opening``, ``|z| <= finger_length/2``. The fingers are the
boxes just outside it in +-y, and the palm a slab behind it in -z. A grasp
candidate is usable only if no point of the cloud lies inside a finger or the
palm, and some point lies in the closing region.

Lengths are metres. Defaults match the pybullet gripper of chapter 06.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pptutor.checks import accepts, finite_array, point_cloud, positive_float
from pptutor.geometry.transforms import check_pose


@dataclass(frozen=True)
class HandGeometry:
    """Dimensions of the open hand (m); defaults follow :mod:`pptutor.sim.ur5_urdf`."""

    pad_width: float = 0.022          # along x
    max_half_opening: float = 0.0425  # pad travel from the centre line, along y
    finger_length: float = 0.055      # along z
    pad_thickness: float = 0.012      # finger thickness along y
    palm_depth: float = 0.02          # collision slab behind the pads along -z

    def __post_init__(self) -> None:
        for name in ("pad_width", "max_half_opening", "finger_length", "pad_thickness", "palm_depth"):
            object.__setattr__(self, name, positive_float(name, getattr(self, name)))

    @property
    def closing_size(self) -> np.ndarray:
        """Full extents (x, y, z) of the closing region, the box used for descriptors (m)."""
        return np.array([self.pad_width, 2 * self.max_half_opening, self.finger_length])

    def boxes(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """{name: (lower corner, upper corner)} in the hand frame for 'closing', 'left', 'right', 'palm'."""
        w, h, L = 0.5 * self.pad_width, self.max_half_opening, 0.5 * self.finger_length
        t, p = self.pad_thickness, self.palm_depth
        return {
            "closing": (np.array([-w, -h, -L]), np.array([w, h, L])),
            "left": (np.array([-w, -h - t, -L]), np.array([w, -h, L])),
            "right": (np.array([-w, h, -L]), np.array([w, h + t, L])),
            "palm": (np.array([-w, -h - t, -L - p]), np.array([w, h + t, -L])),
        }

    def corners(self) -> np.ndarray:
        """(8, 3) corners of the whole hand's bounding box (fingers and palm) in the hand frame."""
        lo = self.boxes()["palm"][0]
        hi = self.boxes()["right"][1]
        return np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])


def _points3(name: str, value) -> np.ndarray:
    """``value`` as a finite float array (..., 3) (m).

    A float64 array whose sum is finite passes with that one reduction (a NaN or
    inf entry makes the sum non-finite); anything else goes through ``finite_array``.
    """
    if type(value) is np.ndarray and value.dtype == np.float64 and value.ndim >= 1 and value.shape[-1] == 3 \
            and math.isfinite(value.sum()):
        return value
    return finite_array(name, value, (..., 3))


def _corner(name: str, value) -> np.ndarray:
    """``value`` as a finite (3,) float array (a box corner, m)."""
    if type(value) is np.ndarray and value.shape == (3,) and value.dtype == np.float64 \
            and math.isfinite(value[0] + value[1] + value[2]):
        return value
    return finite_array(name, value, (3,))


def _in_box(local_points: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    return np.all((local_points >= lower) & (local_points <= upper), axis=-1)


def in_box(local_points: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Boolean mask over the leading dims of ``local_points`` (..., 3): inside [lower, upper].

    ``local_points``, ``lower`` and ``upper`` (3,) must be finite (m).
    """
    local_points = _points3("local_points", local_points)
    return _in_box(local_points, _corner("lower", lower), _corner("upper", upper))


@accepts("an empty point set touches no finger or palm: False, as for any free hand", local_points="empty")
def hand_collides(local_points: np.ndarray, hand: HandGeometry) -> np.ndarray:
    """True where a point set (..., N, 3) in hand frames has a point inside a finger or the palm.

    Points exactly on the closing region's faces count as free (open boxes).
    """
    local_points = _points3("local_points", local_points)
    if local_points.ndim < 2:
        raise ValueError(f"local_points must have shape (..., N, 3), got {local_points.shape}")
    if not isinstance(hand, HandGeometry):
        raise TypeError(f"hand must be a HandGeometry, got {type(hand).__name__}")
    hit = np.zeros(local_points.shape[:-2], dtype=bool)
    eps = 1e-9
    for name, (lo, hi) in hand.boxes().items():
        if name != "closing":
            hit |= np.any(_in_box(local_points, lo + eps, hi - eps), axis=-1)
    return hit


@accepts("directions of any length: approach is normalised, up made orthonormal (Gram-Schmidt)",
         approach="unit", up="unit")
def hand_frame(position, approach, up) -> np.ndarray:
    """Hand pose (4, 4) at ``position`` (m) with z along ``approach`` and x along ``up``.

    ``up`` is made orthogonal to ``approach`` first (Gram-Schmidt); the closing
    axis is y = z cross x. Raises ValueError when ``up`` is parallel to ``approach``.
    """
    c = finite_array("position", position, (3,))
    a = finite_array("approach", approach, (3,))
    u = finite_array("up", up, (3,))
    if np.linalg.norm(a) < 1e-12:
        raise ValueError("approach must be non-zero")
    z = a / np.linalg.norm(a)
    x = u - (u @ z) * z
    if np.linalg.norm(x) < 1e-9:
        raise ValueError("up must not be parallel to approach")
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, np.cross(z, x), z, c
    return T


def to_hand_frames(poses: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Points (N, 3) expressed in each of the hand frames ``poses`` (M, 4, 4): array (M, N, 3)."""
    poses = finite_array("poses", poses, (None, 4, 4))
    for T in poses:
        check_pose(T, "poses[i]")
    points = point_cloud("points", points, min_points=0)
    R = poses[:, :3, :3]
    t = poses[:, :3, 3]
    return np.einsum("mji,mnj->mni", R, points[None, :, :] - t[:, None, :])
