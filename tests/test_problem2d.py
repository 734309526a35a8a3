"""Tests for the 2D problem pictures (pptutor.viz.problem2d): the data drawn, not pixels."""
import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.patches import Polygon as PolygonPatch  # noqa: E402

from pptutor.geometry.placement import stable_placements  # noqa: E402
from pptutor.viz.problem2d import (  # noqa: E402
    BAD, GOOD, contact_on_edge, draw_grasp, draw_placement, friction_cone_triangle,
    hull_face_normals, polygon_centroid, rest_on_face, signed_area)

SQUARE = np.array([[0.0, 0.0], [0.1, 0.0], [0.1, 0.1], [0.0, 0.1]])       # counter-clockwise
# leaning parallelogram: its bottom edge x in [0, 0.1], centroid at x = 0.125
LEAN = np.array([[0.0, 0.0], [0.1, 0.0], [0.25, 0.1], [0.15, 0.1]])


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def test_area_and_centroid_by_hand():
    assert signed_area(SQUARE) == pytest.approx(0.01)
    assert signed_area(SQUARE[::-1]) == pytest.approx(-0.01)
    np.testing.assert_allclose(polygon_centroid(SQUARE[::-1]), [0.05, 0.05])
    np.testing.assert_allclose(polygon_centroid(LEAN), [0.125, 0.05])
    # L-shape: 2x1 bar plus 1x1 on top at the left -> centroid ((2*1 + 0.5*1)/3, (0.5*2 + 1.5)/3)
    L = np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], dtype=float)
    np.testing.assert_allclose(polygon_centroid(L), [2.5 / 3, 2.5 / 3])


@pytest.mark.parametrize("order", [1, -1])
def test_contact_normal_points_outward_in_either_winding(order):
    v = SQUARE[::order]
    centre = v.mean(axis=0)
    for e in range(4):
        p, n = contact_on_edge(v, e, 0.25)
        assert np.hypot(*n) == pytest.approx(1.0)
        assert np.dot(p - centre, n) > 0                 # outward
        a, b = v[e], v[(e + 1) % 4]
        np.testing.assert_allclose(p, a + 0.25 * (b - a))
        assert np.dot(n, b - a) == pytest.approx(0.0, abs=1e-12)


def test_cone_triangle_geometry():
    p, n, half = np.array([1.0, 2.0]), np.array([0.0, 1.0]), np.deg2rad(30)
    tri = friction_cone_triangle(p, n, half, 0.5)
    np.testing.assert_allclose(tri[0], p)
    for leg in tri[1:]:
        d = leg - p
        assert np.hypot(*d) == pytest.approx(0.5)
        assert np.arccos(np.dot(d, -n) / 0.5) == pytest.approx(half)
    # the two legs are mirror images about the inward normal
    np.testing.assert_allclose(tri[1] + tri[2] - 2 * p, 2 * 0.5 * np.cos(half) * -n, atol=1e-12)


def _line_colors(fig):
    return [line.get_color() for line in fig.axes[0].get_lines() if line.get_label() == "contact line"]


def test_opposite_faces_of_a_square_draw_an_antipodal_grasp():
    fig = draw_grasp(SQUARE, ((0, 0.5), (2, 0.5)), mu=0.3)
    ax = fig.axes[0]
    assert ax.get_title().startswith("antipodal")
    assert _line_colors(fig) == [GOOD]
    cones = [p for p in ax.patches if p.get_label() == "friction cone"]
    assert len(cones) == 2
    apexes = {tuple(np.round(c.get_xy()[0], 9)) for c in cones}
    assert apexes == {(0.05, 0.0), (0.05, 0.1)}
    body = [p for p in ax.patches if p.get_label() == "object"][0]
    np.testing.assert_allclose(body.get_xy()[:4], SQUARE)


def test_adjacent_faces_of_a_square_are_not_antipodal():
    fig = draw_grasp(SQUARE, ((0, 0.5), (1, 0.5)), mu=0.3)
    assert fig.axes[0].get_title().startswith("not antipodal")
    assert _line_colors(fig) == [BAD]


def test_friction_decides_a_slanted_grasp():
    # contacts (0.05, 0) and (0.07, 0.1) on opposite faces: the line leans by
    # atan(0.02/0.1) = 11.3 deg from the normals -> antipodal iff atan(mu) >= 11.3 deg.
    grasp = ((0, 0.5), (2, 0.3))
    assert draw_grasp(SQUARE, grasp, mu=0.25).axes[0].get_title().startswith("antipodal")
    assert draw_grasp(SQUARE, grasp, mu=0.15).axes[0].get_title().startswith("not antipodal")


def test_draw_into_given_axes_returns_its_figure():
    fig, axes = plt.subplots(1, 2)
    assert draw_grasp(SQUARE, ((0, 0.5), (2, 0.5)), 0.5, ax=axes[0]) is fig
    assert draw_placement(SQUARE, [0.05, 0.05], [0.0, -1.0], ax=axes[1]) is fig


def test_leaning_parallelogram_tips_off_its_bottom_but_not_its_side():
    com = polygon_centroid(LEAN)
    bottom = rest_on_face(LEAN, com, [0.0, -1.0])
    assert bottom.support == pytest.approx((0.0, 0.1))
    assert bottom.com[0] == pytest.approx(0.125) and not bottom.stable
    normals = hull_face_normals(LEAN)
    side = normals[np.argmax(normals[:, 0])]            # the long right side
    assert rest_on_face(LEAN, com, side).stable


def test_resting_pose_puts_the_face_on_the_table_and_keeps_the_shape():
    rng = np.random.default_rng(3)
    pts = rng.normal(size=(9, 2))
    com = pts.mean(axis=0)
    for n in hull_face_normals(pts):
        pose = rest_on_face(pts, com, n)
        assert pose.vertices[:, 1].min() == pytest.approx(0.0, abs=1e-12)
        assert pose.support[1] - pose.support[0] > 0
        # rigid motion: pairwise distances and the com's distance to every point survive
        d0 = np.linalg.norm(pts[:, None] - pts[None], axis=-1)
        d1 = np.linalg.norm(pose.vertices[:, None] - pose.vertices[None], axis=-1)
        np.testing.assert_allclose(d1, d0, atol=1e-12)
        np.testing.assert_allclose(np.linalg.norm(pose.vertices - pose.com, axis=1),
                                   np.linalg.norm(pts - com, axis=1), atol=1e-12)


@pytest.mark.parametrize("seed", range(25))
def test_stability_agrees_with_the_library(seed):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-1, 1, size=(rng.integers(3, 12), 2)) * rng.uniform(0.02, 0.2)
    w = rng.dirichlet(np.ones(len(pts)))
    com = w @ pts                                       # a random interior point
    lib = stable_placements(pts, com)
    for n in hull_face_normals(pts):
        pose = rest_on_face(pts, com, n)
        in_lib = bool(len(lib)) and bool(np.any(np.abs(lib @ n - 1) < 1e-9))
        assert pose.stable == in_lib
    for n in lib:                                       # the library's normals are accepted too
        assert rest_on_face(pts, com, n).stable


def test_draw_placement_data():
    com = polygon_centroid(LEAN)
    ax = draw_placement(LEAN, com, [0.0, -1.0]).axes[0]
    assert ax.get_title() == "tips over"
    lines = {line.get_label(): line for line in ax.get_lines()}
    drop = lines["gravity through com"]
    np.testing.assert_allclose(drop.get_xdata(), [0.125, 0.125])
    assert drop.get_ydata()[1] == 0.0 and drop.get_color() == BAD
    np.testing.assert_allclose(lines["support face"].get_xdata(), [0.0, 0.1])
    assert draw_placement(SQUARE, [0.05, 0.05], [0.0, -1.0]).axes[0].get_title() == "stable"


def test_bad_inputs_name_the_argument():
    with pytest.raises(ValueError, match="vertices"):
        contact_on_edge(np.zeros((2, 2)), 0, 0.5)
    with pytest.raises(ValueError, match="edge"):
        contact_on_edge(SQUARE, 4, 0.5)
    with pytest.raises(ValueError, match="t must"):
        contact_on_edge(SQUARE, 0, 1.5)
    with pytest.raises(ValueError, match="half_angle"):
        friction_cone_triangle([0, 0], [0, 1], 2.0, 1.0)
    with pytest.raises(ValueError, match="normal"):
        friction_cone_triangle([0, 0], [0, 2], 0.1, 1.0)
    with pytest.raises(ValueError, match="mu"):
        draw_grasp(SQUARE, ((0, 0.5), (2, 0.5)), mu=-1)
    with pytest.raises(ValueError, match="contacts"):
        draw_grasp(SQUARE, ((0, 0.5),), mu=0.5)
    with pytest.raises(ValueError, match="normal"):
        rest_on_face(SQUARE, [0.05, 0.05], [1.0, 1.0])
    with pytest.raises(ValueError, match="com"):
        rest_on_face(SQUARE, [np.nan, 0.05], [0.0, -1.0])
    with pytest.raises(ValueError, match="point"):
        friction_cone_triangle([np.nan, 0], [0, 1], 0.1, 1.0)
    with pytest.raises(ValueError, match="vertices"):
        hull_face_normals([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])       # a segment has no faces


def test_feasibility_table_picture_shows_the_table_and_the_plan():
    from pptutor.viz.problem2d import draw_feasibility_table
    table = np.array([[True, True, False], [False, True, True]])
    fig = draw_feasibility_table(table, ["g0", "g1"], ["a", "b", "c"], plan=[(0, 1), (1, 2)],
                                 start=0)
    ax = fig.axes[0]
    np.testing.assert_array_equal(ax.images[0].get_array(), table)
    steps = [line for line in ax.get_lines() if line.get_label().startswith("step")]
    assert [(list(s.get_xdata()), list(s.get_ydata())) for s in steps] == [([0, 1], [0, 0]),
                                                                           ([1, 2], [1, 1])]
    # every ringed cell is feasible
    for s in steps:
        for x, y in zip(s.get_xdata(), s.get_ydata()):
            assert table[y, x]
    assert [t.get_text() for t in ax.get_yticklabels()] == ["g0", "g1"]
    with pytest.raises(ValueError, match="table"):
        draw_feasibility_table(table.astype(int), ["g0", "g1"], ["a", "b", "c"])
    with pytest.raises(ValueError, match="start"):
        draw_feasibility_table(table, ["g0", "g1"], ["a", "b", "c"], plan=[(0, 1)])
    with pytest.raises(ValueError, match="plan"):
        draw_feasibility_table(table, ["g0", "g1"], ["a", "b", "c"], plan=[(2, 1)], start=0)
    with pytest.raises(ValueError, match="start"):
        draw_feasibility_table(table, ["g0", "g1"], ["a", "b", "c"], plan=[(0, 1)], start=3)
