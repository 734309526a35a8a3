"""Chapter 04 explorer logic and drawings, without a browser."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from scipy.stats import norm  # noqa: E402

from pptutor.objects.polygons2d import Polygon2D  # noqa: E402
from pptutor.sim.world2d import simulate_grasp  # noqa: E402
from pptutor.viz.antipodal2d import (  # noqa: E402
    draw_exploration, explore_grasp, filmstrip, grasp_explorer)

# 4 cm x 2 cm rectangle; arc length 0.01 is the middle of the bottom side
RECT = Polygon2D(np.array([[-2, -1], [2, -1], [2, 1], [-2, 1]], float) * 0.01)


def test_explorer_prediction_flips_at_the_cone_edge():
    # a line from the bottom middle turned by a degrees hits the top side, both angles equal a
    half = np.arctan(0.5)                                                 # cone 26.6 deg
    inside = explore_grasp(RECT, half, np.radians(20.0), s=0.02, sigma=np.radians(5.0))
    outside = explore_grasp(RECT, half, np.radians(35.0), s=0.02)
    assert np.degrees(inside.theta1) == pytest.approx(20.0) and np.degrees(inside.theta2) == pytest.approx(20.0)
    assert inside.predicted and inside.simulated
    # Eq 6.4 by hand: both factors are Phi((26.57 - 20) / 5) (truncation at 0 and 180 deg negligible)
    assert inside.gq == pytest.approx(norm.cdf((np.degrees(np.arctan(0.5)) - 20.0) / 5.0) ** 2, rel=1e-4)
    assert not outside.predicted and not outside.simulated and outside.gq < 0.01
    # widening the cone to 38.7 deg (mu = 0.8) makes the 35 degree grasp antipodal and rigid
    wide = explore_grasp(RECT, np.arctan(0.8), np.radians(35.0), s=0.02)
    assert wide.predicted and wide.simulated
    assert "antipodal: True" in inside.summary()


def test_explorer_defaults_to_the_middle_of_the_first_edge():
    e = explore_grasp(RECT, np.arctan(0.5), 0.0)
    np.testing.assert_allclose(e.grasp.p1, [0.0, -0.01], atol=1e-12)     # not the corner at vertex 0
    np.testing.assert_allclose(e.grasp.p2, [0.0, 0.01], atol=1e-12)


def test_explorer_line_missing_the_object():
    e = explore_grasp(RECT, np.arctan(0.5), np.radians(95.0), s=0.02)
    assert e.grasp is None and not e.predicted and "misses" in e.summary()


def test_widget_callbacks_update_the_text():
    box = grasp_explorer(RECT, s=0.02)
    (cone, angle), text, image = box.children[0].children, box.children[1], box.children[2]
    assert cone.value == 12.0                         # the dissertation's 24-degree cone
    first = image.value
    assert first[:8] == b"\x89PNG\r\n\x1a\n"
    angle.value = 35.0
    assert "antipodal: False" in text.value and image.value != first
    cone.value = 40.0
    assert "antipodal: True" in text.value
    plt.close("all")


def test_drawings_build_figures():
    e = explore_grasp(RECT, np.arctan(0.5), np.radians(20.0), s=0.02)
    fig, ax = plt.subplots()
    draw_exploration(ax, RECT, e)
    assert len(ax.patches) >= 3               # object + two cones
    out = simulate_grasp(RECT, e.grasp, 0.5, seed=0, record_every=50)
    strip = filmstrip(RECT, out.frames, n=4)
    assert len(strip.axes) == 4
    plt.close("all")
