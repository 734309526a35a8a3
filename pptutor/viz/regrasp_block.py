"""3D views of chapter 01's block regrasp (Gualtieri 2021, Fig. 2.2), with matplotlib.

:func:`draw_block_scene` draws the block of :mod:`pptutor.planning.regrasp_example`
resting in one placement (table, neighbouring blocks, and the grasps used
there: finger contacts and palm direction); :func:`plan_views` draws one such
panel per placement a regrasp plan visits. Axes are in centimetres with equal
scale on x, y and z. The poses come from
:func:`pptutor.planning.regrasp_example.placement_pose`, which the tests check.
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from pptutor.planning.regrasp_example import (Block, Grasp, Placement, grasp_points, neighbour_poses,
                                              placement_pose)
from pptutor.checks import axes as check_axes
from pptutor.checks import accepts, finite_float, instance, integer, positive_float, sequence, text
from pptutor.geometry.transforms import check_pose
from pptutor.viz._args import color as check_color

BLOCK_COLOR, NEIGHBOUR_COLOR, TABLE_COLOR = "tab:blue", "0.6", "0.85"
GRASP_COLORS = ("tab:orange", "tab:purple", "tab:red", "tab:green")
_FACES = ((0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5))


def _box_faces(block: Block, pose: np.ndarray) -> list[np.ndarray]:
    c = block.corners() @ pose[:3, :3].T + pose[:3, 3]
    return [100 * c[list(f)] for f in _FACES]          # centimetres


def draw_box(ax, block: Block, pose: np.ndarray, color: str, alpha: float = 0.5):
    """One block at ``pose`` (4 x 4, metres) as six shaded faces; returns ``ax``."""
    check_axes("ax", ax)
    instance("block", block, Block)
    pose = check_pose(pose, "pose")
    alpha = finite_float("alpha", alpha, 0.0, 1.0)
    check_color("color", color)
    ax.add_collection3d(Poly3DCollection(_box_faces(block, pose), facecolor=color, edgecolor="k",
                                         linewidths=0.5, alpha=alpha))
    return ax


def draw_block_scene(ax, block: Block, placement: Placement, grasps: list[tuple[Grasp, str, str]] = (),
                     title: str | None = None):
    """``block`` resting in ``placement`` on a table, its neighbours, and ``grasps``.

    ``grasps`` is a list of ``(grasp, label, colour)``: each is drawn as its two
    finger contacts (dots joined by the closing line) and an arrow from the palm
    side towards the block, with ``label`` in the legend. ``ax`` must be a 3D
    axes (``projection="3d"``); it is drawn in the order added, grasps on top.
    Returns ``ax``.
    """
    check_axes("ax", ax)
    instance("block", block, Block)
    instance("placement", placement, Placement)
    for i, item in enumerate(sequence("grasps", grasps)):
        if not (isinstance(item, (tuple, list)) and len(item) == 3 and isinstance(item[0], Grasp)):
            raise TypeError(f"grasps[{i}] must be a (Grasp, label, colour) triple, got {item!r}"[:200])
    if title is not None:
        text("title", title)
    ax.computed_zorder = False
    T = placement_pose(block, placement)
    span = 100 * max(block.size) * 0.9
    table = np.array([[-span, -span, 0], [span, -span, 0], [span, span, 0], [-span, span, 0]])
    ax.add_collection3d(Poly3DCollection([table], facecolor=TABLE_COLOR, edgecolor="0.5", alpha=0.4))
    for N in neighbour_poses(block, placement):
        draw_box(ax, block, N, NEIGHBOUR_COLOR, alpha=0.35)
    draw_box(ax, block, T, BLOCK_COLOR, alpha=0.6)
    handles = [Patch(color=BLOCK_COLOR, alpha=0.6, label="block"),
               Patch(color=NEIGHBOUR_COLOR, alpha=0.6, label="neighbour"),
               Patch(color=TABLE_COLOR, label="table (z = 0)")]
    for g, label, color in grasps:
        pts = 100 * (grasp_points(block, g) @ T[:3, :3].T + T[:3, 3])
        face = 100 * (grasp_points(block, g, palm_offset=1e-9)[2] @ T[:3, :3].T + T[:3, 3])
        ax.plot(*pts[:2].T, "o-", color=color, ms=6, lw=2)             # finger contacts, closing line
        ax.quiver(*pts[2], *(0.8 * (face - pts[2])), color=color, lw=2,  # palm approach towards its face
                  arrow_length_ratio=0.35)
        handles.append(Line2D([], [], color=color, marker="o", lw=2, label=label))
    top = 100 * max(block.size) * 1.15
    ax.set(xlim=(-span, span), ylim=(-span, span), zlim=(0, top),
           xlabel="x (cm)", ylabel="y (cm)", zlabel="z (cm)")
    ax.set_box_aspect((2 * span, 2 * span, top))         # equal scale on all three axes
    ax.view_init(elev=22, azim=-58)
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.02), ncol=2, fontsize=7)
    if title:
        ax.set_title(title, fontsize=9)
    return ax


@accepts("an empty plan (start is already a goal) shows the start placement alone", plan="empty")
def plan_views(block: Block, placements: list[Placement], grasps: list[Grasp],
               plan: list[tuple[int, int]], start: int, size: float = 3.6) -> Figure:
    """One 3D panel per placement of ``plan`` (``(grasp, placement)`` steps from ``start``).

    Each panel shows the grasp that puts the block down there (if any) and the
    grasp that picks it up next (if any): where the two differ, that is a
    regrasp. Step k's grasp has colour ``GRASP_COLORS[k]`` in every panel.
    """
    instance("block", block, Block)
    placements = sequence("placements", placements, 1, of=Placement)
    grasps = sequence("grasps", grasps, of=Grasp)
    plan = sequence("plan", plan)
    start = integer("start", start, 0, len(placements) - 1)
    if plan and not grasps:
        raise ValueError(f"grasps must hold the grasps that plan's {len(plan)} steps refer to, got none")
    for i, step in enumerate(plan):
        if not (isinstance(step, (tuple, list)) and len(step) == 2):
            raise TypeError(f"plan[{i}] must be a (grasp, placement) index pair, got {step!r}")
        integer(f"plan[{i}] grasp", step[0], 0, len(grasps) - 1)
        integer(f"plan[{i}] placement", step[1], 0, len(placements) - 1)
    size = positive_float("size", size, 20.0)
    visits = [start] + [q for _, q in plan]
    fig = plt.figure(figsize=(size * len(visits), size * 1.25))
    for k, here in enumerate(visits):
        ax = fig.add_subplot(1, len(visits), k + 1, projection="3d")
        shown = []
        if k > 0:
            g = grasps[plan[k - 1][0]]
            shown.append((g, f"placed with: {g.name}", GRASP_COLORS[(k - 1) % len(GRASP_COLORS)]))
        if k < len(plan):
            g = grasps[plan[k][0]]
            shown.append((g, f"picked with: {g.name}", GRASP_COLORS[k % len(GRASP_COLORS)]))
        draw_block_scene(ax, block, placements[here], shown, title=f"{k}: {placements[here].name}")
    fig.subplots_adjust(left=0.0, right=0.95, bottom=0.22, top=0.95, wspace=0.15)
    return fig
