"""Checks for chapter 05 exercises: Trans and Crop (Alg B.1, B.2), the top height map of Proj
(Alg B.3, channel 1) and PCA surface normals on a synthetic cylinder (Sec. 4.1.1).

Expected answers come from the library (:mod:`pptutor.geometry.descriptors`,
:mod:`pptutor.geometry.pointcloud`) or from the analytic cylinder, computed
here in the grader's process on fresh random clouds. Clouds include points
exactly on the box faces and repeated points, where off-by-one bounds and
``>`` versus ``>=`` show. The hand-worked height maps also come back scaled by a power
of two (exact in floating point, same answer), so a looked-up answer fails; NaN fails.
"""
from __future__ import annotations

import numpy as np

from pptutor.geometry.descriptors import crop, project, transform
from pptutor.geometry.transforms import rotation_about_x, rotation_about_z, translation
from pptutor.grading.core import CheckFailed, Student, check
from pptutor.grading.core import numeric_result as _array

NOTEBOOK = "05_seeing_in_3d"

#: The library's own answers to these exercises; student code may not call them while graded.
REFERENCES = (
    "pptutor.geometry.descriptors:transform", "pptutor.geometry.transforms:apply_pose",
    "pptutor.geometry.descriptors:crop", "pptutor.geometry.descriptors:project",
    "pptutor.geometry.descriptors:_cell_winners", "pptutor.geometry.descriptors:pick_descriptor",
    "pptutor.geometry.descriptors:pick_descriptors", "pptutor.geometry.pointcloud:estimate_normals",
)


def _box_cloud(rng: np.random.Generator, n: int, size: np.ndarray, spill: float = 1.0) -> np.ndarray:
    """Points in (spill x) the box, with some exactly on faces and some repeated."""
    pts = (rng.random((n, 3)) - 0.5) * size * spill
    k = n // 8
    pts[:k] = np.round(pts[:k] / (0.5 * size)) * (0.5 * size)       # on faces, edges, corners
    pts[k:2 * k] = pts[:k]                                            # exact repeats
    return pts[rng.permutation(n)]


def _pose(rng: np.random.Generator) -> np.ndarray:
    return (translation(rng.uniform(-0.2, 0.2, 3)) @ rotation_about_z(rng.uniform(-np.pi, np.pi))
            @ rotation_about_x(rng.uniform(-np.pi, np.pi)))


# --------------------------------------------------------------------------- Exercise 1
@check(points=1, timeout=20)
def transform_random(student: Student, rng: np.random.Generator) -> None:
    """transform(T, points) maps each row p to R p + d."""
    for _ in range(5):
        T = _pose(rng)
        pts = rng.normal(scale=0.1, size=(int(rng.integers(1, 40)), 3))
        got = _array("transform", student.call("transform", T, pts), pts.shape)
        want = transform(T, pts)
        if not np.allclose(got, want, atol=1e-9):
            i = int(np.argmax(np.abs(got - want).max(axis=1)))
            raise CheckFailed(f"for T=\n{np.round(T, 3)}\nthe point {np.round(pts[i], 4)} should map to "
                              f"{np.round(want[i], 4)}, got {np.round(got[i], 4)}")


# --------------------------------------------------------------------------- Exercise 2
@check(points=2, timeout=30)
def crop_random(student: Student, rng: np.random.Generator) -> None:
    """crop(size, points) keeps exactly the points inside the box, faces included, in order."""
    for _ in range(6):
        size = rng.uniform(0.02, 0.2, 3)
        pts = _box_cloud(rng, int(rng.integers(10, 300)), size, spill=1.6)
        got = student.call("crop", size, pts)
        if not isinstance(got, (list, tuple)) or len(got) != 2:
            raise CheckFailed("crop must return a pair (kept points, their indices)")
        want_pts, want_idx = crop(size, pts)
        idx = _array("crop's indices", got[1]).ravel()
        if not np.all(np.isfinite(idx)):
            raise CheckFailed("crop's indices must be finite integers")
        idx = idx.astype(np.int64)
        if idx.tolist() != want_idx.tolist():
            missing = sorted(set(want_idx.tolist()) - set(idx.tolist()))
            extra = sorted(set(idx.tolist()) - set(want_idx.tolist()))
            what = (f"point {np.round(pts[missing[0]], 5)} lies inside (bounds are inclusive) but was dropped"
                    if missing else f"point {np.round(pts[extra[0]], 5)} lies outside but was kept"
                    if extra else "the indices are not in the cloud's order")
            raise CheckFailed(f"with size={np.round(size, 4)}: {what}")
        kept = _array("crop's points", got[0]).reshape(-1, 3)
        if not np.array_equal(kept, want_pts):
            raise CheckFailed("crop's kept points must be the rows points[indices], unchanged")


# --------------------------------------------------------------------------- Exercise 3
@check(points=1, timeout=20)
def height_map_hand_worked(student: Student, rng: np.random.Generator) -> None:
    """height_map on one point, and on two points that share a cell."""
    for k in (1.0, float(2.0 ** rng.choice([-3, -2, -1, 1, 2, 3]))):   # as worked by hand, then moved and scaled
        tag = "" if k == 1.0 else f" (everything scaled by {k:g})"
        d = [0.1 * k, 0.2 * k, 0.4 * k]
        # a point in cell [5, 15] of an (11, 21) image: (x + d1/2) 10 / d1 in [5, 6), (y + d2/2) 20 / d2 in [15, 16)
        if k == 1.0:
            x, y, z = 0.0, 0.05, -0.1
        else:
            x, y = (rng.uniform(0.1, 0.9) * 0.01) * k, (0.05 + rng.uniform(0.1, 0.9) * 0.01) * k
            z = float(rng.uniform(-0.19, 0.19)) * k
        v = 1 - (z + 0.5 * d[2]) / d[2]
        got = _array("height_map", student.call("height_map", d, [[x, y, z]], (11, 21)), (11, 21))
        if not np.isclose(got[5, 15], v) or np.count_nonzero(got) != 1:
            raise CheckFailed(f"a point at ({x:.5g}, {y:.5g}, {z:.5g}) in a box of size {np.round(d, 5).tolist()} with "
                              f"shape (11, 21) should give the single value {v:.4f} at [5, 15] "
                              f"(j = floor((x + d1/2)(nx - 1)/d1)), got nonzero cells {np.argwhere(got).tolist()}{tag}")
        got = _array("height_map", student.call("height_map", [k, k, k], [[0, 0, 0.2 * k], [0, 0, -0.3 * k]],
                                                (3, 3)), (3, 3))
        if not np.isclose(got[1, 1], 0.8):
            raise CheckFailed(f"of two points in one cell the one with lower z (nearer the viewer at z = -d3/2, so "
                              f"larger v) wins: expected 0.8 at [1, 1], got {got[1, 1]:.4f}{tag}")
        got = _array("height_map", student.call("height_map", [k, k, k], [[0.5 * k, 0.5 * k, 0.5 * k]], (4, 4)),
                     (4, 4))
        if not np.all(got == 0):
            raise CheckFailed(f"a point on the far face z = +d3/2 has v = 0 and must leave the image all zeros{tag}")


@check(points=2, timeout=30)
def height_map_random(student: Student, rng: np.random.Generator) -> None:
    """height_map equals channel 0 of the library's project on random clouds."""
    for _ in range(5):
        size = rng.uniform(0.02, 0.2, 3)
        shape = (int(rng.integers(2, 40)), int(rng.integers(2, 40)))
        pts = _box_cloud(rng, int(rng.integers(1, 400)), size)
        want = project(size, pts, np.zeros_like(pts), shape)[..., 0]
        got = _array("height_map", student.call("height_map", size, pts, shape), shape)
        if not np.allclose(got, want, atol=1e-12):
            j, k = np.argwhere(~np.isclose(got, want, atol=1e-12))[0]
            raise CheckFailed(f"size={np.round(size, 4)}, shape={shape}: cell [{j}, {k}] should be "
                              f"{want[j, k]:.6f}, got {got[j, k]:.6f} (compute j as (x + d1/2) * (nx - 1) / d1, "
                              "multiplying before dividing)")


# --------------------------------------------------------------------------- Exercise 4
def _cylinder(rng: np.random.Generator, n_side: int, radius: float):
    """The side of a cylinder facing +x, sampled on a jittered grid as a depth camera would."""
    theta, z = np.meshgrid(np.linspace(-0.45 * np.pi, 0.45 * np.pi, n_side), np.linspace(0.0, 0.12, n_side))
    theta = theta.ravel() + rng.uniform(-0.3, 0.3, theta.size) * 0.9 * np.pi / n_side
    z = z.ravel() + rng.uniform(-0.3, 0.3, z.size) * 0.12 / n_side
    normal = np.column_stack([np.cos(theta), np.sin(theta), np.zeros(theta.size)])
    pts = radius * normal + np.column_stack([np.zeros((theta.size, 2)), z])
    return pts + rng.normal(scale=5e-5, size=pts.shape), normal


@check(points=3, timeout=40)
def normals_on_cylinder(student: Student, rng: np.random.Generator) -> None:
    """estimate_normals gives unit normals within 5 degrees of the cylinder's, facing the camera."""
    for _ in range(2):
        radius = float(rng.uniform(0.02, 0.05))
        pts, truth = _cylinder(rng, int(rng.integers(45, 61)), radius)
        camera = np.array([0.6, float(rng.uniform(-0.1, 0.1)), 0.3])
        # the patch and its camera turned about z and moved to a random place, so no two clouds are alike
        yaw = float(rng.uniform(-np.pi, np.pi))
        R = rotation_about_z(yaw)[:3, :3]
        shift = rng.uniform(-0.3, 0.3, 3)
        pts, truth, camera = pts @ R.T + shift, truth @ R.T, R @ camera + shift
        got = _array("estimate_normals", student.call("estimate_normals", pts, 30, camera), pts.shape)
        norms = np.linalg.norm(got, axis=1)
        if not np.allclose(norms, 1.0, atol=1e-6):
            raise CheckFailed(f"normals must be unit vectors, got norms in [{norms.min():.3f}, {norms.max():.3f}]")
        if np.any(np.einsum("ij,ij->i", got, camera - pts) < 0):
            i = int(np.argmax(np.einsum("ij,ij->i", got, camera - pts) < 0))
            raise CheckFailed(f"the normal at {np.round(pts[i], 4)} points away from the camera at {camera.round(3)}")
        # judge points away from the patch's borders, where neighbourhoods are one-sided
        local = truth @ R                                  # normals in the patch's own frame
        height = (pts - shift) @ R[:, 2]
        inner = (height > 0.01) & (height < 0.11) & (np.abs(np.arctan2(local[:, 1], local[:, 0])) < 0.35 * np.pi)
        err = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", got, truth), -1, 1)))[inner]
        if not err.max() <= 5.0:
            raise CheckFailed(f"on a cylinder of radius {radius:.3f} m the worst normal is {err.max():.1f} deg "
                              "off the true one (allowed 5 deg); use the smallest-eigenvalue eigenvector")
