"""Arm motions of one pick and one place, planned before the arm moves (Gualtieri 2021, Sec. 2.2, 4.3).

Static pick-and-place (Sec. 2.2) keeps the object rigidly in the hand from
close to open (Def. 2.2), so its pose while carried follows from the grasp
and every motion can be planned on a frozen model of the scene. A pick is
three joint paths and a place four:

* :class:`GraspMotion` -- ``to_pre`` (planned: start -> pre-grasp, the hand
  :data:`PRE_GRASP` m back along its approach), ``approach`` (straight in),
  ``lift`` (straight up by :data:`LIFT` m);
* :class:`PlaceMotion` -- ``transfer`` (planned with the object attached to
  the hand: lifted -> :data:`ABOVE_PLACE` m over the place pose), ``descend``
  (straight down), ``retreat`` (straight back along the approach after the
  release) and ``home`` (planned).

:func:`plan_pick_and_place` returns the first grasp candidate for which
both exist ("select the first reachable grasp", Sec. 4.3), as a
:class:`PickPlacePlan` whose ``failure`` names the reason when none does.
:func:`plan_grasp_motion` and :func:`plan_place_motion` plan one half each,
for a controller that receives one move-effect action at a time (Def. 2.1).
Poses given here are TCP (grasp centre) poses; the planning world works on tool0.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Iterable

import numpy as np

from pptutor.checks import (accepts, as_rng, check_fields, finite_array, function, instance, integer, positive_int,
                            sequence)
from pptutor.geometry.transforms import check_pose, check_poses, invert_pose, translation
from pptutor.planning.arm_planner import PlanningWorld
from pptutor.sim import ur5_kinematics as kin
from pptutor.sim.bullet import check_body
from pptutor.sim.ur5 import HOME_Q

PRE_GRASP = 0.08     # m back along the approach before grasping
LIFT = 0.12          # m straight up after grasping
ABOVE_PLACE = 0.06   # m above the place pose before descending
RETREAT = 0.08       # m back along the approach after releasing

#: failure causes a plan can report, in the order the planner meets them
PLAN_FAILURES = ("no grasp candidates", "no reachable grasp", "no reachable place", "no path")


def _check_motion(motion, paths: tuple[str, ...]) -> None:
    """``__post_init__`` of the motions: the TCP pose rigid, each path None or (k >= 1, 6) joint waypoints."""
    check_fields(motion, skip=("tcp", *paths))
    motion.tcp = check_pose(motion.tcp, "tcp")
    for name in paths:
        value = getattr(motion, name)
        if value is not None:
            setattr(motion, name, finite_array(name, value, (None, 6), min_rows=1))


@dataclass
class GraspMotion:
    """Joint paths (k, 6) of one grasp at TCP pose ``tcp``; ``failure`` is None when all exist."""

    tcp: np.ndarray
    to_pre: np.ndarray | None = None
    approach: np.ndarray | None = None
    lift: np.ndarray | None = None
    failure: str | None = None

    def __post_init__(self) -> None:
        _check_motion(self, ("to_pre", "approach", "lift"))


@dataclass
class PlaceMotion:
    """Joint paths (k, 6) of one place at TCP pose ``tcp``; ``failure`` is None when all exist."""

    tcp: np.ndarray
    transfer: np.ndarray | None = None
    descend: np.ndarray | None = None
    retreat: np.ndarray | None = None
    home: np.ndarray | None = None
    failure: str | None = None

    def __post_init__(self) -> None:
        _check_motion(self, ("transfer", "descend", "retreat", "home"))


@accepts("a position in the ranked list; no work grows with it", candidate_index="huge")
@dataclass
class PickPlacePlan:
    """A complete pick-and-place (``grasp`` and ``place`` motions), or the ``failure`` that stopped it.

    ``candidate_index`` is the position of the chosen grasp in the ranked list
    (-1 when none was chosen).
    """

    grasp: GraspMotion | None = None
    place: PlaceMotion | None = None
    candidate_index: int = -1
    failure: str | None = None

    def __post_init__(self) -> None:
        check_fields(self)
        integer("candidate_index", self.candidate_index, -1)

    @property
    def ok(self) -> bool:
        """True when every path exists."""
        return self.failure is None

    @property
    def grasp_tcp(self) -> np.ndarray | None:
        return None if self.grasp is None else self.grasp.tcp

    @property
    def place_tcp(self) -> np.ndarray | None:
        return None if self.place is None else self.place.tcp


def _grasp_endpoints(pw: PlanningWorld, T_grasp: np.ndarray, q_ref, ignore: list[int]):
    """(q at the grasp, straight path grasp -> pre-grasp, straight path grasp -> lifted) or None."""
    T_g = pw.robot.tool_from_tcp(T_grasp)
    q_g = pw.free_ik(T_g, q_ref, ignore=ignore)
    if q_g is None:
        return None
    back = pw.linear(q_g, translation(-PRE_GRASP * T_grasp[:3, 2]) @ T_g, ignore=ignore)
    if back is None or not pw.is_free(back[-1]):
        return None
    lift = pw.linear(q_g, translation([0, 0, LIFT]) @ T_g, ignore=ignore)
    if lift is None:
        return None
    return q_g, back, lift


def _place_endpoints(pw: PlanningWorld, T_place: np.ndarray, q_ref, held: tuple[int, np.ndarray],
                     T_obj_placed: np.ndarray):
    """(straight path place -> above, straight path place -> retreated) or None; moves the held obstacle."""
    T_p = pw.robot.tool_from_tcp(T_place)
    q_p = pw.free_ik(T_p, q_ref, attached=held)
    if q_p is None:
        return None
    down = pw.linear(q_p, translation([0, 0, ABOVE_PLACE]) @ T_p, attached=held)
    if down is None:
        return None
    pw.set_pose(held[0], T_obj_placed)
    retreat = pw.linear(q_p, translation(-RETREAT * T_place[:3, 2]) @ T_p, ignore=[held[0]])
    if retreat is None or not pw.is_free(retreat[-1]):
        return None
    return down, retreat


def _ignore(ignore) -> list[int]:
    return [integer(f"ignore[{i}]", b, 0) for i, b in enumerate(sequence("ignore", ignore))]


@accepts("no candidates is a plan that failed with 'no grasp candidates'", candidates="empty")
def plan_pick_and_place(pw: PlanningWorld, candidates, place_poses: Callable[[np.ndarray], Iterable[np.ndarray]],
                        obstacle: int, object_pose, rng: np.random.Generator, max_rrt: int = 6,
                        q_home=HOME_Q) -> PickPlacePlan:
    """The first of the ranked grasp ``candidates`` (M, 4, 4) with a complete collision-free plan.

    ``obstacle`` is the planning world's stand-in for the object, now at
    4x4 ``object_pose``; ``place_poses(T_grasp)`` lists the TCP poses that put
    the object into its goal when grasped at ``T_grasp``. The cheap checks
    (IK, straight motions) run first; at most ``max_rrt`` candidates reach the
    sampling-based stage. Returns a plan with ``failure`` set when none works.
    """
    pw = instance("pw", pw, PlanningWorld)
    candidates = check_poses(finite_array("candidates", candidates, (None, 4, 4)), "candidates")
    function("place_poses", place_poses)
    obstacle = check_body(pw.client, obstacle, "obstacle")
    as_rng("rng", rng)                   # checked only: each planning call seeds from an int itself
    max_rrt = positive_int("max_rrt", max_rrt)
    q_home = kin.check_q(q_home, "q_home")
    object_pose = check_pose(object_pose, "object_pose")
    robot = pw.robot
    if len(candidates) == 0:
        return PickPlacePlan(failure="no grasp candidates")
    cause = "no reachable grasp"
    rrt_tries = 0
    for k, T_grasp in enumerate(candidates):
        pw.set_pose(obstacle, object_pose)
        ends = _grasp_endpoints(pw, T_grasp, q_home, [obstacle])
        if ends is None:
            continue
        q_g, back, lift = ends
        held = (obstacle, invert_pose(robot.tool_from_tcp(T_grasp)) @ object_pose)
        cause = "no reachable place"
        for T_place in place_poses(T_grasp):
            T_placed = robot.tool_from_tcp(T_place) @ held[1]
            place_ends = _place_endpoints(pw, T_place, lift[-1], held, T_placed)
            if place_ends is None:
                continue
            down, retreat = place_ends
            if rrt_tries >= max_rrt:
                return PickPlacePlan(failure="no path")
            rrt_tries += 1
            cause = "no path"
            home = pw.plan(retreat[-1], q_home, rng)
            pw.set_pose(obstacle, object_pose)
            to_pre = pw.plan(q_home, back[-1], rng) if home is not None else None
            transfer = pw.plan(lift[-1], down[-1], rng, attached=held) if to_pre is not None else None
            if transfer is None:
                break  # try the next grasp
            return PickPlacePlan(GraspMotion(np.asarray(T_grasp, float), to_pre, back[::-1], lift),
                                 PlaceMotion(np.asarray(T_place, float), transfer, down[::-1], retreat, home),
                                 candidate_index=k)
    return PickPlacePlan(failure=cause)


def plan_grasp_motion(pw: PlanningWorld, T_grasp, q_start, rng: np.random.Generator,
                      ignore: Iterable[int] = ()) -> GraspMotion:
    """Paths that take the arm from ``q_start`` to a grasp at TCP pose ``T_grasp`` and lift.

    ``ignore`` lists obstacles the open hand may touch while it closes on
    them (the object it grasps); the pre-grasp pose must be free of all.
    """
    pw = instance("pw", pw, PlanningWorld)
    T_grasp = check_pose(T_grasp, "T_grasp")
    q_start = kin.check_q(q_start, "q_start")
    as_rng("rng", rng)                   # checked only: each planning call seeds from an int itself
    ends = _grasp_endpoints(pw, T_grasp, q_start, _ignore(ignore))
    if ends is None:
        return GraspMotion(T_grasp, failure="no reachable grasp")
    _, back, lift = ends
    to_pre = pw.plan(q_start, back[-1], rng)
    if to_pre is None:
        return GraspMotion(T_grasp, failure="no path")
    return GraspMotion(T_grasp, to_pre, back[::-1], lift)


def plan_place_motion(pw: PlanningWorld, T_place, q_start, held: tuple[int, np.ndarray],
                      rng: np.random.Generator, q_home=HOME_Q) -> PlaceMotion:
    """Paths that carry the held obstacle from ``q_start`` to a release at TCP pose ``T_place`` and home.

    ``held = (obstacle, T_tool_object)`` is the carried object's stand-in and
    its pose relative to tool0 (Def. 2.2: constant while held).
    """
    pw = instance("pw", pw, PlanningWorld)
    T_place = check_pose(T_place, "T_place")
    q_start = kin.check_q(q_start, "q_start")
    held = instance("held", held, tuple, "(obstacle, T_tool_object) pair")
    if len(held) != 2:
        raise ValueError(f"held must be a pair (obstacle, T_tool_object), got {len(held)} items")
    held = (check_body(pw.client, held[0], "held[0]"), check_pose(held[1], "held[1]"))
    as_rng("rng", rng)                   # checked only: each planning call seeds from an int itself
    q_home = kin.check_q(q_home, "q_home")
    T_placed = pw.robot.tool_from_tcp(T_place) @ held[1]
    ends = _place_endpoints(pw, T_place, q_start, held, T_placed)
    if ends is None:
        return PlaceMotion(T_place, failure="no reachable place")
    down, retreat = ends
    home = pw.plan(retreat[-1], q_home, rng)
    transfer = pw.plan(q_start, down[-1], rng, attached=held) if home is not None else None
    if transfer is None:
        return PlaceMotion(T_place, failure="no path")
    return PlaceMotion(T_place, transfer, down[::-1], retreat, home)
