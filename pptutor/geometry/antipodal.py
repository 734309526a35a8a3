"""Friction cones, the antipodal condition and grasp quality (Gualtieri 2021,
Def 2.4 and Sec. 6.3.2, Eq 6.4).

A parallel-jaw gripper touches an object at two contacts ``p1`` and ``p2``
(metres) where the object's OUTWARD unit surface normals are ``n1`` and
``n2``. With Coulomb friction coefficient ``mu`` a finger can push on the
surface along any direction within ``arctan(mu)`` radians of the inward normal
``-n``: that set of directions is the friction cone. The grasp is antipodal
when the segment joining the contacts lies inside both cones, i.e. each finger
can squeeze along the line to the other finger without slipping.

Every function works for 2D and 3D contacts and broadcasts over leading batch
dimensions: points and normals have shape ``(..., D)`` with ``D`` in {2, 3}.
"""
from __future__ import annotations

import numpy as np
from scipy.special import ndtr

from pptutor.checks import accepts, finite_float

#: Largest allowed deviation of ``|n|`` from 1 for a "unit" normal.
UNIT_TOLERANCE = 1e-6
#: Contacts closer than this (metres) count as coincident.
COINCIDENT_DISTANCE = 1e-12
#: Slack on cosines so that a segment exactly on the cone boundary is inside.
_COS_SLACK = 1e-12

# The dissertation's friction cones, one named constant per setting (design.md, "Conventions").
# A cone of full angle A has half-angle A / 2 about the inward normal; mu = tan(half-angle).
#: 24-degree cone (12-degree half-angle): the grasp condition of the regrasp chapters
#: (Gualtieri 2021, Sec. 6.3.2, Fig. 6.4, Sec. 6.4.2). In radians.
REGRASP_CONE_HALF_ANGLE = float(np.radians(12.0))
#: 30-degree cone (15-degree half-angle): bottles onto coasters (Sec. 5.3.3, footnote 7). In radians.
BOTTLE_CONE_HALF_ANGLE = float(np.radians(15.0))


@accepts("a frictionless contact (mu = 0) has a cone of half-angle 0", mu="zero")
def friction_half_angle(mu):
    """Half-angle (radians) of the Coulomb friction cone for coefficient ``mu``.

    ``arctan(mu)``: with ``mu = 0.5`` the cone is about 26.6 degrees wide on each
    side of the normal. Accepts a scalar or an array of non-negative values.
    """
    arr = _floats("mu", mu)
    if not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise ValueError(f"mu must be finite and >= 0, got {mu!r}")
    out = np.arctan(arr)
    return float(out) if out.ndim == 0 else out


def _floats(name: str, value) -> np.ndarray:
    """``value`` as a float array; anything that is not numbers (str, None, bools) raises naming ``name``."""
    if isinstance(value, (str, bytes, bool, np.bool_)) or value is None or \
            (isinstance(value, np.ndarray) and value.dtype.kind not in "iuf"):
        raise TypeError(f"{name} must be a number or an array of numbers, got {type(value).__name__} {value!r}")
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a number or an array of numbers, got {value!r}") from None


def _points(name: str, value) -> np.ndarray:
    arr = _floats(name, value)
    if arr.ndim < 1 or arr.shape[-1] not in (2, 3):
        raise ValueError(f"{name} must have shape (..., 2) or (..., 3), got shape {arr.shape}")
    return arr


def _normals(name: str, value) -> tuple[np.ndarray, np.ndarray]:
    """Validated normals and their squared norms (NaN and non-unit raise)."""
    arr = _points(name, value)
    sq = np.einsum("...i,...i->...", arr, arr)
    # NaN fails this comparison as well, so one check covers both cases.
    if not np.all(np.abs(sq - 1.0) <= 2.0 * UNIT_TOLERANCE):
        if np.any(np.isnan(arr)):
            raise ValueError(f"{name} contains NaN")
        raise ValueError(f"{name} must be unit vectors (|n| = 1 within {UNIT_TOLERANCE}), "
                         f"got norms in [{np.sqrt(sq.min()):.6g}, {np.sqrt(sq.max()):.6g}]")
    return arr, sq


def _half_angle(value) -> np.ndarray:
    arr = _floats("half_angle", value)
    if not np.all(np.isfinite(arr)) or np.any(arr < 0) or np.any(arr > np.pi):
        raise ValueError(f"half_angle must be in [0, pi] radians, got {value!r}")
    return arr


def _segment(p1, p2) -> tuple[np.ndarray, np.ndarray]:
    """Vector ``p2 - p1`` and its length, with dimension checks."""
    a, b = _points("p1", p1), _points("p2", p2)
    if a.shape[-1] != b.shape[-1]:
        raise ValueError(f"p1 and p2 must have the same dimension, got {a.shape} and {b.shape}")
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        raise ValueError("p1 and p2 must be finite")
    try:
        d = b - a
    except ValueError:
        raise ValueError(f"the batch shapes of p1 {a.shape} and p2 {b.shape} do not broadcast") from None
    return d, np.sqrt(np.einsum("...i,...i->...", d, d))


def _check_dims(d: np.ndarray, n1: np.ndarray, n2: np.ndarray, half=None) -> None:
    if not (n1.shape[-1] == n2.shape[-1] == d.shape[-1]):
        raise ValueError(f"points and normals must share the dimension D, got p {d.shape}, "
                         f"n1 {n1.shape}, n2 {n2.shape}")
    shapes = [d.shape[:-1], n1.shape[:-1], n2.shape[:-1]] + ([] if half is None else [np.shape(half)])
    try:
        np.broadcast_shapes(*shapes)
    except ValueError:
        raise ValueError("the batch shapes of p1/p2, n1, n2" + ("" if half is None else " and half_angle")
                         + f" do not broadcast: {', '.join(map(str, shapes))}") from None


@accepts("a zero half-angle is the frictionless cone: only a squeeze exactly along both normals",
         half_angle="zero")
def is_antipodal(p1, n1, p2, n2, half_angle) -> np.ndarray:
    """True where the contact segment lies inside both friction cones (Def 2.4).

    Parameters
    ----------
    p1, p2 : array (..., D)
        Contact points in metres, D = 2 or 3.
    n1, n2 : array (..., D)
        OUTWARD unit surface normals at ``p1`` and ``p2``.
    half_angle : float or array broadcastable to the batch shape
        Friction-cone half-angle in radians (``arctan(mu)``), in [0, pi].

    Returns
    -------
    bool ndarray of the broadcast batch shape (0-d for a single pair):
    ``angle(p2 - p1, -n1) <= half_angle and angle(p1 - p2, -n2) <= half_angle``.
    Coincident contacts (closer than ``COINCIDENT_DISTANCE``) are not antipodal.
    """
    d, dist = _segment(p1, p2)
    n1, _ = _normals("n1", n1)
    n2, _ = _normals("n2", n2)
    half = _half_angle(half_angle)
    _check_dims(d, n1, n2, half)
    c = np.cos(half)
    # angle(d, -n1) <= a  <=>  -d.n1 >= cos(a) |d|; angle(-d, -n2) <= a  <=>  d.n2 >= cos(a) |d|
    thresh = (c - _COS_SLACK) * dist
    ok1 = -np.einsum("...i,...i->...", d, n1) >= thresh
    ok2 = np.einsum("...i,...i->...", d, n2) >= thresh
    return np.asarray(ok1 & ok2 & (dist > COINCIDENT_DISTANCE))


def _angles(p1, n1, p2, n2) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    d, dist = _segment(p1, p2)
    n1, _ = _normals("n1", n1)
    n2, _ = _normals("n2", n2)
    _check_dims(d, n1, n2)
    safe = np.where(dist > COINCIDENT_DISTANCE, dist, 1.0)
    c1 = np.clip(-np.einsum("...i,...i->...", d, n1) / safe, -1.0, 1.0)
    c2 = np.clip(np.einsum("...i,...i->...", d, n2) / safe, -1.0, 1.0)
    far = dist > COINCIDENT_DISTANCE
    shape = np.broadcast_shapes(c1.shape, c2.shape)
    t1 = np.broadcast_to(np.where(far, np.arccos(c1), np.pi), shape)
    t2 = np.broadcast_to(np.where(far, np.arccos(c2), np.pi), shape)
    return t1, t2, np.broadcast_to(far, shape)


def contact_angles(p1, n1, p2, n2) -> tuple[np.ndarray, np.ndarray]:
    """Angles (radians, in [0, pi]) between each finger's squeeze line and the inward normal.

    ``theta1 = angle(p2 - p1, -n1)`` and ``theta2 = angle(p1 - p2, -n2)``: the
    angles called theta_j in Sec. 6.3.2. Coincident contacts give ``pi`` (the
    worst angle), so that they never look antipodal.
    """
    t1, t2, _ = _angles(p1, n1, p2, n2)
    return t1, t2


@accepts("x broadcasts against loc and scale: any shape is a batch", x="shape")
def truncated_normal_cdf(x, loc, scale, low: float = 0.0, high: float = np.pi):
    """CDF at ``x`` of a normal(``loc``, ``scale``) truncated to [``low``, ``high``].

    ``(Phi((x-loc)/scale) - Phi((low-loc)/scale)) / (Phi((high-loc)/scale) - Phi((low-loc)/scale))``,
    clipped to 0 below ``low`` and 1 above ``high``. Broadcasts.
    """
    s = _floats("scale", scale)
    if not np.all(np.isfinite(s)) or np.any(s <= 0):
        raise ValueError(f"scale must be finite and > 0, got {scale!r}")
    low, high = finite_float("low", low), finite_float("high", high)
    if not low < high:
        raise ValueError(f"low must be < high, got low={low!r}, high={high!r}")
    x = _floats("x", x)
    loc = _floats("loc", loc)
    for name, arr in (("x", x), ("loc", loc)):
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{name} must be finite (no NaN or inf), got {arr!r}")
    lo = ndtr((low - loc) / s)
    hi = ndtr((high - loc) / s)
    xc = np.clip(x, low, high)
    denom = hi - lo
    # Far-out modes can make both tails underflow; the mass then sits at the nearer end.
    out = np.where(denom > 0, (ndtr((xc - loc) / s) - lo) / np.where(denom > 0, denom, 1.0),
                   (xc >= np.where(loc >= high, high, low)).astype(float))
    return np.clip(out, 0.0, 1.0)


@accepts("a zero half-angle is the frictionless cone (GQ near 0)", half_angle="zero")
def grasp_quality(p1, n1, p2, n2, half_angle, sigma):
    """GQ: probability that a grasp stays antipodal under shape error (Eq 6.4).

    Each contact angle ``theta_j`` (see :func:`contact_angles`) is modelled as a
    normal with mode at its nominal value and scale ``sigma`` (radians),
    truncated to [0, pi]; the grasp quality is the product over both contacts
    of ``P(theta_j <= half_angle)``. Values lie in [0, 1]; a grasp whose line
    runs along both normals scores highest, one on the cone edge about 1/4.
    Coincident contacts score 0.

    Parameters: as :func:`is_antipodal`, plus ``sigma > 0`` in radians.
    Returns a float array of the broadcast batch shape (0-d for one pair).
    """
    a = _half_angle(half_angle)
    s = _floats("sigma", sigma)
    if not np.all(np.isfinite(s)) or np.any(s <= 0):
        raise ValueError(f"sigma must be finite and > 0 radians, got {sigma!r}")
    t1, t2, far = _angles(p1, n1, p2, n2)
    g = truncated_normal_cdf(a, t1, sigma) * truncated_normal_cdf(a, t2, sigma)
    return np.asarray(np.where(far, g, 0.0))
