"""An epsilon slider showing exploration versus exploitation (Gualtieri 2021, App. A.2, Eq. A.5).

The computation lives in :func:`pptutor.rl.studies.epsilon_study`; this
module only presents its outcomes. Each exploration rate gets one
precomputed picture (where the agent went during training, and what its
greedy policy does afterwards) and one caption from :func:`epsilon_caption`.
The slider selects a picture. It is linked to the picture stack both in
the browser (``jslink``, so the static book stays interactive without a
kernel) and in Python (so tests can drive it without a browser).
"""
from __future__ import annotations

import io
from typing import Sequence

import ipywidgets as widgets
import matplotlib.pyplot as plt
import numpy as np

from pptutor.checks import instance, sequence
from pptutor.envs.gridworld import GridWorld
from pptutor.rl.studies import EpsilonOutcome
from pptutor.viz.rl_plots import plot_grid


def epsilon_caption(outcome: EpsilonOutcome) -> str:
    """One line: the exploration rate, what training earned, what the learned greedy policy earns."""
    instance("outcome", outcome, EpsilonOutcome)
    return (f"epsilon = {outcome.epsilon:.2f}: mean training return {outcome.train_return:.2f}, "
            f"greedy return after training {outcome.greedy_return:.2f}")


def epsilon_frame(grid: GridWorld, outcome: EpsilonOutcome) -> bytes:
    """PNG picture of the mean visit counts per cell (log scale) for one exploration rate."""
    instance("grid", grid, GridWorld)
    instance("outcome", outcome, EpsilonOutcome)
    fig, ax = plt.subplots(figsize=(0.75 * grid.shape[1] + 2.0, 0.75 * grid.shape[0] + 0.9), dpi=80)
    visits = np.log10(1.0 + outcome.visits)
    plot_grid(grid, visits, ax=ax, cmap="magma", fmt="{:.1f}",
              title=f"$\\epsilon$ = {outcome.epsilon:.2f}: visits per cell during training",
              colorbar="$\\log_{10}$(1 + mean visits per seed)")
    buf = io.BytesIO()
    fig.savefig(buf, format="png", metadata={"Software": None})
    plt.close(fig)
    return buf.getvalue()


def epsilon_widget(grid: GridWorld, study: Sequence[EpsilonOutcome]) -> widgets.VBox:
    """A slider over the studied exploration rates, a caption and the visit picture of the chosen rate."""
    instance("grid", grid, GridWorld)
    study = sequence("study", study, 1, of=EpsilonOutcome)
    labels = [f"{o.epsilon:.2f}" for o in study]
    slider = widgets.SelectionSlider(options=labels, value=labels[0], description="epsilon",
                                     continuous_update=True)
    captions = widgets.Stack([widgets.HTML(epsilon_caption(o)) for o in study], selected_index=0)
    pictures = widgets.Stack([widgets.Image(value=epsilon_frame(grid, o), format="png") for o in study],
                             selected_index=0)
    for stack in (captions, pictures):
        widgets.jslink((slider, "index"), (stack, "selected_index"))

    def follow(change) -> None:                 # the same link, on the Python side
        captions.selected_index = pictures.selected_index = change["new"]

    slider.observe(follow, names="index")
    return widgets.VBox([slider, captions, pictures])


def selected_caption(widget: widgets.VBox) -> str:
    """The caption currently shown by an :func:`epsilon_widget` (for tests and printouts)."""
    instance("widget", widget, widgets.VBox, "epsilon_widget VBox")
    captions = widget.children[1]
    return captions.children[captions.selected_index].value
