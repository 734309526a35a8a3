"""UR5 forward and closed-form inverse kinematics from its DH parameters.

The dissertation's robot experiments use a UR5 arm (Gualtieri 2021, Sec. 4.3,
5.3.3, 6.4). This module is the pure-numpy part of our UR5 model: the
published standard Denavit-Hartenberg table, the forward map q -> pose of the
flange frame ``tool0`` (DH frame 6) in the base frame (DH frame 0), and the
analytic inverse that returns every joint vector (up to 8) reaching a pose.

Standard DH convention, one factor per joint (lengths in m, angles in rad)::

    T_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i),   T_06 = T_1 T_2 ... T_6

The inverse follows the usual geometric derivation for arms whose last three
axes do not meet in a point (the UR family): theta1 from the position of the
wrist-2 centre, theta5 from the flange position, theta6 from the orientation,
and theta2, theta3, theta4 from a planar 3-link problem. Each closed-form step
has two branches (shoulder left/right, wrist up/down, elbow up/down): 2^3 = 8.
"""
from __future__ import annotations

import numpy as np

from pptutor.checks import accepts, finite_float, positive_float, text
from pptutor.geometry.transforms import check_pose

#: standard DH parameters of the UR5 (Universal Robots' published values)
D = np.array([0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823])
A = np.array([0.0, -0.425, -0.39225, 0.0, 0.0, 0.0])
ALPHA = np.array([np.pi / 2, 0.0, 0.0, np.pi / 2, -np.pi / 2, 0.0])

#: joint limits (rad): +-2 pi for every joint except the elbow (+-pi)
JOINT_LOWER = np.array([-2 * np.pi, -2 * np.pi, -np.pi, -2 * np.pi, -2 * np.pi, -2 * np.pi])
JOINT_UPPER = -JOINT_LOWER
#: joint speed limits (rad/s), as on the real arm
VELOCITY_LIMIT = np.array([3.15, 3.15, 3.15, 3.2, 3.2, 3.2])


def check_q(q, name: str = "q") -> np.ndarray:
    """Return ``q`` as a float array of shape (6,) after checking it is finite."""
    name = text("name", name)
    if isinstance(q, (str, bytes, bool)) or q is None:
        raise TypeError(f"{name} must be 6 joint angles (rad), got {q!r}")
    try:
        arr = np.asarray(q, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be 6 joint angles (rad), got {q!r}") from None
    if arr.shape != (6,):
        raise ValueError(f"{name} must have shape (6,) (one angle per UR5 joint, rad), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr!r}")
    return arr


@accepts("alpha is the DH twist angle (rad), of either sign", alpha="negative")
def dh_transform(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """One standard DH factor Rz(theta) Tz(d) Tx(a) Rx(alpha) as a 4x4 pose (m, rad)."""
    theta, d, a, alpha = (finite_float(n, v) for n, v in (("theta", theta), ("d", d), ("a", a), ("alpha", alpha)))
    return _dh(theta, d, a, alpha)


def _dh(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """:func:`dh_transform` without argument checks (the inner loop of FK and IK)."""
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    return np.array([
        [ct, -st * ca, st * sa, a * ct],
        [st, ct * ca, -ct * sa, a * st],
        [0.0, sa, ca, d],
        [0.0, 0.0, 0.0, 1.0],
    ])


def fk_frames(q) -> np.ndarray:
    """Poses of DH frames 0..6 in the base frame for joints ``q`` (rad): shape (7, 4, 4)."""
    q = check_q(q)
    frames = np.empty((7, 4, 4))
    frames[0] = np.eye(4)
    for i in range(6):
        frames[i + 1] = frames[i] @ _dh(q[i], D[i], A[i], ALPHA[i])
    return frames


def fk(q) -> np.ndarray:
    """Pose of ``tool0`` (DH frame 6) in the base frame, the product T_1 ... T_6."""
    return fk_frames(q)[6]


@accepts("NaN passes through (an IK branch without a solution stays NaN)", x="nan")
@accepts("angles of any batch shape", x="shape")
def wrap_angle(x):
    """Angles wrapped to the interval (-pi, pi]; NaN stays NaN."""
    if isinstance(x, (str, bytes, bool)) or x is None:
        raise TypeError(f"x must be an angle or an array of angles (rad), got {x!r}")
    try:
        arr = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"x must be an angle or an array of angles (rad), got {x!r}") from None
    if np.any(np.isinf(arr)):
        raise ValueError("x must not hold infinite angles")
    return _wrap(arr)


def _wrap(x):
    """:func:`wrap_angle` without checks (the batched IK's inner loop)."""
    y = np.mod(np.asarray(x, dtype=float) + np.pi, 2 * np.pi) - np.pi
    return np.where(y <= -np.pi, y + 2 * np.pi, y)


def _inv(T: np.ndarray) -> np.ndarray:
    """Inverse of a rigid transform known to be valid (no checks; used in the inner loop)."""
    out = np.eye(4)
    out[:3, :3] = T[:3, :3].T
    out[:3, 3] = -T[:3, :3].T @ T[:3, 3]
    return out


def _fk_fast(q: np.ndarray) -> np.ndarray:
    T = _dh(q[0], D[0], A[0], ALPHA[0])
    for i in range(1, 6):
        T = T @ _dh(q[i], D[i], A[i], ALPHA[i])
    return T


def ik_theta1(T) -> np.ndarray:
    """The two shoulder angles theta1 (rad) for flange pose ``T``; NaN if unreachable.

    The wrist-2 centre p05 = T (0, 0, -d6) must lie at distance d4 from the
    plane spanned by the base axis and the arm: seen from above, the line
    from the base axis to p05 makes an angle phi, and the offset d4 adds
    +-acos(d4 / |p05_xy|), so theta1 = phi +- acos(d4 / r) + pi / 2.
    """
    return _theta1(check_pose(T, "T"))


def _theta1(T: np.ndarray) -> np.ndarray:
    p05 = T[:3, :3] @ np.array([0.0, 0.0, -D[5]]) + T[:3, 3]
    r = np.hypot(p05[0], p05[1])
    if r < D[3] - 1e-12:
        return np.array([np.nan, np.nan])
    phi = np.arctan2(p05[1], p05[0])
    psi = np.arccos(np.clip(D[3] / r, -1.0, 1.0))
    return _wrap(np.array([phi + psi + np.pi / 2, phi - psi + np.pi / 2]))


def ik_theta5(T, theta1: float) -> np.ndarray:
    """The two wrist angles theta5 (rad) for pose ``T`` and shoulder ``theta1``; NaN if none.

    The flange position, seen along the horizontal direction (sin t1, -cos t1),
    sits at d4 + d6 cos(theta5), hence theta5 = +-acos((px s1 - py c1 - d4) / d6).
    """
    return _theta5(check_pose(T, "T"), finite_float("theta1", theta1))


def _theta5(T: np.ndarray, theta1: float) -> np.ndarray:
    c = (T[0, 3] * np.sin(theta1) - T[1, 3] * np.cos(theta1) - D[3]) / D[5]
    if abs(c) > 1.0 + 1e-9:
        return np.array([np.nan, np.nan])
    t5 = np.arccos(np.clip(c, -1.0, 1.0))
    return np.array([t5, -t5])


#: |sin theta5| below this counts as the wrist singularity (joint 6's axis parallel to joints 2-4, d5 away from joint 4's)
WRIST_SINGULAR = 1e-6
#: theta6 values tried, in this order, at the wrist singularity (rad): 0 first, then a 1 degree grid
_T6_AT_SINGULARITY = _wrap(np.radians(np.arange(360)))


def _planar_branches(T: np.ndarray, t1: float, t5: float, t6: float, atol: float) -> list[np.ndarray]:
    """Solutions (up to 2: elbow up/down) with the given theta1, theta5, theta6, verified by FK."""
    T01 = _dh(t1, D[0], A[0], ALPHA[0])
    T45 = _dh(t5, D[4], A[4], ALPHA[4])
    T56 = _dh(t6, D[5], A[5], ALPHA[5])
    T14 = _inv(T01) @ T @ _inv(T45 @ T56)
    p13 = T14 @ np.array([0.0, -D[3], 0.0, 1.0])  # frame-3 origin, in frame 1
    px, py = p13[0], p13[1]  # joints 2-4 form a planar arm in frame 1's x-y plane
    r2 = px * px + py * py
    c3 = (r2 - A[1] ** 2 - A[2] ** 2) / (2 * A[1] * A[2])
    if abs(c3) > 1.0 + 1e-9:
        return []
    out = []
    for t3 in (np.arccos(np.clip(c3, -1, 1)), -np.arccos(np.clip(c3, -1, 1))):
        t2 = np.arctan2(py, px) - np.arctan2(A[2] * np.sin(t3), A[1] + A[2] * np.cos(t3))
        T13 = _dh(t2, D[1], A[1], ALPHA[1]) @ _dh(t3, D[2], A[2], ALPHA[2])
        T34 = _inv(T13) @ T14
        t4 = np.arctan2(T34[1, 0], T34[0, 0])
        q = _wrap(np.array([t1, t2, t3, t4, t5, t6]))
        if np.max(np.abs(_fk_fast(q) - T)) <= atol:
            out.append(q)
    return out


def ik(T, atol: float = 1e-6) -> np.ndarray:
    """All joint vectors (k, 6), k <= 8, whose flange pose equals ``T`` (to ``atol`` m/rad).

    One row per kinematic branch (shoulder, wrist, elbow). Angles are wrapped
    to (-pi, pi], which lies inside every joint limit; each solution is
    verified by forward kinematics before it is returned. The UR5's limits
    (+-2 pi, elbow +-pi) also admit the copies of a row shifted by +-2 pi on
    joints 1, 2, 4, 5, 6 (up to 32 per branch): they are the same arm posture
    and are not listed; :func:`nearest_equivalent` and :func:`ik_closest`
    pick the copy nearest a reference configuration.

    At the wrist singularity (sin theta5 = 0) the axis of joint 6 is parallel
    to those of joints 2-4 (offset from joint 4's by d5): the flange position
    no longer depends on theta6 and its orientation fixes only
    theta2 + theta3 + theta4 together with theta6, a one-parameter family,
    so the theta6 of the formula is arbitrary (0, or rounding noise). When the planar arm cannot reach with
    it and |sin theta5| < :data:`WRIST_SINGULAR`, theta6 = 0, 1, 2, ... degrees
    are tried and the first that works is kept: one solution per branch, not
    the whole one-parameter family.
    """
    T = check_pose(T, "T")
    atol = positive_float("atol", atol, 1.0)
    sols: list[np.ndarray] = []
    for t1 in _theta1(T):
        if not np.isfinite(t1):
            continue
        s1, c1 = np.sin(t1), np.cos(t1)
        for t5 in _theta5(T, t1):
            if not np.isfinite(t5):
                continue
            s5 = np.sin(t5)
            if abs(s5) < 1e-10:
                t6 = 0.0
            else:
                t6 = np.arctan2((-T[0, 1] * s1 + T[1, 1] * c1) / s5,
                                (T[0, 0] * s1 - T[1, 0] * c1) / s5)
            found = _planar_branches(T, t1, t5, t6, atol)
            if not found and abs(s5) < WRIST_SINGULAR:
                # theta6 above came from rounding noise; any theta6 is valid if the planar arm reaches
                for t6 in _T6_AT_SINGULARITY:
                    found = _planar_branches(T, t1, t5, t6, atol)
                    if found:
                        break
            sols.extend(found)
    out = np.array(sols).reshape(-1, 6)
    if len(out) > 1:  # drop duplicates (at singular poses branches coincide, up to rounding)
        diff = np.abs(out[:, None, :] - out[None, :, :])
        diff = np.minimum(diff, 2 * np.pi - diff).max(axis=2)
        keep = [i for i in range(len(out)) if not np.any(diff[i, :i] < 1e-6)]
        out = out[keep]
    return out


def nearest_equivalent(q, q_ref) -> np.ndarray:
    """The joint vector equal to ``q`` modulo 2 pi per joint, within limits, closest to ``q_ref``."""
    q = check_q(q)
    q_ref = check_q(q_ref, "q_ref")
    out = q_ref + _wrap(q - q_ref)
    for i in range(6):
        if out[i] > JOINT_UPPER[i]:
            out[i] -= 2 * np.pi
        if out[i] < JOINT_LOWER[i]:
            out[i] += 2 * np.pi
    return out


def ik_closest(T, q_ref) -> np.ndarray | None:
    """The IK solution nearest ``q_ref`` (Euclidean in joint space, 2 pi shifts allowed); None if unreachable."""
    q_ref = check_q(q_ref, "q_ref")
    sols = ik(T)
    if len(sols) == 0:
        return None
    cands = np.array([nearest_equivalent(s, q_ref) for s in sols])
    return cands[int(np.argmin(np.linalg.norm(cands - check_q(q_ref, "q_ref"), axis=1)))]
