"""The deep HSA agent on the UR5 task environments, and the physics scenes that mirror the training domains."""
import numpy as np
import pytest
import torch

from pptutor.agents.base import Agent
from pptutor.agents.deep_hsa import DeepHSAAgent, reachable, scene_points
from pptutor.envs.hsa_tasks import SquareBlockOnBlock, SquareBottlesOnCoasters, physics_env
from pptutor.envs.sme_blocks import blocks_layout
from pptutor.envs.sme_bottles import bottles_layout
from pptutor.envs.sme_pegs import first_sensor_pose, pegs_hierarchy
from pptutor.envs.tabletop import action_pose
from pptutor.hsa.deep import DeepHSA

torch.set_num_threads(1)


def down_at(xyz) -> np.ndarray:
    T = first_sensor_pose()
    T[:3, 3] = xyz
    return T


def test_reachability_of_top_down_poses():
    ok = reachable(np.stack([down_at([0.05, 0.0, 0.08]),          # over the work area
                             down_at([1.5, 0.0, 0.08]),           # 2 m from the arm's base
                             down_at([0.05, 0.0, 0.01])]))        # fingertips 1.75 cm into the table
    assert ok.tolist() == [True, False, False]


@pytest.mark.parametrize("seed", [3, 11])
def test_physics_scenes_are_the_training_scenes(seed):
    objs, _ = SquareBottlesOnCoasters(distractors=3, split="test").layout(seed)
    ref = bottles_layout(seed, "test", 50, 2, 2, 3)
    assert [o.obj.category for o in objs] == [c for c, _, _ in ref]
    assert [o.obj.seed for o in objs] == [s for _, s, _ in ref]
    for o, (_, _, T) in zip(objs, ref):
        assert np.allclose(o.pose[:2, 3], T[:2, 3]) and np.allclose(o.pose[:3, :3], T[:3, :3])
    blocks, _ = SquareBlockOnBlock(split="test").layout(seed)
    assert [(b.obj.seed, b.pose[:2, 3].tolist()) for b in blocks] == \
        [(s, T[:2, 3].tolist()) for s, T in blocks_layout(seed, "test", 50, 2)]


def test_agent_acts_on_the_ur5_env_and_lifts_its_places():
    policy = DeepHSA(pegs_hierarchy(3), widths=(8, 16, 16), capacity=1, seed=0)
    agent = DeepHSAAgent(policy, top_n=1, place_clearance=0.01)
    assert isinstance(agent, Agent)
    env = physics_env({"domain": "pegs"})
    try:
        obs, _ = env.reset(seed=5)
        agent.reset()
        action = agent.act(obs)
        assert env.action_space.contains({"pose": np.clip(action["pose"], env.action_space["pose"].low,
                                                          env.action_space["pose"].high), "close": action["close"]})
        assert action["close"] == 1                                      # the hand is empty: close
        pts = scene_points(obs)
        assert len(pts) > 100 and pts[:, 2].min() > 0.003                # table points dropped
        want = policy.decide(pts, False, None, 0, 0.0, np.random.default_rng(0)).T_e
        assert np.allclose(action_pose(action), want, atol=1e-8)
        obs2, r, term, trunc, info = env.step(action)
        assert info["event"]["kind"] in ("grasp", "no-op")
        # a holding observation: the place pose is the policy's, 1 cm higher
        obs2 = dict(obs2, holding=1)
        place = agent.act(obs2)
        assert place["close"] == 0
        hand = agent.hand_image if agent.hand_image is not None else np.zeros((1, 32, 32), np.float32)
        want = policy.decide(scene_points(obs2), True, hand, int(obs2["t"]), 0.0, np.random.default_rng(0)).T_e
        assert action_pose(place)[2, 3] == pytest.approx(want[2, 3] + 0.01, abs=1e-8)
    finally:
        env.close()
