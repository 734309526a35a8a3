"""2D grasp candidates: contacts on the boundary, reachability, labels and GQ ranking."""
import numpy as np
import pytest

from pptutor.geometry.antipodal import REGRASP_CONE_HALF_ANGLE, contact_angles, grasp_quality, is_antipodal
from pptutor.grasping.grasp2d import (
    Grasp2D, approach_clear, grasp_arrays, grasp_from_line, grasp_on_edges, label_grasps_2d, rank_grasps_2d,
    sample_grasps_2d)
from pptutor.objects.polygons2d import Polygon2D, polygon_set

RECT = Polygon2D(np.array([[-3, -1], [3, -1], [3, 1], [-3, 1]], float) * 0.01)
U = Polygon2D(np.array([[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]], float) * 0.01)


def boundary_distance(poly, p):
    a, b = poly.edges
    d = b - a
    t = np.clip(((p - a) * d).sum(1) / (d * d).sum(1), 0, 1)
    return np.linalg.norm(a + t[:, None] * d - p, axis=1).min()


@pytest.mark.parametrize("strategy", ["uniform", "along_normal"])
def test_candidates_lie_on_the_boundary_with_edge_normals(strategy):
    rng = np.random.default_rng(0)
    for obj in polygon_set("train", 10):
        for g in sample_grasps_2d(obj, 6, rng, strategy):
            for p, n in ((g.p1, g.n1), (g.p2, g.n2)):
                assert boundary_distance(obj, p) < 1e-9
                assert np.linalg.norm(n) == pytest.approx(1.0)
                # n is the outward normal of an edge through p
                assert any(np.allclose(n, en) for en in obj.edge_normals)
            assert approach_clear(obj, g.p1, g.p2) and g.strategy == strategy


def test_along_normal_without_spread_on_a_rectangle_is_always_antipodal():
    gs = sample_grasps_2d(RECT, 40, np.random.default_rng(1), "along_normal", spread=0.0)
    t1, t2 = contact_angles(*grasp_arrays(gs))
    assert np.allclose(t1, 0, atol=1e-9) and np.allclose(t2, 0, atol=1e-9)
    assert label_grasps_2d(gs, half_angle=0.0).all()
    assert label_grasps_2d(gs, REGRASP_CONE_HALF_ANGLE).all()


def test_approach_blocked_by_the_other_arm_of_a_u():
    # a horizontal line at y = 2 cm crosses both arms: the inner faces of the notch are hidden
    assert not approach_clear(U, [0.01, 0.02], [0.02, 0.02])
    assert approach_clear(U, [0.0, 0.02], [0.03, 0.02])
    assert not approach_clear(U, [0.0, 0.02], [0.01, 0.02])


def test_labels_and_ranking_use_the_geometry():
    rng = np.random.default_rng(2)
    obj = polygon_set("test", 1)[0]
    gs = sample_grasps_2d(obj, 30, rng, "uniform") + sample_grasps_2d(obj, 30, rng, "along_normal")
    half = np.arctan(0.4)                      # wide enough that this polygon has antipodal pairs
    labels = label_grasps_2d(gs, half)
    p1, n1, p2, n2 = grasp_arrays(gs)
    np.testing.assert_array_equal(labels, is_antipodal(p1, n1, p2, n2, half))
    ranked, gq = rank_grasps_2d(gs, half, sigma=0.1)
    assert np.all(np.diff(gq) <= 0) and len(ranked) == len(gs)
    best = ranked[0]
    assert gq[0] == pytest.approx(float(grasp_quality(best.p1, best.n1, best.p2, best.n2, half, 0.1)))
    # along-normal candidates are antipodal far more often than uniform ones
    assert labels[30:].mean() > labels[:30].mean()


def test_bad_arguments():
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="strategy"):
        sample_grasps_2d(RECT, 3, rng, "random")
    with pytest.raises(ValueError, match="n must"):
        sample_grasps_2d(RECT, -1, rng)
    with pytest.raises(TypeError, match="rng"):
        sample_grasps_2d(RECT, 3, None)
    with pytest.raises(ValueError, match="half_angle"):
        label_grasps_2d([], -0.1)
    # an int seed means default_rng(seed)
    a, b = sample_grasps_2d(RECT, 3, 5), sample_grasps_2d(RECT, 3, np.random.default_rng(5))
    assert all(np.array_equal(x.p1, y.p1) and np.array_equal(x.p2, y.p2) for x, y in zip(a, b))
    with pytest.raises(ValueError, match="spread"):
        sample_grasps_2d(RECT, 3, rng, "along_normal", spread=np.nan)
    with pytest.raises(ValueError, match="spread"):
        sample_grasps_2d(RECT, 3, rng, "along_normal", spread=-0.1)
    with pytest.raises(TypeError, match="obj"):
        sample_grasps_2d(RECT.vertices, 3, rng)
    with pytest.raises(ValueError, match="angle"):
        grasp_from_line(RECT, 0.01, np.nan)
    assert label_grasps_2d([], 0.5).shape == (0,)
    assert Grasp2D(np.zeros(2), np.array([0, -1.0]), np.array([0.03, 0.04]), np.array([0, 1.0])).width == pytest.approx(0.05)


def test_grasp_on_edges_of_a_rectangle():
    # RECT is 6 x 2 cm; edge 0 is the bottom (normal -y), edge 2 the top (normal +y)
    g = grasp_on_edges(RECT.vertices, (0, 0.5), (2, 0.25))
    np.testing.assert_allclose(g.p1, [0.0, -0.01], atol=1e-15)
    np.testing.assert_allclose(g.p2, [0.015, 0.01], atol=1e-15)
    np.testing.assert_allclose([g.n1, g.n2], [[0, -1], [0, 1]], atol=1e-15)
    assert g.width == pytest.approx(np.hypot(0.015, 0.02))
