"""UR5 model: DH forward kinematics, closed-form IK, URDF agreement, collision checks, gripper."""
import numpy as np
import pytest

from pptutor.geometry.transforms import rotation_about_z, translation
from pptutor.sim import ur5_kinematics as kin
from pptutor.sim.ur5 import HOME_Q, UR5
from pptutor.sim.ur5_urdf import urdf_path, urdf_text


@pytest.fixture(scope="module")
def robot():
    r = UR5()
    yield r
    r.p.disconnect(physicsClientId=r.client)


def test_fk_at_zero_is_the_stretched_arm_worked_by_hand():
    # q = 0: the arm points along -x; flange at x = a2 + a3, y = -(d4 + d6), z = d1 - d5,
    # flange z axis along -y (the last joint's axis turned by alpha4 = pi/2, alpha5 = -pi/2).
    T = kin.fk(np.zeros(6))
    assert np.allclose(T[:3, 3], [-0.425 - 0.39225, -(0.10915 + 0.0823), 0.089159 - 0.09465], atol=1e-12)
    assert np.allclose(T[:3, 2], [0, -1, 0], atol=1e-12)


def test_fk_turning_the_base_rotates_the_whole_pose_about_z():
    rng = np.random.default_rng(1)
    q = rng.uniform(-np.pi, np.pi, 6)
    q2 = q.copy()
    q2[0] += 0.7
    assert np.allclose(kin.fk(q2), rotation_about_z(0.7) @ kin.fk(q), atol=1e-12)


def test_pybullet_tool0_equals_the_dh_product(robot):
    rng = np.random.default_rng(2)
    for _ in range(50):
        q = rng.uniform(kin.JOINT_LOWER, kin.JOINT_UPPER)
        robot.set_joints(q)
        assert np.max(np.abs(robot.tool_pose()[:3, 3] - kin.fk(q)[:3, 3])) < 1e-6
        assert np.max(np.abs(robot.tool_pose()[:3, :3] - kin.fk(q)[:3, :3])) < 1e-6
        assert np.allclose(robot.fk(q), kin.fk(q))


def test_base_pose_moves_fk_and_pybullet_together():
    base = translation([0.1, -0.2, 0.05]) @ rotation_about_z(0.4)
    r = UR5(base_pose=base)
    try:
        q = np.array([0.3, -1.2, 1.0, -0.5, 0.8, 0.1])
        r.set_joints(q)
        assert np.allclose(r.tool_pose(), base @ kin.fk(q), atol=1e-6)
        sols = r.ik(r.tool_pose())
        assert any(np.allclose(kin.wrap_angle(s - q), 0, atol=1e-6) for s in sols)
    finally:
        r.p.disconnect(physicsClientId=r.client)


def test_every_ik_solution_reaches_the_target_and_the_original_q_is_among_them():
    rng = np.random.default_rng(3)
    n_solutions = []
    for _ in range(300):
        q = rng.uniform(-np.pi, np.pi, 6)
        T = kin.fk(q)
        sols = kin.ik(T)
        n_solutions.append(len(sols))
        assert 1 <= len(sols) <= 8
        for s in sols:
            assert np.max(np.abs(kin.fk(s) - T)) < 1e-6
            assert np.all(s >= kin.JOINT_LOWER) and np.all(s <= kin.JOINT_UPPER)
        assert min(np.max(np.abs(kin.wrap_angle(s - q))) for s in sols) < 1e-6
    assert np.mean(np.array(n_solutions) == 8) > 0.5  # generic poses have all 8 branches


def test_ik_solutions_are_distinct_branches():
    q = np.array([0.4, -1.3, 1.4, -1.7, -1.5, 0.2])
    sols = kin.ik(kin.fk(q))
    assert len(sols) == 8
    # the 8 branches differ in (theta1, theta5 sign, theta3 sign)
    keys = {(round(s[0], 6), np.sign(s[4]), np.sign(s[2])) for s in sols}
    assert len(keys) == 8


def test_ik_at_the_wrist_singularity_still_finds_the_pose():
    # theta5 = 0 lines up joints 4 and 6: theta6 is free, and fixing it at 0 can push the
    # planar arm out of reach. The arm pointing straight up is the classic case (worked by
    # hand: one posture, shoulder, wrist and elbow branches all coincide there).
    q_up = np.array([0.0, -np.pi / 2, 0.0, -np.pi / 2, 0.0, 0.0])
    T_up = kin.fk(q_up)
    assert np.allclose(T_up[:3, 3], [0, -(0.10915 + 0.0823), 0.089159 + 0.425 + 0.39225 + 0.09465], atol=1e-12)
    sols = kin.ik(T_up)
    assert len(sols) >= 1
    assert all(np.max(np.abs(kin.fk(s) - T_up)) < 1e-6 for s in sols)
    rng = np.random.default_rng(7)
    for _ in range(200):
        q = rng.uniform(-np.pi, np.pi, 6)
        q[4] = rng.choice([0.0, np.pi])
        T = kin.fk(q)
        sols = kin.ik(T)
        assert len(sols) >= 1, q
        for s in sols:
            assert np.max(np.abs(kin.fk(s) - T)) < 1e-6
        # the posture of q is there: same shoulder and wrist angles (theta6 is free)
        assert min(np.max(np.abs(kin.wrap_angle(s[[0, 4]] - q[[0, 4]]))) for s in sols) < 1e-6


def test_ik_lists_one_copy_per_branch_and_ik_closest_finds_the_2pi_shifted_ones():
    # joints 1, 2, 4, 5, 6 may turn +-2 pi: q and q + 2 pi e_j are the same posture. ik lists the
    # copy wrapped to (-pi, pi]; ik_closest recovers any copy inside the limits.
    rng = np.random.default_rng(8)
    for _ in range(50):
        q = rng.uniform(kin.JOINT_LOWER, kin.JOINT_UPPER)
        sols = kin.ik(kin.fk(q))
        assert np.all(np.abs(sols) <= np.pi)
        got = kin.ik_closest(kin.fk(q), q)
        assert np.allclose(got, q, atol=1e-6)
        assert np.all(got >= kin.JOINT_LOWER) and np.all(got <= kin.JOINT_UPPER)


def test_ik_of_unreachable_pose_is_empty():
    assert kin.ik(translation([2.0, 0.0, 0.5])).shape == (0, 6)


def test_ik_closest_returns_the_configuration_it_came_from():
    rng = np.random.default_rng(4)
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, 6)
        got = kin.ik_closest(kin.fk(q), q + rng.normal(0, 1e-4, 6))
        assert np.allclose(got, q, atol=1e-6)


def test_bad_inputs_raise_naming_the_argument():
    with pytest.raises(ValueError, match="q"):
        kin.fk(np.zeros(5))
    with pytest.raises(ValueError, match="T"):
        kin.ik(np.eye(3))
    with pytest.raises(ValueError, match="q"):
        kin.fk([0, 0, np.nan, 0, 0, 0])
    with pytest.raises(ValueError, match="T"):
        kin.ik_theta1(np.eye(3))
    with pytest.raises(ValueError, match="theta1"):
        kin.ik_theta5(np.eye(4), np.nan)
    with pytest.raises(ValueError, match="theta"):
        kin.dh_transform(np.nan, 0.1, 0.0, 0.0)
    with pytest.raises(TypeError, match="client_id"):
        UR5(client_id="0")


def test_robot_methods_reject_bad_arguments(robot):
    with pytest.raises(ValueError, match="margin"):
        robot.in_collision(HOME_Q, margin=np.nan)
    with pytest.raises(ValueError, match="margin"):
        robot.self_collision(HOME_Q, margin=-0.01)
    with pytest.raises(ValueError, match="q"):
        robot.hold([0.0] * 5)
    with pytest.raises(ValueError, match="qs and qds"):
        robot.follow(np.full((3, 6), np.nan), np.zeros((3, 6)))
    with pytest.raises(ValueError, match="n"):
        robot.step(-1)


def test_stored_urdf_is_what_the_generator_writes():
    assert urdf_path(True).read_text() == urdf_text(True)
    assert urdf_path(False).read_text() == urdf_text(False)


def test_collision_checks_see_the_table_and_the_arm_folding_into_itself(robot):
    p, c = robot.p, robot.client
    assert not robot.in_collision(HOME_Q)
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.5, 0.5, 0.025], physicsClientId=c)
    table = p.createMultiBody(0, shape, basePosition=[0.3, 0, -0.025], physicsClientId=c)
    try:
        assert not robot.in_collision(HOME_Q)
        # lower the hand straight into the table: tool0 at z = 0.05 means the fingers are below z = 0
        T = robot.fk(HOME_Q)
        T[2, 3] = 0.05
        q_low = robot.ik_closest(T, HOME_Q)
        assert robot.colliding_bodies(q_low) == [table]
        assert robot.in_collision(q_low, ignore=[table]) is False
        # elbow folded fully back: forearm and wrist come down onto the base column
        q_fold = np.array([0.0, -np.pi / 2, np.pi, 0.0, 0.0, 0.0])
        assert robot.self_collision(q_fold)
    finally:
        p.removeBody(table, physicsClientId=c)


def test_gripper_fingers_move_together_to_the_commanded_opening(robot):
    p, c = robot.p, robot.client
    robot.set_joints(HOME_Q)
    robot.hold(HOME_Q)
    robot.gripper.reset(0.085)
    robot.gripper.command(0.03)
    robot.step(240)
    js = [p.getJointState(robot.body, j, physicsClientId=c)[0] for j in robot.gripper.joints]
    assert abs(js[0] - js[1]) < 1e-3 and abs(robot.gripper.opening() - 0.03) < 2e-3
    with pytest.raises(ValueError, match="width"):
        robot.gripper.command(0.2)
