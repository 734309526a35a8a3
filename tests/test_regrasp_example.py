"""Tests for the Fig. 2.2 block regrasp toy (pptutor.planning.regrasp_example)."""
import numpy as np
import pytest

from pptutor.planning.regrasp_example import (
    Block, Grasp, Placement, block_grasps, face_from_normal, face_normal, feasibility_table,
    fig22_placements, grasp_feasible, regrasp_needed, shortest_regrasp_sequence,
    table_text, temporary_placements)


def _feasible_names(block, placement, max_opening=0.14):
    return {g.name for g in block_grasps() if grasp_feasible(block, g, placement, max_opening)}


def test_there_are_twelve_distinct_face_grasps():
    grasps = block_grasps()
    assert len(grasps) == 12 == len({g.name for g in grasps})


def test_only_the_lengthwise_top_grasp_works_in_the_row():
    # Lying on -x between neighbours on +-y: fingers must go on the free ends
    # (+-z) and the palm can only come from above (+x).
    block = Block()
    start = fig22_placements(block)[0]
    assert _feasible_names(block, start) == {"close z, palm +x"}


def test_upright_goal_needs_fingers_on_the_x_sides():
    # Standing on -z with a neighbour on +y: fingers on +-x, palm from above or from -y.
    block = Block()
    goal = fig22_placements(block)[1]
    assert _feasible_names(block, goal) == {"close x, palm +z", "close x, palm -y"}


def test_centred_block_has_six_temporary_placements():
    temps = temporary_placements(Block())
    assert [p.down_face for p in temps] == ["+x", "-x", "+y", "-y", "+z", "-z"]


def test_every_face_of_a_box_stays_stable_for_any_interior_com():
    # A box is a product of intervals, so an interior com projects inside every
    # face: moving it near a corner keeps all six placements; outside is an error.
    assert len(temporary_placements(Block(), com=[0.0199, -0.0199, 0.059])) == 6
    with pytest.raises(ValueError):
        temporary_placements(Block(), com=[0.03, 0.0, 0.0])


def test_fig22_needs_exactly_one_regrasp():
    block = Block()
    places = fig22_placements(block)
    table = feasibility_table(block, block_grasps(), places)
    assert regrasp_needed(table, 0, 1)
    plan = shortest_regrasp_sequence(table, 0, 1)
    assert plan is not None and len(plan) == 2          # one temporary placement
    names = [block_grasps()[g].name for g, _ in plan]
    assert names[0] == "close z, palm +x"               # long-wise out of the row
    assert names[1].startswith("close x")               # side grasp into the goal
    temp = places[plan[0][1]]
    assert temp.down_face in ("+y", "-y")               # only these keep both grasps open
    assert plan[-1][1] == 1


def test_free_goal_lying_down_is_a_single_pick_and_place():
    block = Block()
    places = [fig22_placements(block)[0], Placement("free, on -x", "-x")]
    table = feasibility_table(block, block_grasps(), places)
    assert not regrasp_needed(table, 0, 1)
    assert shortest_regrasp_sequence(table, 0, 1) == [(block_grasps().index(Grasp("z", "+x")), 1)]


def test_narrow_gripper_cannot_take_the_block_out_of_the_row():
    block = Block()
    places = fig22_placements(block)
    table = feasibility_table(block, block_grasps(), places, max_opening=0.10)
    assert not table[:, 0].any()
    assert shortest_regrasp_sequence(table, 0, 1) is None


def test_start_equal_to_goal_needs_no_action():
    table = np.ones((2, 3), dtype=bool)
    assert shortest_regrasp_sequence(table, 2, 2) == []


def _bfs_length_by_matrix_powers(table, start, goal):
    """Independent answer: smallest k with (A^k)[start, goal] > 0, A = adjacency."""
    t = table.astype(int)
    adj = (t.T @ t) > 0
    np.fill_diagonal(adj, False)
    reach = np.zeros(table.shape[1], dtype=bool)
    reach[start] = True
    for k in range(1, table.shape[1]):
        reach = reach | (adj[reach].any(axis=0))
        if reach[goal]:
            return k
    return None


@pytest.mark.parametrize("seed", range(40))
def test_sequence_is_valid_and_as_short_as_possible(seed):
    rng = np.random.default_rng(seed)
    n_g, n_p = rng.integers(1, 7), rng.integers(2, 9)
    table = rng.random((n_g, n_p)) < rng.uniform(0.15, 0.5)
    start, goal = (int(v) for v in rng.choice(n_p, size=2, replace=False))
    plan = shortest_regrasp_sequence(table, start, goal)
    expected = _bfs_length_by_matrix_powers(table, start, goal)
    if expected is None:
        assert plan is None
        return
    assert len(plan) == expected
    here = start
    for g, q in plan:
        assert table[g, here] and table[g, q] and q != here
        here = q
    assert here == goal
    assert regrasp_needed(table, start, goal) == (expected > 1)


def test_table_text_marks_feasible_cells():
    text = table_text(np.array([[True, False], [False, True]]), ["g0", "g1"], ["a", "b"])
    lines = text.splitlines()
    assert lines[2].endswith(" x  .") and lines[3].endswith(" .  x")
    assert "P1: b" in text


def test_bad_inputs_name_the_argument():
    with pytest.raises(ValueError, match="table"):
        shortest_regrasp_sequence(np.ones((2, 2)), 0, 1)          # not bool
    with pytest.raises(ValueError, match="goal"):
        shortest_regrasp_sequence(np.ones((2, 2), dtype=bool), 0, 5)
    with pytest.raises(ValueError, match="start"):
        regrasp_needed(np.ones((2, 2), dtype=bool), -1, 1)
    with pytest.raises(ValueError, match="closing_axis"):
        Grasp("w", "+x")
    with pytest.raises(ValueError, match="palm_face"):
        Grasp("x", "-x")
    with pytest.raises(ValueError, match="size"):
        Block((0.1, -0.1, 0.1))
    with pytest.raises(ValueError, match="max_opening"):
        grasp_feasible(Block(), Grasp("x", "+z"), Placement("p", "-z"), max_opening=0)
    with pytest.raises(ValueError, match="normal"):
        face_from_normal([0.5, 0.5, 0.0])
    with pytest.raises(ValueError, match="faces"):
        Placement("p", "up")


def test_face_names_round_trip():
    for f in ("+x", "-x", "+y", "-y", "+z", "-z"):
        assert face_from_normal(face_normal(f)) == f
    assert Grasp("y", "+z").finger_faces == ("+y", "-y")


def test_effector_actions_alternate_close_and_open():
    from pptutor.planning.regrasp_example import effector_actions
    block = Block()
    places, grasps = fig22_placements(block), block_grasps()
    plan = shortest_regrasp_sequence(feasibility_table(block, grasps, places), 0, 1)
    acts = effector_actions(plan, grasps, places, 0)
    assert len(acts) == 2 * len(plan)
    assert [a.rsplit("; ", 1)[1] for a in acts] == ["close -> holding", "open -> empty"] * len(plan)
    assert places[0].name in acts[0] and places[1].name in acts[-1]
    with pytest.raises(ValueError, match="plan step"):
        effector_actions([(99, 1)], grasps, places, 0)


# --------------------------------------------------------------- most probable plans (Def 2.6, Eq 6.1-6.2)
def _best_by_enumeration(table, start, goal, gp, pp):
    """Independent answer: the largest Eq 6.1 product over every loop-free plan, by exhaustive search."""
    best = 0.0 if start != goal else 1.0

    def walk(here, prob, seen):
        nonlocal best
        for q in range(table.shape[1]):
            if q in seen:
                continue
            common = np.flatnonzero(table[:, here] & table[:, q])
            if common.size == 0:
                continue
            p = prob * gp[common].max() * pp[q]
            if q == goal:
                best = max(best, p)
            else:
                walk(q, p, seen | {q})
    if start != goal:
        walk(start, 1.0, {start})
    return best


@pytest.mark.parametrize("seed", range(30))
def test_most_probable_plan_matches_exhaustive_search(seed):
    from pptutor.planning.regrasp_example import most_probable_regrasp_sequence, plan_probability
    rng = np.random.default_rng(seed)
    n_g, n_p = int(rng.integers(1, 6)), int(rng.integers(2, 7))
    table = rng.random((n_g, n_p)) < rng.uniform(0.2, 0.6)
    gp, pp = rng.uniform(0.3, 1.0, n_g), rng.uniform(0.3, 1.0, n_p)
    start, goal = (int(v) for v in rng.choice(n_p, size=2, replace=False))
    plan, prob = most_probable_regrasp_sequence(table, start, goal, gp, pp)
    want = _best_by_enumeration(table, start, goal, gp, pp)
    if want == 0.0:
        assert plan is None and prob == 0.0
        return
    assert prob == pytest.approx(want, rel=1e-12)
    assert plan_probability(plan, gp, pp) == pytest.approx(prob, rel=1e-12)
    here = start
    for g, q in plan:                                   # a valid plan: every grasp works at both ends
        assert table[g, here] and table[g, q]
        here = q
    assert here == goal
    # never shorter than the fewest pick-places, never less probable than that shortest plan
    short = shortest_regrasp_sequence(table, start, goal)
    assert len(plan) >= len(short) and prob >= plan_probability(short, gp, pp) - 1e-15


def test_a_longer_plan_wins_when_the_direct_grasp_is_risky():
    from pptutor.planning.regrasp_example import most_probable_regrasp_sequence
    # placements: 0 start, 1 goal, 2 temporary; grasp 0 works at start and goal, grasps 1, 2 via 2
    table = np.array([[1, 1, 0], [1, 0, 1], [0, 1, 1]], dtype=bool)
    plan, prob = most_probable_regrasp_sequence(table, 0, 1, [0.4, 0.9, 0.9], [1.0, 1.0, 0.95])
    assert plan == [(1, 2), (2, 1)] and prob == pytest.approx(0.9 * 0.95 * 0.9)   # 0.7695 > 0.4
    plan, prob = most_probable_regrasp_sequence(table, 0, 1, [0.8, 0.9, 0.9], [1.0, 1.0, 0.95])
    assert plan == [(0, 1)] and prob == pytest.approx(0.8)                          # 0.8 > 0.7695
    assert most_probable_regrasp_sequence(table, 0, 0, [1, 1, 1], [1, 1, 1]) == ([], 1.0)
    assert most_probable_regrasp_sequence(table, 0, 1, [0, 0, 0], [1, 1, 1]) == (None, 0.0)
    with pytest.raises(ValueError, match="grasp_prob"):
        most_probable_regrasp_sequence(table, 0, 1, [0.5, 1.5, 0.5], [1, 1, 1])
    with pytest.raises(ValueError, match="place_prob"):
        most_probable_regrasp_sequence(table, 0, 1, [0.5, 0.5, 0.5], [1, 1])


# --------------------------------------------------------------- 3D poses behind the chapter's block view
def test_placement_poses_rest_the_block_on_its_down_face_beside_its_neighbours():
    from pptutor.planning.regrasp_example import grasp_points, neighbour_poses, placement_pose
    block = Block()
    grasps = block_grasps()
    places = fig22_placements(block)
    table = feasibility_table(block, grasps, places)
    for j, p in enumerate(places):
        T = placement_pose(block, p)
        R = T[:3, :3]
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
        np.testing.assert_allclose(R @ face_normal(p.down_face), [0, 0, -1], atol=1e-12)
        corners = block.corners() @ R.T + T[:3, 3]
        assert corners[:, 2].min() == pytest.approx(0.0, abs=1e-12)
        for f, N in zip(p.blocked_faces, neighbour_poses(block, p)):
            other = block.corners() @ N[:3, :3].T + N[:3, 3]
            # the neighbour touches the block's face f: their extents meet along the face normal
            n = R @ face_normal(f)
            assert (other @ n).min() == pytest.approx((corners @ n).max(), abs=1e-12)
            assert other[:, 2].min() == pytest.approx(0.0, abs=1e-12)
        for i, g in enumerate(grasps):
            pts = grasp_points(block, g) @ R.T + T[:3, 3]
            # a feasible grasp puts no finger and not the palm on the table: all above z = 0
            if table[i, j]:
                assert pts[:, 2].min() > 1e-9
    start = places[0]
    assert [tuple(np.round(N[:3, 3], 3)) for N in neighbour_poses(block, start)] == [(0, 0.04, 0.02),
                                                                                   (0, -0.04, 0.02)]
