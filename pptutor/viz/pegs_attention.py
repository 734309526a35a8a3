"""Pictures of hierarchical spatial attention on the pegs-on-disks grid (after Gualtieri 2021, Figs 5.5-5.6).

:func:`attention_frames` lists, level by level, the cube the sensor sees, the
8-octant observation and the octant chosen on the way to a target cell;
:func:`plot_attention_frame` draws one frame in 3D (pegs red triangles, disks
blue circles, observed cube yellow, chosen octant green);
:func:`attention_legend` keys them; :func:`attention_widget` puts the frames behind a slider.
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from pptutor.hsa.pegs_grid import cell_coords, validate_layout
from pptutor.hsa.abstraction import actions_to_cell, octant_side, octant_summaries, refine_focus, grid_contents
from pptutor.checks import axes as check_axes
from pptutor.checks import instance, int_array, integer, power_of_two


def attention_frames(pegs, disks, target: int, m: int) -> list[dict]:
    """One dict per level on the way to cell ``target``: focus, side, summaries (8, 3), chosen octant."""
    pegs, disks = validate_layout(pegs, disks, m)
    target = integer("target", target, 0, m ** 3 - 1)
    scene = grid_contents(pegs[None], disks[None], m)
    focus = np.zeros(3, dtype=np.int64)
    frames = []
    for level, a in enumerate(actions_to_cell(int(target), m)):
        summ = octant_summaries(scene, focus[None], level)[0]
        nxt = refine_focus(focus, level, a, m)
        frames.append({"level": level, "focus": focus.copy(), "side": 2 * octant_side(m, level),
                       "summaries": summ, "action": a, "chosen_corner": nxt.copy(),
                       "chosen_side": octant_side(m, level)})
        focus = nxt
    return frames


def _cube(ax, corner, side, color, alpha):
    x0, y0, z0 = corner
    r = [0, side]
    for s, e in [((0, 0, 0), (1, 0, 0)), ((0, 0, 0), (0, 1, 0)), ((0, 0, 0), (0, 0, 1)), ((1, 1, 1), (0, 1, 1)),
                 ((1, 1, 1), (1, 0, 1)), ((1, 1, 1), (1, 1, 0)), ((1, 0, 0), (1, 1, 0)), ((1, 0, 0), (1, 0, 1)),
                 ((0, 1, 0), (1, 1, 0)), ((0, 1, 0), (0, 1, 1)), ((0, 0, 1), (1, 0, 1)), ((0, 0, 1), (0, 1, 1))]:
        ax.plot([x0 + r[s[0]], x0 + r[e[0]]], [y0 + r[s[1]], y0 + r[e[1]]], [z0 + r[s[2]], z0 + r[e[2]]],
                color=color, alpha=alpha, lw=1.5)


def plot_attention_frame(frame: dict, pegs, disks, m: int, ax=None):
    """Draw one frame of :func:`attention_frames` on a 3D axis (created if ``ax`` is None).

    ``pegs`` and ``disks`` are a layout of :func:`pptutor.hsa.pegs_grid.validate_layout` (n >= 1 each).
    """
    if ax is not None:
        check_axes("ax", ax)
    instance("frame", frame, dict, "dict from attention_frames")
    if "focus" not in frame or "side" not in frame:
        raise ValueError(f"frame must hold 'focus' and 'side' (a frame of attention_frames), got keys {sorted(frame)}")
    m = power_of_two("m", m, 1024)
    int_array("pegs", np.atleast_1d(pegs), (None,), 0, m ** 3)
    int_array("disks", np.atleast_1d(disks), (None,), 0, m ** 3 - 1)
    validate_layout(np.atleast_1d(pegs), np.atleast_1d(disks), m)     # n >= 1 pegs, one disk per peg
    if ax is None:
        ax = plt.figure(figsize=(4, 4)).add_subplot(projection="3d")
    hand = m ** 3
    pegs = [p for p in np.atleast_1d(pegs) if p != hand]
    disks = list(np.atleast_1d(disks))
    if disks:
        d = cell_coords(np.array(disks), m) + 0.5
        ax.scatter(d[:, 0], d[:, 1], d[:, 2], c="tab:blue", marker="o", s=60, label="disk")
    if pegs:
        p = cell_coords(np.array(pegs), m) + 0.5
        ax.scatter(p[:, 0], p[:, 1], p[:, 2] + 0.15, c="tab:red", marker="^", s=60, label="peg")
    _cube(ax, (0, 0, 0), m, "0.7", 0.6)
    _cube(ax, frame["focus"], frame["side"], "gold", 1.0)
    _cube(ax, frame["chosen_corner"], frame["chosen_side"], "green", 1.0)
    ax.set(xlim=(0, m), ylim=(0, m), zlim=(0, m), xticks=[0, m], yticks=[0, m], zticks=[0, m])
    ax.set_box_aspect((1, 1, 1))
    for axis, name in (("x", "x"), ("y", "y"), ("z", "z")):
        getattr(ax, f"set_{axis}label")(f"{name} (cells)", fontsize=7, labelpad=-8)
    ax.tick_params(labelsize=6, pad=-2)
    s = frame["summaries"].astype(int)
    ax.set_title(f"level {frame['level'] + 1}: octant {frame['action']}\n"
                 f"$G_p$={''.join(map(str, s[:, 0]))} $G_d$={''.join(map(str, s[:, 1]))}\n"
                 f"$G_e$={''.join(map(str, s[:, 2]))}", fontsize=8)
    return ax


def attention_legend(ax) -> None:
    """Key for :func:`plot_attention_frame`: pegs, disks, the observed cube and the chosen octant."""
    check_axes("ax", ax)
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color="tab:red", marker="^", ls="", label="peg"),
               Line2D([], [], color="tab:blue", marker="o", ls="", label="disk"),
               Line2D([], [], color="gold", label="cube the sensor sees"),
               Line2D([], [], color="green", label="octant chosen")]
    ax.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(0.0, 1.0))


def plot_attention(pegs, disks, target: int, m: int):
    """All levels of one overt action side by side; returns the figure."""
    frames = attention_frames(pegs, disks, target, m)
    fig = plt.figure(figsize=(3.2 * len(frames), 3.6))
    for i, fr in enumerate(frames):
        ax = plot_attention_frame(fr, pegs, disks, m, fig.add_subplot(1, len(frames), i + 1, projection="3d"))
        if i == 0:
            attention_legend(ax)
    fig.tight_layout()
    return fig


def attention_widget(pegs, disks, target: int, m: int):
    """A slider over the levels of one overt action; returns the ipywidgets VBox (slider, output)."""
    import ipywidgets as widgets

    frames = attention_frames(pegs, disks, target, m)
    slider = widgets.IntSlider(value=1, min=1, max=len(frames), description="level")
    out = widgets.Output()

    def show(change=None):
        out.clear_output(wait=True)
        with out:
            attention_legend(plot_attention_frame(frames[slider.value - 1], pegs, disks, m))
            plt.show()

    slider.observe(show, names="value")
    show()
    return widgets.VBox([slider, out])
