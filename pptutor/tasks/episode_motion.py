"""Planning and executing the arm motions of one pick-and-place (Gualtieri 2021, Sec. 2.2, 4.3).

:func:`plan_pick_and_place` turns ranked grasp candidates into one complete,
checked plan before the arm moves. This leans on static pick-and-place
(Sec. 2.2): the grasp is rigid (Def. 2.2), so the bottle's pose in the hand is
known from the plan, and the scene changes only where the robot acts. The plan has
seven joint paths: home -> pre-grasp (planned), pre-grasp -> grasp (straight
approach), grasp -> lifted (straight up), lifted -> above the coaster
(planned, with the bottle attached to the hand), -> place (straight down),
-> retreat (straight back along the approach), -> home (planned). The first
candidate for which every piece exists is used ("select the first reachable
grasp", Sec. 4.3).

:class:`Executor` plays a plan in the physics world: each path is
time-scaled (:func:`pptutor.planning.motion.time_parametrize`) and tracked
with position control; the gripper closes with a force limit and the bottle
is held by friction alone. Grasp and transfer are checked by contacts.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pptutor.geometry.transforms import invert_pose, translation
from pptutor.planning.arm_planner import PlanningWorld
from pptutor.planning.motion import time_parametrize
from pptutor.sim.camera import CameraIntrinsics, DepthCamera, render
from pptutor.sim.ur5 import HOME_Q
from pptutor.tasks import bottle_grasps as bg

PRE_GRASP = 0.08     # m back along the approach before grasping
LIFT = 0.12          # m straight up after grasping
ABOVE_PLACE = 0.06   # m above the place pose before descending
RETREAT = 0.08       # m back along the approach after releasing


@dataclass
class PickPlacePlan:
    """Joint paths (k, 6) of one pick-and-place, and the chosen grasp and place TCP poses."""

    to_pre: np.ndarray
    approach: np.ndarray
    lift: np.ndarray
    transfer: np.ndarray
    descend: np.ndarray
    retreat: np.ndarray
    home: np.ndarray
    grasp_tcp: np.ndarray
    place_tcp: np.ndarray
    candidate_index: int


def plan_pick_and_place(pw: PlanningWorld, candidates, est, coaster, bottle_obs: int, coaster_obs: int,
                        rng: np.random.Generator, max_rrt: int = 6) -> PickPlacePlan | str:
    """The first candidate grasp with a complete collision-free plan, or a failure cause (str).

    ``est`` is the :class:`~pptutor.tasks.bottle_estimates.BottleEstimate`,
    ``coaster`` the coaster estimate; ``bottle_obs``/``coaster_obs`` their
    primitives in ``pw``. At most ``max_rrt`` candidates reach the (costly)
    sampling-based stage.
    """
    robot = pw.robot
    cause = "no reachable grasp"
    rrt_tries = 0
    for k, T_grasp in enumerate(candidates):
        pw.set_pose(bottle_obs, est.pose)
        T_g = robot.tool_from_tcp(T_grasp)
        a = T_grasp[:3, 2]
        q_g = pw.free_ik(T_g, HOME_Q, ignore=[bottle_obs])
        if q_g is None:
            continue
        back = pw.linear(q_g, translation(-PRE_GRASP * a) @ T_g, ignore=[bottle_obs])
        if back is None or not pw.is_free(back[-1]):
            continue
        lift = pw.linear(q_g, translation([0, 0, LIFT]) @ T_g, ignore=[bottle_obs])
        if lift is None:
            continue
        held = (bottle_obs, invert_pose(T_g) @ est.pose)
        cause = "no reachable place"
        for T_place in bg.place_poses(T_grasp, est, coaster.centre):
            T_p = robot.tool_from_tcp(T_place)
            q_p = pw.free_ik(T_p, lift[-1], attached=held)
            if q_p is None:
                continue
            down = pw.linear(q_p, translation([0, 0, ABOVE_PLACE]) @ T_p, attached=held)
            if down is None:
                continue
            T_bottle_placed = T_p @ held[1]
            pw.set_pose(bottle_obs, T_bottle_placed)
            retreat = pw.linear(q_p, translation(-RETREAT * T_place[:3, 2]) @ T_p, ignore=[bottle_obs])
            if retreat is None or not pw.is_free(retreat[-1]):
                continue
            if rrt_tries >= max_rrt:
                return "no path"
            rrt_tries += 1
            cause = "no path"
            home = pw.plan(retreat[-1], HOME_Q, rng)
            pw.set_pose(bottle_obs, est.pose)
            to_pre = pw.plan(HOME_Q, back[-1], rng) if home is not None else None
            transfer = (pw.plan(lift[-1], down[-1], rng, attached=held)
                        if to_pre is not None else None)
            if transfer is None:
                break  # try the next grasp
            return PickPlacePlan(to_pre, back[::-1], lift, transfer, down[::-1], retreat, home,
                                 T_grasp, T_place, k)
    return cause


class Executor:
    """Plays paths on ``robot`` in the physics ``world``; counts steps; optionally records frames."""

    def __init__(self, world, robot, record: bool = False, result=None, every: int = 8) -> None:
        self.world, self.robot, self.record = world, robot, bool(record)
        self.result, self.every, self.steps = result, int(every), 0
        self.camera = DepthCamera.look_at((0.45, -0.62, 0.5), (-0.08, 0.0, 0.1),
                                          intrinsics=CameraIntrinsics.from_fov(240, 180, 55.0))

    def _on_step(self) -> None:
        self.steps += 1
        if self.record and self.result is not None and self.steps % self.every == 0:
            self.result.states.append({"q": self.robot.joints(), "fingers": self.robot.gripper.opening(),
                                       "objects": {self.world.objects[b].category: T
                                                   for b, T in self.world.object_poses().items()}})

    def snapshot(self, label: str) -> None:
        """Append an RGB frame of the scene (TinyRenderer) to the filmstrip, when recording."""
        if self.record and self.result is not None:
            img = render(self.world.client, self.camera, with_rgb=True)
            self.result.frames.append((label, img.rgb))

    def move(self, path, v_max: float = 1.0, a_max: float = 2.0, smooth: bool = False) -> float:
        """Time-scale ``path`` and track it under physics; returns the final tracking error (rad).

        ``smooth`` runs one profile over a densely sampled straight tool motion
        instead of stopping at each of its waypoints."""
        _, q, qd = time_parametrize(path, v_max, a_max, self.world.time_step, stop_at_waypoints=not smooth)
        return self.robot.follow(q, qd, settle_steps=12, on_step=self._on_step)

    def wait(self, n: int) -> None:
        self.robot.step(n, on_step=self._on_step)

    def pick(self, plan: PickPlacePlan, bottle: int, force: float) -> str | None:
        """Approach, close with ``force`` N, lift; None on success, else the cause."""
        g = self.robot.gripper
        g.open()
        self.move(plan.to_pre, v_max=2.5, a_max=5.0)
        self.move(plan.approach, v_max=0.6, smooth=True)
        self.snapshot("approach")
        g.close(force)
        self.wait(90)
        z0 = self.world.object_pose(bottle)[2, 3]
        self.move(plan.lift, v_max=0.6, smooth=True)
        self.snapshot("lift")
        lifted = self.world.object_pose(bottle)[2, 3] - z0
        if len(g.contacts(bottle)) < 2 or lifted < 0.5 * LIFT:
            return "grasp failed"
        return None

    def place(self, plan: PickPlacePlan, bottle: int) -> str | None:
        """Carry, descend, open, retreat, go home; None when the bottle stayed in hand until release."""
        g = self.robot.gripper
        self.move(plan.transfer, v_max=1.8, a_max=3.5)
        if len(g.contacts(bottle)) < 2:
            return "dropped in transfer"
        self.move(plan.descend, v_max=0.4, smooth=True)
        self.snapshot("place")
        g.open()
        self.wait(60)
        self.move(plan.retreat, v_max=0.6, smooth=True)
        self.move(plan.home, v_max=2.5, a_max=5.0)
        return None
