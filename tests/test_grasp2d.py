"""2D grasp candidates: contacts on the boundary, reachability, labels and GQ ranking."""
import numpy as np
import pytest

from pptutor.geometry.antipodal import contact_angles, friction_half_angle, grasp_quality, is_antipodal
from pptutor.grasping.grasp2d import (
    Grasp2D, approach_clear, grasp_arrays, grasp_from_line, label_grasps, rank_grasps, sample_grasps)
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
        for g in sample_grasps(obj, 6, rng, strategy):
            for p, n in ((g.p1, g.n1), (g.p2, g.n2)):
                assert boundary_distance(obj, p) < 1e-9
                assert np.linalg.norm(n) == pytest.approx(1.0)
                # n is the outward normal of an edge through p
                assert any(np.allclose(n, en) for en in obj.edge_normals)
            assert approach_clear(obj, g.p1, g.p2) and g.strategy == strategy


def test_along_normal_without_spread_on_a_rectangle_is_always_antipodal():
    gs = sample_grasps(RECT, 40, np.random.default_rng(1), "along_normal", spread=0.0)
    t1, t2 = contact_angles(*grasp_arrays(gs))
    assert np.allclose(t1, 0, atol=1e-9) and np.allclose(t2, 0, atol=1e-9)
    assert label_grasps(gs, mu=0.0).all()


def test_approach_blocked_by_the_other_arm_of_a_u():
    # a horizontal line at y = 2 cm crosses both arms: the inner faces of the notch are hidden
    assert not approach_clear(U, [0.01, 0.02], [0.02, 0.02])
    assert approach_clear(U, [0.0, 0.02], [0.03, 0.02])
    assert not approach_clear(U, [0.0, 0.02], [0.01, 0.02])


def test_labels_and_ranking_use_the_geometry():
    rng = np.random.default_rng(2)
    obj = polygon_set("test", 1)[0]
    gs = sample_grasps(obj, 30, rng, "uniform") + sample_grasps(obj, 30, rng, "along_normal")
    labels = label_grasps(gs, 0.4)
    p1, n1, p2, n2 = grasp_arrays(gs)
    np.testing.assert_array_equal(labels, is_antipodal(p1, n1, p2, n2, friction_half_angle(0.4)))
    ranked, gq = rank_grasps(gs, 0.4, sigma=0.1)
    assert np.all(np.diff(gq) <= 0) and len(ranked) == len(gs)
    best = ranked[0]
    assert gq[0] == pytest.approx(float(grasp_quality(best.p1, best.n1, best.p2, best.n2,
                                                      friction_half_angle(0.4), 0.1)))
    # along-normal candidates are antipodal far more often than uniform ones
    assert labels[30:].mean() > labels[:30].mean()


def test_bad_arguments():
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="strategy"):
        sample_grasps(RECT, 3, rng, "random")
    with pytest.raises(ValueError, match="n must"):
        sample_grasps(RECT, -1, rng)
    with pytest.raises(TypeError, match="rng"):
        sample_grasps(RECT, 3, 0)
    with pytest.raises(ValueError, match="spread"):
        sample_grasps(RECT, 3, rng, "along_normal", spread=np.nan)
    with pytest.raises(ValueError, match="spread"):
        sample_grasps(RECT, 3, rng, "along_normal", spread=-0.1)
    with pytest.raises(TypeError, match="obj"):
        sample_grasps(RECT.vertices, 3, rng)
    with pytest.raises(ValueError, match="angle"):
        grasp_from_line(RECT, 0.01, np.nan)
    assert label_grasps([], 0.5).shape == (0,)
    assert Grasp2D(np.zeros(2), np.array([0, -1.0]), np.array([0.03, 0.04]), np.array([0, 1.0])).width == pytest.approx(0.05)
