"""PointNet building blocks, Chamfer distance and deterministic torch set-up (Gualtieri 2021, App. C.1).

BoNet's backbone and PCN's encoder are PointNet-style networks: the same
small MLP applied to every point (a 1x1 convolution), then a symmetric
max-pool over the points, so the result does not depend on the points'
order. The chapter-10 networks are built from

* :class:`SharedMLP` -- per-point layers on (B, N, C) tensors;
* :func:`max_pool` -- the order-free summary (B, C);
* :func:`chamfer` -- the symmetric Chamfer distance used to train and judge
  shape completion (mean nearest-neighbour distance both ways, m);
* :func:`deterministic` -- one thread, deterministic kernels, a seeded
  generator (every trainer calls it), and :func:`save_checkpoint` /
  :func:`load_checkpoint` for small float16 checkpoints with their settings.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from torch import nn

from pptutor.checks import boolean, function, instance, point_cloud, positive_int, seed as seed_arg, sequence
from pptutor.checks import mapping, path as path_arg, tensor

#: widest layer :class:`SharedMLP` builds
MAX_WIDTH = 65536
#: most torch threads :func:`deterministic` sets
MAX_THREADS = 1024


class SharedMLP(nn.Module):
    """Per-point MLP with ReLU between layers: (B, N, sizes[0]) -> (B, N, sizes[-1])."""

    def __init__(self, sizes, last_relu: bool = True) -> None:
        super().__init__()
        sizes = [positive_int(f"sizes[{i}]", s, MAX_WIDTH) for i, s in enumerate(sequence("sizes", sizes, 2))]
        last_relu = boolean("last_relu", last_relu)
        layers: list[nn.Module] = []
        for k, (a, b) in enumerate(zip(sizes[:-1], sizes[1:])):
            layers.append(nn.Linear(a, b))
            if last_relu or k < len(sizes) - 2:
                layers.append(nn.ReLU())
        self.net = nn.Sequential(*layers)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.net(x)


def max_pool(x: torch.Tensor) -> torch.Tensor:
    """Max over the point axis: (B, N, C) -> (B, C)."""
    tensor("x", x, (None, None, None), finite=False)
    return x.max(dim=1).values


def _squared_distances(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    return a.pow(2).sum(-1, keepdim=True) - 2 * a @ b.transpose(1, 2) + b.pow(2).sum(-1).unsqueeze(1)


def _norm(v: torch.Tensor) -> torch.Tensor:
    return (v.pow(2).sum(-1) + 1e-18).sqrt()


def _gather(points: torch.Tensor, index: torch.Tensor) -> torch.Tensor:
    return torch.gather(points, 1, index.unsqueeze(-1).expand(-1, -1, points.shape[-1]))


def nearest_distances(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """For each point of ``a`` (B, N, 3), the distance to the nearest point of ``b`` (B, M, 3): (B, N).

    The nearest point is found without gradient; the distance to it is then
    recomputed with gradient (the same value and subgradient as a min over
    all pairs, at O(N) memory in the backward pass)."""
    _pair("a", a, "b", b)
    with torch.no_grad():
        index = _squared_distances(a, b).argmin(2)
    return _norm(a - _gather(b, index))


def chamfer(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Symmetric Chamfer distance per cloud pair (B,): half the sum of both mean nearest distances."""
    _pair("a", a, "b", b)
    return _chamfer(a, b)


def _pair(na: str, a, nb: str, b) -> None:
    """Two batches of clouds (B, N, 3) and (B, M, 3) with N, M >= 1 and the same B."""
    tensor(na, a, (None, None, 3), finite=False)
    tensor(nb, b, (a.shape[0], None, 3), finite=False)
    if a.shape[1] == 0 or b.shape[1] == 0:
        raise ValueError(f"{na} and {nb} need at least one point per cloud, got shapes {tuple(a.shape)} "
                         f"and {tuple(b.shape)}")


def _chamfer(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    with torch.no_grad():
        d2 = _squared_distances(a, b)
        ia, ib = d2.argmin(2), d2.argmin(1)
    da = _norm(a - _gather(b, ia))
    db = _norm(b - _gather(a, ib))
    return 0.5 * (da.mean(1) + db.mean(1))


def chamfer_np(a, b) -> float:
    """:func:`chamfer` of two numpy clouds (N, 3) and (M, 3), in their units."""
    a = point_cloud("a", a, 1)
    b = point_cloud("b", b, 1)
    with torch.no_grad():
        return float(_chamfer(torch.as_tensor(a)[None], torch.as_tensor(b)[None])[0])


def deterministic(seed: int, n_threads: int = 1) -> torch.Generator:
    """Fix torch's threads and kernels (process-wide) and return a generator seeded with ``seed``
    (an int >= 0); ``n_threads`` at most :data:`MAX_THREADS`."""
    seed = seed_arg("seed", seed)
    torch.set_num_threads(positive_int("n_threads", n_threads, MAX_THREADS))
    torch.use_deterministic_algorithms(True)
    torch.manual_seed(seed)
    return torch.Generator().manual_seed(seed)


def save_checkpoint(model: nn.Module, path: Path, settings: dict, meta: dict | None = None) -> Path:
    """Write ``model``'s parameters as float16 with the ``settings`` that rebuild it and ``meta``."""
    instance("model", model, nn.Module, "torch.nn.Module")
    path = path_arg("path", path)
    settings = mapping("settings", settings)
    meta = None if meta is None else mapping("meta", meta)
    state = {k: v.detach().to(torch.float16) if v.is_floating_point() else v for k, v in model.state_dict().items()}
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    torch.save({"state_dict": state, "settings": dict(settings), "meta": dict(meta or {})}, path)
    return path


def load_checkpoint(path: Path, build) -> tuple[nn.Module, dict]:
    """``(model, meta)`` from :func:`save_checkpoint`'s file; ``build(**settings)`` makes the module."""
    path = path_arg("path", path)
    function("build", build)
    blob = torch.load(path, map_location="cpu", weights_only=True)
    model = build(**blob["settings"])
    model.load_state_dict({k: v.to(torch.float32) if v.is_floating_point() else v for k, v in blob["state_dict"].items()})
    model.eval()
    return model, {**blob["meta"], "settings": blob["settings"]}
