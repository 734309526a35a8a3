"""Grasp pose detection end to end: sample, describe, classify (Gualtieri 2021, Alg 4.1).

:func:`describe_candidates` turns each sampled hand into the 12-channel
descriptor of its closing region (Def 4.1 with the closing region as the
crop box, Fig 4.1); :func:`detect_grasps` runs both steps of Alg 4.1 on a
cloud and keeps the candidates whose predicted antipodal probability exceeds
a threshold.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pptutor.geometry.descriptors import pick_descriptor
from pptutor.grasping.classifier import GraspCNN, predict_proba
from pptutor.grasping.hand import HandGeometry
from pptutor.grasping.sampler import GraspCandidates, sample_grasps

#: descriptor image size used by the classifier (rows, columns)
DESCRIPTOR_SHAPE = (24, 24)


def describe_candidates(points, normals, candidates: GraspCandidates, hand: HandGeometry | None = None,
                        shape=DESCRIPTOR_SHAPE) -> np.ndarray:
    """(M, 12, nx, ny) float32 descriptors of the candidates' closing regions, channels first.

    ``points``/``normals`` (N, 3) are the observed cloud and its normals in the
    world frame; each descriptor is ``pick_descriptor(points, normals, T,
    hand.closing_size, shape)`` with its channel axis moved to the front.
    """
    hand = HandGeometry() if hand is None else hand
    out = np.zeros((len(candidates), 12, *shape), dtype=np.float32)
    for m, T in enumerate(candidates.poses):
        out[m] = np.moveaxis(pick_descriptor(points, normals, T, hand.closing_size, shape), -1, 0)
    return out


@dataclass
class Detection:
    """All sampled candidates, their descriptors and scores, and which were accepted."""

    candidates: GraspCandidates
    descriptors: np.ndarray
    scores: np.ndarray
    accepted: np.ndarray

    @property
    def grasps(self) -> np.ndarray:
        """(K, 4, 4) poses of the accepted grasps, best score first."""
        idx = np.flatnonzero(self.accepted)
        return self.candidates.poses[idx[np.argsort(-self.scores[idx], kind="stable")]]


def detect_grasps(points, normals, model: GraspCNN, rng: np.random.Generator, n_samples: int = 100,
                  threshold: float = 0.5, hand: HandGeometry | None = None, **sampler_kwargs) -> Detection:
    """Alg 4.1: sample candidates on the cloud, then keep those the CNN scores above ``threshold``."""
    if not 0.0 <= threshold <= 1.0:
        raise ValueError(f"threshold must be a probability in [0, 1], got {threshold!r}")
    hand = HandGeometry() if hand is None else hand
    cands = sample_grasps(points, normals, rng, n_samples=n_samples, hand=hand, **sampler_kwargs)
    desc = describe_candidates(points, normals, cands, hand, model.shape)
    scores = predict_proba(model, desc) if len(cands) else np.zeros(0)
    return Detection(cands, desc, scores, scores > threshold)
