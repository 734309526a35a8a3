"""Tabletop world and depth cameras: geometry recovered from renders, ids, determinism."""
from __future__ import annotations

import numpy as np
import pytest

from pptutor.geometry.transforms import apply_pose, rotation_about_z, translation
from pptutor.objects import full_view_cloud, make_object
from pptutor.sim.camera import (CameraIntrinsics, DepthCamera, add_depth_noise, capture, depth_to_camera_points,
                                point_cloud, register, remove_table, render, two_view_cameras)
from pptutor.sim.tabletop import Tabletop

K = CameraIntrinsics.from_fov(320, 240, 45.0, near=0.1, far=2.0)


def _world_points(world, bid):
    return apply_pose(world.object_pose(bid), world.objects[bid].mesh.vertices)


def test_resting_objects_touch_the_table_top_at_z0():
    with Tabletop() as world:
        for k, cat in enumerate(("bottle", "mug", "coaster", "block")):
            bid = world.place(make_object(cat, k), xy=(0.15 * k - 0.2, 0.0), yaw=0.3 * k)
            z = _world_points(world, bid)[:, 2]
            assert abs(z.min()) < 2e-4, cat                          # on the plane, not in it
            assert np.ptp(z) == pytest.approx(world.objects[bid].extents[2], abs=1e-3)  # upright
        assert world.at_rest()


def test_box_extents_recovered_from_two_registered_views_within_2mm():
    box = make_object("block", 3)
    e = np.array(box.params["extents"])
    with Tabletop() as world:
        bid = world.place(box, xy=(0.03, -0.02), yaw=0.0)
        cams = two_view_cameras(target=(0.03, -0.02, 0.02), distance=0.45, elevation=np.radians(50),
                                azimuth=np.radians(20), intrinsics=CameraIntrinsics.from_fov(640, 480, 45))
        cloud = register([point_cloud(render(world.client, c), c) for c in cams])
    pts = cloud.points[cloud.object_ids == bid]
    assert len(pts) > 1000
    assert np.all(np.abs(np.ptp(pts, axis=0) - e) < 0.002), (np.ptp(pts, axis=0), e)
    assert np.all(np.abs(pts.min(axis=0) - [0.03 - e[0] / 2, -0.02 - e[1] / 2, 0.0]) < 0.002)


def test_off_centre_principal_point_still_lands_the_table_on_z0():
    Koff = CameraIntrinsics(200, 150, 180.0, 180.0, 70.0, 90.0, near=0.1, far=2.0)
    cam = DepthCamera.look_at([0.3, 0.1, 0.5], [0.0, 0.0, 0.0], intrinsics=Koff)
    with Tabletop() as world:
        box = make_object("block", 1)
        bid = world.place(box, xy=(0.0, 0.0))
        cloud = point_cloud(render(world.client, cam), cam)
        top = _world_points(world, bid)[:, 2].max()
    table = cloud.points[cloud.object_ids == world.table_id]
    assert len(table) > 1000 and np.abs(table[:, 2]).max() < 5e-4
    inner = np.all(np.abs(cloud.points[:, :2]) < np.array(box.params["extents"][:2]) / 2 - 0.003, axis=1)
    box_top = cloud.points[(cloud.object_ids == bid) & inner]
    assert len(box_top) > 30 and np.abs(box_top[:, 2] - top).max() < 5e-4


def test_back_projection_inverts_the_pinhole_model():
    rng = np.random.default_rng(0)
    depth = rng.uniform(0.3, 1.5, size=(K.height, K.width))
    depth[5, 7] = np.nan
    pts, idx = depth_to_camera_points(depth, K)
    assert len(pts) == K.width * K.height - 1 and 5 * K.width + 7 not in idx
    u = pts[:, 0] / pts[:, 2] * K.fx + K.cx - 0.5
    v = pts[:, 1] / pts[:, 2] * K.fy + K.cy - 0.5
    assert np.allclose(u, idx % K.width) and np.allclose(v, idx // K.width)
    assert np.allclose(pts[:, 2], depth.ravel()[idx])


def test_segmentation_ids_label_points_of_the_right_object():
    with Tabletop() as world:
        a = world.place(make_object("bottle", 1), xy=(-0.1, 0.0))
        b = world.place(make_object("mug", 1), xy=(0.1, 0.05), yaw=1.0)
        cam = DepthCamera.look_at([0.0, -0.5, 0.5], [0.0, 0.0, 0.05], intrinsics=K)
        cloud = point_cloud(render(world.client, cam), cam)
        boxes = {bid: (_world_points(world, bid).min(0), _world_points(world, bid).max(0)) for bid in (a, b)}
        assert set(np.unique(cloud.object_ids)) == {world.table_id, a, b}
        for bid, (lo, hi) in boxes.items():
            pts = cloud.points[cloud.object_ids == bid]
            assert len(pts) > 200
            assert np.all((pts >= lo - 1e-3) & (pts <= hi + 1e-3))
        cleaned = remove_table(cloud, world.table_id)
    assert world.table_id not in cleaned.object_ids and np.all(cleaned.points[:, 2] >= 0.002)
    assert len(cleaned) == np.sum((cloud.object_ids != world.table_id) & (cloud.points[:, 2] >= 0.002))
    assert np.allclose(cleaned.viewpoints, cam.position)


def test_two_views_are_90_degrees_apart_and_aimed_at_the_target():
    target = np.array([0.05, 0.02, 0.03])
    c1, c2 = two_view_cameras(target, distance=0.7, elevation=np.radians(30), azimuth=0.4)
    d1, d2 = c1.position - target, c2.position - target
    assert np.linalg.norm(d1) == pytest.approx(0.7) and np.linalg.norm(d2) == pytest.approx(0.7)
    assert np.dot(d1[:2], d2[:2]) == pytest.approx(0.0, abs=1e-12)
    assert d1[2] == pytest.approx(0.7 * np.sin(np.radians(30)))
    for cam in (c1, c2):
        assert np.allclose(cam.pose[:3, 2], -(cam.position - target) / 0.7)   # optical axis


def test_clutter_is_deterministic_for_a_seed_and_settles():
    objs = [make_object("bottle", 0), make_object("mug", 0), make_object("block", 0),
            make_object("distractor", 0), make_object("distractor", 1)]

    def run(seed):
        with Tabletop() as world:
            ids = world.drop_clutter(objs, seed=seed, max_steps=1500)
            assert world.at_rest()
            assert all(_world_points(world, i)[:, 2].min() > -1e-3 for i in ids)
            return np.stack([world.object_pose(i) for i in ids])

    a, b, c = run(5), run(5), run(6)
    assert np.array_equal(a, b)
    assert a.shape == c.shape and not np.allclose(a, c)


def test_depth_noise_grows_with_depth_squared_and_is_seeded():
    depth = np.full((200, 200), 2.0)
    noisy = add_depth_noise(depth, np.random.default_rng(1), sigma_at_1m=0.002, dropout=0.1)
    again = add_depth_noise(depth, np.random.default_rng(1), sigma_at_1m=0.002, dropout=0.1)
    assert np.array_equal(noisy, again, equal_nan=True)
    assert np.mean(np.isnan(noisy)) == pytest.approx(0.1, abs=0.01)
    assert np.nanstd(noisy) == pytest.approx(0.002 * 4, rel=0.05)


def test_full_view_clouds_follow_the_object_pose():
    with Tabletop() as world:
        bid = world.place(make_object("mug", 2), xy=(0.05, 0.05), yaw=0.8)
        pts, nrm = world.full_view_clouds(n_points=500, seed=3)[bid]
        ref, _ = full_view_cloud(world.objects[bid], world.object_pose(bid), 500, 3)
        assert np.allclose(pts, ref)
        T = translation([0.2, 0.0, 0.0]) @ rotation_about_z(0.1)
        world.set_object_pose(bid, T)
        assert np.allclose(world.object_pose(bid), T, atol=1e-9)


def test_bad_camera_input_is_rejected():
    with pytest.raises(ValueError, match="near"):
        CameraIntrinsics(10, 10, 5.0, 5.0, 5.0, 5.0, near=1.0, far=0.5)
    with pytest.raises(ValueError, match="pose"):
        DepthCamera(K, np.eye(3))
    with pytest.raises(ValueError, match="depth"):
        depth_to_camera_points(np.zeros((3, 3)), K)
    with pytest.raises(ValueError, match="clouds"):
        register([])
    with pytest.raises(TypeError, match="width"):
        CameraIntrinsics(10.5, 10, 5.0, 5.0, 5.0, 5.0)
    with pytest.raises(ValueError, match="fx"):
        CameraIntrinsics(10, 10, 0.0, 5.0, 5.0, 5.0)
    with pytest.raises(ValueError, match="elevation"):
        two_view_cameras(elevation=0.0)
    with pytest.raises(ValueError, match="dropout"):
        add_depth_noise(np.ones((3, 3)), np.random.default_rng(0), dropout=1.5)
    with pytest.raises(ValueError, match="cx"):
        CameraIntrinsics(10, 10, 5.0, 5.0, np.nan, 5.0)
    with pytest.raises(ValueError, match="eye"):
        DepthCamera.look_at([1.0, 0.0], [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="target"):
        two_view_cameras(target=(0.0, 0.0))
    with pytest.raises(TypeError, match="rng"):
        add_depth_noise(np.ones((3, 3)), None)
    with pytest.raises(ValueError, match="sigma_at_1m"):
        add_depth_noise(np.ones((3, 3)), np.random.default_rng(0), sigma_at_1m=np.nan)
    with pytest.raises(ValueError, match="xy"):
        with Tabletop() as world:
            world.place(make_object("block", 0), xy=(0.0, np.nan))
    with Tabletop() as world:
        with pytest.raises(ValueError, match="height"):
            world.drop_clutter([make_object("block", 0)], height=(0.1,))
        with pytest.raises(ValueError, match="body_id"):
            world.object_pose(999)


def test_capture_registers_views_removes_the_table_and_adds_seeded_noise():
    with Tabletop() as world:
        bid = world.place(make_object("coaster", 2), xy=(0.0, 0.0))
        cams = two_view_cameras(target=(0.0, 0.0, 0.0), distance=0.5, elevation=np.radians(60), intrinsics=K)
        clean = capture(world.client, cams, world.table_id)
        noisy = capture(world.client, cams, world.table_id, np.random.default_rng(2), sigma_at_1m=0.002)
        again = capture(world.client, cams, world.table_id, np.random.default_rng(2), sigma_at_1m=0.002)
        with pytest.raises(ValueError, match="rng"):
            capture(world.client, cams, sigma_at_1m=0.002)
    h = world.objects[bid].params["height"]
    assert set(clean.object_ids) == {bid}
    assert np.all(np.isin(np.round(clean.viewpoints, 9), np.round([c.position for c in cams], 9)).all(axis=1))
    top = clean.points[np.hypot(clean.points[:, 0], clean.points[:, 1]) < 0.03]
    assert np.abs(top[:, 2] - h).max() < 5e-4                        # flat top face at its height
    assert np.array_equal(noisy.points, again.points)
    spread = noisy.points[np.hypot(noisy.points[:, 0], noisy.points[:, 1]) < 0.03][:, 2]
    assert 0.0002 < np.std(spread) < 0.002                            # ~2 mm/m * (0.5 m)^2 along the ray


def test_pybullet_uses_the_mass_and_inertia_of_the_mesh():
    mug = make_object("mug", 6)
    with Tabletop() as world:
        bid = world.add(mug, np.eye(4))
        info = world._p.getDynamicsInfo(bid, -1, physicsClientId=world.client)
    assert info[0] == pytest.approx(mug.mass, rel=1e-6)
    assert np.allclose(info[3], mug.center_of_mass, atol=1e-7)
    assert np.allclose(sorted(info[2]), np.linalg.eigvalsh(mug.inertia), rtol=1e-4)


def test_a_small_block_dropped_into_a_mug_lands_inside_the_cup():
    mug = make_object("mug", 0)
    seed = next(s for s in range(200) if make_object("distractor", s).extents.max() < 0.018)
    small = make_object("distractor", seed)
    P = mug.params
    with Tabletop() as world:
        world.place(mug, xy=(0.0, 0.0))
        bid = world.add(small, translation([0.0, 0.0, P["height"] + 0.03]))
        world.settle(max_steps=1500)
        pts = _world_points(world, bid)
    # a single convex hull would hold the block up at the rim; the hollow parts let it fall in
    assert pts[:, 2].min() == pytest.approx(P["floor"], abs=1.5e-3)
    assert np.hypot(pts[:, 0], pts[:, 1]).max() < P["diameter"] / 2 - P["wall"] + 1e-3


def test_a_random_urdf_blob_rests_on_the_table():
    from pptutor.objects import random_urdf_object

    with Tabletop() as world:
        bid = world.place(random_urdf_object(5), xy=(0.0, 0.0))
        assert abs(_world_points(world, bid)[:, 2].min()) < 1e-3
