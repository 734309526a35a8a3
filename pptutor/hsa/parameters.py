"""Choosing HSA's parameters, and why it needs so few samples (Gualtieri 2021, Sec. 5.2.2, 5.2.4, 5.2.5).

**The rule of Sec. 5.2.5** for the position levels, given the workspace
size ``w`` (m, per axis), the target precision ``p`` (m, per axis) and ``n``
samples per axis per level (``n**3`` outputs a level can afford to
evaluate at once):

* the first sensor pose sits at the centre of the workspace;
* ``L = max_i ceil(log_n(w_i / p_i))`` levels: the fewest divisions by ``n``
  that bring every axis down to its precision;
* ``d_i = w / n**(i-1)``: level ``i`` may move anywhere in the cell chosen at
  level ``i-1``, so together the levels reach every point of the workspace;
* ``z_i = max(d_i, s)``: each sensor box is as large as its offset range or
  as large as the thing that must be seen whole, ``s`` (per axis), whichever
  is larger.

Orientation levels are simpler: one per Euler angle, each at the angular
precision wanted.

**Sample counts (Sec. 5.2.2).** Picking a position to within a cell of
volume ``alpha`` in a workspace of volume ``v0`` needs ``ceil(v0 / alpha)``
samples at once; halving each axis per level needs ``8`` per level and
``L = ceil(log_8(v0 / alpha))`` levels, ``8 L`` in all: logarithmic instead of
linear in ``v0``. :func:`flat_samples` and :func:`hierarchical_samples`
give the two counts for any grid.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pptutor.checks import finite_array, positive_float, positive_int

#: most samples per axis per level
MAX_N = 1024


def _positive3(name: str, value) -> np.ndarray:
    arr = finite_array(name, value)
    if arr.shape not in ((), (1,), (3,)):
        raise ValueError(f"{name} must be one length or three (m), got shape {arr.shape}")
    arr = np.broadcast_to(arr, (3,)).astype(float)
    if np.any(arr <= 0):
        raise ValueError(f"{name} must be positive (m), got {arr}")
    return arr


def _ceil_log(x: float, base: int) -> int:
    """``ceil(log_base(x))`` for x >= 1, exact at powers of ``base`` (no float round-up)."""
    k, reach = 0, 1
    while reach * (1 + 1e-12) < x:
        reach *= base
        k += 1
    return k


@dataclass(frozen=True)
class HSAParameters:
    """Output of :func:`hsa_parameters`: ``L`` levels, sensor boxes ``z`` (L, 3) and offset ranges ``d`` (L, 3), m."""

    L: int
    z: np.ndarray
    d: np.ndarray
    n: int

    def __post_init__(self) -> None:
        n = positive_int("n", self.n, MAX_N)
        if n < 2:
            raise ValueError(f"n must be at least 2 samples per axis, got {n}")
        L = positive_int("L", self.L, 10_000)
        for name in ("z", "d"):
            arr = finite_array(name, getattr(self, name), (None, 3))
            if len(arr) != L:
                raise ValueError(f"{name} must hold L={L} rows (one per level), got {len(arr)}")
            if np.any(arr <= 0):
                raise ValueError(f"{name} must hold positive lengths (m)")

    @property
    def precision(self) -> np.ndarray:
        """The spacing of the last level's samples (m, per axis): ``d_L / n``."""
        return self.d[-1] / self.n

    @property
    def outputs_per_stage(self) -> int:
        """Network outputs evaluated per overt stage: ``L n**3``."""
        return self.L * self.n ** 3


def hsa_parameters(workspace, precision, n: int, min_view=0.0) -> HSAParameters:
    """Sec. 5.2.5's position levels for a workspace ``w`` (m, (3,) or one number), target ``precision`` (m)
    and ``n`` samples per axis per level; ``min_view`` (m) is the size of what must stay visible whole.

    At least one level is returned (a workspace already finer than the
    precision still needs one decision).
    """
    w, p = _positive3("workspace", workspace), _positive3("precision", precision)
    n = positive_int("n", n, MAX_N)
    if n < 2:
        raise ValueError(f"n must be at least 2 samples per axis to divide the workspace, got {n}")
    s = finite_array("min_view", min_view)
    if s.shape not in ((), (1,), (3,)):
        raise ValueError(f"min_view must be one length or three (m), got shape {s.shape}")
    s = np.broadcast_to(s, (3,)).astype(float)
    if np.any(s < 0):
        raise ValueError(f"min_view must be non-negative (m), got {s}")
    L = max(1, max(_ceil_log(w[i] / p[i], n) for i in range(3)))
    d = np.stack([w / n ** i for i in range(L)])
    z = np.maximum(d, s)
    return HSAParameters(L, z, d, n)


def flat_samples(workspace, precision) -> int:
    """Samples a one-level (flat, DQN-like) policy evaluates to reach ``precision`` everywhere: ``prod ceil(w/p)``."""
    w, p = _positive3("workspace", workspace), _positive3("precision", precision)
    return int(np.prod([math.ceil(w[i] / p[i] - 1e-9) for i in range(3)]))


def hierarchical_samples(workspace, precision, n: int = 2) -> tuple[int, int]:
    """(levels L, samples ``L n**3``) of HSA dividing each axis by ``n`` per level (Sec. 5.2.2: n = 2, 8 per level)."""
    params = hsa_parameters(workspace, precision, n)
    return params.L, params.outputs_per_stage


def volume_samples(v0: float, alpha: float) -> tuple[int, int, int]:
    """Sec. 5.2.2 in volumes: (naive ``ceil(v0/alpha)``, levels ``ceil(log_8(v0/alpha))``, HSA samples ``8 L``)."""
    v0 = positive_float("v0", v0)
    alpha = positive_float("alpha", alpha, v0)  # a cell larger than the workspace is a unit slip
    naive = math.ceil(v0 / alpha - 1e-9)
    L = max(1, _ceil_log(v0 / alpha, 8))
    return naive, L, 8 * L


def rotation_samples(precision_deg: float, n_angles: int = 3, full_range_deg: float = 360.0) -> int:
    """Orientations a flat policy must evaluate: ``ceil(range / precision) ** n_angles`` (Sec. 5.2.4's example)."""
    p = positive_float("precision_deg", precision_deg)
    k = positive_int("n_angles", n_angles, 3)
    return math.ceil(positive_float("full_range_deg", full_range_deg) / p - 1e-9) ** k
