"""Procedural novel objects: sizes, watertightness, mass, splits, collision parts, export."""
from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from pptutor.geometry.transforms import rotation_about_x, translation
from pptutor.objects import (CATEGORIES, GRIPPER_OPENING, SPLITS, export_urdf, full_view_cloud,
                             make_object, make_objects, random_urdf_object, split_seeds)
from pptutor.objects.categories import bottle_profile
from pptutor.objects.profiles import shrink_convex

SEEDS = [0, 1, 2, 3, 4, 5, 100_000, 100_001, 199_999]
REPO = Path(__file__).resolve().parents[1]


def _inside_hull(part, pts, tol):
    n = part.face_normals
    d = np.einsum("ij,ij->i", n, part.triangles[:, 0])
    return np.all(pts @ n.T - d <= tol, axis=1)


@pytest.mark.parametrize("category", CATEGORIES)
def test_every_object_is_a_watertight_solid_with_positive_mass(category):
    for seed in SEEDS:
        obj = make_object(category, seed)
        assert obj.mesh.is_watertight and obj.mesh.is_volume, obj.name
        assert obj.mass == pytest.approx(obj.mesh.volume * obj.density)
        assert obj.mass > 0
        assert np.all(np.linalg.eigvalsh(obj.inertia) > 0)
        assert obj.mesh.bounds[0, 2] == pytest.approx(0.0, abs=1e-12)  # base on z = 0
        assert all(p.is_convex for p in obj.collision_parts)


def test_sizes_stay_in_the_documented_ranges_and_fit_the_gripper():
    for seed in range(40):
        b = make_object("bottle", seed)
        assert 0.10 <= b.extents[2] <= 0.20 + 1e-9
        assert max(b.extents[:2]) < GRIPPER_OPENING
        m = make_object("mug", seed)
        assert 0.06 <= m.extents[2] <= 0.12
        assert 0.060 <= m.params["diameter"] <= 0.085
        d = make_object("distractor", seed)
        assert np.all((d.extents >= 0.01 - 1e-12) & (d.extents <= 0.04 + 1e-12))
        c = make_object("coaster", seed)
        assert 0.005 <= c.extents[2] <= 0.010 and 0.08 <= c.params["diameter"] <= 0.12
        k = make_object("block", seed)
        assert np.allclose(k.extents, k.params["extents"])


def test_bottle_volume_matches_the_integral_of_its_profile():
    rng = np.random.default_rng(3)
    prof, _ = bottle_profile(rng)
    # Pappus-free check: V = integral of pi r(z)^2 dz over the outline, by the
    # trapezoid-of-frustums formula, times the polygon/circle area ratio of 48 sections.
    r, z = prof[:, 0], prof[:, 1]
    frusta = np.pi / 3 * np.diff(z) * (r[:-1] ** 2 + r[:-1] * r[1:] + r[1:] ** 2)
    ratio = 48 / (2 * np.pi) * np.sin(2 * np.pi / 48)
    from pptutor.objects.profiles import revolve_profile
    assert revolve_profile(prof, 48).volume == pytest.approx(frusta.sum() * ratio, rel=1e-6)


def test_block_inertia_is_the_textbook_box_formula():
    obj = make_object("block", 7)
    a, b, c = obj.params["extents"]
    m = obj.mass
    assert np.allclose(np.diag(obj.inertia), [m * (b * b + c * c) / 12, m * (a * a + c * c) / 12,
                                              m * (a * a + b * b) / 12], rtol=1e-9)
    assert np.allclose(obj.center_of_mass, [0, 0, c / 2])


def test_revolved_objects_have_their_centre_of_mass_on_the_axis():
    for cat in ("bottle", "coaster"):
        com = make_object(cat, 11).center_of_mass
        assert np.hypot(com[0], com[1]) < 1e-6


def test_mug_volume_is_cup_plus_handle_and_handle_sticks_out_along_x():
    mug = make_object("mug", 4)
    P = mug.params
    R, H, w, f, rh = P["diameter"] / 2, P["height"], P["wall"], P["floor"], P["handle_radius"]
    ratio = 48 / (2 * np.pi) * np.sin(2 * np.pi / 48)
    cup = ratio * np.pi * (R * R * H - (R - w) ** 2 * (H - f))
    handle = mug.mesh.volume - cup
    # handle: a tube of radius rh along a half-ellipse, so between pi rh^2 * (2 * reach) and a bit more
    assert np.pi * rh ** 2 * 2 * P["handle_reach"] * 0.9 < handle < np.pi * rh ** 2 * 0.2
    assert mug.mesh.bounds[1, 0] == pytest.approx(R + P["handle_reach"] + rh, abs=1.5e-3)
    assert mug.mesh.bounds[0, 0] == pytest.approx(-R, abs=1e-9)


@pytest.mark.parametrize("category", ["bottle", "mug"])
def test_collision_parts_cover_the_surface_and_do_not_bloat_it(category):
    obj = make_object(category, 2)
    pts, _ = full_view_cloud(obj, n_points=3000, seed=0)
    covered = np.zeros(len(pts), bool)
    for part in obj.collision_parts:
        covered |= _inside_hull(part, pts, tol=1e-3)
    assert covered.mean() > 0.99
    # the parts stay near the surface: a point 5 mm outside along the normal is outside all parts
    pts, nrm = full_view_cloud(obj, n_points=3000, seed=1)
    if category == "mug":  # the collision wall is thickened inwards on purpose: skip the cavity side
        inward = np.einsum("ij,ij->i", nrm[:, :2], pts[:, :2]) < 0
        inner_floor = np.abs(pts[:, 2] - obj.params["floor"]) < 1e-9
        pts, nrm = pts[~inward & ~inner_floor], nrm[~inward & ~inner_floor]
    outside = pts + 0.005 * nrm
    hit = np.zeros(len(pts), bool)
    for part in obj.collision_parts:
        hit |= _inside_hull(part, outside, tol=0.0)
    assert hit.mean() < 0.03


def test_bottle_slabs_follow_the_neck_unlike_a_single_hull():
    obj = make_object("bottle", 5)
    parts_volume = sum(p.volume for p in obj.collision_parts)
    assert parts_volume / obj.mesh.volume < 1.04   # circumscribed 16-gons: area factor 1.039 at most
    assert obj.mesh.convex_hull.volume / obj.mesh.volume > parts_volume / obj.mesh.volume


def test_shrink_convex_moves_every_face_inward_by_the_margin():
    box = make_object("block", 0).mesh
    small = shrink_convex(box, 0.001)
    assert np.allclose(small.extents, box.extents - 0.002, atol=1e-12)


def test_same_seed_same_object_and_splits_are_disjoint():
    a, b = make_object("bottle", 42), make_object("bottle", 42)
    assert np.array_equal(a.mesh.vertices, b.mesh.vertices)
    assert not np.allclose(make_object("bottle", 43).extents, a.extents)
    train, test = set(split_seeds("train", 500)), set(split_seeds("test", 500))
    assert not train & test
    assert make_object("mug", 5).split == "train" and make_object("mug", SPLITS["test"][5]).split == "test"
    assert [o.seed for o in make_objects("coaster", "test", 3, start=2)] == [100_002, 100_003, 100_004]


def test_bad_input_names_the_argument():
    with pytest.raises(ValueError, match="category"):
        make_object("banana", 0)
    with pytest.raises(ValueError, match="seed"):
        make_object("bottle", -1)
    with pytest.raises(TypeError, match="seed"):
        make_object("bottle", 1.5)
    with pytest.raises(ValueError, match="split"):
        split_seeds("validation", 3)
    with pytest.raises(TypeError, match="n"):
        split_seeds("train", 2.5)
    with pytest.raises(ValueError, match="index"):
        random_urdf_object(1000)
    with pytest.raises(ValueError, match="n_points"):
        full_view_cloud(make_object("block", 0), n_points=0)


def test_full_view_cloud_of_a_coaster_lies_on_its_surface_with_outward_normals():
    obj = make_object("coaster", 9)
    R, h = obj.params["diameter"] / 2, obj.params["height"]
    T = translation([0.1, -0.2, 0.3]) @ rotation_about_x(0.7)
    pts, nrm = full_view_cloud(obj, T, n_points=1000, seed=4)
    local = (pts - T[:3, 3]) @ T[:3, :3]
    r = np.hypot(local[:, 0], local[:, 1])
    on_caps = (np.abs(local[:, 2]) < 1e-9) | (np.abs(local[:, 2] - h) < 1e-9)
    on_side = np.abs(r - R) < R * (1 - np.cos(np.pi / 48)) + 1e-9
    assert np.all(on_caps | on_side)
    assert np.allclose(np.linalg.norm(nrm, axis=1), 1.0)
    centre = T[:3, :3] @ [0, 0, h / 2] + T[:3, 3]
    assert np.all(np.einsum("ij,ij->i", nrm, pts - centre) > 0)
    again, _ = full_view_cloud(obj, T, n_points=1000, seed=4)
    assert np.array_equal(pts, again)


def test_random_urdf_blob_is_recentred_and_novel():
    obj = random_urdf_object(17)
    assert obj.split == "novel" and obj.mesh.is_watertight
    lo, hi = obj.mesh.bounds
    assert lo[2] == pytest.approx(0.0, abs=1e-12)
    assert np.allclose((lo[:2] + hi[:2]) / 2, 0.0, atol=1e-12)
    assert 0.02 < obj.extents.max() < 0.15


def test_export_writes_a_urdf_outside_the_repo_once(tmp_path, monkeypatch):
    monkeypatch.setenv("PPTUTOR_CACHE", str(tmp_path))
    obj = make_object("mug", 3)
    path = export_urdf(obj)
    assert path.is_file() and tmp_path in path.parents and REPO not in path.parents
    root = ET.parse(path).getroot()
    assert float(root.find("link/inertial/mass").get("value")) == pytest.approx(obj.mass, rel=1e-8)
    collisions = root.findall("link/collision")
    assert len(collisions) == len(obj.collision_parts)
    for c in collisions:
        assert (path.parent / c.find("geometry/mesh").get("filename")).is_file()
    mtime = path.stat().st_mtime_ns
    assert export_urdf(obj) == path and path.stat().st_mtime_ns == mtime
    assert [p.name for p in path.parent.parent.iterdir()] == [path.parent.name]  # no temp folders left
    assert path.parent.name.startswith("000003-")
