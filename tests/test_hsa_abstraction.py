"""Sense-move-effect observations with standard HSA (Sec. 5.3.1, Fig 5.6) and their gym wrapper."""
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from pptutor.envs.pegs_tabular import cell_index, sample_initial_states, step_batch
from pptutor.hsa.abstraction import (actions_to_cell, cell_codes, cell_of_actions, morton_code, observation_codes,
                                     octant_codes, octant_summaries, pack_grids, refine_focus, grid_contents,
                                     unpack_grids)
from pptutor.envs.pegs_hsa import SenseMoveEffectEnv


def _summ(pegs, disks, m, focus, level, faulty=False):
    scene = grid_contents(np.array([pegs]), np.array([disks]), m, faulty=faulty)
    return octant_summaries(scene, np.array([focus]), level)[0]


def test_hand_worked_octants_on_a_4_grid():
    peg, disk = cell_index([0, 0, 0], 4), cell_index([3, 3, 3], 4)
    s = _summ([peg], [disk], 4, [0, 0, 0], 0)
    assert s[:, 0].tolist() == [True] + [False] * 7          # the peg is in octant 0
    assert s[:, 1].tolist() == [False] * 7 + [True]          # the disk in octant 7
    assert s[:, 2].all()                                     # octants of 8 cells cannot fill
    s = _summ([peg], [disk], 4, [2, 2, 2], 1)                # zoom into octant 7: single cells
    assert not s[:, 0].any() and s[:, 1].tolist() == [False] * 7 + [True]
    assert s[:, 2].tolist() == [True] * 7 + [False]          # the disk cell is not empty


def test_placed_peg_is_hidden_by_the_sensor_and_shown_by_the_faulty_one():
    cell = cell_index([1, 1, 1], 2)
    good = _summ([cell], [cell], 2, [0, 0, 0], 0)
    bad = _summ([cell], [cell], 2, [0, 0, 0], 0, faulty=True)
    assert not good[:, :2].any() and good[:, 2].sum() == 7   # neither unplaced peg nor free disk
    assert bad[7, 0] and bad[7, 1] and bad[:, 2].sum() == 7


def test_held_peg_is_invisible_and_sets_h():
    scene = grid_contents(np.array([[8]]), np.array([[3]]), 2)
    assert scene.holding.tolist() == [True]
    s = octant_summaries(scene, np.zeros((1, 3), int), 0)[0]
    assert not s[:, 0].any() and s[3, 1]


@pytest.mark.parametrize("m,n", [(2, 2), (4, 2), (4, 30), (8, 3), (16, 3)])
def test_fast_codes_equal_reference_summaries_on_random_states(m, n):
    rng = np.random.default_rng(m * 10 + n)
    pegs, disks = sample_initial_states(rng, 300, m, n)
    for _ in range(3):
        targets = np.concatenate([pegs, disks], 1)[np.arange(300), rng.integers(0, 2 * n, 300)] % m ** 3
        pegs, _ = step_batch(pegs, disks, targets, m)
    for faulty in (False, True):
        scene = grid_contents(pegs, disks, m, faulty=faulty)
        focus, prefix = np.zeros((300, 3), int), np.zeros(300, int)
        for level in range(int(np.log2(m))):
            ref = octant_summaries(scene, focus, level)
            assert (observation_codes(scene, prefix, level) == pack_grids(ref)).all()
            assert (unpack_grids(pack_grids(ref)) == ref).all()
            a = rng.integers(0, 8, 300)
            focus, prefix = refine_focus(focus, level, a, m), prefix * 8 + a
        assert (morton_code(focus, m) == prefix).all()


def test_actions_to_cell_round_trips_and_matches_refine_focus():
    m = 8
    for cell in range(m ** 3):
        acts = actions_to_cell(cell, m)
        assert cell_of_actions(acts, m) == cell
    assert actions_to_cell(cell_index([7, 0, 4], 8), 8) == [5, 4, 4]
    with pytest.raises(ValueError):
        actions_to_cell(512, 8)


def test_deictic_codes_equal_last_level_lookahead_codes():
    rng = np.random.default_rng(3)
    m = 4
    pegs, disks = sample_initial_states(rng, 50, m, 3)
    pegs, _ = step_batch(pegs, disks, pegs[:, 0], m)
    pegs, _ = step_batch(pegs, disks, disks[:, 1], m)   # one peg placed on a disk
    scene = grid_contents(pegs, disks, m)
    codes = cell_codes(scene)
    for cell in rng.integers(0, m ** 3, 20):
        acts = actions_to_cell(int(cell), m)
        focus = refine_focus(np.zeros(3, int), 0, acts[0], m)
        last = octant_codes(octant_summaries(scene, np.broadcast_to(focus, (50, 3)), 1))[:, acts[1]]
        assert (codes[:, cell] == last).all()
    assert set(np.unique(codes)) <= {0, 1, 2, 4}


@pytest.mark.parametrize("variant", ["standard", "faulty", "lookahead", "deictic"])
def test_sense_move_effect_env_passes_checker(variant):
    check_env(SenseMoveEffectEnv(4, 2, variant), skip_render_check=True)


def test_env_walks_levels_then_acts_on_the_focus_cell():
    env = SenseMoveEffectEnv(8, 1)
    env.reset(seed=0)
    peg, disk = cell_index([5, 1, 6], 8), cell_index([0, 7, 2], 8)
    env.set_state([peg], [disk])
    rewards = []
    for target in (peg, disk):
        for level, a in enumerate(actions_to_cell(target, 8)):
            obs, r, term, _, info = env.step(a)
            rewards.append(r)
            if level < 2:
                assert obs[0] == level + 1 and r == 0
    assert rewards == [0, 0, 0, 0, 0, 1.0] and term and info["cell"] == disk


def test_bad_variant_and_action_raise():
    with pytest.raises(ValueError, match="variant"):
        SenseMoveEffectEnv(4, 1, "bogus")
    env = SenseMoveEffectEnv(4, 1)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(8)


def test_observe_rejects_bad_arguments_naming_them():
    from pptutor.hsa.abstraction import observe
    with pytest.raises(ValueError, match="m must"):
        observe([0], [63], 0, [0, 0, 0], 0, 6)
    with pytest.raises(ValueError, match="level"):
        observe([0], [63], 0, [0, 0, 0], 2, 4)
    with pytest.raises(ValueError, match="focus"):
        observe([0], [63], 0, [1, 0, 0], 1, 4)       # not a corner of a level-1 cube (side 2)
    with pytest.raises(ValueError, match="pegs"):
        observe([70], [63], 0, [0, 0, 0], 0, 4)
    with pytest.raises(ValueError, match="disks"):
        observe([0, 1], [63], 0, [0, 0, 0], 0, 4)
    with pytest.raises(TypeError, match="cell"):
        actions_to_cell(5.5, 4)
    assert observe([0], [63], 0, [2, 0, 2], 1, 4)[:3] == (1, 0, 0)


@pytest.mark.parametrize("variant", ["standard", "faulty", "lookahead", "deictic"])
def test_every_observation_of_an_episode_lies_in_the_observation_space(variant):
    env = SenseMoveEffectEnv(4, 2, variant)
    env.action_space.seed(1)
    obs, _ = env.reset(seed=1)
    seen, term = [obs], False
    while not term:
        obs, _, term, _, _ = env.step(env.action_space.sample())
        seen.append(obs)
    assert seen[-1][0 if variant == "deictic" else 1] == 4          # the final observation has t = t_max
    assert all(env.observation_space.contains(o) for o in seen)
