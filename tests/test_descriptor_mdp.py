"""Def 4.2's MDP: place set, state encoding of Sec. 4.1.5, transitions on a hand-made scene, the gymnasium view."""
import numpy as np
import pytest

from pptutor.envs import descriptor_actions as da
from pptutor.envs.descriptor_mdp import DescriptorMDP, DescriptorMDPEnv
from pptutor.geometry.descriptors import pick_descriptor
from pptutor.objects.categories import NovelObject
from pptutor.objects.profiles import box_at_base
from pptutor.objects.sampling import full_view_cloud
from pptutor.geometry.transforms import translation
from pptutor.tasks.descriptor_scenes import SCENARIOS, SensedScene


def test_place_set_matches_the_original_sizes_and_orientations():
    table = da.place_set("table")
    assert len(table) == 42 and table.is_goal.all()          # 2 orientations x 21 heights, 5..25 cm
    assert table.height.min() == pytest.approx(0.05) and table.height.max() == pytest.approx(0.25)
    side = table.poses[np.array(table.orientation) == "side"]
    top = table.poses[np.array(table.orientation) == "top"]
    assert np.allclose(side[:, :3, 0], [0, 0, 1])            # side places: the hand's up axis x points up
    assert np.allclose(side[:, 2, 2], 0)                     # ... and the approach is horizontal
    assert np.allclose(top[:, :3, 2], [0, 0, -1])            # top places approach straight down
    for T in table.poses:
        assert np.allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3)) and np.linalg.det(T[:3, :3]) == pytest.approx(1)
    box = da.place_set("box")
    assert len(box) == 42 and box.is_goal.sum() == 21        # 21 top places into the box are the goals
    assert set(np.array(box.orientation)[box.is_goal]) == {"top"}
    assert set(np.array(box.where)[box.is_goal]) == {"box"}
    # the other 21 are temporary side places on the table, as in the dissertation's code
    assert set(np.array(box.orientation)[~box.is_goal]) == {"side"} and set(np.array(box.where)[~box.is_goal]) == {"table"}
    assert np.allclose(box.poses[box.is_goal][:, :2, 3], da.BOX_SPOT) and np.allclose(box.poses[~box.is_goal][:, :2, 3], 0)


def test_state_encoding_after_a_pick_and_after_a_place():
    rng = np.random.default_rng(0)
    d = rng.random((12, 24, 24)).astype(np.float32)
    img, pl = da.initial_state(42)
    assert not img.any() and not pl.any()
    img, pl = da.state_after_pick(d, 42)
    assert np.array_equal(img, d) and not pl.any()            # the chosen grasp, no place
    img2, pl2 = da.state_after_place(img, 7, 42)
    assert np.array_equal(img2, d)                            # the grasp descriptor is retained
    assert pl2.tolist() == [1.0 if j == 7 else 0.0 for j in range(42)]
    a_img, a_pl = da.place_action(7, 42)
    assert not a_img.any() and a_pl[7] == 1 and a_pl.sum() == 1
    with pytest.raises(ValueError, match="place"):
        da.state_after_place(img, 42, 42)


def test_fast_descriptors_equal_def_4_1():
    rng = np.random.default_rng(1)
    pts = rng.uniform(-0.1, 0.1, (800, 3))
    nrm = rng.normal(size=(800, 3))
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    poses = np.stack([translation(rng.uniform(-0.03, 0.03, 3)) for _ in range(3)])
    fast = da.descriptor_stack(pts, nrm, poses, da.PICK_VOLUME)
    for k, T in enumerate(poses):
        ref = np.moveaxis(pick_descriptor(pts, nrm, T, da.PICK_VOLUME, da.PICK_SHAPE), -1, 0)
        assert np.abs(fast[k] - ref).max() < 1e-6


def _block_scene() -> tuple[SensedScene, da.PickActions]:
    mesh = box_at_base((0.04, 0.05, 0.06))
    block = NovelObject("block", 199_980, mesh, [mesh.copy()], 600.0, {"extents": [0.04, 0.05, 0.06]})
    pts, nrm = full_view_cloud(block, np.eye(4), n_points=4000, seed=0)
    scene = SensedScene(SCENARIOS["mugs-multistep"], 0, "test", [block], np.eye(4)[None], pts, nrm, pts.copy(),
                        np.zeros(len(pts), int), [(pts, nrm)])
    T = np.eye(4)
    T[:3, :3] = [[0, 1, 0], [1, 0, 0], [0, 0, -1]]          # straight down, closing across the 4 cm side
    T[:3, 3] = [0, 0, 0.045]
    picks = da.PickActions(T[None], np.ones(1), da.descriptor_stack(pts, nrm, T[None]))
    return scene, picks


def _index(places, orientation, height, goal):
    return next(j for j in range(len(places)) if places.orientation[j] == orientation
                and abs(places.height[j] - height) < 1e-9 and places.is_goal[j] == goal)


def test_a_top_grasp_then_a_low_top_place_into_the_box_reaches_the_goal():
    scene, picks = _block_scene()
    mdp = DescriptorMDP("mugs-multistep", split="test")
    mdp.use_scene(scene, picks)
    obs = mdp.start()
    assert not obs.holding and len(obs.picks) == 1
    obs, r, done, info = mdp.step("pick", 0)
    assert info.grasp_success and not done and obs.holding and r == 0
    assert np.array_equal(obs.state_image, picks.descriptors[0]) and not obs.state_place.any()
    # the hand holds the block 4.5 cm above its bottom; a top place with the hand 5 cm above the box
    # floor leaves it 5 mm above the floor, upright
    j = _index(mdp.places, "top", 0.05 + 0.01, True)
    obs, r, done, info = mdp.step("place", j)
    assert done and r == 1.0 and info.place_success


def test_a_side_temporary_place_lays_the_block_down_and_the_scene_is_sensed_again():
    scene, picks = _block_scene()
    mdp = DescriptorMDP("mugs-multistep", split="test")
    mdp.use_scene(scene, picks)
    mdp.start()
    mdp.step("pick", 0)
    # after a side place the block's 5 cm side is vertical: its bottom is 2.5 cm below the hand
    j = _index(mdp.places, "side", 0.05, False)
    obs, r, done, info = mdp.step("place", j)
    assert not done and r == 0 and info.temporary_places == 1 and not obs.holding and obs.t == 2
    assert obs.state_place[j] == 1 and np.array_equal(obs.state_image, picks.descriptors[0])
    lying = mdp.poses[0]
    assert abs(lying[2, 2]) < 1e-9                            # the block's z axis is now horizontal
    assert len(mdp.scene.points) > 100                        # a new two-view cloud of it, at rest
    assert mdp.picks is not picks


def test_invalid_actions_end_the_episode():
    scene, picks = _block_scene()
    mdp = DescriptorMDP("mugs-multistep", split="test")
    mdp.use_scene(scene, picks)
    mdp.start()
    _, r, done, info = mdp.step("place", 0)                   # nothing in the hand
    assert done and r == 0 and info.cause == "invalid action"


def test_gymnasium_view_passes_the_checker():
    from gymnasium.utils.env_checker import check_env

    env = DescriptorMDPEnv("bottles-isolation", split="test", n_samples=40)
    check_env(env, skip_render_check=True)
    obs, info = env.reset(seed=3)
    assert obs["pick_mask"].sum() == min(info["n_picks"], da.MAX_PICKS) and obs["holding"] == 0


def test_hands_reaching_into_the_table_are_backed_off_or_dropped():
    from pptutor.envs.descriptor_actions import _lift_off_table
    from pptutor.grasping.hand import HandGeometry

    rng = np.random.default_rng(4)
    flat = np.c_[rng.uniform(-0.02, 0.02, 2000), rng.uniform(-0.025, 0.025, 2000), rng.uniform(0, 0.02, 2000)]
    down = np.eye(4)
    down[:3, :3] = [[0, 1, 0], [1, 0, 0], [0, 0, -1]]
    down[:3, 3] = [0, 0, 0.01]                        # fingertips 1.75 cm into the table
    side = np.eye(4)
    side[:3, :3] = [[0, 0, 1], [1, 0, 0], [0, 1, 0]]  # approach along +y, horizontal
    side[:3, 3] = [0, -0.01, 0.005]                   # its lower corners below the table
    poses = np.stack([down, side])
    keep = _lift_off_table(poses, flat, HandGeometry())
    assert keep.tolist() == [True, False]
    lowest = min((HandGeometry().corners() @ poses[0][:3, :3].T + poses[0][:3, 3])[:, 2])
    assert 0 <= lowest < 1e-3                          # lifted just clear of the table
    assert poses[0][:2, 3] == pytest.approx([0, 0])    # straight up, along the approach
