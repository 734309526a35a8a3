"""Shape completion with per-point uncertainty, a small PCN (Gualtieri 2021, Sec. 6.2.1, App. C.1.2).

A depth camera sees one side of an object; the planner wants the whole
surface. PCN maps the visible points of one segment to a fixed number of
points on the complete surface, seen and unseen. Its encoder is two PointNet
layers (a shared MLP, a max-pool, the pooled feature appended to every
point, a second shared MLP, a second max-pool); its decoder three fully
connected layers that output the coarse cloud. The dissertation adds a
second decoder of the same shape with one output per point, trained after
the rest of the network is frozen, to predict the probability that each
output point lies within beta of the true surface (binary cross-entropy on
that event). Those probabilities are U-bar of Def. 6.2.

Sizes here, for two CPU cores, beside the original's:

============================  ==========================  ==========================
                              this course                 dissertation's code
============================  ==========================  ==========================
input points                  :data:`N_IN` = 256          1024
output points                 :data:`N_OUT` = 512         1024
encoder widths                64-128 | 256-256            128-256 | 512-1024 (PCN)
decoder widths                256-256-1536                1024-1024-3072 (PCN)
beta                          :data:`BETA` = 6 mm         6 mm
============================  ==========================  ==========================

Frames: the network works in the world frame (z up, table at z = 0, so
gravity and the support plane are given), shifted so the input's centroid
is at x = y = 0 and scaled by 1 / :data:`SCALE`; :func:`complete` undoes that.
"""
from __future__ import annotations

import numpy as np
import torch
from torch import nn

from pptutor.checks import accepts, bool_array, finite_array, finite_float, instance, point_cloud, positive_int, sequence
from pptutor.geometry.pointcloud import estimate_normals, orient_toward
from pptutor.perception.pointnet import SharedMLP, max_pool, nearest_distances
from pptutor.perception.workspace import resample

N_IN = 256
N_OUT = 512
BETA = 0.006        #: m, the dissertation's within-distance threshold (App. C.1.2; 6 mm in its code)
SCALE = 0.1         #: m per network unit
MAX_NEIGHBOURS = 1024   #: most neighbours :func:`outward_normals` may use per point


class CompletionNet(nn.Module):
    """(B, N_IN, 3) normalised partial clouds -> (B, n_out, 3) completions and (B, n_out) U-bar."""

    def __init__(self, n_out: int = N_OUT, width: int = 64, feature: int = 256, hidden: int = 256) -> None:
        super().__init__()
        self.n_out = positive_int("n_out", n_out, 8192)
        w, f, h = (positive_int(n, v, 4096) for n, v in (("width", width), ("feature", feature), ("hidden", hidden)))
        self.enc1 = SharedMLP([3, w, 2 * w])
        self.enc2 = SharedMLP([4 * w, f, f], last_relu=False)
        self.points = nn.Sequential(nn.Linear(f, h), nn.ReLU(), nn.Linear(h, h), nn.ReLU(), nn.Linear(h, 3 * self.n_out))
        self.uncertainty = nn.Sequential(nn.Linear(f, h), nn.ReLU(), nn.Linear(h, h), nn.ReLU(), nn.Linear(h, self.n_out))

    def encode(self, x: torch.Tensor) -> torch.Tensor:
        f = self.enc1(x)
        g = max_pool(f)
        return max_pool(self.enc2(torch.cat([f, g.unsqueeze(1).expand(-1, x.shape[1], -1)], -1)))

    def forward(self, x: torch.Tensor):
        z = self.encode(x)
        return self.points(z).view(x.shape[0], self.n_out, 3), torch.sigmoid(self.uncertainty(z))


def frame_offset(partial) -> np.ndarray:
    """(3,) the shift of the network frame: the partial cloud's centroid in x and y, 0 in z (m)."""
    return _frame_offset(point_cloud("partial", partial, 1))


def _frame_offset(partial: np.ndarray) -> np.ndarray:
    c = partial.mean(0)
    return np.array([c[0], c[1], 0.0])


def to_network(points, offset) -> np.ndarray:
    """World points (..., 3) m -> network coordinates (float32): shifted by ``offset`` (3,), scaled by 1 / SCALE."""
    return _to_network(finite_array("points", points, (..., 3)), finite_array("offset", offset, (3,)))


def _to_network(points: np.ndarray, offset: np.ndarray) -> np.ndarray:
    return ((np.asarray(points, float) - offset) / SCALE).astype(np.float32)


def from_network(points, offset) -> np.ndarray:
    """Network coordinates (..., 3) -> world points (m): :func:`to_network` undone."""
    return _from_network(finite_array("points", points, (..., 3)), finite_array("offset", offset, (3,)))


def _from_network(points, offset) -> np.ndarray:
    return np.asarray(points, float) * SCALE + offset


def within_beta(points, surface, beta: float = BETA) -> np.ndarray:
    """Labels of the uncertainty decoder: is each point (N, 3) within ``beta`` m of the nearest
    of the ground-truth surface samples (M, 3)? (Sec. 6.2.1.)"""
    points = finite_array("points", points, (None, 3))
    surface = point_cloud("surface", surface, 1)
    beta = finite_float("beta", beta, 0.0, open_low=True)
    if len(points) == 0:
        return np.zeros(0, dtype=bool)
    with torch.no_grad():
        d = nearest_distances(torch.as_tensor(points)[None], torch.as_tensor(surface)[None])[0].numpy()
    return d <= beta


def outward_normals(points, k: int = 12) -> np.ndarray:
    """Unit normals (N, 3) of a completed cloud: PCA over ``k`` neighbours, turned away from the
    cloud's centroid (right for convex-ish shapes; a real completion has no inside to face).
    ``k`` is at most :data:`MAX_NEIGHBOURS`; a cloud with fewer points uses them all."""
    pts = point_cloud("points", points, 3)
    k = positive_int("k", k, MAX_NEIGHBOURS)
    n = estimate_normals(pts, k=min(k, len(pts)))
    return orient_toward(n, pts, 2 * pts - pts.mean(0))


def complete(model: CompletionNet, segments: list, rng) -> list[tuple[np.ndarray, np.ndarray]]:
    """Complete each partial cloud of ``segments`` ((n_i, 3) m, world frame): a list of
    (points (n_out, 3) m, U-bar (n_out,)). Inputs are resampled to the network's size with ``rng``."""
    instance("model", model, CompletionNet)
    segments = [point_cloud(f"segments[{i}]", seg, 1) for i, seg in enumerate(sequence("segments", segments))]
    if not segments:
        return []
    batch, offsets = [], []
    for seg in segments:
        off = _frame_offset(seg)
        batch.append(_to_network(seg[resample(len(seg), N_IN, rng)], off))
        offsets.append(off)
    with torch.no_grad():
        pts, u = model(torch.as_tensor(np.stack(batch)))
    pts, u = pts.double().numpy(), u.double().numpy()
    return [(_from_network(p, off), uu) for p, uu, off in zip(pts, u, offsets)]


@accepts("no predictions give an empty calibration table (n = 0), as an evaluation with no completions",
         predicted="empty")
def reliability(predicted, observed, n_bins: int = 10) -> dict:
    """Calibration of U-bar: per bin of predicted probability, the count, mean prediction and the
    observed within-beta rate; plus the expected calibration error (count-weighted |gap|).

    ``predicted`` (N,) probabilities in [0, 1]; ``observed`` (N,) 0/1 (or bool) outcomes."""
    p = finite_array("predicted", predicted, (None,))
    if p.size and (p.min() < 0.0 or p.max() > 1.0):
        raise ValueError(f"predicted must hold probabilities in [0, 1], got values from {p.min():g} to {p.max():g}")
    y = bool_array("observed", observed, (None,)).astype(float)
    if len(y) != len(p):
        raise ValueError(f"observed must have one outcome per entry of predicted ({len(p)}), got {len(y)}")
    n_bins = positive_int("n_bins", n_bins, 1000)
    edges = np.linspace(0.0, 1.0, n_bins + 1)
    which = np.clip(np.digitize(p, edges[1:-1]), 0, n_bins - 1)
    count = np.bincount(which, minlength=n_bins)
    mean_p = np.bincount(which, p, minlength=n_bins) / np.maximum(count, 1)
    rate = np.bincount(which, y, minlength=n_bins) / np.maximum(count, 1)
    ece = float(np.sum(count * np.abs(mean_p - rate)) / max(len(p), 1))
    return {"edges": edges.tolist(), "count": count.tolist(), "mean_predicted": mean_p.tolist(),
            "observed_rate": rate.tolist(), "ece": ece, "n": int(len(p))}
