"""Tests for pptutor.rl.studies and the epsilon widget / RL pictures (data behind them, not pixels)."""
import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

from pptutor.envs.gridworld import GridWorld
from pptutor.rl import FiniteMDPEnv, fig_a1_mdp, q_learning, sarsa
from pptutor.rl.studies import VisitCounter, epsilon_study, learning_curves, smooth
from pptutor.viz.epsilon_widget import epsilon_caption, epsilon_widget, selected_caption
from pptutor.viz.rl_plots import curve_band, plot_grid, plot_learning_curves, plot_q_bars

TWO_TREASURES = ("1.S....", ".......", "......9")


def test_smooth_is_a_trailing_mean():
    np.testing.assert_allclose(smooth(np.array([1.0, 3.0, 5.0, 7.0]), 2), [1, 2, 4, 6])
    with pytest.raises(ValueError, match="window"):
        smooth(np.ones(3), 0)
    with pytest.raises(TypeError, match="window"):
        smooth(np.ones(3), 1.5)


def test_visit_counter_counts_every_observation():
    env = VisitCounter(FiniteMDPEnv(fig_a1_mdp()))
    res = q_learning(env, 50, 0.1, 0.5, seed=0)
    assert env.counts.sum() == 50 + res.lengths.sum()          # one per reset, one per step
    assert env.counts[0] == 50                                   # every episode starts at (t=0, s1)


def test_learning_curves_shape_and_seeding():
    curves = learning_curves(lambda: FiniteMDPEnv(fig_a1_mdp()), {"q": q_learning, "sarsa": sarsa},
                             30, seeds=[0, 1, 2], alpha=0.2, epsilon=0.1)
    assert set(curves) == {"q", "sarsa"} and curves["q"].shape == (3, 30)
    np.testing.assert_array_equal(curves["q"][1], q_learning(FiniteMDPEnv(fig_a1_mdp()), 30, 0.2, 0.1,
                                                             seed=1).returns)
    mean, std = curve_band(curves["q"], window=1)
    np.testing.assert_allclose(mean, curves["q"].mean(0))
    np.testing.assert_allclose(std, curves["q"].std(0, ddof=1))


def test_epsilon_study_shows_the_exploration_trade_off():
    grid = GridWorld(TWO_TREASURES, step_reward=0.0, horizon=50)
    study = epsilon_study(grid.env, [0.1, 1.0], 150, seeds=range(4), alpha=0.5)
    low, high = study
    # Q-learning is off-policy: exploring at random everywhere still learns the 9-point treasure ...
    assert high.greedy_return == pytest.approx(9.0)
    # ... but a little exploration settles for the near 1-point treasure
    assert low.greedy_return < 5.0
    # and exploring a lot is what takes the agent to the far treasure during training
    nine = grid.index[(2, 6)]
    assert high.visits[nine] > 5 * low.visits[nine]
    with pytest.raises(ValueError, match="epsilons"):
        epsilon_study(grid.env, [1.5], 1, seeds=[0])


def test_epsilon_widget_slider_switches_caption_and_picture():
    grid = GridWorld(TWO_TREASURES, step_reward=0.0, horizon=50)
    study = epsilon_study(grid.env, [0.0, 0.5, 1.0], 20, seeds=[0])
    w = epsilon_widget(grid, study)
    slider, captions, pictures = w.children
    assert selected_caption(w) == epsilon_caption(study[0])
    slider.value = "1.00"
    assert pictures.selected_index == 2 and selected_caption(w) == epsilon_caption(study[2])
    assert pictures.children[2].value[:4] == b"\x89PNG"
    assert "greedy return after training" in epsilon_caption(study[1])


def test_plots_draw_the_given_numbers():
    grid = GridWorld(["S.G"])
    ax = plot_grid(grid, np.array([-2.0, -1.0, 0.0]))
    assert [t.get_text() for t in ax.texts] == ["-2.0", "-1.0", "G"]
    ax = plot_learning_curves({"a": np.array([[0.0, 1.0], [2.0, 3.0]])}, window=1, optimum=3.0)
    np.testing.assert_allclose(ax.lines[0].get_ydata(), [1.0, 2.0])
    band = ax.collections[0].get_paths()[0].vertices[:, 1]             # mean +- sample std of (0, 2) and (1, 3)
    assert np.isclose(band.min(), 1 - np.sqrt(2)) and np.isclose(band.max(), 2 + np.sqrt(2))
    ax = plot_q_bars(np.array([1.0, 2.0]), {"x": np.array([1.5, 2.5])}, ["a", "b"])
    assert [p.get_height() for p in ax.patches] == [1.0, 2.0, 1.5, 2.5]
    with pytest.raises(ValueError, match="labels"):
        plot_q_bars(np.array([1.0, 2.0]), {}, ["a"])
    with pytest.raises(ValueError, match="curves"):
        plot_learning_curves({})


def test_results_table_renders_markdown_for_readers_and_text_for_nbval():
    from pptutor.viz.results_table import ResultsTable
    t = ResultsTable(["quantity", "ours"], [("rate", "0.94 [0.84, 0.98], n=50"), ("a|b", 3)])
    assert t._repr_markdown_().splitlines() == ["| quantity | ours |", "|---|---|",
                                                "| rate | 0.94 [0.84, 0.98], n=50 |", "| a\\|b | 3 |"]
    assert repr(t).splitlines()[1] == "rate | 0.94 [0.84, 0.98], n=50"
    with pytest.raises(ValueError, match="rows"):
        ResultsTable(["a", "b"], [("only one",)])
