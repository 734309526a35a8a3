"""Figures of the UR5 chapter: the data behind them (not the pixels)."""
import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402

from pptutor.sim import ur5_kinematics as kin  # noqa: E402
from pptutor.sim.ur5 import UR5  # noqa: E402
from pptutor.sim.ur5_urdf import TCP_OFFSET  # noqa: E402
from pptutor.viz import ur5_plots  # noqa: E402


def test_arm_polyline_runs_from_the_base_to_the_grasp_centre():
    q = np.array([0.3, -1.0, 1.2, -0.5, 0.7, 0.1])
    pts = ur5_plots.arm_polyline(q)
    assert pts.shape == (8, 3)
    assert np.allclose(pts[0], 0) and np.allclose(pts[1], [0, 0, kin.D[0]])  # shoulder on the base axis
    assert np.allclose(pts[-2], kin.fk(q)[:3, 3])
    assert np.allclose(np.linalg.norm(pts[-1] - pts[-2]), TCP_OFFSET)


def test_reachability_is_zero_far_away_and_positive_in_front():
    robot = UR5()
    try:
        grid = ur5_plots.reachability_grid(robot, xs=[0.4, 1.5], ys=[0.1], height=0.15)
        assert grid.shape == (1, 2)
        assert grid[0, 0] > 0 and grid[0, 1] == 0   # 1.5 m is beyond the UR5's 0.85 m reach
    finally:
        robot.p.disconnect(physicsClientId=robot.client)


def test_ik_figure_draws_every_solution():
    T = kin.fk(np.array([0.4, -1.3, 1.4, -1.7, -1.5, 0.2]))
    sols = ur5_plots.plot_ik_solutions(T)
    assert len(sols) == 8
    matplotlib.pyplot.close("all")
