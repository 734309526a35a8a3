"""The effect simulator of Sec. 4.1.4: picks by Def 2.4 on the full surface, places by Sec. 4.2.1 / 4.3 and Def 2.5.

Expected outcomes are worked out by hand from boxes and prisms whose geometry is known.
"""
import numpy as np
import pytest
import trimesh

from pptutor.envs import effect_simulator as es
from pptutor.geometry.placement import stable_placements
from pptutor.geometry.transforms import rotation_about_x, rotation_about_z, translation
from pptutor.objects.categories import NovelObject
from pptutor.objects.profiles import box_at_base
from pptutor.objects.sampling import full_view_cloud
from pptutor.tasks.descriptor_scenes import SCENARIOS, SensedScene, hull_vertices

EXT = (0.04, 0.05, 0.06)


def _block(extents=EXT, seed=199_990) -> NovelObject:
    mesh = box_at_base(extents)
    return NovelObject("block", seed, mesh, [mesh.copy()], 600.0, {"extents": list(extents)})


def _scene(objects, poses) -> SensedScene:
    surf = [full_view_cloud(o, T, n_points=4000, seed=k) for k, (o, T) in enumerate(zip(objects, poses))]
    empty = np.zeros((0, 3))
    return SensedScene(SCENARIOS["bottles-isolation"], 0, "test", list(objects), np.array(poses), empty, empty,
                       empty, np.zeros(0, int), surf)


def _top_grasp(x=0.0, y=0.0, z=0.045, yaw=0.0):
    """Hand pointing straight down, closing along world x (turned by ``yaw``), centre at (x, y, z)."""
    T = np.eye(4)
    T[:3, :3] = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])  # x=(0,1,0), y=(1,0,0), z=down
    return translation([x, y, z]) @ rotation_about_z(yaw) @ T


def test_placed_pose_moves_the_object_with_the_hand():
    R = rotation_about_z(0.3)
    T_obj = translation([0.1, 0.2, 0.0])
    T_grasp = translation([0.1, 0.2, 0.05]) @ R
    T_place = translation([-0.3, 0.1, 0.15]) @ R             # same orientation, moved by (-0.4, -0.1, 0.1)
    assert np.allclose(es.placed_pose(T_obj, T_grasp, T_place), translation([-0.3, 0.1, 0.1]))


def test_top_grasp_across_a_block_is_antipodal():
    block = _block()
    scene = _scene([block], [np.eye(4)])
    ok = es.simulate_grasp(scene, _top_grasp())
    assert ok.success and ok.object_index == 0 and ok.cause is None


@pytest.mark.parametrize("pose,cause", [
    (_top_grasp(x=0.3), "empty"),                   # nothing between the fingers
    (_top_grasp(z=0.02), "collision"),              # palm in the block's top, fingertips in the table
    (_top_grasp(yaw=np.pi / 4), "not antipodal"),   # squeezing corner to corner: 45 deg contact angles
])
def test_failed_grasps_have_the_right_cause(pose, cause):
    scene = _scene([_block()], [np.eye(4)])
    got = es.simulate_grasp(scene, pose)
    assert not got.success and got.cause == cause


def test_two_objects_in_the_hand_is_a_failure():
    thin = (0.02, 0.05, 0.06)
    a, b = _block(thin, 199_991), _block(thin, 199_992)
    scene = _scene([a, b], [translation([-0.015, 0, 0]), translation([0.015, 0, 0])])
    got = es.simulate_grasp(scene, _top_grasp())
    assert not got.success and got.cause == "two objects"


def _upright_at(gap, R=np.eye(4)):
    """Pose of the block rotated by R whose lowest corner is ``gap`` above the table."""
    v = (R[:3, :3] @ hull_vertices(_block()).T).T
    return translation([0, 0, gap - v[:, 2].min()]) @ R


@pytest.mark.parametrize("gap,rule,success,reward,cause", [
    (0.01, "standard", True, 1.0, None),
    (0.025, "standard", True, 1.0, None),
    (0.04, "standard", False, 0.0, "too high"),
    (0.015, "tight", True, 1.0, None),
    (0.025, "tight", False, float(np.exp(-1.0)), "too high"),   # 5 mm above 2 cm: exp(-5/5)
    (-0.005, "standard", False, 0.0, "collision"),              # pushed 5 mm into the table
])
def test_place_rules_on_an_upright_block(gap, rule, success, reward, cause):
    eff = es.simulate_place(_block(), _upright_at(gap), goal=True, rule=rule)
    assert eff.success == success and eff.cause == cause
    assert eff.reward == pytest.approx(reward)
    assert eff.gap == pytest.approx(gap)
    if success:
        assert es.tilt_deg(eff.rest_pose) == pytest.approx(0.0, abs=1e-6)
        lowest = (hull_vertices(_block()) @ eff.rest_pose[:3, :3].T)[:, 2].min() + eff.rest_pose[2, 3]
        assert lowest == pytest.approx(0.0, abs=1e-9)            # dropped onto the table


@pytest.mark.parametrize("angle,cause", [(np.pi, "upside down"), (np.pi / 2, "sideways"), (np.radians(30), "sideways")])
def test_wrong_orientations_fail_with_table_4_2_causes(angle, cause):
    eff = es.simulate_place(_block(), _upright_at(0.01, rotation_about_x(angle)), goal=True)
    assert not eff.success and eff.cause == cause


def test_a_block_tilted_10_degrees_settles_flat_and_counts():
    eff = es.simulate_place(_block(), _upright_at(0.01, rotation_about_x(np.radians(10))), goal=True)
    assert eff.success
    assert eff.tilt_deg == pytest.approx(10.0)
    assert es.tilt_deg(eff.rest_pose) == pytest.approx(0.0, abs=1e-6)


def test_temporary_place_allows_any_orientation_within_3_cm():
    lying = es.simulate_place(_block(), _upright_at(0.02, rotation_about_x(np.pi / 2)), goal=False)
    assert lying.temporary_ok and not lying.success and lying.cause is None
    assert es.tilt_deg(lying.rest_pose) == pytest.approx(90.0)
    high = es.simulate_place(_block(), _upright_at(0.05), goal=False)
    assert not high.temporary_ok and high.cause == "too high"


def test_box_place_centres_the_object_and_needs_it_to_fit_inside_the_walls():
    floor = es.BOX_FLOOR
    inside = es.simulate_place(_block(), translation([0.3, 0.1, floor + 0.01]), goal=True, where="box",
                               box_xy=(0.25, 0.0))
    assert inside.success and inside.gap == pytest.approx(0.01)
    assert inside.rest_pose[:2, 3] == pytest.approx([0.25, 0.0])     # moved across to the box centre
    wide = (es.BOX_INTERIOR + 0.01, 0.05, 0.03)                       # 1 cm wider than the box inside
    big = es.simulate_place(_block(wide, 199_994), translation([0.25, 0, floor + 0.01]), goal=True, where="box",
                            box_xy=(0.25, 0.0))
    assert not big.success and big.cause == "collision"
    low = es.simulate_place(_block(), translation([0.25, 0, floor - 0.005]), goal=True, where="box",
                            box_xy=(0.25, 0.0))
    assert low.cause == "collision"                                   # into the box floor


def _prism(seed=199_993) -> NovelObject:
    """Prism 5 cm deep over the obtuse triangle (0,0), (0.1,0), (-0.2,0.05) in the x-z plane."""
    tri = np.array([[0.0, 0.0], [0.1, 0.0], [-0.2, 0.05]])
    v = np.array([[x, y, z] for y in (-0.025, 0.025) for x, z in tri])
    mesh = trimesh.convex.convex_hull(v)
    return NovelObject("block", seed, mesh, [mesh.copy()], 600.0, {})


def test_released_on_an_unstable_face_the_object_tips_onto_the_nearest_stable_one():
    prism = _prism()
    # the bottom face spans x in [0, 0.1] but the centroid is at x = -1/30: it cannot stand on it (Def 2.5);
    # the long face from (0,0) to (-0.2,0.05) has outward normal (-0.05, 0, -0.2)/|.|, 14 deg from down
    rest, tipped = es.rest_on_floor(prism, translation([0, 0, 0.01]))
    assert tipped
    n = np.array([-0.05, 0.0, -0.2]) / np.linalg.norm([-0.05, 0.0, -0.2])
    assert rest[:3, :3] @ n == pytest.approx([0.0, 0.0, -1.0], abs=1e-9)
    assert (rest[:3, :3] @ hull_vertices(prism).T)[2].min() + rest[2, 3] == pytest.approx(0.0, abs=1e-12)
    # turned about the centre of mass: its x and y are kept
    com = prism.center_of_mass
    assert (rest[:3, :3] @ com + rest[:3, 3])[:2] == pytest.approx(com[:2], abs=1e-12)


@pytest.mark.parametrize("make", [_block, _prism])
def test_face_stability_agrees_with_def_2_5_in_geometry_placement(make):
    obj = make()
    faces = es._faces(obj)
    mine = {tuple(np.round(faces.normals[f], 6)) for f in range(len(faces.normals)) if faces.stable(f)}
    ref = {tuple(np.round(n, 6)) for n in stable_placements(hull_vertices(obj), obj.center_of_mass)}
    assert mine == ref and len(ref) >= 1
