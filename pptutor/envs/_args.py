"""Private argument checks of :mod:`pptutor.envs` (issue 17) that :mod:`pptutor.checks` has no general form for."""
from __future__ import annotations

from typing import Any

import numpy as np

from pptutor.checks import finite_array, integer, sequence

MAX_IMAGE_SIDE = 256      # pixels per side of a descriptor image (the course uses 24)
MAX_VOLUME_SIDE = 2.0     # m: a descriptor box side beyond this is not a hand's neighbourhood
MAX_PLACES = 10_000       # fixed place actions of an MDP (the course's sets have 42)


def image_shape(name: str, value: Any) -> tuple[int, int]:
    """``value`` as a pair of pixel counts in [1, MAX_IMAGE_SIDE]."""
    items = sequence(name, value)
    if len(items) != 2:
        raise ValueError(f"{name} must hold 2 pixel counts (nx, ny), got {len(items)}")
    return tuple(integer(f"{name}[{i}]", v, 1, MAX_IMAGE_SIDE) for i, v in enumerate(items))


def box_volume(name: str, value: Any) -> np.ndarray:
    """``value`` as a finite (3,) array of box sides in (0, MAX_VOLUME_SIDE] m."""
    v = finite_array(name, value, (3,))
    if np.any(v <= 0) or np.any(v > MAX_VOLUME_SIDE):
        raise ValueError(f"{name} must hold 3 box sides in (0, {MAX_VOLUME_SIDE:g}] m, got {v.tolist()}")
    return v


def descriptor_image(name: str, value: Any) -> np.ndarray:
    """``value`` checked as one finite (12, nx, ny) descriptor image; returned unchanged in dtype when an ndarray."""
    from pptutor.geometry.descriptors import N_CHANNELS
    arr = finite_array(name, value, (N_CHANNELS, None, None))
    if min(arr.shape[1:]) < 1 or max(arr.shape[1:]) > MAX_IMAGE_SIDE:
        raise ValueError(f"{name} must have 1 to {MAX_IMAGE_SIDE} pixels per side, got shape {arr.shape}")
    return arr


def place_vector(name: str, value: Any) -> np.ndarray:
    """``value`` checked as a (M,) place vector: zeros or one-hot, 1 <= M <= MAX_PLACES."""
    v = finite_array(name, value, (None,))
    if not 1 <= len(v) <= MAX_PLACES:
        raise ValueError(f"{name} must have 1 to {MAX_PLACES} entries, got {len(v)}")
    if np.any((v != 0) & (v != 1)) or np.count_nonzero(v) > 1:
        raise ValueError(f"{name} must be all zeros or one-hot, got {np.count_nonzero(v)} non-zero entries "
                         f"with values in [{v.min():g}, {v.max():g}]")
    return v


def reset_args(seed: Any, options: Any) -> None:
    """Check a gymnasium ``reset(seed=..., options=...)``: None or a non-negative int seed, None or a dict."""
    from pptutor.checks import instance, seed as check_seed
    if seed is not None:
        check_seed("seed", seed)
    if options is not None:
        instance("options", options, dict)
