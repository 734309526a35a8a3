"""The modular regrasp system as an agent: perceive, arrange, plan a regrasp, act (Gualtieri 2021, Fig. 6.1).

:class:`RegraspAgent` follows the agent protocol (``reset()``, ``act(obs)``)
on the tabletop environments. When it holds no plan it

1. perceives the scene (default: :func:`~pptutor.tasks.known_shapes.known_shape_percept`,
   the true shapes; later in the course, segmentation and shape completion);
2. asks the task's arrangement planner for goals (:mod:`pptutor.planning.arrangement`);
3. runs the regrasp planner of Alg 6.1 over all objects with goals
   (:func:`~pptutor.planning.regrasp_planner.plan_scene`);
4. turns the plan into move-effect actions (Def. 2.1): for each step, close
   at the pick pose, then open at the place pose.

It then plays the actions one per ``act`` call. Under physics an object
never lands exactly where it was planned to, and it may shift a little in
the hand while the pads close (the dissertation's kinematic simulation had
neither error), so with ``relocate`` (default) the agent re-locates the
object before each action (an oracle of its true pose): a regrasp pose moves
with the object, and a place pose is chosen so that the *object* reaches its
planned pose given where it actually sits in the hand (but never lower than
the planned hand pose, so fingers do not meet the support); when the
controller finds no motion for that aimed release, the next ``act`` releases
at the planned hand pose instead. If the hand is empty when it should hold the object, or holds
it when it should not, the plan is dropped and the next ``act`` re-plans
(re-sense and re-plan, Sec. 6.2). With no plan it opens the empty hand (a
no-op). ``plans`` records every plan made in the episode.

The agent reads the task it acts on for the known-shape oracle only; the
actions it returns are plain move-effect actions.
"""
from __future__ import annotations

import numpy as np

from pptutor.agents._args import observation as check_observation
from pptutor.checks import boolean, function, instance, integer, positive_float, positive_int
from pptutor.envs.tabletop import move_effect_action
from pptutor.geometry.transforms import invert_pose
from pptutor.planning.arrangement import HeightMapPacker, bottle_goals, canonical_goals
from pptutor.planning.costs import RegraspCost
from pptutor.planning.regrasp_planner import PlannerSettings, RegraspPlan, Scene, plan_scene
from pptutor.tasks.base import TabletopTask
from pptutor.tasks.known_shapes import Percept, body_pose, known_shape_percept


def arrangement_goals(task, percept: Percept) -> list:
    """Goals for the task's arrangement planner (canonical oracle, bottles on coasters, bin packing)."""
    instance("task", task, TabletopTask)
    instance("percept", percept, Percept)
    name = task.name
    if name == "CanonicalPlacement":
        pad = percept.targets[0]
        top = pad["pose"][2, 3] + pad["params"]["height"]
        return canonical_goals(np.array(percept.mover_poses), pad["pose"][:2, 3], support_z=top)
    if name == "BottlesOnCoasters":
        tops = np.array([t["pose"][:3, 3] + [0.0, 0.0, t["params"]["height"]] for t in percept.targets if t["free"]])
        goals = []
        for i, obj in enumerate(percept.movers):
            goals += bottle_goals(obj, i, tops.reshape(-1, 3))
        return goals
    if name == "BinPacking":
        box = percept.targets[0]
        packer = HeightMapPacker(task.box_floor_pose(box["pose"]), task.box_inner_size())
        for pts, body in zip(percept.obstacles, percept.obstacle_bodies):
            if body in task.placed:
                packer.add_pile(pts)
        return packer.goals(percept.movers)
    raise ValueError(f"no arrangement planner for task {name!r}")


def free_spot(task, percept: Percept, clearance: float = 0.16) -> tuple[float, float]:
    """A spot for temporary places: the task's, or the first point of an arc in reach of the arm
    at least ``clearance`` m from every object."""
    instance("task", task, TabletopTask)
    instance("percept", percept, Percept)
    clearance = positive_float("clearance", clearance, 1.0)
    if hasattr(task, "temporary_xy"):
        return tuple(float(v) for v in task.temporary_xy)
    centres = [T[:2, 3] for T in percept.mover_poses] + [p.mean(axis=0)[:2] for p in percept.obstacles]
    base = task.robot_base[:2, 3]
    for r in (0.45, 0.55, 0.40):
        for ang in np.linspace(-1.1, 1.1, 23):
            xy = base + r * np.array([np.cos(ang), np.sin(ang)])
            if all(np.linalg.norm(xy - c) >= clearance for c in centres):
                return float(xy[0]), float(xy[1])
    return float(base[0] + 0.5), 0.0


class RegraspAgent:
    """Plans regrasps with ``cost`` and ``settings`` on ``task`` (the env's task); see the module docstring.

    ``processes`` planning workers (one object each); ``seed`` seeds the
    planner (episode k uses ``[seed, k, plan number]``).
    """

    def __init__(self, task, cost: RegraspCost, settings: PlannerSettings = PlannerSettings(),
                 processes: int = 1, seed: int = 0, n_points: int = 400, relocate: bool = True,
                 perceive=None) -> None:
        if not isinstance(cost, RegraspCost):
            raise TypeError(f"cost must be a RegraspCost, got {type(cost).__name__}")
        instance("task", task, TabletopTask)
        instance("settings", settings, PlannerSettings)
        if perceive is not None:
            function("perceive", perceive)
        self.task, self.cost, self.settings = task, cost, settings
        self.processes = positive_int("processes", processes, 64)
        self.seed = integer("seed", seed, 0)
        self.n_points = positive_int("n_points", n_points, 20_000)
        self.relocate = boolean("relocate", relocate)
        self.perceive = perceive if perceive is not None else (lambda t: known_shape_percept(t, self.n_points))
        self.episode = -1
        self.reset()

    def reset(self) -> None:
        """Forget the last episode's plans."""
        self.episode += 1
        self.plans: list[RegraspPlan] = []
        self.queue: list[tuple[np.ndarray, bool, int]] = []   # (TCP pose, close, step index)
        self.body: int | None = None
        self._expected: np.ndarray | None = None
        self._current: RegraspPlan | None = None
        self._fallback: np.ndarray | None = None       # the planned release, should the aimed one fail

    # -- planning -------------------------------------------------------------------------------
    def plan(self) -> RegraspPlan:
        """Perceive, arrange and plan now; queue the plan's actions (empty queue when none)."""
        task = self.task
        percept = self.perceive(task)
        goals = arrangement_goals(task, percept) if percept.movers else []
        settings = PlannerSettings(**{**self.settings.__dict__, "temporary_xy": free_spot(task, percept)})
        plan, _ = plan_scene(percept.movers, goals, self.cost, seed=self.seed * 100_003 + self.episode * 101
                             + len(self.plans), scene=Scene(task.robot_base, tuple(percept.obstacles)),
                             settings=settings, processes=self.processes)
        self.plans.append(plan)
        self.queue = []
        self._current = plan
        if plan.found:
            self.body = percept.mover_bodies[plan.object_index]
            self._start_pose = percept.mover_poses[plan.object_index]
            for k, (pick, place) in enumerate(zip(plan.pick_poses, plan.place_poses)):
                self.queue += [(pick, True, k), (place, False, k)]
        return plan

    # -- acting ---------------------------------------------------------------------------------
    def act(self, observation) -> dict:
        holding = check_observation(observation)
        if self._fallback is not None and holding:
            # the aimed release found no arm motion (the hand is still closed): release at the
            # planned hand pose instead, accepting the object's offset in the hand
            T, self._fallback = self._fallback, None
            return move_effect_action(T, False)
        self._fallback = None
        if self.queue:
            expects_holding = not self.queue[0][1]        # an open comes after a close
            if expects_holding != holding:
                self.queue = []                            # something went wrong: re-plan
        if not self.queue and not holding:
            self.plan()
        if not self.queue:   # no plan: open the hand where it is (a no-op when it is empty)
            return move_effect_action(self.task.robot.tcp_from_tool(self.task.robot.tool_pose()), close=False)
        T, close, k = self.queue.pop(0)
        plan = self._current
        if close and k > 0 and self.relocate and self._expected is not None:
            T = body_pose(self.task, self.body) @ invert_pose(self._expected) @ T
        if not close:
            at_pick = self._start_pose if k == 0 else plan.place_transforms[k - 1] @ self._start_pose
            release = T @ invert_pose(plan.pick_poses[k]) @ at_pick    # planned object pose at release
            self._expected = plan.place_transforms[k] @ self._start_pose  # where it should then rest
            if self.relocate:   # aim the object, not the hand: it may have shifted in the grasp
                robot = self.task.robot
                in_hand = invert_pose(robot.tcp_from_tool(robot.tool_pose())) @ body_pose(self.task, self.body)
                aimed = release @ invert_pose(in_hand)
                # never lower the hand below the planned release: an object that sagged in the
                # grasp then drops from a few mm higher instead of the fingers meeting the support
                aimed[2, 3] = max(aimed[2, 3], T[2, 3])
                self._fallback = T
                T = aimed
        return move_effect_action(T, close)
