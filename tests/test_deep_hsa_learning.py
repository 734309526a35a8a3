"""Deep HSA's learner: Monte Carlo targets, replay, top-n (Eq. 5.3), resumable training, a learnable bandit."""
import itertools

import numpy as np
import pytest
import torch

from pptutor.envs.sme_domain import MoveEffectDomain
from pptutor.hsa.deep import DeepHSA, ReplayMemory, monte_carlo_targets
from pptutor.hsa.deep_training import TrainSettings, Trainer, evaluate_policy, train
from pptutor.hsa.levels import Hierarchy, position_level
from pptutor.hsa.sampling import eq53_factor, top_n

torch.set_num_threads(1)        # two shared cores: more threads only wait for each other


def test_monte_carlo_targets_hand_worked():
    r = [1.0, 0.0, -1.0, 1.0]
    assert np.allclose(monte_carlo_targets(r, 0.0), r)                       # fn. 6: the stage's own reward
    assert np.allclose(monte_carlo_targets(r, 1.0), [1.0, 0.0, 0.0, 1.0])     # undiscounted sums to the end
    assert np.allclose(monte_carlo_targets(r, 0.5), [1 + 0 - 0.25 + 0.125, 0 - 0.5 + 0.25, -1 + 0.5, 1.0])


def test_replay_memory_drops_the_oldest_and_quantises_to_8_bits():
    mem = ReplayMemory(3, (1, 2, 2))
    for k in range(5):
        mem.add(np.full((1, 2, 2), k / 10), k, float(k))
    assert len(mem) == 3 and sorted(mem.actions.tolist()) == [2, 3, 4]
    x, a, y = mem.batch(50, np.random.default_rng(0))
    assert set(a.tolist()) == {2, 3, 4} and torch.all(y == a.float())
    assert torch.allclose(x[:, 0, 0, 0], a.float() / 10, atol=0.5 / 255)


def test_eq53_factor_clips_to_the_unit_interval():
    assert np.allclose(eq53_factor([-0.5, 0.0, 0.25, 1.0, 3.0]), [0, 0, 0.25, 1, 1])
    assert np.allclose(eq53_factor([2.0], q_min=0.0, q_max=4.0), [0.5])
    with pytest.raises(ValueError):
        eq53_factor([0.0], q_min=1.0, q_max=1.0)


def tiny_hierarchy(L=2, n_px=8):
    levels = tuple(position_level([0.2, 0.2, 0.2], [0.2 / 2 ** k, 0.2 / 2 ** k, 0.01], (2, 2, 1)) for k in range(L))
    T1 = np.eye(4)
    return Hierarchy(levels, levels, T1, n_px=n_px, table_z=None)


def test_top_n_ranks_paths_by_the_product_of_eq53():
    agent = DeepHSA(tiny_hierarchy(2), widths=(4, 4, 4), capacity=1)
    rng = np.random.default_rng(5)
    table = {}

    def fake_values(points, T_s, holding, l, hand_image=None, t=0):
        key = (l, tuple(np.round(T_s[:3, 3], 6)))
        if key not in table:
            table[key] = rng.uniform(-0.2, 1.2, 4)                  # some values outside [0, 1] get clipped
        return table[key], np.zeros((1, 8, 8), np.float32)

    agent.level_values = fake_values
    got = top_n(agent, np.zeros((0, 3)), False, n=16)
    # brute force over all 16 paths, independent of the beam
    brute = []
    for a1, a2 in itertools.product(range(4), range(4)):
        T = agent.h.grasp[0].pose(agent.h.T1, a1)
        q1 = fake_values(None, agent.h.T1, False, 0)[0][a1]
        q2 = fake_values(None, T, False, 1)[0][a2]
        brute.append(np.clip(q1, 0, 1) * np.clip(q2, 0, 1))
    assert np.allclose(sorted(brute, reverse=True), [c.p for c in got])
    best = int(np.argmax(brute))
    assert got[0].actions == [best // 4, best % 4]
    assert len(top_n(agent, np.zeros((0, 3)), False, n=3)) == 3


class BanditDomain(MoveEffectDomain):
    """One overt stage; reward 1 when the hand ends in the +x +y quadrant (an empty scene)."""

    t_max = 1

    def _layout(self, seed):
        pass

    def points(self):
        return np.zeros((0, 3))

    def _grasp(self, T):
        return float(T[0, 3] > 0 and T[1, 3] > 0)

    def n_placed(self):
        return 0

    def goal_reached(self):
        return False


def test_a_one_level_bandit_is_learned():
    torch.use_deterministic_algorithms(True)
    h = tiny_hierarchy(1)
    agent = DeepHSA(h, widths=(4, 4, 4), capacity=500, lr=0.01, seed=0)
    log = train(agent, BanditDomain(), TrainSettings(episodes=150, explore=100, greedy=20, batch=16, steps=2),
                seed=0, show_progress=False)
    assert np.mean(log.returns[-20:]) == 1.0                      # greedy at the end: always the rewarded cell
    assert np.mean(log.returns[:20]) < 0.6                         # random at the start: about 1/4
    ev = evaluate_policy(agent, BanditDomain(), range(10))
    assert ev["mean_return"] == 1.0 and ev["grasp_attempts"] == 10


def test_training_resumes_exactly(tmp_path):
    torch.use_deterministic_algorithms(True)
    settings = TrainSettings(episodes=8, explore=4, greedy=2, batch=4, steps=1)

    def fresh():
        return DeepHSA(tiny_hierarchy(2), widths=(4, 4, 4), capacity=50, seed=1)

    a = fresh()
    log_a = train(a, BanditDomain(), settings, seed=3, show_progress=False)
    path = tmp_path / "state.pt"
    b = fresh()
    tr = Trainer(b, BanditDomain(), settings, seed=3, state_path=path)
    for _ in range(4):
        tr.step()
    tr.save()
    c = fresh()                                                     # a new process would start here
    log_c = train(c, BanditDomain(), settings, seed=3, state_path=path, show_progress=False)
    assert log_c.returns == log_a.returns
    for key in a.networks:
        for p, q in zip(a.networks[key].parameters(), c.networks[key].parameters()):
            assert torch.equal(p, q)


def test_state_dict_round_trip_keeps_the_policy():
    a = DeepHSA(tiny_hierarchy(2), widths=(4, 4, 4), capacity=1, seed=2)
    b = DeepHSA(tiny_hierarchy(2), widths=(4, 4, 4), capacity=1, seed=9)
    x = np.random.default_rng(0).random((3, 1, 8, 8)).astype(np.float32)
    assert not np.allclose(a.q_values((0, 1), x), b.q_values((0, 1), x))
    b.load_state_dict(a.state_dict())
    assert np.array_equal(a.q_values((0, 1), x), b.q_values((0, 1), x))


def test_the_step_size_drops_at_decay_at():
    # Adam's first steps move every weight by about the step size (|m / sqrt(v)| = 1 for a steady
    # gradient sign), so the mean weight change per update falls tenfold at the drop
    torch.use_deterministic_algorithms(True)
    settings = TrainSettings(episodes=40, explore=0, greedy=0, batch=4, steps=1, decay_at=20, decay=0.1)
    assert [settings.lr_factor(i) for i in (0, 19, 20, 39)] == [1.0, 1.0, 0.1, 0.1]
    assert TrainSettings(episodes=5, greedy=0, decay_at=10).lr_factor(4) == 1.0           # a drop past the end never comes
    agent = DeepHSA(tiny_hierarchy(1), widths=(4, 4, 4), capacity=100, lr=1e-2, seed=0)
    tr = Trainer(agent, BanditDomain(), settings, seed=0)
    moves = []
    for _ in range(settings.episodes):
        before = [p.detach().clone() for p in agent.networks[(0, 0)].parameters()]
        tr.step()
        after = list(agent.networks[(0, 0)].parameters())
        moves.append(float(np.mean([(q.detach() - p).abs().mean() for p, q in zip(before, after)])))
    early, late = np.mean(moves[10:20]), np.mean(moves[20:30])
    assert 0.03 < late / early < 0.3
    assert all(g["lr"] == 1e-3 for g in agent.optimisers[(0, 0)].param_groups)
    assert agent.lr == 1e-2                                                    # the base step size is kept
    with pytest.raises(ValueError, match="decay"):
        TrainSettings(decay=1.5)


def test_resizing_a_memory_keeps_the_newest_entries_oldest_first():
    mem = ReplayMemory(4, (1, 1, 1))
    for k in range(6):                          # a full ring: 2, 3, 4, 5 stored as 4, 5, 2, 3
        mem.add(np.zeros((1, 1, 1)), k, float(k))
    mem.resize(7)
    assert mem.capacity == 7 and len(mem) == 4 and mem.actions[:4].tolist() == [2, 3, 4, 5]
    for k in range(6, 10):                      # fills the 3 free slots, then drops the oldest (2)
        mem.add(np.zeros((1, 1, 1)), k, float(k))
    assert len(mem) == 7 and sorted(mem.actions.tolist()) == list(range(3, 10))
    mem.resize(2)                               # shrinking keeps the two newest
    assert mem.actions.tolist() == [8, 9] and len(mem) == 2
    with pytest.raises(ValueError, match="capacity"):
        ReplayMemory(3, (1, 1, 1)).load(mem.state() | {"actions": np.zeros(5, np.int64)})


def test_memories_grow_at_grow_at_and_a_resume_across_it_is_exact(tmp_path):
    torch.use_deterministic_algorithms(True)
    settings = TrainSettings(episodes=12, explore=4, greedy=2, batch=4, steps=1, grow_at=6, grow_to=40)
    assert [settings.capacity(i, 4) for i in (0, 5, 6, 11)] == [4, 4, 40, 40]

    def fresh():
        return DeepHSA(tiny_hierarchy(2), widths=(4, 4, 4), capacity=4, seed=1)

    a = fresh()
    tr = Trainer(a, BanditDomain(), settings, seed=3)
    sizes = []
    for _ in range(settings.episodes):
        tr.step()
        sizes.append(len(a.memories[(0, 0)]))
    assert sizes[5] == 4 and sizes[-1] == 10 and a.capacity == 40      # one grasp per episode is remembered
    for stop in (6, 8):                          # a state saved just before, and one after the growth
        path = tmp_path / f"state{stop}.pt"
        b = fresh()
        tb = Trainer(b, BanditDomain(), settings, seed=3, state_path=path)
        for _ in range(stop):
            tb.step()
        tb.save()
        c = fresh()
        log_c = train(c, BanditDomain(), settings, seed=3, state_path=path, show_progress=False)
        assert log_c.returns == tr.log.returns and c.capacity == 40
        for key in a.networks:
            for p, q in zip(a.networks[key].parameters(), c.networks[key].parameters()):
                assert torch.equal(p, q)


class NeverHoldsDomain(BanditDomain):
    """Three overt stages in which every grasp fails and nothing in the (empty) scene changes."""

    t_max = 3

    def _grasp(self, T):
        return self._fail("nothing to hold")


def _pose(x):
    T = np.eye(4)
    T[0, 3] = x
    return T


def test_repeated_failures_counts_failed_grasps_at_the_failed_pose_just_before():
    from pptutor.hsa.deep import Decision
    from pptutor.hsa.deep_training import repeated_failures
    A, B = Decision(_pose(0.1)), Decision(_pose(0.2))
    assert repeated_failures([(False, A), (False, A), (False, B), (False, B)], False) == 2     # worked by hand
    assert repeated_failures([(False, A), (False, B), (False, A)], False) == 0                 # poses differ
    assert repeated_failures([(False, A), (True, A), (False, A)], False) == 0                  # held, then a place
    assert repeated_failures([(False, A), (False, A)], True) == 0                              # the second one held
    # a deterministic policy in a scene that a failed grasp leaves unchanged repeats itself every stage
    agent = DeepHSA(tiny_hierarchy(2), widths=(4, 4, 4), capacity=1, seed=4)
    greedy = evaluate_policy(agent, NeverHoldsDomain(), range(5))
    assert greedy["repeated_failures"] == 5 * 2 and greedy["failures"] == {"nothing to hold": 15}
    explore = evaluate_policy(agent, NeverHoldsDomain(), range(40), epsilon=1.0, rng=0)
    assert explore["repeated_failures"] < 20        # random poses: 16 per stage, a repeat 1 time in 16 (about 5)
