"""Canonical placement and bin packing tasks, the regrasp agent under physics, the experiment's quick run."""
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from pptutor.agents.regrasp_agent import RegraspAgent
from pptutor.envs.tabletop import TabletopEnv
from pptutor.experiments import regrasp as experiment
from pptutor.geometry.transforms import rotation_about_x, rotation_about_z, translation
from pptutor.planning.costs import StepCost
from pptutor.tasks.bin_packing import FLOOR, BinPacking
from pptutor.tasks.canonical_placement import GOAL_XY, PAD_HEIGHT, CanonicalPlacement


def test_canonical_env_passes_the_checker_and_layouts_repeat():
    env = TabletopEnv(CanonicalPlacement())
    try:
        check_env(env, skip_render_check=True)
        a, _ = env.reset(seed=3)
        poses_a = [env.task.world.object_pose(o.body) for o in env.task.objects]
        env.reset(seed=3)
        poses_b = [env.task.world.object_pose(o.body) for o in env.task.objects]
        assert all(np.array_equal(p, q) for p, q in zip(poses_a, poses_b))
        assert [o.role for o in env.task.objects] == ["target"] + ["mover"] * 5
    finally:
        env.close()


def test_canonical_goal_test_by_hand():
    task = CanonicalPlacement()
    task.reset(0)
    try:
        body, pad = task.movers[0], task.targets[0]
        on_pad = translation([*GOAL_XY, PAD_HEIGHT])
        assert task.on_target(body, pad, on_pad)[0]
        assert task.on_target(body, pad, on_pad @ rotation_about_z(2.0))[0]          # any yaw
        assert not task.on_target(body, pad, on_pad @ rotation_about_x(np.radians(25)))[0]  # tilted
        assert not task.on_target(body, pad, translation([0.03, 0, 0]) @ on_pad)[0]   # 3 cm off
        assert not task.on_target(body, pad, translation([0, 0, 0.03]) @ on_pad)[0]   # floating
    finally:
        task.close()


def test_packing_counts_an_object_inside_the_box_only():
    task = BinPacking()
    task.reset(0)
    try:
        box = task.world.object_pose(task.targets[0])
        body = task.movers[0]
        inside = box @ translation([0.02, -0.03, FLOOR])
        assert task.inside(body, inside, box)[0]
        assert not task.inside(body, box @ translation([0.2, 0.0, FLOOR]), box)[0]
    finally:
        task.close()


def test_agent_turns_plans_into_actions_that_place_an_object():
    env = TabletopEnv(CanonicalPlacement())
    agent = RegraspAgent(env.task, StepCost())
    try:
        rec = experiment.run_episode(env, agent, seed=0)
        assert rec["plans"] and rec["plans"][0]["found"]
        assert rec["task_success"] == rec["plans"][0]["success"]
        if rec["task_success"]:               # the physics judged one object on the pad, upright
            body = next(iter(env.task.placed))
            T = env.task.world.object_pose(body)
            assert T[2, 2] > np.cos(np.radians(20)) and np.linalg.norm(T[:2, 3] - GOAL_XY) <= 0.02
    finally:
        env.close()


def test_quick_run_writes_results_and_kinematic_evaluation_of_the_other_tasks(tmp_path):
    report = experiment.run(quick=True, out=tmp_path, tasks=("canonical",), costs=("none",))
    r = report["canonical/none"]
    assert (tmp_path / "regrasp_canonical_none_quick.json").exists()
    for key in ("place_execution_success", "temporary_place_stable", "plan_length", "planning_time_s", "n"):
        assert key in r
    assert r["n"] == 2 and r["command"].endswith("--quick")
    for task in ("packing", "bottles"):
        k = experiment.evaluate(task, "step", [0], physics=False)
        assert k["n"] == 1 and k["place_execution_success"]["k"] == k["plan_found"]["k"]


def test_comparison_table_prints_rates_with_hand_worked_wilson_intervals():
    # 9 of 10: se = sqrt(0.9 * 0.1 / 10) = 0.095; Wilson 95 %: centre 0.789, half-width 0.193 -> [0.60, 0.98]
    rate = {"k": 9, "n": 10, "rate": 0.9, "se": 0.0949}
    none_made = {"k": 0, "n": 0, "rate": float("nan"), "se": float("nan")}
    s = {"place_execution_success": rate, "temporary_place_stable": none_made,
         "plan_length": {"mean": 2.5, "se": 0.25, "n": 10},
         "planning_time_s": {"mean": 1.5, "se": 0.1, "n": 10, "median": 1.2}, "planning_cpu_s": {"median": 0.4}}
    text = experiment.comparison_table("canonical", {c: s for c in experiment.COST_NAMES})
    lines = text.splitlines()
    assert lines[1].count("0.90±0.09 [0.60, 0.98], n=10") == 3
    assert "none made" in lines[3] and "2.50±0.25 n=10" in lines[5] and "1.50±0.10 (cpu 0.40)" in lines[7]
    assert "0.727±0.010" in lines[2] and "62.19±0.33" in lines[8]     # Table 6.2's no cost / GQ entries
    with pytest.raises(ValueError):
        experiment.comparison_table("stacking", {})


def test_the_cli_defaults_reproduce_the_stored_runs():
    """`python -m pptutor.experiments.regrasp --task T --cost C` with no --episodes replays the stored cells."""
    from pptutor.experiments.regrasp import COST_NAMES, EPISODES, TASKS
    from pptutor.paths import load_results
    for task in TASKS:
        for cost in COST_NAMES:
            stored = load_results(f"regrasp_{task}_{cost}")
            assert stored["seeds"] == list(range(EPISODES[task])), (task, cost)
            assert stored["command"].endswith(f"--task {task} --cost {cost} --episodes {EPISODES[task]}")
