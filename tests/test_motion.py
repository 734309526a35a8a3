"""Joint-space planning: straight lines, RRT-Connect, shortcutting, time scaling."""
import numpy as np
import pytest

from pptutor.planning.motion import (BoxWorld, interpolate, path_is_free, path_length, plan, rrt_connect,
                                     rrt_extend, segment_is_free, shortcut, steer, time_parametrize)


def wall_with_gap(q) -> bool:
    """2-D world: a wall at x in [-0.1, 0.1] blocks y < 0.6; free elsewhere inside [-1, 1]^2."""
    x, y = q
    return not (abs(x) <= 0.1 and y < 0.6)


def inflated_wall(q) -> bool:
    """The same wall grown by 0.02 on every side: planning against it leaves room for discretization."""
    x, y = q
    return not (abs(x) <= 0.12 and y < 0.62)


def test_interpolate_respects_the_resolution_and_keeps_ends():
    pts = interpolate([0, 0], [1.0, -0.25], 0.1)
    assert len(pts) == 11
    assert np.allclose(pts[0], [0, 0]) and np.allclose(pts[-1], [1.0, -0.25])
    assert np.max(np.abs(np.diff(pts, axis=0))) <= 0.1 + 1e-12


def test_straight_segment_through_the_wall_is_blocked_and_above_it_free():
    assert not segment_is_free(wall_with_gap, [-0.5, 0.0], [0.5, 0.0])
    assert segment_is_free(wall_with_gap, [-0.5, 0.8], [0.5, 0.8])


def test_thin_obstacle_between_samples_is_found_at_fine_resolution():
    def thin(q):
        return not (0.5 < q[0] < 0.51)
    assert segment_is_free(thin, [0.0], [1.0], resolution=0.3)  # coarse check misses it
    assert not segment_is_free(thin, [0.0], [1.0], resolution=0.005)


def test_steer_stops_at_step_or_at_target():
    assert np.allclose(steer([0, 0], [3, 4], 1.0), [0.6, 0.8])
    assert np.allclose(steer([0, 0], [0.3, 0.4], 1.0), [0.3, 0.4])


def test_rrt_extend_adds_a_node_from_the_nearest_one_or_refuses_when_blocked():
    nodes, parents = [np.array([-0.5, 0.0]), np.array([-0.5, 0.5])], [-1, 0]
    i = rrt_extend(nodes, parents, np.array([-0.5, 1.0]), wall_with_gap, step=0.2)
    assert i == 2 and parents[2] == 1 and np.allclose(nodes[2], [-0.5, 0.7])
    assert rrt_extend(nodes, parents, np.array([0.5, 0.0]), wall_with_gap, step=2.0) is None
    assert len(nodes) == 3


def test_rrt_connect_goes_around_the_wall_and_every_path_is_free_under_a_dense_check():
    for seed in range(5):
        rng = np.random.default_rng(seed)
        path = rrt_connect([-0.5, 0.0], [0.5, 0.0], inflated_wall, rng, [-1, -1], [1, 1], step=0.2)
        assert path is not None
        assert np.allclose(path[0], [-0.5, 0.0]) and np.allclose(path[-1], [0.5, 0.0])
        assert path_is_free(wall_with_gap, path, resolution=0.002)
        assert np.max(path[:, 1]) >= 0.6  # it had to pass above the wall
        short = shortcut(path, inflated_wall, rng, iters=100)
        assert path_is_free(wall_with_gap, short, resolution=0.002)
        assert path_length(short) <= path_length(path) + 1e-12
        # the shortest path over the wall's tip (0.1, 0.6) has length 2*hypot(0.4, 0.6) + 0.2
        assert path_length(short) >= 2 * np.hypot(0.4, 0.6) + 0.2 - 1e-9


def test_rrt_connect_returns_none_when_goal_is_walled_off_within_the_iteration_budget():
    def boxed(q):
        return not (0.3 < np.max(np.abs(q - np.array([0.5, 0.5]))) < 0.4)
    rng = np.random.default_rng(0)
    assert rrt_connect([-0.0, 0.0], [0.5, 0.5], boxed, rng, [-1, -1], [1, 1], max_iters=200) is None


def test_plan_is_deterministic_for_a_seed():
    a = plan([-0.5, 0.0], [0.5, 0.0], wall_with_gap, np.random.default_rng(7), [-1, -1], [1, 1])
    b = plan([-0.5, 0.0], [0.5, 0.0], wall_with_gap, np.random.default_rng(7), [-1, -1], [1, 1])
    assert np.array_equal(a, b)


def test_time_parametrization_respects_limits_and_passes_through_the_waypoints():
    path = np.array([[0.0, 0.0], [1.0, -0.5], [1.0, 0.5]])
    dt = 0.004
    t, q, qd = time_parametrize(path, v_max=1.0, a_max=2.0, dt=dt)
    assert np.allclose(q[0], path[0]) and np.allclose(q[-1], path[-1])
    assert np.all(np.abs(qd) <= 1.0 + 1e-9)
    acc = np.diff(qd, axis=0) / dt
    assert np.max(np.abs(acc)) <= 2.0 * 1.02
    assert any(np.allclose(x, path[1]) for x in q)  # rest at the middle waypoint
    # first segment: |dq| = 1, limited by speed: T = 15/8 s
    assert t[np.flatnonzero(np.all(np.abs(q - path[1]) < 1e-12, axis=1))[0]] == pytest.approx(15 / 8, abs=dt)
    # velocity is the derivative of position
    assert np.allclose(np.gradient(q[:, 0], dt)[5:-5], qd[5:-5, 0], atol=0.01)


def test_bad_inputs_raise():
    with pytest.raises(ValueError, match="resolution"):
        interpolate([0], [1], 0.0)
    with pytest.raises(TypeError, match="rng"):       # no hidden global generator
        rrt_connect([0, 0], [1, 1], wall_with_gap, None, [-1, -1], [1, 1])
    with pytest.raises(ValueError, match="q0"):
        interpolate([np.nan], [1])
    with pytest.raises(ValueError, match="step"):
        steer([0, 0], [1, 1], -0.1)
    with pytest.raises(ValueError, match="step"):
        rrt_connect([0, 0], [1, 1], wall_with_gap, np.random.default_rng(0), [-1, -1], [1, 1], step=0.0)
    with pytest.raises(ValueError, match="upper"):
        rrt_connect([0, 0], [1, 1], wall_with_gap, np.random.default_rng(0), [1, 1], [-1, -1])
    with pytest.raises(ValueError, match="lower"):
        rrt_connect([0, 0], [1, 1], wall_with_gap, np.random.default_rng(0), [-1], [1])
    with pytest.raises(TypeError, match="rng"):
        shortcut([[0, 0], [1, 1], [2, 2]], wall_with_gap, 3.5)
    with pytest.raises(ValueError, match="path"):
        path_length([0.0, 1.0])
    with pytest.raises(ValueError, match="nodes"):
        rrt_extend([], [], [0.0, 0.0], wall_with_gap, 0.1)
    for v_max in (0.0, -1.0, np.nan, [1.0, 1.0, 1.0]):
        with pytest.raises(ValueError, match="v_max"):
            time_parametrize([[0, 0], [1, 1]], v_max, 1.0, 0.01)
    with pytest.raises(ValueError, match="path"):
        time_parametrize([[0, 0], [np.nan, 1]], 1.0, 1.0, 0.01)
    with pytest.raises(ValueError, match="lower and upper"):
        BoxWorld([[np.nan, 0.0]], [[1.0, 1.0]])


def test_box_world_exact_segment_test_agrees_with_dense_sampling():
    rng = np.random.default_rng(5)
    for _ in range(50):
        c = rng.uniform(-1, 1, (3, 2))
        w = BoxWorld(c - rng.uniform(0.05, 0.3, (3, 2)), c + rng.uniform(0.05, 0.3, (3, 2)))
        q0, q1 = rng.uniform(-1.5, 1.5, (2, 2))
        inside = w.segment_hits(q0, q1)
        s = np.linspace(0, 1, 20001)
        pts = q0 + s[:, None] * (q1 - q0)
        hit = np.all((pts[:, None, :] >= w.lower) & (pts[:, None, :] <= w.upper), axis=2)  # (P, m)
        assert np.allclose(hit.mean(axis=0), inside, atol=2e-4)
    # hand-worked: the unit box, segment along x through its middle spends half its length inside
    w = BoxWorld([[0.0, 0.0]], [[1.0, 1.0]])
    assert w.segment_hits([-0.5, 0.5], [1.5, 0.5])[0] == pytest.approx(0.5)
    assert w.segment_hits([-0.5, 1.5], [1.5, 1.5])[0] == 0.0
    assert not w([0.5, 0.5]) and w([2.0, 0.5])


def test_continuous_time_scaling_does_not_stop_at_inner_waypoints():
    path = interpolate([0.0, 0.0], [1.0, 0.5], 0.05)   # 21 collinear waypoints
    dt = 0.004
    t_stop, _, _ = time_parametrize(path, 1.0, 2.0, dt)
    t, q, qd = time_parametrize(path, 1.0, 2.0, dt, stop_at_waypoints=False)
    assert np.allclose(q[0], path[0]) and np.allclose(q[-1], path[-1])
    assert t[-1] < 0.5 * t_stop[-1]
    assert np.all(np.abs(qd) <= 1.0 + 1e-9)
    # one quintic over the whole line: duration 15/8 * 1 rad / 1 rad/s
    assert t[-1] == pytest.approx(15 / 8, abs=dt)
    assert np.allclose(np.gradient(q[:, 0], dt)[3:-3], qd[3:-3, 0], atol=0.01)
