"""Bottle onto coaster: primitives from partial clouds, place poses, the pipeline's stages and whole episodes."""
import json

import numpy as np
import pytest

from pptutor.geometry.transforms import invert_pose, rotation_about_x, rotation_about_z, translation
from pptutor.objects.categories import make_object
from pptutor.objects.sampling import full_view_cloud
from pptutor.agents.pipeline import run_bottle_to_coaster
from pptutor.agents.primitive_grasps import geometric_grasps, place_poses, task_filter
from pptutor.perception.primitives import (concentric_circle_fit, estimate_coaster, estimate_lying_bottle,
                                           estimate_upright_bottle, looks_lying)
from pptutor.tasks.bottles_on_coasters import BottlesOnCoasters


def visible_half(points, normals, viewpoint):
    """Points whose outward normal faces ``viewpoint`` (a crude single-view visibility)."""
    return points[np.einsum("ij,ij->i", normals, viewpoint - points) > 0]


def test_concentric_circle_fit_recovers_centre_and_radii_of_arcs():
    rng = np.random.default_rng(0)
    c = np.array([0.3, -0.2])
    radii = [0.02, 0.035]
    uv, lab = [], []
    for k, r in enumerate(radii):
        ang = rng.uniform(-0.5, 1.5, 60)  # only a partial arc of each circle is seen
        uv.append(c + r * np.stack([np.cos(ang), np.sin(ang)], 1))
        lab.append(np.full(60, k))
    got_c, got_r = concentric_circle_fit(np.concatenate(uv), np.concatenate(lab))
    assert np.allclose(got_c, c, atol=1e-9) and np.allclose(got_r, radii, atol=1e-9)


def test_upright_bottle_centre_and_height_from_the_visible_side():
    obj = make_object("bottle", 100_003)
    T = translation([0.1, 0.05, 0.0]) @ rotation_about_z(0.4)
    pts, nrm = full_view_cloud(obj, T, n_points=4000, seed=0)
    seen = visible_half(pts, nrm, np.array([0.8, 0.3, 0.6]))
    est = estimate_upright_bottle(seen)
    assert np.allclose(est.pose[:2, 3], [0.1, 0.05], atol=2e-3)
    assert est.length == pytest.approx(obj.params["height"], abs=5e-3)
    assert est.max_radius == pytest.approx(obj.params["max_diameter"] / 2, abs=3e-3)


def test_lying_bottle_axis_and_bottom_end_from_above():
    obj = make_object("bottle", 100_005)
    R = rotation_about_z(1.0) @ rotation_about_x(np.pi / 2)
    z = -(obj.mesh.vertices @ R[:3, :3].T)[:, 2].min()
    T = translation([0.0, 0.1, z]) @ R
    pts, nrm = full_view_cloud(obj, T, n_points=4000, seed=1)
    seen = visible_half(pts, nrm, np.array([0.5, 0.0, 0.8]))
    est = estimate_lying_bottle(seen)
    assert looks_lying(seen)
    up_pts, up_nrm = full_view_cloud(obj, np.eye(4), n_points=2000, seed=1)
    assert not looks_lying(visible_half(up_pts, up_nrm, np.array([0.5, 0.0, 0.8])))
    assert not est.upright
    assert est.pose[:3, 2] @ T[:3, 2] > 0.99          # axis found, pointing toward the top
    assert np.linalg.norm(est.pose[:3, 3] - T[:3, 3]) < 0.01   # bottom centre within 1 cm
    assert est.length == pytest.approx(obj.params["height"], abs=0.01)


def test_coaster_centre_from_its_top_face():
    obj = make_object("coaster", 100_001)
    pts, nrm = full_view_cloud(obj, translation([-0.1, 0.2, 0.0]), n_points=3000, seed=2)
    est = estimate_coaster(visible_half(pts, nrm, np.array([0.5, 0.0, 0.8])))
    assert np.allclose(est.centre, [-0.1, 0.2, obj.params["height"]], atol=2e-3)
    assert est.radius == pytest.approx(obj.params["diameter"] / 2, abs=3e-3)


def test_place_poses_keep_the_hand_object_transform_and_put_the_bottom_on_the_coaster():
    obj = make_object("bottle", 100_003)
    pts, nrm = full_view_cloud(obj, translation([0.1, 0.0, 0.0]), n_points=3000, seed=0)
    est = estimate_upright_bottle(pts)
    grasps = geometric_grasps(est)
    assert len(grasps) > 0 and task_filter(grasps, est).all()
    top = np.array([-0.1, 0.2, 0.008])
    for T_place in place_poses(grasps[0], est.pose, top, clearance=0.01):
        T_obj_goal = T_place @ invert_pose(grasps[0]) @ est.pose
        assert np.allclose(invert_pose(T_place) @ T_obj_goal, invert_pose(grasps[0]) @ est.pose)
        assert np.allclose(T_obj_goal[:3, 3], top + [0, 0, 0.01], atol=1e-9)
        assert T_obj_goal[2, 2] == pytest.approx(1.0)


def test_gpd_candidates_on_a_sensed_upright_bottle_pass_the_filters():
    from pptutor.agents.primitive_grasps import antipodal_filter, gpd_grasps
    from pptutor.geometry.pointcloud import estimate_normals

    obj = make_object("bottle", 100_003)
    pts, nrm = full_view_cloud(obj, np.eye(4), n_points=3000, seed=0)
    view = np.array([0.6, 0.0, 0.5])
    seen = visible_half(pts, nrm, view)
    normals = estimate_normals(seen, k=15, viewpoint=view)
    est = estimate_upright_bottle(seen)
    cands = gpd_grasps(seen, normals, np.random.default_rng(0), n_samples=100)
    keep = task_filter(cands, est) & antipodal_filter(cands, seen, normals)
    assert 0 < keep.sum() < len(cands)


def test_grasps_from_below_or_at_the_bottom_are_filtered_out():
    obj = make_object("bottle", 100_003)
    pts, _ = full_view_cloud(obj, np.eye(4), n_points=3000, seed=0)
    est = estimate_upright_bottle(pts)
    g = geometric_grasps(est)[0].copy()
    low = g.copy()
    low[2, 3] = 0.02               # 2 cm above the bottom: cannot be placed (Sec. 5.3.3)
    below = g.copy()
    below[:3, :3] = below[:3, :3] @ rotation_about_x(np.pi / 2)[:3, :3]  # approach turned to point up
    assert list(task_filter(np.array([g, low, below]), est)) == [True, False, below[2, 2] <= 0.3]


def test_scene_layout_is_seeded_and_separated():
    task = BottlesOnCoasters()
    (c1, b1), n1 = task.layout(3)
    (c2, b2), n2 = task.layout(3)
    assert np.array_equal(b1.pose, b2.pose) and n1 == n2
    assert np.linalg.norm(b1.pose[:2, 3] - c1.pose[:2, 3]) >= 0.2
    assert b1.obj.seed >= 100_000 and b1.obj.split == "test"  # test split: novel objects
    assert [o.role for o in (c1, b1)] == ["target", "mover"]
    with pytest.raises(ValueError, match="start"):
        run_bottle_to_coaster(0, start="upside-down")
    with pytest.raises(TypeError, match="seed"):
        run_bottle_to_coaster("0")
    with pytest.raises(ValueError, match="force"):
        run_bottle_to_coaster(0, force=-1.0)
    with pytest.raises(ValueError, match="grasp_source"):
        run_bottle_to_coaster(0, grasp_source="magic")
    with pytest.raises(ValueError, match="points"):
        looks_lying(np.zeros((5, 2)))


def test_upright_episode_places_the_bottle_and_holds_it_by_friction_only():
    r = run_bottle_to_coaster(1, start="upright", record=True)
    assert r.grasp_success and r.place_success and r.success and r.failure is None
    assert r.tilt_deg < 20 and r.centre_offset < 0.02
    assert r.sim_time < 60
    assert [f[0] for f in r.frames] == ["scene", "approach", "lift", "place", "final"]
    assert r.frames[0][1].shape == (180, 240, 3)
    # the replay saw the bottle rise and end near the coaster
    z = [max(T[2, 3] for T in s["objects"].values()) for s in r.states]
    assert max(z) > 0.1


def test_lying_episode_picks_from_above_and_stands_the_bottle_up():
    r = run_bottle_to_coaster(3, start="lying")
    assert r.success, r.failure
    assert r.tilt_deg < 20


def test_a_weak_squeeze_cannot_lift_the_bottle():
    # friction, not a weld, holds the bottle: with 0.02 N per pad and mu = 0.8 friction carries
    # at most 0.032 N, a tenth of this 42 g bottle's weight
    r = run_bottle_to_coaster(1, start="upright", force=0.02)
    assert not r.grasp_success and r.failure == "grasp failed"


def test_experiment_quick_writes_rates(tmp_path):
    from pptutor.experiments.bottle_to_coaster import main, summarize

    eps = [{"grasp_success": True, "place_success": True, "success": True, "failure": None,
            "timings": {"total": 1.0}, "sim_time": 2.0},
           {"grasp_success": True, "place_success": False, "success": False, "failure": "fell over",
            "timings": {"total": 3.0}, "sim_time": 2.0},
           {"grasp_success": False, "place_success": False, "success": False, "failure": "grasp failed",
            "timings": {"total": 2.0}, "sim_time": 2.0}]
    s = summarize(eps)
    assert s["grasp_rate"] == pytest.approx(2 / 3) and s["place_rate_given_grasp"] == 0.5
    assert s["task_rate"] == pytest.approx(1 / 3) and s["failures"] == {"fell over": 1, "grasp failed": 1}
    assert main(["--quick", "--out", str(tmp_path)]) == 0
    rep = json.loads((tmp_path / "bottle_to_coaster_quick.json").read_text())
    assert set(rep["runs"]["geometric"]) == {"upright", "lying"}
    assert rep["runs"]["geometric"]["upright"]["summary"]["n"] == 1
    assert rep["seeds"] == [0] and rep["library_version"] and rep["wall_time_s"] > 0
    assert "--quick" in rep["command"] and rep["settings"]["starts"] == ["upright", "lying"]
    two = rep["two_bottles"]["0 distractors"]
    assert two["summary"]["rows"]["entire task"]["n"] == 1 and len(two["episodes"]) == 1


def test_judge_place_applies_the_stated_success_conditions_to_hand_made_poses():
    # the conditions of the module docstring, on poses set by hand (no physics step):
    # tilt <= 20 deg, COM >= 2 cm inside the rim, bottom within 2 cm of the coaster top
    task = BottlesOnCoasters()
    task.reset(0)
    try:
        world = task.world
        coaster, bottle = task.targets[0], task.movers[0]
        coaster_obj, bottle_obj = task.by_body[coaster].obj, task.by_body[bottle].obj
        c = np.array([0.15, 0.05])
        world.set_object_pose(coaster, translation([c[0], c[1], 0.0]))
        top = coaster_obj.params["height"]
        rim = coaster_obj.params["diameter"] / 2
        com_h = bottle_obj.center_of_mass[2]
        cases = [
            (translation([*c, top]), True),
            (translation([*c, top]) @ rotation_about_x(np.radians(15)), True),    # COM off by com_h sin 15
            (translation([*c, top]) @ rotation_about_x(np.radians(25)), False),   # beyond 20 deg
            (translation([*c, top + 0.03]), False),                               # 3 cm above the top
            (translation([*c, top + 0.015]), True),                               # 1.5 cm above
            (translation([c[0] + rim - 0.025, c[1], top]), True),                 # COM 2.5 cm inside the rim
            (translation([c[0] + rim - 0.015, c[1], top]), False),                # 1.5 cm inside
            (translation([*c, top + 0.04]) @ rotation_about_x(np.pi / 2), False),  # on its side
            (translation([*c, top + 0.13]) @ rotation_about_x(np.pi), False),      # upside down
        ]
        assert com_h * np.sin(np.radians(15)) < rim - 0.02     # the 15-degree case keeps its COM inside
        for pose, ok in cases:
            world.set_object_pose(bottle, pose)
            got_ok, info = task.on_target(bottle, coaster, pose)
            assert got_ok == ok, (pose[:3, 3], info)
        # the release pose decides Table 4.2's error types
        upright = translation([*c, top])
        assert task._place_failure(bottle, upright @ rotation_about_x(np.pi), upright) == "upside down"
        assert task._place_failure(bottle, upright @ rotation_about_x(np.pi / 2), upright) == "sideways"
        assert task._place_failure(bottle, upright, upright @ rotation_about_x(np.pi / 2)) == "fell over"
        assert task._place_failure(bottle, upright, upright @ rotation_about_x(np.radians(30))) == "tilted"
        assert task._place_failure(bottle, upright, upright) == "missed target"
    finally:
        task.close()
