"""Task environments: registered ids, gymnasium's env checker, the action encoding, and both agents on each env."""
import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import pptutor.envs
from pptutor.agents import pipeline
from pptutor.agents.base import Agent, RandomAgent, run_episode
from pptutor.agents.scripted import ScriptedPipeline
from pptutor.envs.tabletop import action_pose, move_effect_action, rotation_from_vector, rotation_vector
from pptutor.geometry.transforms import rotation_about_x, rotation_about_z, translation
from pptutor.perception.segmentation import segments_from_observation
from pptutor.perception.sensing import cloud_from_observation
from pptutor.tasks.bottles_on_coasters import BottlesOnCoasters
from pptutor.tasks.outcome import Event, judge_events, summarize_outcomes
from pptutor.tasks.pegs_on_disks import DISK_RADIUS, HALF_WIDTH, PEG_HEIGHT, PEG_RADIUS, WORKSPACE_CENTRE

TABLETOP_IDS = ["pptutor/BottlesOnCoasters-v0", "pptutor/UprightPegsOnDisks-v0", "pptutor/MugUpright-v0",
                "pptutor/BlockOnBlock-v0", "pptutor/CanonicalPlacement-v0", "pptutor/BinPacking-v0",
                "pptutor/DescriptorPickPlace-v0"]
SHORT = {"pptutor/CanonicalPlacement-v0": {"t_max": 2}, "pptutor/BinPacking-v0": {"t_max": 2}}  # keep the tests quick


def test_every_listed_id_is_registered_and_builds():
    for env_id in pptutor.envs.ENVIRONMENTS:
        assert env_id in gym.registry
    others = ["pptutor/GridWorld-v0", "pptutor/FigA1MDP-v0", "pptutor/TabularPegsOnDisks-v0",
              "pptutor/TabularPegsOnDisksHSA-v0", "pptutor/DescriptorMDP-v0"]
    assert set(pptutor.envs.ENVIRONMENTS) == set(others) | set(TABLETOP_IDS)    # every env is tested here
    for env_id in others:
        env = gym.make(env_id)
        check_env(env.unwrapped)
        log = run_episode(env, RandomAgent(env.action_space, 0), seed=0)
        assert log.terminated or log.truncated


@pytest.mark.parametrize("env_id", TABLETOP_IDS)
def test_tabletop_env_passes_the_env_checker(env_id):
    env = gym.make(env_id)
    try:
        check_env(env.unwrapped, skip_render_check=True)
    finally:
        env.close()


def test_rotation_vector_round_trips_including_half_turns():
    rng = np.random.default_rng(0)
    Rs = [rotation_about_x(np.pi)[:3, :3], rotation_about_z(np.pi)[:3, :3], np.eye(3)]
    for _ in range(50):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        x, y, z, w = q
        Rs.append(np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]))
    for R in Rs:
        r = rotation_vector(R)
        assert np.linalg.norm(r) <= np.pi + 1e-9
        assert np.allclose(rotation_from_vector(r), R, atol=1e-6)
    T = translation([0.1, -0.2, 0.3]) @ rotation_about_x(np.pi)
    a = move_effect_action(T, close=True)
    assert a["close"] == 1 and np.allclose(action_pose(a), T, atol=1e-6)


def test_same_seed_same_scene_and_noise():
    env = gym.make("pptutor/BottlesOnCoasters-v0", bottles=2, coasters=2, start="mixed", distractors=2)
    try:
        o1, _ = env.reset(seed=5)
        o2, _ = env.reset(seed=5)
        o3, _ = env.reset(seed=6)
        assert np.array_equal(o1["depth"], o2["depth"]) and not np.array_equal(o1["depth"], o3["depth"])
        # six objects in six slots; each bottle, coaster and distractor seen by the cameras
        cats = o1["categories"]
        assert sorted(cats[cats >= 0].tolist()) == [0, 0, 1, 1, 2, 2]
        seen = {int(k) for k in np.unique(o1["segmentation"]) if k >= 0}
        assert seen == set(range(6))
    finally:
        env.close()


@pytest.mark.parametrize("env_id", TABLETOP_IDS)
def test_random_agent_runs_through_the_protocol(env_id):
    env = gym.make(env_id, **SHORT.get(env_id, {}))
    try:
        agent = RandomAgent(env.action_space, seed=1)
        assert isinstance(agent, Agent)
        log = run_episode(env, agent, seed=2)
        assert log.truncated or log.terminated
        out = log.info["outcome"]
        assert out["steps"] == env.unwrapped.task.t_max
        assert out["grasp_attempts"] <= out["steps"]
    finally:
        env.close()


@pytest.mark.parametrize("env_id", TABLETOP_IDS)
def test_scripted_pipeline_runs_through_the_same_protocol(env_id):
    env = gym.make(env_id, **SHORT.get(env_id, {}))
    try:
        agent = ScriptedPipeline(env.unwrapped.task)
        assert isinstance(agent, Agent)
        log = run_episode(env, agent, seed=1)
        out = log.info["outcome"]
        assert log.terminated == out["task_success"]
        assert out["total_reward"] == pytest.approx(log.total_reward)
        if env_id in ("pptutor/BottlesOnCoasters-v0", "pptutor/BlockOnBlock-v0"):
            # hand-checked scenes: the pipeline solves them (one grasp, one place)
            assert out["task_success"] and out["grasp_successes"] == 1 and out["place_successes"] == 1
    finally:
        env.close()


def test_the_observation_cloud_is_the_cloud_capture_makes():
    env = gym.make("pptutor/BottlesOnCoasters-v0")
    try:
        obs, _ = env.reset(seed=1)
        segs = segments_from_observation(cloud_from_observation(obs), obs, env.unwrapped.task.categories)
        task = BottlesOnCoasters()
        task.reset(1)
        direct = pipeline.segment(pipeline.sense(task), task)
        task.close()
        assert [s.category for s in segs] == ["coaster", "bottle"]
        assert np.array_equal(segs[1].points, direct["bottle_0"].points)
        assert np.array_equal(segs[0].viewpoints, direct["coaster_0"].viewpoints)
    finally:
        env.close()


def test_peg_scenes_follow_the_dissertation_ranges():
    env = gym.make("pptutor/UprightPegsOnDisks-v0")
    task = env.unwrapped.task
    try:
        for seed in range(3):
            objects, _ = task.layout(seed)
            for o in objects:
                p = o.obj.params
                assert abs(o.pose[0, 3] - WORKSPACE_CENTRE[0]) <= HALF_WIDTH + 1e-12
                assert abs(o.pose[1, 3] - WORKSPACE_CENTRE[1]) <= HALF_WIDTH + 1e-12
                if o.obj.category == "peg":
                    assert PEG_HEIGHT[0] <= p["height"] <= PEG_HEIGHT[1] and PEG_RADIUS[0] <= p["radius"] <= PEG_RADIUS[1]
                else:
                    assert DISK_RADIUS[0] <= p["radius"] <= DISK_RADIUS[1] and 0.01 <= p["height"] <= 0.02
            for a in objects:                         # not in contact with each other
                for b in objects:
                    if a is not b:
                        gap = np.linalg.norm(a.pose[:2, 3] - b.pose[:2, 3]) - a.obj.params["radius"] - b.obj.params["radius"]
                        assert gap > 0
        assert task.t_max == 4
    finally:
        env.close()


def test_the_judge_counts_table_4_2_rows_from_events():
    events = [Event(0, "grasp", True, 1.0, None, 5), Event(1, "temporary place", True, 0.0, None, 5),
              Event(2, "grasp", False, 0.0, "grasp failed"), Event(3, "grasp", True, 1.0, None, 5),
              Event(4, "place", False, 0.0, "upside down", 5)]
    out = judge_events(events, objects_placed=0, goal_reached=False, t_max=5)
    assert (out.grasp_attempts, out.grasp_successes) == (3, 2)
    assert (out.temporary_attempts, out.temporary_successes, out.place_attempts, out.place_successes) == (1, 1, 1, 0)
    assert out.failures == {"grasp failed": 1, "upside down": 1, "t > t_max": 1} and out.total_reward == 2.0
    done = judge_events(events[:1] + [Event(1, "place", True, 1.0, None, 5)], 1, True, 5)
    rows = summarize_outcomes([out, done])["rows"]
    assert rows["grasp"] == {"k": 3, "n": 4, "rate": 0.75}
    assert rows["final placement"]["k"] == 1 and rows["final placement"]["n"] == 2
    assert rows["entire task"] == {"k": 1, "n": 2, "rate": 0.5}


def test_bad_task_arguments_are_named():
    with pytest.raises(ValueError, match="bottles"):
        BottlesOnCoasters(bottles=3)
    with pytest.raises(ValueError, match="start"):
        BottlesOnCoasters(start="sideways")
    with pytest.raises(ValueError, match="split"):
        BottlesOnCoasters(split="validation")
    with pytest.raises(TypeError, match="task"):
        ScriptedPipeline("BottlesOnCoasters")
