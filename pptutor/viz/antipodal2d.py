"""Pictures and the interactive explorer of chapter 04 (antipodal grasps in 2D).

Drawing helpers take a matplotlib ``Axes`` and return it; the explorer's
logic (:func:`explore_grasp`) is a plain function that tests call without a
browser, and :func:`grasp_explorer` wires it to ipywidgets sliders for the
friction coefficient and the grasp angle. Units: metres, radians.
"""
from __future__ import annotations

from dataclasses import dataclass

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Circle, Polygon, Wedge

from pptutor.geometry.antipodal import contact_angles, friction_half_angle, grasp_quality, is_antipodal
from pptutor.grasping.grasp2d import Grasp2D, grasp_from_line
from pptutor.objects.polygons2d import Polygon2D
from pptutor.sim.world2d import FINGER_RADIUS, simulate_grasp

COLORS = {"ok": "tab:green", "bad": "tab:red", "object": "0.8", "edge": "0.3"}


def _rot(a: float) -> np.ndarray:
    return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])


def draw_polygon(ax, obj: Polygon2D, pose=(0.0, 0.0, 0.0), **kw):
    """Fill ``obj`` placed at ``pose`` = (x, y, angle); marks its centre of mass."""
    x, y, a = pose
    v = obj.vertices @ _rot(a).T + [x, y]
    ax.add_patch(Polygon(v, closed=True, facecolor=kw.pop("facecolor", COLORS["object"]),
                         edgecolor=kw.pop("edgecolor", COLORS["edge"]), **kw))
    ax.plot(x, y, marker="+", color="k", ms=6)
    return ax


def draw_cone(ax, p, n, half_angle: float, length: float = 0.015, color: str = "tab:blue"):
    """The friction cone at contact ``p``: directions within ``half_angle`` of ``-n``."""
    inward = np.degrees(np.arctan2(-n[1], -n[0]))
    h = np.degrees(half_angle)
    ax.add_patch(Wedge(tuple(p), length, inward - h, inward + h, color=color, alpha=0.25, lw=0))
    return ax


def draw_grasp(ax, g: Grasp2D, color: str, cones: float | None = None, lw: float = 1.2):
    """Closing line and contacts of ``g``; with ``cones`` (a half-angle) also both friction cones."""
    ax.plot([g.p1[0], g.p2[0]], [g.p1[1], g.p2[1]], color=color, lw=lw)
    ax.plot([g.p1[0], g.p2[0]], [g.p1[1], g.p2[1]], "o", color=color, ms=3)
    if cones is not None:
        draw_cone(ax, g.p1, g.n1, cones)
        draw_cone(ax, g.p2, g.n2, cones)
    return ax


def finish(ax, obj: Polygon2D | None = None, margin: float = 0.01, title: str | None = None):
    """Equal aspect, no ticks, limits around ``obj``."""
    ax.set_aspect("equal")
    if obj is not None:
        lo, hi = obj.vertices.min(0) - margin, obj.vertices.max(0) + margin
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title, fontsize=9)
    return ax


def draw_frame(ax, obj: Polygon2D, frame: dict):
    """One snapshot of a grasp trial (from ``simulate_grasp(..., record_every=k)``)."""
    draw_polygon(ax, obj, frame["object"])
    px, py, pa = frame["palm"]
    ax.add_patch(Polygon(np.array([[-0.06, 0.0], [0.06, 0.0]]) @ _rot(pa).T + [px, py],
                         closed=False, edgecolor="k", lw=1, alpha=0.3))
    for fx, fy in frame["fingers"]:
        ax.add_patch(Circle((fx, fy), FINGER_RADIUS, color="k"))
        ax.plot([px, fx], [py, fy], color="k", lw=0.6, alpha=0.5)
    ax.axhline(0.0, color="0.4", lw=2)
    return ax


def filmstrip(obj: Polygon2D, frames: list[dict], n: int = 6, size: float = 1.8):
    """A row of ``n`` evenly spaced snapshots of a grasp trial, as a figure.

    Every panel shows the same window: the palm's whole path plus 5 cm around it.
    """
    picks = [frames[int(i)] for i in np.linspace(0, len(frames) - 1, n)]
    palm = np.array([f["palm"][:2] for f in frames])
    lo, hi = palm.min(axis=0) - 0.05, palm.max(axis=0) + 0.05
    fig, axes = plt.subplots(1, n, figsize=(size * n, size * (hi[1] - lo[1]) / (hi[0] - lo[0])))
    for ax, fr in zip(axes, picks):
        draw_frame(ax, obj, fr)
        finish(ax, title=f"t = {fr['t']:.2f} s")
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
    fig.tight_layout()
    return fig


def draw_placements(ax, obj: Polygon2D):
    """Hull edges colored by Def 2.5 (green stable, red not), with the com's projections."""
    from pptutor.geometry.placement import hull_faces, stable_placements

    draw_polygon(ax, obj)
    stable = stable_placements(obj.vertices, obj.com)
    for f in hull_faces(obj.vertices):
        ok = any(np.allclose(f.normal, n) for n in stable)
        a, b = obj.vertices[f.vertices[0]], obj.vertices[f.vertices[-1]]
        ax.plot([a[0], b[0]], [a[1], b[1]], color=COLORS["ok" if ok else "bad"], lw=3, alpha=0.8)
        q = obj.com - (f.normal @ obj.com + f.offset) * f.normal
        ax.plot([obj.com[0], q[0]], [obj.com[1], q[1]], ":", color=COLORS["ok" if ok else "bad"], lw=1)
    return finish(ax, obj)


def draw_confusion(ax, counts: dict, title: str, labels=("no", "yes")):
    """A 2 x 2 confusion matrix (rows: prediction, columns: physics) with counts."""
    m = np.array([[counts["true_neg"], counts["false_neg"]], [counts["false_pos"], counts["true_pos"]]])
    ax.imshow(m, cmap="Blues")
    for (i, j), v in np.ndenumerate(m):
        ax.text(j, i, str(v), ha="center", va="center", color="k" if v < m.max() / 2 else "w")
    ax.set_xticks([0, 1], [f"physics: {labels[0]}", f"physics: {labels[1]}"])
    ax.set_yticks([0, 1], [f"predicted: {labels[0]}", f"predicted: {labels[1]}"])
    ax.set_title(f"{title}\nagreement {counts['agreement']:.3f} (n = {counts['n']})", fontsize=9)
    return ax


@dataclass(frozen=True)
class Exploration:
    """What the explorer shows for one slider setting."""

    grasp: Grasp2D | None
    half_angle: float        # rad
    theta1: float            # rad, angle of the closing line to the inward normal at p1
    theta2: float
    predicted: bool          # antipodal (Def 2.4)
    simulated: bool          # rigid in pymunk (Def 2.2)
    gq: float                # Eq 6.4

    def summary(self) -> str:
        if self.grasp is None:
            return "the closing line misses the object"
        return (f"cone half-angle {np.degrees(self.half_angle):.1f} deg | contact angles "
                f"{np.degrees(self.theta1):.1f}, {np.degrees(self.theta2):.1f} deg | "
                f"antipodal: {self.predicted} | pymunk rigid: {self.simulated} | GQ {self.gq:.2f}")


def explore_grasp(obj: Polygon2D, mu: float, angle_deg: float, s: float | None = None, seed: int = 0,
                  sigma: float = np.radians(5.0)) -> Exploration:
    """Prediction and physics for the grasp whose first contact sits at arc length ``s``
    (metres from vertex 0; default: the middle of the first edge) and whose closing line
    is that contact's inward normal turned ``angle_deg`` degrees."""
    half = friction_half_angle(mu)
    if s is None:
        s = 0.5 * float(obj.edge_lengths[0])
    g = grasp_from_line(obj, s, np.radians(angle_deg))
    if g is None:
        return Exploration(None, half, np.pi, np.pi, False, False, 0.0)
    t1, t2 = contact_angles(g.p1, g.n1, g.p2, g.n2)
    pred = bool(is_antipodal(g.p1, g.n1, g.p2, g.n2, half))
    sim = bool(simulate_grasp(obj, g, mu, seed))
    gq = float(grasp_quality(g.p1, g.n1, g.p2, g.n2, half, sigma))
    return Exploration(g, half, float(t1), float(t2), pred, sim, gq)


def draw_exploration(ax, obj: Polygon2D, e: Exploration):
    """The object, both friction cones and the closing line colored by the prediction."""
    draw_polygon(ax, obj)
    if e.grasp is not None:
        draw_grasp(ax, e.grasp, COLORS["ok" if e.predicted else "bad"], cones=e.half_angle, lw=2)
    return finish(ax, obj, title=e.summary().replace(" | ", "\n", 2))


def grasp_explorer(obj: Polygon2D, s: float | None = None, seed: int = 0):
    """ipywidgets box: sliders for mu and the grasp angle, a redrawn picture and a text line.

    ``s`` places the first contact as in :func:`explore_grasp` (default: middle of the first edge).

    The picture is a PNG in an ``Image`` widget (not a live figure), so the stored
    widget state shows the last drawing in the static book as well.
    """
    import io

    import ipywidgets as w

    mu = w.FloatSlider(value=0.4, min=0.0, max=1.0, step=0.05, description="mu")
    angle = w.FloatSlider(value=10.0, min=-60.0, max=60.0, step=2.5, description="angle (deg)")
    text = w.HTML()
    image = w.Image(format="png")

    def redraw(*_):
        e = explore_grasp(obj, mu.value, angle.value, s=s, seed=seed)
        text.value = e.summary()
        fig, ax = plt.subplots(figsize=(3.6, 3.6))
        draw_exploration(ax, obj, e)
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=80, metadata={"Software": None})
        plt.close(fig)
        image.value = buf.getvalue()

    mu.observe(redraw, names="value")
    angle.observe(redraw, names="value")
    redraw()
    return w.VBox([w.HBox([mu, angle]), text, image])
