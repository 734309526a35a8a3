"""Q-network of Sec. 4.1.5 and the labelled experience database of Alg 4.2 (lines 17, 20-22)."""
import numpy as np
import pytest
import torch

from pptutor.rl.descriptor_qnet import DescriptorQNetwork, ExperienceDatabase, fit_labels, label_database, q_values
from pptutor.rl.dqn import set_deterministic

set_deterministic(1)

SHAPE = (12, 24, 24)


def _constant(net: DescriptorQNetwork, c: float) -> DescriptorQNetwork:
    last = net.head[-1]
    with torch.no_grad():
        last.weight.zero_()
        last.bias.fill_(c)
    return net


def _two_step_db(n_episodes: int, rng) -> ExperienceDatabase:
    db = ExperienceDatabase(10_000, SHAPE)
    for _ in range(n_episodes):
        i = db.add_image(rng.random(SHAPE))
        j = int(rng.integers(42))
        db.add((-1, -1), (i, -1), 0.0, (i, -1), (-1, j), False)           # pick: s = 0, s' = (I, 0)
        db.add((i, -1), (-1, j), float(rng.random() < 0.5), (-1, -1), (-1, -1), True)   # place, terminal
    return db


def test_output_is_one_value_per_input_and_the_action_is_an_input():
    net = DescriptorQNetwork(42)
    x = torch.rand(5, *SHAPE)
    pl = torch.zeros(5, 42)
    q = net(x, pl, x, pl)
    assert q.shape == (5,)
    other = net(x, pl, torch.rand(5, *SHAPE), pl)
    assert not torch.allclose(q, other)        # a different action image changes the value


def test_labels_are_reward_plus_gamma_times_next_value_and_reward_alone_at_the_end():
    rng = np.random.default_rng(0)
    db = _two_step_db(10, rng)
    net = _constant(DescriptorQNetwork(42), 0.3)
    y = label_database(net, db, gamma=0.9)
    assert y[0::2] == pytest.approx(0.0 + 0.9 * 0.3, abs=1e-6)        # grasp entries bootstrap
    assert y[1::2] == pytest.approx(db.reward[1::2].astype(float))   # place entries: r only


def test_fitting_drives_the_network_to_the_labels():
    rng = np.random.default_rng(1)
    db = _two_step_db(20, rng)
    torch.manual_seed(0)
    net = DescriptorQNetwork(42, seed=0)
    labels = np.full(len(db), 0.7)
    losses, _ = fit_labels(net, db, labels, 300, np.random.default_rng(0), lr=3e-3)
    assert losses[-1] < 1e-3 < losses[0]
    img = db.images(np.array([db.cols["s_img"][1]]))[0].numpy()     # a state seen in training: (I, 0)
    q = q_values(net, img, np.zeros(42), action_places=np.arange(42))
    assert np.all(np.abs(q - 0.7) < 0.1)


def test_cached_values_equal_the_plain_forward_pass():
    net = DescriptorQNetwork(42, seed=3)
    rng = np.random.default_rng(2)
    s_img = rng.random(SHAPE).astype(np.float32)
    s_pl = np.eye(42, dtype=np.float32)[5]
    q = q_values(net, s_img, s_pl, action_places=np.array([0, 7, 41]))
    pl = torch.zeros(3, 42)
    pl[[0, 1, 2], [0, 7, 41]] = 1
    with torch.no_grad():
        ref = net(torch.from_numpy(s_img)[None].expand(3, -1, -1, -1), torch.from_numpy(s_pl)[None].expand(3, -1),
                  torch.zeros(3, *SHAPE), pl).numpy()
    assert q == pytest.approx(ref, abs=1e-6)
    picks = rng.random((4, *SHAPE)).astype(np.float32)
    qp = q_values(net, s_img, s_pl, action_images=picks)
    with torch.no_grad():
        refp = net(torch.from_numpy(s_img)[None].expand(4, -1, -1, -1), torch.from_numpy(s_pl)[None].expand(4, -1),
                   torch.from_numpy(picks), torch.zeros(4, 42)).numpy()
    assert qp == pytest.approx(refp, abs=1e-6)


def test_pruning_keeps_the_newest_experiences_and_drops_unreferenced_images():
    db = _two_step_db(6, np.random.default_rng(3))     # 12 experiences, images 0..5
    db.max_experiences = 5
    db.prune()
    assert len(db) == 5
    assert db.cols["a_img"][-2:].tolist() == [5, -1]      # the last episode's pick and place survive
    assert db.n_images() == 3                              # images 3, 4, 5 are still referred to
    assert np.allclose(db.images(np.array([5, -1]))[1].numpy(), 0.0)


def test_bad_arguments_are_named():
    db = _two_step_db(1, np.random.default_rng(0))
    net = DescriptorQNetwork(42)
    with pytest.raises(ValueError, match="labels"):
        fit_labels(net, db, np.zeros(3), 1, 0)
    with pytest.raises(ValueError, match="image"):
        db.add_image(np.zeros((12, 8, 8)))
    with pytest.raises(ValueError, match="exactly one"):
        q_values(net, np.zeros(SHAPE), np.zeros(42))
