"""Success prediction (SP): networks that read a grasp or a place off the completed cloud (Gualtieri 2021, Sec. 6.3.2).

The SP cost asks a network for g_i and p_i directly. Its inputs are the
completed cloud seen from the action:

* **grasp descriptor** (Fig. 6.7): the completed points inside the hand's
  closing region, in the hand frame (x across the pads, y closing, z
  approach), divided by the region's half extents so they lie in [-1, 1];
  :data:`GRASP_POINTS` of them (resampled; none -> probability 0);
* **place descriptor** (Fig. 6.8): the whole completed cloud turned to the
  place orientation and shifted so that the centre of its bounding box's
  bottom is at the origin, in units of :data:`PLACE_SCALE`;
  :data:`PLACE_POINTS` of them.

:class:`SuccessNet` is a small PointNet classifier (shared 3-64-128 layers,
max-pool, 128-64-1, sigmoid; 16,897 parameters); the dissertation used
PCN's encoder with one sigmoid output, 1 M examples, batches of 32, Adam at
5e-4. Labels come from the true shape (:mod:`pptutor.planning.shape_checks`
is the geometry): grasps sampled on a completion, labelled antipodal or not
on the object's true surface; places sampled on a completion, labelled
stable or not for the true object.

Resampling inside the descriptors uses a fixed generator, so a descriptor
(and its prediction) is a function of the cloud and the action alone.
"""
from __future__ import annotations

import numpy as np
import torch
from torch import nn

from pptutor.checks import finite_array, instance, point_cloud, positive_int
from pptutor.grasping.hand import HandGeometry, in_box
from pptutor.geometry.transforms import check_poses
from pptutor.perception.pointnet import SharedMLP, max_pool
from pptutor.perception.workspace import resample

GRASP_POINTS = 64
PLACE_POINTS = 128
PLACE_SCALE = 0.1       #: m per unit of the place descriptor
MAX_DESCRIPTOR_POINTS = 65536   #: most points one descriptor may hold
MAX_BATCH = 1_000_000           #: the largest ``batch`` of :func:`predict`


class SuccessNet(nn.Module):
    """(B, P, 3) descriptor -> (B,) success probability."""

    def __init__(self, width: int = 64) -> None:
        super().__init__()
        w = positive_int("width", width, 1024)
        self.point = SharedMLP([3, w, 2 * w])
        self.head = nn.Sequential(nn.Linear(2 * w, w), nn.ReLU(), nn.Linear(w, 1))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.sigmoid(self.logit(x))

    def logit(self, x: torch.Tensor) -> torch.Tensor:
        return self.head(max_pool(self.point(x))).squeeze(-1)


def grasp_descriptors(poses, points, hand: HandGeometry | None = None,
                      n_points: int = GRASP_POINTS) -> tuple[np.ndarray, np.ndarray]:
    """(descriptors (G, n_points, 3) float32, has_points (G,)) for hand poses (G, 4, 4) on the cloud."""
    T = check_poses(finite_array("poses", poses, (None, 4, 4)), "poses", 1e-4)
    pts = point_cloud("points", points, 1)
    hand = HandGeometry() if hand is None else instance("hand", hand, HandGeometry)
    n_points = positive_int("n_points", n_points, MAX_DESCRIPTOR_POINTS)
    lo, hi = hand.boxes()["closing"]
    half = 0.5 * (hi - lo)
    rng = np.random.default_rng(0)
    local = np.einsum("gij,gni->gnj", T[:, :3, :3], pts[None] - T[:, None, :3, 3])
    inside = in_box(local, lo, hi)
    out = np.zeros((len(T), n_points, 3), np.float32)
    has = inside.sum(1) > 0
    for g in np.flatnonzero(has):
        q = local[g, inside[g]] / half
        out[g] = q[resample(len(q), n_points, rng)]
    return out, has


def place_descriptors(transforms, points, n_points: int = PLACE_POINTS) -> np.ndarray:
    """Descriptors (K, n_points, 3) float32 for place transforms (K, 4, 4) of the cloud (N, 3)."""
    X = check_poses(finite_array("transforms", transforms, (None, 4, 4)), "transforms", 1e-4)
    pts = point_cloud("points", points, 1)
    rng = np.random.default_rng(0)
    idx = resample(len(pts), positive_int("n_points", n_points, MAX_DESCRIPTOR_POINTS), rng)
    q = np.einsum("kij,nj->kni", X[:, :3, :3], pts[idx])
    lo, hi = q.min(1), q.max(1)
    origin = np.stack([0.5 * (lo[:, 0] + hi[:, 0]), 0.5 * (lo[:, 1] + hi[:, 1]), lo[:, 2]], 1)
    return ((q - origin[:, None]) / PLACE_SCALE).astype(np.float32)


def predict(model: SuccessNet, descriptors, batch: int = 256) -> np.ndarray:
    """Probabilities (B,) for descriptors (B, P, 3), evaluated in batches of ``batch`` (at most
    :data:`MAX_BATCH`) without gradients."""
    return _predict(instance("model", model, SuccessNet), finite_array("descriptors", descriptors, (None, None, 3)),
                    positive_int("batch", batch, MAX_BATCH))


def _predict(model: SuccessNet, descriptors, batch: int = 256) -> np.ndarray:
    d = np.asarray(descriptors, np.float32)
    out = []
    with torch.no_grad():
        for s in range(0, len(d), batch):
            out.append(model(torch.as_tensor(d[s:s + batch])).double().numpy())
    return np.concatenate(out) if out else np.zeros(0)


def predict_grasps(model: SuccessNet, poses, points, hand: HandGeometry | None = None) -> np.ndarray:
    """g_i for hand poses on the completed cloud (0 where the closing region is empty)."""
    instance("model", model, SuccessNet)
    d, has = grasp_descriptors(poses, points, hand)
    p = np.zeros(len(d))
    if has.any():
        p[has] = _predict(model, d[has])
    return p


def predict_places(model: SuccessNet, transforms, points) -> np.ndarray:
    """p_i for place transforms of the completed cloud."""
    instance("model", model, SuccessNet)
    return _predict(model, place_descriptors(transforms, points))
