"""Chapter 06's hand-built pipeline as an agent: observation in, move-effect action out (Sec. 2.2, 4.3, 6.2).

:class:`ScriptedPipeline` runs the stages of :mod:`pptutor.agents.pipeline`
on what a task environment observes -- the registered cloud and its
ground-truth segments (:mod:`pptutor.perception`) -- and answers with the
move-effect action of Def. 2.1:

* hand empty: pick the first object of the recipe's "mover" category that is
  not yet in its goal, fit its shape primitive, rank grasp candidates, keep
  the first with a complete plan in its own model of the scene (every other
  object an obstacle box), remember that plan's place poses, and **close**
  at its grasp;
* holding: **open** at the next remembered place pose.

When there is nothing to do it returns the action that moves nothing (open
with an empty hand, close while holding). Which categories move where is
the recipe of each task (:data:`RECIPES`) and the primitive fitted to each category
(:data:`PRIMITIVE`): the agent is hand-built, not learned.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pptutor.agents.primitive_grasps import (antipodal_filter, box_grasps, geometric_grasps, place_poses,
                                             rank_bottle_grasps, task_filter)
from pptutor.agents._args import observation as check_observation
from pptutor.checks import accepts, as_rng, check_fields, finite_float, one_of, sequence
from pptutor.envs.tabletop import move_effect_action
from pptutor.geometry.pointcloud import estimate_normals
from pptutor.geometry.transforms import rotation_about_x, translation
from pptutor.perception.primitives import estimate_bottle, estimate_box, estimate_coaster
from pptutor.perception.segmentation import Segment, segments_from_observation
from pptutor.perception.sensing import cloud_from_observation
from pptutor.planning.arm_planner import PlanningWorld
from pptutor.planning.pick_place import plan_pick_and_place
from pptutor.sim.tabletop import TABLE_HALF_EXTENTS
from pptutor.tasks.base import TabletopTask

#: a pose of the grasp centre above the table, for actions that move nothing
IDLE_POSE = translation([0.0, 0.0, 0.3]) @ rotation_about_x(np.pi)
MAX_CANDIDATES = 40


@accepts("clearance 0 sets the base exactly at the goal point", clearance="zero")
@dataclass(frozen=True)
class Recipe:
    """What the pipeline moves where: objects of the ``movers`` categories onto one of the ``target``
    category (for "box": into the box, or upright on the table when there is none); grasps
    ``min_grasp_height`` m up or more; places ``clearance`` m above the goal."""

    movers: tuple[str, ...]
    target: str
    min_grasp_height: float = 0.0
    clearance: float = 0.008

    def __post_init__(self) -> None:
        check_fields(self)
        for i, c in enumerate(sequence("movers", self.movers, 1)):
            one_of(f"movers[{i}]", c, tuple(PRIMITIVE))
        one_of("target", self.target, TARGETS)
        finite_float("min_grasp_height", self.min_grasp_height, 0.0, 1.0)
        finite_float("clearance", self.clearance, 0.0, 0.5)


#: the shape primitive fitted to each category
PRIMITIVE = {"bottle": "cylinder", "peg": "cylinder", "mug": "cylinder", "block": "box", "distractor": "box"}

#: target categories a recipe may place onto (or into)
TARGETS = ("coaster", "disk", "box", "block")

RECIPES = {
    "BottlesOnCoasters": Recipe(("bottle",), "coaster", min_grasp_height=0.04),
    "UprightPegsOnDisks": Recipe(("peg",), "disk"),
    "MugUpright": Recipe(("mug",), "box", clearance=0.015),
    "BlockOnBlock": Recipe(("block",), "block", clearance=0.01),
    "CanonicalPlacement": Recipe(("bottle", "block"), "coaster", clearance=0.01),
    "BinPacking": Recipe(("bottle", "block"), "box", clearance=0.02),
    "DescriptorPickPlace": Recipe(("bottle", "mug"), "box", clearance=0.015),
}


class ScriptedPipeline:
    """The chapter-06 pipeline acting on ``task``'s environment observations (see the module docstring)."""

    def __init__(self, task: TabletopTask, seed=0, grasp_source: str = "geometric") -> None:
        if not isinstance(task, TabletopTask):
            raise TypeError(f"task must be a TabletopTask, got {type(task).__name__}")
        if task.name not in RECIPES:
            raise ValueError(f"no recipe for task {task.name!r}; known: {sorted(RECIPES)}")
        self.task, self.recipe, self._seed = task, RECIPES[task.name], seed
        self.grasp_source = one_of("grasp_source", grasp_source, ("geometric",))
        self.reset()

    def reset(self) -> None:
        """Forget the last episode's plan; restart the planner's random numbers."""
        self.rng = as_rng("seed", self._seed)
        self.places: list[np.ndarray] = []
        self.last_failure: str | None = None

    # -- the protocol -----------------------------------------------------------------------------
    def act(self, observation: dict) -> dict:
        holding = check_observation(observation)
        if holding:
            if self.places:
                return move_effect_action(self.places.pop(0), close=False)
            return move_effect_action(IDLE_POSE, close=True)      # holding, nowhere to go: no-op
        cloud = cloud_from_observation(observation)
        segments = [s for s in segments_from_observation(cloud, observation, self.task.categories) if len(s) >= 10]
        plan = self.plan(segments)
        if plan is None:
            return move_effect_action(IDLE_POSE, close=False)     # empty hand, nothing to do: no-op
        self.places = plan[1]
        return move_effect_action(plan[0], close=True)

    # -- the stages on segments -------------------------------------------------------------------
    def _fit(self, seg: Segment):
        return estimate_box(seg.points) if PRIMITIVE[seg.category] == "box" else estimate_bottle(seg.points)

    def _in_goal(self, est, targets) -> bool:
        """Whether a fitted mover already stands in a target's footprint (upright for cylinders)."""
        if not getattr(est, "upright", True):
            return False
        return any(np.linalg.norm(est.pose[:2, 3] - t[0][:2]) <= t[1] for t in targets)

    def _targets(self, segments: list[Segment], exclude: int | None = None) -> list[tuple[np.ndarray, float, int]]:
        """(goal point (3,), footprint radius, object id) of every target segment."""
        out = []
        for s in segments:
            if s.category != self.recipe.target or s.object_id == exclude:
                continue
            if self.recipe.target in ("coaster", "disk"):
                c = estimate_coaster(s.points)
                out.append((c.centre, c.radius, s.object_id))
            elif self.recipe.target == "box":
                lo, hi = s.points[:, :2].min(axis=0), s.points[:, :2].max(axis=0)
                mid, half = 0.5 * (lo + hi), 0.5 * float(np.min(hi - lo))
                inner = s.points[np.all(np.abs(s.points[:, :2] - mid) <= 0.6 * half, axis=1)]
                floor = float(inner[:, 2].min()) if len(inner) else 0.0   # lowest surface seen inside the walls
                out.append((np.array([mid[0], mid[1], floor]), 0.6 * half, s.object_id))
            else:
                b = estimate_box(s.points)
                out.append((b.top, 0.5 * float(min(b.extents[:2])), s.object_id))
        return out

    def _grasps(self, est, seg: Segment) -> np.ndarray:
        if PRIMITIVE[seg.category] == "box":
            return box_grasps(est)          # antipodal by construction; a partial view rarely shows both faces
        normals = estimate_normals(seg.points, k=15, viewpoint=seg.viewpoints)
        cands = geometric_grasps(est, min_height=self.recipe.min_grasp_height)
        if len(cands):
            cands = cands[task_filter(cands, est, min_height=self.recipe.min_grasp_height)
                          & antipodal_filter(cands, seg.points, normals)]
        if len(cands):
            cands = cands[rank_bottle_grasps(cands, est, self.task.robot_base[:2, 3])]
        return cands[:MAX_CANDIDATES]

    def _goal(self, seg: Segment, est, segments: list[Segment], movers: list[Segment]):
        """(goal point (3,), target id) for mover ``seg`` fitted as ``est``; None if it is in its goal
        already or no free target is left."""
        targets = self._targets(segments, exclude=seg.object_id)
        if self.recipe.target == "box" and not targets:        # no box in the scene: the table is the goal
            if getattr(est, "upright", True):
                return None
            return np.array([*est.pose[:2, 3], 0.0]), -1
        if self._in_goal(est, targets):
            return None
        free = [t for t in targets
                if not any(len(m) >= 30 and self._in_goal(self._fit(m), [t])
                           for m in movers if m is not seg and m.object_id != t[2])]
        return (free[0][0], free[0][2]) if free else None

    def plan(self, segments: list[Segment]) -> tuple[np.ndarray, list[np.ndarray]] | None:
        """(grasp TCP pose, place TCP poses) for the first mover with a complete plan, or None."""
        segments = sequence("segments", segments, of=Segment)
        movers = [s for s in segments if s.category in self.recipe.movers and len(s) >= 30]
        for seg in movers:
            est = self._fit(seg)
            goal = self._goal(seg, est, segments, movers)
            if goal is None:
                continue
            cands = self._grasps(est, seg)
            if len(cands) == 0:
                self.last_failure = "no grasp candidates"
                continue
            pw = self._planning_world(segments, seg, goal[1])
            try:
                obstacle = self._add_primitive(pw, est)
                plan = plan_pick_and_place(
                    pw, cands, lambda T: place_poses(T, est.pose, goal[0], clearance=self.recipe.clearance),
                    obstacle, est.pose, self.rng)
            finally:
                pw.close()
            self.last_failure = plan.failure
            if plan.ok:
                others = [P for P in place_poses(plan.grasp.tcp, est.pose, goal[0], clearance=self.recipe.clearance)
                          if not np.allclose(P, plan.place.tcp)]
                return plan.grasp.tcp, [plan.place.tcp] + others[:2]
        return None

    def _planning_world(self, segments: list[Segment], mover: Segment, target_id: int) -> PlanningWorld:
        """The table, the target (a disk's cylinder, a block's box up to its top face; a container is
        left out) and one box per other object from its points down to the table, 5 mm wider."""
        pw = PlanningWorld(self.task.robot_base, TABLE_HALF_EXTENTS)
        for s in segments:
            if s.object_id == mover.object_id or (s.object_id == target_id and self.recipe.target == "box"):
                continue
            if s.object_id == target_id and self.recipe.target in ("coaster", "disk"):
                c = estimate_coaster(s.points)
                pw.add_cylinder(c.radius + 0.005, c.centre[2], translation([c.centre[0], c.centre[1], 0.0]))
                continue
            lo, hi = s.points.min(axis=0), s.points.max(axis=0)
            lo[2] = 0.0
            pad = np.array([0.005, 0.005, 0.0])
            pw.add_box(np.maximum((hi - lo) / 2 + pad, 1e-3), translation((hi + lo) / 2))
        return pw

    def _add_primitive(self, pw: PlanningWorld, est) -> int:
        if not hasattr(est, "max_radius"):     # a box
            return pw.add_box(np.maximum(est.extents / 2 + 0.003, 1e-3), est.pose, on_base=True)
        return pw.add_cylinder(est.max_radius + 0.003, est.length, est.pose)
