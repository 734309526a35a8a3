"""2D polygon geometry (pptutor.geometry.polygon2d) against hand-worked shapes and the stability test."""
import numpy as np
import pytest

from pptutor.geometry.placement import stable_placements
from pptutor.geometry.polygon2d import (
    contact_on_edge, edge_normals, face_down_angle, hull_face_normals, polygon_area_centroid,
    polygon_centroid, rest_on_face, resting_faces, rotate_2d, rotation_2d, signed_area, triangulate)

SQUARE = np.array([[0.0, 0.0], [0.1, 0.0], [0.1, 0.1], [0.0, 0.1]])       # counter-clockwise
# leaning parallelogram: its bottom edge x in [0, 0.1], centroid at x = 0.125
LEAN = np.array([[0.0, 0.0], [0.1, 0.0], [0.25, 0.1], [0.15, 0.1]])
# U shape (non-convex), 1 cm cells, opening upwards
U = np.array([[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]], float) * 0.01


def test_area_and_centroid_by_hand():
    assert signed_area(SQUARE) == pytest.approx(0.01)
    assert signed_area(SQUARE[::-1]) == pytest.approx(-0.01)
    np.testing.assert_allclose(polygon_centroid(SQUARE[::-1]), [0.05, 0.05])
    np.testing.assert_allclose(polygon_centroid(LEAN), [0.125, 0.05])
    # L-shape: 2x1 bar plus 1x1 on top at the left -> centroid ((2*1 + 0.5*1)/3, (0.5*2 + 1.5)/3)
    L = np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], dtype=float)
    np.testing.assert_allclose(polygon_centroid(L), [2.5 / 3, 2.5 / 3])
    area, c = polygon_area_centroid(U)
    assert area == pytest.approx(7e-4)                 # 9 cells minus the 2-cell notch
    # bottom bar (3 cells at y = 0.5 cm) and two arms (2 cells each at y = 2 cm)
    assert c == pytest.approx([0.015, 0.095 / 7])
    with pytest.raises(ValueError, match="no area"):
        polygon_area_centroid([[0, 0], [1, 1], [2, 2]])


@pytest.mark.parametrize("order", [1, -1])
def test_edge_normals_and_contacts_point_outward_in_either_winding(order):
    v = SQUARE[::order]
    centre = v.mean(axis=0)
    n = edge_normals(v)
    for e in range(4):
        p, ne = contact_on_edge(v, e, 0.25)
        np.testing.assert_allclose(ne, n[e])
        assert np.hypot(*ne) == pytest.approx(1.0)
        assert np.dot(p - centre, ne) > 0                 # outward
        a, b = v[e], v[(e + 1) % 4]
        np.testing.assert_allclose(p, a + 0.25 * (b - a))
        assert np.dot(ne, b - a) == pytest.approx(0.0, abs=1e-12)


def test_hull_normals_skip_the_notch_and_start_pointing_down():
    n = hull_face_normals(U)                            # the U's hull is its 3 x 3 cm square
    np.testing.assert_allclose(n, [[0, -1], [1, 0], [0, 1], [-1, 0]], atol=1e-12)
    with pytest.raises(ValueError, match="vertices"):
        hull_face_normals([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])       # a segment has no faces


def test_rotations_and_face_down_angle():
    np.testing.assert_allclose(rotation_2d(np.pi / 2) @ [1.0, 0.0], [0.0, 1.0], atol=1e-15)
    np.testing.assert_allclose(rotate_2d([[1.0, 0.0], [0.0, 2.0]], np.pi / 2), [[0, 1], [-2, 0]], atol=1e-15)
    for n in ([1.0, 0.0], [0.0, 1.0], [np.cos(2.0), np.sin(2.0)]):
        np.testing.assert_allclose(rotation_2d(face_down_angle(n)) @ n, [0, -1], atol=1e-12)
    with pytest.raises(ValueError, match="normal"):
        face_down_angle([0.0, 2.0])


def test_leaning_parallelogram_tips_off_its_bottom_but_not_its_side():
    com = polygon_centroid(LEAN)
    bottom = rest_on_face(LEAN, com, [0.0, -1.0])
    assert bottom.support == pytest.approx((0.0, 0.1))
    assert bottom.com[0] == pytest.approx(0.125) and not bottom.stable
    assert bottom.margin == pytest.approx(-0.025)       # the com is 2.5 cm beyond the support's end
    normals = hull_face_normals(LEAN)
    side = normals[np.argmax(normals[:, 0])]            # the long right side
    assert rest_on_face(LEAN, com, side).stable


def test_resting_pose_puts_the_face_on_the_table_and_keeps_the_shape():
    rng = np.random.default_rng(3)
    pts = rng.normal(size=(9, 2))
    com = pts.mean(axis=0)
    for pose in resting_faces(pts, com):
        assert pose.vertices[:, 1].min() == pytest.approx(0.0, abs=1e-12)
        assert pose.support[1] - pose.support[0] > 0
        # rigid motion: pairwise distances and the com's distance to every point survive
        d0 = np.linalg.norm(pts[:, None] - pts[None], axis=-1)
        d1 = np.linalg.norm(pose.vertices[:, None] - pose.vertices[None], axis=-1)
        np.testing.assert_allclose(d1, d0, atol=1e-12)
        np.testing.assert_allclose(np.linalg.norm(pose.vertices - pose.com, axis=1),
                                   np.linalg.norm(pts - com, axis=1), atol=1e-12)
        # margin: distance from the com's vertical to the nearer end of the support, by hand
        lo, hi = pose.support
        assert pose.margin == pytest.approx(min(pose.com[0] - lo, hi - pose.com[0]), abs=1e-12)


@pytest.mark.parametrize("seed", range(25))
def test_stability_agrees_with_stable_placements(seed):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-1, 1, size=(rng.integers(3, 12), 2)) * rng.uniform(0.02, 0.2)
    com = rng.dirichlet(np.ones(len(pts))) @ pts        # a random interior point
    lib = stable_placements(pts, com)
    for pose in resting_faces(pts, com):
        in_lib = bool(len(lib)) and bool(np.any(np.abs(lib @ pose.normal - 1) < 1e-9))
        assert pose.stable == in_lib
        assert pose.stable == (pose.support[0] < pose.com[0] < pose.support[1]) or abs(pose.margin) < 1e-9


def test_triangulation_covers_the_u_exactly():
    tris = triangulate(U)
    assert len(tris) == len(U) - 2
    assert sum(abs(polygon_area_centroid(t)[0]) for t in tris) == pytest.approx(7e-4, rel=1e-12)
    with pytest.raises(ValueError, match="counter-clockwise"):
        triangulate(U[::-1])


def test_bad_inputs_name_the_argument():
    with pytest.raises(ValueError, match="vertices"):
        contact_on_edge(np.zeros((2, 2)), 0, 0.5)
    with pytest.raises(ValueError, match="edge"):
        contact_on_edge(SQUARE, 4, 0.5)
    with pytest.raises(ValueError, match="t must"):
        contact_on_edge(SQUARE, 0, 1.5)
    with pytest.raises(ValueError, match="normal"):
        rest_on_face(SQUARE, [0.05, 0.05], [1.0, 1.0])
    with pytest.raises(ValueError, match="com"):
        rest_on_face(SQUARE, [np.nan, 0.05], [0.0, -1.0])
    with pytest.raises(ValueError, match="zero-length"):
        edge_normals([[0, 0], [1, 0], [1, 0], [0, 1]])
    with pytest.raises(TypeError, match="vertices"):
        signed_area("square")
