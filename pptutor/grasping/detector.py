"""Grasp pose detection end to end: sample, describe, classify (Gualtieri 2021, Alg 4.1).

:func:`describe_candidates` turns each sampled hand into the 12-channel
descriptor of its closing region (Def 4.1 with the closing region as the
crop box, Fig 4.1); :func:`detect_grasps` runs both steps of Alg 4.1 on a
cloud with normals and keeps the candidates whose predicted antipodal
probability exceeds a threshold. :func:`detect_grasps_in_cloud` does the
same on a sensed :class:`pptutor.sim.camera.PointCloud` (for instance the
two-view cloud of :func:`pptutor.sim.camera.capture`), estimating normals
toward the camera that saw each point; without a model it loads the stored
detector (:func:`pptutor.grasping.classifier.load_checkpoint`).

    cloud = capture(world.client, two_view_cameras(...), table_id=world.table_id)
    det = detect_grasps_in_cloud(cloud, rng=np.random.default_rng(0))
    det.grasps            # (K, 4, 4) accepted hand poses, best first
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pptutor.checks import accepts, bool_array, finite_array, instance, integer, point_cloud, positive_int, \
    probability, sequence, unit_rows
from pptutor.geometry.descriptors import pick_descriptor
from pptutor.geometry.pointcloud import estimate_normals
from pptutor.grasping.classifier import GraspCNN, load_checkpoint, predict_proba
from pptutor.grasping.hand import HandGeometry
from pptutor.grasping.sampler import MAX_SAMPLES, GraspCandidates, sample_grasps
from pptutor.sim.camera import PointCloud

#: descriptor image size used by the classifier (rows, columns)
DESCRIPTOR_SHAPE = (24, 24)


#: largest descriptor side (pixels)
MAX_DESCRIPTOR_SIDE = 1024


def _descriptor_shape(name: str, shape) -> tuple[int, int]:
    """``shape`` as (nx, ny): two ints in [2, MAX_DESCRIPTOR_SIDE] (a tuple, list or 1-D int array)."""
    if isinstance(shape, np.ndarray) and shape.ndim != 1:
        raise ValueError(f"{name} must be two ints (nx, ny), got an array of shape {shape.shape}")
    items = sequence(name, shape)
    if len(items) != 2:
        raise ValueError(f"{name} must be two ints (nx, ny), got {len(items)} items")
    return tuple(integer(f"{name}[{i}]", v, 2, MAX_DESCRIPTOR_SIDE) for i, v in enumerate(items))


def describe_candidates(points, normals, candidates: GraspCandidates, hand: HandGeometry | None = None,
                        shape=DESCRIPTOR_SHAPE) -> np.ndarray:
    """(M, 12, nx, ny) float32 descriptors of the candidates' closing regions, channels first.

    ``points``/``normals`` (N, 3) are the observed cloud and its normals in the
    world frame; each descriptor is ``pick_descriptor(points, normals, T,
    hand.closing_size, shape)`` with its channel axis moved to the front.
    """
    pts = point_cloud("points", points, min_points=0)
    nrm = unit_rows("normals", normals, shape=(None, 3))
    if nrm.shape != pts.shape:
        raise ValueError(f"normals must have the shape of points {pts.shape}, got {nrm.shape}")
    instance("candidates", candidates, GraspCandidates)
    hand = HandGeometry() if hand is None else instance("hand", hand, HandGeometry)
    shape = _descriptor_shape("shape", shape)
    out = np.zeros((len(candidates), 12, *shape), dtype=np.float32)
    for m, T in enumerate(candidates.poses):
        out[m] = np.moveaxis(pick_descriptor(pts, nrm, T, hand.closing_size, shape), -1, 0)
    return out


@accepts("descriptors of any grid size (nx, ny)", descriptors="shape")
@dataclass
class Detection:
    """All sampled candidates, their descriptors and scores, and which were accepted."""

    candidates: GraspCandidates
    descriptors: np.ndarray
    scores: np.ndarray
    accepted: np.ndarray

    def __post_init__(self) -> None:
        m = len(instance("candidates", self.candidates, GraspCandidates))
        d = self.descriptors
        if not isinstance(d, np.ndarray) or d.dtype.kind != "f":
            raise TypeError(f"descriptors must be a float array (M, 12, nx, ny), got {type(d).__name__}")
        if d.ndim != 4 or len(d) != m:
            raise ValueError(f"descriptors must have shape ({m}, 12, nx, ny), one per candidate, got {d.shape}")
        if not np.isfinite(d).all():
            raise ValueError("descriptors must be finite (no NaN or inf)")
        finite_array("scores", self.scores, (m,))
        bool_array("accepted", self.accepted, (m,))

    @property
    def grasps(self) -> np.ndarray:
        """(K, 4, 4) poses of the accepted grasps, best score first."""
        idx = np.flatnonzero(self.accepted)
        return self.candidates.poses[idx[np.argsort(-self.scores[idx], kind="stable")]]


def detect_grasps(points, normals, model: GraspCNN, rng: np.random.Generator | int, n_samples: int = 100,
                  threshold: float = 0.5, hand: HandGeometry | None = None, **sampler_kwargs) -> Detection:
    """Alg 4.1: sample candidates on the cloud, then keep those the CNN scores above ``threshold``."""
    threshold = probability("threshold", threshold)
    instance("model", model, GraspCNN)
    hand = HandGeometry() if hand is None else instance("hand", hand, HandGeometry)
    cands = sample_grasps(points, normals, rng, n_samples=n_samples, hand=hand, **sampler_kwargs)
    desc = describe_candidates(points, normals, cands, hand, model.shape)
    scores = predict_proba(model, desc) if len(cands) else np.zeros(0)
    return Detection(cands, desc, scores, scores > threshold)


def detect_grasps_in_cloud(cloud: PointCloud, model: GraspCNN | None = None,
                           rng: np.random.Generator | int = 0, n_samples: int = 100, threshold: float = 0.5,
                           k_normals: int = 20, hand: HandGeometry | None = None,
                           **sampler_kwargs) -> tuple[Detection, np.ndarray]:
    """Alg 4.1 on a sensed cloud: (detection, the normals estimated for ``cloud.points``).

    Normals come from PCA over ``k_normals`` neighbours, flipped toward each
    point's own viewpoint (so a registered two-view cloud keeps outward
    normals on both sides). ``model`` defaults to the stored detector.
    """
    if not isinstance(cloud, PointCloud):
        raise TypeError(f"cloud must be a pptutor.sim.camera.PointCloud, got {type(cloud).__name__}")
    k_normals = positive_int("k_normals", k_normals, 200)
    positive_int("n_samples", n_samples, MAX_SAMPLES)
    model = load_checkpoint()[0] if model is None else instance("model", model, GraspCNN)
    if hand is not None:
        instance("hand", hand, HandGeometry)
    normals = estimate_normals(cloud.points, k=k_normals, viewpoint=cloud.viewpoints)
    det = detect_grasps(cloud.points, normals, model, rng, n_samples, threshold, hand, **sampler_kwargs)
    return det, normals
