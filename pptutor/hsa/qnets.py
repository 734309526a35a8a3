"""Q-networks of deep HSA, one per level and effector status (Gualtieri 2021, Tables 5.2 and 5.4, Sec. 5.2.3).

**Standard HSA** (Table 5.2's idea). A level's network is fully
convolutional: the image (1 channel for grasp networks; 2 for place
networks, the current image and the image seen just before the grasp; an
extra constant channel for the overt step where a domain asks for it, Sec.
5.3.3) goes through stride-2 convolutions until the feature map has the
level's ``nx x ny`` grid, and a last stride-1 convolution gives ``nz``
channels: one output per position sample, ``nz * nx * ny`` values in one
forward pass, ordered as :func:`pptutor.hsa.levels.position_level` orders
its offsets. An orientation level ends in a linear layer with one output per
rotation (Table 5.4's IP-1).

**Lookahead HSA** (Sec. 5.2.3). The state is only the effector status and
the hand image; each *action* is the image its sense would return. The
network maps one candidate image (plus the hand image) to one value and is
run on every candidate as a batch.

Sizes for two CPU cores (the dissertation's in brackets): 32 x 32 images
[64 x 64], convolutions 5x5/16, 3x3/32, 3x3/32 [7x7/32, 7x7/64, 7x7/32,
7x7/32], ReLU after every layer but the last (Table 5.2 leaves the last two
without). Weights are initialised from ``seed``.
"""
from __future__ import annotations

import math

import torch
from torch import nn

from pptutor.checks import instance, nonneg_int, one_of, positive_int, sequence

#: channel widths of the stride-2 convolutions (CPU sizes; Table 5.2 uses 32, 64, 32)
WIDTHS = (16, 32, 32)
#: bounds on a network's size: input channels, image side, channels per layer, layers, outputs
MAX_IN_CHANNELS = 64
MAX_PX = 1024
MAX_WIDTH = 1024
MAX_LAYERS = 16
MAX_OUTPUTS = 1 << 16


def _check_widths(widths) -> tuple[int, ...]:
    """``widths`` as a tuple of 1 .. :data:`MAX_LAYERS` channel counts, each 1 .. :data:`MAX_WIDTH`."""
    items = sequence("widths", widths, 1)
    if len(items) > MAX_LAYERS:
        raise ValueError(f"widths must hold at most {MAX_LAYERS} layers, got {len(items)}")
    return tuple(positive_int(f"widths[{i}]", w, MAX_WIDTH) for i, w in enumerate(items))


def _sizes(in_channels, n_px) -> tuple[int, int]:
    return positive_int("in_channels", in_channels, MAX_IN_CHANNELS), positive_int("n_px", n_px, MAX_PX)


def _trunk(in_channels: int, n_px: int, grid: int, widths=WIDTHS) -> tuple[nn.Sequential, int]:
    """Convolutions from an ``n_px`` image to a ``grid x grid`` map: stride 2 until the size fits, then stride 1."""
    if n_px % grid:
        raise ValueError(f"image size {n_px} must be a multiple of the output grid {grid}")
    halvings = int(round(math.log2(n_px // grid)))
    if 2 ** halvings != n_px // grid:
        raise ValueError(f"image size / output grid must be a power of two, got {n_px}/{grid}")
    layers: list[nn.Module] = []
    c, size = in_channels, n_px
    n_layers = max(len(widths), halvings)
    for k in range(n_layers):
        width = widths[min(k, len(widths) - 1)]
        stride = 2 if k < halvings else 1
        kernel = 5 if k == 0 else 3
        layers += [nn.Conv2d(c, width, kernel, stride=stride, padding=kernel // 2), nn.ReLU()]
        c, size = width, size // stride
    return nn.Sequential(*layers), c


class PositionQNetwork(nn.Module):
    """Standard HSA, position level: images (B, C, n, n) -> Q-values (B, nz * nx * ny), (z, x, y) order."""

    def __init__(self, in_channels: int, n_px: int, output_shape, seed: int = 0, widths=WIDTHS) -> None:
        super().__init__()
        in_channels, n_px = _sizes(in_channels, n_px)
        widths = _check_widths(widths)
        shape = sequence("output_shape", output_shape)
        if len(shape) != 3:
            raise ValueError(f"output_shape must be (nz, nx, ny), got {len(shape)} entries")
        nz, nx, ny = (positive_int(f"output_shape[{i}]", s, MAX_OUTPUTS) for i, s in enumerate(shape))
        if nx != ny:
            raise ValueError(f"the output grid must be square, got {nx} x {ny}")
        if n_px % nx or (n_px // nx) & (n_px // nx - 1):
            raise ValueError(f"n_px / output grid must be a power of two, got {n_px}/{nx} (output_shape {shape})")
        torch.manual_seed(nonneg_int("seed", seed))
        self.output_shape = (nz, nx, ny)
        self.trunk, c = _trunk(in_channels, n_px, nx, widths)
        self.head = nn.Conv2d(c, nz, 3, padding=1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.head(self.trunk(x)).flatten(1)


class OrientationQNetwork(nn.Module):
    """Standard HSA, orientation level: images (B, C, n, n) -> Q-values (B, n_rotations) through a linear layer."""

    def __init__(self, in_channels: int, n_px: int, n_outputs: int, seed: int = 0, widths=WIDTHS) -> None:
        super().__init__()
        in_channels, n_px = _sizes(in_channels, n_px)
        widths = _check_widths(widths)
        n_outputs = positive_int("n_outputs", n_outputs, MAX_OUTPUTS)
        grid = max(1, n_px // 8)
        if n_px % grid or (n_px // grid) & (n_px // grid - 1):
            raise ValueError(f"n_px must be a power of two times {grid}, got {n_px}")
        torch.manual_seed(nonneg_int("seed", seed))
        self.trunk, c = _trunk(in_channels, n_px, grid, widths)
        self.head = nn.Linear(c * grid * grid, n_outputs)
        self.output_shape = (int(n_outputs),)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.head(self.trunk(x).flatten(1))


class LookaheadQNetwork(nn.Module):
    """Lookahead HSA: candidate image (plus hand image) (B, C, n, n) -> one value per candidate (B,)."""

    def __init__(self, in_channels: int, n_px: int, seed: int = 0, widths=WIDTHS) -> None:
        super().__init__()
        in_channels, n_px = _sizes(in_channels, n_px)
        widths = _check_widths(widths)
        grid = max(1, n_px // 8)
        if n_px % grid or (n_px // grid) & (n_px // grid - 1):
            raise ValueError(f"n_px must be a power of two times {grid}, got {n_px}")
        torch.manual_seed(nonneg_int("seed", seed))
        self.trunk, c = _trunk(in_channels, n_px, grid, widths)
        self.head = nn.Linear(c * grid * grid, 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.head(self.trunk(x).flatten(1))[:, 0]


def level_network(level, in_channels: int, n_px: int, variant: str = "standard", seed: int = 0,
                  widths=WIDTHS) -> nn.Module:
    """The network for one :class:`~pptutor.hsa.levels.Level` (``variant`` "standard" or "lookahead")."""
    from pptutor.hsa.levels import Level
    instance("level", level, Level)
    one_of("variant", variant, ("standard", "lookahead"))
    if variant == "lookahead":
        return LookaheadQNetwork(in_channels, n_px, seed, widths)
    if level.kind == "position":
        return PositionQNetwork(in_channels, n_px, level.output_shape, seed, widths)
    return OrientationQNetwork(in_channels, n_px, level.n_actions, seed, widths)


def n_parameters(net: nn.Module) -> int:
    """Number of trainable weights of ``net``."""
    instance("net", net, nn.Module, "torch.nn.Module")
    return sum(p.numel() for p in net.parameters() if p.requires_grad)
