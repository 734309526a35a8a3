"""Alg 4.2: the epsilon schedule of Sec. 4.2.2, experiences of one episode, resumable deterministic training."""
from pathlib import Path

import numpy as np
import pytest
import torch

from pptutor.agents.descriptor_sarsa import (DescriptorSarsaAgent, SarsaSettings, _play, epsilon_schedule,
                                             train_descriptor_sarsa)
from pptutor.envs.descriptor_mdp import DescriptorMDP
from pptutor.rl.descriptor_qnet import DescriptorQNetwork, ExperienceDatabase


def test_epsilon_falls_linearly_over_the_first_quarter_and_is_zero_at_the_end():
    eps = [epsilon_schedule(i, 24, greedy_rounds=3) for i in range(24)]
    assert eps[0] == 1.0 and eps[3] == pytest.approx(0.55) and eps[6] == pytest.approx(0.1)
    assert all(e == pytest.approx(0.1) for e in eps[6:21]) and eps[21:] == [0.0, 0.0, 0.0]
    # the dissertation's 70 rounds: 1.0 -> 0.1 over the first 17 (it says 18), 0 in the last 5
    d = [epsilon_schedule(i, 70, greedy_rounds=5) for i in range(70)]
    assert d[17] == pytest.approx(0.1) and d[16] > 0.1 and d[64] == pytest.approx(0.1) and d[65] == 0.0
    with pytest.raises(ValueError, match="round_index"):
        epsilon_schedule(24, 24)


def test_a_two_step_episode_stores_two_linked_experiences():
    from test_descriptor_mdp import _block_scene    # a block and one top grasp

    scene, picks = _block_scene()
    mdp = DescriptorMDP("bottles-isolation", split="test")
    mdp.use_scene(scene, picks)
    db = ExperienceDatabase(100)
    agent = DescriptorSarsaAgent(DescriptorQNetwork(mdp.n_places), rng=0)
    out = _play(mdp, agent, db, eps=0.0)
    db.flush()
    c = db.cols
    assert len(db) == 2 and not out["skipped"]
    img = c["a_img"][0]
    assert (c["s_img"][0], c["s_pl"][0]) == (-1, -1)                 # start: zero image, zero place
    assert (c["n_img"][0], c["n_pl"][0]) == (img, -1)                # after the pick: its descriptor
    assert c["na_img"][0] == -1 and c["na_pl"][0] == c["a_pl"][1]    # a' is the place taken next
    assert (c["s_img"][1], c["s_pl"][1]) == (img, -1) and db.terminal.tolist() == [False, True]
    assert db.reward[1] == out["reward"]


def test_training_resumes_where_it_stopped_and_gives_the_same_network(tmp_path: Path):
    st = SarsaSettings(rounds=2, episodes_per_round=4, episodes_per_scene=2, sgd_steps=5, max_experiences=100,
                       greedy_rounds=1)
    straight, _ = train_descriptor_sarsa(DescriptorMDP("bottles-isolation", n_samples=40), st)

    class Stop(Exception):
        pass

    def stop(record):
        raise Stop

    with pytest.raises(Stop):
        train_descriptor_sarsa(DescriptorMDP("bottles-isolation", n_samples=40), st, tmp_path, on_round=stop)
    resumed, hist = train_descriptor_sarsa(DescriptorMDP("bottles-isolation", n_samples=40), st, tmp_path)
    assert [h.round for h in hist] == [0, 1]
    for (k, a), b in zip(straight.state_dict().items(), resumed.state_dict().values()):
        assert torch.equal(a, b), k


def test_agent_acts_on_gymnasium_observations():
    net = DescriptorQNetwork(42)
    agent = DescriptorSarsaAgent(net, rng=0)
    obs = {"state_image": np.zeros((12, 24, 24), np.float32), "state_place": np.zeros(42, np.float32),
           "pick_images": np.random.default_rng(0).random((64, 12, 24, 24)).astype(np.float32),
           "pick_mask": np.r_[np.ones(5, np.int8), np.zeros(59, np.int8)], "holding": 0}
    assert 0 <= agent.act(obs) < 5
    obs["holding"], obs["pick_mask"] = 1, np.zeros(64, np.int8)
    assert 64 <= agent.act(obs) < 64 + 42
