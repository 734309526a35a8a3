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

from pptutor.checks import (accepts, as_rng, boolean, finite_array, instance, int_array, nonneg_int, point_cloud,
                            positive_float, probability, sequence)
from pptutor.checks import same_rows
from pptutor.perception.completion import BETA, CompletionNet, complete, outward_normals

CERTAIN_SEGMENTATION = 0.75
MIN_COMPLETION_PROBABILITY = 1e-3
MIN_SAMPLED_SEGMENT = 10      #: a sampled segment with fewer points falls back to the nominal one
MAX_DIRECTIONS = 100_000_000  #: most directions one :func:`random_directions` call draws
MAX_SAMPLES = 10_000          #: most shape samples per object :func:`sample_shapes` draws


def _probabilities(name: str, value, shape) -> np.ndarray:
    p = finite_array(name, value, shape)
    if p.size and (p.min() < 0.0 or p.max() > 1.0):
        raise ValueError(f"{name} must hold probabilities in [0, 1], got values from {p.min():g} to {p.max():g}")
    return p


@accepts("elementwise: U-bar of any array shape", u_bar="shape")
def completion_sigma(u_bar, beta: float = BETA) -> np.ndarray:
    """Eq 6.6: the offset standard deviation (m) per point from its U-bar (clamped to [1e-3, 1])."""
    u = np.clip(_probabilities("u_bar", u_bar, None), MIN_COMPLETION_PROBABILITY, 1.0)
    beta = positive_float("beta", beta)
    with np.errstate(divide="ignore"):
        return np.where(u >= 1.0, 0.0, beta / (np.sqrt(2.0) * erfinv(u)))


@accepts("sigma = 0 is no offset: probability 1 (the limit of Eq 6.5)", sigma="zero")
@accepts("elementwise: sigma of any array shape", sigma="shape")
def within_probability(sigma, beta: float = BETA) -> np.ndarray:
    """Eq 6.5 the other way round: P(|x| <= beta) for x ~ N(0, sigma^2) (1 where sigma = 0); ``sigma`` >= 0 (m)."""
    s = finite_array("sigma", sigma)
    if s.size and s.min() < 0:
        raise ValueError(f"sigma must hold standard deviations >= 0 m, got a minimum of {s.min():g}")
    beta = positive_float("beta", beta)
    with np.errstate(divide="ignore"):
        return np.where(s <= 0, 1.0, erf(beta / (np.sqrt(2.0) * np.where(s <= 0, 1.0, s))))


@accepts("n = 0 draws an empty (0, 3) batch (a cloud of no points)", n="zero")
def random_directions(n: int, rng) -> np.ndarray:
    """(n, 3) unit vectors uniform on the sphere (normalised Gaussians); ``n`` at most :data:`MAX_DIRECTIONS`."""
    n = nonneg_int("n", n, MAX_DIRECTIONS)
    rng = as_rng("rng", rng)
    d = rng.normal(size=(n, 3))
    norm = np.linalg.norm(d, axis=1, keepdims=True)
    d[norm[:, 0] == 0] = (1.0, 0.0, 0.0)
    return d / np.where(norm == 0, 1.0, norm)


def perturb_completion(points, u_bar, rng, beta: float = BETA) -> np.ndarray:
    """One completion sample: every point moved by N(0, sigma_i^2) along a random direction."""
    pts = point_cloud("points", points, 1)
    u = _probabilities("u_bar", u_bar, (len(pts),))
    return _perturb(pts, u, as_rng("rng", rng), positive_float("beta", beta))


def _perturb(pts, u, rng: np.random.Generator, beta: float) -> np.ndarray:
    pts = np.asarray(pts, float)
    d = random_directions(len(pts), rng)
    offset = rng.normal(size=len(pts)) * completion_sigma(u, beta)
    return pts + offset[:, None] * d


@accepts("-1 marks a point of no object", labels="negative")
def sample_labels(distribution, labels, rng, certain: float = CERTAIN_SEGMENTATION) -> np.ndarray:
    """One segmentation sample: points whose row maximum is below ``certain`` draw a column of
    ``distribution`` (n, J + 1), the last column meaning "no object" (label -1); the rest keep ``labels``."""
    P = _distribution(distribution)
    lab = _labels(labels, len(P), P.shape[1] - 1)
    certain = probability("certain", certain)
    rng = as_rng("rng", rng)
    return _sample_labels(P, lab, rng, certain)


def _distribution(distribution, n: int | None = None, J: int | None = None) -> np.ndarray:
    """(n, J + 1) rows of probabilities (>= 0) summing to 1, J + 1 >= 1 (J = len(nominal) when given)."""
    P = _probabilities("distribution", distribution, (n, None))
    if J is not None and P.shape[1] != J + 1:
        raise ValueError(f"distribution must have one column per object of nominal ({J}) and one for no "
                         f"object, {J + 1} in all, got shape {P.shape}")
    if P.shape[1] == 0:
        raise ValueError("distribution needs at least one column (the last one: no object), got shape (n, 0)")
    if len(P) and np.any(np.abs(P.sum(1) - 1.0) > 1e-6):
        raise ValueError("distribution rows must sum to 1 (each a distribution over the objects and no object)")
    return P


def _labels(labels, n: int, J: int) -> np.ndarray:
    lab = same_rows("labels", int_array("labels", labels, (None,), -1), n, "distribution")
    if lab.size and lab.max() >= J:
        raise ValueError(f"labels must hold -1 or an object index < {J} (the columns of distribution but the "
                         f"last), got {lab.max()}")
    return lab


def _sample_labels(P: np.ndarray, lab: np.ndarray, rng: np.random.Generator, certain: float) -> np.ndarray:
    out = lab.copy()
    redraw = np.flatnonzero(P.max(1) < certain)
    if len(redraw):
        rows = P[redraw] / P[redraw].sum(1, keepdims=True)
        u = rng.random(len(redraw))
        col = np.minimum((np.cumsum(rows, 1) < u[:, None]).sum(1), P.shape[1] - 1)
        out[redraw] = np.where(col == P.shape[1] - 1, -1, col)
    return out


@accepts("n_samples = 0 draws no shapes (an empty list per object)", n_samples="zero")
@accepts("-1 marks a point of no object", labels="negative")
@accepts("no model: the nominal completions are only perturbed (ground-truth segments)", model="none")
def sample_shapes(model, points, distribution, labels, nominal, n_samples: int, rng,
                  certain: float = CERTAIN_SEGMENTATION, beta: float = BETA, resample_segmentation: bool = True):
    """``n_samples`` shapes per object: a list over objects of lists of (points (m, 3), normals (m, 3)).

    ``points`` (n, 3) the workspace cloud, ``distribution`` (n, J + 1) and ``labels`` (n,) its
    segmentation (:meth:`~pptutor.perception.instance_segmentation.SegmentationResult.object_distribution`),
    ``nominal`` the J nominal completions [(points, U-bar)]. With ``resample_segmentation``
    False (ground-truth segments) only the completions are perturbed. Uses only ``rng``.
    """
    if model is not None:
        instance("model", model, CompletionNet)
    pts = point_cloud("points", points, 1)
    nominal = sequence("nominal", nominal)
    J = len(nominal)
    for j, pair in enumerate(nominal):
        if isinstance(pair, (str, bytes)) or not hasattr(pair, "__len__") or len(pair) != 2:
            raise TypeError(f"nominal[{j}] must be a (points, U-bar) pair, got {type(pair).__name__}")
        c = point_cloud(f"nominal[{j}][0]", pair[0], 1)
        _probabilities(f"nominal[{j}][1]", pair[1], (len(c),))
    resample_segmentation = boolean("resample_segmentation", resample_segmentation)
    redraw = resample_segmentation and model is not None
    if redraw or distribution is not None:
        P = _distribution(distribution, len(pts), J)
        lab0 = _labels(labels, len(pts), J)
    n_samples = nonneg_int("n_samples", n_samples, MAX_SAMPLES)
    rng = as_rng("rng", rng)
    certain = probability("certain", certain)
    beta = positive_float("beta", beta)
    out: list[list] = [[] for _ in range(J)]
    for _ in range(n_samples):
        if redraw:
            lab = _sample_labels(P, lab0, rng, certain)
            segs = [pts[lab == j] for j in range(J)]
            redo = [j for j in range(J) if len(segs[j]) >= MIN_SAMPLED_SEGMENT]
            done = dict(zip(redo, complete(model, [segs[j] for j in redo], rng)))
        else:
            done = {}
        for j in range(J):
            c, u = done.get(j, nominal[j])
            s = _perturb(c, u, rng, beta)
            out[j].append((s, outward_normals(s)))
    return out

