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


def test_replay_poses_follow_the_kinematics_and_the_fingers_open_by_the_recorded_width():
    from pptutor.tasks.base import ROBOT_BASE
    from pptutor.viz.ur5_replay import robot_part_poses

    q = np.array([0.3, -1.0, 1.2, -0.5, 0.7, 0.1])
    poses = robot_part_poses(q, 0.05, ROBOT_BASE)
    assert np.allclose(poses["robot/palm"], ROBOT_BASE @ kin.fk(q))
    gap = poses["robot/finger_left"][:3, 3] - poses["robot/finger_right"][:3, 3]
    assert np.isclose(np.linalg.norm(gap), 0.05)
    # link 1 turns about the base axis only
    assert np.allclose(poses["robot/link_1"][:3, 2], [0, 0, 1])


def test_episode_animation_moves_every_part():
    from types import SimpleNamespace

    from pptutor.viz.ur5_replay import episode_animation

    q0, q1 = np.zeros(6), np.full(6, 0.2)
    states = [{"q": q, "fingers": w, "objects": {"bottle_0": np.eye(4), "coaster_0": np.eye(4)}}
              for q, w in ((q0, 0.085), (q1, 0.03))]
    scene = episode_animation(SimpleNamespace(seed=0, start="upright", states=states), max_frames=2)
    anim = scene._commands["#animation"][0]
    paths = {a["path"] for a in anim["animations"]}
    assert {"/meshcat/robot/link_3", "/meshcat/robot/finger_left", "/meshcat/bottle_0"} <= paths
    assert all(len(t["keys"]) == 2 for a in anim["animations"] for t in a["clip"]["tracks"])
    assert list(scene._commands)[-1] == "#animation"   # sent after every object exists
