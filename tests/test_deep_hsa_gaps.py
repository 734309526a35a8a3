"""Chapter 08 gaps: lookahead deep HSA, n-trial sampling, the 6-DoF blocks' partial credit, Table 5.5/5.6 drivers.

Every expected value below is worked out by hand from the definitions (Sec. 5.2.3, Sec. 5.3.4 and the
docstring of :mod:`pptutor.envs.sme_blocks`) or is a property any correct answer has; none is read back
from the code under test.
"""
import json
import os

import numpy as np
import pytest
import torch
from torch import nn

from pptutor.envs.sme_blocks import BlocksDomain, blocks_hierarchy
from pptutor.envs.sme_bottles import object_model
from pptutor.geometry.transforms import rotation_about_x, rotation_about_z, translation
from pptutor.hsa.deep import DeepHSA
from pptutor.hsa.levels import Hierarchy, position_level, rotation_level
from pptutor.hsa.sampling import n_trial, shifted_level
from pptutor.stats import wilson_interval

torch.set_num_threads(1)

EMPTY = np.zeros((0, 3))
DOWN = np.diag([1.0, -1.0, -1.0])          # hand approach straight down: hand y = -world y


# ------------------------------------------------------------------------------------------------
# 1. lookahead vs standard (Sec. 5.2.3) on a hand-built two-level case
# ------------------------------------------------------------------------------------------------
# Level 1: 2 x 2 positions over 20 cm (offsets (+-5, +-5, 0) cm, output order (z, x, y): a = 2 ix + iy).
# Level 2: two rotations about the sensor z axis, -45 and +45 degrees.  One scene point at world
# (8, -5, 0) cm, T1 = identity, 8 px images, lookahead box 10 cm, no table.
POINT = np.array([[0.08, -0.05, 0.0]])


def two_level_hierarchy():
    lv1 = position_level(0.2, [0.2, 0.2, 0.01], (2, 2, 1))
    lv2 = rotation_level(0.1, "z", np.pi, 2)             # cell centres of +-90 deg: +-45 deg
    return Hierarchy((lv1, lv2), (lv1, lv2), np.eye(4), n_px=8, table_z=None)


class Fn(nn.Module):
    """A stub Q-network: a fixed function of its input batch (no weights)."""

    def __init__(self, fn):
        super().__init__()
        self.fn = fn

    def forward(self, x):
        return self.fn(x)


def only_pixel(img):
    nz = np.argwhere(img != 0)
    assert len(nz) == 1, nz
    return tuple(int(i) for i in nz[0]), float(img[tuple(nz[0])])


def lookahead_agent():
    agent = DeepHSA(two_level_hierarchy(), "lookahead", widths=(4, 4, 4), capacity=8, lookahead_z=0.1)
    # level 1 scores a candidate by how much it sees; level 2 by what it sees left of centre (sensor y < 0)
    agent.networks[(0, 0)] = Fn(lambda x: x.sum(dim=(1, 2, 3)))
    agent.networks[(0, 1)] = Fn(lambda x: x[:, 0, :, :4].sum(dim=(1, 2)))
    return agent


def test_lookahead_scores_the_image_each_offset_would_see():
    agent = lookahead_agent()
    values, cand = agent.level_values(POINT, np.eye(4), False, 0)
    # one candidate image per offset (A, C, n, n), not one image with A outputs
    assert cand.shape == (4, 1, 8, 8) and values.shape == (4,)
    # only the 10 cm box at (+5, -5) holds the point (local (3, 0, 0) cm): a = 2*1 + 0 = 2; the others are
    # at least 8 cm away along x or y. Pixel row floor((0.3 + 0.5) 8) = 6, column 4, value 0.5 - 0 = 0.5
    assert np.allclose(values, [0, 0, 0.5, 0])
    assert only_pixel(cand[2]) == ((0, 6, 4), 0.5)
    dec = agent.decide(POINT, False)
    assert dec.actions == [2, 1]
    # level 2 from (5, -5): the +45 degree frame sees the point at (0.03 cos45, -0.03 sin45) = (2.1, -2.1) cm,
    # row floor(0.712 * 8) = 5, column floor(0.288 * 8) = 2; the -45 degree frame sees it right of centre
    assert only_pixel(dec.inputs[1]) == ((0, 5, 2), 0.5)
    assert dec.values == pytest.approx([0.5, 0.5])
    assert np.allclose(dec.T_e, translation([0.05, -0.05, 0.0]) @ rotation_about_z(np.pi / 4))
    # catches: candidates sensed with the level's box / from the unmoved pose, or the wrong candidate kept


def test_standard_level_sees_one_image_of_its_own_box():
    agent = DeepHSA(two_level_hierarchy(), "standard", widths=(4, 4, 4), capacity=8)
    # an "oracle" position network: the value of offset (ix, iy) is what the matching image quadrant holds
    agent.networks[(0, 0)] = Fn(lambda x: torch.stack(
        [x[:, 0, 4 * ix:4 * ix + 4, 4 * iy:4 * iy + 4].sum(dim=(1, 2)) for ix in (0, 1) for iy in (0, 1)], 1))
    agent.networks[(0, 1)] = Fn(lambda x: torch.tensor([[0.1, 0.7]]).expand(len(x), 2))
    dec = agent.decide(POINT, False)
    assert dec.actions == [2, 1] and dec.values == pytest.approx([0.5, 0.7])
    # level 1 input: the 20 cm box at T1: row floor((0.4 + 0.5) 8) = 7, column floor((-0.25 + 0.5) 8) = 2
    assert dec.inputs[0].shape == (1, 8, 8) and only_pixel(dec.inputs[0]) == ((0, 7, 2), 0.5)
    # level 2 input: the 10 cm box at (5, -5) *before* the rotation is chosen: point at (3, 0) cm -> (6, 4);
    # lookahead stores the rotated candidate's image instead ((5, 2) above)
    assert only_pixel(dec.inputs[1]) == ((0, 6, 4), 0.5)
    assert np.allclose(dec.T_e, translation([0.05, -0.05, 0.0]) @ rotation_about_z(np.pi / 4))


def test_targets_lookahead_one_output_standard_the_chosen_action():
    """fn. 6: every level of stage t regresses on G_t; lookahead on its single output, standard on output a."""
    la = lookahead_agent()
    st = DeepHSA(two_level_hierarchy(), "standard", widths=(4, 4, 4), capacity=8)
    st.networks[(0, 0)] = Fn(lambda x: torch.tensor([[0.0, 0.0, 1.0, 0.0]]).expand(len(x), 4))
    st.networks[(0, 1)] = Fn(lambda x: torch.tensor([[0.1, 0.7]]).expand(len(x), 2))
    far = np.array([[0.5, 0.5, 0.0]])                   # second stage: nothing in view, ties -> action 0
    for agent in (la, st):
        d1, d2 = agent.decide(POINT, False), agent.decide(far, False, rng=0)
        agent.remember([(False, d1), (False, d2)], [1.0, 0.5], gamma=0.5)
        for l in (0, 1):
            m = agent.memories[(0, l)]
            assert len(m) == 2
            assert m.targets[:2] == pytest.approx([1.0 + 0.5 * 0.5, 0.5])      # G_0 = 1.25, G_1 = 0.5
            want = [0, 0] if agent.variant == "lookahead" else [d1.actions[l], d2.actions[l]]
            assert m.actions[:2].tolist() == want
    assert st.memories[(0, 0)].actions[0] == 2 and st.memories[(0, 1)].actions[0] == 1
    # the stored image is the chosen candidate's, 8-bit: 0.5 -> 128 at the hand-worked pixels
    assert la.memories[(0, 0)].images[0, 0, 6, 4] == 128 and la.memories[(0, 1)].images[0, 0, 5, 2] == 128
    assert st.memories[(0, 1)].images[0, 0, 6, 4] == 128


def test_random_lookahead_actions_store_the_image_of_the_offset_taken():
    agent = lookahead_agent()
    seen = set()
    for seed in range(12):
        dec = agent.decide(POINT, False, epsilon=1.0, rng=seed)
        a = dec.actions[0]
        seen.add(a)
        assert np.isnan(dec.values[0])
        # only offset 2's box holds the point: its image has the one pixel, every other offset's is blank
        if a == 2:
            assert only_pixel(dec.inputs[0]) == ((0, 6, 4), 0.5)
        else:
            assert not dec.inputs[0].any()
    assert len(seen) > 1                                  # really random: catches a greedy fallback


def test_lookahead_update_fits_the_single_output():
    torch.manual_seed(0)
    agent = DeepHSA(two_level_hierarchy(), "lookahead", widths=(4, 4, 4), capacity=8, lookahead_z=0.1, lr=0.01,
                    weight_decay=0.0)
    dec = agent.decide(POINT, False)
    agent.remember([(False, dec)], [1.0])
    x = dec.inputs[0][None]
    before = abs(agent.q_values((0, 0), x)[0] - 1.0)
    rng = np.random.default_rng(0)
    for _ in range(30):
        agent.update(1, 1, rng)
    after = abs(agent.q_values((0, 0), x)[0] - 1.0)
    assert after < 0.5 * before                           # catches gathering a (B,) output by the action index


# ------------------------------------------------------------------------------------------------
# 2. n-trial sampling (Sec. 5.3.4) with a stub Q-function
# ------------------------------------------------------------------------------------------------
GOAL = np.array([0.06, -0.03, 0.0])


def grid_agent():
    lv1 = position_level([0.2, 0.2, 0.2], [0.2, 0.2, 0.01], (2, 2, 1))       # offsets (+-5, +-5, 0) cm
    lv2 = position_level([0.1, 0.1, 0.1], [0.1, 0.1, 0.01], (2, 2, 1))       # offsets (+-2.5, +-2.5, 0) cm
    return DeepHSA(Hierarchy((lv1, lv2), (lv1, lv2), np.eye(4), n_px=8, table_z=None), widths=(4, 4, 4),
                   capacity=1)


def install_distance_stub(agent, log):
    """Q(a) = -|position reached by a - GOAL|, read from the hierarchy the agent holds *now*."""

    def stub(points, T_s, holding, l, hand_image=None, t=0):
        level = agent.h.levels(holding)[l]
        reached = (T_s[None] @ level.offsets)[:, :3, 3]
        log.append((l, agent.h, T_s.copy(), level.offsets.copy()))
        return -np.linalg.norm(reached - GOAL, axis=1), np.zeros((1, 8, 8), np.float32)

    agent.level_values = stub


def test_one_trial_is_the_greedy_descent_hand_worked():
    agent = grid_agent()
    install_distance_stub(agent, [])
    best, finals = n_trial(agent, EMPTY, False, n=1, rng=0)
    # level 1: (5, -5) is nearest to (6, -3); level 2 from there: (7.5, -2.5), 1.5 and 0.5 cm off
    assert np.allclose(best.T_e[:3, 3], [0.075, -0.025, 0.0])
    assert finals == pytest.approx([-np.hypot(0.015, 0.005)])
    assert best.actions == [2, 3]                                           # (ix, iy) = (1, 0), then (1, 1)


def test_n_trials_shift_every_grid_within_half_a_cell_and_keep_the_best():
    agent = grid_agent()
    original = agent.h
    log = []
    install_distance_stub(agent, log)
    n = 9
    best, finals = n_trial(agent, EMPTY, False, n=n, rng=4)
    assert len(finals) == n and sum(1 for l, *_ in log if l == 0) == n     # n descents, one per trial
    assert agent.h is original                                              # hierarchy restored
    # trial 0 runs the original grids; each later one moves each level's whole grid by one vector
    # within +-half a sample spacing (x, y: 10 / 5 cm cells; z: 1 cm)
    shifts = []
    for k, (l, h, _, offs) in enumerate(log):
        trial, lv = k // 2, original.grasp[l]
        d = offs[:, :3, 3] - lv.offsets[:, :3, 3]
        assert np.allclose(offs[:, :3, :3], lv.offsets[:, :3, :3])         # orientations untouched
        assert np.allclose(d, d[0])                                        # a rigid shift of the grid
        assert np.all(np.abs(d[0]) <= 0.5 * lv.spacing + 1e-12)
        if trial == 0:
            assert np.allclose(d, 0.0)
        shifts.append(d[0])
    assert len({tuple(np.round(s, 9)) for s in shifts[2:]}) == len(shifts) - 2  # fresh shifts every trial
    # the winner is the trial whose last level reached the highest value, and that value is its pose's
    assert best.values[-1] == pytest.approx(finals.max())
    assert -np.linalg.norm(best.T_e[:3, 3] - GOAL) == pytest.approx(finals.max())
    assert finals.max() > finals[0]                                          # some shift beats the plain grid here


def test_n_trial_picks_the_first_trial_with_the_highest_final_value():
    agent = grid_agent()
    original = agent.h
    schedule = [0.2, 0.9, 0.5, 0.9]                                          # trial 1 and 3 tie: the first wins
    state = {"trial": -1}
    ends = {}

    def stub(points, T_s, holding, l, hand_image=None, t=0):
        if l == 0:
            state["trial"] += 1
            return np.array([0.0, 0.0, 0.0, 1.0]), np.zeros((1, 8, 8), np.float32)
        k = state["trial"]
        v = np.full(4, -1.0)
        v[k % 4] = schedule[k]
        ends[k] = T_s @ agent.h.grasp[1].offsets[k % 4]
        return v, np.zeros((1, 8, 8), np.float32)

    agent.level_values = stub
    best, finals = n_trial(agent, EMPTY, False, n=4, rng=1)
    assert finals.tolist() == schedule
    assert best.actions == [3, 1] and np.allclose(best.T_e, ends[1])
    # n = 2 never reaches trials 2, 3: the best of the first two only
    state["trial"] = -1
    best2, finals2 = n_trial(agent, EMPTY, False, n=2, rng=1)
    assert finals2.tolist() == schedule[:2] and best2.actions == [3, 1]
    assert agent.h is original


def test_n_trial_restores_the_hierarchy_when_a_trial_fails():
    agent = grid_agent()
    original = agent.h
    calls = {"n": 0}

    def failing(points, T_s, holding, l, hand_image=None, t=0):
        calls["n"] += 1
        if calls["n"] > 3:                                                    # inside the second (shifted) trial
            raise RuntimeError("stub failure")
        return np.zeros(4), np.zeros((1, 8, 8), np.float32)

    agent.level_values = failing
    with pytest.raises(RuntimeError, match="stub failure"):
        n_trial(agent, EMPTY, False, n=3, rng=0)
    assert agent.h is original                                              # catches a missing try/finally


@pytest.mark.parametrize("seed", range(5))
def test_shifted_level_moves_positions_only(seed):
    lv = position_level(0.09, [0.09, 0.09, 0.04], (4, 4, 4))
    moved = shifted_level(lv, np.random.default_rng(seed))
    d = moved.offsets[:, :3, 3] - lv.offsets[:, :3, 3]
    assert np.allclose(d, d[0]) and np.all(np.abs(d[0]) <= 0.5 * np.array([0.0225, 0.0225, 0.01]) + 1e-12)
    rot = rotation_level(0.09, "y", np.pi, 8)
    assert np.array_equal(shifted_level(rot, np.random.default_rng(seed)).offsets, rot.offsets)


# ------------------------------------------------------------------------------------------------
# 3. 6-DoF blocks: the partial-credit rewards of the sme_blocks docstring
# ------------------------------------------------------------------------------------------------
# Block A: train seed 2, 4.41 x 5.03 x 5.15 cm; block B: train seed 9, 4.18 x 3.29 x 5.21 cm; both are
# boxes with the frame at the bottom centre. Hand: closing region |x| <= 1.1, |y| <= 4.25, |z| <= 2.75 cm,
# fingers 4.25-5.45 cm off the centre line along y, palm 2.75-4.75 cm behind the centre.
EXT = {2: np.array([0.044057876811820995, 0.05028324933035732, 0.051539292657813]),
       9: np.array([0.04176685184998062, 0.03292540501085543, 0.05207037312755217])}


def block_scene(pose_a, pose_b):
    dom = BlocksDomain()
    dom.reset(0)
    dom.models = [object_model("block", 2), object_model("block", 9)]
    for m, s in zip(dom.models, (2, 9)):
        assert np.allclose(m[0].params["extents"], EXT[s])
    dom.poses = [np.asarray(pose_a, float), np.asarray(pose_b, float)]
    dom.present, dom.placed, dom.held = [True, True], {}, None
    return dom


def hand_down(x, y, z, yaw=0.0):
    T = np.eye(4)
    T[:3, :3] = rotation_about_z(yaw)[:3, :3] @ DOWN
    T[:3, 3] = [x, y, z]
    return T


FAR = translation([0.3, 0.3, 0.0])


def test_block_grasp_full_credit_when_collision_free():
    dom = block_scene(translation([0.02, 0.0, 0.0]), FAR)
    # centre 3 cm up: fingertips 2.5 mm above the table, palm from 5.75 cm (above the 5.15 cm top);
    # the pads close across A's 5.03 cm y faces (normals along the closing axis): antipodal, free
    T = hand_down(0.02, 0.0, 0.03)
    assert dom.grasp_check(T) == {"object": 0, "antipodal": True, "collision_free": True}
    assert dom._grasp(T) == 1.0 and dom.held == 0 and dom.counts.grasp_successes == 1
    # the block is centred between the pads: its y extent is symmetric about the hand centre
    assert dom.poses[0][1, 3] == pytest.approx(0.0, abs=1e-9)


def test_block_grasp_half_credit_when_touching_table_or_other_block():
    dom = block_scene(translation([0.02, 0.0, 0.0]), FAR)
    # 5 mm lower: fingertips 2.5 mm into the table, palm from 5.25 cm, just above A's 5.15 cm top
    # -> not CF, still antipodal
    assert dom._grasp(hand_down(0.02, 0.0, 0.025)) == 0.5 and dom.held == 0
    # B beside A with its face 4.8 cm from the centre line: inside the finger (4.25-5.45 cm), outside the
    # closing region; A alone is grasped, antipodally, but the open hand hits B
    b_y = -(0.048 + EXT[9][1] / 2)
    dom = block_scene(translation([0.02, 0.0, 0.0]), translation([0.02, b_y, 0.0]))
    g = dom.grasp_check(hand_down(0.02, 0.0, 0.03))
    assert g == {"object": 0, "antipodal": True, "collision_free": False}
    assert dom._grasp(hand_down(0.02, 0.0, 0.03)) == 0.5
    # catches: CF ignored (1.0) or made a required condition (0.0)


def test_block_grasp_no_credit_when_a_required_condition_fails():
    # two blocks in the closing region: A's +x face at 2.2 cm, B's -x face at 2.6 cm, hand between them
    dom = block_scene(translation([0.0, 0.0, 0.0]), translation([0.047, 0.0, 0.0]))
    T = hand_down(0.024, 0.0, 0.03)
    assert dom.grasp_check(T)["object"] is None
    assert dom._grasp(T) == 0.0 and dom.held is None
    # pads turned 45 degrees: they meet A's faces at 45 degrees to the closing axis, outside the 30-degree cone
    dom = block_scene(translation([0.02, 0.0, 0.0]), FAR)
    g = dom.grasp_check(hand_down(0.02, 0.0, 0.03, yaw=np.pi / 4))
    assert g["object"] == 0 and not g["antipodal"]
    assert dom._grasp(hand_down(0.02, 0.0, 0.03, yaw=np.pi / 4)) == 0.0 and dom.counts.grasp_successes == 0
    # 1 cm lower than the free grasp: the palm (from 4.75 cm) enters A's top (5.15 cm): not antipodal
    # on the complete surface (a required condition), although the table is touched as well
    dom = block_scene(translation([0.02, 0.0, 0.0]), FAR)
    assert dom._grasp(hand_down(0.02, 0.0, 0.02)) == 0.0 and dom.held is None
    # nothing in the closing region
    assert dom._grasp(hand_down(-0.1, -0.1, 0.03)) == 0.0


TARGET = rotation_about_z(0.3) @ np.eye(4)
TARGET[:3, 3] = [0.2, 0.0, 0.0]


def carried_pose(tilt, gap, com_offset=(0.0, 0.0), axis_yaw=0.0, spin=0.0):
    """Pose of A tilted by ``tilt`` about a horizontal axis, COM above B's top centre + ``com_offset`` (B's
    frame), its lowest corner ``gap`` above B's top (box geometry: corners of A's extents)."""
    R = (rotation_about_z(axis_yaw) @ rotation_about_x(tilt) @ rotation_about_z(spin))[:3, :3]
    a, b, c = EXT[2]
    corners = np.array([[x, y, z] for x in (-a / 2, a / 2) for y in (-b / 2, b / 2) for z in (0.0, c)])
    com_target = TARGET[:3, :3] @ [com_offset[0], com_offset[1], 0.0] + TARGET[:3, 3]
    P = np.eye(4)
    P[:3, :3] = R
    P[:2, 3] = com_target[:2] - (R @ [0.0, 0.0, c / 2])[:2]
    P[2, 3] = EXT[9][2] + gap - (corners @ R.T)[:, 2].min()
    return P


def place(dom, P):
    dom.held, dom.obj_in_hand = 0, np.eye(4)           # P is then the carried block's pose at release
    dom.present, dom.placed = [True, True], {}
    return dom._place(P)


@pytest.mark.parametrize("tilt_deg, gap, reward", [
    (0, 0.01, 1.0),     # flat, 1 cm above, not into it: all three partial conditions
    (0, 0.03, 0.75),    # 3 cm above: misses "at most 2 cm above"
    (0, -0.01, 0.75),   # 1 cm into it: misses "not into it at all"
    (20, 0.01, 0.75),   # 20 degrees: misses "within 15 degrees"
    (20, 0.03, 0.5),
    (20, -0.01, 0.5),
    (35, 0.01, 0.0),    # beyond 30 degrees: required condition
    (0, 0.05, 0.0),     # more than 4 cm above
    (0, -0.03, 0.0),    # more than 2 cm into it
])
def test_block_place_reward_levels(tilt_deg, gap, reward):
    dom = block_scene(translation([-0.1, 0.0, 0.0]), TARGET)
    got = place(dom, carried_pose(np.radians(tilt_deg), gap))
    assert got == pytest.approx(reward)
    assert dom.held is None
    if reward:
        assert dom.placed == {0: 1} and dom.present[0]
        # it comes to rest flat on B: a face axis vertical, its lowest point on B's top
        S = dom.poses[0]
        assert np.max(np.abs(S[2, :3])) == pytest.approx(1.0)
        assert (dom.models[0][1] @ S[2, :3]).min() + S[2, 3] == pytest.approx(EXT[9][2], abs=1e-9)
    else:
        assert dom.placed == {} and not dom.present[0]          # released elsewhere: it leaves the scene


def test_block_place_needs_the_com_over_the_top_face():
    dom = block_scene(translation([-0.1, 0.0, 0.0]), TARGET)
    half = EXT[9][:2] / 2                                            # B's top face: +-2.09 x +-1.65 cm
    assert place(dom, carried_pose(0.0, 0.01, (half[0] - 0.003, 0.0))) == 1.0
    assert place(dom, carried_pose(0.0, 0.01, (half[0] + 0.003, 0.0))) == 0.0
    assert place(dom, carried_pose(0.0, 0.01, (0.0, -half[1] - 0.003))) == 0.0


def test_block_place_rewards_match_the_rules_on_random_releases():
    """Property: reward = (1 + k)/4 with k of 3 partial conditions once the required ones hold, else 0."""
    rng = np.random.default_rng(11)
    dom = block_scene(translation([-0.1, 0.0, 0.0]), TARGET)
    half = EXT[9][:2] / 2
    seen = set()
    checked = 0
    while checked < 120:
        tilt = rng.uniform(0, np.radians(40))
        gap = rng.uniform(-0.035, 0.055)
        off = rng.uniform(-half - 0.01, half + 0.01)
        # keep 2 mm / 0.5 degree away from every threshold: the cloud only samples A's surface
        if (min(abs(gap - g) for g in (-0.02, 0.0, 0.02, 0.04)) < 0.002
                or min(abs(np.degrees(tilt) - a) for a in (15, 30)) < 0.5
                or np.min(np.abs(np.abs(off) - half)) < 0.002):
            continue
        checked += 1
        required = np.degrees(tilt) <= 30 and np.all(np.abs(off) <= half) and -0.02 <= gap <= 0.04
        k = int(np.degrees(tilt) <= 15) + int(gap <= 0.02) + int(gap >= 0)
        want = (1 + k) / 4 if required else 0.0
        P = carried_pose(tilt, gap, off, axis_yaw=rng.uniform(-np.pi, np.pi), spin=rng.uniform(-np.pi, np.pi))
        got = place(dom, P)
        assert got == pytest.approx(want), (np.degrees(tilt), gap, off)
        seen.add(got)
    # "at most 2 cm above" and "not into it" cannot both fail, so a successful place earns >= 1/2
    assert seen == {0.0, 0.5, 0.75, 1.0}


# ------------------------------------------------------------------------------------------------
# 4. grasp_comparison (Table 5.6) and physics_summary (Table 5.5) on tiny inputs
# ------------------------------------------------------------------------------------------------
def test_grasp_comparison_counts_add_up(tmp_path):
    from pptutor.experiments import deep_hsa as exp
    for p in (0, 1):                                             # two untrained 6-DoF policies, stored as quick
        agent = DeepHSA(blocks_hierarchy(), seed=p, widths=(4, 4, 4), capacity=1, t_max=2)
        torch.save({"widths": [4, 4, 4], "agent": agent.state_dict()},
                   tmp_path / f"deep_hsa_6dof_blocks_quick_s{p}.pt")
    rec = exp.grasp_comparison(seeds=[0, 1], trials=(1, 3), gpd_samples=10, quick=True, checkpoints=tmp_path)
    assert rec["policies"] == [0, 1] and rec["scenes"] == 2 and rec["gpd_samples"] == 10
    counts = rec["counts"]
    assert set(counts) == {"GPD", "HSA 1-trial", "HSA 3-trial"}
    assert counts["GPD"]["n"] == 2                               # one judged grasp (or miss) per scene
    assert counts["HSA 1-trial"]["n"] == counts["HSA 3-trial"]["n"] == 2 * 2      # per scene and policy
    for c in counts.values():
        assert 0 <= c["antipodal_and_cf"] <= c["antipodal"] <= c["n"]          # A and CF is a subset of A
        for k in (c["antipodal"], c["antipodal_and_cf"]):
            lo, hi = wilson_interval(k, c["n"])
            assert 0.0 <= lo <= k / c["n"] <= hi <= 1.0


def test_physics_summary_keys_counts_and_rates(tmp_path):
    from pptutor.experiments import deep_hsa as exp
    from pptutor.paths import CHECKPOINTS
    ck = tmp_path / "ck"
    ck.mkdir()
    name = "deep_hsa_pegs_L3_standard_ideal_s0.pt"
    if not (CHECKPOINTS / name).exists():
        pytest.skip(f"stored policy {name} missing")
    os.symlink(CHECKPOINTS / name, ck / name)                  # pegs only: bottles has no stored policy here
    rec = exp.physics_summary(episodes=2, out=tmp_path, top_n=1, domains=("bottles", "pegs"), policies=(0,),
                              checkpoints=ck)
    assert set(rec["results"]) == {"pegs"}                      # domains without a policy are skipped
    assert {"command", "version", "episodes", "top_n", "policies", "results", "wall_seconds"} <= set(rec)
    assert rec["episodes"] == 2 and rec["policies"] == [0]
    stored = json.loads((tmp_path / "deep_hsa_physics.json").read_text())
    assert stored["results"]["pegs"]["grasp_k"] == rec["results"]["pegs"]["grasp_k"]
    r = rec["results"]["pegs"]
    assert r["physics"] is True and r["n"] == 2 * 1              # episodes x policies
    pp = r["per_policy"]
    for k_key, n_key, per_k, per_n in (("grasp_k", "grasp_n", "grasp_successes", "grasp_attempts"),
                                       ("place_k", "place_n", "place_successes", "place_attempts")):
        k, n = r[k_key], r[n_key]
        assert k == sum(p[per_k] for p in pp) and n == sum(p[per_n] for p in pp)
        assert 0 <= k <= n
        rate = r[k_key.replace("_k", "_success")]
        assert 0.0 <= rate <= 1.0 and rate == pytest.approx(k / max(n, 1))
        if n:
            lo, hi = wilson_interval(k, n)
            assert lo <= rate <= hi
    assert r["grasp_n"] + r["place_n"] <= 4 * r["n"]              # at most one attempt per step, t_max = 4
    assert 0 <= r["task_k"] <= r["n"] and 0.0 <= r["objects_placed_mean"] <= 2.0
    assert -4.0 <= r["mean_return"] <= 4.0
    assert r["mean_return"] == pytest.approx(np.mean([p["mean_return"] for p in pp]))
    total = {}
    for p in pp:
        for key, v in p["failures"].items():
            total[key] = total.get(key, 0) + v
    assert r["failures"] == total
