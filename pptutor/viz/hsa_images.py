"""Pictures for deep HSA (Gualtieri 2021, Figs 5.4, 5.8, 5.14, 5.16): what each level sees and chooses.

:func:`draw_level` shows one level's image with the region its offsets may
reach (the box ``d``, blue) and the sample it chose (red cross), as Figs 5.4
and 5.8 draw them; :func:`draw_decision` does it for every level of one
overt stage; :func:`draw_views` shows the three projections of Fig. 5.16.
Axes are in centimetres of the sensor frame (rows x, columns y for the
top view). The drawn numbers come from the arguments, so tests can check
the data without looking at pixels.
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Rectangle

from pptutor.hsa.levels import Level
from pptutor.checks import axes as check_axes
from pptutor.checks import boolean, finite_array, instance, integer, one_of, sequence, text

VIEW_AXES = {"z": ("x", "y"), "y": ("x", "z"), "x": ("y", "z")}


def _box(name: str, z) -> np.ndarray:
    """A box size (3,) of positive sides (m)."""
    z = finite_array(name, z, (3,))
    if np.any(z <= 0):
        raise ValueError(f"{name} must hold three positive box sides (m), got {z}")
    return z


def _square(name: str, image, leading: tuple = ()) -> np.ndarray:
    """``image`` as finite square images (*leading, n, n) with n >= 1 (HSA images are n_px x n_px)."""
    arr = finite_array(name, image, (*leading, None, None))
    if arr.shape[-1] != arr.shape[-2] or arr.shape[-1] == 0:
        raise ValueError(f"{name} must be square images of at least one pixel (n, n), got shape {arr.shape}")
    return arr


def image_extent(z, direction: str = "z") -> list[float]:
    """imshow extent (cm) of an image of box ``z`` (m) viewed along ``direction``: columns left-right, rows top-down."""
    axes = {"x": 0, "y": 1, "z": 2}
    r, c = (axes[a] for a in VIEW_AXES[one_of("direction", direction, tuple(VIEW_AXES))])
    zc = 100 * _box("z", z)
    return [-zc[c] / 2, zc[c] / 2, zc[r] / 2, -zc[r] / 2]


def draw_level(ax, image: np.ndarray, level: Level, chosen: int | None = None, title: str | None = None,
               direction: str = "z"):
    """One level's image (values in [0, 1], square n x n) with its offset range and chosen sample (position levels)."""
    check_axes("ax", ax)
    instance("level", level, Level)
    image = _square("image", image)
    if chosen is not None:
        chosen = integer("chosen", chosen, 0, len(level.offsets) - 1)
    if title is not None:
        text("title", title)
    direction = one_of("direction", direction, tuple(VIEW_AXES))
    ext = image_extent(level.z, direction)
    im = ax.imshow(image, cmap="viridis", vmin=0.0, vmax=1.0, extent=ext, interpolation="nearest")
    if level.kind == "position" and direction == "z":
        dx, dy = 50 * level.d[0], 50 * level.d[1]
        ax.add_patch(Rectangle((-dy, -dx), 2 * dy, 2 * dx, fill=False, ec="tab:blue", lw=1.5))
        if chosen is not None:
            off = 100 * level.offsets[int(chosen), :3, 3]
            ax.plot(off[1], off[0], "x", color="red", ms=9, mew=2.5)
    elif level.kind == "orientation" and chosen is not None:
        R = level.offsets[int(chosen), :3, :3]
        half = 0.35 * (ext[1] - ext[0])
        ax.plot([-half * R[1, 0], half * R[1, 0]], [-half * R[0, 0], half * R[0, 0]], color="red", lw=2.5)
    a, b = VIEW_AXES[direction]
    ax.set_xlabel(f"sensor {b} (cm)")
    ax.set_ylabel(f"sensor {a} (cm)")
    ax.set_aspect("equal")
    if title:
        ax.set_title(title, fontsize=10)
    return im


def draw_decision(decision, hierarchy, holding: bool = False, axes=None, titles=None):
    """Every level of one overt stage: its input image (first channel), offset range and choice."""
    holding = boolean("holding", holding)
    if not hasattr(hierarchy, "levels"):
        raise TypeError(f"hierarchy must be an HSA hierarchy (with levels(holding)), got {type(hierarchy).__name__}")
    if not (hasattr(decision, "inputs") and hasattr(decision, "actions")):
        raise TypeError(f"decision must hold inputs and actions (an HSA decision), got {type(decision).__name__}")
    levels = hierarchy.levels(holding)
    if titles is not None:
        titles = sequence("titles", titles)
        if len(titles) < len(levels):
            raise ValueError(f"titles must hold one title per level ({len(levels)}), got {len(titles)}")
        for i, t in enumerate(titles[:len(levels)]):
            text(f"titles[{i}]", t)
    if axes is not None:
        given = sequence("axes", np.atleast_1d(axes).ravel() if isinstance(axes, np.ndarray) else
                         ([axes] if not isinstance(axes, (list, tuple)) else axes))
        if len(given) < len(levels):
            raise ValueError(f"axes must hold one Axes per level ({len(levels)}), got {len(given)}")
        for i, ax in enumerate(given[:len(levels)]):
            check_axes(f"axes[{i}]", ax)
    if axes is None:
        _, axes = plt.subplots(1, len(levels), figsize=(3.2 * len(levels), 3.2))
    axes = np.atleast_1d(axes)
    im = None
    for l, (ax, level) in enumerate(zip(axes, levels)):
        title = titles[l] if titles else f"level {l + 1}"
        im = draw_level(ax, decision.inputs[l][0], level, decision.actions[l], title)
    return axes, im


def draw_views(axes, images: np.ndarray, z, titles=("along z (approach)", "along y (closing)", "along x")):
    """The three projections of Fig. 5.16 (images (3, n, n) for directions z, y, x) of box ``z`` (m)."""
    axes = sequence("axes", np.atleast_1d(axes) if isinstance(axes, np.ndarray) else axes, 3)
    for i, ax in enumerate(axes[:3]):
        check_axes(f"axes[{i}]", ax)
    images = _square("images", images, (3,))
    _box("z", z)
    titles = sequence("titles", titles, 3)
    for i, t in enumerate(titles[:3]):
        text(f"titles[{i}]", t)
    im = None
    for ax, img, d, t in zip(axes, images, ("z", "y", "x"), titles):
        im = ax.imshow(img, cmap="viridis", vmin=0.0, vmax=1.0, extent=image_extent(z, d), interpolation="nearest")
        a, b = VIEW_AXES[d]
        ax.set_xlabel(f"sensor {b} (cm)")
        ax.set_ylabel(f"sensor {a} (cm)")
        ax.set_title(t, fontsize=10)
        ax.set_aspect("equal")
    return im
