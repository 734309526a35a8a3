"""Joint-space motion planning: straight lines, RRT-Connect, shortcutting, time scaling.

The dissertation treats motion planning as a solved sub-problem: once a grasp
and a place pose are chosen, an off-the-shelf planner connects them (Gualtieri
2021, Sec. 2.2, 4.3; Sec. 6.2 tries a linear motion, then TrajOpt, then RRT*
with a timeout). This
module is our small stand-in, written against a plain callable
``is_free(q) -> bool`` so it knows nothing about pybullet:

1. :func:`segment_is_free` checks the straight joint-space segment between
   two configurations at a fixed resolution (max-norm, rad);
2. :func:`rrt_connect` grows two trees, from the start and from the goal,
   each step extending one toward a random sample and then greedily
   connecting the other to the new node (Kuffner and LaValle, 2000);
3. :func:`shortcut` repeatedly replaces a stretch of the path by a straight
   segment when that segment is free;
4. :func:`time_parametrize` turns the waypoints into samples (t, q, qd) with a
   quintic rest-to-rest profile per segment that respects speed and
   acceleration limits.

Every loop is bounded by an iteration count, never by wall-clock time, so
the same seed gives the same path on any machine.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from pptutor.checks import accepts, as_rng, boolean, finite_array, function, instance, nonneg_int, positive_float

IsFree = Callable[[np.ndarray], bool]


def _numbers(name: str, value) -> np.ndarray:
    """``value`` as a float array (finiteness left to the caller); a TypeError naming ``name`` otherwise."""
    if isinstance(value, (str, bytes, bool, np.bool_)) or value is None:
        raise TypeError(f"{name} must be an array of numbers, got {type(value).__name__} {value!r}")
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be an array of numbers, got {value!r}") from None


@dataclass(frozen=True)
class BoxWorld:
    """A toy configuration space: axis-aligned box obstacles ``lower``/``upper`` (m, n).

    Calling it on a configuration q (n,) answers "is q free?", so it can
    stand in for a robot's collision checker; :meth:`segment_hits` answers
    the same question exactly for a whole straight segment.
    """

    lower: np.ndarray
    upper: np.ndarray

    def __post_init__(self) -> None:
        lo, hi = np.atleast_2d(_numbers("lower", self.lower)), np.atleast_2d(_numbers("upper", self.upper))
        if lo.ndim != 2 or lo.shape != hi.shape or not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))) \
                or np.any(hi < lo):
            raise ValueError(f"lower and upper must be finite, of equal shapes (m, n), with upper >= lower, "
                             f"got {lo.shape} and {hi.shape}")
        object.__setattr__(self, "lower", lo)
        object.__setattr__(self, "upper", hi)

    def _config(self, name: str, q) -> np.ndarray:
        """``q`` as a finite configuration of this world's dimension (n,)."""
        if type(q) is not np.ndarray or q.dtype != np.float64:
            q = _numbers(name, q)
        if q.shape != self.lower.shape[1:] or not np.isfinite(q).all():
            raise ValueError(f"{name} must be a finite configuration of shape {self.lower.shape[1:]}, got {q!r}")
        return q

    def __call__(self, q) -> bool:
        q = self._config("q", q)
        return not bool(np.any(np.all((q >= self.lower) & (q <= self.upper), axis=1)))

    def segment_hits(self, q0, q1) -> np.ndarray:
        """Length (in segment parameter, 0..1) of q0 -> q1 inside each box (m,): the exact slab test."""
        q0, q1 = self._config("q0", q0), self._config("q1", q1)
        d = q1 - q0
        with np.errstate(divide="ignore", invalid="ignore"):
            t_a = (self.lower - q0) / d
            t_b = (self.upper - q0) / d
        t_lo = np.where(d == 0, np.where((q0 >= self.lower) & (q0 <= self.upper), -np.inf, np.inf),
                        np.minimum(t_a, t_b))
        t_hi = np.where(d == 0, np.where((q0 >= self.lower) & (q0 <= self.upper), np.inf, -np.inf),
                        np.maximum(t_a, t_b))
        enter = np.clip(np.max(t_lo, axis=1), 0.0, 1.0)
        leave = np.clip(np.min(t_hi, axis=1), 0.0, 1.0)
        return np.maximum(leave - enter, 0.0) * (np.max(t_lo, axis=1) <= np.min(t_hi, axis=1))


#: most shortcut tries on one path (the planner uses 60)
MAX_SHORTCUT_ITERS = 100_000


#: most RRT-Connect iterations of one call (the planners use 1500 to 3000)
MAX_RRT_ITERS = 1_000_000
#: most points :func:`interpolate` puts on one segment (a full UR5 turn at 1e-6 rad is 6.3 million)
MAX_SEGMENT_POINTS = 10_000_000


def _q(name: str, q) -> np.ndarray:
    arr = finite_array(name, q)
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"{name} must be a finite 1-D joint vector, got {q!r}")
    return arr


def _path(path) -> np.ndarray:
    arr = finite_array("path", path)
    if arr.ndim != 2 or len(arr) < 1 or arr.shape[1] < 1:
        raise ValueError(f"path must be a finite array of waypoints (k, n) with k >= 1, got shape {arr.shape}")
    return arr


def interpolate(q0, q1, resolution: float = 0.02) -> np.ndarray:
    """Points on the straight segment q0 -> q1, both ends included, spaced so that no joint
    moves more than ``resolution`` rad between neighbours."""
    q0, q1 = _q("q0", q0), _q("q1", q1)
    if q0.shape != q1.shape:
        raise ValueError(f"q0 and q1 must have the same shape, got {q0.shape} and {q1.shape}")
    return _interpolate(q0, q1, positive_float("resolution", resolution))


def _interpolate(q0: np.ndarray, q1: np.ndarray, resolution: float) -> np.ndarray:
    """:func:`interpolate` on checked float vectors (the planners' inner loops call this)."""
    pieces = float(np.max(np.abs(q1 - q0))) / resolution
    if not pieces <= MAX_SEGMENT_POINTS:
        raise ValueError(f"resolution {resolution:g} rad splits the segment q0 -> q1 into more than "
                         f"{MAX_SEGMENT_POINTS} points")
    n = max(1, int(np.ceil(pieces)))
    s = np.linspace(0.0, 1.0, n + 1)[:, None]
    return q0 + s * (q1 - q0)


def segment_is_free(is_free: IsFree, q0, q1, resolution: float = 0.02) -> bool:
    """True when every point of :func:`interpolate` (q0, q1, resolution) passes ``is_free``.

    Points are tested from both ends toward the middle, which finds most
    collisions near the ends (where obstacles usually are) sooner.
    """
    is_free = function("is_free", is_free)
    return _segment_free(is_free, interpolate(q0, q1, resolution))


def _segment_free(is_free: IsFree, pts: np.ndarray) -> bool:
    order = np.argsort(np.minimum(np.arange(len(pts)), np.arange(len(pts))[::-1]), kind="stable")
    return all(is_free(pts[i]) for i in order)


@accepts("any number of joints: is_free alone judges a configuration", path="shape")
def path_is_free(is_free: IsFree, path, resolution: float = 0.02) -> bool:
    """True when all segments of the waypoint array ``path`` (k, n) are free."""
    is_free = function("is_free", is_free)
    path = _path(path)
    resolution = positive_float("resolution", resolution)
    if len(path) == 1:
        return bool(is_free(path[0]))
    return all(_segment_free(is_free, _interpolate(a, b, resolution)) for a, b in zip(path[:-1], path[1:]))


def steer(q_near, q_target, step: float) -> np.ndarray:
    """The point ``step`` (Euclidean, rad) from ``q_near`` toward ``q_target``, or ``q_target`` if closer."""
    q_near, q_target = _q("q_near", q_near), _q("q_target", q_target)
    if q_near.shape != q_target.shape:
        raise ValueError(f"q_near and q_target must have the same shape, got {q_near.shape} and {q_target.shape}")
    return _steer(q_near, q_target, positive_float("step", step))


def _steer(q_near: np.ndarray, q_target: np.ndarray, step: float) -> np.ndarray:
    d = q_target - q_near
    dist = np.linalg.norm(d)
    return q_target.copy() if dist <= step else q_near + d * (step / dist)


def rrt_extend(nodes: list, parents: list, q_target, is_free: IsFree, step: float,
               resolution: float = 0.02) -> int | None:
    """One RRT extend step: add a node ``step`` toward ``q_target`` from its nearest tree node.

    ``nodes`` (list of joint vectors) and ``parents`` (list of parent indices,
    -1 for the root) are modified in place. Returns the new node's index, or
    None when the segment from the nearest node is blocked.
    """
    q_target = _q("q_target", q_target)
    instance("nodes", nodes, list, "list of joint vectors (extended in place)")
    instance("parents", parents, list, "list of parent indices (extended in place)")
    function("is_free", is_free)
    if len(nodes) == 0 or len(parents) != len(nodes):
        raise ValueError(f"nodes must be a non-empty list with one parent index per node, got {len(nodes)} "
                         f"nodes and {len(parents)} parents")
    arr = finite_array("nodes", nodes)
    if arr.ndim != 2 or arr.shape[1] != q_target.shape[0]:
        raise ValueError(f"nodes must be joint vectors of the shape of q_target {q_target.shape}, got {arr.shape}")
    step, resolution = positive_float("step", step), positive_float("resolution", resolution)
    return _extend(nodes, parents, arr, q_target, is_free, step, resolution)


def _extend(nodes: list, parents: list, arr: np.ndarray, q_target: np.ndarray, is_free: IsFree, step: float,
            resolution: float) -> int | None:
    """:func:`rrt_extend` on checked arguments; ``arr`` is ``nodes`` as an (n, d) float array."""
    dists = np.linalg.norm(arr - q_target, axis=1)
    i_near = int(np.argmin(dists))
    q_near = arr[i_near]
    q_new = _steer(q_near, q_target, step)
    if not _segment_free(is_free, _interpolate(q_near, q_new, resolution)):
        return None
    nodes.append(q_new)
    parents.append(i_near)
    return len(nodes) - 1


def _branch(nodes: list, parents: list, i: int) -> list:
    out = []
    while i != -1:
        out.append(nodes[i])
        i = parents[i]
    return out


@accepts("0 iterations tries the straight segment only", max_iters="zero")
def rrt_connect(q_start, q_goal, is_free: IsFree, rng: np.random.Generator, lower, upper,
                step: float = 0.3, resolution: float = 0.02, max_iters: int = 3000) -> np.ndarray | None:
    """RRT-Connect from ``q_start`` to ``q_goal`` inside the box [lower, upper]; waypoints (k, n) or None.

    Each iteration samples q uniformly in the box, extends tree A one step
    toward it, then extends tree B toward the new node repeatedly until it is
    reached or blocked; then the trees swap roles. Stops after ``max_iters``.
    """
    rng = as_rng("rng", rng)
    qs, qg = _q("q_start", q_start), _q("q_goal", q_goal)
    lower, upper = _q("lower", lower), _q("upper", upper)
    if not (qs.shape == qg.shape == lower.shape == upper.shape):
        raise ValueError(f"q_start, q_goal, lower and upper must have one shape, got {qs.shape}, {qg.shape}, "
                         f"{lower.shape}, {upper.shape}")
    if np.any(upper < lower):
        raise ValueError(f"upper must be >= lower in every joint, got lower {lower} and upper {upper}")
    step = positive_float("step", step)
    resolution = positive_float("resolution", resolution)
    max_iters = nonneg_int("max_iters", max_iters, MAX_RRT_ITERS)
    if not float(np.linalg.norm(upper - lower)) / step <= MAX_RRT_ITERS:
        raise ValueError(f"step {step:g} rad is too short for the box [lower, upper]: crossing it would take more "
                         f"than {MAX_RRT_ITERS} extensions")
    is_free = function("is_free", is_free)
    if not (is_free(qs) and is_free(qg)):
        return None
    if _segment_free(is_free, _interpolate(qs, qg, resolution)):
        return np.array([qs, qg])
    trees = [([qs], [-1]), ([qg], [-1])]
    for it in range(int(max_iters)):
        a, b = trees[it % 2], trees[(it + 1) % 2]
        q_rand = rng.uniform(lower, upper)
        i_new = _extend(a[0], a[1], np.asarray(a[0]), q_rand, is_free, step, resolution)
        if i_new is None:
            continue
        q_new = a[0][i_new]
        for _ in range(int(np.ceil(np.linalg.norm(q_new - b[0][0]) / step)) + 50):
            j = _extend(b[0], b[1], np.asarray(b[0]), q_new, is_free, step, resolution)
            if j is None:
                break
            if np.allclose(b[0][j], q_new):
                half_a = _branch(a[0], a[1], i_new)[::-1]
                half_b = _branch(b[0], b[1], j)[1:]
                path = half_a + half_b
                if it % 2 == 1:  # tree a grew from the goal
                    path = path[::-1]
                return np.array(path)
    return None


@accepts("0 tries leaves the path as it is", iters="zero")
@accepts("any number of joints: is_free alone judges a configuration", path="shape")
def shortcut(path, is_free: IsFree, rng: np.random.Generator, iters: int = 60,
             resolution: float = 0.02) -> np.ndarray:
    """Shorten ``path`` (k, n) by replacing random stretches with free straight segments.

    Each of ``iters`` tries picks two points on the path (anywhere along its
    segments), and splices in the straight segment between them when free.
    """
    rng = as_rng("rng", rng)
    iters = nonneg_int("iters", iters, MAX_SHORTCUT_ITERS)
    path = [np.asarray(q, float) for q in _path(path)]
    is_free = function("is_free", is_free)
    resolution = positive_float("resolution", resolution)
    for _ in range(iters):
        if len(path) < 3:
            break
        lens = np.array([np.linalg.norm(b - a) for a, b in zip(path[:-1], path[1:])])
        cum = np.concatenate([[0.0], np.cumsum(lens)])
        s0, s1 = np.sort(rng.uniform(0.0, cum[-1], 2))
        i0 = int(np.searchsorted(cum, s0, side="right") - 1)
        i1 = int(np.searchsorted(cum, s1, side="right") - 1)
        if i1 <= i0:
            continue
        i1 = min(i1, len(path) - 2)

        def point(i: int, s: float) -> np.ndarray:
            u = 0.0 if lens[i] == 0 else (s - cum[i]) / lens[i]
            return path[i] + u * (path[i + 1] - path[i])

        a, b = point(i0, s0), point(i1, s1)
        if _segment_free(is_free, _interpolate(a, b, resolution)):
            path = path[:i0 + 1] + [a, b] + path[i1 + 1:]
            # drop zero-length pieces
            path = [q for k, q in enumerate(path) if k == 0 or np.linalg.norm(q - path[k - 1]) > 1e-9]
    return np.array(path)


@accepts("any number of joints (a constant extra joint adds no length)", path="shape")
def path_length(path) -> float:
    """Sum of the Euclidean joint-space lengths (rad) of the segments of ``path``."""
    path = _path(path)
    return float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))


@accepts("0 iterations tries the straight segment only; 0 shortcut tries keeps the RRT path",
         max_iters="zero", shortcut_iters="zero")
def plan(q_start, q_goal, is_free: IsFree, rng: np.random.Generator, lower, upper,
         resolution: float = 0.02, max_iters: int = 3000, shortcut_iters: int = 60) -> np.ndarray | None:
    """Straight line when free, else RRT-Connect followed by shortcutting; waypoints or None."""
    shortcut_iters = nonneg_int("shortcut_iters", shortcut_iters, MAX_SHORTCUT_ITERS)
    path = rrt_connect(q_start, q_goal, is_free, rng, lower, upper, resolution=resolution,
                       max_iters=max_iters)
    if path is None or len(path) <= 2:
        return path
    return shortcut(path, is_free, rng, iters=shortcut_iters, resolution=resolution)


def time_parametrize(path, v_max, a_max, dt: float,
                     stop_at_waypoints: bool = True) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Sample ``path`` (k, n) every ``dt`` s with a rest-to-rest quintic per segment.

    With ``stop_at_waypoints=False`` one quintic runs over the arc length of
    the whole polyline instead (for densely sampled smooth paths such as
    straight tool motions, where stopping at every sample would waste time);
    the limits then hold on each segment's straight part.

    On a segment of joint change dq and duration T the quintic
    s(t) = 10 u^3 - 15 u^4 + 6 u^5 (u = t/T) peaks at speed 15/8 |dq|/T and
    acceleration (10/sqrt 3) |dq|/T^2; T is the shortest duration keeping
    every joint under ``v_max`` (rad/s) and ``a_max`` (rad/s^2). Returns
    times (m,), positions (m, n) and velocities (m, n).
    """
    path = _path(path)
    dt = positive_float("dt", dt)
    stop_at_waypoints = boolean("stop_at_waypoints", stop_at_waypoints)
    limits = []
    for name, lim in (("v_max", v_max), ("a_max", a_max)):
        arr = finite_array(name, lim)
        if arr.ndim > 1 or (arr.ndim == 1 and arr.shape != path.shape[1:]):
            raise ValueError(f"{name} must be a number or one value per joint of path {path.shape[1:]}, "
                             f"got shape {arr.shape}")
        if not np.all(np.isfinite(arr) & (arr > 0)):
            raise ValueError(f"{name} must be finite and > 0, got {lim!r}")
        limits.append(np.broadcast_to(arr, path.shape[1:]))
    v_max, a_max = limits
    if not stop_at_waypoints and len(path) > 2:
        return _time_parametrize_continuous(path, v_max, a_max, dt)
    ts, qs, qds = [0.0], [path[0]], [np.zeros(path.shape[1])]
    t0 = 0.0
    for a, b in zip(path[:-1], path[1:]):
        dq = b - a
        T = max(float(np.max(15.0 / 8.0 * np.abs(dq) / v_max)),
                float(np.sqrt(np.max(10.0 / np.sqrt(3.0) * np.abs(dq) / a_max))), dt)
        n = _sample_count(T, dt, len(ts))
        for k in range(1, n + 1):
            u = k / n
            s = 10 * u ** 3 - 15 * u ** 4 + 6 * u ** 5
            sd = (30 * u ** 2 - 60 * u ** 3 + 30 * u ** 4) / (n * dt)
            ts.append(t0 + k * dt)
            qs.append(a + s * dq)
            qds.append(sd * dq)
        t0 += n * dt
    return np.array(ts), np.array(qs), np.array(qds)


#: most samples one time parametrization returns (a 10-minute motion at 1 kHz is 600,000)
MAX_TIME_SAMPLES = 10_000_000


def _sample_count(T: float, dt: float, so_far: int) -> int:
    """Samples of a stretch of ``T`` s at step ``dt``, refused before the work when the total would
    pass :data:`MAX_TIME_SAMPLES` (a tiny ``dt`` or tiny limits)."""
    n = T / dt
    if not n + so_far <= MAX_TIME_SAMPLES:
        raise ValueError(f"dt, v_max and a_max give more than {MAX_TIME_SAMPLES} samples "
                         f"(dt {dt:g} s for a motion of {T:g} s)")
    return int(np.ceil(n))


def _time_parametrize_continuous(path, v_max, a_max, dt):
    seg = np.diff(path, axis=0)
    ds = np.linalg.norm(seg, axis=1)
    keep = ds > 1e-12
    if not np.any(keep):
        return np.array([0.0]), path[:1].copy(), np.zeros((1, path.shape[1]))
    path = np.vstack([path[:1], path[1:][keep]])
    seg, ds = seg[keep], ds[keep]
    cum = np.concatenate([[0.0], np.cumsum(ds)])
    L = cum[-1]
    rate = np.max(np.abs(seg) / ds[:, None], axis=0)          # max |dq_j / ds|
    T = max(float(np.max(15.0 / 8.0 * L * rate / v_max)),
            float(np.sqrt(np.max(10.0 / np.sqrt(3.0) * L * rate / a_max))), dt)
    n = _sample_count(T, dt, 1)
    u = np.arange(n + 1) / n
    sv = L * (10 * u ** 3 - 15 * u ** 4 + 6 * u ** 5)
    sdot = L * (30 * u ** 2 - 60 * u ** 3 + 30 * u ** 4) / (n * dt)
    i = np.clip(np.searchsorted(cum, sv, side="right") - 1, 0, len(ds) - 1)
    frac = (sv - cum[i]) / ds[i]
    q = path[i] + frac[:, None] * seg[i]
    qd = seg[i] / ds[i][:, None] * sdot[:, None]
    q[-1] = path[-1]
    return np.arange(n + 1) * dt, q, qd
