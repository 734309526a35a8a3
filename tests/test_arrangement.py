"""Arrangement planners (Sec. 6.2.2): canonical oracle, bottles upright on coasters, greedy bin packing."""
import numpy as np
import pytest

from pptutor.geometry.transforms import rotation_about_x, rotation_about_y, rotation_about_z, translation
from pptutor.objects import full_view_cloud, make_object
from pptutor.planning.arrangement import PLACE_CLEARANCE, HeightMapPacker, bottle_axis, bottle_goals, canonical_goals
from pptutor.planning.object_cloud import ObjectCloud


def test_canonical_goal_moves_the_model_frame_upright_to_the_spot():
    T0 = translation([0.1, -0.2, 0.03]) @ rotation_about_x(np.pi / 2) @ rotation_about_z(0.4)
    (g,) = canonical_goals(np.array([T0]), (-0.2, 0.42), support_z=0.004, yaw=0.5)
    expected = translation([-0.2, 0.42, 0.004 + PLACE_CLEARANCE]) @ rotation_about_z(0.5)
    assert np.allclose(g.transform @ T0, expected, atol=1e-12) and g.cost == 0.0


@pytest.mark.parametrize("seed", [100000, 100003, 100007])
def test_bottle_goal_stands_the_bottle_upright_on_the_coaster(seed):
    bottle = make_object("bottle", seed)
    T0 = translation([0.1, 0.05, 0.04]) @ rotation_about_z(0.7) @ rotation_about_y(np.pi / 2)   # lying
    pts, nrm = full_view_cloud(bottle, T0, 500, 1)
    base, u, L = bottle_axis(pts, nrm)
    assert np.degrees(np.arccos(u @ T0[:3, 2])) < 1.5                    # axis found, base end known
    assert np.linalg.norm(base - T0[:3, 3]) < 0.006 and abs(L - bottle.params["height"]) < 0.005
    top = np.array([-0.1, 0.3, 0.007])
    goals = bottle_goals(ObjectCloud(pts, nrm), 0, top[None], n_yaw=4)
    assert len(goals) == 4
    for g in goals:
        T = g.transform @ T0                                              # the bottle's true pose at the goal
        assert np.degrees(np.arccos(np.clip(T[2, 2], -1, 1))) < 1.5       # upright
        assert np.linalg.norm(T[:2, 3] - top[:2]) < 0.006                 # over the coaster's centre
        lowest = (bottle.mesh.vertices @ T[:3, :3].T + T[:3, 3])[:, 2].min()
        assert abs(lowest - (top[2] + PLACE_CLEARANCE)) < 0.003           # just above its top


def block_cloud(extents, pose):
    from pptutor.objects import profiles
    mesh = profiles.box_at_base(np.asarray(extents))
    pts, nrm = full_view_cloud(mesh, pose, 400, 0)
    return ObjectCloud(pts, nrm)


def test_packer_lays_a_block_flat_in_the_bottom_left_corner():
    box = translation([0.2, 0.3, 0.01])                       # inner floor centre
    packer = HeightMapPacker(box, (0.20, 0.12), cell=0.01, n_goals=3, wall_gap=0.01, spacing=0)
    obj = block_cloud((0.05, 0.04, 0.03), translation([0.0, 0.0, 0.0]) @ rotation_about_x(np.pi / 2))
    goals = packer.goals([obj])
    assert len(goals) == 3
    best = goals[0]
    assert best.cost == pytest.approx(3.0, abs=0.11)          # 3 cm: lying on its 5 x 4 cm face
    moved = obj.points @ best.transform[:3, :3].T + best.transform[:3, 3]
    assert moved[:, 2].min() == pytest.approx(0.01 + PLACE_CLEARANCE, abs=1e-9)
    # bottom-left: the footprint starts at the wall gap in x and y
    assert moved[:, 0].min() == pytest.approx(0.2 - 0.10 + 0.01, abs=0.011)
    assert moved[:, 1].min() == pytest.approx(0.3 - 0.06 + 0.01, abs=0.011)
    assert np.all(moved[:, 0] <= 0.2 + 0.10 + 1e-9) and np.all(moved[:, 1] <= 0.3 + 0.06 + 1e-9)


def test_packer_puts_the_next_block_beside_the_first_not_on_top():
    box = translation([0.0, 0.0, 0.0])
    packer = HeightMapPacker(box, (0.20, 0.10), cell=0.01, n_goals=1, wall_gap=0.0, spacing=0)
    a = block_cloud((0.05, 0.05, 0.03), np.eye(4))
    (ga,) = packer.goals([a])
    packer.add_pile(a.points @ ga.transform[:3, :3].T + ga.transform[:3, 3])
    assert packer.pile_height() == pytest.approx(0.03 + PLACE_CLEARANCE, abs=1e-9)
    (gb,) = packer.goals([a])
    moved = a.points @ gb.transform[:3, :3].T + gb.transform[:3, 3]
    assert moved[:, 2].min() == pytest.approx(PLACE_CLEARANCE, abs=1e-9)   # on the floor
    assert gb.cost == pytest.approx(100 * (0.03 + PLACE_CLEARANCE), abs=1e-6)  # the pile does not grow
