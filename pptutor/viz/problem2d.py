"""2D pictures of the static actions of Gualtieri 2021, Sec. 2.2 (Defs 2.4, 2.5), for chapters 01 and 04.

One convention for every drawing function here and in
:mod:`pptutor.viz.antipodal2d`: ``draw_*(ax, ...)`` takes the matplotlib
``Axes`` first, draws into it and returns it; :func:`finish` then sets equal
aspect, limits and axes in centimetres. The geometry comes from
:mod:`pptutor.geometry.polygon2d` (contacts, resting poses) and
:mod:`pptutor.geometry.antipodal` (the verdict of Def 2.4); nothing is
computed twice. Units: metres in, centimetres on the axes; radians.

* :func:`draw_polygon`, :func:`draw_cone`, :func:`draw_grasp`: an object, a
  friction cone, a two-finger grasp coloured by the antipodal test;
* :func:`draw_placement`: a polygon resting on one hull face, coloured by the
  stability test (Def 2.5);
* :func:`draw_feasibility_table`: which grasp works at which placement (Sec. 2.3.1).
"""
from __future__ import annotations

import matplotlib
import matplotlib.ticker as mticker
import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Polygon as PolygonPatch, Wedge

from pptutor.checks import accepts, boolean, finite_array, finite_float, integer, positive_float, \
    sequence, text, unit_rows
from pptutor.checks import axes as check_axes
from pptutor.geometry.antipodal import is_antipodal
from pptutor.geometry.polygon2d import as_polygon, polygon_centroid, rest_on_face, rotation_2d
from pptutor.viz._args import color as check_color

GOOD, BAD = "tab:green", "tab:red"
CONE_COLOR = "tab:blue"
OBJECT_FACE, OBJECT_EDGE = "0.85", "0.25"
#: cell colours of the feasibility table (the Greens map between -0.3 and 1.3 at 1 and 0)
FEASIBLE, INFEASIBLE = (matplotlib.colormaps["Greens"](x) for x in (1.3 / 1.6, 0.3 / 1.6))
#: metres -> centimetres on the axes
_CM = mticker.FuncFormatter(lambda v, _: f"{100 * v:g}")


def _vertices(shape) -> np.ndarray:
    return as_polygon("shape", getattr(shape, "vertices", shape))


def draw_polygon(ax, shape, pose=(0.0, 0.0, 0.0), com: bool = True, **kw):
    """Fill ``shape`` (an (N, 2) vertex array or anything with ``.vertices``, metres)
    placed at ``pose`` = (x, y, angle); with ``com``, mark its centre of mass with a +."""
    check_axes("ax", ax)
    v = _vertices(shape)
    pose = finite_array("pose", pose, (3,))
    com = boolean("com", com)
    x, y, a = (float(p) for p in pose)
    w = v @ rotation_2d(a).T + [x, y]
    ax.add_patch(PolygonPatch(w, closed=True, facecolor=kw.pop("facecolor", OBJECT_FACE),
                              edgecolor=kw.pop("edgecolor", OBJECT_EDGE), label="object", **kw))
    if com:
        c = rotation_2d(a) @ polygon_centroid(v) + [x, y]
        ax.plot(*c, marker="+", color="k", ms=7, ls="none", label="centre of mass")
    return ax


@accepts("a frictionless cone (half-angle 0) draws as a line", half_angle="zero")
def draw_cone(ax, p, n, half_angle: float, length: float = 0.015, color: str = CONE_COLOR):
    """The friction cone at contact ``p`` (m) with outward normal ``n``: the wedge of
    directions within ``half_angle`` (rad) of ``-n``, drawn ``length`` m long."""
    check_axes("ax", ax)
    p, n = finite_array("p", p, (2,)), unit_rows("n", n, shape=(2,))
    half = finite_float("half_angle", half_angle, 0.0, np.pi / 2)
    check_color("color", color)
    inward = np.degrees(np.arctan2(-n[1], -n[0]))
    h = np.degrees(half)
    ax.add_patch(Wedge(tuple(np.asarray(p, float)), finite_float("length", length, 0.0, open_low=True),
                       inward - h, inward + h, color=color, alpha=0.3, lw=0, label="friction cone"))
    return ax


def _check_grasp(grasp) -> None:
    for part in ("p1", "n1", "p2", "n2"):
        if not hasattr(grasp, part):
            raise TypeError(f"grasp must have contacts p1, p2 and normals n1, n2 (a Grasp2D), "
                            f"got {type(grasp).__name__}")


@accepts("a frictionless cone (half-angle 0) is Def 2.4's limit case", half_angle="zero")
def grasp_is_antipodal(grasp, half_angle: float) -> bool:
    """Def 2.4 for a grasp with contacts ``p1, p2`` and outward normals ``n1, n2``."""
    _check_grasp(grasp)
    return bool(is_antipodal(grasp.p1, grasp.n1, grasp.p2, grasp.n2, half_angle))


@accepts("a frictionless cone (half-angle 0) is Def 2.4's limit case", half_angle="zero")
def draw_grasp(ax, grasp, half_angle: float | None = None, color: str | None = None,
               cones: bool = True, cone_length: float = 0.015, lw: float = 2.0):
    """A two-finger grasp: both contacts and the closing line between them.

    ``grasp`` has contacts ``p1, p2`` and outward unit normals ``n1, n2`` (m),
    e.g. a :class:`pptutor.grasping.grasp2d.Grasp2D`. With ``half_angle`` (rad)
    the friction cones are drawn (unless ``cones=False``) and the line is
    green when the grasp is antipodal (Def 2.4), red when not; ``color``
    overrides that colour. Returns ``ax``.
    """
    check_axes("ax", ax)
    for part in ("p1", "n1", "p2", "n2"):
        if not hasattr(grasp, part):
            raise TypeError(f"grasp must have contacts p1, p2 and normals n1, n2 (a Grasp2D), "
                            f"got {type(grasp).__name__}")
    if half_angle is not None:
        half_angle = finite_float("half_angle", half_angle, 0.0, np.pi / 2)
    cones = boolean("cones", cones)
    cone_length, lw = positive_float("cone_length", cone_length), positive_float("lw", lw)
    if color is not None:
        check_color("color", color)
    if color is None:
        color = "k" if half_angle is None else (GOOD if grasp_is_antipodal(grasp, half_angle) else BAD)
    if half_angle is not None and cones:
        draw_cone(ax, grasp.p1, grasp.n1, half_angle, cone_length)
        draw_cone(ax, grasp.p2, grasp.n2, half_angle, cone_length)
    ax.plot([grasp.p1[0], grasp.p2[0]], [grasp.p1[1], grasp.p2[1]], "-", color=color, lw=lw,
            label="closing line")
    ax.plot([grasp.p1[0], grasp.p2[0]], [grasp.p1[1], grasp.p2[1]], "o", color=color, ms=4,
            label="finger contacts")
    return ax


def grasp_legend_handles(cones: bool = True) -> list:
    """Legend entries that explain :func:`draw_grasp`'s colours and marks."""
    cones = boolean("cones", cones)
    handles = [Patch(facecolor=OBJECT_FACE, edgecolor=OBJECT_EDGE, label="object"),
               Line2D([], [], marker="+", color="k", ls="none", label="centre of mass"),
               Line2D([], [], color=GOOD, marker="o", ms=4, lw=2, label="antipodal"),
               Line2D([], [], color=BAD, marker="o", ms=4, lw=2, label="not antipodal")]
    if cones:
        handles.insert(2, Patch(color=CONE_COLOR, alpha=0.3, label="friction cone"))
    return handles


def grasp_legend(ax, cones: bool = True, **kw):
    """A legend on ``ax`` with :func:`grasp_legend_handles`; returns ``ax``."""
    check_axes("ax", ax)
    kw.setdefault("fontsize", 7)
    ax.legend(handles=grasp_legend_handles(cones), **kw)
    return ax


@accepts("a zero margin puts the limits on the shape itself", margin="zero")
def finish(ax, shape=None, margin: float = 0.01, title: str | None = None, ylabel: str = "y (cm)"):
    """Equal aspect, limits ``margin`` m around ``shape`` (if given), axes labelled in cm."""
    check_axes("ax", ax)
    margin = finite_float("margin", margin, 0.0)
    if title is not None:
        text("title", title)
    text("ylabel", ylabel)
    ax.set_aspect("equal")
    if shape is not None:
        v = _vertices(shape)
        lo, hi = v.min(0) - margin, v.max(0) + margin
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
    ax.xaxis.set_major_formatter(_CM)
    ax.yaxis.set_major_formatter(_CM)
    ax.set_xlabel("x (cm)", fontsize=8)
    ax.set_ylabel(ylabel, fontsize=8)
    ax.tick_params(labelsize=7)
    if title:
        ax.set_title(title, fontsize=9)
    return ax


def draw_placement(ax, vertices, com, normal):
    """The polygon resting on its hull face with outward ``normal`` (see
    :func:`pptutor.geometry.polygon2d.rest_on_face`), its com and the vertical
    through it; support face and vertical green if the placement is stable
    (Def 2.5), red if the object tips. Axes in cm, equal aspect; returns ``ax``."""
    check_axes("ax", ax)
    pose = rest_on_face(vertices, com, normal)
    color = GOOD if pose.stable else BAD
    w, c = pose.vertices, pose.com
    span = float(np.ptp(w[:, 0]))
    ax.plot([w[:, 0].min() - 0.3 * span, w[:, 0].max() + 0.3 * span], [0, 0], "-", color="0.3",
            lw=3, label="table")
    ax.add_patch(PolygonPatch(w, closed=True, facecolor=OBJECT_FACE, edgecolor=OBJECT_EDGE, label="object"))
    ax.plot(list(pose.support), [0, 0], "-", color=color, lw=5, label="support face")
    ax.plot([c[0], c[0]], [c[1], 0.0], "--", color=color, lw=1.5, label="gravity through com")
    ax.plot(*c, "o", color="k", ms=5, label="centre of mass")
    ax.autoscale_view()
    finish(ax, title=f"{'stable' if pose.stable else 'tips over'}: margin {100 * pose.margin:+.1f} cm",
           ylabel="height (cm)")
    return ax


def draw_feasibility_table(ax, table, grasp_names: list[str], place_names: list[str],
                           plan: list[tuple[int, int]] | None = None, start: int | None = None):
    """Grasps x placements feasibility table (Sec. 2.3.1) as a grid of cells.

    Filled cells are feasible grasps. With ``plan`` (``(grasp, placement)``
    steps, as returned by
    :func:`pptutor.planning.regrasp_example.shortest_regrasp_sequence`) and its
    ``start`` placement, every cell a step uses is ringed: each grasp is used at
    the placement it picks from and at the one it places at, joined by a line
    (one colour per step). Returns ``ax``.
    """
    check_axes("ax", ax)
    grasp_names = [text(f"grasp_names[{i}]", n) for i, n in enumerate(sequence("grasp_names", grasp_names, 1))]
    place_names = [text(f"place_names[{i}]", n) for i, n in enumerate(sequence("place_names", place_names, 1))]
    t = np.asarray(table)
    if t.ndim != 2 or t.dtype != bool or t.shape != (len(grasp_names), len(place_names)):
        raise ValueError(f"table must be a bool array of shape ({len(grasp_names)}, "
                         f"{len(place_names)}), got dtype {t.dtype} shape {t.shape}")
    if plan is not None and start is None:
        raise ValueError("start must be given with plan")
    if start is not None:
        integer("start", start, 0, t.shape[1] - 1)
    for step in plan or []:
        if (len(step) != 2 or not 0 <= step[0] < t.shape[0] or not 0 <= step[1] < t.shape[1]):
            raise ValueError(f"plan steps must be (grasp, placement) index pairs inside the table, "
                             f"got {step!r}")
    ax.imshow(t, cmap="Greens", vmin=-0.3, vmax=1.3, aspect="auto")
    ax.set_xticks(range(len(place_names)), [f"P{j}: {n}" for j, n in enumerate(place_names)],
                  rotation=35, ha="right")
    ax.set_yticks(range(len(grasp_names)), grasp_names)
    ax.set_xticks(np.arange(-0.5, len(place_names)), minor=True)
    ax.set_yticks(np.arange(-0.5, len(grasp_names)), minor=True)
    ax.grid(which="minor", color="w", lw=1)
    ax.tick_params(which="minor", length=0)
    ax.set_xlabel("placement")
    ax.set_ylabel("grasp (closing axis, palm side)")
    handles = [Patch(color=FEASIBLE, label="feasible"), Patch(color=INFEASIBLE, label="infeasible")]
    if plan is not None:
        here = start
        for k, (g, q) in enumerate(plan):
            color = ("tab:orange", "tab:purple", "tab:blue", "tab:red")[k % 4]
            handles += ax.plot([here, q], [g, g], "o-", color=color, mfc="none", ms=12, mew=2,
                               label=f"step {k + 1}: grasp {grasp_names[g]}")
            here = q
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    ax.set_title("which grasp works where")
    return ax
