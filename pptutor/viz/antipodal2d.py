"""Pictures and the interactive explorer of chapter 04 (antipodal grasps in 2D).

The object, cone and grasp primitives (``draw_polygon``, ``draw_cone``,
``draw_grasp``, ``finish``, ``grasp_legend``) are those of
:mod:`pptutor.viz.problem2d`, with its convention: ``draw_*(ax, ...)`` draws
into ``ax`` and returns it. This module adds trial filmstrips, hull-face
stability, confusion matrices and the explorer, whose logic
(:func:`explore_grasp`) is a plain function that tests call without a
browser; :func:`grasp_explorer` wires it to ipywidgets sliders for the cone
half-angle and the grasp angle. Units: metres, radians (degrees on sliders).
"""
from __future__ import annotations

from dataclasses import dataclass

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch, Polygon

from pptutor.checks import accepts, check_fields, finite_float, instance, nonneg_int, positive_float, positive_int, \
    sequence, text
from pptutor.checks import axes as check_axes
from pptutor.geometry.antipodal import REGRASP_CONE_HALF_ANGLE, contact_angles, grasp_quality, is_antipodal
from pptutor.geometry.placement import face_is_stable, hull_faces
from pptutor.geometry.polygon2d import rotation_2d
from pptutor.grasping.grasp2d import Grasp2D, grasp_from_line
from pptutor.objects.polygons2d import Polygon2D
from pptutor.sim.world2d import FINGER_RADIUS, simulate_grasp
from pptutor.viz.problem2d import (BAD, GOOD, OBJECT_EDGE, OBJECT_FACE, draw_cone, draw_grasp,  # noqa: F401
                                   draw_polygon, finish, grasp_legend)

#: the explorer's GQ scale (rad): Fig. 6.4's sigma = 0.10
EXPLORER_SIGMA = 0.10


def draw_frame(ax, obj: Polygon2D, frame: dict):
    """One snapshot of a grasp trial (from ``simulate_grasp(..., record_every=k)``)."""
    check_axes("ax", ax)
    instance("obj", obj, Polygon2D)
    instance("frame", frame, dict, "dict (a frame of simulate_grasp)")
    missing = [k for k in ("object", "palm", "fingers") if k not in frame]
    if missing:
        raise ValueError(f"frame must hold 'object', 'palm' and 'fingers', missing {missing}")
    draw_polygon(ax, obj, frame["object"])
    px, py, pa = frame["palm"]
    ax.add_patch(Polygon(np.array([[-0.06, 0.0], [0.06, 0.0]]) @ rotation_2d(pa).T + [px, py],
                         closed=False, edgecolor="k", lw=1, alpha=0.3))
    for fx, fy in frame["fingers"]:
        ax.add_patch(Circle((fx, fy), FINGER_RADIUS, color="k"))
        ax.plot([px, fx], [py, fy], color="k", lw=0.6, alpha=0.5)
    ax.axhline(0.0, color="0.4", lw=2)
    return ax


def filmstrip(obj: Polygon2D, frames: list[dict], n: int = 6, size: float = 1.8):
    """A row of ``n`` evenly spaced snapshots of a grasp trial, as a figure.

    Every panel shows the same window: the palm's whole path plus 5 cm around
    it; axes in cm (world frame, table top at y = 0), y labelled on the first.
    """
    instance("obj", obj, Polygon2D)
    frames = sequence("frames", frames, 1, of=dict)
    n, size = positive_int("n", n, 100), positive_float("size", size, 20.0)
    picks = [frames[int(i)] for i in np.linspace(0, len(frames) - 1, n)]
    palm = np.array([f["palm"][:2] for f in frames])
    lo, hi = palm.min(axis=0) - 0.05, palm.max(axis=0) + 0.05
    fig, axes = plt.subplots(1, n, figsize=(size * n, 0.4 + size * (hi[1] - lo[1]) / (hi[0] - lo[0])),
                             sharey=True)
    for k, (ax, fr) in enumerate(zip(axes, picks)):
        draw_frame(ax, obj, fr)
        finish(ax, title=f"t = {fr['t']:.2f} s", ylabel="y (cm)" if k == 0 else "")
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
    axes[-1].legend(handles=[Patch(facecolor=OBJECT_FACE, edgecolor=OBJECT_EDGE, label="object"),
                             Line2D([], [], marker="o", color="k", ls="none", label="fingertips"),
                             Line2D([], [], color="0.4", lw=2, label="table")],
                    fontsize=6, loc="upper right")
    fig.tight_layout()
    return fig


def draw_placements(ax, obj: Polygon2D, title: str | None = None):
    """Hull faces coloured by Def 2.5 (green stable, red not), each with the com's
    projection onto it (dotted), and a legend; axes in cm."""
    check_axes("ax", ax)
    instance("obj", obj, Polygon2D)
    if title is not None:
        text("title", title)
    draw_polygon(ax, obj)
    for f in hull_faces(obj.vertices):
        color = GOOD if face_is_stable(obj.vertices, obj.com, f) else BAD
        pts = obj.vertices[list(f.vertices)]
        d = np.array([-f.normal[1], f.normal[0]])
        a, b = pts[np.argmin(pts @ d)], pts[np.argmax(pts @ d)]
        ax.plot([a[0], b[0]], [a[1], b[1]], color=color, lw=3, alpha=0.8)
        q = obj.com - (f.normal @ obj.com + f.offset) * f.normal
        ax.plot([obj.com[0], q[0]], [obj.com[1], q[1]], ":", color=color, lw=1)
    ax.legend(handles=[Line2D([], [], color=GOOD, lw=3, label="stable hull face"),
                       Line2D([], [], color=BAD, lw=3, label="unstable hull face"),
                       Line2D([], [], color="k", ls=":", lw=1, label="com projected on face"),
                       Line2D([], [], marker="+", color="k", ls="none", label="centre of mass")],
              fontsize=6, loc="lower right")
    return finish(ax, obj, title=title)


def draw_confusion(ax, counts: dict, title: str, labels=("no", "yes")):
    """A 2 x 2 confusion matrix (rows: prediction, columns: physics) with counts."""
    check_axes("ax", ax)
    instance("counts", counts, dict)
    missing = [k for k in ("true_neg", "false_neg", "false_pos", "true_pos", "agreement", "n") if k not in counts]
    if missing:
        raise ValueError(f"counts must hold the confusion counts, agreement and n, missing {missing}")
    text("title", title)
    labels = sequence("labels", labels)
    if len(labels) != 2:
        raise ValueError(f"labels must be two names (negative, positive), got {len(labels)}")
    for i, lab in enumerate(labels):
        text(f"labels[{i}]", lab)
    m = np.array([[counts["true_neg"], counts["false_neg"]], [counts["false_pos"], counts["true_pos"]]])
    ax.imshow(m, cmap="Blues")
    for (i, j), v in np.ndenumerate(m):
        ax.text(j, i, str(v), ha="center", va="center", color="k" if v < m.max() / 2 else "w")
    ax.set_xticks([0, 1], [f"physics: {labels[0]}", f"physics: {labels[1]}"])
    ax.set_yticks([0, 1], [f"predicted: {labels[0]}", f"predicted: {labels[1]}"])
    ax.set_title(f"{title}\nagreement {counts['agreement']:.3f} (n = {counts['n']})", fontsize=9)
    ax.set_xlabel("pymunk outcome (count per cell)", fontsize=8)
    ax.set_ylabel("geometric test", fontsize=8)
    return ax


@accepts("a frictionless cone (half-angle 0, mu = 0) is Def 2.4's limit case", half_angle="zero")
@dataclass(frozen=True)
class Exploration:
    """What the explorer shows for one slider setting."""

    grasp: Grasp2D | None
    half_angle: float        # rad, friction cone; pymunk uses mu = tan(half_angle)
    theta1: float            # rad, angle of the closing line to the inward normal at p1
    theta2: float
    predicted: bool          # antipodal (Def 2.4)
    simulated: bool          # rigid in pymunk (Def 2.2)
    gq: float                # Eq 6.4

    def __post_init__(self) -> None:
        check_fields(self)
        finite_float("half_angle", self.half_angle, 0.0, np.pi / 2)
        finite_float("theta1", self.theta1, 0.0, np.pi)
        finite_float("theta2", self.theta2, 0.0, np.pi)
        finite_float("gq", self.gq, 0.0, 1.0)

    def summary(self) -> str:
        if self.grasp is None:
            return "the closing line misses the object"
        return (f"cone half-angle {np.degrees(self.half_angle):.1f} deg (mu {np.tan(self.half_angle):.2f}) | "
                f"contact angles {np.degrees(self.theta1):.1f}, {np.degrees(self.theta2):.1f} deg | "
                f"antipodal: {self.predicted} | pymunk rigid: {self.simulated} | GQ {self.gq:.2f}")


@accepts("a frictionless cone (half-angle 0, mu = 0) is Def 2.4's limit case", half_angle="zero")
def explore_grasp(obj: Polygon2D, half_angle: float, grasp_angle: float, s: float | None = None,
                  seed: int = 0, sigma: float = EXPLORER_SIGMA) -> Exploration:
    """Prediction and physics for one grasp and one friction cone.

    The first contact sits at arc length ``s`` (metres from vertex 0; default:
    the middle of the first edge); the closing line is that contact's inward
    normal turned by ``grasp_angle`` (rad). The cone has ``half_angle`` (rad) and
    pymunk's friction coefficient is ``tan(half_angle)``; GQ uses ``sigma`` (rad).
    """
    instance("obj", obj, Polygon2D)
    half = finite_float("half_angle", half_angle, 0.0, np.pi / 2, open_high=True)
    grasp_angle = finite_float("grasp_angle", grasp_angle)
    seed = nonneg_int("seed", seed)
    if s is None:
        s = 0.5 * float(obj.edge_lengths[0])
    g = grasp_from_line(obj, s, grasp_angle)
    if g is None:
        return Exploration(None, half, np.pi, np.pi, False, False, 0.0)
    t1, t2 = contact_angles(g.p1, g.n1, g.p2, g.n2)
    pred = bool(is_antipodal(g.p1, g.n1, g.p2, g.n2, half))
    sim = bool(simulate_grasp(obj, g, float(np.tan(half)), seed))
    gq = float(grasp_quality(g.p1, g.n1, g.p2, g.n2, half, sigma))
    return Exploration(g, half, float(t1), float(t2), pred, sim, gq)


def draw_exploration(ax, obj: Polygon2D, e: Exploration):
    """The object, both friction cones and the closing line coloured by the prediction."""
    check_axes("ax", ax)
    instance("obj", obj, Polygon2D)
    instance("e", e, Exploration)
    draw_polygon(ax, obj)
    if e.grasp is not None:
        draw_grasp(ax, e.grasp, e.half_angle)
    return finish(ax, obj, title=e.summary().replace(" | ", "\n", 2))


def grasp_explorer(obj: Polygon2D, s: float | None = None, seed: int = 0):
    """ipywidgets box: sliders for the cone half-angle and the grasp angle (degrees),
    a redrawn picture and a text line. The cone starts at the dissertation's
    12 degrees (``REGRASP_CONE_HALF_ANGLE``).

    ``s`` places the first contact as in :func:`explore_grasp` (default: middle of the first edge).

    The picture is a PNG in an ``Image`` widget (not a live figure), so the stored
    widget state shows the last drawing in the static book as well.
    """
    import io

    import ipywidgets as w

    cone = w.FloatSlider(value=round(float(np.degrees(REGRASP_CONE_HALF_ANGLE)), 1), min=0.0, max=45.0,
                         step=1.0, description="cone (deg)")
    angle = w.FloatSlider(value=10.0, min=-60.0, max=60.0, step=2.5, description="angle (deg)")
    text = w.HTML()
    image = w.Image(format="png", layout=w.Layout(align_self="flex-start"))  # its own 288 px, not stretched

    def redraw(*_):
        e = explore_grasp(obj, np.radians(cone.value), np.radians(angle.value), s=s, seed=seed)
        text.value = e.summary()
        fig, ax = plt.subplots(figsize=(3.6, 3.6))
        draw_exploration(ax, obj, e)
        grasp_legend(ax, loc="lower left", fontsize=6)
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=80, metadata={"Software": None})
        plt.close(fig)
        image.value = buf.getvalue()

    cone.observe(redraw, names="value")
    angle.observe(redraw, names="value")
    redraw()
    return w.VBox([w.HBox([cone, angle]), text, image])
