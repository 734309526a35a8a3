"""meshcat helpers: colours, wireframes, static HTML without a server, live viewers cleaned up."""
from __future__ import annotations

import re

import numpy as np
import psutil
import pytest

from pptutor.geometry.transforms import rotation_about_x, translation
from pptutor.viz.meshcat_view import (LiveViewer, MeshcatScene, close_all_viewers, cloud_scene, colors_by_height,
                                      colors_by_id, colors_by_normal, gripper_wireframe)

PAYLOAD = re.compile(r'handle_command_bytearray\(_ppBytes\("([A-Za-z0-9+/=]+)"\)\)')
# meshcat's own server page embeds the same packed commands as data: URLs
SERVER_PAYLOAD = re.compile(r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"\)')


def _meshcat_children():
    return [p for p in psutil.Process().children(recursive=True)
            if "meshcat" in " ".join(p.cmdline())]


def _scene():
    rng = np.random.default_rng(0)
    pts = rng.normal(size=(200, 3)) * 0.05
    grasps = [translation([0.0, 0.0, 0.1]), translation([0.05, 0.0, 0.1]) @ rotation_about_x(0.5)]
    return cloud_scene(pts, colors_by_height(pts), grasps, grasp_colors=[[1, 0, 0], [0, 1, 0]])


def test_colors_by_height_runs_from_low_to_high_end_of_the_map():
    pts = np.array([[0, 0, 0.0], [0, 0, 0.5], [0, 0, 1.0]])
    c = colors_by_height(pts, cmap="gray")
    assert np.allclose(c[0], 0.0) and np.allclose(c[2], 1.0) and np.allclose(c[1], 0.5, atol=0.01)
    assert np.allclose(colors_by_height(pts, lo=0.0, hi=2.0, cmap="gray")[2], 0.5, atol=0.01)


def test_colors_by_normal_and_id():
    assert np.allclose(colors_by_normal([[1, 0, 0], [0, 0, -1]]), [[1, .5, .5], [.5, .5, 0]])
    c = colors_by_id(np.array([3, 7, 3, 11]))
    assert np.array_equal(c[0], c[2]) and not np.array_equal(c[0], c[1])
    with pytest.raises(ValueError, match="ids"):
        colors_by_id(np.array([0.5, 1.0]))


def test_gripper_wireframe_fingers_are_the_opening_apart_along_y_and_point_along_z():
    T = translation([0.1, 0.2, 0.3]) @ rotation_about_x(np.pi / 2)   # hand z -> world -y
    seg = gripper_wireframe(T, half_opening=0.04, finger_length=0.05)
    left, right = seg[0], seg[1]
    assert np.allclose(right[0] - left[0], T[:3, 1] * 0.08)            # closing axis, full opening
    assert np.allclose(left[1] - left[0], T[:3, 2] * 0.05)             # fingers along approach
    assert np.allclose((left[0] + right[0] + left[1] + right[1]) / 4, T[:3, 3])  # centred on the origin


def test_static_html_is_self_contained_deterministic_and_needs_no_server(tmp_path):
    before = _meshcat_children()
    html = _scene().static_html()
    assert html == _scene().static_html()                        # byte-identical for the same scene
    assert "MeshCat.Viewer" in html and "<script src=" not in html  # viewer inlined, nothing fetched
    # the cloud, the hands, the camera's target and position, hidden grid and axes
    assert len(PAYLOAD.findall(html)) == 6
    path = _scene().write_html(tmp_path / "sub" / "scene.html")
    assert path.read_text() == html
    assert _meshcat_children() == before


def test_live_viewer_packs_the_same_scene_as_our_static_html_and_leaves_no_process():
    scene = _scene()
    before = {p.pid for p in _meshcat_children()}
    with scene.show() as viewer:
        proc = viewer.server_proc
        assert proc.poll() is None and proc.pid in {p.pid for p in _meshcat_children()}
        server = SERVER_PAYLOAD.findall(viewer.server_html())
        assert "iframe" in viewer._repr_html_()
    assert proc.poll() is not None
    assert sorted(server) == sorted(PAYLOAD.findall(scene.static_html()))
    assert {p.pid for p in _meshcat_children()} == before


def test_close_all_viewers_ends_every_server():
    viewers = [LiveViewer(), LiveViewer()]
    procs = [v.server_proc for v in viewers]
    assert close_all_viewers() >= 2
    assert all(p.poll() is not None for p in procs)
    assert _meshcat_children() == []
    viewers[0].close()                                               # closing twice is harmless


def test_bad_input_is_rejected():
    with pytest.raises(ValueError, match="points"):
        MeshcatScene().add_points("c", np.zeros((4, 2)))
    with pytest.raises(ValueError, match="colors"):
        MeshcatScene().add_points("c", np.zeros((4, 3)), np.zeros((3, 3)))
    with pytest.raises(ValueError, match="segments"):
        MeshcatScene().add_segments("s", np.zeros((4, 3)))
    with pytest.raises(ValueError, match="name"):
        MeshcatScene().add_points("", np.zeros((4, 3)))
    with pytest.raises(ValueError, match="poses"):
        MeshcatScene().add_grippers("g", [])


def test_tabletop_scene_draws_each_object_the_table_and_the_cloud():
    from pptutor.objects import make_object
    from pptutor.sim.camera import capture, two_view_cameras
    from pptutor.sim.tabletop import Tabletop
    from pptutor.viz.meshcat_view import tabletop_scene

    with Tabletop() as world:
        a = world.place(make_object("bottle", 0), xy=(-0.05, 0.0))
        b = world.place(make_object("mug", 0), xy=(0.07, 0.0))
        cloud = capture(world.client, two_view_cameras((0, 0, 0.05), 0.6), world.table_id)
        scene = tabletop_scene(world, cloud)
    assert scene.names == [f"objects/bottle_000000_{a}", f"objects/mug_000000_{b}", "table", "cloud"]
    assert "MeshCat.Viewer" in scene.static_html()
