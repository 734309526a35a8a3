"""Complete ("full-view") point clouds sampled from an object's mesh.

A depth camera sees only the side of an object facing it; ground-truth labels
(is a grasp antipodal? Gualtieri 2021, Sec. 4.1.2, 4.2.1) are computed on the
whole surface instead. :func:`full_view_cloud` samples points uniformly by
area over the watertight mesh and returns them with outward unit normals, in
the world frame of a given object pose.
"""
from __future__ import annotations

import numpy as np
import trimesh

from pptutor.checks import nonneg_int, positive_int
from pptutor.geometry.transforms import apply_pose, check_pose
from pptutor.objects.categories import NovelObject


#: most surface samples one call draws (10^7 points are 240 MB of coordinates)
MAX_POINTS = 10_000_000


def full_view_cloud(obj: NovelObject | trimesh.Trimesh, pose=None, n_points: int = 2000,
                    seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """(points (n, 3), outward unit normals (n, 3)) on the surface of ``obj`` at ``pose``.

    ``pose`` is the 4x4 object-to-world transform (identity by default);
    sampling is area-uniform and deterministic for ``seed``.
    """
    mesh = obj.mesh if isinstance(obj, NovelObject) else obj
    if not isinstance(mesh, trimesh.Trimesh):
        raise TypeError(f"obj must be a NovelObject or trimesh.Trimesh, got {type(obj).__name__}")
    n_points = positive_int("n_points", n_points, MAX_POINTS)
    seed = nonneg_int("seed", seed)
    T = np.eye(4) if pose is None else check_pose(pose, "pose")
    pts, faces = trimesh.sample.sample_surface(mesh, int(n_points), seed=int(seed))
    normals = np.asarray(mesh.face_normals[faces], dtype=float)
    return apply_pose(T, np.asarray(pts, dtype=float)), normals @ T[:3, :3].T
