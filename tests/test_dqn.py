"""DQN (App. A.3.2, Alg A.4, Eqs A.7-A.8): targets worked by hand, replay pruning, learning on the cliff."""
import numpy as np
import pytest

from pptutor.envs.gridworld import GridWorld
from pptutor.rl.dqn import ReplayMemory, dqn_targets, linear_epsilon, train_dqn
from pptutor.rl.finite_mdp import value_iteration
from pptutor.rl.tabular import greedy_return


def test_q_learning_target_takes_the_max_and_stops_at_terminals():
    next_q = np.array([[1.0, 3.0, 2.0], [5.0, -1.0, 0.0]])
    y = dqn_targets([0.5, 1.0], next_q, [False, True], gamma=0.9)
    assert y == pytest.approx([0.5 + 0.9 * 3.0, 1.0])


def test_sarsa_target_uses_the_action_taken_not_the_best():
    next_q = np.array([[1.0, 3.0, 2.0], [5.0, -1.0, 0.0]])
    y = dqn_targets([0.0, -1.0], next_q, [False, False], gamma=1.0, next_actions=np.array([2, 1]))
    assert y == pytest.approx([2.0, -2.0])          # Q(s'1, a=2) = 2, r + Q(s'2, a=1) = -1 - 1


def test_targets_reject_bad_next_actions_and_shapes():
    with pytest.raises(ValueError, match="next_actions"):
        dqn_targets([0.0], [[1.0, 2.0]], [False], 1.0, next_actions=np.array([2]))
    with pytest.raises(ValueError, match="terminal"):
        dqn_targets([0.0, 1.0], [[1.0], [2.0]], [False], 1.0)


def test_replay_memory_drops_the_oldest_when_full():
    mem = ReplayMemory(3, 1)
    for k in range(5):
        mem.add([k], k, float(k), [k + 1], False)
    assert len(mem) == 3
    assert sorted(mem.action.tolist()) == [2, 3, 4]         # transitions 0 and 1 were pruned
    idx = mem.sample(100, np.random.default_rng(0))
    assert set(mem.action[idx].tolist()) <= {2, 3, 4}


def test_linear_epsilon_schedule():
    eps = linear_epsilon(1.0, 0.1, 10)
    assert [eps(0), eps(5), eps(10), eps(50)] == pytest.approx([1.0, 0.55, 0.1, 0.1])


def test_dqn_learns_the_cliff_edge_and_deep_sarsa_a_path_to_the_goal():
    world = GridWorld()
    env = world.env()
    optimum = greedy_return(env, value_iteration(world.mdp, 0.95), seed=0)
    assert optimum == -8.0                                    # up, six steps right, down
    kw = dict(gamma=0.95, target_every=25, lr=1e-3, updates_per_step=2, seed=0, max_steps=100)
    q = train_dqn(env, 200, rule="q", epsilon=linear_epsilon(1.0, 0.05, 100), **kw)
    assert greedy_return(env, q.q_values(np.eye(env.observation_space.n)), seed=0) == optimum
    s = train_dqn(env, 300, rule="sarsa", epsilon=linear_epsilon(1.0, 0.05, 150), **kw)
    ret = greedy_return(env, s.q_values(np.eye(env.observation_space.n)), seed=0)
    assert -14.0 <= ret <= -8.0                              # reaches the goal, never the pits (-20)
