"""Upright pegs onto disks under physics (Gualtieri 2021, Sec. 5.3.2 with fn. 5).

Pegs and disks are vertical cylinders with sizes drawn per episode, as in
Sec. 5.3.2: 2 pegs of height 3-10 cm and radius 1-2 cm, 2 disks of height
1-2 cm and radius 3-6 cm, their centres uniform in a square of +-18 cm
around :data:`WORKSPACE_CENTRE` and not touching each other. Pegs weigh what
light wood would (:data:`PEG_DENSITY`).

Goal test (fn. 5): the whole peg above a disk no other peg occupies (its
axis at most ``r_disk - r_peg`` from the disk's centre), its bottom at most
1 cm below or 2 cm above the disk's top, and the peg upright (within 20 deg;
Sec. 5.3.2's pegs are always vertical). Rewards (Sec. 5.3.2): +1 for
grasping an unplaced peg, -1 for grasping a placed one, +1 for a place, 0
otherwise; ``t_max`` = 4 for 2 pegs, so the best return is 4.

Sizes are not from :mod:`pptutor.objects` (which has no pegs): a cylinder
has no shape to generalise over, so there is no train/test split; the
``split`` argument is accepted and ignored.
"""
from __future__ import annotations

import numpy as np

from pptutor.checks import accepts, integer, positive_float
from pptutor.checks import seed as check_seed
from pptutor.geometry.transforms import translation
from pptutor.objects.categories import NovelObject
from pptutor.objects.profiles import revolve_profile
from pptutor.tasks.base import MAX_TILT_DEG, SceneObject, TabletopTask

PEG_HEIGHT, PEG_RADIUS = (0.03, 0.10), (0.01, 0.02)      # m (Sec. 5.3.2)
DISK_HEIGHT, DISK_RADIUS = (0.01, 0.02), (0.03, 0.06)    # m (Sec. 5.3.2)
HALF_WIDTH = 0.18                  # m: centres within +-18 cm of the workspace centre
WORKSPACE_CENTRE = (0.02, 0.0)     # m: 0.47 m in front of the arm's base
PEG_DENSITY, DISK_DENSITY = 600.0, 800.0   # kg/m^3
GAP = 0.02                         # m of free table between any two objects at the start
BELOW_TOL, ABOVE_TOL = 0.01, 0.02  # m: peg bottom relative to the disk top (fn. 5)


@accepts("category names any kind of object (pegs and disks here)", category="option")
def cylinder_object(category: str, seed: int, radius: float, height: float, density: float) -> NovelObject:
    """A solid vertical cylinder as a :class:`~pptutor.objects.categories.NovelObject` (its own convex hull)."""
    seed = check_seed("seed", seed)
    radius, height = positive_float("radius", radius), positive_float("height", height)
    density = positive_float("density", density)
    mesh = revolve_profile(np.array([(0.0, 0.0), (radius, 0.0), (radius, height), (0.0, height)]), sections=32)
    return NovelObject(category, int(seed), mesh, [mesh.convex_hull], float(density),
                       {"radius": float(radius), "height": float(height), "diameter": 2 * float(radius)})


class UprightPegsOnDisks(TabletopTask):
    """Sec. 5.3.2's domain with pybullet contact physics and the UR5 (see the module docstring)."""

    name = "UprightPegsOnDisks"
    categories = ("peg", "disk")

    def __init__(self, pegs: int = 2, disks: int = 2, **kwargs) -> None:
        self.n_pegs = integer("pegs", pegs, 1, 3)
        self.n_disks = integer("disks", disks, 1, 3)
        self.default_t_max = 2 * self.n_pegs
        super().__init__(**kwargs)

    def layout(self, seed: int) -> tuple[list[SceneObject], int]:
        """Disks first, then pegs, each placed where it keeps :data:`GAP` from all earlier ones."""
        rng = np.random.default_rng([int(seed), 532])
        dims = [("disk", k, rng.uniform(*DISK_RADIUS), rng.uniform(*DISK_HEIGHT)) for k in range(self.n_disks)]
        dims += [("peg", k, rng.uniform(*PEG_RADIUS), rng.uniform(*PEG_HEIGHT)) for k in range(self.n_pegs)]
        centre = np.asarray(WORKSPACE_CENTRE)
        placed: list[tuple[np.ndarray, float]] = []
        objects = []
        for cat, k, r, h in dims:
            xy = centre + rng.uniform(-HALF_WIDTH, HALF_WIDTH, 2)
            for _ in range(200):   # bounded rejection sampling
                if all(np.linalg.norm(xy - q) >= r + rq + GAP for q, rq in placed):
                    break
                xy = centre + rng.uniform(-HALF_WIDTH, HALF_WIDTH, 2)
            placed.append((xy, r))
            obj = cylinder_object(cat, 2 * int(seed) + k, r, h, PEG_DENSITY if cat == "peg" else DISK_DENSITY)
            objects.append(SceneObject(f"{cat}_{k}", "mover" if cat == "peg" else "target", obj,
                                       translation([xy[0], xy[1], 0.0])))
        return objects, int(rng.integers(2 ** 31))

    def on_target(self, body: int, target: int, T: np.ndarray) -> tuple[bool, dict]:
        """fn. 5's place conditions for peg ``body`` at pose ``T`` on disk ``target``."""
        peg, disk = self.by_body[body].obj.params, self.by_body[target].obj.params
        T_d = self.world.object_pose(target)
        offset = float(np.linalg.norm(T[:2, 3] - T_d[:2, 3]))
        above = float(T[2, 3] - (T_d[2, 3] + disk["height"]))
        ok = (self.upright(body, T) <= MAX_TILT_DEG and offset <= disk["radius"] - peg["radius"]
              and -BELOW_TOL <= above <= ABOVE_TOL)
        return bool(ok), {"centre_offset": offset, "bottom_above_top": above}
