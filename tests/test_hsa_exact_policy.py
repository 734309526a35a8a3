"""Exact returns of observation-only policies on tabular pegs on disks (Sec. 5.3.1, Fig 5.7 left)."""
from math import comb

import numpy as np
import pytest

from pptutor.envs.pegs_tabular import PegsOnDisksEnv, sample_initial_states
from pptutor.hsa.abstraction import cell_of_actions, observe, refine_focus
from pptutor.hsa.exact_policy import (exact_policy_return, first_octant, initial_layouts, n_initial_layouts,
                                      policy_returns, sampled_policy_return, two_peg_policy)


@pytest.mark.parametrize("m,n,count", [(2, 1, 8 * 7), (2, 2, 28 * 15), (4, 1, 64 * 63)])
def test_every_initial_layout_is_listed_once(m, n, count):
    pegs, disks = initial_layouts(m, n)
    assert n_initial_layouts(m, n) == len(pegs) == count == comb(m ** 3, n) * comb(m ** 3 - n, n)
    both = np.concatenate([pegs, disks], axis=1)
    assert all(len(set(row)) == 2 * n for row in both.tolist())              # distinct cells
    assert len({tuple(r) for r in both.tolist()}) == count                     # no layout twice


def test_first_octant_takes_the_lowest_bit_of_the_first_non_empty_mask():
    got = first_octant(np.array([0, 0b0110, 0]), np.array([0b1000, 0b1, 0]), np.array([0, 0, 0]))
    assert got.tolist() == [3, 1, 0]


def _play_one(policy, pegs, disks, m, variant):
    """The same policy, one episode through the gym env and :func:`observe` (another code path)."""
    env = PegsOnDisksEnv(m, len(pegs))
    env.reset(seed=0)
    env.set_state(pegs, disks)
    L, total = int(np.log2(m)), 0.0
    for t in range(2 * len(pegs)):
        focus, acts = np.zeros(3, dtype=np.int64), []
        for level in range(L):
            lev, tt, h, code = observe(env.pegs, env.disks, t, focus, level, m, variant)
            a = int(policy(np.array([code]), lev, tt, np.array([h]))[0])
            acts.append(a)
            focus = refine_focus(focus, level, a, m)
        total += env.step(cell_of_actions(acts, m))[1]
    return total


@pytest.mark.parametrize("variant", ["standard", "faulty"])
def test_batched_play_agrees_with_one_episode_at_a_time(variant):
    rng = np.random.default_rng(3)
    pegs, disks = sample_initial_states(rng, 40, 4, 2)
    batched = policy_returns(two_peg_policy, pegs, disks, 4, variant)
    lazy = policy_returns(lambda c, l, t, h: np.zeros(len(c), dtype=int), pegs, disks, 4, variant)
    for i in range(len(pegs)):
        assert batched[i] == _play_one(two_peg_policy, pegs[i], disks[i], 4, variant)
    assert (lazy == 0).all()      # always octant 0 = always cell 0: a peg there is lifted and put back, no disk


def test_a_policy_that_ignores_the_sensor_is_reported_below_the_optimum():
    res = exact_policy_return(lambda c, l, t, h: np.zeros(len(c), dtype=int), 2, 1)
    assert res.mean_return == 0.0 and res.n_below_optimum == res.n_layouts == 56 and not res.reaches_optimum


@pytest.mark.parametrize("variant", ["standard", "faulty"])
def test_two_peg_policy_reaches_the_optimum_from_every_layout_of_small_grids(variant):
    for m, n in ((2, 1), (2, 2), (4, 1)):
        res = exact_policy_return(two_peg_policy, m, n, variant)
        assert res.reaches_optimum and res.mean_return == n
    res = sampled_policy_return(two_peg_policy, 4, 2, 20_000, seed=1, variant=variant)
    assert res.reaches_optimum and res.n_layouts == 20_000


def test_too_many_layouts_are_refused():
    with pytest.raises(ValueError, match="layouts"):
        initial_layouts(8, 2)
