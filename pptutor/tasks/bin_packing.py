"""Bin packing: six objects into an open box, keeping the pile low (Gualtieri 2021, Sec. 6.4.1, Fig. 6.10 top).

Six novel objects (blocks and bottles from :mod:`pptutor.objects`; mugs are left out for the
reason given in :mod:`pptutor.tasks.canonical_placement`)
rest on the table in random orientations; an open box (:func:`open_box`,
inner floor :data:`INNER_SIZE`, walls :data:`WALL_HEIGHT` high) stands at
:data:`BOX_XY`. An object counts as placed when it came to rest with its
centre of mass over the box's inner floor (at least :data:`INSIDE_MARGIN`
inside the walls) and below :data:`MAX_PILE` above the floor; the task is
solved when all six are in. The packing height (the highest point of the
objects in the box above its floor) is what the arrangement planner keeps
low (:class:`~pptutor.planning.arrangement.HeightMapPacker`, the greedy
bottom-left-fill heuristic stated there). Temporary places go to
:data:`TEMPORARY_XY`.
"""
from __future__ import annotations

import numpy as np
import trimesh

from pptutor.checks import integer
from pptutor.geometry.transforms import invert_pose, translation
from pptutor.objects.categories import NovelObject
from pptutor.tasks.base import SceneObject, TabletopTask, random_movers, sample_spots

BOX_XY = np.array([-0.17, 0.42])          #: centre of the box (m)
TEMPORARY_XY = np.array([-0.20, -0.42])   #: where temporary places go (m)
INNER_SIZE = (0.22, 0.17)                 #: inner floor (x, y) of the box (m)
WALL_HEIGHT, WALL, FLOOR = 0.04, 0.01, 0.01   #: box dimensions (m)
INSIDE_MARGIN = 0.005                     #: COM this far inside the inner walls (m)
MAX_PILE = 0.25                           #: COM below this height above the floor (m)
CATEGORIES = ("block", "block", "bottle")


def open_box() -> NovelObject:
    """The bin: a floor slab and four walls (each its own convex collision part)."""
    ix, iy = INNER_SIZE
    ox, oy = ix + 2 * WALL, iy + 2 * WALL
    H = FLOOR + WALL_HEIGHT
    parts = [((ox, oy, FLOOR), (0, 0, FLOOR / 2)),
             ((WALL, oy, H), ((ix + WALL) / 2, 0, H / 2)), ((WALL, oy, H), (-(ix + WALL) / 2, 0, H / 2)),
             ((ix, WALL, H), (0, (iy + WALL) / 2, H / 2)), ((ix, WALL, H), (0, -(iy + WALL) / 2, H / 2))]
    boxes = [trimesh.creation.box(extents=e, transform=translation(c)) for e, c in parts]
    return NovelObject("bin", 0, trimesh.util.concatenate(boxes), boxes, 2000.0,
                       {"inner": list(INNER_SIZE), "wall_height": WALL_HEIGHT, "floor": FLOOR, "wall": WALL})


class BinPacking(TabletopTask):
    """``n_objects`` objects into the open box (see the module docstring)."""

    name = "BinPacking"
    categories = ("block", "bottle", "mug", "bin")
    temporary_xy = TEMPORARY_XY

    def __init__(self, n_objects: int = 6, **kwargs) -> None:
        self.n_objects = integer("n_objects", n_objects, 1, 7)
        self.default_t_max = 4 * self.n_objects
        super().__init__(**kwargs)

    def layout(self, seed: int) -> tuple[list[SceneObject], int]:
        rng = np.random.default_rng([int(seed), 610])
        spots = sample_spots(rng, [0.12] * self.n_objects, radius=(0.38, 0.62), angle=(-0.75, 0.4))
        movers = random_movers(rng, self.split, seed, spots, CATEGORIES)
        noise_seed = int(rng.integers(2 ** 31))
        objects = [SceneObject("box", "target", open_box(), translation([*BOX_XY, 0.0]))]
        objects += movers
        return objects, noise_seed

    def goal_reached(self) -> bool:
        """All movers in the box."""
        return len(self.placed) >= len(self.movers)

    def execute_place(self, motion):
        """As the base class, except that the box stays a free target however many objects it holds."""
        before = dict(self.placed)
        self.placed.clear()
        try:
            event = super().execute_place(motion)
        finally:
            self.placed = {**before, **self.placed}
        return event

    def box_floor_pose(self, box_pose: np.ndarray) -> np.ndarray:
        """Pose of the centre of the box's inner floor for the box at ``box_pose``."""
        return box_pose @ translation([0.0, 0.0, FLOOR])

    def box_inner_size(self) -> tuple[float, float]:
        return INNER_SIZE

    def inside(self, body: int, T: np.ndarray, box_pose: np.ndarray) -> tuple[bool, dict]:
        """Is ``body`` at pose ``T`` inside the box at ``box_pose``?"""
        com = T[:3, :3] @ self.by_body[body].obj.center_of_mass + T[:3, 3]
        local = invert_pose(self.box_floor_pose(box_pose)) @ np.append(com, 1.0)
        half = np.array(INNER_SIZE) / 2 - INSIDE_MARGIN
        ok = bool(np.all(np.abs(local[:2]) <= half) and -0.01 <= local[2] <= MAX_PILE)
        return ok, {"com_in_box": local[:3].tolist()}

    def on_target(self, body: int, target: int, T: np.ndarray) -> tuple[bool, dict]:
        return self.inside(body, T, self.world.object_pose(target))

    def packing_height(self) -> float:
        """Highest point (m above the inner floor) of the objects placed in the box."""
        box = self.targets[0]
        inv = invert_pose(self.box_floor_pose(self.world.object_pose(box)))
        top = 0.0
        for body in self.placed:
            T = inv @ self.world.object_pose(body)
            v = self.by_body[body].obj.mesh.vertices @ T[:3, :3].T + T[:3, 3]
            top = max(top, float(v[:, 2].max()))
        return top
