"""A mug upright onto the table, or into a box (Gualtieri 2021, Sec. 5.3.4 / Fig. 5.15b; Sec. 4.2.4 and Table 4.2).

A scene holds 1-3 novel mugs (procedural, train or test split) that start
lying on their side or upside down (``start`` "lying", "upside down" or
"mixed", half each), so that no mug starts in its goal. Two goals:

* ``box=False`` (Sec. 5.3.4): every mug upright on the table -- its axis within
  20 deg of vertical (Sec. 4.2.1) and its bottom within :data:`BOTTOM_TOL` = 2 cm
  of the table top. Every place is a goal attempt.
* ``box=True`` (the multi-step mug scenario of Sec. 4.2.4 and Table 4.2's
  regrasp column): every mug upright inside an open box whose walls
  (:data:`BOX_WALL_HEIGHT`) keep a side grasp from putting a mug in; a place
  outside the box is a temporary place (successful when the mug comes to
  rest on the table, fn. 5 of Ch. 4), ``t_max`` = 10 as there.

Rewards: +1 for each mug that ends in its goal, 0 otherwise (grasps earn
nothing). The box is a heavy open container made of five slabs.
"""
from __future__ import annotations

import numpy as np
import trimesh

from pptutor.checks import boolean, integer, one_of, positive_float
from pptutor.geometry.transforms import rotation_about_x, rotation_about_z, translation
from pptutor.objects.categories import NovelObject, make_object
from pptutor.tasks.base import MAX_TILT_DEG, object_seed, resting_pose, sample_spots, SceneObject, TabletopTask

BOTTOM_TOL = 0.02                     # m: the mug's bottom within this of the surface it stands on
BOX_INNER, BOX_WALL_HEIGHT, BOX_WALL = 0.20, 0.09, 0.01   # m
BOX_XY = (0.05, 0.25)                 # m: where the box stands (left of the work area, in reach)


def open_box(inner: float = BOX_INNER, height: float = BOX_WALL_HEIGHT, wall: float = BOX_WALL) -> NovelObject:
    """An open square box (floor and four walls, non-overlapping slabs), its floor centred on the origin."""
    inner, height, wall = positive_float("inner", inner), positive_float("height", height), positive_float("wall", wall)
    out = inner + 2 * wall
    slabs = [((out, out, wall), (0.0, 0.0, wall / 2)),
             ((out, wall, height), (0.0, (inner + wall) / 2, wall + height / 2)),
             ((out, wall, height), (0.0, -(inner + wall) / 2, wall + height / 2)),
             ((wall, inner, height), ((inner + wall) / 2, 0.0, wall + height / 2)),
             ((wall, inner, height), (-(inner + wall) / 2, 0.0, wall + height / 2))]
    parts = [trimesh.creation.box(extents=e, transform=trimesh.transformations.translation_matrix(c))
             for e, c in slabs]
    return NovelObject("box", 0, trimesh.util.concatenate(parts), parts, 4000.0,
                       {"inner": inner, "height": height, "wall": wall, "floor": wall})



def _aimed_box_target(task: TabletopTask, body: int, T_obj: np.ndarray) -> int | None:
    """Where a release of ``body`` at pose ``T_obj`` aims: the table for a task without a box (``task.box``
    false); else the box (``task.targets[0]``) when the centre of mass is over it, walls included, else None."""
    if not task.box:
        return task.world.table_id
    com = T_obj[:3, :3] @ task.by_body[body].obj.center_of_mass + T_obj[:3, 3]
    box = task.targets[0]
    rel = com[:2] - task.world.object_pose(box)[:2, 3]
    return box if np.all(np.abs(rel) <= BOX_INNER / 2 + BOX_WALL) else None

class MugUpright(TabletopTask):
    """Mugs upright on the table, or into a box (see the module docstring)."""

    name = "MugUpright"
    categories = ("mug", "box")
    target_capacity = None
    grasp_reward = 0.0

    def __init__(self, mugs: int = 1, start: str = "mixed", box: bool = False, **kwargs) -> None:
        self.n_mugs = integer("mugs", mugs, 1, 3)
        self.start = one_of("start", start, ("lying", "upside down", "mixed"))
        self.box = boolean("box", box)
        self.default_t_max = (10 if self.box else 2) * self.n_mugs
        super().__init__(**kwargs)

    def layout(self, seed: int) -> tuple[list[SceneObject], int]:
        """The box (if any) first, then the mugs at separated spots, each lying or upside down."""
        rng = np.random.default_rng([int(seed), 534])
        spots = sample_spots(rng, [0.16] * self.n_mugs, angle=(-0.8, 0.2) if self.box else (-0.8, 0.8))
        objects = []
        if self.box:
            objects.append(SceneObject("box_0", "target", open_box(), translation([*BOX_XY, 0.0])))
        for k in range(self.n_mugs):
            mug = make_object("mug", object_seed(self.split, seed, k, self.n_mugs))
            lying = {"lying": True, "upside down": False, "mixed": bool(rng.random() < 0.5)}[self.start]
            tilt = rotation_about_x(np.pi / 2) if lying else rotation_about_x(np.pi)
            R = rotation_about_z(float(rng.uniform(-np.pi, np.pi))) @ tilt
            objects.append(SceneObject(f"mug_{k}", "mover", mug, resting_pose(mug, spots[k], R)))
        return objects, int(rng.integers(2 ** 31))

    def reset(self, seed: int) -> None:
        super().reset(seed)
        if not self.box:
            self.targets = [self.world.table_id]   # the table itself is the goal

    def goal_reached(self) -> bool:
        """Every mug in its goal."""
        return len(self.placed) >= len(self.movers)

    def _aimed_target(self, body: int, T_obj: np.ndarray) -> int | None:
        return _aimed_box_target(self, body, T_obj)

    def on_target(self, body: int, target: int, T: np.ndarray) -> tuple[bool, dict]:
        """Upright within 20 deg with the bottom on the table (or on the box floor, inside its walls)."""
        tilt = self.upright(body, T)
        if target == self.world.table_id:
            floor, inside = 0.0, True
        else:
            T_box = self.world.object_pose(target)
            floor = T_box[2, 3] + BOX_WALL
            com = T[:3, :3] @ self.by_body[body].obj.center_of_mass + T[:3, 3]
            inside = bool(np.all(np.abs(com[:2] - T_box[:2, 3]) <= BOX_INNER / 2))
        bottom = self.z_range(body, T)[0]
        ok = tilt <= MAX_TILT_DEG and inside and abs(bottom - floor) <= BOTTOM_TOL
        return bool(ok), {"bottom_above_floor": float(bottom - floor)}
