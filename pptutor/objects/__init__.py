"""pptutor.objects — procedural novel objects for pick-and-place (Gualtieri 2021, Sec. 4.2, 5.3.3, 6.4.2).

README
------
Every object is a pure function of ``(category, seed)``: a watertight
``trimesh`` mesh in an object frame whose base is centred on the origin
(z up, so the identity pose stands it upright on a table top at z = 0), a
list of convex collision parts, a density and the generating dimensions.
Seeds 0-99 999 are the ``"train"`` split, 100 000-199 999 the ``"test"`` split:
objects drawn from test seeds are novel to anything trained on train seeds.
pybullet's ``random_urdfs`` blobs are a further set of novel *categories*.

Public functions and classes
~~~~~~~~~~~~~~~~~~~~~~~~~~~~
``make_object(category, seed) -> NovelObject``
    category in ``CATEGORIES`` = bottle, mug, block, coaster, distractor.
``make_bottle / make_mug / make_block / make_coaster / make_distractor(seed)``
    the per-category generators (sizes in :mod:`pptutor.objects.categories`).
``make_objects(category, split, n, start=0)``, ``split_seeds(split, n, start=0)``
    objects / seeds of the train or test split.
``NovelObject``
    ``.mesh``, ``.collision_parts``, ``.mass`` (kg), ``.center_of_mass``,
    ``.inertia`` (about the COM, kg m^2), ``.extents`` (m), ``.params``,
    ``.name``, ``.split``.
``random_urdf_object(index)``, ``random_urdf_objects(indices)``
    pybullet_data blob ``index`` (0-999) as a NovelObject (split "novel").
``full_view_cloud(obj, pose=None, n_points=2000, seed=0) -> (points, normals)``
    area-uniform surface samples with outward normals, world frame.
``export_urdf(obj) -> Path``, ``cache_dir()``, ``object_dir(obj)``
    URDF + OBJ files in ``$PPTUTOR_CACHE`` or ``~/.cache/pptutor`` (outside
    the repo). Load into pybullet with :func:`pptutor.sim.tabletop.load_object`
    or :meth:`pptutor.sim.tabletop.Tabletop.add`.

Collision approximation: bottles are unions of 8 convex horizontal slabs; a
coaster (a flat cylinder, already convex) is its own hull; mugs are a floor cylinder,
12 wall sectors and 4 handle segments; boxes collide as URDF box primitives; blobs use their convex hull. See
:mod:`pptutor.objects.profiles`.
"""
from pptutor.objects.categories import (CATEGORIES, DENSITY, GRIPPER_OPENING, SPLITS, NovelObject,
                                        make_block, make_bottle, make_coaster, make_distractor,
                                        make_mug, make_object, make_objects, split_seeds)
from pptutor.objects.export import cache_dir, export_urdf, object_dir
from pptutor.objects.random_urdfs import random_urdf_object, random_urdf_objects
from pptutor.objects.sampling import full_view_cloud

__all__ = ["CATEGORIES", "DENSITY", "GRIPPER_OPENING", "SPLITS", "NovelObject", "make_block",
           "make_bottle", "make_coaster", "make_distractor", "make_mug", "make_object",
           "make_objects", "split_seeds", "cache_dir", "export_urdf", "object_dir",
           "random_urdf_object", "random_urdf_objects", "full_view_cloud"]
