"""Argument checks shared by the viz modules that :mod:`pptutor.checks` has no general form for."""
from __future__ import annotations

from typing import Any

import numpy as np


def color(name: str, value: Any) -> Any:
    """``value`` when matplotlib reads it as one colour (a name, '#rrggbb', an RGB(A) tuple in [0, 1])."""
    from matplotlib.colors import is_color_like  # noqa: PLC0415
    if value is None or isinstance(value, (bool, np.bool_)) or not is_color_like(value):
        raise ValueError(f"{name} must be a matplotlib colour (a name such as 'tab:blue', '#rrggbb' or an RGB "
                         f"tuple in [0, 1]), got {type(value).__name__} {value!r:.60}")
    return value


def colormap(name: str, value: Any) -> str:
    """``value`` when it names a registered matplotlib colormap."""
    import matplotlib  # noqa: PLC0415
    if not isinstance(value, str):
        raise TypeError(f"{name} must be the name of a matplotlib colormap, got {type(value).__name__} {value!r:.60}")
    if value not in matplotlib.colormaps:
        raise ValueError(f"{name} must name a matplotlib colormap (e.g. 'viridis'), got {value!r}")
    return value


def figure(name: str, value: Any) -> Any:
    """``value`` when it is a matplotlib Figure (or SubFigure) to add axes to."""
    from matplotlib.figure import FigureBase  # noqa: PLC0415
    if not isinstance(value, FigureBase):
        raise TypeError(f"{name} must be a matplotlib Figure, got {type(value).__name__} {value!r:.60}")
    return value
