"""Shape primitives fitted to one object's visible points: cylinders, disks and boxes.

This is the shape-primitives kind of perception (the baseline of Gualtieri
2021, Sec. 4.2.2 and Table 4.1, which fitted cylinders): a task such as
bottles on coasters (Sec. 5.3.3, 6.4.1) needs only a few numbers from the
sensed cloud -- where a bottle's axis is, which end is its bottom, how wide
it is along its length, where a coaster's centre and top face are -- and
the arrangement rule of Sec. 6.2 ("align the longest axis with gravity,
centre the wide end over the coaster, any yaw") then fixes the goal pose.
Everything here works on the visible points only.

* An upright bottle has a vertical axis; its centre is found by fitting
  concentric circles to horizontal slabs of the cloud (a linear least-squares
  problem, one shared centre and one radius per slab).
* A lying bottle's axis is the principal direction of its points seen from
  above; circles are fitted in planes across that axis, and the bottom is the
  end whose cross-sections are wider (the neck is narrow).
  :func:`looks_lying` tells the two starts apart.
* A coaster (or any flat disk) is the circle of its top face.
* A block resting on a face is a box: its top face height, and the
  rectangle of its points seen from above (:func:`estimate_box`).

Estimated poses put the object frame at the bottom centre, z along the axis
toward the top, as in :mod:`pptutor.objects.categories`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pptutor.checks import boolean, finite_array, finite_float, int_array, point_cloud, positive_float
from pptutor.checks import same_rows
from pptutor.geometry.transforms import check_pose

#: thinnest slab (m) the bottle estimates cut: thinner ones would make millions of slabs of a bottle
MIN_SLAB = 1e-4


@dataclass
class BottleEstimate:
    """Bottle seen in a cloud: ``pose`` (4x4, bottom centre, z toward the top), ``length`` (m),
    ``slab_s`` (k,) axial positions from the bottom (m) and ``slab_r`` (k,) fitted radii (m)."""

    pose: np.ndarray
    length: float
    slab_s: np.ndarray
    slab_r: np.ndarray
    upright: bool

    def __post_init__(self) -> None:
        check_pose(self.pose, "pose", 1e-4)
        positive_float("length", self.length)
        s = finite_array("slab_s", self.slab_s, (None,), min_rows=1)
        r = same_rows("slab_r", finite_array("slab_r", self.slab_r, (None,)), len(s), "slab_s")
        if np.any(r < 0):
            raise ValueError(f"slab_r must hold radii >= 0 m, got a minimum of {r.min():g}")
        boolean("upright", self.upright)

    def radius_at(self, s: float) -> float:
        """Fitted radius (m) at axial distance ``s`` (m) from the bottom (nearest slab)."""
        s = finite_float("s", s)
        return float(self.slab_r[int(np.argmin(np.abs(self.slab_s - s)))])

    @property
    def max_radius(self) -> float:
        return float(np.max(self.slab_r))


@dataclass
class CoasterEstimate:
    """Coaster seen in a cloud: top-face ``centre`` (3,) m and ``radius`` (m)."""

    centre: np.ndarray
    radius: float

    def __post_init__(self) -> None:
        finite_array("centre", self.centre, (3,))
        positive_float("radius", self.radius)


def concentric_circle_fit(uv: np.ndarray, labels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares circles sharing one centre: points ``uv`` (N, 2), slab index per point ``labels`` (N,).

    Each circle k satisfies u^2 + v^2 = 2 c.u + (r_k^2 - |c|^2); unknowns are
    the centre c (2) and one offset per slab, so the problem is linear.
    Returns (centre (2,), radii (K,)) for slabs 0..K-1.
    """
    uv = finite_array("uv", uv, (None, 2), min_rows=3)
    labels = same_rows("labels", int_array("labels", labels, (None,), 0), len(uv), "uv")
    K = int(labels.max()) + 1
    A = np.zeros((len(uv), 2 + K))
    A[:, :2] = 2 * uv
    A[np.arange(len(uv)), 2 + labels] = 1.0
    b = np.sum(uv ** 2, axis=1)
    sol, *_ = np.linalg.lstsq(A, b, rcond=None)
    c = sol[:2]
    radii = np.sqrt(np.maximum(sol[2:] + c @ c, 0.0))
    return c, radii


def _check_slab(slab: float, extent: np.ndarray) -> None:
    """``slab`` >= MIN_SLAB and at most 10**6 slabs across the points' ``extent`` (their spread)."""
    if slab < MIN_SLAB:
        raise ValueError(f"slab must be at least {MIN_SLAB:g} m, got {slab:g}")
    span = float(np.linalg.norm(np.ptp(extent, axis=0)))
    if span / slab > 1e6:
        raise ValueError(f"slab {slab:g} m would cut the points ({span:g} m across) into more than 10**6 slabs")


def _slab_fit(s: np.ndarray, uv: np.ndarray, slab: float, min_points: int = 12):
    edges = np.arange(s.min(), s.max() + slab, slab)
    idx = np.clip(np.digitize(s, edges) - 1, 0, len(edges) - 1)
    keep_slabs = [k for k in np.unique(idx) if np.count_nonzero(idx == k) >= min_points]
    if not keep_slabs:
        raise ValueError("too few points to fit the bottle's cross-sections")
    remap = {k: i for i, k in enumerate(keep_slabs)}
    mask = np.isin(idx, keep_slabs)
    lab = np.array([remap[k] for k in idx[mask]])
    c, radii = concentric_circle_fit(uv[mask], lab)
    centres_s = np.array([s[mask][lab == i].mean() for i in range(len(keep_slabs))])
    return c, radii, centres_s


def estimate_upright_bottle(points, slab: float = 0.01) -> BottleEstimate:
    """Estimate an upright bottle from its visible ``points`` (N, 3), the table at z = 0, in horizontal
    slabs ``slab`` m thick (at least :data:`MIN_SLAB`)."""
    pts = point_cloud("points", points, min_points=30)
    slab = positive_float("slab", slab)
    _check_slab(slab, pts[:, 2])
    H = float(pts[:, 2].max())
    c, radii, s = _slab_fit(pts[:, 2], pts[:, :2], slab)
    T = np.eye(4)
    T[:2, 3] = c
    return BottleEstimate(T, H, s, radii, True)


def _refine_axis(pts: np.ndarray, u: np.ndarray, slab: float, min_points: int = 30) -> np.ndarray:
    """Turn the horizontal axis guess ``u`` so that per-slab circle centres line up along it.

    Each slab across the axis gets its own circle fit (centre offset v_k across the axis);
    a weighted line v = v0 + m s through those centres says the axis is off by atan(m).
    """
    v = np.array([-u[1], u[0], 0.0])
    s = pts @ u
    edges = np.arange(s.min(), s.max() + slab, slab)
    idx = np.digitize(s, edges)
    ss, vs, ws, rs = [], [], [], []
    for k in np.unique(idx):
        m = idx == k
        if np.count_nonzero(m) < min_points:
            continue
        c, r = concentric_circle_fit(np.stack([pts[m] @ v, pts[m, 2]], axis=1), np.zeros(int(m.sum()), int))
        ss.append(s[m].mean()), vs.append(c[0]), ws.append(float(m.sum())), rs.append(r[0])
    if len(ss) < 3:
        return u
    ss, vs, ws, rs = map(np.asarray, (ss, vs, ws, rs))
    body = rs >= 0.7 * rs.max()  # the neck's few points fit poorly
    if body.sum() < 3:
        return u
    A = np.stack([np.ones(body.sum()), ss[body]], axis=1) * np.sqrt(ws[body])[:, None]
    slope = np.linalg.lstsq(A, vs[body] * np.sqrt(ws[body]), rcond=None)[0][1]
    ang = np.arctan(slope)
    u2 = np.cos(ang) * u + np.sin(ang) * v
    return u2 / np.linalg.norm(u2)


def estimate_lying_bottle(points, slab: float = 0.01) -> BottleEstimate:
    """Estimate a bottle lying on the table (axis horizontal) from its visible ``points`` (N, 3), in
    slabs ``slab`` m thick (at least :data:`MIN_SLAB`) across its axis."""
    pts = point_cloud("points", points, min_points=30)
    slab = positive_float("slab", slab)
    _check_slab(slab, pts[:, :2])
    xy = pts[:, :2] - pts[:, :2].mean(axis=0)
    _, _, vt = np.linalg.svd(xy, full_matrices=False)
    u = np.array([vt[0, 0], vt[0, 1], 0.0])
    for _ in range(3):
        # a partial view biases the principal direction; straighten it with per-slab circle centres
        u = _refine_axis(pts, u, slab)
    v = np.array([-u[1], u[0], 0.0])
    s = pts @ u
    c, radii, s_mid = _slab_fit(s, np.stack([pts @ v, pts[:, 2]], axis=1), slab)
    s_lo, s_hi = float(s.min()), float(s.max())
    # the wider end is the bottom: compare the mean radius of each end third
    third = (s_hi - s_lo) / 3
    r_lo = radii[s_mid <= s_lo + third].mean() if np.any(s_mid <= s_lo + third) else 0.0
    r_hi = radii[s_mid >= s_hi - third].mean() if np.any(s_mid >= s_hi - third) else 0.0
    if r_hi > r_lo:
        u, v, s_lo, s_hi, s_mid = -u, -v, -s_hi, -s_lo, -s_mid
        c = np.array([-c[0], c[1]])
    bottom = s_lo * u + c[0] * v + np.array([0.0, 0.0, c[1]])
    T = np.eye(4)
    T[:3, 2], T[:3, 0] = u, v
    T[:3, 1] = np.cross(u, v)
    T[:3, 3] = bottom
    order = np.argsort(s_mid)
    return BottleEstimate(T, s_hi - s_lo, s_mid[order] - s_lo, radii[order], False)


def estimate_coaster(points) -> CoasterEstimate:
    """Top-face centre and radius of a coaster from its visible ``points`` (N, 3)."""
    pts = point_cloud("points", points, min_points=10)
    top = float(pts[:, 2].max())
    face = pts[pts[:, 2] > top - 0.002]
    c, r = concentric_circle_fit(face[:, :2], np.zeros(len(face), int))
    # a disk's points fill the circle: its rim is the farthest visible point, centre via the fit of all
    centre2 = face[:, :2].mean(axis=0) if len(face) > 30 else c
    radius = float(np.max(np.linalg.norm(face[:, :2] - centre2, axis=1)))
    return CoasterEstimate(np.array([centre2[0], centre2[1], top]), radius)


def looks_lying(points) -> bool:
    """True when a bottle's visible ``points`` (N, 3) are lower than they are long across the table."""
    pts = point_cloud("points", points, min_points=2)
    xy = pts[:, :2] - pts[:, :2].mean(axis=0)
    _, _, vt = np.linalg.svd(xy, full_matrices=False)
    return bool(pts[:, 2].max() < 0.8 * np.ptp(xy @ vt[0]))


def estimate_bottle(points) -> BottleEstimate:
    """:func:`estimate_lying_bottle` when :func:`looks_lying`, else :func:`estimate_upright_bottle`."""
    return estimate_lying_bottle(points) if looks_lying(points) else estimate_upright_bottle(points)


@dataclass
class BoxEstimate:
    """Box resting on a face: ``pose`` (4x4, bottom-face centre, z up, x along the longer side) and
    ``extents`` (3,) m along the pose's axes."""

    pose: np.ndarray
    extents: np.ndarray

    def __post_init__(self) -> None:
        check_pose(self.pose, "pose", 1e-4)
        e = finite_array("extents", self.extents, (3,))
        if np.any(e < 0):
            raise ValueError(f"extents must be sizes >= 0 m, got {e.tolist()}")

    @property
    def top(self) -> np.ndarray:
        """(3,) centre of the top face (m)."""
        return self.pose[:3, 3] + np.array([0.0, 0.0, self.extents[2]])


def estimate_box(points) -> BoxEstimate:
    """A box on the table from its visible ``points`` (N, 3): height from the top face, footprint from above.

    The footprint is the rectangle of the top-face points along their
    principal axes (a partial view sees the top face whole, the sides only in part).
    """
    pts = point_cloud("points", points, min_points=10)
    top = float(pts[:, 2].max())
    face = pts[pts[:, 2] > top - 0.003]
    face = face if len(face) >= 5 else pts
    c = face[:, :2].mean(axis=0)
    _, _, vt = np.linalg.svd(face[:, :2] - c, full_matrices=False)
    u = vt[0] / np.linalg.norm(vt[0])
    v = np.array([-u[1], u[0]])
    su, sv = (face[:, :2] - c) @ u, (face[:, :2] - c) @ v
    centre = c + 0.5 * (su.max() + su.min()) * u + 0.5 * (sv.max() + sv.min()) * v
    T = np.eye(4)
    T[:3, 0], T[:3, 1] = [u[0], u[1], 0.0], [v[0], v[1], 0.0]
    T[:3, 3] = [centre[0], centre[1], 0.0]
    return BoxEstimate(T, np.array([np.ptp(su), np.ptp(sv), top]))
