"""The UR5 arm with its parallel-jaw gripper in a pybullet world (Gualtieri 2021, Sec. 4.3).

:class:`UR5` loads ``assets/urdf/ur5_gripper.urdf`` (generated from the DH
table by :mod:`pptutor.sim.ur5_urdf`) and joins three views of one robot:

* kinematics, analytic: :meth:`UR5.fk` is the DH product, :meth:`UR5.ik`
  the closed-form inverse with all (up to 8) solutions
  (:mod:`pptutor.sim.ur5_kinematics`), both in the world frame;
* geometry, from pybullet: :meth:`UR5.tool_pose` reads link ``tool0`` and
  :meth:`UR5.in_collision` tests a configuration against every other body of
  the client and against itself, without stepping physics;
* control, under physics: :meth:`UR5.follow` tracks a time-sampled joint
  trajectory with position control at the joint torque limits.

Planning calls ``set_joints``/``in_collision`` many times; run it in a second
client (a "planning world") so the physical scene is never teleported.
"""
from __future__ import annotations

from typing import Iterable

import numpy as np

from pptutor.checks import finite_float, integer, nonneg_int
from pptutor.geometry.transforms import check_pose, invert_pose, pose_from_pybullet, pose_to_pybullet, translation
from pptutor.sim import ur5_kinematics as kin
from pptutor.sim.bullet import connect_direct, import_pybullet
from pptutor.sim.gripper import Gripper
from pptutor.sim.ur5_urdf import EFFORT, TCP_OFFSET, urdf_path

#: a comfortable configuration above the table, gripper pointing down (rad)
HOME_Q = np.array([np.pi, -1.9, 1.9, -1.5708, -1.5708, 0.0])
#: link pairs that can touch one another (non-adjacent); names as in the URDF
SELF_COLLISION_PAIRS = [
    ("link_3", "base_link"), ("link_3", "link_1"),
    ("link_4", "base_link"), ("link_4", "link_1"), ("link_4", "link_2"),
    ("link_5", "base_link"), ("link_5", "link_1"), ("link_5", "link_2"),
    ("link_6", "base_link"), ("link_6", "link_1"), ("link_6", "link_2"), ("link_6", "link_3"),
    ("gripper_palm", "base_link"), ("gripper_palm", "link_1"), ("gripper_palm", "link_2"),
    ("gripper_palm", "link_3"), ("gripper_palm", "link_4"),
    ("finger_left", "link_2"), ("finger_left", "link_3"), ("finger_left", "link_4"),
    ("finger_right", "link_2"), ("finger_right", "link_3"), ("finger_right", "link_4"),
]


class UR5:
    """A UR5 + gripper loaded into pybullet client ``client_id`` (a new DIRECT client when None).

    ``base_pose`` is the 4x4 pose of the DH base frame in the world (identity
    by default). Poses in and out of this class are world-frame 4x4 arrays.
    """

    def __init__(self, client_id: int | None = None, base_pose=None) -> None:
        self.p = import_pybullet()
        if client_id is not None:
            integer("client_id", client_id, 0)
            if not self.p.isConnected(physicsClientId=int(client_id)):
                raise ValueError(f"client_id {client_id} is not a connected pybullet client")
        self.client = connect_direct() if client_id is None else int(client_id)
        self.base_pose = np.eye(4) if base_pose is None else check_pose(base_pose, "base_pose").copy()
        self._base_inv = invert_pose(self.base_pose)
        pos, quat = pose_to_pybullet(self.base_pose)
        self.body = self.p.loadURDF(str(urdf_path(True)), pos, quat, useFixedBase=True,
                                    flags=self.p.URDF_USE_INERTIA_FROM_FILE, physicsClientId=self.client)
        self.link_index: dict[str, int] = {"base_link": -1}
        for j in range(self.p.getNumJoints(self.body, physicsClientId=self.client)):
            info = self.p.getJointInfo(self.body, j, physicsClientId=self.client)
            self.link_index[info[12].decode()] = j
        self.arm_joints = [self.link_index[f"link_{i}"] for i in range(1, 7)]
        self.tool_link = self.link_index["tool0"]
        self.tcp_link = self.link_index["tcp"]
        self.gripper = Gripper(self.client, self.body,
                               (self.link_index["finger_left"], self.link_index["finger_right"]))
        self._self_pairs = [(self.link_index[a], self.link_index[b]) for a, b in SELF_COLLISION_PAIRS]
        for j in range(self.p.getNumJoints(self.body, physicsClientId=self.client)):
            self.p.changeDynamics(self.body, j, linearDamping=0.0, angularDamping=0.0,
                                  physicsClientId=self.client)
        self.set_joints(HOME_Q)
        self.gripper.reset(0.085)

    # -- kinematics -----------------------------------------------------------------------------
    tcp_offset: float = TCP_OFFSET  #: distance (m) from tool0 to the grasp centre along tool0's z

    def fk(self, q) -> np.ndarray:
        """World pose of tool0 for joints ``q`` (rad): base_pose times the DH product."""
        return self.base_pose @ kin.fk(q)

    def ik(self, T) -> np.ndarray:
        """All joint vectors (k, 6), k <= 8, that put tool0 at world pose ``T``.

        One per arm branch, angles in (-pi, pi] (see :func:`pptutor.sim.ur5_kinematics.ik`);
        their +-2 pi copies inside the joint limits are the same postures, found by
        :meth:`ik_closest`.
        """
        return kin.ik(self._base_inv @ check_pose(T, "T"))

    def ik_closest(self, T, q_ref) -> np.ndarray | None:
        """The IK solution for world pose ``T`` nearest ``q_ref`` in joint space (None if none)."""
        return kin.ik_closest(self._base_inv @ check_pose(T, "T"), q_ref)

    @staticmethod
    def tool_from_tcp(T_tcp) -> np.ndarray:
        """tool0 pose that puts the grasp centre (TCP) at ``T_tcp`` (same orientation)."""
        return check_pose(T_tcp, "T_tcp") @ translation([0.0, 0.0, -TCP_OFFSET])

    @staticmethod
    def tcp_from_tool(T_tool) -> np.ndarray:
        """Grasp-centre (TCP) pose for a tool0 pose ``T_tool``."""
        return check_pose(T_tool, "T_tool") @ translation([0.0, 0.0, TCP_OFFSET])

    # -- state ----------------------------------------------------------------------------------
    def set_joints(self, q) -> None:
        """Reset the arm's joint angles to ``q`` (rad), velocities to zero; no physics step."""
        q = kin.check_q(q)
        for j, v in zip(self.arm_joints, q):
            self.p.resetJointState(self.body, j, float(v), 0.0, physicsClientId=self.client)

    def joints(self) -> np.ndarray:
        """Current arm joint angles (rad), shape (6,)."""
        states = self.p.getJointStates(self.body, self.arm_joints, physicsClientId=self.client)
        return np.array([s[0] for s in states])

    def link_pose(self, link: int) -> np.ndarray:
        """World pose of URDF link frame ``link`` as pybullet computes it now."""
        s = self.p.getLinkState(self.body, link, computeForwardKinematics=True, physicsClientId=self.client)
        return pose_from_pybullet(s[4], s[5])

    def tool_pose(self) -> np.ndarray:
        """World pose (4x4) of tool0, read from pybullet."""
        return self.link_pose(self.tool_link)

    # -- collision ------------------------------------------------------------------------------
    @staticmethod
    def _margin(margin) -> float:
        return finite_float("margin", margin, 0.0)

    def self_collision(self, q=None, margin: float = 0.0) -> bool:
        """True when two non-adjacent links of the robot are closer than ``margin`` m at ``q``."""
        margin = self._margin(margin)
        if q is not None:
            self.set_joints(q)
        for a, b in self._self_pairs:
            if self.p.getClosestPoints(self.body, self.body, margin, linkIndexA=a, linkIndexB=b,
                                       physicsClientId=self.client):
                return True
        return False

    def colliding_bodies(self, q=None, ignore: Iterable[int] = (), margin: float = 0.0,
                         attached: tuple[int, np.ndarray] | None = None) -> list[int]:
        """Bodies of the client closer than ``margin`` m to the robot at ``q`` (self: the robot's id).

        ``attached = (body, T_tool_body)`` moves a held body rigidly with tool0 and
        checks it against the scene too (not against the fingers holding it).
        """
        margin = self._margin(margin)
        if q is not None:
            self.set_joints(q)
        skip = set(int(b) for b in ignore) | {self.body}
        held = None
        if attached is not None:
            held = int(attached[0])
            pos, quat = pose_to_pybullet(self.tool_pose() @ check_pose(attached[1], "attached[1]"))
            self.p.resetBasePositionAndOrientation(held, pos, quat, physicsClientId=self.client)
            skip.add(held)
        hits = []
        for i in range(self.p.getNumBodies(physicsClientId=self.client)):
            b = self.p.getBodyUniqueId(i, physicsClientId=self.client)
            if b in skip:
                continue
            # the base link is bolted to its support: its contacts never count
            pts = self.p.getClosestPoints(self.body, b, margin, physicsClientId=self.client)
            if any(pt[3] != -1 for pt in pts):
                hits.append(b)
            elif held is not None and self.p.getClosestPoints(held, b, margin, physicsClientId=self.client):
                hits.append(b)
        if self.self_collision(None, margin):
            hits.append(self.body)
        return hits

    def in_collision(self, q, ignore: Iterable[int] = (), margin: float = 0.0,
                     attached: tuple[int, np.ndarray] | None = None) -> bool:
        """True when configuration ``q`` touches the scene (other bodies) or the robot itself."""
        return len(self.colliding_bodies(q, ignore=ignore, margin=margin, attached=attached)) > 0

    # -- control under physics ------------------------------------------------------------------
    def hold(self, q) -> None:
        """Command position control toward ``q`` at zero velocity (no step)."""
        self.command(q, np.zeros(6))

    def command(self, q, qd) -> None:
        """Position-control targets ``q`` (rad) with feed-forward velocities ``qd`` (rad/s)."""
        q, qd = kin.check_q(q), kin.check_q(qd, "qd")
        self.p.setJointMotorControlArray(
            self.body, self.arm_joints, self.p.POSITION_CONTROL, targetPositions=list(map(float, q)),
            targetVelocities=list(map(float, qd)), forces=EFFORT, positionGains=[0.3] * 6,
            velocityGains=[1.0] * 6, physicsClientId=self.client)

    def follow(self, qs: np.ndarray, qds: np.ndarray, steps_per_sample: int = 1,
               settle_steps: int = 60, on_step=None) -> float:
        """Track the sampled trajectory ``qs``, ``qds`` (T, 6) with one or more sim steps per sample.

        Ends with ``settle_steps`` steps holding the last sample; returns the
        largest joint tracking error (rad) seen at the end. ``on_step()``, when
        given, is called after every simulation step (e.g. to record frames).
        """
        qs = np.asarray(qs, float)
        qds = np.asarray(qds, float)
        if qs.ndim != 2 or len(qs) == 0 or qs.shape[1] != 6 or qds.shape != qs.shape:
            raise ValueError(f"qs and qds must both have shape (T, 6) with T >= 1, got {qs.shape} and {qds.shape}")
        if not (np.all(np.isfinite(qs)) and np.all(np.isfinite(qds))):
            raise ValueError("qs and qds must be finite")
        steps_per_sample = nonneg_int("steps_per_sample", steps_per_sample)
        settle_steps = nonneg_int("settle_steps", settle_steps)
        for q, qd in zip(qs, qds):
            self.command(q, qd)
            for _ in range(int(steps_per_sample)):
                self.p.stepSimulation(physicsClientId=self.client)
                if on_step is not None:
                    on_step()
        self.hold(qs[-1])
        for _ in range(int(settle_steps)):
            self.p.stepSimulation(physicsClientId=self.client)
            if on_step is not None:
                on_step()
        return float(np.max(np.abs(self.joints() - qs[-1])))

    def step(self, n: int, on_step=None) -> None:
        """Advance physics ``n`` steps with the current motor commands."""
        n = nonneg_int("n", n)
        for _ in range(int(n)):
            self.p.stepSimulation(physicsClientId=self.client)
            if on_step is not None:
                on_step()

    def remove(self) -> None:
        """Remove the robot body from its client."""
        self.p.removeBody(self.body, physicsClientId=self.client)

