"""Tests for pptutor.envs.gridworld: transitions, exact values by hand, gymnasium compliance."""
import warnings

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from pptutor.envs.gridworld import CLIFF, GridWorld
from pptutor.rl import greedy_return, q_learning, value_iteration


def test_corridor_values_by_hand():
    g = GridWorld(["S.G"])
    q = value_iteration(g.mdp)
    # from S: right, right = -2; bumping into the border first costs one more step
    np.testing.assert_allclose(q[0], [-3, -2, -3, -3])
    np.testing.assert_allclose(q[1], [-2, -1, -2, -3])
    np.testing.assert_allclose(q[2], 0)


def test_slip_moves_sideways_half_each():
    g = GridWorld(["...", "S.G", "..."], slip=0.2)
    s, up, down = g.index[(1, 1)], g.index[(0, 1)], g.index[(2, 1)]
    right = g.index[(1, 2)]
    T = g.mdp.transitions[s, 1]                     # action right from the centre
    assert T[right] == pytest.approx(0.8) and T[up] == pytest.approx(0.1) and T[down] == pytest.approx(0.1)


def test_walls_are_not_states_and_block_moves():
    g = GridWorld(["S#G", "..."])
    assert g.n_states == 5 and (0, 1) not in g.index
    assert g.mdp.transitions[g.start, 1, g.start] == 1.0          # right into the wall: stay
    assert value_iteration(g.mdp)[g.start].max() == -4.0           # down, right, right, up


def test_cliff_pits_end_the_episode_with_their_penalty():
    g = GridWorld(CLIFF, pit_reward=-20.0)
    pit = g.index[(3, 1)]
    assert g.mdp.terminal[pit] and g.mdp.rewards[g.start, 1, pit] == -20.0
    assert value_iteration(g.mdp)[g.start].max() == -8.0           # up, six rights, down
    assert g.policy_arrows(value_iteration(g.mdp))[3] == "\u2191XXXXXG"


def test_env_checks_and_q_learning_finds_the_shortest_path():
    g = GridWorld(["S....", ".###.", "...#.", ".#...", ".#..G"])
    env = g.env()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env, skip_render_check=True)
    res = q_learning(env, 300, 0.5, 0.1, seed=0)
    assert greedy_return(env, res.q, seed=0) == value_iteration(g.mdp)[g.start].max() == -8.0


def test_grid_values_layout():
    g = GridWorld(["S#", ".G"])
    out = g.grid_values(np.arange(3.0))
    assert np.isnan(out[0, 1]) and out[1, 1] == 2.0


@pytest.mark.parametrize("layout, match", [(["S.", "..."], "layout"), (["S.Q"], "layout"),
                                           (["..G"], "S"), (["S.."], "G")])
def test_bad_layouts(layout, match):
    with pytest.raises(ValueError, match=match):
        GridWorld(layout)


def test_a_single_string_is_not_a_layout():
    # "S.G" would otherwise read as three one-cell rows: a vertical corridor
    with pytest.raises(ValueError, match="layout"):
        GridWorld("S.G")
    with pytest.raises(ValueError, match="layout"):
        GridWorld(["S.G", 3])


def test_bad_slip():
    with pytest.raises(ValueError, match="slip"):
        GridWorld(["S.G"], slip=1.5)
