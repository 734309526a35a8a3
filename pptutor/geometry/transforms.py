"""Rigid transforms as 4x4 homogeneous matrices (Gualtieri 2021, App. B.1).

Poses are float64 arrays of shape (4, 4) that map points from a body frame to
a reference frame; points are (N, 3) rows. Quaternions appear only at the
pybullet boundary and are ordered (x, y, z, w) as pybullet orders them.
"""
from __future__ import annotations

import numpy as np

from pptutor.checks import finite_array, finite_float, positive_float, text


def check_rotation(R, name: str = "R", atol: float = 1e-6) -> np.ndarray:
    """Return ``R`` as a float (3, 3) array after checking it is a rotation (orthonormal, det +1)."""
    name = text("name", name)
    atol = positive_float("atol", atol, 1.0)
    R = finite_array(name, R, (3, 3))
    if not np.allclose(R @ R.T, np.eye(3), atol=atol) or np.linalg.det(R) < 0:
        raise ValueError(f"{name} must be a rotation matrix (orthonormal within {atol:g}, det +1), "
                         f"got det {np.linalg.det(R):.3g}")
    return R


def rotation_about_x(theta: float) -> np.ndarray:
    """Pose rotating by ``theta`` radians about the x axis, no translation."""
    theta = finite_float("theta", theta)
    c, s = np.cos(theta), np.sin(theta)
    T = np.eye(4)
    T[1:3, 1:3] = [[c, -s], [s, c]]
    return T


def rotation_about_y(theta: float) -> np.ndarray:
    """Pose rotating by ``theta`` radians about the y axis, no translation."""
    theta = finite_float("theta", theta)
    c, s = np.cos(theta), np.sin(theta)
    T = np.eye(4)
    T[0, 0], T[0, 2], T[2, 0], T[2, 2] = c, s, -s, c
    return T


def rotation_about_z(theta: float) -> np.ndarray:
    """Pose rotating by ``theta`` radians about the z axis, no translation."""
    theta = finite_float("theta", theta)
    c, s = np.cos(theta), np.sin(theta)
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    return T


def translation(xyz) -> np.ndarray:
    """Pose translating by ``xyz`` metres, no rotation."""
    v = finite_array("xyz", xyz, (3,))
    T = np.eye(4)
    T[:3, 3] = v
    return T


def pose_from_rotation_translation(R, t) -> np.ndarray:
    """Assemble a 4x4 pose from a 3x3 rotation ``R`` and a translation ``t`` (m)."""
    R = check_rotation(R, "R")
    t = finite_array("t", t, (3,))
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = t
    return T


def check_pose(T, name: str = "T", atol: float = 1e-6) -> np.ndarray:
    """Return ``T`` as a float array after checking it is a proper rigid transform.

    ``name`` is the argument name the error messages use; ``atol`` (> 0) the tolerance of
    the last row and of the rotation's orthonormality.
    """
    name = text("name", name)
    atol = positive_float("atol", atol, 1.0)
    T = finite_array(name, T, (4, 4))
    R = T[:3, :3]
    if not np.allclose(T[3], [0, 0, 0, 1], atol=atol):
        raise ValueError(f"{name} must have last row [0, 0, 0, 1], got {T[3]}")
    if not np.allclose(R @ R.T, np.eye(3), atol=atol) or np.linalg.det(R) < 0:
        raise ValueError(f"{name}[:3, :3] must be a rotation matrix (orthonormal, det +1)")
    return T


def check_poses(T, name: str = "T", atol: float = 1e-6) -> np.ndarray:
    """Return a batch of poses ``T`` (..., 4, 4) as a float array after checking each is rigid."""
    name = text("name", name)
    atol = positive_float("atol", atol, 1.0)
    T = finite_array(name, T, (..., 4, 4))
    if T.size == 0:
        return T
    R = T[..., :3, :3]
    last = np.abs(T[..., 3, :] - [0.0, 0.0, 0.0, 1.0]).max(axis=-1)
    ortho = np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max(axis=(-2, -1))
    bad = (last > atol) | (ortho > atol) | (np.linalg.det(R) < 0)
    if np.any(bad):
        i = np.unravel_index(int(np.argmax(bad)), bad.shape)
        raise ValueError(f"{name}{list(i)} must be a rigid pose (rotation block orthonormal with det +1, "
                         f"last row [0, 0, 0, 1])")
    return T


def invert_pose(T) -> np.ndarray:
    """Inverse of a rigid transform, computed as [R^T, -R^T t] (no general matrix inverse)."""
    T = check_pose(T)
    R, t = T[:3, :3], T[:3, 3]
    out = np.eye(4)
    out[:3, :3] = R.T
    out[:3, 3] = -R.T @ t
    return out


def apply_pose(T, points) -> np.ndarray:
    """Map (N, 3) ``points`` by pose ``T``: each row p becomes R p + t."""
    T = check_pose(T)
    pts = finite_array("points", points, (None, 3))
    return pts @ T[:3, :3].T + T[:3, 3]


def quat_xyzw_to_matrix(q) -> np.ndarray:
    """3x3 rotation matrix of the unit quaternion ``q`` = (x, y, z, w)."""
    return _quat_matrix("q", q)


def _quat_matrix(name: str, q) -> np.ndarray:
    q = finite_array(name, q, (4,))
    n = np.linalg.norm(q)
    if n < 1e-12:
        raise ValueError(f"{name} must be a non-zero quaternion, got {q}")
    x, y, z, w = q / n
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def matrix_to_quat_xyzw(R) -> np.ndarray:
    """Unit quaternion (x, y, z, w), w >= 0, of the 3x3 rotation ``R``."""
    R = check_rotation(R, "R")
    tr = np.trace(R)
    if tr > 0:
        s = 2.0 * np.sqrt(tr + 1.0)
        q = [(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, 0.25 * s]
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        q = [0.0, 0.0, 0.0, 0.0]
        q[i] = 0.25 * s
        q[j] = (R[j, i] + R[i, j]) / s
        q[k] = (R[k, i] + R[i, k]) / s
        q[3] = (R[k, j] - R[j, k]) / s
    q = np.asarray(q)
    q /= np.linalg.norm(q)
    return q if q[3] >= 0 else -q


def pose_from_pybullet(position, quat_xyzw) -> np.ndarray:
    """4x4 pose from pybullet's (position, orientation-quaternion) pair."""
    position = finite_array("position", position, (3,))
    return pose_from_rotation_translation(_quat_matrix("quat_xyzw", quat_xyzw), position)


def pose_to_pybullet(T) -> tuple[list[float], list[float]]:
    """pybullet's (position, quaternion xyzw) pair of a 4x4 pose."""
    T = check_pose(T)
    return T[:3, 3].tolist(), matrix_to_quat_xyzw(T[:3, :3]).tolist()
