"""Antipodal condition, friction cones and GQ (Def 2.4, Eq 6.4) against hand-worked cases."""
import numpy as np
import pytest
from scipy.stats import truncnorm

from pptutor.geometry.antipodal import (
    contact_angles, friction_half_angle, grasp_quality, is_antipodal, truncated_normal_cdf)


def unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def test_friction_half_angle_is_arctan_mu():
    assert friction_half_angle(1.0) == pytest.approx(np.pi / 4)
    assert friction_half_angle(0.0) == 0.0
    np.testing.assert_allclose(friction_half_angle([0.0, np.sqrt(3)]), [0.0, np.pi / 3])
    with pytest.raises(ValueError, match="mu"):
        friction_half_angle(-0.1)


def test_square_sides_facing_each_other_are_antipodal_even_without_friction():
    # fingers on the left and right sides of a 2 cm square, squeezing along x
    p1, n1 = [-0.01, 0.003], [-1.0, 0.0]
    p2, n2 = [0.01, 0.003], [1.0, 0.0]
    assert is_antipodal(p1, n1, p2, n2, 0.0)
    # adjacent sides (left and top) can never be squeezed together
    assert not is_antipodal(p1, n1, [0.0, 0.01], [0.0, 1.0], np.pi / 4 - 1e-6)


def test_tilted_segment_needs_a_wide_enough_cone():
    # segment at 30 degrees to both normals: antipodal iff half-angle >= 30 degrees
    p1, n1 = [0.0, 0.0], [-1.0, 0.0]
    p2, n2 = [np.cos(np.pi / 6), np.sin(np.pi / 6)], [1.0, 0.0]
    assert is_antipodal(p1, n1, p2, n2, np.radians(30.0))      # exactly on the cone edge
    assert is_antipodal(p1, n1, p2, n2, np.radians(31.0))
    assert not is_antipodal(p1, n1, p2, n2, np.radians(29.0))
    t1, t2 = contact_angles(p1, n1, p2, n2)
    assert np.degrees(t1) == pytest.approx(30.0) and np.degrees(t2) == pytest.approx(30.0)


def test_one_bad_contact_spoils_the_grasp():
    # finger 1 squeezes along its normal; finger 2's normal is tilted 40 degrees away
    n2 = [np.cos(np.radians(40)), np.sin(np.radians(40))]
    assert not is_antipodal([0, 0], [-1, 0], [1, 0], n2, np.radians(35))
    assert is_antipodal([0, 0], [-1, 0], [1, 0], n2, np.radians(45))


def test_inward_normals_are_not_antipodal():
    # contacts whose normals point at each other would have the fingers pulling
    assert not is_antipodal([0, 0, 0], [1, 0, 0], [1, 0, 0], [-1, 0, 0], np.radians(80))


def test_coincident_contacts_are_not_antipodal():
    assert not is_antipodal([0.1, 0.2, 0.3], [1, 0, 0], [0.1, 0.2, 0.3], [-1, 0, 0], np.pi)
    assert grasp_quality([0.1, 0.2], [1, 0], [0.1, 0.2], [-1, 0], 0.5, 0.1) == 0.0


def test_bad_normals_raise_naming_the_argument():
    with pytest.raises(ValueError, match="n1"):
        is_antipodal([0, 0], [2.0, 0.0], [1, 0], [1, 0], 0.3)
    with pytest.raises(ValueError, match="n2.*NaN"):
        is_antipodal([0, 0], [-1, 0], [1, 0], [np.nan, 0.0], 0.3)
    with pytest.raises(ValueError, match="half_angle"):
        is_antipodal([0, 0], [-1, 0], [1, 0], [1, 0], -0.1)
    with pytest.raises(ValueError, match="shape"):
        is_antipodal([0, 0, 0, 0], [1, 0, 0, 0], [1, 0, 0, 0], [1, 0, 0, 0], 0.3)


def test_mismatched_batches_and_non_numbers_raise_naming_the_argument():
    three, four = np.tile([1.0, 0.0], (3, 1)), np.tile([1.0, 0.0], (4, 1))
    with pytest.raises(ValueError, match="p1.*p2.*broadcast"):
        is_antipodal(np.zeros((3, 2)), three, np.ones((4, 2)), four, 0.3)
    with pytest.raises(ValueError, match="n1.*broadcast"):
        is_antipodal(np.zeros((3, 2)), four, np.ones((3, 2)), three, 0.3)
    with pytest.raises(ValueError, match="half_angle.*broadcast"):
        is_antipodal(np.zeros((3, 2)), -three, np.ones((3, 2)), three, [0.1, 0.2])
    with pytest.raises(TypeError, match="half_angle"):
        is_antipodal([0, 0], [-1, 0], [1, 0], [1, 0], "wide")
    with pytest.raises(TypeError, match="p1"):
        is_antipodal("here", [-1, 0], [1, 0], [1, 0], 0.3)
    with pytest.raises(TypeError, match="mu"):
        friction_half_angle("rubber")


def test_batch_broadcasting_matches_pairwise_loop_in_3d():
    rng = np.random.default_rng(0)
    p1, p2 = rng.normal(size=(2, 7, 5, 3))
    n1, n2 = unit(rng.normal(size=(2, 7, 5, 3)))
    half = np.radians(60.0)
    got = is_antipodal(p1, n1, p2, n2, half)
    assert got.shape == (7, 5) and got.dtype == bool
    for i in range(7):
        for j in range(5):
            d = p2[i, j] - p1[i, j]
            d /= np.linalg.norm(d)
            a1 = np.arccos(np.clip(d @ -n1[i, j], -1, 1))
            a2 = np.arccos(np.clip(-d @ -n2[i, j], -1, 1))
            assert got[i, j] == (a1 <= half and a2 <= half)
    # one contact point broadcast against many partners
    got = is_antipodal(np.zeros(3), [0, 0, -1.0], p2.reshape(-1, 3), n2.reshape(-1, 3), half)
    assert got.shape == (35,)
    ref = is_antipodal(np.zeros((35, 3)), np.tile([0, 0, -1.0], (35, 1)),
                       p2.reshape(-1, 3), n2.reshape(-1, 3), half)
    np.testing.assert_array_equal(got, ref)


def test_condition_is_symmetric_and_rigid_motion_invariant():
    rng = np.random.default_rng(1)
    p1, p2 = rng.normal(size=(2, 500, 3))
    n1, n2 = unit(rng.normal(size=(2, 500, 3)))
    half = np.radians(70.0)
    base = is_antipodal(p1, n1, p2, n2, half)
    np.testing.assert_array_equal(base, is_antipodal(p2, n2, p1, n1, half))
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    t = rng.normal(size=3)
    moved = is_antipodal(p1 @ q.T + t, n1 @ q.T, p2 @ q.T + t, n2 @ q.T, half)
    np.testing.assert_array_equal(base, moved)
    assert 0 < base.sum() < 500


def test_truncated_normal_cdf_matches_scipy():
    rng = np.random.default_rng(2)
    loc = rng.uniform(0, np.pi, 50)
    scale = rng.uniform(0.05, 1.0, 50)
    x = rng.uniform(-0.5, np.pi + 0.5, 50)
    ref = truncnorm.cdf(x, (0 - loc) / scale, (np.pi - loc) / scale, loc=loc, scale=scale)
    np.testing.assert_allclose(truncated_normal_cdf(x, loc, scale), ref, atol=1e-12)


def test_grasp_quality_hand_cases():
    half, sigma = np.radians(30.0), 0.1
    # squeeze line along both normals: both angles are 0, each factor ~1
    assert grasp_quality([0, 0], [-1, 0], [1, 0], [1, 0], half, sigma) > 0.999
    # both contacts exactly on the cone edge: each factor is F(mode) ~ 1/2
    p2 = [np.cos(half), np.sin(half)]
    g = grasp_quality([0, 0], [-1, 0], p2, [1, 0], half, sigma)
    assert g == pytest.approx(0.25, abs=0.01)
    # far outside the cone: close to zero
    assert grasp_quality([0, 0], [0, -1], [1, 0], [1, 0], half, sigma) < 1e-6
    with pytest.raises(ValueError, match="sigma"):
        grasp_quality([0, 0], [-1, 0], [1, 0], [1, 0], half, 0.0)
    with pytest.raises(ValueError, match="sigma"):
        grasp_quality([0, 0], [-1, 0], [1, 0], [1, 0], half, np.nan)


def test_grasp_quality_decreases_with_angle_and_is_consistent_with_antipodal():
    rng = np.random.default_rng(3)
    p1, p2 = rng.normal(size=(2, 2000, 2))
    n1, n2 = unit(rng.normal(size=(2, 2000, 2)))
    half, sigma = np.radians(25.0), 0.05
    g = grasp_quality(p1, n1, p2, n2, half, sigma)
    anti = is_antipodal(p1, n1, p2, n2, half)
    assert np.all((g >= 0) & (g <= 1))
    # an antipodal grasp has both factors >= 1/2, so g >= 1/4; non-antipodal has one factor < 1/2
    assert np.all(g[anti] >= 0.25 - 1e-9) and np.all(g[~anti] < 0.5)
    # rotating the tilt of one normal away from the line monotonically lowers GQ
    tilts = np.radians(np.linspace(0, 80, 30))
    n2s = np.stack([np.cos(tilts), np.sin(tilts)], axis=1)
    gs = grasp_quality(np.zeros(2), [-1, 0], [1, 0], n2s, half, 0.2)
    assert np.all(np.diff(gs) < 0)


def test_half_angle_broadcasts_over_the_batch():
    # one pair, tilted 30 degrees, against three cones
    p2 = [np.cos(np.pi / 6), np.sin(np.pi / 6)]
    got = is_antipodal([0, 0], [-1, 0], p2, [1, 0], np.radians([20.0, 29.0, 31.0]))
    assert got.tolist() == [False, False, True]
