"""From the workspace cloud to completed objects with uncertainty (Gualtieri 2021, Sec. 6.2.1, Fig. 6.1, Table 6.1).

:func:`perceive_scene` runs the perception half of the modular system on a
cropped scene cloud (:mod:`pptutor.perception.workspace`) in one of the
modes of the dissertation's ablation (Table 6.1):

=================  ========================================  =====================================
mode               segmentation                              completion
=================  ========================================  =====================================
``"learned"``      the network (U = row maximum of mask)      the network (U-bar from its decoder)
``"gt-seg"``       the renderer's object ids (U = 1)          the network
``"no-completion"``  the renderer's object ids (U = 1)        none: the seen points, normals facing
                                                              the sensor, U-bar = 1
=================  ========================================  =====================================

(Ground-truth segmentation *and* completion, the fourth column of Table 6.1,
needs no perception: the true shapes are sampled directly, see
:mod:`pptutor.tasks.known_shapes`.)

Each :class:`PerceivedObject` carries the completed points and normals, the
per-point U (from the nearest segmented point, the assignment of the CU
cost) and U-bar, and for evaluation only the ground-truth id most of its
segment's points came from (``true_id``, with the share ``purity``).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from pptutor.checks import (accepts, as_rng, check_fields, finite_array, instance, int_array, integer, one_of,
                            point_cloud, positive_int, probability, sequence, unit_rows)
from pptutor.checks import same_rows
from pptutor.perception.completion import CompletionNet
from pptutor.perception.instance_segmentation import SegmentationNet
from pptutor.geometry.pointcloud import estimate_normals, orient_toward
from pptutor.perception.completion import N_OUT, complete, outward_normals
from pptutor.perception.instance_segmentation import MIN_SEGMENT_POINTS, segment_cloud
from pptutor.perception.workspace import resample
from pptutor.sim.camera import PointCloud

MODES = ("learned", "gt-seg", "no-completion")
MAX_POINTS = 10_000_000   #: the largest ``min_points`` / ``max_points`` :func:`perceive_scene` takes
MAX_ID = 2 ** 31 - 1      #: the largest renderer id (a C int)


def _probabilities(name: str, value, n: int) -> np.ndarray:
    p = finite_array(name, value, (n,))
    if p.size and (p.min() < 0.0 or p.max() > 1.0):
        raise ValueError(f"{name} must hold probabilities in [0, 1], got values from {p.min():g} to {p.max():g}")
    return p


@accepts("-1 means no ground-truth id (true_id >= -1)", true_id="negative")
@dataclass(eq=False)
class PerceivedObject:
    """One object as perception reports it (arrays in metres, world frame)."""

    segment: np.ndarray
    points: np.ndarray
    normals: np.ndarray
    segmentation: np.ndarray
    completion: np.ndarray
    true_id: int = -1
    purity: float = 0.0

    def __post_init__(self) -> None:
        point_cloud("segment", self.segment, 1)
        m = len(point_cloud("points", self.points, 1))
        unit_rows("normals", self.normals, 1e-4, (m, 3))
        _probabilities("segmentation", self.segmentation, m)
        _probabilities("completion", self.completion, m)
        integer("true_id", self.true_id, -1, MAX_ID)
        probability("purity", self.purity)


@accepts("a scene with no objects found", objects="empty", nominal="empty")
@accepts("-1 marks a point of no object", labels="negative")
@dataclass(eq=False)
class ScenePerception:
    """The cloud, its labels (object index per point, -1 none), the objects, the segmentation's
    per-point distribution over the objects (plus "none"), and wall times (s)."""

    points: np.ndarray
    labels: np.ndarray
    objects: list = field(default_factory=list)
    distribution: np.ndarray | None = None
    nominal: list = field(default_factory=list)
    times: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        check_fields(self, skip=("points", "labels", "distribution"))
        n = len(finite_array("points", self.points, (None, 3)))
        J = len(sequence("objects", self.objects, of=PerceivedObject))
        lab = same_rows("labels", int_array("labels", self.labels, (None,)), n, "points")
        if lab.size and (lab.min() < -1 or lab.max() >= J):
            raise ValueError(f"labels must hold -1 or an index into objects (0..{J - 1}), "
                             f"got values from {lab.min()} to {lab.max()}")
        if self.distribution is not None:
            finite_array("distribution", self.distribution, (n, J + 1))
        if len(self.nominal) != J:
            raise ValueError(f"nominal must hold one (points, U-bar) pair per object of objects ({J}), "
                             f"got {len(self.nominal)}")
        for j, pair in enumerate(self.nominal):
            if not isinstance(pair, tuple) or len(pair) != 2:
                raise TypeError(f"nominal[{j}] must be a (points, U-bar) tuple, got {type(pair).__name__}")


def _gt_labels(ids: np.ndarray) -> tuple[np.ndarray, list[int]]:
    keep = sorted(int(i) for i in np.unique(ids) if i >= 0)
    lut = {k: j for j, k in enumerate(keep)}
    return np.array([lut.get(int(i), -1) for i in ids], dtype=np.int64), keep


def perceive_scene(cloud: PointCloud, mode: str, rng, seg_model=None, comp_model=None,
                   min_points: int = MIN_SEGMENT_POINTS, max_points: int = N_OUT) -> ScenePerception:
    """Segment and complete the objects of a workspace cloud (see the module docstring).

    ``cloud.object_ids`` are the renderer's ids: the segmentation of the
    ground-truth modes, and ``true_id`` of every mode. Without completion the
    seen points are kept (at most ``max_points`` of them). Uses only ``rng``.
    """
    one_of("mode", mode, MODES)
    if not isinstance(cloud, PointCloud):
        raise TypeError(f"cloud must be a PointCloud, got {type(cloud).__name__}")
    rng = as_rng("rng", rng)
    if seg_model is not None:
        instance("seg_model", seg_model, SegmentationNet)
    if comp_model is not None:
        instance("comp_model", comp_model, CompletionNet)
    min_points = positive_int("min_points", min_points, MAX_POINTS)
    max_points = positive_int("max_points", max_points, MAX_POINTS)
    t0 = time.perf_counter()
    pts = cloud.points
    if mode == "learned":
        if seg_model is None:
            raise ValueError("mode 'learned' needs seg_model")
        res = segment_cloud(seg_model, pts, rng, min_points=min_points)
        labels, u = res.labels, res.uncertainty
        dist = res.object_distribution()
    else:
        labels, _ = _gt_labels(cloud.object_ids)
        u = np.ones(len(pts))
        J = int(labels.max()) + 1 if len(labels) else 0
        dist = np.zeros((len(pts), J + 1))
        dist[np.arange(len(pts)), np.where(labels >= 0, labels, J)] = 1.0
    t1 = time.perf_counter()
    J = int(labels.max()) + 1 if len(labels) and labels.max() >= 0 else 0
    segs = [np.flatnonzero(labels == j) for j in range(J)]
    segs = [s for s in segs if len(s) >= min_points]
    if mode == "no-completion":
        nominal = []
        for s in segs:
            k = s[resample(len(s), max_points, rng)] if len(s) > max_points else s
            nrm = orient_toward(estimate_normals(pts[k], k=min(12, len(k))), pts[k], cloud.viewpoints[k])
            nominal.append((pts[k], np.ones(len(k)), nrm))
    else:
        if comp_model is None:
            raise ValueError(f"mode {mode!r} needs comp_model")
        nominal = [(c, ub, outward_normals(c)) for c, ub in complete(comp_model, [pts[s] for s in segs], rng)]
    t2 = time.perf_counter()
    objects = []
    for s, (c, ub, nrm) in zip(segs, nominal):
        near = cKDTree(pts[s]).query(c)[1]
        ids, counts = np.unique(cloud.object_ids[s], return_counts=True)
        objects.append(PerceivedObject(pts[s], c, nrm, np.clip(u[s][near], 0.0, 1.0), np.clip(ub, 0.0, 1.0),
                                       int(ids[np.argmax(counts)]), float(counts.max() / len(s))))
    # relabel so that object j of the result is segment j (small segments dropped)
    new = np.full(len(pts), -1, dtype=np.int64)
    for j, s in enumerate(segs):
        new[s] = j
    kept = [int(labels[s[0]]) for s in segs]
    cols = kept + [dist.shape[1] - 1] if dist.shape[1] else []
    dist = dist[:, cols] if len(cols) else dist
    if dist.size:
        dist[:, -1] += np.clip(1.0 - dist.sum(1), 0.0, None)
    return ScenePerception(pts, new, objects, dist, [(c, ub) for c, ub, _ in nominal],
                           {"segmentation_s": t1 - t0, "completion_s": t2 - t1})
