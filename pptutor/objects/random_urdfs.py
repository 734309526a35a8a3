"""pybullet_data's ``random_urdfs`` blobs as a novel-category test set.

Sec. 6.4.2 of Gualtieri 2021 tests on a second object set (Test-2) whose
shapes come from categories the learner never trained on. pybullet ships
1000 random "blob" meshes (``random_urdfs/000`` ... ``999``); this module
turns blob ``index`` into a :class:`~pptutor.objects.categories.NovelObject`
of category ``"random_urdf"`` (split ``"novel"``), in the same object frame as
the procedural objects: the lowest point at z = 0 and the bounding box
centred on the z axis, shipped scale 0.015 (blobs about 3-12 cm across).

Collision approximation: the convex hull of the blob (what pybullet itself
does for a dynamic body loaded from the shipped URDF). Blobs are often quite
non-convex (the hull can hold several times the blob's volume), so physics
contacts are coarse for them; ground-truth grasp labels use the true mesh.
"""
from __future__ import annotations

from pathlib import Path

import pybullet_data  # pure Python (a data path); does not import pybullet
import trimesh

from pptutor.checks import integer, sequence

from pptutor.objects.categories import DENSITY, NovelObject

N_RANDOM_URDFS = 1000
RANDOM_URDF_SCALE = 0.015


def random_urdf_mesh_path(index: int) -> Path:
    """Path of the OBJ mesh of blob ``index`` (0-999) inside pybullet_data."""
    index = integer("index", index, 0, N_RANDOM_URDFS - 1)
    return Path(pybullet_data.getDataPath()) / "random_urdfs" / f"{index:03d}" / f"{index:03d}.obj"


def random_urdf_object(index: int) -> NovelObject:
    """Blob ``index`` as a NovelObject (mesh re-centred, convex-hull collision)."""
    mesh = trimesh.load(random_urdf_mesh_path(index), force="mesh", process=True)
    mesh.apply_scale(RANDOM_URDF_SCALE)
    lo, hi = mesh.bounds
    mesh.apply_translation([-(lo[0] + hi[0]) / 2, -(lo[1] + hi[1]) / 2, -lo[2]])
    if not mesh.is_volume:
        mesh.fix_normals()
    return NovelObject("random_urdf", int(index), mesh, [mesh.convex_hull], DENSITY["random_urdf"],
                       {"source": f"pybullet_data/random_urdfs/{index:03d}", "scale": RANDOM_URDF_SCALE})


def random_urdf_objects(indices) -> list[NovelObject]:
    """NovelObjects for each blob index in ``indices``."""
    return [random_urdf_object(integer(f"indices[{k}]", i, 0, N_RANDOM_URDFS - 1))
            for k, i in enumerate(sequence("indices", indices))]
