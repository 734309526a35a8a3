"""A planning world for the UR5: the planner's own model of the scene (Gualtieri 2021, Sec. 2.2, 4.3).

Static pick-and-place plans every arm motion against a frozen model of the
world: the table, and the objects as the sensor estimated them. That model
lives in a separate pybullet client, so the planner may teleport its copy of
the robot thousands of times while the physical scene stays untouched.

:class:`PlanningWorld` holds that copy (:class:`pptutor.sim.ur5.UR5`), adds
obstacles (cylinders and boxes fitted by perception, or copies of objects'
true collision shapes for a controller that knows them), and offers three
motion queries, all returning joint waypoints (k, 6) or None:

* :meth:`PlanningWorld.plan` -- collision-free motion between two
  configurations (straight line when free, else RRT-Connect + shortcutting,
  :mod:`pptutor.planning.motion`);
* :meth:`PlanningWorld.linear` -- a straight tool motion (approach, lift,
  retreat) as a chain of IK solutions, each the one nearest its predecessor;
* :meth:`PlanningWorld.is_free` -- one configuration, with an optional held
  object that moves rigidly with the tool.

Collisions are checked with ``margin`` (m) of clearance so that the
discretized segment checks stay safe in between their samples.
"""
from __future__ import annotations

from typing import Iterable

import numpy as np

from pptutor.checks import accepts, boolean, finite_array, finite_float, integer, positive_float, positive_int, sequence
from pptutor.geometry.transforms import check_pose, pose_to_pybullet
from pptutor.objects.categories import NovelObject
from pptutor.objects.export import export_urdf
from pptutor.planning import motion
from pptutor.sim import ur5_kinematics as kin
from pptutor.sim.bullet import check_body
from pptutor.sim.ur5 import UR5


def _bodies(name: str, bodies) -> tuple[int, ...]:
    """``bodies`` (an iterable of pybullet body ids) as a tuple of ints >= 0."""
    return tuple(integer(f"{name}[{i}]", b, 0) for i, b in enumerate(sequence(name, bodies)))


def _attached(attached) -> tuple[int, np.ndarray] | None:
    """None, or ``attached = (body, T_tool_body)`` with the pose checked rigid."""
    if attached is None:
        return None
    if isinstance(attached, (str, bytes)) or not hasattr(attached, "__len__") or len(attached) != 2:
        raise TypeError(f"attached must be None or a pair (body, T_tool_body), got {attached!r:.60}")
    return integer("attached[0]", attached[0], 0), check_pose(attached[1], "attached[1]")


@accepts("margin 0 checks exact contact (no clearance), as the motion chapter's comparison does", margin="zero")
class PlanningWorld:
    """The UR5 at ``base_pose`` plus a table slab (top at z = 0) in a private DIRECT client."""

    def __init__(self, base_pose=None, table_half_extents=(0.5, 0.5, 0.025), margin: float = 0.005) -> None:
        he = finite_array("table_half_extents", table_half_extents)
        if he.shape != (3,) or not np.all(he > 0):
            raise ValueError(f"table_half_extents must be three finite lengths > 0 (m), got {table_half_extents!r}")
        margin = finite_float("margin", margin, 0.0)
        self.robot = UR5(None, base_pose)
        self.p, self.client = self.robot.p, self.robot.client
        self.margin = float(margin)
        he = [float(v) for v in he]
        shape = self.p.createCollisionShape(self.p.GEOM_BOX, halfExtents=he, physicsClientId=self.client)
        self.table = self.p.createMultiBody(0, shape, basePosition=[0, 0, -he[2]], physicsClientId=self.client)
        self.checks = 0  # configurations tested so far (a cost measure independent of the CPU)
        self._probe: int | None = None  # a 1 mm sphere for :meth:`near`, made on first use

    def close(self) -> None:
        """Disconnect the planning client."""
        self.p.disconnect(physicsClientId=self.client)

    # -- obstacles ------------------------------------------------------------------------------
    def add_cylinder(self, radius: float, height: float, pose) -> int:
        """A static upright cylinder whose base centre is at 4x4 ``pose``; returns its id."""
        radius, height = positive_float("radius", radius), positive_float("height", height)
        shape = self.p.createCollisionShape(self.p.GEOM_CYLINDER, radius=float(radius), height=float(height),
                                            collisionFramePosition=[0, 0, float(height) / 2],
                                            physicsClientId=self.client)
        pos, quat = pose_to_pybullet(check_pose(pose, "pose"))
        return self.p.createMultiBody(0, shape, basePosition=pos, baseOrientation=quat,
                                      physicsClientId=self.client)

    def add_box(self, half_extents, pose, on_base: bool = False) -> int:
        """A static box with ``half_extents`` (3,) m centred at 4x4 ``pose`` (or, with ``on_base``,
        with its bottom face centred there, like an object frame); returns its id."""
        he = finite_array("half_extents", half_extents)
        if he.shape != (3,) or not np.all(he > 0):
            raise ValueError(f"half_extents must be three finite lengths > 0 (m), got {half_extents!r}")
        shape = self.p.createCollisionShape(self.p.GEOM_BOX, halfExtents=he.tolist(),
                                            collisionFramePosition=[0.0, 0.0, float(he[2]) if on_base else 0.0],
                                            physicsClientId=self.client)
        pos, quat = pose_to_pybullet(check_pose(pose, "pose"))
        return self.p.createMultiBody(0, shape, basePosition=pos, baseOrientation=quat, physicsClientId=self.client)

    def add_object(self, obj: NovelObject, pose) -> int:
        """A static copy of ``obj``'s collision shape (the convex parts physics uses) at 4x4 ``pose``.

        The obstacle's base frame is the object frame (no centre-of-mass
        offset), so :meth:`set_pose` and ``attached`` transforms take object poses.
        """
        if not isinstance(obj, NovelObject):
            raise TypeError(f"obj must be a NovelObject, got {type(obj).__name__}")
        if "extents" in obj.params:   # boxes: the URDF's box primitive
            e = [float(v) for v in obj.params["extents"]]
            shape = self.p.createCollisionShape(self.p.GEOM_BOX, halfExtents=[v / 2 for v in e],
                                                collisionFramePosition=[0, 0, e[2] / 2], physicsClientId=self.client)
        else:                         # the shrunk convex parts written next to the URDF
            folder = export_urdf(obj).parent
            files = [str(folder / f"collision_{k}.obj") for k in range(len(obj.collision_parts))]
            shape = self.p.createCollisionShapeArray(shapeTypes=[self.p.GEOM_MESH] * len(files), fileNames=files,
                                                     physicsClientId=self.client)
        pos, quat = pose_to_pybullet(check_pose(pose, "pose"))
        return self.p.createMultiBody(0, shape, basePosition=pos, baseOrientation=quat, physicsClientId=self.client)

    def set_pose(self, body: int, pose) -> None:
        """Move obstacle ``body`` to 4x4 ``pose``."""
        body = check_body(self.client, body, "body")
        pos, quat = pose_to_pybullet(check_pose(pose, "pose"))
        self.p.resetBasePositionAndOrientation(body, pos, quat, physicsClientId=self.client)

    def near(self, point, bodies: Iterable[int], distance: float = 0.02) -> list[int]:
        """Those ``bodies`` whose shape comes within ``distance`` m of ``point`` (3,), or contains it."""
        point = finite_array("point", point, (3,))
        distance = finite_float("distance", distance, 0.0)
        bodies = _bodies("bodies", bodies)
        if self._probe is None:
            shape = self.p.createCollisionShape(self.p.GEOM_SPHERE, radius=1e-3, physicsClientId=self.client)
            self._probe = self.p.createMultiBody(0, shape, basePosition=[0, 0, -1.0], physicsClientId=self.client)
        self.p.resetBasePositionAndOrientation(self._probe, point.tolist(), [0, 0, 0, 1], physicsClientId=self.client)
        out = [b for b in bodies
               if self.p.getClosestPoints(self._probe, int(b), distance, physicsClientId=self.client)]
        self.p.resetBasePositionAndOrientation(self._probe, [0, 0, -1.0], [0, 0, 0, 1], physicsClientId=self.client)
        return out

    # -- queries --------------------------------------------------------------------------------
    def is_free(self, q, ignore: Iterable[int] = (), attached=None) -> bool:
        """True when ``q`` keeps ``margin`` clearance from every obstacle not in ``ignore``."""
        self.checks += 1
        return not self.robot.in_collision(q, ignore=ignore, margin=self.margin, attached=attached)

    def _checker(self, ignore, attached):
        ignore = tuple(ignore)
        return lambda q: self.is_free(q, ignore, attached)

    def plan(self, q_start, q_goal, rng: np.random.Generator, ignore: Iterable[int] = (), attached=None,
             max_iters: int = 1500, shortcut_iters: int = 40, resolution: float = 0.03) -> np.ndarray | None:
        """Collision-free joint path from ``q_start`` to ``q_goal`` (None if none found in budget)."""
        qs, qg = kin.check_q(q_start, "q_start"), kin.check_q(q_goal, "q_goal")
        ignore, attached = _bodies("ignore", ignore), _attached(attached)
        lo = np.maximum(kin.JOINT_LOWER, np.minimum(qs, qg) - 1.5)
        hi = np.minimum(kin.JOINT_UPPER, np.maximum(qs, qg) + 1.5)
        return motion.plan(qs, qg, self._checker(ignore, attached), rng, lo, hi, resolution=resolution,
                           max_iters=max_iters, shortcut_iters=shortcut_iters)

    def linear(self, q_start, T_goal_tool, n: int = 10, ignore: Iterable[int] = (), attached=None,
               check: bool = True, max_jump: float = 0.35) -> np.ndarray | None:
        """Joint waypoints moving tool0 on a straight line from its pose at ``q_start`` to ``T_goal_tool``.

        Orientation is interpolated by the rotation's axis-angle; each of the
        ``n`` poses is solved with the IK solution nearest the previous one.
        Returns None when a pose is unreachable, when the arm would jump more
        than ``max_jump`` rad between poses (a branch switch), or, if
        ``check``, when a waypoint or segment collides.
        """
        q0 = kin.check_q(q_start, "q_start")
        n = positive_int("n", n, 100_000)
        ignore, attached = _bodies("ignore", ignore), _attached(attached)
        check = boolean("check", check)
        max_jump = positive_float("max_jump", max_jump)
        T0, T1 = self.robot.fk(q0), check_pose(T_goal_tool, "T_goal_tool")
        R_rel = T0[:3, :3].T @ T1[:3, :3]
        angle = np.arccos(np.clip((np.trace(R_rel) - 1) / 2, -1, 1))
        axis = np.array([R_rel[2, 1] - R_rel[1, 2], R_rel[0, 2] - R_rel[2, 0], R_rel[1, 0] - R_rel[0, 1]])
        axis = axis / np.linalg.norm(axis) if np.linalg.norm(axis) > 1e-9 else np.array([0, 0, 1.0])
        path, q = [q0], q0
        for s in np.linspace(0, 1, int(n) + 1)[1:]:
            K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
            a = s * angle
            R = T0[:3, :3] @ (np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K)
            T = np.eye(4)
            T[:3, :3], T[:3, 3] = R, (1 - s) * T0[:3, 3] + s * T1[:3, 3]
            q_next = self.robot.ik_closest(T, q)
            if q_next is None or np.max(np.abs(q_next - q)) > max_jump:
                return None
            path.append(q_next)
            q = q_next
        path = np.array(path)
        if check and not motion.path_is_free(self._checker(ignore, attached), path, resolution=0.03):
            return None
        return path

    def free_ik(self, T_tool, q_ref, ignore: Iterable[int] = (), attached=None) -> np.ndarray | None:
        """Collision-free IK solutions of ``T_tool`` sorted by distance to ``q_ref``; the nearest, or None."""
        q_ref = kin.check_q(q_ref, "q_ref")
        ignore, attached = _bodies("ignore", ignore), _attached(attached)
        sols = self.robot.ik(T_tool)
        if len(sols) == 0:
            return None
        cands = sorted((kin.nearest_equivalent(s, q_ref) for s in sols),
                       key=lambda c: float(np.linalg.norm(c - q_ref)))
        for c in cands:
            if self.is_free(c, ignore, attached):
                return c
        return None
