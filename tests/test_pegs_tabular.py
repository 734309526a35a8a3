"""Ground MDP of tabular pegs on disks (Sec. 5.3.1): counts, dynamics, gym API."""
from itertools import combinations

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from pptutor.envs.pegs_tabular import (PegsOnDisksEnv, cell_coords, cell_index, ground_state_count,
                                       hsa_state_bound, sample_initial_states, step_batch, validate_grid)


@pytest.mark.parametrize("m,n", [(6, 1), (0, 1), (1, 1), (12, 2), (4, 0), (2, 5)])
def test_bad_sizes_raise_value_error(m, n):
    with pytest.raises(ValueError):
        validate_grid(m, n)
    with pytest.raises(ValueError):
        PegsOnDisksEnv(m, n)


def test_non_int_sizes_raise_type_error():
    with pytest.raises(TypeError, match="m"):
        ground_state_count(4.0, 1)
    with pytest.raises(TypeError, match="n"):
        hsa_state_bound(4, True)


def test_eq_5_1_matches_brute_force_enumeration_on_a_2_grid():
    cells = range(8)
    hand = 8
    count = 0
    for pegs in combinations(list(cells) + [hand], 2):
        for disks in combinations(cells, 2):
            count += 4  # t = 0..3 (t_max = 2n = 4)
    assert ground_state_count(2, 2) == count == 36 * 28 * 4
    assert ground_state_count(2, 1) == 9 * 8 * 2


def test_counts_for_the_dissertation_example_have_the_quoted_orders_of_magnitude():
    ground_table = ground_state_count(16, 3) * 16 ** 3
    hsa_table = hsa_state_bound(16, 3) * 8
    assert hsa_state_bound(16, 3) == 2 ** 25 * 4 * 6
    assert 24 <= np.log10(float(ground_table)) < 25     # "on the order of 10^24"
    assert 9 <= np.log10(float(hsa_table)) < 10         # "on the order of 10^9"


def test_cell_index_and_coords_are_inverse():
    idx = np.arange(512)
    assert (cell_index(cell_coords(idx, 8), 8) == idx).all()
    assert cell_index([1, 2, 3], 4) == (1 * 4 + 2) * 4 + 3


def test_hand_worked_grasp_place_remove_sequence():
    env = PegsOnDisksEnv(2, 1)
    env.reset(seed=0)
    env.set_state(pegs=[0], disks=[7], t=0)
    _, r, term, _, _ = env.step(3)          # empty hand, empty cell: nothing happens
    assert r == 0 and env.pegs.tolist() == [0] and not term
    env.set_state(pegs=[0], disks=[7], t=0)
    _, r, _, _, _ = env.step(0)             # grasp the peg
    assert r == 0 and env.pegs.tolist() == [8]
    _, r, term, _, _ = env.step(7)          # place it on the disk
    assert r == 1 and env.pegs.tolist() == [7] and term
    env.set_state(pegs=[7], disks=[7], t=0)
    _, r, _, _, _ = env.step(7)             # lifting a placed peg costs 1
    assert r == -1 and env.pegs.tolist() == [8]


def test_holding_over_another_peg_changes_nothing():
    pegs, r = step_batch(np.array([[8, 3]]), np.array([[5, 6]]), np.array([3]), 2)
    assert pegs.tolist() == [[8, 3]] and r.tolist() == [0.0]
    pegs, r = step_batch(np.array([[8, 3]]), np.array([[5, 6]]), np.array([6]), 2)
    assert pegs.tolist() == [[6, 3]] and r.tolist() == [1.0]


@pytest.mark.parametrize("m,n", [(4, 2), (16, 3), (2, 4)])
def test_initial_states_use_distinct_cells_and_no_peg_starts_placed(m, n):
    pegs, disks = sample_initial_states(np.random.default_rng(1), 500, m, n)
    both = np.concatenate([pegs, disks], axis=1)
    assert both.min() >= 0 and both.max() < m ** 3
    assert all(len(set(row)) == 2 * n for row in both.tolist())


def test_return_of_any_policy_equals_pegs_left_on_disks():
    rng = np.random.default_rng(2)
    m, n = 4, 3
    pegs, disks = sample_initial_states(rng, 2000, m, n)
    total = np.zeros(2000)
    for _ in range(2 * n):
        # aim at objects half of the time so that grasps and places really happen
        targets = np.where(rng.random(2000) < 0.5, rng.integers(0, m ** 3, 2000),
                           np.concatenate([pegs, disks], 1)[np.arange(2000), rng.integers(0, 2 * n, 2000)] % m ** 3)
        pegs, r = step_batch(pegs, disks, targets, m)
        total += r
    on_disks = (pegs[:, :, None] == disks[:, None, :]).any(axis=2).sum(axis=1)
    assert (total == on_disks).all() and total.max() <= n and (total > 0).any()


def test_gym_env_checker_passes():
    check_env(PegsOnDisksEnv(4, 2), skip_render_check=True)


@pytest.mark.parametrize("pegs,disks,err", [([0.5], [7], ValueError), ([np.nan], [7], ValueError),
                                            (["a"], [7], TypeError), ([0], [8], ValueError),
                                            ([9], [7], ValueError), ([0, 1], [7], ValueError)])
def test_set_state_rejects_bad_layouts_naming_them(pegs, disks, err):
    env = PegsOnDisksEnv(2, 1)
    env.reset(seed=0)
    with pytest.raises(err, match="pegs|disks"):
        env.set_state(pegs, disks)


@pytest.mark.parametrize("action,err", [(1.5, TypeError), (True, TypeError), ("3", TypeError), (8, ValueError)])
def test_step_rejects_non_cell_actions(action, err):
    env = PegsOnDisksEnv(2, 1)
    env.reset(seed=0)
    with pytest.raises(err, match="action"):
        env.step(action)
    assert env.step(np.int64(3))[1] == 0.0   # numpy ints (what action_space.sample gives) are fine


def test_sample_initial_states_rejects_bad_rng_and_batch():
    with pytest.raises(TypeError, match="rng"):
        sample_initial_states(0, 5, 4, 1)
    with pytest.raises(ValueError, match="batch"):
        sample_initial_states(np.random.default_rng(0), -1, 4, 1)


def test_initial_states_do_not_depend_on_the_order_argpartition_returns(monkeypatch):
    """numpy's partition kernels differ by CPU; the layouts drawn must not (portable stored outputs)."""
    want = sample_initial_states(np.random.default_rng(4), 50, 4, 2)
    real = np.argpartition

    def reversed_partition(a, kth, axis=-1):
        out = real(a, kth, axis=axis)
        out[:, :kth + 1] = out[:, kth::-1].copy()       # a different, equally valid order of the same sets
        return out
    monkeypatch.setattr(np, "argpartition", reversed_partition)
    got = sample_initial_states(np.random.default_rng(4), 50, 4, 2)
    assert all((w == g).all() for w, g in zip(want, got))
