"""Task environments: registered ids, gymnasium's env checker, the action encoding, and both agents on each env."""
import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import pptutor.envs
from pptutor.agents.base import Agent, RandomAgent, run_episode
from pptutor.envs.tabletop import action_pose, move_effect_action, rotation_from_vector, rotation_vector
from pptutor.geometry.transforms import rotation_about_x, rotation_about_z, translation

TABLETOP_IDS = ["pptutor/BottlesOnCoasters-v0"]


def test_every_listed_id_is_registered_and_builds():
    for env_id in pptutor.envs.ENVIRONMENTS:
        assert env_id in gym.registry
    for env_id in ("pptutor/GridWorld-v0", "pptutor/FigA1MDP-v0", "pptutor/TabularPegsOnDisks-v0",
                   "pptutor/TabularPegsOnDisksHSA-v0"):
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
    env = gym.make(env_id)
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
