"""Planning for the UR5 in its planning world: around an obstacle, straight tool lines, attached objects."""
import numpy as np
import pytest

from pptutor.geometry.transforms import translation
from pptutor.planning.arm_planner import PlanningWorld
from pptutor.planning.motion import interpolate, path_is_free, segment_is_free
from pptutor.sim.ur5 import HOME_Q


@pytest.fixture(scope="module")
def world():
    pw = PlanningWorld()
    yield pw
    pw.close()


def _sweep():
    qa, qb = HOME_Q.copy(), HOME_Q.copy()
    qa[0] -= 0.9
    qb[0] += 0.9
    return qa, qb


def test_column_blocks_the_straight_sweep_and_the_planned_path_is_free_under_a_dense_check(world):
    qa, qb = _sweep()
    # a column 0.7 m tall where the hand passes halfway through the sweep
    mid = world.robot.fk(HOME_Q)[:3, 3]
    col = world.add_cylinder(0.06, 0.7, translation([mid[0], mid[1], 0.0]))
    try:
        exact = lambda q: not world.robot.in_collision(q, margin=0.0)  # noqa: E731
        assert exact(qa) and exact(qb)
        assert not segment_is_free(exact, qa, qb, resolution=0.01)
        for seed in (0, 1):
            path = world.plan(qa, qb, np.random.default_rng(seed))
            assert path is not None
            assert np.allclose(path[0], qa) and np.allclose(path[-1], qb)
            # dense check: 5 mrad steps, no clearance margin, every link and the gripper
            assert path_is_free(exact, path, resolution=0.005)
    finally:
        world.p.removeBody(col, physicsClientId=world.client)


def test_plan_without_obstacles_is_the_straight_line(world):
    qa, qb = _sweep()
    path = world.plan(qa, qb, np.random.default_rng(0))
    assert path.shape == (2, 6)


def test_linear_moves_the_tool_on_a_straight_line(world):
    T0 = world.robot.fk(HOME_Q)
    T1 = translation([0.0, 0.0, -0.15]) @ T0
    path = world.linear(HOME_Q, T1, n=10)
    assert path is not None and len(path) == 11
    assert np.allclose(world.robot.fk(path[-1]), T1, atol=1e-6)
    # intermediate waypoints lie on the segment, orientation fixed
    for k, q in enumerate(path):
        T = world.robot.fk(q)
        assert np.allclose(T[:3, 3], T0[:3, 3] + k / 10 * (T1[:3, 3] - T0[:3, 3]), atol=1e-6)
        assert np.allclose(T[:3, :3], T0[:3, :3], atol=1e-6)


def test_linear_into_the_table_is_refused(world):
    T = translation([0.0, 0.0, -0.40]) @ world.robot.fk(HOME_Q)  # fingertips below z = 0
    assert world.linear(HOME_Q, T, n=10) is None
    assert world.linear(HOME_Q, T, n=10, check=False) is not None


def test_an_attached_object_collides_where_the_bare_hand_does_not(world):
    # a 0.2 m rod held below the TCP: lowering the hand by 0.2 m keeps the hand clear but not the rod
    rod = world.add_cylinder(0.02, 0.2, np.eye(4))
    try:
        T0 = world.robot.fk(HOME_Q)
        q_low = world.robot.ik_closest(translation([0, 0, -0.2]) @ T0, HOME_Q)
        hang = translation([0.0, 0.0, 0.13])  # rod from the TCP down along the approach axis
        assert world.is_free(q_low, ignore=[rod])
        assert not world.is_free(q_low, attached=(rod, hang))
        assert world.is_free(HOME_Q, attached=(rod, hang))
    finally:
        world.p.removeBody(rod, physicsClientId=world.client)


def test_planning_world_rejects_bad_arguments(world):
    with pytest.raises(ValueError, match="n"):
        world.linear(HOME_Q, world.robot.fk(HOME_Q), n=0)
    with pytest.raises(TypeError, match="rng"):
        world.plan(HOME_Q, HOME_Q, None)
    with pytest.raises(ValueError, match="margin"):
        PlanningWorld(margin=-0.001)
    with pytest.raises(ValueError, match="table_half_extents"):
        PlanningWorld(table_half_extents=(0.5, -0.5, 0.025))


def test_interpolated_points_match_the_configurations_checked(world):
    qa, qb = _sweep()
    before = world.checks
    segment_is_free(lambda q: world.is_free(q), qa, qb, resolution=0.1)
    assert world.checks - before == len(interpolate(qa, qb, 0.1))
