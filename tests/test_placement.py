"""Stable placements via the convex hull (Def 2.5) against hand-worked geometry."""
import numpy as np
import pytest
from scipy.spatial import Delaunay

from pptutor.geometry.placement import hull_faces, stable_placements, support_margin

BOX = np.array([[x, y, z] for x in (-1, 1) for y in (-2, 2) for z in (-3, 3)], float) * 0.01


def as_set(normals):
    return {tuple(np.round(n).astype(int)) for n in normals}


def test_box_has_six_stable_faces_when_com_is_central():
    normals = stable_placements(BOX, com=np.zeros(3))
    assert len(normals) == 6                                   # faces, not hull triangles
    assert as_set(normals) == {(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)}
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0)


def test_shifting_com_past_a_face_edge_makes_the_face_unstable():
    # the -z face spans x in [-0.01, 0.01]; moving the com to x = 0.0099 keeps it inside,
    # but a slanted object whose com sits beyond the face edge is not stable on it
    assert (0, 0, -1) in as_set(stable_placements(BOX, com=np.array([0.0099, 0.0, 0.0])))
    # a wedge: bottom face x in [0, 1], top vertex above x = 3 -> com x = 4/3 > 1
    wedge = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0],
                      [3, 0, 1], [3, 1, 1]], float)
    com = wedge.mean(axis=0)                                    # x = 4/3, outside [0, 1]
    got = stable_placements(wedge, com)
    assert not np.any(np.all(np.isclose(got, [0, 0, -1]), axis=1))
    # the other four faces (two sides, the lower and the upper slant) hold it
    assert len(hull_faces(wedge)) == 5 and len(got) == 4


def test_polygon_edges_2d_square_and_off_centre_com():
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5]], float)   # an interior point too
    assert as_set(stable_placements(square, [0.5, 0.5])) == {(1, 0), (-1, 0), (0, 1), (0, -1)}
    # com at x = 0.9: still inside every edge's span except none -> all four stable
    assert len(stable_placements(square, [0.9, 0.2])) == 4
    # com exactly above a corner's projection is on the border of the bottom edge: not strict
    tri = np.array([[0, 0], [2, 0], [0, 2]], float)
    # right triangle: com (2/3, 2/3). Hypotenuse normal (1,1)/sqrt2 projects inside -> stable;
    # bottom and left edges: projection x = 2/3 in (0, 2) -> stable
    assert len(stable_placements(tri, tri.mean(axis=0))) == 3
    # an obtuse triangle tips off its short sides
    obtuse = np.array([[0, 0], [10, 0], [9, 1]], float)
    got = stable_placements(obtuse, obtuse.mean(axis=0))
    # com (19/3, 1/3): only the long bottom edge (normal (0, -1)) and the long top edge hold it
    assert (0, -1) in as_set(got) and len(got) == 2


def test_collinear_edges_merge_in_2d_and_coplanar_triangles_in_3d():
    # a square with extra points on its edges still has 4 faces
    pts = np.array([[0, 0], [0.5, 0], [1, 0], [1, 0.3], [1, 1], [0, 1]], float)
    assert len(hull_faces(pts)) == 4
    faces = hull_faces(BOX)
    assert len(faces) == 6 and all(len(f.vertices) == 4 for f in faces)


def test_com_outside_hull_raises():
    with pytest.raises(ValueError, match="com"):
        stable_placements(BOX, com=np.array([0.0, 0.0, 0.5]))
    with pytest.raises(ValueError, match="com"):
        stable_placements(BOX, com=np.zeros(2))
    with pytest.raises(ValueError, match="vertices"):
        stable_placements(np.zeros((5, 4)), com=np.zeros(4))
    with pytest.raises(TypeError, match="com"):
        stable_placements(BOX, com="centre")
    with pytest.raises(ValueError, match="com"):
        stable_placements(BOX, com=[np.nan, 0.0, 0.0])
    with pytest.raises(ValueError, match="degenerate"):
        stable_placements(np.array([[0, 0], [1, 1], [2, 2]], float), com=[1, 1])


def test_random_convex_polygons_agree_with_an_independent_rule():
    # independent rule in 2D: an edge (a, b) is stable iff the com's projection
    # parameter t on the segment lies strictly in (0, 1)
    rng = np.random.default_rng(0)
    for _ in range(50):
        ang = np.sort(rng.uniform(0, 2 * np.pi, rng.integers(3, 9)))
        r = rng.uniform(0.5, 1.5, ang.size)
        poly = np.stack([r * np.cos(ang), r * np.sin(ang)], axis=1)
        com = poly.mean(axis=0) * 0.3
        try:
            got = stable_placements(poly, com)
        except ValueError:
            continue
        expected = set()
        for f in hull_faces(poly):
            a, b = poly[f.vertices[0]], poly[f.vertices[-1]]
            t = (com - a) @ (b - a) / ((b - a) @ (b - a))
            if 1e-9 < t < 1 - 1e-9:
                expected.add(tuple(np.round(f.normal, 9)))
        assert {tuple(np.round(n, 9)) for n in got} == expected


def test_margin_is_distance_to_face_border():
    f = next(f for f in hull_faces(BOX) if np.allclose(f.normal, [0, 0, -1]))
    # com projection at (0.004, 0.0): nearest border is x = 0.01 at 0.006 m
    assert support_margin(BOX, [0.004, 0.0, 0.0], f) == pytest.approx(0.006)
    # 2D: a 4 x 2 cm rectangle with com (0.03, 0.005). Bottom and top edges span x in [0, 0.04]:
    # margin 0.01 (to x = 0.04); the sides span y in [0, 0.02]: margin 0.005 (to y = 0)
    rect = np.array([[0, 0], [0.04, 0], [0.04, 0.02], [0, 0.02]], float)
    got = {tuple(np.round(f.normal).astype(int)): support_margin(rect, [0.03, 0.005], f) for f in hull_faces(rect)}
    assert got == pytest.approx({(0, -1): 0.01, (0, 1): 0.01, (1, 0): 0.005, (-1, 0): 0.005})
    # a com beyond the end of the bottom edge's span has a negative margin (the hull is wider)
    tri = np.array([[0, 0], [0.02, 0], [0.05, 0.01]], float)
    bottom = next(f for f in hull_faces(tri) if np.allclose(f.normal, [0, -1]))
    assert support_margin(tri, [0.03, 0.005], bottom) == pytest.approx(-0.01)


def test_3d_result_is_rotation_equivariant_and_faces_hold_the_com_inside():
    rng = np.random.default_rng(4)
    for _ in range(10):
        pts = rng.normal(size=(25, 3)) * [0.03, 0.02, 0.01]
        com = pts.mean(axis=0) + rng.normal(size=3) * 0.002
        got = stable_placements(pts, com)
        q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        turned = stable_placements(pts @ q.T, com @ q.T)
        assert len(got) == len(turned) >= 1
        assert all(np.min(np.linalg.norm(turned - n @ q.T, axis=1)) < 1e-9 for n in got)
        # independent check: Def 2.5 by point location in each face's own plane coordinates
        # (SVD basis, Delaunay triangulation), for every hull face, stable or not
        for f in hull_faces(pts):
            face_pts = pts[list(f.vertices)]
            centre = face_pts.mean(axis=0)
            basis = np.linalg.svd(face_pts - centre)[2][:2]
            proj = com - (f.normal @ com + f.offset) * f.normal
            inside = Delaunay((face_pts - centre) @ basis.T).find_simplex((proj - centre) @ basis.T) >= 0
            listed = any(np.allclose(f.normal, n) for n in got)
            assert listed == bool(inside)
