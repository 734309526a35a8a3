"""Tests of Trans, Crop, Proj and the pick descriptor (Gualtieri 2021, Def 4.1, App. B)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from pptutor.geometry.descriptors import crop, pick_descriptor, project, transform
from pptutor.geometry.transforms import rotation_about_x, rotation_about_z, translation


def reference_project(d, C, N, nx, ny):
    """Direct transcription of Alg B.3, one point at a time (0-based indices, rows = points)."""
    I = np.zeros((nx, ny, 12))
    for i in range(len(C)):
        j = math.floor((C[i][0] + 0.5 * d[0]) * (nx - 1) / d[0])
        k = math.floor((C[i][1] + 0.5 * d[1]) * (ny - 1) / d[1])
        v = 1 - (C[i][2] + 0.5 * d[2]) / d[2]
        if v > I[j, k, 0]:
            I[j, k, 0] = v
            I[j, k, 3:6] = N[i]
        j = math.floor((C[i][0] + 0.5 * d[0]) * (nx - 1) / d[0])
        k = math.floor((C[i][2] + 0.5 * d[2]) * (ny - 1) / d[2])
        v = 1 - (C[i][1] + 0.5 * d[1]) / d[1]
        if v > I[j, k, 1]:
            I[j, k, 1] = v
            I[j, k, 6:9] = N[i]
        j = math.floor((C[i][1] + 0.5 * d[1]) * (nx - 1) / d[1])
        k = math.floor((C[i][2] + 0.5 * d[2]) * (ny - 1) / d[2])
        v = 1 - (C[i][0] + 0.5 * d[0]) / d[0]
        if v > I[j, k, 2]:
            I[j, k, 2] = v
            I[j, k, 9:12] = N[i]
    return I


def _random_box_cloud(rng, n, d):
    pts = (rng.random((n, 3)) - 0.5) * d
    nrm = rng.normal(size=(n, 3))
    return pts, nrm / np.linalg.norm(nrm, axis=1, keepdims=True)


# ---------------------------------------------------------------- transform
def test_transform_of_hand_worked_pose():
    T = translation([1.0, 2.0, 3.0]) @ rotation_about_z(np.pi / 2)
    got = transform(T, [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    np.testing.assert_allclose(got, [[1.0, 3.0, 3.0], [1.0, 2.0, 4.0]], atol=1e-12)


def test_transform_then_inverse_is_identity():
    rng = np.random.default_rng(1)
    T = translation(rng.normal(size=3)) @ rotation_about_x(0.7) @ rotation_about_z(-1.2)
    pts = rng.normal(size=(50, 3))
    back = transform(np.linalg.inv(T), transform(T, pts))
    np.testing.assert_allclose(back, pts, atol=1e-12)


@pytest.mark.parametrize("T", [np.eye(3), np.diag([1.0, 1.0, -1.0, 1.0]), np.full((4, 4), np.nan)])
def test_transform_rejects_non_poses(T):
    with pytest.raises(ValueError):
        transform(T, np.zeros((2, 3)))


# ---------------------------------------------------------------- crop
def test_crop_bounds_are_inclusive_and_indices_point_back():
    d = [0.2, 0.4, 0.6]
    pts = np.array([
        [0.1, 0.2, 0.3],       # corner: kept
        [-0.1, -0.2, -0.3],    # opposite corner: kept
        [0.1000001, 0.0, 0.0],  # just outside in x
        [0.0, -0.2000001, 0.0],  # just outside in y
        [0.0, 0.0, 0.31],      # outside in z
        [0.0, 0.0, 0.0],       # centre: kept
    ])
    kept, idx = crop(d, pts)
    assert idx.tolist() == [0, 1, 5]
    np.testing.assert_array_equal(kept, pts[[0, 1, 5]])


def test_crop_of_empty_cloud_is_empty():
    kept, idx = crop([1.0, 1.0, 1.0], np.zeros((0, 3)))
    assert kept.shape == (0, 3) and idx.shape == (0,)


@pytest.mark.parametrize("size", [[0.0, 1.0, 1.0], [1.0, -1.0, 1.0], [1.0, 1.0], [np.nan, 1.0, 1.0]])
def test_crop_rejects_bad_sizes(size):
    with pytest.raises(ValueError, match="size"):
        crop(size, np.zeros((3, 3)))


@pytest.mark.parametrize("points", [np.zeros((3, 2)), np.zeros(3), np.array([[0.0, np.nan, 0.0]])])
def test_crop_rejects_bad_points(points):
    with pytest.raises(ValueError, match="points"):
        crop([1.0, 1.0, 1.0], points)


# ---------------------------------------------------------------- project
def test_project_single_point_hand_worked():
    d = np.array([0.1, 0.2, 0.4])
    p = np.array([[0.0, 0.05, -0.1]])           # centre in x, 3/4 along y, 1/4 along z
    n = np.array([[0.0, 0.6, 0.8]])
    I = project(d, p, n, shape=(11, 21))
    assert I.shape == (11, 21, 12)
    # channel 0: j = floor(0.05 * 10 / 0.1) = 5, k = floor(0.15 * 20 / 0.2) = 15, v = 1 - 0.1/0.4
    assert I[5, 15, 0] == pytest.approx(0.75)
    np.testing.assert_array_equal(I[5, 15, 3:6], n[0])
    # channel 1: j = 5, k = floor(0.1 * 20 / 0.4) = 5, v = 1 - 0.15 / 0.2
    assert I[5, 5, 1] == pytest.approx(0.25)
    np.testing.assert_array_equal(I[5, 5, 6:9], n[0])
    # channel 2: j = floor(0.15 * 10 / 0.2) = 7, k = 5, v = 1 - 0.05 / 0.1
    assert I[7, 5, 2] == pytest.approx(0.5)
    np.testing.assert_array_equal(I[7, 5, 9:12], n[0])
    assert np.count_nonzero(I) == 3 + 3 * 2          # the normal has two non-zero components


def test_project_keeps_the_nearest_point_and_first_of_ties():
    d = np.ones(3)
    pts = np.array([[0.0, 0.0, 0.2], [0.0, 0.0, -0.3], [0.0, 0.0, -0.3]])
    nrm = np.array([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]])
    I = project(d, pts, nrm, shape=(3, 3))
    assert I[1, 1, 0] == pytest.approx(0.8)        # lowest z: nearest the viewer at the z = -d3/2 face
    np.testing.assert_array_equal(I[1, 1, 3:6], [0, 1.0, 0])  # the first of the two ties


def test_points_on_the_far_face_leave_no_trace():
    d = np.ones(3)
    I = project(d, [[0.5, 0.5, 0.5]], [[0.0, 0.0, 1.0]], shape=(4, 4))
    assert not I.any()                              # v = 0 everywhere: strict > keeps 0


@pytest.mark.parametrize("seed,n,shape", [(0, 1, (60, 60)), (1, 500, (60, 60)), (2, 3000, (7, 13)),
                                           (3, 2000, (2, 2)), (4, 4000, (31, 5))])
def test_project_equals_transcription_of_alg_b3(seed, n, shape):
    rng = np.random.default_rng(seed)
    d = rng.uniform(0.02, 0.3, size=3)
    pts, nrm = _random_box_cloud(rng, n, d)
    # points on the faces, edges and repeated points exercise bounds and ties
    pts[: n // 10] = np.round(pts[: n // 10] / (0.5 * d)) * (0.5 * d)
    pts[n // 10: n // 5] = pts[: n // 10][: len(pts[n // 10: n // 5])]
    got = project(d, pts, nrm, shape)
    want = reference_project(d, pts, nrm, *shape)
    np.testing.assert_array_equal(got, want)


def test_project_on_quantised_grid_has_many_ties():
    rng = np.random.default_rng(5)
    d = np.array([0.1, 0.1, 0.1])
    pts = (rng.integers(0, 5, size=(800, 3)) / 4 - 0.5) * d
    nrm = rng.normal(size=(800, 3))
    np.testing.assert_array_equal(project(d, pts, nrm, (9, 9)), reference_project(d, pts, nrm, 9, 9))


def test_project_rejects_bad_input():
    d = np.ones(3)
    pts = np.zeros((4, 3))
    with pytest.raises(ValueError, match="normals"):
        project(d, pts, np.zeros((3, 3)))
    with pytest.raises(ValueError, match="normals"):
        project(d, pts, np.full((4, 3), np.nan))
    with pytest.raises(ValueError, match="inside"):
        project(d, np.array([[0.6, 0.0, 0.0]]), np.zeros((1, 3)))
    with pytest.raises(ValueError, match="shape"):
        project(d, pts, pts, shape=(1, 60))
    with pytest.raises(ValueError, match="shape"):
        project(d, pts, pts, shape=(60,))
    with pytest.raises(ValueError, match="size"):
        project([1.0, 0.0, 1.0], pts, pts)


# ---------------------------------------------------------------- pick descriptor
def test_pick_descriptor_is_invariant_to_moving_cloud_and_gripper_together():
    rng = np.random.default_rng(7)
    pts, nrm = _random_box_cloud(rng, 2000, np.array([0.3, 0.3, 0.3]))
    T = translation([0.02, -0.01, 0.03]) @ rotation_about_x(0.4)
    M = translation([0.5, 0.2, -0.1]) @ rotation_about_z(1.1) @ rotation_about_x(-0.3)
    size = [0.1, 0.08, 0.12]
    a = pick_descriptor(pts, nrm, T, size, (20, 20))
    b = pick_descriptor(transform(M, pts), nrm @ M[:3, :3].T, M @ T, size, (20, 20))
    np.testing.assert_allclose(a, b, atol=1e-9)
    assert np.count_nonzero(a[..., 0]) > 50


def test_pick_descriptor_of_a_wall_in_front_of_the_gripper():
    # a plane z = 0.02 in the world seen by a gripper at the origin rotated 180 deg about x:
    # in the gripper frame the plane sits at z = -0.02, so v = 1 - (0.03 - 0.02)/0.06 = 5/6
    g = np.linspace(-0.2, 0.2, 81)
    xx, yy = np.meshgrid(g, g)
    pts = np.column_stack([xx.ravel(), yy.ravel(), np.full(xx.size, 0.02)])
    nrm = np.tile([0.0, 0.0, 1.0], (len(pts), 1))
    I = pick_descriptor(pts, nrm, rotation_about_x(np.pi), [0.06, 0.06, 0.06], (5, 5))
    lit = I[..., 0] > 0
    np.testing.assert_allclose(I[..., 0][lit], 5 / 6)
    np.testing.assert_allclose(I[..., 3:6][lit], np.tile([0.0, 0.0, -1.0], (lit.sum(), 1)), atol=1e-12)


def test_pick_descriptor_of_empty_crop_is_zero():
    I = pick_descriptor(np.array([[5.0, 5.0, 5.0]]), np.array([[0.0, 0.0, 1.0]]), np.eye(4), [0.1] * 3, (8, 8))
    assert I.shape == (8, 8, 12) and not I.any()


def test_pixel_sizes_follow_alg_b3_index_and_are_anisotropic_for_a_long_box():
    from pptutor.geometry.descriptors import pixel_size
    # a 24 x 8.5 x 12 cm box at 60 x 60: view along z has rows along x (0.24 / 59 m) and columns
    # along y (0.085 / 59 m); a point moved by one such step moves by exactly one cell
    px = pixel_size([0.24, 0.085, 0.12], (60, 60))
    np.testing.assert_allclose(px, [[0.24 / 59, 0.085 / 59], [0.24 / 59, 0.12 / 59], [0.085 / 59, 0.12 / 59]])
    d = np.array([0.24, 0.085, 0.12])
    pts = np.array([[-0.12 + 10.5 * px[0, 0], -0.0425 + 3.5 * px[0, 1], 0.0]])
    img = project(d, pts, np.array([[0.0, 0.0, 1.0]]), (60, 60))
    assert np.argwhere(img[..., 0] > 0).tolist() == [[10, 3]]


def test_pick_descriptors_batch_matches_one_at_a_time_at_the_stated_resolution():
    from pptutor.geometry.descriptors import (DISSERTATION_SHAPE, LARGE_PICK_VOLUME, STANDARD_PICK_VOLUME,
                                              pick_descriptors)
    rng = np.random.default_rng(4)
    pts, nrm = _random_box_cloud(rng, 500, np.array([0.3, 0.3, 0.3]))
    poses = np.stack([translation(rng.normal(size=3) * 0.02) @ rotation_about_z(a) for a in (0.0, 1.0, 2.5)])
    got = pick_descriptors(pts, nrm, poses)
    assert got.shape == (3, 60, 60, 12) and DISSERTATION_SHAPE == (60, 60)
    for m in range(3):
        np.testing.assert_array_equal(got[m], pick_descriptor(pts, nrm, poses[m], STANDARD_PICK_VOLUME, (60, 60)))
    lv = pick_descriptors(pts, nrm, poses[:1], LARGE_PICK_VOLUME, (20, 20))
    assert lv.shape == (1, 20, 20, 12)
    # the larger volume sees at least the points of the standard one
    assert (lv[0, ..., 0] > 0).sum() > 0
    assert len(crop(LARGE_PICK_VOLUME, pts)[0]) >= len(crop(STANDARD_PICK_VOLUME, pts)[0])
    with pytest.raises(ValueError, match="poses"):
        pick_descriptors(pts, nrm, np.eye(4))
