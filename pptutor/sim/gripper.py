"""A parallel-jaw gripper in pybullet, modelled on the Robotiq 2F-85 (Gualtieri 2021, Sec. 4.3).

The URDF (see :mod:`pptutor.sim.ur5_urdf`) has two prismatic finger joints,
each moving its pad from the centre line (0 m) out to 42.5 mm. pybullet
ignores URDF ``mimic`` tags, so both joints are driven here with the same
position command; each motor's force is capped at ``force`` newtons, which
is therefore the squeezing force once the pads touch an object. An object is
held only by friction at the pad contacts: nothing welds it to the hand.
"""
from __future__ import annotations

import numpy as np

from pptutor.checks import integer, positive_float, sequence
from pptutor.sim.bullet import check_body, check_client, import_pybullet
from pptutor.sim.ur5_urdf import MAX_HALF_OPENING

#: default squeezing force per finger (N); the real 2F-85 ranges from 20 to 235 N
DEFAULT_FORCE = 60.0


class Gripper:
    """Two finger joints of a loaded robot body, driven together.

    Parameters
    ----------
    client_id, body : pybullet client and the body that carries the fingers.
    finger_joints : indices of the (left, right) prismatic finger joints.
    """

    def __init__(self, client_id: int, body: int, finger_joints: tuple[int, int]) -> None:
        self.p = import_pybullet()
        self.client = check_client(client_id, "client_id")
        self.body = check_body(self.client, body)
        joints = sequence("finger_joints", finger_joints)
        n_joints = self.p.getNumJoints(self.body, physicsClientId=self.client)
        if len(joints) != 2:
            raise ValueError(f"finger_joints must be two joint indices, got {finger_joints!r}")
        self.joints = tuple(integer(f"finger_joints[{i}]", j, 0, n_joints - 1) for i, j in enumerate(joints))
        self.pad_links = self.joints  # each finger link has the index of its joint
        self.gear = self.p.createConstraint(
            self.body, self.joints[0], self.body, self.joints[1], jointType=self.p.JOINT_GEAR,
            jointAxis=[0, 1, 0], parentFramePosition=[0, 0, 0], childFramePosition=[0, 0, 0],
            physicsClientId=self.client)
        self.p.changeConstraint(self.gear, gearRatio=-1, maxForce=1000.0, erp=0.5, physicsClientId=self.client)

    # -- state ----------------------------------------------------------------------------------
    def opening(self) -> float:
        """Current distance between the two pads (m)."""
        return float(sum(self.p.getJointState(self.body, j, physicsClientId=self.client)[0]
                         for j in self.joints))

    def reset(self, width: float) -> None:
        """Teleport both fingers to a pad distance of ``width`` m (no physics), and hold there."""
        half = self._half(width, "width")
        for j in self.joints:
            self.p.resetJointState(self.body, j, half, physicsClientId=self.client)
        self.command(width, force=DEFAULT_FORCE)

    def command(self, width: float, force: float = DEFAULT_FORCE) -> None:
        """Drive both fingers toward pad distance ``width`` (m), each with at most ``force`` N."""
        half = self._half(width, "width")
        force = positive_float("force", force)
        self.p.setJointMotorControlArray(
            self.body, list(self.joints), self.p.POSITION_CONTROL, targetPositions=[half, half],
            forces=[force, force], positionGains=[0.05, 0.05], velocityGains=[1.0, 1.0],
            physicsClientId=self.client)

    def open(self, width: float = 2 * MAX_HALF_OPENING) -> None:
        """Command the fingers open (to ``width`` m, fully open by default)."""
        self.command(width, force=DEFAULT_FORCE)

    def close(self, force: float = DEFAULT_FORCE) -> None:
        """Command the fingers shut with at most ``force`` N each; they stop on contact."""
        self.command(0.0, force=force)

    def contacts(self, other: int) -> list[int]:
        """Which pads (0 = left, 1 = right) touch body ``other`` after the last step."""
        out = []
        for k, link in enumerate(self.pad_links):
            if self.p.getContactPoints(self.body, other, linkIndexA=link, physicsClientId=self.client):
                out.append(k)
        return out

    def holds(self, other: int, min_width: float = 0.002) -> bool:
        """True when both pads touch ``other`` and the jaws did not close on nothing."""
        return len(self.contacts(other)) == 2 and self.opening() > min_width

    @staticmethod
    def _half(width: float, name: str) -> float:
        w = float(width)
        if not np.isfinite(w) or w < 0 or w > 2 * MAX_HALF_OPENING + 1e-9:
            raise ValueError(f"{name} must lie in [0, {2 * MAX_HALF_OPENING}] m, got {width!r}")
        return 0.5 * w
