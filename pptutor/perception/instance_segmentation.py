"""Learned instance segmentation with per-point uncertainty, BoNet's interface (Gualtieri 2021, Sec. 6.2.1, App. C.1.1).

BoNet reads a scene cloud and returns three things: ``pmask``, an n x K
matrix whose row i is point i's distribution over K object slots; ``bbvert``,
two corners of an axis-aligned box per slot; and ``bbscores``, the
probability that slot k holds an object at all. Multiplying each row of
pmask by the scores gives ``mask``; a point's segment is its row's argmax and
its uncertainty U_i the row's maximum (App. C.1.1).

:class:`SegmentationNet` keeps that interface with a network small enough to
train on two CPU cores (46,473 parameters; BoNet has a PointNet++ backbone
and three heads): an EdgeConv layer over each point's :data:`N_NEIGHBOURS` = 8
nearest neighbours for local shape, two shared layers, a max-pooled scene
feature, a box head (K boxes and K scores from the scene feature) and a mask
head (per point and slot, from the point's feature and the slot's box; a
softmax over slots). It reads :data:`N_POINTS` = 512 points (the original 2048) and has
:data:`K_SLOTS` = 8 slots (the scenes hold at most 6 objects).

Training (:func:`segmentation_loss`) follows BoNet's idea of matching slots
to objects first: per scene, the Hungarian algorithm pairs ground-truth
objects with slots at the least cost (box L1 distance plus one minus the
soft Dice overlap of masks); then the matched slots learn their objects'
points (cross-entropy over slots), their boxes (L1) and a score of 1, the
others a score of 0. The slot numbering is arbitrary; only the grouping counts.

Coordinates are metres in the world frame; the network sees them shifted by
:data:`WORKSPACE_CENTRE` and scaled by 1 / :data:`WORKSPACE_SCALE`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from scipy.optimize import linear_sum_assignment
from scipy.spatial import cKDTree
from torch import nn

from pptutor.checks import (accepts, finite_array, instance, int_array, integer, nonneg_int, point_cloud, positive_int,
                            probability, sequence)
from pptutor.checks import same_rows, tensor
from pptutor.perception.pointnet import SharedMLP, max_pool
from pptutor.perception.workspace import resample

N_POINTS = 512
K_SLOTS = 8
N_NEIGHBOURS = 8
WORKSPACE_CENTRE = np.array([0.05, 0.0, 0.04])   #: m, middle of the arc where objects rest
WORKSPACE_SCALE = 0.3                              #: m
SCORE_THRESHOLD = 0.6      #: a slot with a lower score is not an object (the original's threshold)
MIN_SEGMENT_POINTS = 20    #: fewer points than this (of the full cloud) is not an object
MAX_NEIGHBOURS = 1024      #: most neighbours :func:`knn` returns per point
MAX_OBJECTS = 4096         #: most objects :func:`instance_boxes` makes boxes for
MAX_NETWORK_POINTS = 65536  #: most points :func:`segment_cloud` feeds the network
MAX_MIN_POINTS = 10_000_000  #: the largest ``min_points`` :func:`segment_cloud` takes


class SegmentationNet(nn.Module):
    """(B, N, 3) normalised points -> pmask (B, N, K) rows summing to 1, boxes (B, K, 6), scores (B, K).

    Layers: a shared MLP per point (3 -> w -> 2w); each point's feature max-pooled over its
    ``k_neighbours`` nearest points (local context); a second shared layer (4w) and a max-pooled
    scene feature; from the scene feature K boxes (centre, half size) and scores; per point and slot
    a small MLP on the point's offset from the slot's box centre (raw and in box units) and its
    feature gives the slot logit.
    """

    def __init__(self, k_slots: int = K_SLOTS, width: int = 32, k_neighbours: int = N_NEIGHBOURS) -> None:
        super().__init__()
        self.k_slots = positive_int("k_slots", k_slots, 64)
        self.k_neighbours = positive_int("k_neighbours", k_neighbours, 64)
        w = positive_int("width", width, 1024)
        self.point = SharedMLP([3, w, 2 * w])
        self.context = SharedMLP([4 * w, 4 * w])
        self.box = nn.Sequential(nn.Linear(4 * w, 4 * w), nn.ReLU(), nn.Linear(4 * w, self.k_slots * 7))
        self.feat = nn.Linear(4 * w, w // 2)
        self.mask = SharedMLP([9 + w // 2, w, w])
        self.mask_out = nn.Linear(w, 1)

    def forward(self, x: torch.Tensor, neighbours: torch.Tensor | None = None):
        B, N, _ = x.shape
        f = self.point(x)                                                          # (B, N, 2w)
        idx = neighbours if neighbours is not None else torch.as_tensor(_knn(x.detach().numpy(), self.k_neighbours))
        nb = f[torch.arange(B)[:, None, None], idx].max(2).values                  # (B, N, 2w)
        feat = self.context(torch.cat([f, nb], -1))                                # (B, N, 4w)
        g = max_pool(feat)
        box = self.box(g).view(B, self.k_slots, 7)
        centre, half = box[..., :3], nn.functional.softplus(box[..., 3:6]) + 1e-3
        boxes = torch.cat([centre - half, centre + half], -1)
        scores = torch.sigmoid(box[..., 6])
        off = x.unsqueeze(2) - centre.unsqueeze(1)                                 # (B, N, K, 3)
        pf = self.feat(feat).unsqueeze(2).expand(B, N, self.k_slots, -1)
        hb = half.unsqueeze(1).expand(B, N, self.k_slots, 3)
        logits = self.mask_out(self.mask(torch.cat([off, off / hb, pf, hb], -1))).squeeze(-1)   # (B, N, K)
        return torch.softmax(logits, -1), boxes, scores, logits


def knn(x: np.ndarray, k: int) -> np.ndarray:
    """Indices (B, N, k) of each point's k nearest points (itself first) in clouds (B, N, 3), B, N >= 1.

    ``k`` is at most :data:`MAX_NEIGHBOURS`; clouds of fewer points give all N of them."""
    finite_array("x", x, (None, None, 3), min_rows=1)
    if np.shape(x)[1] == 0:
        raise ValueError(f"x needs at least one point per cloud, got shape {np.shape(x)}")
    return _knn(x, positive_int("k", k, MAX_NEIGHBOURS))


def _knn(x, k: int) -> np.ndarray:
    x = np.asarray(x)
    k = min(int(k), x.shape[1])
    return np.stack([cKDTree(c).query(c, k)[1].reshape(len(c), k) for c in x]).astype(np.int64)


def normalise(points) -> np.ndarray:
    """World points (..., 3) m -> the network's coordinates."""
    return _normalise(finite_array("points", points, (..., 3)))


def _normalise(points) -> np.ndarray:
    return ((np.asarray(points, float) - WORKSPACE_CENTRE) / WORKSPACE_SCALE).astype(np.float32)


@accepts("-1 marks a point of no object (in no box)", labels="negative")
@accepts("no objects: an empty (0, 6) array of boxes (a scene without objects)", n_objects="zero")
def instance_boxes(points_n: np.ndarray, labels: np.ndarray, n_objects: int) -> np.ndarray:
    """(n_objects, 6) axis-aligned (min, max) corners of each label's normalised points (zeros if none).

    ``points_n`` (N, 3), ``labels`` (N,) ints in [-1, n_objects - 1] (-1: no object),
    ``n_objects`` at most :data:`MAX_OBJECTS`."""
    points_n = finite_array("points_n", points_n, (None, 3))
    n_objects = nonneg_int("n_objects", n_objects, MAX_OBJECTS)
    labels = same_rows("labels", int_array("labels", labels, (None,), -1, n_objects - 1), len(points_n), "points_n")
    return _instance_boxes(points_n, labels, n_objects)


def _instance_boxes(points_n: np.ndarray, labels: np.ndarray, n_objects: int) -> np.ndarray:
    out = np.zeros((n_objects, 6), np.float32)
    for j in range(n_objects):
        p = points_n[labels == j]
        if len(p):
            out[j] = np.concatenate([p.min(0), p.max(0)])
    return out


@accepts("-1 marks a point of no object (in no object's mask)", labels="negative")
def match_slots(pmask: torch.Tensor, boxes: torch.Tensor, labels: np.ndarray, gt_boxes: np.ndarray) -> np.ndarray:
    """Hungarian matching for one scene: slot index (J,) for each ground-truth object 0..J-1.

    ``pmask`` (N, K) and ``boxes`` (K, 6) tensors of the network's output for the scene, ``labels`` (N,)
    ints in [-1, J - 1] (-1: no object), ``gt_boxes`` (J, 6) with J <= K."""
    tensor("pmask", pmask, (None, None))
    tensor("boxes", boxes, (pmask.shape[1], 6))
    gt_boxes = finite_array("gt_boxes", gt_boxes, (None, 6))
    if len(gt_boxes) > pmask.shape[1]:
        raise ValueError(f"gt_boxes may hold at most one box per slot ({pmask.shape[1]}), got {len(gt_boxes)}")
    labels = same_rows("labels", int_array("labels", labels, (None,), -1), pmask.shape[0], "pmask")
    if labels.size and labels.max() >= len(gt_boxes):
        raise ValueError(f"labels must hold -1 or an object index < {len(gt_boxes)} (one box of gt_boxes per "
                         f"object), got {labels.max()}")
    return _match_slots(pmask, boxes, labels, gt_boxes)


def _match_slots(pmask: torch.Tensor, boxes: torch.Tensor, labels: np.ndarray, gt_boxes: np.ndarray) -> np.ndarray:
    J = gt_boxes.shape[0]
    if J == 0:
        return np.zeros(0, dtype=np.int64)
    with torch.no_grad():
        onehot = torch.as_tensor(np.stack([labels == j for j in range(J)], 1).astype(np.float32))   # (N, J)
        inter = pmask.T @ onehot                                                                 # (K, J)
        dice = 2 * inter / (pmask.sum(0)[:, None] + onehot.sum(0)[None] + 1e-6)
        l1 = (boxes[:, None, :] - torch.as_tensor(gt_boxes)[None]).abs().mean(-1)
        cost = (1 - dice + l1).numpy()
    rows, cols = linear_sum_assignment(cost)
    slots = np.empty(J, dtype=np.int64)
    slots[cols] = rows
    return slots


@accepts("-1 marks a point of no object (ignored by the mask loss)", labels_batch="negative")
def segmentation_loss(out, labels_batch: list[np.ndarray], points_batch: np.ndarray) -> tuple[torch.Tensor, dict]:
    """Loss of one batch: mask cross-entropy + box L1 + score BCE after per-scene matching.

    ``out`` the network's output (pmask, boxes, scores, logits) for ``points_batch`` (B, N, 3),
    ``labels_batch`` B label arrays (N,) (ints >= -1, -1: no object; at most K objects a scene)."""
    pmask, boxes, scores, logits = _check_out(out)
    B, N, K = pmask.shape
    points_batch = finite_array("points_batch", points_batch, (B, N, 3))
    labels_batch = sequence("labels_batch", labels_batch, 1)
    if len(labels_batch) != B:
        raise ValueError(f"labels_batch must hold one label array per scene ({B}), got {len(labels_batch)}")
    labels_batch = [int_array(f"labels_batch[{b}]", lab, (N,), -1, K - 1) for b, lab in enumerate(labels_batch)]
    ce, l1, bce = [], [], []
    for b, labels in enumerate(labels_batch):
        J = int(labels.max()) + 1 if (labels >= 0).any() else 0
        gt_boxes = _instance_boxes(points_batch[b], labels, J)
        slots = _match_slots(pmask[b], boxes[b], labels, gt_boxes)
        target = torch.full((len(labels),), -100, dtype=torch.long)
        ok = labels >= 0
        target[torch.as_tensor(ok)] = torch.as_tensor(slots[labels[ok]])
        ce.append(nn.functional.cross_entropy(logits[b], target, ignore_index=-100))
        l1.append((boxes[b, torch.as_tensor(slots)] - torch.as_tensor(gt_boxes)).abs().mean())
        s_target = torch.zeros(boxes.shape[1])
        s_target[torch.as_tensor(slots)] = 1.0
        bce.append(nn.functional.binary_cross_entropy(scores[b].clamp(1e-6, 1 - 1e-6), s_target))
    ce, l1, bce = torch.stack(ce).mean(), torch.stack(l1).mean(), torch.stack(bce).mean()
    return ce + l1 + bce, {"mask_ce": float(ce.detach()), "box_l1": float(l1.detach()), "score_bce": float(bce.detach())}


def _check_out(out):
    """The network's output tuple (pmask (B, N, K), boxes (B, K, 6), scores (B, K), logits (B, N, K))."""
    items = sequence("out", out)
    if len(items) != 4:
        raise ValueError(f"out must be the network's (pmask, boxes, scores, logits), got {len(items)} items")
    pmask = tensor("out[0]", items[0], (None, None, None))
    B, N, K = pmask.shape
    return (pmask, tensor("out[1]", items[1], (B, K, 6)), tensor("out[2]", items[2], (B, K)),
            tensor("out[3]", items[3], (B, N, K)))


@accepts("-1 marks a point with no segment", labels="negative")
@accepts("no slot kept: a scene in which no object was found", slots="empty")
@dataclass(frozen=True, eq=False)
class SegmentationResult:
    """BoNet's outputs for every point of the cloud (propagated from the network's subset):
    ``pmask`` (n, K), ``scores`` (K,), ``mask`` = pmask * scores, ``labels`` (n,) object index
    (-1: no segment), ``uncertainty`` U (n,) the row max of mask, ``slots`` the slot of each object."""

    points: np.ndarray
    pmask: np.ndarray
    scores: np.ndarray
    mask: np.ndarray
    labels: np.ndarray
    uncertainty: np.ndarray
    slots: np.ndarray

    def __post_init__(self) -> None:
        n = len(point_cloud("points", self.points, 1))
        pmask = finite_array("pmask", self.pmask, (n, None))
        K = pmask.shape[1]
        scores = finite_array("scores", self.scores, (None,))
        if len(scores) != K:
            raise ValueError(f"scores must hold one score per slot (column of pmask, {K}), got {len(scores)}")
        finite_array("mask", self.mask, (n, K))
        finite_array("uncertainty", self.uncertainty, (n,))
        slots = int_array("slots", self.slots, (None,), 0, K - 1)
        int_array("labels", self.labels, (n,), -1, len(slots) - 1)

    @property
    def n_objects(self) -> int:
        return len(self.slots)

    def segment(self, j: int) -> np.ndarray:
        """Points (m, 3) of object ``j`` (-1: the points of no segment)."""
        j = integer("j", j, -1, self.n_objects - 1)
        return self.points[self.labels == j]

    def object_distribution(self) -> np.ndarray:
        """(n, n_objects + 1): each point's probabilities over the objects found, the last column
        the rest (slots not kept), from mask renormalised per row."""
        m = self.mask
        kept = m[:, self.slots]
        rest = np.clip(m.sum(1) - kept.sum(1), 0.0, None)
        d = np.concatenate([kept, rest[:, None]], 1)
        return d / np.maximum(d.sum(1, keepdims=True), 1e-12)


def segment_cloud(model: SegmentationNet, points, rng, score_threshold: float = SCORE_THRESHOLD,
                  u_threshold: float = 0.0, min_points: int = MIN_SEGMENT_POINTS,
                  n_points: int = N_POINTS) -> SegmentationResult:
    """Segment a workspace cloud (n, 3) m: run the net on ``n_points`` of them (drawn with ``rng``),
    give every point the rows of its nearest network point, keep slots with score >= ``score_threshold``
    and at least ``min_points`` points; points whose U is below ``u_threshold`` get no segment."""
    instance("model", model, SegmentationNet)
    pts = point_cloud("points", points, 1)
    score_threshold = probability("score_threshold", score_threshold)
    u_threshold = probability("u_threshold", u_threshold)
    min_points = positive_int("min_points", min_points, MAX_MIN_POINTS)
    idx = resample(len(pts), positive_int("n_points", n_points, MAX_NETWORK_POINTS), rng)
    with torch.no_grad():
        pm, _, sc, _ = model(torch.as_tensor(_normalise(pts[idx]))[None])
    pm, sc = pm[0].double().numpy(), sc[0].double().numpy()
    near = cKDTree(pts[idx]).query(pts)[1]
    pmask = pm[near]
    mask = pmask * sc[None]
    arg = mask.argmax(1)
    u = mask.max(1)
    good = [k for k in range(len(sc)) if sc[k] >= score_threshold and np.sum((arg == k) & (u >= u_threshold)) >= min_points]
    labels = np.full(len(pts), -1, dtype=np.int64)
    for j, k in enumerate(good):
        labels[(arg == k) & (u >= u_threshold)] = j
    return SegmentationResult(pts, pmask, sc, mask, labels, u, np.array(good, dtype=np.int64))


@accepts("a negative label marks a point of no object", truth="negative", pred="negative")
def segmentation_accuracy(pred: np.ndarray, truth: np.ndarray) -> dict:
    """Per-object matching by IoU (Hungarian): mean IoU over true objects and point accuracy.

    ``pred`` and ``truth`` (N,) object labels per point (negative: no object). Without true objects
    the scores are NaN ("not measured")."""
    pred = int_array("pred", pred, (None,))
    truth = same_rows("truth", int_array("truth", truth, (None,)), len(pred), "pred")
    tj = [j for j in np.unique(truth) if j >= 0]
    pj = [j for j in np.unique(pred) if j >= 0]
    if not tj:
        return {"mean_iou": float("nan"), "point_accuracy": float("nan"), "n_true": 0, "n_pred": len(pj)}
    iou = np.zeros((len(tj), max(len(pj), 1)))
    for a, t in enumerate(tj):
        for b, p in enumerate(pj):
            inter = np.sum((truth == t) & (pred == p))
            iou[a, b] = inter / max(np.sum((truth == t) | (pred == p)), 1)
    r, c = linear_sum_assignment(-iou)
    mapping = {pj[cc]: tj[rr] for rr, cc in zip(r, c) if pj}
    mapped = np.array([mapping.get(p, -2) for p in pred])
    ok = truth >= 0
    return {"mean_iou": float(iou[r, c].sum() / len(tj)), "point_accuracy": float(np.mean(mapped[ok] == truth[ok])),
            "n_true": len(tj), "n_pred": len(pj)}

