"""Pictures for tabular RL (Gualtieri 2021, App. A): learning curves, gridworld maps, Q tables.

Each function draws on a matplotlib ``Axes`` (made when not given) and
returns it; the numbers drawn come from the arguments, so tests can check
the data without looking at pixels.
"""
from __future__ import annotations

from typing import Mapping

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes

from pptutor.checks import accepts, finite_array, finite_float, instance, probability, sequence, text
from pptutor.checks import axes as check_axes
from pptutor.envs.gridworld import ARROWS, GridWorld
from pptutor.rl.studies import smooth
from pptutor.viz._args import color as check_color
from pptutor.viz._args import colormap


@accepts("any number of episodes: a longer series is another valid input", runs="shape")
def seed_spread(runs) -> tuple[np.ndarray, np.ndarray]:
    """Mean and sample standard deviation (ddof = 1; 0 for one seed) across seeds, axis 0 of ``runs``."""
    r = finite_array("runs", runs, (None, None), min_rows=1)
    return r.mean(axis=0), (r.std(axis=0, ddof=1) if len(r) > 1 else np.zeros(r.shape[1]))


def plot_band(ax: Axes, x, runs, label: str | None = None, color=None, alpha: float = 0.2, **line_kw):
    """Draw the mean over seeds of ``runs`` (n_seeds, len(x)) as a line and mean +- one sigma as a band.

    The one way every mean +- sigma curve of the course is drawn; returns the line.
    """
    check_axes("ax", ax)
    alpha = probability("alpha", alpha)
    if color is not None:
        check_color("color", color)
    mean, std = seed_spread(runs)
    x = finite_array("x", x, (None,))
    if len(x) != len(mean):
        raise ValueError(f"x must have one entry per column of runs ({len(mean)}), got {len(x)}")
    (line,) = ax.plot(x, mean, color=color, label=label, **line_kw)
    ax.fill_between(x, mean - std, mean + std, color=line.get_color(), alpha=alpha, lw=0)
    return line


@accepts("a window wider than the series averages all of it", window="huge")
@accepts("any number of episodes: a longer series is another valid input", returns="shape")
def curve_band(returns: np.ndarray, window: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Mean and sample standard deviation across seeds of smoothed ``(n_seeds, n_episodes)`` returns."""
    r = finite_array("returns", returns, (None, None), min_rows=1)
    return seed_spread(smooth(r, window))


@accepts("a window wider than the series averages all of it", window="huge")
def plot_learning_curves(curves: Mapping[str, np.ndarray], window: int = 10, ax: Axes | None = None,
                         optimum: float | None = None) -> Axes:
    """Mean +- one standard deviation across seeds of each learner's (smoothed) training returns."""
    if ax is not None:
        check_axes("ax", ax)
    if not isinstance(curves, Mapping) or len(curves) == 0:
        raise ValueError("curves must be a non-empty mapping {name: (n_seeds, n_episodes) returns}")
    if optimum is not None:
        optimum = finite_float("optimum", optimum)
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 3.5))
    for name, returns in curves.items():
        smoothed = smooth(finite_array("curves", returns, (None, None), min_rows=1), window)
        plot_band(ax, np.arange(1, smoothed.shape[1] + 1), smoothed, label=name)
    if optimum is not None:
        ax.axhline(optimum, color="k", ls="--", lw=1, label="optimal")
    n_seeds = len(next(iter(curves.values())))
    ax.set_xlabel("training episode")
    ax.set_ylabel(f"return per episode (mean $\\pm\\sigma$, {n_seeds} seeds)")
    ax.legend(loc="lower right", fontsize=8)
    return ax


def _value_format(name: str, fmt) -> str:
    """``fmt`` when it is a str.format pattern that shows one number (e.g. '{:.1f}')."""
    text(name, fmt)
    try:
        shown = fmt.format(0.5)
    except (AttributeError, IndexError, KeyError, TypeError, ValueError) as e:
        raise ValueError(f"{name} must format one number, like '{{:.1f}}', got {fmt!r} ({e})") from None
    if shown == fmt:
        raise ValueError(f"{name} must hold a replacement field for the value, like '{{:.1f}}', got {fmt!r}")
    return fmt


def plot_grid(grid: GridWorld, values, ax: Axes | None = None, title: str = "", q=None,
              cmap: str = "viridis", fmt: str = "{:.1f}", colorbar: str | None = None) -> Axes:
    """Per-state ``values`` as a coloured grid with terminal labels and, if ``q`` is given, greedy arrows.

    ``colorbar``, when given, labels a colour bar (say what the colours measure, with units).
    """
    if ax is not None:
        check_axes("ax", ax)
    instance("grid", grid, GridWorld)
    values = finite_array("values", values, (None,))
    if len(values) != grid.n_states:
        raise ValueError(f"values must hold one entry per state of grid ({grid.n_states}), got {len(values)}")
    if q is not None:
        q = finite_array("q", q, (grid.n_states, None))
    text("title", title)
    colormap("cmap", cmap)
    _value_format("fmt", fmt)
    if colorbar is not None:
        text("colorbar", colorbar)
    if ax is None:
        _, ax = plt.subplots(figsize=(0.7 * grid.shape[1] + (2.0 if colorbar else 1.0), 0.7 * grid.shape[0] + 0.6))
    img = grid.grid_values(values)
    image = ax.imshow(img, cmap=cmap)
    arrows = grid.policy_arrows(q) if q is not None else None
    for (r, c) in grid.cells:
        ch = grid.layout[r][c]
        label = ch if ch not in ".S" else (arrows[r][c] if arrows else fmt.format(img[r, c]))
        ax.text(c, r, label, ha="center", va="center", fontsize=10,
                color="white" if ch not in "GX123456789" else "orange", weight="bold")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(title, fontsize=9)
    if colorbar:
        ax.figure.colorbar(image, ax=ax, fraction=0.046, pad=0.04).set_label(colorbar, fontsize=8)
    return ax


def plot_q_bars(q_star: np.ndarray, estimates: Mapping[str, np.ndarray], labels, ax: Axes | None = None) -> Axes:
    """Grouped bars: exact ``q_star`` and each learner's estimate, one group per (state, action) label.

    An estimate may be one table row per seed, ``(n_seeds, n_entries)``: the bar is then the mean and the
    error bar one sample standard deviation across seeds.
    """
    if ax is not None:
        check_axes("ax", ax)
    q_star = finite_array("q_star", q_star).ravel()
    if q_star.size == 0:
        raise ValueError("q_star must hold at least one value")
    labels = sequence("labels", labels)
    for i, lab in enumerate(labels):
        text(f"labels[{i}]", lab)
    instance("estimates", estimates, Mapping, "mapping {name: estimate}")
    if len(labels) != q_star.size:
        raise ValueError(f"labels must have one entry per value of q_star ({q_star.size}), got {len(labels)}")
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 3))
    series = {"exact $q^*$": (q_star, None)}
    for k, v in estimates.items():
        v = finite_array(f"estimates[{k!r}]", v)
        series[k] = seed_spread(v.reshape(-1, q_star.size)) if v.ndim == 2 else (v.ravel(), None)
    width = 0.8 / len(series)
    x = np.arange(q_star.size)
    for i, (name, (vals, err)) in enumerate(series.items()):
        ax.bar(x + (i - (len(series) - 1) / 2) * width, vals, width, label=name, yerr=err, capsize=2,
               color="k" if i == 0 else None, error_kw={"lw": 0.8})
    ax.set_xticks(x, labels, fontsize=8)
    ax.set_ylabel("action value (expected return)")
    ax.legend(fontsize=7, ncol=len(series))
    return ax


__all__ = ["ARROWS", "curve_band", "plot_band", "plot_grid", "plot_learning_curves", "plot_q_bars", "seed_spread"]
