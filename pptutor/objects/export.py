"""Export generated objects to pybullet: URDF + OBJ files in a cache outside the repo.

Files live in ``$PPTUTOR_CACHE`` (default ``~/.cache/pptutor``) under
``objects/<category>/<seed>-<content key>/``: ``visual.obj`` (the
watertight mesh), ``collision_<k>.obj`` (one per convex part) and
``model.urdf``. The content key hashes everything written, so a changed
generator writes a new folder instead of reusing stale files. Writes go to a temporary folder that is renamed into
place, so parallel processes never see half-written files.

The URDF gives one link with mass, centre of mass and inertia from the mesh
(:class:`~pptutor.objects.categories.NovelObject`) and one ``<collision>``
element per convex part, which pybullet joins into a compound shape. Each
part is written shrunk by :data:`BULLET_MARGIN`, the padding Bullet adds
around convex meshes, so that contacts happen on the true surface. Blocks
and distractors collide as URDF ``<box>`` primitives instead (exact, and
box-on-box contacts settle without the jitter of mesh hulls). Load it
with :func:`pptutor.sim.tabletop.load_object`, which passes ``URDF_USE_INERTIA_FROM_FILE``
(otherwise pybullet replaces the inertia by a box estimate). This module
writes files only and does not import pybullet, which sits a layer above.
"""
from __future__ import annotations

import hashlib
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from pptutor.checks import instance
from pptutor.objects.categories import NovelObject
from pptutor.objects.profiles import shrink_convex

GENERATOR_VERSION = 4
BULLET_MARGIN = 0.001  # m, padding pybullet adds around convex URDF collision meshes
FRICTION = {"lateral": 0.8, "spinning": 0.001, "rolling": 0.003}

_COLORS = {"bottle": (0.20, 0.55, 0.85, 1.0), "mug": (0.90, 0.55, 0.20, 1.0),
           "block": (0.55, 0.75, 0.30, 1.0), "coaster": (0.60, 0.40, 0.25, 1.0),
           "distractor": (0.70, 0.70, 0.70, 1.0), "random_urdf": (0.75, 0.30, 0.60, 1.0)}


def cache_dir() -> Path:
    """Root of the object cache: ``$PPTUTOR_CACHE`` or ``~/.cache/pptutor``."""
    root = os.environ.get("PPTUTOR_CACHE")
    return Path(root).expanduser() if root else Path.home() / ".cache" / "pptutor"


def _obj(obj) -> NovelObject:
    return instance("obj", obj, NovelObject)


def content_key(obj: NovelObject) -> str:
    """Short hash of everything written for ``obj`` (meshes, URDF text, margin, version)."""
    obj = _obj(obj)
    h = hashlib.sha1(f"{GENERATOR_VERSION}|{BULLET_MARGIN}|".encode())
    h.update(urdf_text(obj).encode())
    for mesh in [obj.mesh, *obj.collision_parts]:
        h.update(np.ascontiguousarray(mesh.vertices, dtype=np.float64).tobytes())
        h.update(np.ascontiguousarray(mesh.faces, dtype=np.int64).tobytes())
    return h.hexdigest()[:12]


def object_dir(obj: NovelObject, root: Path | None = None) -> Path:
    """Folder holding the files of ``obj`` (may not exist yet): ``<seed>-<content_key>``."""
    obj = _obj(obj)
    root = cache_dir() if root is None else Path(instance("root", root, (str, Path), "folder path"))
    return root / "objects" / obj.category / f"{obj.seed:06d}-{content_key(obj)}"


def _f(x: float) -> str:
    return f"{float(x):.9g}"


def _is_box(obj: NovelObject) -> bool:
    return obj.category in ("block", "distractor")


def urdf_text(obj: NovelObject) -> str:
    """The URDF document of ``obj`` (mesh files referenced relative to the URDF)."""
    obj = _obj(obj)
    com, I = obj.center_of_mass, obj.inertia
    rgba = " ".join(_f(c) for c in _COLORS.get(obj.category, (0.8, 0.8, 0.8, 1.0)))
    if _is_box(obj):
        e = obj.params["extents"]
        coll = (f'    <collision>\n      <origin xyz="0 0 {_f(e[2] / 2)}" rpy="0 0 0"/>\n'
                f'      <geometry><box size="{_f(e[0])} {_f(e[1])} {_f(e[2])}"/></geometry>\n    </collision>')
    else:
        coll = "\n".join(
            f'    <collision>\n      <origin xyz="0 0 0" rpy="0 0 0"/>\n'
            f'      <geometry><mesh filename="collision_{k}.obj" scale="1 1 1"/></geometry>\n'
            f'    </collision>' for k in range(len(obj.collision_parts)))
    return f"""<?xml version="1.0"?>
<robot name="{obj.name}">
  <link name="{obj.name}">
    <contact>
      <lateral_friction value="{_f(FRICTION['lateral'])}"/>
      <spinning_friction value="{_f(FRICTION['spinning'])}"/>
      <rolling_friction value="{_f(FRICTION['rolling'])}"/>
    </contact>
    <inertial>
      <origin xyz="{_f(com[0])} {_f(com[1])} {_f(com[2])}" rpy="0 0 0"/>
      <mass value="{_f(obj.mass)}"/>
      <inertia ixx="{_f(I[0, 0])}" ixy="{_f(I[0, 1])}" ixz="{_f(I[0, 2])}" iyy="{_f(I[1, 1])}" iyz="{_f(I[1, 2])}" izz="{_f(I[2, 2])}"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="visual.obj" scale="1 1 1"/></geometry>
      <material name="{obj.category}"><color rgba="{rgba}"/></material>
    </visual>
{coll}
  </link>
</robot>
"""


def _write_obj(mesh, path: Path) -> None:
    v, f = np.asarray(mesh.vertices), np.asarray(mesh.faces)
    lines = [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in v]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in f]
    path.write_text("\n".join(lines) + "\n")


def export_urdf(obj: NovelObject, root: Path | None = None) -> Path:
    """Write (once) the URDF and OBJ files of ``obj`` to the cache; return the URDF path."""
    if not isinstance(obj, NovelObject):
        raise TypeError(f"obj must be a NovelObject, got {type(obj).__name__}")
    final = object_dir(obj, root)
    urdf = final / "model.urdf"
    if urdf.exists():
        return urdf
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{obj.seed:06d}-", dir=final.parent))
    try:
        _write_obj(obj.mesh, tmp / "visual.obj")
        for k, part in enumerate([] if _is_box(obj) else obj.collision_parts):
            _write_obj(shrink_convex(part, BULLET_MARGIN), tmp / f"collision_{k}.obj")
        (tmp / "model.urdf").write_text(urdf_text(obj))
        try:
            os.rename(tmp, final)
        except OSError:  # another process finished first; its files are identical
            if not urdf.exists():
                raise
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
    return urdf
