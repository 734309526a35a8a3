"""Hand model, GPD-style candidate sampling and antipodal labels (Alg 4.1 step 1, Def 2.4)."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh

from pptutor.geometry.pointcloud import estimate_normals
from pptutor.grasping.hand import HandGeometry, hand_collides, hand_frame, in_box, to_hand_frames
from pptutor.geometry.antipodal import BOTTLE_CONE_HALF_ANGLE, REGRASP_CONE_HALF_ANGLE
from pptutor.grasping.labels import GPD_LABEL_HALF_ANGLE, antipodal_labels, required_half_angle
from pptutor.grasping.sampler import back_off, sample_grasps
from pptutor.objects.sampling import full_view_cloud

HAND = HandGeometry()


def _surface(mesh, n=8000, seed=0):
    return full_view_cloud(mesh, None, n_points=n, seed=seed)


def _cylinder(radius=0.03, height=0.15):
    m = trimesh.creation.cylinder(radius=radius, height=height, sections=64)
    m.apply_translation([0, 0, height / 2])
    return m


def _box(extents):
    m = trimesh.creation.box(extents=extents)
    m.apply_translation([0, 0, extents[2] / 2])
    return m


def test_hand_matches_the_pybullet_gripper():
    from pptutor.sim import ur5_urdf
    assert HAND.pad_width == ur5_urdf.PAD_WIDTH
    assert HAND.finger_length == ur5_urdf.FINGER_LENGTH
    assert HAND.pad_thickness == ur5_urdf.PAD_THICKNESS
    assert HAND.max_half_opening == ur5_urdf.MAX_HALF_OPENING
    np.testing.assert_allclose(HAND.closing_size, [0.022, 0.085, 0.055])


def test_hand_frame_is_a_right_handed_pose():
    T = hand_frame([0.1, 0.2, 0.3], [0.0, 0.0, -2.0], [1.0, 1.0, 0.5])
    R = T[:3, :3]
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    np.testing.assert_allclose(R[:, 2], [0, 0, -1.0])
    np.testing.assert_allclose(R[:, 0], np.array([1.0, 1.0, 0]) / np.sqrt(2))
    with pytest.raises(ValueError, match="up"):
        hand_frame([0, 0, 0], [0, 0, 1.0], [0, 0, 3.0])


def test_finger_and_palm_collisions_by_hand():
    h = HAND
    pts = np.array([
        [0.0, 0.0, 0.0],              # centre of the closing region: free
        [0.0, 0.05, 0.0],             # inside the right finger
        [0.0, -0.05, 0.01],           # inside the left finger
        [0.0, 0.0, -0.035],           # inside the palm slab (z below -0.0275)
        [0.02, 0.05, 0.0],            # beside the finger in x: free
    ])
    hits = [bool(hand_collides(p[None, None, :], h)[0]) for p in pts]
    assert hits == [False, True, True, True, False]
    lo, hi = h.boxes()["closing"]
    assert in_box(pts, lo, hi).tolist() == [True, False, False, False, False]


def test_to_hand_frames_inverts_the_pose():
    T = hand_frame([0.1, 0.0, 0.2], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0])
    local = to_hand_frames(T[None], np.array([[0.1, 0.0, 0.25], [0.15, 0.0, 0.2]]))[0]
    np.testing.assert_allclose(local, [[0.05, 0.0, 0.0], [0.0, 0.0, 0.05]], atol=1e-12)


def test_back_off_stops_at_first_free_offset():
    # a wall 2 cm wide in y, points at local z from 0 to 3 cm (the sampled point is at z = 0)
    z = np.linspace(0, 0.03, 31)
    wall = np.column_stack([np.zeros(31), np.full(31, 0.0), z])
    assert back_off(wall, HAND) == pytest.approx(0.0275)      # fits between the fingers: deepest
    # a point 5 cm to the side, 12 mm ahead, sits in the right finger while the centre is
    # at s > 0.012 - 0.0275 = -0.0155: the first free offset on the 5 mm ladder is -0.0175
    side = np.array([[0.0, 0.05, 0.012], [0.0, 0.0, 0.0]])
    s = back_off(side, HAND, step=0.005)
    assert s == pytest.approx(-0.0175)
    assert not hand_collides((side - [0, 0, s])[None], HAND)[0]
    assert hand_collides((side - [0, 0, s + 0.005])[None], HAND)[0]


# ---------------------------------------------------------------- labels
def test_cylinder_grasped_across_its_axis_is_antipodal_and_along_is_not():
    sp, sn = _surface(_cylinder())
    # side grasps approaching along +x; the palm face sits at x = -0.01 - 0.0275, outside the radius
    across = hand_frame([-0.01, 0.0, 0.08], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0])  # closing along y
    along = hand_frame([-0.01, 0.0, 0.08], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])   # closing along the 15 cm axis
    assert antipodal_labels(np.stack([across, along]), sp, sn).tolist() == [True, False]


@pytest.mark.parametrize("tilt,expected", [(0.0, True), (0.3, True), (0.46, True), (0.47, False), (1.0, False)])
def test_two_contacts_flip_at_the_friction_cone(tilt, expected):
    # contacts on the closing axis; the right normal tilted by `tilt` rad from +y in the y-z plane:
    # antipodal iff tilt <= arctan(0.5) = 0.4636 rad
    pts = np.array([[0.0, -0.02, 0.0], [0.0, 0.02, 0.0]])
    nrm = np.array([[0.0, -1.0, 0.0], [0.0, np.cos(tilt), np.sin(tilt)]])
    assert antipodal_labels(np.eye(4)[None], pts, nrm, mu=0.5)[0] == expected


def test_detector_labels_use_the_30_degree_bottle_cone():
    assert GPD_LABEL_HALF_ANGLE == BOTTLE_CONE_HALF_ANGLE == pytest.approx(np.radians(15.0))


@pytest.mark.parametrize("tilt_deg", [0.0, 5.0, 11.0, 14.0, 16.0, 25.0, 40.0])
def test_required_half_angle_is_the_tilt_of_a_single_pair_and_labels_threshold_it(tilt_deg):
    # contacts on the closing axis, left normal exactly -y, right normal tilted by `tilt` in the y-z
    # plane: the squeeze line (along y) makes 0 with the left inward normal and `tilt` with the right
    tilt = np.radians(tilt_deg)
    pts = np.array([[0.0, -0.02, 0.0], [0.0, 0.02, 0.0]])
    nrm = np.array([[0.0, -1.0, 0.0], [0.0, np.cos(tilt), np.sin(tilt)]])
    need = required_half_angle(np.eye(4)[None], pts, nrm)[0]
    assert need == pytest.approx(tilt, abs=1e-9)
    assert antipodal_labels(np.eye(4)[None], pts, nrm)[0] == (tilt_deg <= 15.0)
    assert antipodal_labels(np.eye(4)[None], pts, nrm, half_angle=REGRASP_CONE_HALF_ANGLE)[0] == (tilt_deg <= 12.0)
    assert antipodal_labels(np.eye(4)[None], pts, nrm, mu=np.tan(np.radians(30.0)))[0] == (tilt_deg <= 30.0)


def test_required_half_angle_takes_the_best_pair_and_is_infinite_when_ungraspable():
    # two right contacts within contact_tol: one tilted 40 deg, one 8 deg; the best pair needs 8 deg
    pts = np.array([[0.0, -0.02, 0.0], [0.0, 0.02, 0.001], [0.0, 0.0199, -0.001]])
    a, b = np.radians(40.0), np.radians(8.0)
    nrm = np.array([[0.0, -1.0, 0.0], [0.0, np.cos(a), np.sin(a)], [0.0, np.cos(b), -np.sin(b)]])
    need = required_half_angle(np.eye(4)[None], pts, nrm)[0]
    # the 8-degree contact is 1 mm below the left one: its squeeze line tilts by atan(1/39.9) the other way
    line = pts[2] - pts[0]
    expect = max(np.arccos(-line @ nrm[0] / np.linalg.norm(line)), np.arccos(line @ nrm[2] / np.linalg.norm(line)))
    assert need == pytest.approx(expect, abs=1e-9) and np.degrees(need) < 10
    far = hand_frame([1.0, 1.0, 0.08], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0])      # empty closing region
    assert np.isinf(required_half_angle(far[None], pts, nrm)[0])
    with pytest.raises(ValueError, match="not both"):
        antipodal_labels(np.eye(4)[None], pts, nrm, half_angle=0.2, mu=0.5)
    with pytest.raises(ValueError, match="surface_normals"):
        required_half_angle(np.eye(4)[None], pts, 2 * nrm)


@pytest.mark.parametrize("yaw,expected", [(0.0, True), (np.pi / 4, False)])
def test_box_top_grasp_on_faces_but_not_on_corners(yaw, expected):
    sp, sn = _surface(_box([0.04, 0.04, 0.06]), n=20000)
    T = hand_frame([0.0, 0.0, 0.06 - 0.02], [0.0, 0.0, -1.0], [np.cos(yaw), np.sin(yaw), 0.0])
    assert antipodal_labels(T[None], sp, sn, mu=0.5)[0] == expected


def test_box_wider_than_the_opening_is_not_graspable_across():
    sp, sn = _surface(_box([0.03, 0.10, 0.06]))
    T = hand_frame([0.0, 0.0, 0.04], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0])          # closing along the 10 cm side
    T2 = hand_frame([0.0, 0.0, 0.04], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0])         # closing along the 3 cm side
    assert antipodal_labels(np.stack([T, T2]), sp, sn).tolist() == [False, True]


def test_empty_hand_is_not_antipodal():
    sp, sn = _surface(_cylinder())
    T = hand_frame([1.0, 1.0, 0.08], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0])
    assert not antipodal_labels(T[None], sp, sn)[0]


# ---------------------------------------------------------------- sampler
def _observed_cylinder():
    sp, sn = _surface(_cylinder(), n=6000, seed=3)
    camera = np.array([0.5, 0.0, 0.3])
    visible = np.einsum("ij,ij->i", sn, camera - sp) > 0
    pts = sp[visible]
    return pts, estimate_normals(pts, k=20, viewpoint=camera), sp, sn


def test_sampled_hands_are_free_hold_points_and_approach_against_the_normal():
    pts, nrm, sp, sn = _observed_cylinder()
    g = sample_grasps(pts, nrm, np.random.default_rng(0), n_samples=60, min_points=10)
    assert len(g) >= 20
    lo, hi = HAND.boxes()["closing"]
    local = to_hand_frames(g.poses, pts)
    assert not hand_collides(local, HAND).any()
    assert np.all(in_box(local, lo, hi).sum(axis=1) >= 10)
    # approach is the reversed normal of the seed point; hands stay above the table
    np.testing.assert_allclose(np.einsum("ij,ij->i", g.poses[:, :3, 2], nrm[g.point_index]), -1.0, atol=1e-9)
    corners = np.c_[HAND.corners(), np.ones(8)] @ np.transpose(g.poses, (0, 2, 1))
    assert corners[..., 2].min() >= 0.0
    # on the cylinder's side the hand's up axis is the cylinder axis (least curvature)
    side = np.abs(g.poses[:, 2, 2]) < 0.3
    assert side.sum() >= 10
    assert np.all(np.abs(g.poses[side, 2, 0]) > np.cos(np.radians(10)))
    # most side grasps of a 6 cm cylinder are antipodal on the full surface
    assert antipodal_labels(g.poses[side], sp, sn).mean() > 0.8


def test_sampler_is_deterministic_and_validates_input():
    pts, nrm, _, _ = _observed_cylinder()
    a = sample_grasps(pts, nrm, np.random.default_rng(5), n_samples=30)
    b = sample_grasps(pts, nrm, np.random.default_rng(5), n_samples=30)
    np.testing.assert_array_equal(a.poses, b.poses)
    with pytest.raises(TypeError, match="rng"):
        sample_grasps(pts, nrm, "five")
    np.testing.assert_array_equal(sample_grasps(pts, nrm, 5, n_samples=30).poses, a.poses)
    with pytest.raises(ValueError, match="normals"):
        sample_grasps(pts, nrm[:10], np.random.default_rng(0))
    with pytest.raises(ValueError, match="n_samples"):
        sample_grasps(pts, nrm, np.random.default_rng(0), n_samples=0)
    with pytest.raises(ValueError, match="points"):
        sample_grasps(np.full((5, 3), np.nan), np.ones((5, 3)), np.random.default_rng(0))
    with pytest.raises(ValueError, match="min_points"):
        sample_grasps(pts, nrm, np.random.default_rng(0), min_points=-1)
    with pytest.raises(TypeError, match="n_samples"):
        sample_grasps(pts, nrm, np.random.default_rng(0), n_samples=True)
    with pytest.raises(ValueError, match="normals"):
        sample_grasps(pts, 2 * nrm, np.random.default_rng(0))
    with pytest.raises(ValueError, match="points"):
        to_hand_frames(np.eye(4)[None], np.zeros(3))
    with pytest.raises(ValueError, match="poses"):
        antipodal_labels(np.eye(3), pts, nrm)
    with pytest.raises(ValueError, match="poses"):
        antipodal_labels(np.full((1, 4, 4), np.nan), pts, nrm)
    assert antipodal_labels(np.zeros((0, 4, 4)), pts, nrm).shape == (0,)


def test_sensed_scene_is_deterministic_and_depth_noise_moves_points_by_about_a_millimetre():
    from scipy.spatial import cKDTree

    from pptutor.grasping.dataset import GraspScene, sense_scene
    from pptutor.objects.categories import make_object
    objs = [make_object("block", 12)]
    a = sense_scene(objs, seed=3, surface_points_per_object=500)
    b = sense_scene(objs, seed=3, surface_points_per_object=500)
    assert isinstance(a, GraspScene)
    np.testing.assert_array_equal(a.points, b.points)
    np.testing.assert_array_equal(a.normals, b.normals)
    noisy = sense_scene(objs, seed=3, surface_points_per_object=500, sigma_at_1m=0.003)
    shift = cKDTree(a.points).query(noisy.points)[0]
    # std 0.003 * z^2 along each ray, z about 0.6 m: roughly 1 mm
    assert 1e-4 < np.median(shift) < 2e-3
    assert set(np.unique(noisy.object_ids)) == set(a.object_poses)
