"""Alg 6.1's loop (Sec. 6.3) on a block that must be turned over, with the real UR5 reachability checks."""
import numpy as np
import pytest

from pptutor.geometry.transforms import invert_pose, rotation_about_x, rotation_about_z, translation
from pptutor.objects import full_view_cloud, make_object
from pptutor.planning.costs import GraspQualityCost, NoCost, StepCost
from pptutor.planning.object_cloud import ObjectCloud
from pptutor.planning.reachability import ArmReachability
from pptutor.planning.regrasp_graph import GOAL, TEMPORARY
from pptutor.planning.regrasp_planner import Goal, PlannerSettings, plan_regrasp, plan_scene
from pptutor.sim import ur5_kinematics as kin
from pptutor.sim.ur5_urdf import TCP_OFFSET

SETTINGS = PlannerSettings(n_iterations=4, n_grasps=50, n_temporary=2, temporary_xy=(0.0, -0.30))


def flipped_block(xy=(0.1, 0.05), seed=100004):
    """A block lying upside down (its model +z pointing down), and its goal: upright at (0, 0.3)."""
    obj = make_object("block", seed)
    T0 = translation([xy[0], xy[1], obj.extents[2]]) @ rotation_about_x(np.pi) @ rotation_about_z(0.3)
    pts, nrm = full_view_cloud(obj, T0, 400, 0)
    T_goal = translation([0.0, 0.30, 0.008])
    return ObjectCloud(pts, nrm, T0[:3, :3] @ obj.center_of_mass + T0[:3, 3]), T0, T_goal


def all_feasible(poses, kinds, rows=None, places=None):
    return np.ones(len(poses), dtype=bool)


def reaches(T_tcp, base):
    """An independent check that the UR5 reaches a TCP pose: some scalar IK solution, verified by FK."""
    T_tool = T_tcp @ translation([0, 0, -TCP_OFFSET])
    sols = kin.ik(invert_pose(base) @ T_tool)
    return len(sols) > 0 and np.allclose(base @ kin.fk(sols[0]), T_tool, atol=1e-6)


def test_flipping_a_block_plan_is_consistent_and_reachable():
    obj, T0, T_goal = flipped_block()
    checker = ArmReachability()
    try:
        plan = plan_regrasp(obj, [Goal(0, T_goal @ invert_pose(T0))], StepCost(), checker,
                            np.random.default_rng(1), SETTINGS)
    finally:
        checker.close()
    assert plan.found and plan.length == 2 * len(plan.steps) and plan.cost == plan.length   # w1 = 1
    assert plan.place_kinds[-1] == GOAL and all(k == TEMPORARY for k in plan.place_kinds[:-1])
    # the object ends at the goal pose
    assert np.allclose(plan.place_transforms[-1] @ T0, T_goal, atol=1e-9)
    at = T0
    for k in range(len(plan.steps)):
        # the grasp is rigid (Def 2.2): the hand holds the object the same way at pick and place
        rests = plan.place_transforms[k] @ T0
        release = plan.place_poses[k].copy()
        if plan.place_kinds[k] == TEMPORARY:
            release[2, 3] -= SETTINGS.place_clearance     # let go just above the table
        assert np.allclose(invert_pose(at) @ plan.pick_poses[k], invert_pose(rests) @ release, atol=1e-9)
        assert reaches(plan.pick_poses[k], checker.base_pose) and reaches(plan.place_poses[k], checker.base_pose)
        at = rests


def test_the_loop_stops_at_the_lower_bound_and_gq_samples_all_iterations():
    obj, T0, T_goal = flipped_block()
    goal = [Goal(0, T_goal @ invert_pose(T0))]
    # everything feasible: the first iteration already has a 2-step plan, the cheapest there is
    for cost in (NoCost(), StepCost()):
        plan = plan_regrasp(obj, goal, cost, all_feasible, np.random.default_rng(0), SETTINGS)
        assert plan.found and plan.iterations == 1 and plan.length == 2
    # GQ stops early only once a plan meets its bound (one pick with the best contact pair there is)
    bottle = make_object("bottle", 100002)
    T1 = translation([0.1, 0.0, 0.04]) @ rotation_about_x(np.pi / 2)
    pts, nrm = full_view_cloud(bottle, T1, 400, 0)
    for seed in range(3):
        gq = plan_regrasp(ObjectCloud(pts, nrm), [Goal(0, np.eye(4))], GraspQualityCost(), all_feasible,
                          np.random.default_rng(seed), SETTINGS)
        assert gq.found and gq.cost >= gq.lower_bound - 1e-12
        assert gq.iterations == SETTINGS.n_iterations or gq.cost <= gq.lower_bound + 1e-9
    # its plan's cost is Eq 6.3 of its own grasp probabilities (w2 = 1, places certain)
    assert gq.cost == pytest.approx(-np.log(gq.grasp_probabilities).sum(), rel=1e-9)


def test_process_pool_finds_the_same_plans_as_one_process():
    a, T0a, goal_a = flipped_block((0.1, 0.05))
    b, T0b, _ = flipped_block((0.05, -0.12), seed=100011)
    goals = [Goal(0, goal_a @ invert_pose(T0a)), Goal(1, goal_a @ invert_pose(T0b))]
    settings = PlannerSettings(n_iterations=2, n_grasps=40, n_temporary=1, temporary_xy=(0.0, -0.30))
    best1, plans1 = plan_scene([a, b], goals, GraspQualityCost(), 3, settings=settings, processes=1)
    best2, plans2 = plan_scene([a, b], goals, GraspQualityCost(), 3, settings=settings, processes=2)
    assert [p.found for p in plans1] == [p.found for p in plans2]
    for p, q in zip(plans1, plans2):
        if p.found:
            assert p.cost == pytest.approx(q.cost, abs=1e-12) and p.steps == q.steps
    assert best1.found == best2.found and best1.scene_times["objects"] == 2
