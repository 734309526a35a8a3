"""Hand-made cases for the regrasp graph's feasibility test (Sec. 6.3, Fig. 6.3).

Each case has an answer known without the planner: a pose the arm reaches over a
clear table, the same pose pushed into the table, an obstacle cloud around the
fingers, a pose out of the arm's reach, and a slab in the arm's path above the
hand. A feasible answer is checked by forward kinematics, not by the checker.
"""
from __future__ import annotations

import numpy as np
import pytest

from pptutor.geometry.transforms import rotation_about_x, translation
from pptutor.planning.reachability import ArmReachability
from pptutor.sim import ur5_kinematics as kin
from pptutor.sim.ur5_urdf import TCP_OFFSET

#: the hand pointing straight down (its approach axis z along -z of the world), TCP 12 cm over the table
DOWN = translation([0.0, 0.05, 0.12]) @ rotation_about_x(np.pi)


def box_cloud(lo, hi, step=0.004):
    """Points on a grid filling the axis-aligned box [lo, hi] (m)."""
    axes = [np.arange(a, b + 1e-9, step) for a, b in zip(lo, hi)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)


@pytest.fixture
def clear():
    checker = ArmReachability()
    yield checker
    checker.close()


def test_a_pose_over_a_clear_table_is_reached_and_fk_agrees(clear):
    (sol,) = clear.solve(DOWN[None])
    assert sol is not None and clear.counts["feasible"] == 1
    q_grasp, q_pre, q_lift = sol
    tool = lambda q: clear.base_pose @ kin.fk(q) @ translation([0.0, 0.0, TCP_OFFSET])   # noqa: E731
    assert np.allclose(tool(q_grasp), DOWN, atol=1e-6)
    # pre-grasp backed off 8 cm along the approach (straight up here), the lift 10 cm straight up
    assert np.allclose(tool(q_pre)[:3, 3], DOWN[:3, 3] + [0, 0, clear.pre_grasp], atol=1e-6)
    assert np.allclose(tool(q_lift)[:3, 3], DOWN[:3, 3] + [0, 0, clear.lift], atol=1e-6)


def test_a_hand_pushed_into_the_table_is_refused_at_the_table_stage(clear):
    low = translation([0.0, 0.0, -0.10]) @ DOWN          # fingertips 4 cm or so into the slab
    assert not clear(low[None])[0]
    assert clear.counts["table"] == 1 and clear.counts["feasible"] == 0


def test_a_pose_beyond_the_arms_reach_fails_ik(clear):
    far = translation([1.5, 0.0, 0.0]) @ DOWN             # 2 m from the base; the UR5 reaches 0.85 m
    assert not clear(far[None])[0]
    assert clear.counts["ik"] == 1


def test_an_obstacle_cloud_between_the_fingers_is_refused_and_the_clear_pose_still_passes():
    tip = DOWN[:3, 3]
    block = box_cloud(tip - [0.01, 0.01, 0.03], tip + [0.01, 0.01, 0.0])   # a small block where the fingers close
    checker = ArmReachability(obstacles=[block])
    try:
        elsewhere = translation([0.0, -0.25, 0.0]) @ DOWN
        ok = checker(np.stack([DOWN, elsewhere]))
        assert ok.tolist() == [False, True]
        assert checker.counts["cloud"] == 1
    finally:
        checker.close()


def test_a_slab_in_the_arms_path_above_the_hand_is_refused_by_the_collision_check():
    tip = DOWN[:3, 3]
    # 30 cm wide, 4 cm thick, its underside 22 cm above the TCP: clear of the hand's boxes but not of the wrist
    slab = box_cloud(tip + [-0.15, -0.15, 0.22], tip + [0.15, 0.15, 0.26], step=0.01)
    checker = ArmReachability(obstacles=[slab])
    try:
        assert not checker(DOWN[None])[0]
        assert checker.counts["collision"] == 1 and checker.counts["cloud"] == 0
    finally:
        checker.close()
    # the same slab moved out of the way leaves the pose feasible: the refusal was the slab's
    checker = ArmReachability(obstacles=[slab + [0.0, 0.6, 0.0]])
    try:
        assert checker(DOWN[None])[0]
    finally:
        checker.close()
