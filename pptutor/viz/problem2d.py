"""2D pictures of the static actions of Gualtieri 2021, Sec. 2.2 (Defs 2.4, 2.5).

Two pictures, each split into a pure function that computes what is drawn
(tested) and a function that draws it with matplotlib (returns the figure):

* a polygon with two finger contacts, their friction cones and the segment
  between them, coloured by the antipodal test (Def 2.4);
* a polygon resting on one face of its convex hull, with the vertical line
  from its centre of mass to the table, coloured by the stability test
  (Def 2.5; the verdict agrees with ``pptutor.geometry.placement.stable_placements``,
  which the tests check).

Units: metres and radians. Polygons are (N, 2) vertex arrays in either
winding order; normals are OUTWARD unit vectors. The table is the line y = 0
with gravity along -y.
"""
from __future__ import annotations

from dataclasses import dataclass

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Polygon as PolygonPatch
from scipy.spatial import ConvexHull, QhullError

from pptutor.geometry.antipodal import friction_half_angle, is_antipodal

GOOD, BAD = "tab:green", "tab:red"


def _polygon(vertices) -> np.ndarray:
    v = np.asarray(vertices, dtype=float)
    if v.ndim != 2 or v.shape[1] != 2 or v.shape[0] < 3 or not np.all(np.isfinite(v)):
        raise ValueError(f"vertices must be a finite (N, 2) array with N >= 3, got shape {v.shape}")
    return v


def signed_area(vertices) -> float:
    """Shoelace area (m^2) of the polygon, positive when listed counter-clockwise."""
    v = _polygon(vertices)
    x, y = v[:, 0], v[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def polygon_centroid(vertices) -> np.ndarray:
    """Centre of mass (m) of the polygon's area, uniform density (as Def 2.1 assumes)."""
    v = _polygon(vertices)
    a = signed_area(v)
    if abs(a) < 1e-15:
        raise ValueError("vertices enclose no area")
    x, y = v[:, 0], v[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    return np.array([np.dot(x + xn, cross), np.dot(y + yn, cross)]) / (6.0 * a)


def contact_on_edge(vertices, edge: int, t: float) -> tuple[np.ndarray, np.ndarray]:
    """Point a fraction ``t`` in [0, 1] along edge ``edge`` (from vertex ``edge``
    to vertex ``edge + 1``) and that edge's outward unit normal."""
    v = _polygon(vertices)
    if not isinstance(edge, (int, np.integer)) or not 0 <= edge < len(v):
        raise ValueError(f"edge must be an index in [0, {len(v)}), got {edge!r}")
    if not 0.0 <= t <= 1.0:
        raise ValueError(f"t must be a fraction in [0, 1], got {t!r}")
    a, b = v[edge], v[(edge + 1) % len(v)]
    d = b - a
    length = float(np.hypot(*d))
    if length == 0.0:
        raise ValueError(f"edge {edge} has zero length")
    n = np.array([d[1], -d[0]]) / length          # outward for counter-clockwise order
    if signed_area(v) < 0:
        n = -n
    return a + t * d, n


def friction_cone_triangle(point, normal, half_angle: float, length: float) -> np.ndarray:
    """Vertices (3, 2) of the friction cone at a contact, drawn as a triangle.

    The apex is ``point``; the two legs have length ``length`` (m) and make the
    angle ``half_angle`` (rad) with the inward normal ``-normal``, so the
    triangle covers the directions a finger may push along without slipping.
    """
    p = np.asarray(point, dtype=float)
    n = np.asarray(normal, dtype=float)
    if (p.shape != (2,) or n.shape != (2,) or not np.all(np.isfinite(p))
            or not abs(np.hypot(*n) - 1.0) <= 1e-6):
        raise ValueError(f"point must be (2,) and normal a unit (2,) vector, got {point!r}, {normal!r}")
    if not 0.0 <= half_angle < np.pi / 2:
        raise ValueError(f"half_angle must be in [0, pi/2) radians, got {half_angle!r}")
    if not length > 0:
        raise ValueError(f"length must be positive, got {length!r}")
    inward = -n
    legs = []
    for s in (1.0, -1.0):
        c, si = np.cos(s * half_angle), np.sin(s * half_angle)
        legs.append(p + length * np.array([c * inward[0] - si * inward[1],
                                           si * inward[0] + c * inward[1]]))
    return np.array([p, legs[0], legs[1]])


def draw_grasp(vertices, contacts, mu: float, ax=None) -> Figure:
    """Polygon, two finger contacts with friction cones, and the squeeze line.

    ``contacts`` is ``((edge1, t1), (edge2, t2))`` (see :func:`contact_on_edge`);
    ``mu`` the friction coefficient. The line is green when the grasp is
    antipodal (``is_antipodal`` with half-angle ``arctan(mu)``), red otherwise;
    the verdict is the axes title. Returns the figure.
    """
    v = _polygon(vertices)
    if len(contacts) != 2:
        raise ValueError(f"contacts must be two (edge, t) pairs, got {contacts!r}")
    half = friction_half_angle(mu)
    (p1, n1), (p2, n2) = (contact_on_edge(v, int(e), float(t)) for e, t in contacts)
    ok = bool(is_antipodal(p1, n1, p2, n2, half))
    if ax is None:
        _, ax = plt.subplots(figsize=(4, 4))
    ax.add_patch(PolygonPatch(v, closed=True, facecolor="0.85", edgecolor="0.2", label="object"))
    size = float(np.ptp(v, axis=0).max())
    for p, n in ((p1, n1), (p2, n2)):
        cone = friction_cone_triangle(p, n, half, 0.35 * size)
        ax.add_patch(PolygonPatch(cone, closed=True, facecolor="tab:blue", alpha=0.3,
                                  edgecolor="tab:blue", label="friction cone"))
        ax.plot(*p, "ko", ms=5)
    color = GOOD if ok else BAD
    ax.plot([p1[0], p2[0]], [p1[1], p2[1]], "-", color=color, lw=2, label="contact line")
    ax.set_title(f"{'antipodal' if ok else 'not antipodal'} (mu = {mu:g})")
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.axis("off")
    return ax.figure


@dataclass(frozen=True)
class RestingPose:
    """A polygon turned so that one hull face lies on the table (y = 0).

    ``vertices`` and ``com`` are in the table frame (m); ``support`` is the
    (x_low, x_high) interval of the face on the table; ``stable`` says whether
    ``com`` projects strictly inside it (Def 2.5)."""

    vertices: np.ndarray
    com: np.ndarray
    support: tuple[float, float]
    stable: bool


def hull_face_normals(vertices) -> np.ndarray:
    """Outward unit normals (k, 2) of the convex-hull edges, counter-clockwise from qhull."""
    v = _polygon(vertices)
    try:
        h = v[ConvexHull(v).vertices]              # counter-clockwise, collinear points dropped
    except QhullError:
        raise ValueError("vertices must span an area (they are all on one line)") from None
    d = np.roll(h, -1, axis=0) - h
    return np.stack([d[:, 1], -d[:, 0]], axis=1) / np.hypot(d[:, 0], d[:, 1])[:, None]


def rest_on_face(vertices, com, normal, tol: float = 1e-9) -> RestingPose:
    """Turn the polygon so its hull face with outward normal ``normal`` points down.

    The rotation takes ``normal`` to (0, -1); the shift puts the face on y = 0.
    ``stable`` is True iff the com's x lies inside the face's x-range by more
    than ``tol`` times the polygon's size. ``normal`` must be one of
    :func:`hull_face_normals`.
    """
    v = _polygon(vertices)
    c = np.asarray(com, dtype=float)
    if c.shape != (2,) or not np.all(np.isfinite(c)):
        raise ValueError(f"com must be a finite (2,) point, got {com!r}")
    n = np.asarray(normal, dtype=float)
    faces = hull_face_normals(v)
    match = np.flatnonzero(np.abs(faces @ n - 1.0) < 1e-9) if n.shape == (2,) else []
    if len(match) != 1:
        raise ValueError(f"normal must be an outward normal of a convex-hull edge, got {normal!r}")
    angle = -np.pi / 2 - np.arctan2(n[1], n[0])
    R = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    w, cw = v @ R.T, R @ c
    shift = np.array([0.0, -w[:, 1].min()])
    w, cw = w + shift, cw + shift
    on_table = w[np.abs(w[:, 1]) <= 1e-9 * max(float(np.ptp(w)), 1e-12) + 1e-12]
    lo, hi = float(on_table[:, 0].min()), float(on_table[:, 0].max())
    margin = tol * float(np.ptp(v, axis=0).max())
    return RestingPose(w, cw, (lo, hi), bool(lo + margin < cw[0] < hi - margin))


def draw_placement(vertices, com, normal, ax=None) -> Figure:
    """The polygon resting on the hull face ``normal``, with its com and the
    vertical line down to the table; green if the placement is stable, red if
    the object would tip. Returns the figure."""
    pose = rest_on_face(vertices, com, normal)
    if ax is None:
        _, ax = plt.subplots(figsize=(4, 3))
    color = GOOD if pose.stable else BAD
    w, c = pose.vertices, pose.com
    span = float(np.ptp(w[:, 0]))
    ax.plot([w[:, 0].min() - 0.3 * span, w[:, 0].max() + 0.3 * span], [0, 0], "-", color="0.3",
            lw=3, label="table")
    ax.add_patch(PolygonPatch(w, closed=True, facecolor="0.85", edgecolor="0.2", label="object"))
    ax.plot(list(pose.support), [0, 0], "-", color=color, lw=5, label="support face")
    ax.plot([c[0], c[0]], [c[1], 0.0], "--", color=color, lw=1.5, label="gravity through com")
    ax.plot(*c, "o", color="k", ms=6, label="com")
    ax.set_title("stable" if pose.stable else "tips over")
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.axis("off")
    return ax.figure


def draw_feasibility_table(table, grasp_names: list[str], place_names: list[str],
                           plan: list[tuple[int, int]] | None = None, start: int | None = None,
                           ax=None) -> Figure:
    """Grasps x placements feasibility table (Sec. 2.3.1) as a grid of cells.

    Filled cells are feasible grasps. With ``plan`` (``(grasp, placement)``
    steps, as returned by
    :func:`pptutor.planning.regrasp_example.shortest_regrasp_sequence`) and its
    ``start`` placement, every cell a step uses is ringed: each grasp is used at
    the placement it picks from and at the one it places at, joined by a line
    (one colour per step). Returns the figure.
    """
    t = np.asarray(table)
    if t.ndim != 2 or t.dtype != bool or t.shape != (len(grasp_names), len(place_names)):
        raise ValueError(f"table must be a bool array of shape ({len(grasp_names)}, "
                         f"{len(place_names)}), got dtype {t.dtype} shape {t.shape}")
    if plan is not None and start is None:
        raise ValueError("start must be given with plan")
    if start is not None and not (isinstance(start, (int, np.integer)) and 0 <= start < t.shape[1]):
        raise ValueError(f"start must be a placement index in [0, {t.shape[1]}), got {start!r}")
    for step in plan or []:
        if (len(step) != 2 or not 0 <= step[0] < t.shape[0] or not 0 <= step[1] < t.shape[1]):
            raise ValueError(f"plan steps must be (grasp, placement) index pairs inside the table, "
                             f"got {step!r}")
    if ax is None:
        _, ax = plt.subplots(figsize=(0.9 * len(place_names) + 3, 0.35 * len(grasp_names) + 1.5))
    ax.imshow(t, cmap="Greens", vmin=-0.3, vmax=1.3, aspect="auto")
    ax.set_xticks(range(len(place_names)), place_names, rotation=35, ha="right")
    ax.set_yticks(range(len(grasp_names)), grasp_names)
    ax.set_xticks(np.arange(-0.5, len(place_names)), minor=True)
    ax.set_yticks(np.arange(-0.5, len(grasp_names)), minor=True)
    ax.grid(which="minor", color="w", lw=1)
    ax.tick_params(which="minor", length=0)
    if plan is not None:
        here = start
        for k, (g, q) in enumerate(plan):
            color = ("tab:orange", "tab:purple", "tab:blue", "tab:red")[k % 4]
            ax.plot([here, q], [g, g], "o-", color=color, mfc="none", ms=12, mew=2,
                    label=f"step {k + 1}: grasp {grasp_names[g]}")
            here = q
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    ax.set_title("which grasp works where")
    return ax.figure
