"""Normals and curvature axes against analytic spheres, cylinders and planes (Sec. 4.1.1)."""
from __future__ import annotations

import numpy as np
import pytest

from pptutor.geometry.pointcloud import curvature_axes, estimate_normals, orient_toward


def _angle_deg(a, b, signed=True):
    c = np.einsum("ij,ij->i", a, b) / np.linalg.norm(a, axis=1) / np.linalg.norm(b, axis=1)
    if not signed:
        c = np.abs(c)
    return np.degrees(np.arccos(np.clip(c, -1.0, 1.0)))


def _sphere(rng, n, radius, centre, noise=0.0):
    u = rng.normal(size=(n, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    return centre + radius * u + rng.normal(scale=noise, size=(n, 3)), u


def _cylinder(rng, n, radius, height):
    theta = rng.uniform(0, 2 * np.pi, n)
    z = rng.uniform(-height / 2, height / 2, n)
    normal = np.column_stack([np.cos(theta), np.sin(theta), np.zeros(n)])
    return radius * normal + np.column_stack([np.zeros((n, 2)), z]), normal


@pytest.mark.parametrize("seed,radius,noise", [(0, 0.05, 0.0), (1, 0.03, 0.0001), (2, 0.1, 0.0005)])
def test_sphere_normals_within_5_degrees_and_face_the_sensor(seed, radius, noise):
    rng = np.random.default_rng(seed)
    centre = np.array([0.3, -0.1, 0.2])
    pts, truth = _sphere(rng, 4000, radius, centre, noise)
    outside = centre + 3 * radius * truth          # a sensor just outside each point
    normals = estimate_normals(pts, k=30, viewpoint=outside)
    err = _angle_deg(normals, truth)
    assert np.all(err < 5.0), f"worst {err.max():.2f} deg"
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0)


def test_sphere_normals_seen_from_one_camera_point_at_it():
    rng = np.random.default_rng(3)
    pts, truth = _sphere(rng, 3000, 0.05, np.zeros(3))
    camera = np.array([0.0, 0.0, 1.0])
    visible = truth[:, 2] > 0.1                     # the cap the camera sees
    normals = estimate_normals(pts[visible], k=30, viewpoint=camera)
    assert np.all(np.einsum("ij,ij->i", normals, camera - pts[visible]) > 0)
    inner = truth[visible, 2] > 0.25                # away from the cap's one-sided rim
    assert np.all(_angle_deg(normals[inner], truth[visible][inner]) < 5.0)


@pytest.mark.parametrize("seed,radius", [(4, 0.03), (5, 0.015)])
def test_cylinder_normals_and_least_curvature_axis(seed, radius):
    rng = np.random.default_rng(seed)
    pts, truth = _cylinder(rng, 5000, radius, 0.15)
    normals = estimate_normals(pts, k=30, viewpoint=pts + truth)
    # neighbourhoods at the open rims are one-sided: judge points at least 5 mm inside
    interior = np.abs(pts[:, 2]) < 0.07
    assert np.all(_angle_deg(normals[interior], truth[interior]) < 5.0)
    query = rng.choice(np.flatnonzero(interior), 200, replace=False)
    frame = curvature_axes(pts, normals, radius=0.6 * radius, query=query)
    axis = np.tile([0.0, 0.0, 1.0], (len(query), 1))
    assert np.all(_angle_deg(frame.minor, axis, signed=False) < 5.0)
    # the averaged normal leans toward wherever the random ball holds more points
    assert np.all(_angle_deg(frame.normal, truth[query]) < 10.0)
    # the major axis runs around the cylinder: within 5 degrees of perpendicular to its axis
    assert np.all(np.abs(90.0 - _angle_deg(frame.major, axis)) < 5.0)
    # right-handed orthonormal frames
    R = np.stack([frame.normal, frame.major, frame.minor], axis=-1)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-9)


def test_plane_normal_is_exact_and_flips_toward_viewpoint():
    g = np.linspace(-0.05, 0.05, 21)
    xx, yy = np.meshgrid(g, g)
    pts = np.column_stack([xx.ravel(), yy.ravel(), 0.5 * xx.ravel()])    # plane z = x / 2
    truth = np.array([-0.5, 0.0, 1.0]) / np.sqrt(1.25)
    up = estimate_normals(pts, k=8, viewpoint=[0.0, 0.0, 1.0])
    down = estimate_normals(pts, k=8, viewpoint=[0.0, 0.0, -1.0])
    np.testing.assert_allclose(up, np.tile(truth, (len(pts), 1)), atol=1e-9)
    np.testing.assert_allclose(down, -up, atol=1e-12)


def test_orient_toward_flips_only_backward_normals():
    pts = np.zeros((2, 3))
    nrm = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]])
    np.testing.assert_array_equal(orient_toward(nrm, pts, [0, 0, 2.0]), [[0, 0, 1.0], [0, 0, 1.0]])


@pytest.mark.parametrize("kwargs,match", [
    (dict(points=np.zeros((10, 2))), "points"),
    (dict(points=np.full((10, 3), np.nan)), "points"),
    (dict(points=np.zeros((2, 3))), "points"),
    (dict(points=np.zeros((10, 3)), k=2), "k"),
    (dict(points=np.zeros((10, 3)), viewpoint=[0.0, 1.0]), "viewpoint"),
])
def test_estimate_normals_rejects_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        estimate_normals(**kwargs)


def test_curvature_axes_rejects_bad_input():
    pts = np.random.default_rng(0).normal(size=(20, 3))
    nrm = np.tile([0.0, 0.0, 1.0], (20, 1))
    with pytest.raises(ValueError, match="unit"):
        curvature_axes(pts, 2 * nrm)
    with pytest.raises(ValueError, match="radius"):
        curvature_axes(pts, nrm, radius=0.0)
    with pytest.raises(ValueError, match="query"):
        curvature_axes(pts, nrm, query=np.array([25]))
    with pytest.raises(ValueError, match="normals"):
        curvature_axes(pts, nrm[:5])
