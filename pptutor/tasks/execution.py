"""Playing planned arm motions in the physics world (Gualtieri 2021, Sec. 2.2, 4.3).

:class:`Executor` tracks the joint paths of a
:class:`~pptutor.planning.pick_place.GraspMotion` or
:class:`~pptutor.planning.pick_place.PlaceMotion` on the simulated UR5: each
path is time-scaled (:func:`pptutor.planning.motion.time_parametrize`) and
followed with position control; the gripper closes with a force limit, so
the object is held by friction alone. Grasp and transfer are checked by the
pads' contacts, never by looking at the plan.

With ``record=True`` it keeps, every few simulation steps, the joints, the
pad opening and every object's pose (for a 3D replay), and an RGB frame at
the key moments (a filmstrip).
"""
from __future__ import annotations

import numpy as np

from pptutor.checks import accepts, boolean, instance, positive_int
from pptutor.planning.motion import time_parametrize
from pptutor.planning.pick_place import LIFT, GraspMotion, PlaceMotion
from pptutor.sim.camera import CameraIntrinsics, DepthCamera, render
from pptutor.sim.tabletop import Tabletop
from pptutor.sim.ur5 import UR5

#: the view of the filmstrip frames (m): behind-right of the table, looking at the work area
FILM_CAMERA = DepthCamera.look_at((0.45, -0.62, 0.5), (-0.08, 0.0, 0.1),
                                  intrinsics=CameraIntrinsics.from_fov(240, 180, 55.0))


@accepts("a recording interval longer than the motion records its last state only", every="huge")
class Executor:
    """Plays paths on ``robot`` in the physics ``world``; counts steps; optionally records.

    ``names`` maps body ids to the names the recording uses (default: the
    category and a counter, ``bottle_0``).
    """

    def __init__(self, world, robot, record: bool = False, every: int = 8, names: dict | None = None) -> None:
        instance("world", world, Tabletop)
        instance("robot", robot, UR5)
        record, every = boolean("record", record), positive_int("every", every)
        if names is not None:
            instance("names", names, dict)
        self.world, self.robot, self.record, self.every, self.steps = world, robot, record, every, 0
        if names is None:
            count: dict[str, int] = {}
            names = {}
            for b, obj in world.objects.items():
                names[b] = f"{obj.category}_{count.setdefault(obj.category, 0)}"
                count[obj.category] += 1
        self.names = dict(names)
        self.states: list[dict] = []            # {"q", "fingers", "objects": {name: 4x4}}
        self.frames: list[tuple[str, np.ndarray]] = []

    def _on_step(self) -> None:
        self.steps += 1
        if self.record and self.steps % self.every == 0:
            self.states.append({"q": self.robot.joints(), "fingers": self.robot.gripper.opening(),
                                "objects": {self.names[b]: T for b, T in self.world.object_poses().items()}})

    def snapshot(self, label: str) -> None:
        """Append an RGB frame of the scene (TinyRenderer) to the filmstrip, when recording."""
        if self.record:
            self.frames.append((label, render(self.world.client, FILM_CAMERA, with_rgb=True).rgb))

    def move(self, path, v_max: float = 1.0, a_max: float = 2.0, smooth: bool = False) -> float:
        """Time-scale ``path`` and track it under physics; returns the final tracking error (rad).

        ``smooth`` runs one profile over a densely sampled straight tool motion
        instead of stopping at each of its waypoints."""
        _, q, qd = time_parametrize(path, v_max, a_max, self.world.time_step, stop_at_waypoints=not smooth)
        return self.robot.follow(q, qd, settle_steps=12, on_step=self._on_step)

    def wait(self, n: int) -> None:
        """Hold the current commands for ``n`` simulation steps."""
        self.robot.step(n, on_step=self._on_step)

    def settle(self, max_steps: int) -> None:
        """Let the objects come to rest (at most ``max_steps`` steps), counting the steps."""
        self.steps += self.world.settle(max_steps=max_steps)

    def pick(self, motion: GraspMotion, body: int | None, force: float) -> tuple[str | None, int | None]:
        """Approach, close with ``force`` N per pad, lift: (None or the failure cause, body held or None).

        ``body`` is the object meant to be grasped (None: whatever the pads close on).
        Held means both pads touch it and it rose at least half the lift.
        """
        g = self.robot.gripper
        g.open()
        self.move(motion.to_pre, v_max=2.5, a_max=5.0)
        self.move(motion.approach, v_max=0.6, smooth=True)
        self.snapshot("approach")
        g.close(force)
        self.wait(90)
        candidates = list(self.world.objects) if body is None else [body]
        z0 = {b: self.world.object_pose(b)[2, 3] for b in candidates}
        self.move(motion.lift, v_max=0.6, smooth=True)
        self.snapshot("lift")
        for b in candidates:
            if len(g.contacts(b)) >= 2 and self.world.object_pose(b)[2, 3] - z0[b] >= 0.5 * LIFT:
                return None, b
        return "grasp failed", None

    def place(self, motion: PlaceMotion, body: int) -> tuple[str | None, np.ndarray]:
        """Carry, descend, open, retreat, go home: (None or the failure cause, ``body``'s pose at release).

        The cause is "dropped in transfer" when the pads lost the object before the descent.
        """
        g = self.robot.gripper
        self.move(motion.transfer, v_max=1.8, a_max=3.5)
        if len(g.contacts(body)) < 2:
            return "dropped in transfer", self.world.object_pose(body)
        self.move(motion.descend, v_max=0.4, smooth=True)
        self.snapshot("place")
        released = self.world.object_pose(body)
        g.open()
        self.wait(60)
        self.move(motion.retreat, v_max=0.6, smooth=True)
        self.move(motion.home, v_max=2.5, a_max=5.0)
        return None, released
