"""Closed-form UR5 inverse kinematics for many poses at once (numpy, vectorised).

The regrasp graph (Gualtieri 2021, Sec. 6.3, Fig. 6.3) asks "is there an IK
solution?" for every grasp at every place: thousands of poses per plan.
:func:`pptutor.sim.ur5_kinematics.ik` answers one pose at a time in about a
millisecond; this module runs the same geometric derivation (theta1 from the
wrist-2 centre, theta5 from the flange position, theta6 from the
orientation, then the planar elbow) on arrays, so a batch of poses costs
about as much as a few single calls.

Output layout: ``(K, 8, 6)`` joint angles in (-pi, pi], one row per branch
(shoulder x wrist x elbow, in that nesting), NaN where a branch has no
solution. Every returned row is verified by forward kinematics to
``atol``. Poses at the wrist singularity (|sin theta5| < 1e-6), where the
scalar solver searches theta6, are left NaN here; callers that need them use
the scalar :func:`~pptutor.sim.ur5_kinematics.ik` (:func:`ik_batch` does so
when ``singular_fallback`` is set).
"""
from __future__ import annotations

import numpy as np

from pptutor.checks import accepts, boolean, finite_array, integer, positive_float
from pptutor.geometry.transforms import check_pose, check_poses
from pptutor.sim import ur5_kinematics as kin

_D, _A, _AL = kin.D, kin.A, kin.ALPHA


@accepts("theta may have any batch shape (...)", theta="shape")
def dh_batch(theta: np.ndarray, i: int) -> np.ndarray:
    """Standard DH factor of joint ``i`` (0-based) for angles ``theta`` (...): shape (..., 4, 4)."""
    return _dh_batch(finite_array("theta", theta), integer("i", i, 0, 5))


def _dh_batch(theta: np.ndarray, i: int) -> np.ndarray:
    th = np.asarray(theta, dtype=float)
    ct, st = np.cos(th), np.sin(th)
    ca, sa = np.cos(_AL[i]), np.sin(_AL[i])
    out = np.zeros(th.shape + (4, 4))
    out[..., 0, 0], out[..., 0, 1], out[..., 0, 2], out[..., 0, 3] = ct, -st * ca, st * sa, _A[i] * ct
    out[..., 1, 0], out[..., 1, 1], out[..., 1, 2], out[..., 1, 3] = st, ct * ca, -ct * sa, _A[i] * st
    out[..., 2, 1], out[..., 2, 2], out[..., 2, 3] = sa, ca, _D[i]
    out[..., 3, 3] = 1.0
    return out


def _inv_batch(T: np.ndarray) -> np.ndarray:
    out = np.zeros_like(T)
    Rt = np.swapaxes(T[..., :3, :3], -1, -2)
    out[..., :3, :3] = Rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", Rt, T[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


def fk_batch(q) -> np.ndarray:
    """Flange poses (..., 4, 4) in the base frame for joint angles ``q`` (..., 6)."""
    return _fk_batch(finite_array("q", q, (..., 6)))


def _fk_batch(q: np.ndarray) -> np.ndarray:
    T = _dh_batch(q[..., 0], 0)
    for i in range(1, 6):
        T = T @ _dh_batch(q[..., i], i)
    return T


def ik_base(T, atol: float = 1e-6) -> np.ndarray:
    """All IK branches (K, 8, 6) for flange poses ``T`` (K, 4, 4) in the base frame; NaN = none."""
    T = check_poses(T, "T")
    if T.ndim != 3:
        raise ValueError(f"T must have shape (K, 4, 4), got {T.shape}")
    return _ik_base(T, positive_float("atol", atol, 1.0))[0]


def _ik_base(T: np.ndarray, atol: float) -> tuple[np.ndarray, np.ndarray]:
    """(branches (K, 8, 6), singular (K,)): ``singular`` marks poses where a reachable branch
    met the wrist singularity and was skipped."""
    K = len(T)
    out = np.full((K, 2, 2, 2, 6), np.nan)
    singular = np.zeros(K, dtype=bool)
    if K == 0:
        return out.reshape(0, 8, 6), singular
    p05 = T[:, :3, 3] - _D[5] * T[:, :3, 2]
    r = np.hypot(p05[:, 0], p05[:, 1])
    phi = np.arctan2(p05[:, 1], p05[:, 0])
    with np.errstate(invalid="ignore", divide="ignore"):
        psi = np.arccos(np.clip(_D[3] / r, -1.0, 1.0))
    reach1 = r >= _D[3] - 1e-12
    for a, sign1 in enumerate((1.0, -1.0)):
        t1 = kin._wrap(phi + sign1 * psi + np.pi / 2)
        s1, c1 = np.sin(t1), np.cos(t1)
        c5 = (T[:, 0, 3] * s1 - T[:, 1, 3] * c1 - _D[3]) / _D[5]
        reach5 = reach1 & (np.abs(c5) <= 1.0 + 1e-9)
        base5 = np.arccos(np.clip(c5, -1.0, 1.0))
        T01 = _dh_batch(t1, 0)
        for b, sign5 in enumerate((1.0, -1.0)):
            t5 = sign5 * base5
            s5 = np.sin(t5)
            regular = reach5 & (np.abs(s5) >= kin.WRIST_SINGULAR)
            singular |= reach5 & ~regular
            safe = np.where(regular, s5, 1.0)
            t6 = np.arctan2((-T[:, 0, 1] * s1 + T[:, 1, 1] * c1) / safe,
                            (T[:, 0, 0] * s1 - T[:, 1, 0] * c1) / safe)
            T14 = _inv_batch(T01) @ T @ _inv_batch(_dh_batch(t5, 4) @ _dh_batch(t6, 5))
            p13 = T14[:, :3, :3] @ np.array([0.0, -_D[3], 0.0]) + T14[:, :3, 3]
            px, py = p13[:, 0], p13[:, 1]
            c3 = (px * px + py * py - _A[1] ** 2 - _A[2] ** 2) / (2 * _A[1] * _A[2])
            reach3 = regular & (np.abs(c3) <= 1.0 + 1e-9)
            base3 = np.arccos(np.clip(c3, -1.0, 1.0))
            for c, sign3 in enumerate((1.0, -1.0)):
                t3 = sign3 * base3
                t2 = np.arctan2(py, px) - np.arctan2(_A[2] * np.sin(t3), _A[1] + _A[2] * np.cos(t3))
                T34 = _inv_batch(_dh_batch(t2, 1) @ _dh_batch(t3, 2)) @ T14
                t4 = np.arctan2(T34[:, 1, 0], T34[:, 0, 0])
                q = kin._wrap(np.stack([t1, t2, t3, t4, t5, t6], axis=1))
                good = reach3 & (np.abs(_fk_batch(q) - T).reshape(K, -1).max(axis=1) <= atol)
                out[good, a, b, c] = q[good]
    return out.reshape(K, 8, 6), singular


def ik_batch(T_world, base_pose=None, atol: float = 1e-6, singular_fallback: bool = True) -> np.ndarray:
    """IK branches (K, 8, 6) for tool0 poses ``T_world`` (K, 4, 4) of an arm whose base is at ``base_pose``.

    With ``singular_fallback``, poses at the wrist singularity with no
    vectorised solution are solved by the scalar
    :func:`pptutor.sim.ur5_kinematics.ik` (its rows fill the first slots).
    """
    Tw = check_poses(T_world, "T_world")
    if Tw.ndim != 3:
        raise ValueError(f"T_world must have shape (K, 4, 4), got {Tw.shape}")
    B = np.eye(4) if base_pose is None else check_pose(base_pose, "base_pose")
    atol = positive_float("atol", atol, 1.0)
    singular_fallback = boolean("singular_fallback", singular_fallback)
    T = kin._inv(B) @ Tw if len(Tw) else Tw
    out, singular = _ik_base(T, atol)
    if singular_fallback:
        for k in np.flatnonzero(singular & np.all(np.isnan(out[:, :, 0]), axis=1)):
            sols = kin.ik(T[k], atol)
            out[k, :len(sols)] = sols
    return out
