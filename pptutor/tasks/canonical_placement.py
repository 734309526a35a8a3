"""Canonical placement: put any one of five objects into its canonical pose (Gualtieri 2021, Sec. 6.4.1).

Five novel objects (blocks and bottles from :mod:`pptutor.objects`)
are dropped onto the table in random orientations and come to rest on a
face or a side. A flat goal pad (a wide coaster) lies elsewhere on the
table. The task is solved when one object stands on the pad in its
*canonical* pose: its model frame upright (the object's z axis within
:data:`~pptutor.tasks.base.MAX_TILT_DEG` = 20 deg of vertical), its origin
within :data:`GOAL_TOLERANCE` = 2 cm of the pad's centre and its base within
2 cm of the pad's top. A block lying on its side must therefore be turned
over, which may take a regrasp (Fig. 6.10 bottom). The arrangement planner
of this task is an oracle (:func:`pptutor.planning.arrangement.canonical_goals`),
so that regrasp planning is judged alone.

Layout: the objects on an arc in front of the arm (0.40-0.60 m from its
base, within +-0.6 rad), at least 14 cm apart; the pad at :data:`GOAL_XY`;
temporary places go to :data:`TEMPORARY_XY`, a free spot on the other side.
"""
from __future__ import annotations

import numpy as np

from pptutor.checks import integer
from pptutor.geometry.transforms import translation
from pptutor.objects.categories import NovelObject
from pptutor.objects import profiles
from pptutor.tasks.base import MAX_TILT_DEG, SceneObject, TabletopTask, random_movers, sample_spots

GOAL_XY = np.array([-0.20, 0.42])        #: centre of the goal pad (m)
TEMPORARY_XY = np.array([-0.20, -0.42])  #: where temporary places go (m)
GOAL_TOLERANCE = 0.02                     #: m, origin offset from the pad centre (and base height)
PAD_DIAMETER, PAD_HEIGHT = 0.12, 0.004    #: the goal pad (m)
#: mugs are left out: the 55 mm fingers cannot reach around a 6-8.5 cm cup without the palm
#: touching it, and its rim and handle are thinner than the narrowest grasp the planner takes
CATEGORIES = ("block", "bottle")


def goal_pad() -> NovelObject:
    """The flat goal marker: a 12 cm disc, 4 mm thick, that collides as its own convex hull."""
    prof = np.array([(0, 0), (PAD_DIAMETER / 2, 0), (PAD_DIAMETER / 2, PAD_HEIGHT), (0, PAD_HEIGHT)])
    mesh = profiles.revolve_profile(prof, sections=48)
    return NovelObject("coaster", 199_999, mesh, [mesh.convex_hull], 800.0,
                       {"diameter": PAD_DIAMETER, "height": PAD_HEIGHT})


class CanonicalPlacement(TabletopTask):
    """Any 1 of ``n_objects`` objects into its canonical pose on the goal pad (see the module docstring)."""

    name = "CanonicalPlacement"
    categories = ("block", "bottle", "mug", "coaster")
    default_t_max = 10

    def __init__(self, n_objects: int = 5, **kwargs) -> None:
        self.n_objects = integer("n_objects", n_objects, 1, 6)
        super().__init__(**kwargs)

    def layout(self, seed: int) -> tuple[list[SceneObject], int]:
        rng = np.random.default_rng([int(seed), 609])
        spots = sample_spots(rng, [0.14] * self.n_objects, radius=(0.40, 0.60), angle=(-0.6, 0.6))
        movers = random_movers(rng, self.split, seed, spots, CATEGORIES)
        noise_seed = int(rng.integers(2 ** 31))
        objects = [SceneObject("pad", "target", goal_pad(), translation([*GOAL_XY, 0.0]))]
        objects += movers
        return objects, noise_seed

    def goal_reached(self) -> bool:
        """One object in its canonical pose ends the episode."""
        return len(self.placed) >= 1

    def on_target(self, body: int, target: int, T: np.ndarray) -> tuple[bool, dict]:
        """Canonical pose on the pad: upright within 20 deg, origin within 2 cm of the centre and the top."""
        T_pad = self.world.object_pose(target)
        offset = float(np.linalg.norm(T[:2, 3] - T_pad[:2, 3]))
        height = float(T[2, 3] - (T_pad[2, 3] + PAD_HEIGHT))
        ok = self.upright(body, T) <= MAX_TILT_DEG and offset <= GOAL_TOLERANCE and abs(height) <= GOAL_TOLERANCE
        return bool(ok), {"centre_offset": offset, "bottom_above_top": height}
