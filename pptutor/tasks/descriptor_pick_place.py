"""The scenarios of Ch. 4 as UR5 tasks under physics, for Table 4.2 (Gualtieri 2021, Sec. 4.2.1, 4.3).

:class:`DescriptorPickPlace` starts from exactly the layout the effect
simulator learns on (:func:`pptutor.tasks.descriptor_scenes.settled_layout`
for the same seed and split), with the UR5, its gripper and the two task
cameras of :class:`~pptutor.tasks.base.TabletopTask` around it:

* two-step scenarios: every object is a mover and the table is the goal;
  any place is a goal attempt, judged after the scene settled: the object's
  axis within 20 degrees of vertical and its bottom within
  :data:`~pptutor.envs.effect_simulator.MAX_GAP` of the table (2 cm with
  ``rule="tight"``, Sec. 4.3);
* multi-step mugs: the open box of :mod:`pptutor.tasks.mug_upright` stands at
  its place; a release over the box is the final placement (upright, bottom
  on its floor, inside the walls); a release anywhere else is a temporary
  place, successful when the mug stays on the table (fn. 5); ``t_max`` = 10.

One placed mover completes the task (in clutter: the object that was picked).
"""
from __future__ import annotations

import numpy as np

from pptutor.checks import one_of
from pptutor.geometry.transforms import translation
from pptutor.tasks.base import MAX_TILT_DEG, SceneObject, TabletopTask
from pptutor.tasks.descriptor_scenes import SCENARIOS, Scenario, scenario, settled_layout
from pptutor.tasks.mug_upright import BOX_INNER, BOX_WALL, BOX_XY, _aimed_box_target, open_box

__all__ = ["DescriptorPickPlace"]

_GAP = {"standard": 0.03, "tight": 0.02}


class DescriptorPickPlace(TabletopTask):
    """Scenario ``scenario`` of :data:`pptutor.tasks.descriptor_scenes.SCENARIOS` on the UR5 (see module docstring)."""

    name = "DescriptorPickPlace"
    categories = ("bottle", "mug", "box")
    max_objects = 8
    target_capacity = None
    grasp_reward = 0.0

    def __init__(self, scenario_name: str = "bottles-isolation", rule: str = "standard", **kwargs) -> None:
        self.spec = scenario(scenario_name) if isinstance(scenario_name, Scenario) else \
            SCENARIOS[one_of("scenario_name", scenario_name, tuple(SCENARIOS))]
        self.rule = one_of("rule", rule, tuple(_GAP))
        self.default_t_max = self.spec.t_max
        self.box = self.spec.goal == "box"
        super().__init__(**kwargs)

    def layout(self, seed: int) -> tuple[list[SceneObject], int]:
        """The effect simulator's settled layout for ``seed`` (plus the box for the multi-step goal)."""
        objects, poses = settled_layout(self.spec, seed, self.split)
        out = []
        if self.box:
            out.append(SceneObject("box_0", "target", open_box(), translation([*BOX_XY, 0.0])))
        for k, (o, T) in enumerate(zip(objects, poses)):
            out.append(SceneObject(f"{o.category}_{k}", "mover", o, T.copy()))
        return out, int(np.random.default_rng([int(seed), 407]).integers(2 ** 31))

    def reset(self, seed: int) -> None:
        super().reset(seed)
        if not self.box:
            self.targets = [self.world.table_id]      # the table itself is the goal

    def goal_reached(self) -> bool:
        """One object in its goal."""
        return len(self.placed) >= 1

    def floor(self, target: int) -> float:
        """Height (m) of the surface a goal place stands on: the table top or the box floor."""
        return 0.0 if target == self.world.table_id else float(self.world.object_pose(target)[2, 3] + BOX_WALL)

    def _aimed_target(self, body: int, T_obj: np.ndarray) -> int | None:
        return _aimed_box_target(self, body, T_obj)

    def on_target(self, body: int, target: int, T: np.ndarray) -> tuple[bool, dict]:
        """Upright within 20 deg, bottom within the rule's gap of the floor (inside the walls for the box)."""
        tilt = self.upright(body, T)
        inside = True
        if target != self.world.table_id:
            com = T[:3, :3] @ self.by_body[body].obj.center_of_mass + T[:3, 3]
            inside = bool(np.all(np.abs(com[:2] - self.world.object_pose(target)[:2, 3]) <= BOX_INNER / 2))
        bottom = self.z_range(body, T)[0] - self.floor(target)
        ok = tilt <= MAX_TILT_DEG and inside and -0.005 <= bottom <= _GAP[self.rule]
        return bool(ok), {"bottom_above_floor": float(bottom)}
