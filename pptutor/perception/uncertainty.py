"""Sampling shapes from perceptual uncertainty, for the Monte Carlo cost (Gualtieri 2021, Sec. 6.3.2, App. C.2.1).

Perception gives two per-point probabilities: U (the segmentation's row
maximum, "this point belongs to the object it was given") and U-bar (the
completion's "this output point is within beta of the true surface"). The MC
cost turns them into random shapes:

* **segmentation samples**: every uncertain point (U below
  :data:`CERTAIN_SEGMENTATION` = 0.75, the original's setting) draws its object
  again from its row of the segmentation mask; points above it keep their
  object (:func:`sample_labels`);
* **completion samples**: each completed point is moved along a direction
  drawn uniformly on the sphere by a normal offset of standard deviation

      sigma_i = beta / (sqrt(2) erfinv(U-bar_i))          (Eq 6.6, App. C.2.1)

  the sigma for which P(|offset| <= beta) = U-bar_i under a zero-mean normal
  offset (Eq 6.5). U-bar is clamped below at :data:`MIN_COMPLETION_PROBABILITY`
  (1e-3, as the original), so sigma stays finite; U-bar = 1 gives sigma = 0
  (:func:`completion_sigma`, :func:`perturb_completion`).

A shape sample is then: sample the labels, complete each sampled segment
again with the network, perturb the completion, and estimate its normals
(:func:`sample_shapes`).
"""
from __future__ import annotations

import numpy as np
from scipy.special import erf, erfinv

from pptutor.checks import as_rng, finite_array, nonneg_int, point_cloud, positive_float, probability
from pptutor.perception.completion import BETA, complete, outward_normals

CERTAIN_SEGMENTATION = 0.75
MIN_COMPLETION_PROBABILITY = 1e-3
MIN_SAMPLED_SEGMENT = 10      #: a sampled segment with fewer points falls back to the nominal one


def completion_sigma(u_bar, beta: float = BETA) -> np.ndarray:
    """Eq 6.6: the offset standard deviation (m) per point from its U-bar (clamped to [1e-3, 1])."""
    u = np.clip(finite_array("u_bar", u_bar), MIN_COMPLETION_PROBABILITY, 1.0)
    beta = positive_float("beta", beta)
    with np.errstate(divide="ignore"):
        return np.where(u >= 1.0, 0.0, beta / (np.sqrt(2.0) * erfinv(u)))


def within_probability(sigma, beta: float = BETA) -> np.ndarray:
    """Eq 6.5 the other way round: P(|x| <= beta) for x ~ N(0, sigma^2) (1 where sigma = 0)."""
    s = finite_array("sigma", sigma)
    beta = positive_float("beta", beta)
    with np.errstate(divide="ignore"):
        return np.where(s <= 0, 1.0, erf(beta / (np.sqrt(2.0) * np.where(s <= 0, 1.0, s))))


def random_directions(n: int, rng) -> np.ndarray:
    """(n, 3) unit vectors uniform on the sphere (normalised Gaussians)."""
    rng = as_rng("rng", rng)
    d = rng.normal(size=(nonneg_int("n", n), 3))
    norm = np.linalg.norm(d, axis=1, keepdims=True)
    d[norm[:, 0] == 0] = (1.0, 0.0, 0.0)
    return d / np.where(norm == 0, 1.0, norm)


def perturb_completion(points, u_bar, rng, beta: float = BETA) -> np.ndarray:
    """One completion sample: every point moved by N(0, sigma_i^2) along a random direction."""
    pts = point_cloud("points", points, 1)
    u = finite_array("u_bar", u_bar, (len(pts),))
    rng = as_rng("rng", rng)
    d = random_directions(len(pts), rng)
    offset = rng.normal(size=len(pts)) * completion_sigma(u, beta)
    return pts + offset[:, None] * d


def sample_labels(distribution, labels, rng, certain: float = CERTAIN_SEGMENTATION) -> np.ndarray:
    """One segmentation sample: points whose row maximum is below ``certain`` draw a column of
    ``distribution`` (n, J + 1), the last column meaning "no object" (label -1); the rest keep ``labels``."""
    P = finite_array("distribution", distribution, (None, None))
    lab = np.asarray(labels, dtype=np.int64).reshape(len(P))
    certain = probability("certain", certain)
    rng = as_rng("rng", rng)
    out = lab.copy()
    redraw = np.flatnonzero(P.max(1) < certain)
    if len(redraw):
        rows = P[redraw] / P[redraw].sum(1, keepdims=True)
        u = rng.random(len(redraw))
        col = np.minimum((np.cumsum(rows, 1) < u[:, None]).sum(1), P.shape[1] - 1)
        out[redraw] = np.where(col == P.shape[1] - 1, -1, col)
    return out


def sample_shapes(model, points, distribution, labels, nominal, n_samples: int, rng,
                  certain: float = CERTAIN_SEGMENTATION, beta: float = BETA, resample_segmentation: bool = True):
    """``n_samples`` shapes per object: a list over objects of lists of (points (m, 3), normals (m, 3)).

    ``points`` (n, 3) the workspace cloud, ``distribution`` (n, J + 1) and ``labels`` (n,) its
    segmentation (:meth:`~pptutor.perception.instance_segmentation.SegmentationResult.object_distribution`),
    ``nominal`` the J nominal completions [(points, U-bar)]. With ``resample_segmentation``
    False (ground-truth segments) only the completions are perturbed. Uses only ``rng``.
    """
    pts = point_cloud("points", points, 1)
    rng = as_rng("rng", rng)
    n_samples = nonneg_int("n_samples", n_samples, 10_000)
    J = len(nominal)
    out: list[list] = [[] for _ in range(J)]
    for _ in range(n_samples):
        if resample_segmentation and model is not None:
            lab = sample_labels(distribution, labels, rng, certain)
            segs = [pts[lab == j] for j in range(J)]
            redo = [j for j in range(J) if len(segs[j]) >= MIN_SAMPLED_SEGMENT]
            done = dict(zip(redo, complete(model, [segs[j] for j in redo], rng)))
        else:
            done = {}
        for j in range(J):
            c, u = done.get(j, nominal[j])
            s = perturb_completion(c, u, rng, beta)
            out[j].append((s, outward_normals(s)))
    return out

