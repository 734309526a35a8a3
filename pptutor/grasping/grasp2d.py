"""Grasp candidates on 2D polygons: sampling, antipodal labels, GQ ranking.

A 2D parallel-jaw grasp is a pair of contacts on the object's boundary; the
fingers close along the line through them. Two samplers propose candidates:

* ``uniform``: both contacts uniform in arc length along the boundary. Most
  such pairs are poor, which makes it a fair, unbiased test set.
* ``along_normal``: the first contact is uniform; the closing line leaves it
  along the inward normal turned by a random angle in [-spread, spread], and
  the second contact is where that line leaves the object. This is the 2D
  analogue of the normal-guided sampling used by GPD-style detectors
  (Gualtieri 2021, Sec. 4.1.1), and yields many near-antipodal pairs.

Candidates are kept only when both fingers can reach their contacts from
outside along the closing line (no other part of the object in the way),
which stands in for the collision-free condition. Labels come from
:func:`pptutor.geometry.antipodal.is_antipodal` (Def 2.4); ranking from
:func:`pptutor.geometry.antipodal.grasp_quality` (Eq 6.4). Both take the
friction cone's half-angle in radians (``REGRASP_CONE_HALF_ANGLE`` is the
dissertation's). Units: metres, radians.

The names end in ``_2d`` because :func:`pptutor.grasping.sampler.sample_grasps`
samples 6-DOF hand poses on 3D point clouds, a different thing.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pptutor.checks import accepts, as_rng, check_fields, finite_array, finite_float, instance, integer, nonneg_int, \
    one_of, positive_float, positive_int, sequence, text, unit_rows
from pptutor.geometry.antipodal import grasp_quality, is_antipodal
from pptutor.geometry.polygon2d import as_polygon, contact_on_edge, rotate_2d
from pptutor.objects.polygons2d import Polygon2D

STRATEGIES = ("uniform", "along_normal")


@accepts("strategy is a free label of where the grasp came from", strategy="option")
@dataclass(frozen=True)
class Grasp2D:
    """Contacts ``p1``, ``p2`` (object frame, metres) with outward unit normals ``n1``, ``n2``."""

    p1: np.ndarray
    n1: np.ndarray
    p2: np.ndarray
    n2: np.ndarray
    strategy: str = ""

    def __post_init__(self) -> None:
        check_fields(self, skip=("p1", "n1", "p2", "n2"))
        for name in ("p1", "p2"):
            finite_array(name, getattr(self, name), (2,))
        for name in ("n1", "n2"):
            unit_rows(name, getattr(self, name), shape=(2,))

    @property
    def width(self) -> float:
        """Distance between the contacts (metres)."""
        return float(np.linalg.norm(np.asarray(self.p2) - np.asarray(self.p1)))


def grasp_arrays(grasps: list[Grasp2D]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Stacked ``p1, n1, p2, n2``, each (len(grasps), 2)."""
    grasps = sequence("grasps", grasps, of=Grasp2D)
    if len(grasps) == 0:
        empty = np.zeros((0, 2))
        return empty, empty, empty, empty
    return tuple(np.array([getattr(g, k) for g in grasps], dtype=float) for k in ("p1", "n1", "p2", "n2"))


def grasp_on_edges(vertices, contact1: tuple[int, float], contact2: tuple[int, float]) -> Grasp2D:
    """The grasp with one contact per ``(edge, t)`` pair: a fraction ``t`` along edge ``edge``
    of the polygon ``vertices`` (see :func:`pptutor.geometry.polygon2d.contact_on_edge`)."""
    v = as_polygon("vertices", vertices)
    (p1, n1), (p2, n2) = (contact_on_edge(v, *_edge_contact(name, c, len(v)))
                          for name, c in (("contact1", contact1), ("contact2", contact2)))
    return Grasp2D(p1, n1, p2, n2, "edges")


def _edge_contact(name: str, contact, n_edges: int) -> tuple[int, float]:
    """``contact`` as (edge index in [0, n_edges - 1], fraction t in [0, 1])."""
    if isinstance(contact, np.ndarray) and contact.ndim != 1:
        raise ValueError(f"{name} must be a pair (edge, t), got an array of shape {contact.shape}")
    items = sequence(name, contact)
    if len(items) != 2:
        raise ValueError(f"{name} must be a pair (edge, t), got {len(items)} items")
    return integer(f"{name}[0]", items[0], 0, n_edges - 1), finite_float(f"{name}[1]", items[1], 0.0, 1.0)


def approach_clear(obj: Polygon2D, p1, p2, tol: float = 1e-7) -> bool:
    """True when ``p1`` and ``p2`` are the outermost boundary crossings of their line.

    Fingers closing from outside along the line then touch exactly these two
    points first (a parallel gripper cannot reach a contact hidden behind
    another part of the object). ``tol`` is in metres.
    """
    instance("obj", obj, Polygon2D)
    p1, p2 = finite_array("p1", p1, (2,)), finite_array("p2", p2, (2,))
    tol = positive_float("tol", tol, 1.0)
    d = p2 - p1
    length = float(np.linalg.norm(d))
    if length < 1e-9:
        return False
    t, _ = obj.line_hits(p1, d / length)
    return bool(t.size >= 2 and t[0] >= -tol and t[-1] <= length + tol)


def _uniform(obj: Polygon2D, rng: np.random.Generator) -> Grasp2D | None:
    perimeter = obj.edge_lengths.sum()
    pts, normals, edges = obj.boundary_point(rng.uniform(0, perimeter, 2))
    (a, b), (na, nb), (ea, eb) = pts, normals, edges
    if ea == eb:
        return None                  # both on one edge: the fingers would close along the surface
    return Grasp2D(a, na, b, nb, "uniform")


@accepts("strategy is a free label of where the grasp came from", strategy="option")
def grasp_from_line(obj: Polygon2D, s: float, angle: float, strategy: str = "line") -> Grasp2D | None:
    """The grasp whose first contact sits at arc length ``s`` (metres) and whose
    closing line is the inward normal there turned by ``angle`` radians (CCW).

    The second contact is where that line finally leaves the object. None when
    the line does not enter the object (``|angle|`` of 90 degrees or more).
    """
    instance("obj", obj, Polygon2D)
    s, angle = finite_float("s", s), finite_float("angle", angle)
    text("strategy", strategy)
    p, n, _ = obj.boundary_point(s)
    u = rotate_2d(-n, angle)
    t, edges = obj.line_hits(p, u)
    far = t > 1e-9
    if not far.any():
        return None
    k = int(np.flatnonzero(far)[-1])
    return Grasp2D(p, n, p + t[k] * u, obj.edge_normals[edges[k]], strategy)


def _along_normal(obj: Polygon2D, rng: np.random.Generator, spread: float) -> Grasp2D | None:
    s = rng.uniform(0, obj.edge_lengths.sum())
    return grasp_from_line(obj, s, rng.uniform(-spread, spread), "along_normal")


#: most candidates one sample_grasps_2d call may draw
MAX_GRASPS_2D = 1_000_000


@accepts("n = 0 asks for no candidates (an empty list)", n="zero")
def sample_grasps_2d(obj: Polygon2D, n: int, rng: np.random.Generator | int, strategy: str = "uniform",
                     spread: float = np.radians(45.0), max_tries: int = 50) -> list[Grasp2D]:
    """``n`` reachable grasp candidates on ``obj`` from ``strategy`` (see module docstring).

    ``spread`` (radians) is the largest turn of the closing line away from the
    first contact's inward normal (``along_normal`` only). ``rng`` is a numpy
    Generator or an int seed. Raises ValueError if fewer than ``n`` reachable
    candidates turn up in ``max_tries * n`` draws.
    """
    if not isinstance(obj, Polygon2D):
        raise TypeError(f"obj must be a Polygon2D, got {type(obj).__name__}")
    n, rng = nonneg_int("n", n, MAX_GRASPS_2D), as_rng("rng", rng)
    strategy = one_of("strategy", strategy, STRATEGIES)
    spread = finite_float("spread", spread, 0.0, np.pi / 2)
    max_tries = positive_int("max_tries", max_tries, 10_000)
    out: list[Grasp2D] = []
    for _ in range(max_tries * max(n, 1)):
        if len(out) == n:
            break
        g = _uniform(obj, rng) if strategy == "uniform" else _along_normal(obj, rng, spread)
        if g is not None and g.width > 1e-4 and approach_clear(obj, g.p1, g.p2):
            out.append(g)
    if len(out) < n:
        raise ValueError(f"only {len(out)} of n={n} reachable candidates found on seed {obj.seed}")
    return out


@accepts("a frictionless cone (half-angle 0) is Def 2.4's limit case", half_angle="zero")
def label_grasps_2d(grasps: list[Grasp2D], half_angle: float) -> np.ndarray:
    """Antipodal labels (Def 2.4) for a friction cone of ``half_angle`` radians: bool (len(grasps),)."""
    grasps = sequence("grasps", grasps, of=Grasp2D)
    half_angle = finite_float("half_angle", half_angle, 0.0, np.pi / 2)
    p1, n1, p2, n2 = grasp_arrays(grasps)
    if len(grasps) == 0:
        return np.zeros(0, dtype=bool)
    return is_antipodal(p1, n1, p2, n2, half_angle)


@accepts("a frictionless cone (half-angle 0) is Def 2.4's limit case", half_angle="zero", grasps="empty")
def rank_grasps_2d(grasps: list[Grasp2D], half_angle: float, sigma: float = np.radians(5.0)
                   ) -> tuple[list[Grasp2D], np.ndarray]:
    """Grasps sorted by decreasing GQ (Eq 6.4; cone ``half_angle`` and scale ``sigma``, radians),
    and their GQ. Ties keep the sampling order, so the ranking is deterministic.
    """
    grasps = sequence("grasps", grasps, of=Grasp2D)
    half_angle = finite_float("half_angle", half_angle, 0.0, np.pi / 2)
    sigma = positive_float("sigma", sigma)
    p1, n1, p2, n2 = grasp_arrays(grasps)
    if len(grasps) == 0:
        return [], np.zeros(0)
    gq = grasp_quality(p1, n1, p2, n2, half_angle, sigma)
    order = np.argsort(-gq, kind="stable")
    return [grasps[i] for i in order], gq[order]
