"""Bottles onto coasters (Gualtieri 2021, Sec. 5.3.3 with fn. 7; Sec. 6.4.1; the one-bottle case of Table 4.2).

A scene holds 1-2 novel bottles (procedural, train or test split), 1-2
coasters and optionally distractor blocks with sides of 1-4 cm (Fig. 5.11),
all apart from each other and within the arm's reach. Bottles stand upright
or lie on their side; ``start="mixed"`` stands each one upright with
probability 1/3, as Sec. 5.3.3 did.

Goal test, after the gripper withdrew and the scene settled (fn. 7 and Sec. 4.2.1):

* upright: the bottle's axis within :data:`~pptutor.tasks.base.MAX_TILT_DEG` = 20 deg of vertical;
* centred: its centre of mass, seen from above, at least :data:`RIM_MARGIN` = 2 cm
  inside the rim of a coaster no other bottle occupies;
* on it: its bottom within :data:`BOTTOM_TOL` = 2 cm of the coaster's top.

Rewards (Sec. 5.3.3): +1 for grasping an unplaced bottle more than
:data:`MIN_GRASP_HEIGHT` = 4 cm from its bottom, -1 for grasping a placed
bottle, +1 for placing a bottle, 0 otherwise. ``t_max`` defaults to two
actions per bottle (4 for two bottles, as Table 5.5).
"""
from __future__ import annotations

import numpy as np

from pptutor.checks import integer, one_of
from pptutor.geometry.transforms import rotation_about_x, rotation_about_z, translation
from pptutor.objects.categories import make_object
from pptutor.tasks.base import MAX_TILT_DEG, SceneObject, TabletopTask, object_seed, resting_pose, sample_spots

RIM_MARGIN = 0.02        # m: COM at least this far inside the coaster rim (fn. 7)
BOTTOM_TOL = 0.02        # m: bottom within this height of the coaster top (fn. 7; Sec. 4.3 tightened 3 cm to 2 cm)
MIN_GRASP_HEIGHT = 0.04  # m above the bottom: lower grasps cannot place upright (Sec. 5.3.3)
SEPARATION = 0.20        # m between the centres of bottles and coasters
DISTRACTOR_SEPARATION = 0.10  # m between a distractor and anything else


class BottlesOnCoasters(TabletopTask):
    """Sec. 5.3.3's task: bottles upright onto free coasters (see the module docstring)."""

    name = "BottlesOnCoasters"
    categories = ("bottle", "coaster", "distractor")

    def __init__(self, bottles: int = 1, coasters: int = 1, start: str = "upright", distractors: int = 0,
                 **kwargs) -> None:
        self.n_bottles = integer("bottles", bottles, 1, 2)
        self.n_coasters = integer("coasters", coasters, 1, 2)
        self.n_distractors = integer("distractors", distractors, 0, 4)
        self.start = one_of("start", start, ("upright", "lying", "mixed"))
        self.default_t_max = 2 * self.n_bottles
        super().__init__(**kwargs)

    def layout(self, seed: int) -> tuple[list[SceneObject], int]:
        """Coasters first, then bottles, then distractors; positions, yaws and the noise seed from ``seed``.

        With one bottle, one coaster and no distractors the draws are those of
        the chapter-06 scenes: the same seed gives the same scene.
        """
        rng = np.random.default_rng([int(seed), 606])
        nb, nc, nd = self.n_bottles, self.n_coasters, self.n_distractors
        seps = [SEPARATION] * (nb + nc) + [DISTRACTOR_SEPARATION] * nd
        spots = sample_spots(rng, seps)       # bottles' spots first, then coasters', then distractors'
        yaws = [float(rng.uniform(-np.pi, np.pi)) for _ in range(nb)]
        noise_seed = int(rng.integers(2 ** 31))
        upright = {"upright": [True] * nb, "lying": [False] * nb,
                   "mixed": [bool(rng.random() < 1 / 3) for _ in range(nb)]}[self.start]
        objects = []
        for k in range(nc):
            obj = make_object("coaster", object_seed(self.split, seed, k, nc))
            objects.append(SceneObject(f"coaster_{k}", "target", obj, translation([*spots[nb + k], 0.0])))
        for k in range(nb):
            obj = make_object("bottle", object_seed(self.split, seed, k, nb))
            if upright[k]:
                pose = translation([*spots[k], 0.0]) @ rotation_about_z(yaws[k])
            else:
                pose = resting_pose(obj, spots[k], rotation_about_z(yaws[k]) @ rotation_about_x(np.pi / 2))
            objects.append(SceneObject(f"bottle_{k}", "mover", obj, pose))
        for k in range(nd):
            obj = make_object("distractor", object_seed(self.split, seed, k, nd))
            pose = translation([*spots[nb + nc + k], 0.0]) @ rotation_about_z(float(rng.uniform(-np.pi, np.pi)))
            objects.append(SceneObject(f"distractor_{k}", "distractor", obj, pose))
        return objects, noise_seed

    def grasp_allowed(self, body: int, T_grasp_in_obj: np.ndarray) -> bool:
        """Grasps at least 4 cm above the bottle's bottom (Sec. 5.3.3)."""
        return bool(T_grasp_in_obj[2, 3] >= MIN_GRASP_HEIGHT)

    def on_target(self, body: int, target: int, T: np.ndarray) -> tuple[bool, dict]:
        """fn. 7's place conditions for bottle ``body`` at pose ``T`` on coaster ``target``."""
        T_c = self.world.object_pose(target)
        coaster = self.by_body[target].obj
        com = T[:3, :3] @ self.by_body[body].obj.center_of_mass + T[:3, 3]
        offset = float(np.linalg.norm(com[:2] - T_c[:2, 3]))
        top = T_c[2, 3] + coaster.params["height"]
        ok = (self.upright(body, T) <= MAX_TILT_DEG and offset <= coaster.params["diameter"] / 2 - RIM_MARGIN
              and abs(T[2, 3] - top) <= BOTTOM_TOL)
        return bool(ok), {"centre_offset": offset, "bottom_above_top": float(T[2, 3] - top)}
