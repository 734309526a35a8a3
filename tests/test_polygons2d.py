"""Procedural 2D objects: determinism, split, geometry helpers against hand-worked shapes."""
import numpy as np
import pytest
from scipy.spatial import ConvexHull

from pptutor.geometry.polygon2d import polygon_area_centroid, triangulate
from pptutor.objects.polygons2d import DIAMETER_RANGE, TEST_SEEDS, Polygon2D, novel_polygon, polygon_set, split_of

SQUARE = Polygon2D(np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], float) * 0.02)
# a U shape (non-convex), opening upwards
U = Polygon2D(np.array([[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]], float) * 0.01)


def test_area_and_centroid_hand_cases():
    area, c = polygon_area_centroid(SQUARE.vertices)
    assert area == pytest.approx(0.04 ** 2) and np.allclose(c, 0)
    area, c = polygon_area_centroid(U.vertices)
    assert area == pytest.approx(7e-4)                 # 9 cells minus the 2-cell notch, 1 cm^2 each
    # centroid: bottom bar (3 cells, y=0.5) and two arms (2 cells each, y=2) -> y = (1.5+8)/7 cm
    assert c == pytest.approx([0.015, 0.095 / 7])
    assert Polygon2D(SQUARE.vertices[::-1]).area > 0  # clockwise input is reoriented


def test_generation_is_deterministic_varied_and_sized():
    a, b = novel_polygon(7), novel_polygon(7)
    np.testing.assert_array_equal(a.vertices, b.vertices)
    assert not np.array_equal(novel_polygon(8).vertices, a.vertices)
    shapes = polygon_set("test", 60)
    assert all(s.seed in TEST_SEEDS for s in shapes)
    assert all(DIAMETER_RANGE[0] - 1e-9 <= s.diameter <= DIAMETER_RANGE[1] + 1e-9 for s in shapes)
    assert all(np.allclose(s.com, 0, atol=1e-12) for s in shapes)
    kinds = {s.convex for s in shapes}
    assert kinds == {True, False}                      # both convex and non-convex shapes appear
    for s in shapes:                                   # the convex flag is true geometry
        hull_area = abs(polygon_area_centroid(s.vertices[ConvexHull(s.vertices).vertices])[0])
        assert (abs(hull_area - s.area) < 1e-12) == s.convex


def test_split_by_seed_range():
    assert split_of(0) == "train" and split_of(99_999) == "train" and split_of(100_000) == "test"
    with pytest.raises(ValueError, match="seed"):
        split_of(-1)
    with pytest.raises(TypeError, match="seed"):
        novel_polygon(1.5)
    with pytest.raises(ValueError, match="split"):
        polygon_set("val", 3)
    with pytest.raises(TypeError, match="n must"):
        polygon_set("train", 2.5)
    with pytest.raises(ValueError, match="finite"):
        Polygon2D(np.array([[0.0, 0.0], [0.01, np.nan], [0.0, 0.01]]))
    with pytest.raises(ValueError, match="start"):
        polygon_set("test", 3, start=99_999)
    v = np.array([[0.0, 0.0], [0.01, 0.0], [0.0, 0.01]])
    Polygon2D(v)
    assert v.flags.writeable                       # the caller's array is copied, not frozen
    with pytest.raises(ValueError, match="s must"):
        SQUARE.boundary_point(np.nan)


def test_triangulation_covers_the_polygon_exactly():
    for shape in [U] + polygon_set("train", 30):
        tris = triangulate(shape.vertices)
        assert len(tris) == len(shape.vertices) - 2
        assert sum(abs(polygon_area_centroid(t)[0]) for t in tris) == pytest.approx(shape.area, rel=1e-12)


def test_boundary_points_normals_and_line_hits():
    # arc length 0.01 from vertex 0 of the square lies on the bottom edge, normal -y
    p, n, e = SQUARE.boundary_point(0.01)
    assert np.allclose(p, [-0.01, -0.02]) and np.allclose(n, [0, -1]) and e == 0
    # a horizontal line at y = 2 cm through the U crosses its boundary 4 times
    t, edges = U.line_hits([-0.01, 0.02], [1.0, 0.0])
    assert np.allclose(t, [0.01, 0.02, 0.03, 0.04])
    assert U.contains([[0.005, 0.02], [0.015, 0.02], [0.015, 0.005]]).tolist() == [True, False, True]
