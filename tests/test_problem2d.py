"""Tests for the 2D problem pictures (pptutor.viz.problem2d): the data drawn, not pixels."""
import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.patches import Wedge  # noqa: E402

from pptutor.geometry.polygon2d import polygon_centroid  # noqa: E402
from pptutor.grasping.grasp2d import grasp_on_edges  # noqa: E402
from pptutor.viz.problem2d import (  # noqa: E402
    BAD, GOOD, draw_cone, draw_feasibility_table, draw_grasp, draw_placement, draw_polygon, finish,
    grasp_legend)

SQUARE = np.array([[0.0, 0.0], [0.1, 0.0], [0.1, 0.1], [0.0, 0.1]])       # counter-clockwise
LEAN = np.array([[0.0, 0.0], [0.1, 0.0], [0.25, 0.1], [0.15, 0.1]])


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def _line_colors(ax):
    return [line.get_color() for line in ax.get_lines() if line.get_label() == "closing line"]


def test_cone_wedge_geometry():
    _, ax = plt.subplots()
    draw_cone(ax, [1.0, 2.0], [0.0, 1.0], np.deg2rad(30), length=0.5)
    (w,) = [p for p in ax.patches if isinstance(p, Wedge)]
    assert w.center == (1.0, 2.0) and w.r == 0.5
    # centred on the inward normal (-90 deg), 30 deg either side
    assert (w.theta1, w.theta2) == pytest.approx((-120.0, -60.0))


def test_opposite_faces_of_a_square_draw_an_antipodal_grasp():
    _, ax = plt.subplots()
    g = grasp_on_edges(SQUARE, (0, 0.5), (2, 0.5))
    assert draw_polygon(ax, SQUARE) is ax and draw_grasp(ax, g, np.arctan(0.3)) is ax
    assert _line_colors(ax) == [GOOD]
    cones = [p for p in ax.patches if p.get_label() == "friction cone"]
    assert {tuple(np.round(c.center, 9)) for c in cones} == {(0.05, 0.0), (0.05, 0.1)}
    body = [p for p in ax.patches if p.get_label() == "object"][0]
    np.testing.assert_allclose(body.get_xy()[:4], SQUARE)
    com = [line for line in ax.get_lines() if line.get_label() == "centre of mass"][0]
    np.testing.assert_allclose(np.ravel(com.get_xydata()), [0.05, 0.05])


def test_friction_decides_the_colour_of_a_slanted_grasp():
    # contacts (0.05, 0) and (0.07, 0.1) on opposite faces: the line leans by
    # atan(0.02/0.1) = 11.3 deg from the normals -> antipodal iff the half-angle >= 11.3 deg
    g = grasp_on_edges(SQUARE, (0, 0.5), (2, 0.3))
    for half_deg, colour in ((12.0, GOOD), (11.0, BAD)):
        _, ax = plt.subplots()
        draw_grasp(ax, g, np.radians(half_deg))
        assert _line_colors(ax) == [colour]
    _, ax = plt.subplots()
    draw_grasp(ax, g, color="tab:olive")                # no cone: no wedges, the given colour
    assert _line_colors(ax) == ["tab:olive"] and not ax.patches


def test_finish_labels_axes_in_centimetres_with_equal_aspect():
    _, ax = plt.subplots()
    draw_polygon(ax, SQUARE)
    finish(ax, SQUARE, margin=0.01, title="t")
    assert ax.get_xlabel() == "x (cm)" and ax.get_ylabel() == "y (cm)"
    assert ax.get_aspect() == 1.0 and ax.get_xlim() == pytest.approx((-0.01, 0.11))
    assert ax.xaxis.get_major_formatter()(0.05, 0) == "5"
    grasp_legend(ax)
    assert "not antipodal" in [t.get_text() for t in ax.get_legend().get_texts()]


def test_draw_placement_data():
    com = polygon_centroid(LEAN)
    _, ax = plt.subplots()
    assert draw_placement(ax, LEAN, com, [0.0, -1.0]) is ax
    assert ax.get_title().startswith("tips over")
    lines = {line.get_label(): line for line in ax.get_lines()}
    drop = lines["gravity through com"]
    np.testing.assert_allclose(drop.get_xdata(), [0.125, 0.125])
    assert drop.get_ydata()[1] == 0.0 and drop.get_color() == BAD
    np.testing.assert_allclose(lines["support face"].get_xdata(), [0.0, 0.1])
    assert ax.get_ylabel() == "height (cm)" and ax.get_aspect() == 1.0
    _, ax = plt.subplots()
    assert draw_placement(ax, SQUARE, [0.05, 0.05], [0.0, -1.0]).get_title() == "stable: margin +5.0 cm"


def test_feasibility_table_picture_shows_the_table_and_the_plan():
    table = np.array([[True, True, False], [False, True, True]])
    _, ax = plt.subplots()
    draw_feasibility_table(ax, table, ["g0", "g1"], ["a", "b", "c"], plan=[(0, 1), (1, 2)], start=0)
    np.testing.assert_array_equal(ax.images[0].get_array(), table)
    steps = [line for line in ax.get_lines() if line.get_label().startswith("step")]
    assert [(list(s.get_xdata()), list(s.get_ydata())) for s in steps] == [([0, 1], [0, 0]),
                                                                           ([1, 2], [1, 1])]
    for s in steps:                                     # every ringed cell is feasible
        for x, y in zip(s.get_xdata(), s.get_ydata()):
            assert table[y, x]
    assert [t.get_text() for t in ax.get_yticklabels()] == ["g0", "g1"]
    assert ax.get_xlabel() == "placement" and ax.get_legend() is not None
    with pytest.raises(ValueError, match="table"):
        draw_feasibility_table(ax, table.astype(int), ["g0", "g1"], ["a", "b", "c"])
    with pytest.raises(ValueError, match="start"):
        draw_feasibility_table(ax, table, ["g0", "g1"], ["a", "b", "c"], plan=[(0, 1)])
    with pytest.raises(ValueError, match="plan"):
        draw_feasibility_table(ax, table, ["g0", "g1"], ["a", "b", "c"], plan=[(2, 1)], start=0)
    with pytest.raises(ValueError, match="start"):
        draw_feasibility_table(ax, table, ["g0", "g1"], ["a", "b", "c"], plan=[(0, 1)], start=3)


def test_bad_inputs_name_the_argument():
    _, ax = plt.subplots()
    with pytest.raises(ValueError, match="half_angle"):
        draw_cone(ax, [0, 0], [0, 1], 2.0)
    with pytest.raises(ValueError, match="shape"):
        draw_polygon(ax, np.zeros((2, 2)))
    with pytest.raises(ValueError, match="normal"):
        draw_placement(ax, SQUARE, [0.05, 0.05], [1.0, 1.0])
