"""Argument checks the perception modules need beyond :mod:`pptutor.checks` (torch tensors, paths, dicts).

Private to :mod:`pptutor.perception`; every check raises a ``TypeError`` or
``ValueError`` that names the argument, as the ones of :mod:`pptutor.checks` do.
"""
from __future__ import annotations

from os import PathLike
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import torch

from pptutor.checks import finite_array


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def tensor(name: str, value: Any, shape: Sequence[int | None], finite: bool = True) -> torch.Tensor:
    """``value`` when it is a floating-point torch tensor of ``len(shape)`` dimensions whose sizes match
    ``shape`` (``None`` matches any size); with ``finite``, no NaN or inf entries."""
    if not isinstance(value, torch.Tensor):
        raise TypeError(f"{name} must be a torch.Tensor, got {type(value).__name__} {_show(value)}")
    if not value.is_floating_point():
        raise TypeError(f"{name} must be a floating-point tensor, got dtype {value.dtype}")
    if value.dim() != len(shape) or any(p is not None and p != s for p, s in zip(shape, value.shape)):
        want = "(" + ", ".join("N" if p is None else str(p) for p in shape) + ")"
        raise ValueError(f"{name} must have shape {want}, got {tuple(value.shape)}")
    if finite and value.numel() and not bool(torch.isfinite(value).all()):
        raise ValueError(f"{name} must be finite (no NaN or inf)")
    return value


def path(name: str, value: Any) -> Path:
    """``value`` (a str or an os.PathLike) as a Path."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (str, PathLike)):
        raise TypeError(f"{name} must be a path (str or os.PathLike), got {type(value).__name__} {_show(value)}")
    return Path(value)


def mapping(name: str, value: Any) -> dict:
    """``value`` when it is a dict with str keys."""
    if not isinstance(value, dict):
        raise TypeError(f"{name} must be a dict, got {type(value).__name__} {_show(value)}")
    for k in value:
        if not isinstance(k, str):
            raise TypeError(f"{name} keys must be str, got {type(k).__name__} {_show(k)}")
    return value


def same_rows(name: str, value: np.ndarray, n: int, of: str) -> np.ndarray:
    """``value`` when its first dimension is ``n`` (one row per row of ``of``)."""
    if value.ndim == 0 or value.shape[0] != n:
        raise ValueError(f"{name} must have one row per row of {of} ({n}), got shape {value.shape}")
    return value


def rigid_poses(name: str, value: Any, shape: Sequence[Any] = (None, 4, 4), atol: float = 1e-4) -> np.ndarray:
    """``value`` as finite poses of ``shape`` whose rotation blocks are orthonormal with det +1 and whose
    last rows are [0, 0, 0, 1] (within ``atol``)."""
    T = finite_array(name, value, shape)
    if T.size == 0:
        return T
    R = T[..., :3, :3]
    last = np.abs(T[..., 3, :] - [0.0, 0.0, 0.0, 1.0]).max(axis=-1)
    ortho = np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max(axis=(-2, -1))
    bad = (last > atol) | (ortho > atol) | (np.linalg.det(R) < 0)
    if np.any(bad):
        raise ValueError(f"{name} must hold rigid poses (rotation block orthonormal with det +1, last row "
                         f"[0, 0, 0, 1]); {int(np.sum(bad))} of {bad.size} are not")
    return T
