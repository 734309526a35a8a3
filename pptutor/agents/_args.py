"""Private argument checks of :mod:`pptutor.agents` (issue 17): the observation dicts agents act on."""
from __future__ import annotations

from typing import Any

import numpy as np

from pptutor.checks import instance, integer

#: keys of a :class:`~pptutor.envs.tabletop.TabletopEnv` observation that the agents read
TABLETOP_KEYS = ("depth", "segmentation", "camera_poses", "intrinsics", "holding")


def observation(value: Any, keys: tuple[str, ...] = TABLETOP_KEYS) -> bool:
    """Check ``value`` as an observation dict holding ``keys``; returns its ``holding`` flag as a bool."""
    instance("observation", value, dict)
    missing = [k for k in keys if k not in value]
    if missing:
        raise ValueError(f"observation must hold the keys {list(keys)}; missing {missing}")
    h = value.get("holding", 0)
    if isinstance(h, np.ndarray) and h.ndim == 0:
        h = h[()]
    if isinstance(h, (bool, np.bool_)):
        return bool(h)
    return bool(integer("observation['holding']", h, 0, 1))
