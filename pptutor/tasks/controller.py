"""The arm controller behind a move-effect action: plan against the true scene, then execute (Def. 2.1).

Def. 2.1 lets the robot's action be "move the effector to pose T, then open
or close", and assumes the manipulator gets there whenever a collision-free
motion exists. :class:`ArmController` is that assumption made concrete for
the simulated UR5: it keeps a planning world (:class:`~pptutor.planning.arm_planner.PlanningWorld`)
with copies of the objects' collision shapes at their current true poses,
plans one grasp (:func:`~pptutor.planning.pick_place.plan_grasp_motion`) or
one place (:func:`~pptutor.planning.pick_place.plan_place_motion`) and
hands the motion to the task, which executes and judges it.

The hand may touch the object it closes on: obstacles within 2 cm of the
grasp centre are ignored while the hand goes in. After a failed grasp or a
drop the arm opens and goes home (planned; teleported only if no path
exists, which the event's ``details`` records).
"""
from __future__ import annotations

import numpy as np

from pptutor.checks import instance
from pptutor.geometry.transforms import invert_pose
from pptutor.planning.arm_planner import PlanningWorld
from pptutor.planning.pick_place import plan_grasp_motion, plan_place_motion
from pptutor.sim.ur5 import HOME_Q

NEAR_GRASP = 0.02   # m: obstacles this close to the grasp centre may touch the open hand


class ArmController:
    """Plans and executes move-effect actions for ``task`` (a :class:`~pptutor.tasks.base.TabletopTask`)."""

    def __init__(self, task) -> None:
        from pptutor.tasks.base import TabletopTask
        self.task = instance("task", task, TabletopTask)
        if task.world is None:
            raise ValueError("task must be reset (it has no world yet)")
        self.pw = PlanningWorld(task.robot_base, task.world.table_half_extents)
        self.obstacle = {o.body: self.pw.add_object(o.obj, task.world.object_pose(o.body)) for o in task.objects}

    def close(self) -> None:
        self.pw.close()

    def _sync(self) -> None:
        for body, obs in self.obstacle.items():
            self.pw.set_pose(obs, self.task.world.object_pose(body))

    def _go_home(self, event):
        """Open the hand and plan home from where the arm is; teleport (recorded) if no path."""
        task = self.task
        task.robot.gripper.open()
        task.executor.wait(30)
        self._sync()
        path = self.pw.plan(task.robot.joints(), HOME_Q, task.plan_rng)
        if path is None:
            task.robot.set_joints(HOME_Q)
            task.robot.hold(HOME_Q)
            event.details["teleported home"] = True
        else:
            task.executor.move(path, v_max=2.5, a_max=5.0)
        task.world.settle(max_steps=240)
        return event

    def grasp(self, T_tcp: np.ndarray):
        """Close the hand at TCP pose ``T_tcp``: plan, execute, judge (an Event)."""
        task = self.task
        self._sync()
        near = self.pw.near(T_tcp[:3, 3], self.obstacle.values(), NEAR_GRASP)
        motion = plan_grasp_motion(self.pw, T_tcp, task.robot.joints(), task.plan_rng, ignore=near)
        if motion.failure is not None:
            return task.record(task.noop_event(motion.failure))
        event = task.execute_grasp(motion)
        return event if event.success else self._go_home(event)

    def release(self, T_tcp: np.ndarray):
        """Carry the held object to TCP pose ``T_tcp`` and open: plan, execute, judge (an Event)."""
        task = self.task
        self._sync()
        body = task.held
        held = (self.obstacle[body], invert_pose(task.robot.tool_pose()) @ task.world.object_pose(body))
        motion = plan_place_motion(self.pw, T_tcp, task.robot.joints(), held, task.plan_rng)
        if motion.failure is not None:
            return task.record(task.noop_event(motion.failure))
        event = task.execute_place(motion)
        return self._go_home(event) if event.cause in ("dropped in transfer", "not released") else event
