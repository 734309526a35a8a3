"""Figures of the regrasp-planning chapter: clouds with grasps and support faces, the regrasp
graph as a matrix (Fig. 6.3), the GQ model (Fig. 6.4), a packing height map, and a 3D replay
of an executed plan (Gualtieri 2021, Sec. 6.2-6.3)."""
from __future__ import annotations

from types import SimpleNamespace

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import ListedColormap
from scipy.stats import truncnorm

from pptutor.planning.regrasp_graph import FEASIBLE, GOAL, INFEASIBLE, START, TEMPORARY, UNKNOWN
from pptutor.checks import axes as check_axes
from pptutor.checks import accepts, finite_array, finite_float, instance, integer, positive_float, positive_int, \
    sequence

KIND_COLORS = {START: "tab:blue", TEMPORARY: "tab:orange", GOAL: "tab:green"}


def draw_cloud_grasps(ax, points, grasps=None, com=None, faces=(), n_grasps: int = 12) -> None:
    """3D axes: the cloud (grey), up to ``n_grasps`` grasps as contact segments (red), the support
    faces' vertices (colours) with the COM and its rays along each face normal (black)."""
    check_axes("ax", ax)
    P = finite_array("points", points, (None, 3), min_rows=1)
    n_grasps = positive_int("n_grasps", n_grasps, 10_000)
    if grasps is not None and not hasattr(grasps, "contacts"):
        raise TypeError(f"grasps must have contacts (index pairs into points), got {type(grasps).__name__}")
    if com is not None:
        com = finite_array("com", com, (3,))
    faces = sequence("faces", faces)
    ax.scatter(*P.T, s=2, c="0.6", depthshade=False)
    if grasps is not None:
        for l, r in grasps.contacts[:n_grasps]:
            ax.plot(*np.stack([P[l], P[r]]).T, color="tab:red", lw=1.5)
    if com is not None:
        c = np.asarray(com, float)
        ax.scatter(*c, s=30, c="k")
        for k, f in enumerate(faces):
            V = P[list(f.vertices)]
            ax.scatter(*V.T, s=8, color=plt.cm.tab10(k % 10), depthshade=False)
            depth = float(np.max((V - c) @ f.normal))
            ax.plot(*np.stack([c, c + depth * f.normal]).T, color="k", lw=1)
    lo, hi = P.min(axis=0), P.max(axis=0)
    ax.set_box_aspect(hi - lo + 1e-9)
    ax.set_xlabel("x (m)"), ax.set_ylabel("y (m)"), ax.set_zlabel("z (m)")


def draw_regrasp_graph(ax, graph, steps=None, max_rows: int = 80) -> None:
    """The feasibility matrix (rows grasps, columns places [start | temporary | goal]) with
    feasible cells dark, a coloured band per column kind, and ``steps`` [(grasp, place)] as a path."""
    check_axes("ax", ax)
    if not (hasattr(graph, "table") and hasattr(graph, "kinds")):
        raise TypeError(f"graph must be a regrasp graph (with table and kinds), got {type(graph).__name__}")
    max_rows = positive_int("max_rows", max_rows, 100_000)
    if steps is not None:
        steps = sequence("steps", steps)
        for i, st in enumerate(steps):
            if not (isinstance(st, (tuple, list, np.ndarray)) and len(st) == 2):
                raise TypeError(f"steps[{i}] must be a (grasp, place) pair, got {st!r}")
    T = graph.table[:max_rows]
    img = np.select([T == FEASIBLE, T == INFEASIBLE, T == UNKNOWN], [2, 1, 0])
    ax.imshow(img, cmap=ListedColormap(["white", "0.9", "0.25"]), vmin=0, vmax=2, aspect="auto",
              interpolation="nearest")
    for j, k in enumerate(graph.kinds):
        ax.add_patch(plt.Rectangle((j - 0.5, -1.6), 1.0, 0.9, color=KIND_COLORS[int(k)], clip_on=False))
    if steps:
        here = int(graph.columns(START)[0])
        xs, ys = [], []
        for g, q in steps:
            xs += [here, q]
            ys += [g, g]
            here = q
        ax.plot(xs, ys, "-o", color="tab:red", lw=2, ms=5)
    ax.set_ylim(min(len(T), max_rows) - 0.5, -1.7)
    ax.set_xlabel("place (column): start | temporary | goal")
    ax.set_ylabel("grasp (row)")
    handles = [plt.Line2D([], [], color=c, lw=6) for c in KIND_COLORS.values()]
    handles += [plt.Line2D([], [], color="0.25", lw=6), plt.Line2D([], [], color="tab:red", marker="o")]
    ax.legend(handles, ["start", "temporary", "goal", "feasible cell", "plan"], loc="upper left",
              bbox_to_anchor=(1.01, 1.0), fontsize=8)


@accepts("a frictionless cone (theta_max 0) is the model's limit case", half_angle="zero")
def draw_gq_model(ax_pdf, ax_prob, sigma: float = 0.10, half_angle: float = np.radians(12.0)) -> None:
    """Fig. 6.4 right: truncated-normal densities of the contact angle for modes 0, 6, 12 degrees,
    and P(theta <= theta_max) against the mode."""
    check_axes("ax_pdf", ax_pdf)
    check_axes("ax_prob", ax_prob)
    sigma = positive_float("sigma", sigma)
    half_angle = finite_float("half_angle", half_angle, 0.0, np.pi / 2)
    theta = np.linspace(0, np.radians(40), 400)
    for mu_deg, color in ((0, "tab:blue"), (6, "tab:red"), (12, "gold")):
        mu = np.radians(mu_deg)
        a, b = (0 - mu) / sigma, (np.pi - mu) / sigma
        ax_pdf.plot(np.degrees(theta), truncnorm.pdf(theta, a, b, loc=mu, scale=sigma), color=color,
                    label=rf"$\mu$ = {mu_deg}$^\circ$")
    ax_pdf.axvline(np.degrees(half_angle), color="k", ls="--", lw=1, label=r"$\theta_{max}$")
    ax_pdf.set_xlabel(r"contact angle $\theta$ (deg)"), ax_pdf.set_ylabel("density (1/rad)")
    ax_pdf.legend(fontsize=8)
    mus = np.linspace(0, np.radians(30), 200)
    p = [truncnorm.cdf(half_angle, (0 - m) / sigma, (np.pi - m) / sigma, loc=m, scale=sigma) for m in mus]
    ax_prob.plot(np.degrees(mus), p, color="tab:purple")
    ax_prob.set_xlabel(r"mode $\mu_j$ (deg)"), ax_prob.set_ylabel(r"$P(\theta_j \leq \theta_{max})$")
    ax_prob.set_ylim(0, 1.02)


def draw_height_map(ax, packer, goals=(), objects=None) -> None:
    """The packer's height map (cm, box floor frame) with the footprints of ``goals`` outlined.

    ``goals`` are :class:`~pptutor.planning.regrasp_planner.Goal` of ``objects`` (each with ``points``, the
    cloud the goal's transform moves); goals need their objects.
    """
    from pptutor.planning.arrangement import HeightMapPacker  # noqa: PLC0415
    from pptutor.planning.regrasp_planner import Goal  # noqa: PLC0415
    check_axes("ax", ax)
    instance("packer", packer, HeightMapPacker)
    goals = sequence("goals", goals, of=Goal)
    if objects is not None:
        objects = sequence("objects", objects)
        for i, o in enumerate(objects):
            if not hasattr(o, "points"):
                raise TypeError(f"objects[{i}] must have points (a cloud to outline), got {type(o).__name__}")
    elif goals:
        raise ValueError(f"objects must be given to outline the {len(goals)} goals (objects is None)")
    for k, g in enumerate(goals):
        integer(f"goals[{k}].object_index", g.object_index, 0, len(objects) - 1)
    n = packer.n
    ext = [packer.origin[0], packer.origin[0] + n[0] * packer.cell,
           packer.origin[1], packer.origin[1] + n[1] * packer.cell]
    im = ax.imshow(100 * packer.heights.T, origin="lower", extent=ext, cmap="viridis", vmin=0)
    plt.colorbar(im, ax=ax, label="pile height (cm)")
    inv = np.linalg.inv(packer.box_pose)
    for k, g in enumerate(goals):
        if objects is None:
            continue
        q = objects[g.object_index].points @ (inv @ g.transform)[:3, :3].T + (inv @ g.transform)[:3, 3]
        ax.scatter(q[:, 0], q[:, 1], s=1, color=plt.cm.tab10(k % 10), label=f"goal {k}: {g.cost:.1f} cm")
    ax.set_aspect("equal")
    ax.set_xlabel("x in the box (m)"), ax.set_ylabel("y in the box (m)")
    if goals:
        ax.legend(fontsize=7, markerscale=6, loc="upper left", bbox_to_anchor=(1.25, 1.0))


def plan_animation(task, fps: int = 15, max_frames: int = 200):
    """A meshcat animation (static HTML) of everything ``task`` (run with ``record=True``) executed."""
    from pptutor.viz.ur5_replay import episode_animation

    if not (hasattr(task, "objects") and hasattr(getattr(task, "executor", None), "states")):
        raise TypeError(f"task must be a task with objects and an executor that recorded states "
                        f"(record=True), got {type(task).__name__}")
    objects = {o.name: o.obj for o in task.objects}
    return episode_animation(SimpleNamespace(states=task.executor.states), fps=fps, max_frames=max_frames,
                             objects=objects)
