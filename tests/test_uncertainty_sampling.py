"""Shape samples from perceptual uncertainty: Eq 6.5-6.6 (App. C.2.1) and segmentation resampling (Sec. 6.3.2)."""
import numpy as np
import pytest
from scipy.special import erf

from pptutor.perception.completion import BETA
from pptutor.perception.uncertainty import (CERTAIN_SEGMENTATION, completion_sigma, perturb_completion,
                                            random_directions, sample_labels, within_probability)


def test_sigma_by_hand():
    # erfinv(0.5) = 0.4769362762..., so U-bar = 0.5 gives sigma = 6 mm / (sqrt 2 * 0.47694)
    assert completion_sigma([0.5])[0] == pytest.approx(0.006 / (np.sqrt(2) * 0.4769362762044699), rel=1e-12)
    assert completion_sigma([1.0])[0] == 0.0                     # certain points do not move
    # clamped: U-bar 0 is treated as 1e-3 -> sigma finite, large
    s0 = completion_sigma([0.0])[0]
    assert np.isfinite(s0) and s0 == pytest.approx(completion_sigma([1e-3])[0])
    # more confident -> smaller spread
    s = completion_sigma(np.linspace(0.05, 0.99, 20))
    assert np.all(np.diff(s) < 0)


def test_eq_6_5_round_trip_and_by_erf():
    u = np.array([0.1, 0.5, 0.8, 0.95, 0.999])
    s = completion_sigma(u)
    assert np.allclose(within_probability(s), u, atol=1e-12)
    assert np.allclose(erf(BETA / (np.sqrt(2) * s)), u, atol=1e-12)


@pytest.mark.parametrize("u", [0.3, 0.5, 0.9])
def test_offsets_lie_within_beta_with_probability_u_bar(u):
    rng = np.random.default_rng(1)
    n = 40_000
    pts = np.zeros((n, 3))
    moved = perturb_completion(pts, np.full(n, u), rng)
    inside = np.mean(np.linalg.norm(moved, axis=1) <= BETA)
    assert abs(inside - u) < 4 * np.sqrt(u * (1 - u) / n)


def test_directions_are_uniform_unit_vectors():
    d = random_directions(30_000, np.random.default_rng(2))
    assert np.allclose(np.linalg.norm(d, axis=1), 1.0)
    assert np.all(np.abs(d.mean(0)) < 0.02)                 # no preferred direction
    assert np.allclose(d.T @ d / len(d), np.eye(3) / 3, atol=0.02)


def test_certain_points_keep_their_label_and_uncertain_ones_follow_their_row():
    rng = np.random.default_rng(3)
    # columns: object 0, object 1, "none"
    P = np.array([[0.9, 0.1, 0.0],      # certain (0.9 >= 0.75): stays 0
                  [0.5, 0.3, 0.2]])      # uncertain: 0 w.p. 0.5, 1 w.p. 0.3, none (-1) w.p. 0.2
    labels = np.array([0, 0])
    draws = np.array([sample_labels(P, labels, rng) for _ in range(20_000)])
    assert np.all(draws[:, 0] == 0)
    freq = [np.mean(draws[:, 1] == v) for v in (0, 1, -1)]
    assert np.allclose(freq, [0.5, 0.3, 0.2], atol=0.015)
    assert CERTAIN_SEGMENTATION == 0.75


def test_sampling_uses_only_the_generator():
    P = np.array([[0.4, 0.4, 0.2]] * 50)
    a = sample_labels(P, np.zeros(50, int), np.random.default_rng(7))
    np.random.seed(123)
    b = sample_labels(P, np.zeros(50, int), np.random.default_rng(7))
    assert np.array_equal(a, b)
