"""Is a hand pose reachable? UR5 IK plus collision checks against the scene cloud and the table.

A cell of the regrasp graph (Gualtieri 2021, Sec. 6.3, Fig. 6.3) is feasible
when the arm can put the hand at the grasp pose with no collision: a
collision-free inverse kinematics (IK) solution exists. The planner knows the
scene only as completed point clouds, so obstacles are the convex hulls of
the *other* objects' clouds plus the table slab (top at z = 0); the target
object itself moves with the hand and was already checked against the hand
when its grasps were sampled.

:class:`ArmReachability` answers a batch of hand (TCP) poses in four stages,
cheapest first, so that most poses never reach pybullet:

1. the hand's boxes (:mod:`pptutor.grasping.hand`) stay ``table_clearance``
   above the table, at the grasp and at the pre-grasp pose (backed off
   ``pre_grasp`` m along the approach);
2. no obstacle point lies inside the hand's boxes, closing region included,
   grown by ``cloud_margin`` (a cloud samples a surface every few mm: a
   finger could slip between its points);
3. vectorised closed-form IK (:mod:`pptutor.sim.ur5_ik_batch`) of both poses;
4. pybullet: the collision-free IK solution nearest ``q_ref`` (``margin`` m
   from the table and the obstacles), and on its branch the pre-grasp and the
   lifted pose (``lift`` m straight up) collision-free too, with ``clearance``
   m from the obstacles: the straight motions between them are not checked
   point by point, and the executed poses differ by a few mm from the planned
   ones, so the ends keep their distance. The pre-grasp must also clear the
   target object itself at that place (``target``: its cloud at the start),
   since the hand backs away from it after a place.

The dissertation's check is IK at the grasp pose only. The extra poses are
the ends of the straight motions the executed plan makes (approach, lift,
descend, retreat: :mod:`pptutor.planning.pick_place`), and the choice of the
solution nearest the arm's home mirrors how the executing controller picks
its IK solution, so that a feasible cell is one the robot can actually use.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError, cKDTree

from pptutor.checks import accepts, finite_array, finite_float, instance, int_array, point_cloud, sequence
from pptutor.geometry.transforms import pose_to_pybullet, translation
from pptutor.grasping.hand import HandGeometry, in_box
from pptutor.planning.arm_planner import PlanningWorld
from pptutor.sim import ur5_kinematics as kin
from pptutor.sim.ur5 import HOME_Q
from pptutor.sim.ur5_ik_batch import ik_batch
from pptutor.sim.ur5_urdf import TCP_OFFSET
from pptutor.planning.pick_place import LIFT
from pptutor.sim.bullet import check_client

#: where the arm stands: the back edge of the table, as in the pick-and-place chapters (m)
ROBOT_BASE = translation([-0.45, 0.0, 0.0])
#: distance (m) the hand backs off along its approach before grasping and after releasing
PRE_GRASP = 0.08


def _nearest_copies(qs: np.ndarray, q_ref: np.ndarray) -> np.ndarray:
    """Rows of ``qs`` (k, 6) shifted by multiples of 2 pi per joint to lie nearest ``q_ref``,
    within the joint limits (:func:`pptutor.sim.ur5_kinematics.nearest_equivalent`, vectorised)."""
    out = q_ref + kin.wrap_angle(qs - q_ref)
    out = np.where(out > kin.JOINT_UPPER, out - 2 * np.pi, out)
    return np.where(out < kin.JOINT_LOWER, out + 2 * np.pi, out)


def hull_body(p, client: int, points) -> int:
    """A static pybullet body shaped as the convex hull of ``points`` (N, 3), world frame."""
    if not hasattr(p, "createCollisionShape") or not hasattr(p, "createMultiBody"):
        raise TypeError(f"p must be the pybullet module, got {type(p).__name__} {p!r:.60}")
    client = check_client(client, "client")
    pts = point_cloud("points", points, 4)
    try:
        verts = pts[ConvexHull(pts).vertices]
    except QhullError:  # flat or degenerate cloud: thicken it by 1 mm
        verts = np.concatenate([pts, pts + [0.0, 0.0, 0.001]])
        verts = verts[ConvexHull(verts).vertices]
    centre = verts.mean(axis=0)
    shape = p.createCollisionShape(p.GEOM_MESH, vertices=(verts - centre).tolist(), physicsClientId=client)
    return p.createMultiBody(0, shape, basePosition=centre.tolist(), physicsClientId=client)


@accepts("zero margins and clearances check exact contact (no room kept)", margin="zero", cloud_margin="zero",
         clearance="zero")
class ArmReachability:
    """Feasibility of hand poses for a UR5 at ``base_pose`` among ``obstacles`` (list of (N, 3) clouds)."""

    def __init__(self, obstacles=(), base_pose=ROBOT_BASE, table_half_extents=(0.5, 0.5, 0.025), target=None,
                 margin: float = 0.005, pre_grasp: float = PRE_GRASP, table_clearance: float = 0.005,
                 cloud_margin: float = 0.006,
                 hand: HandGeometry | None = None, q_ref=HOME_Q, lift: float = LIFT,
                 clearance: float = 0.02) -> None:
        self.base_pose = finite_array("base_pose", base_pose, (4, 4))
        self.pre_grasp = finite_float("pre_grasp", pre_grasp, 0.0)
        self.lift = finite_float("lift", lift, 0.0)
        self.clearance = finite_float("clearance", clearance, 0.0)
        self.table_clearance = finite_float("table_clearance", table_clearance, 0.0)
        self.cloud_margin = finite_float("cloud_margin", cloud_margin, 0.0)
        self.hand = HandGeometry() if hand is None else instance("hand", hand, HandGeometry)
        self.q_ref = kin.check_q(q_ref, "q_ref")
        clouds = [point_cloud(f"obstacles[{i}]", c, 4) for i, c in enumerate(sequence("obstacles", obstacles))]
        target = None if target is None else point_cloud("target", target, 4)
        self.world = PlanningWorld(self.base_pose, table_half_extents, margin)
        self.obstacle_bodies = [hull_body(self.world.p, self.world.client, c) for c in clouds]
        self.target_body, self._target_centre = None, np.zeros(3)
        if target is not None:      # the object itself, moved to each place: the hand backs away from it
            self.target_body = hull_body(self.world.p, self.world.client, target)
            self._target_centre = np.asarray(self.world.p.getBasePositionAndOrientation(
                self.target_body, physicsClientId=self.world.client)[0])
        self._points = np.concatenate(clouds) if clouds else np.zeros((0, 3))
        self._tree = cKDTree(self._points) if len(self._points) else None
        self.counts = {"poses": 0, "table": 0, "cloud": 0, "ik": 0, "collision": 0, "feasible": 0}
        self._lifted: dict[int, np.ndarray] = {}   # graph row -> lifted configuration after the start pick

    def close(self) -> None:
        """Disconnect the planning client."""
        self.world.close()

    # -- stages ---------------------------------------------------------------------------------
    def _above_table(self, poses: np.ndarray) -> np.ndarray:
        corners = np.c_[self.hand.corners(), np.ones(8)]
        z = np.einsum("kj,mij->mki", corners, poses[:, :3, :])[..., 2]
        return z.min(axis=1) >= self.table_clearance

    def _clear_of_cloud(self, poses: np.ndarray) -> np.ndarray:
        ok = np.ones(len(poses), dtype=bool)
        if self._tree is None:
            return ok
        boxes = self.hand.boxes()
        lo = np.min([b[0] for b in boxes.values()], axis=0) - self.cloud_margin
        hi = np.max([b[1] for b in boxes.values()], axis=0) + self.cloud_margin
        reach = float(np.linalg.norm(self.hand.corners(), axis=1).max()) + self.cloud_margin
        for k, T in enumerate(poses):
            idx = self._tree.query_ball_point(T[:3, 3], r=reach)
            if idx:
                local = (self._points[idx] - T[:3, 3]) @ T[:3, :3]
                ok[k] = not np.any(in_box(local, lo, hi))
        return ok

    def _free(self, q, obstacle_margin: float, target_at=None) -> bool:
        """No self-collision (world margin), the table farther than the world margin and the
        obstacles farther than ``obstacle_margin`` (m), at configuration ``q``; with ``target_at``
        (4x4, the place transform) also the target object there, farther than the world margin."""
        w, p, c = self.world, self.world.p, self.world.client
        w.checks += 1
        robot = w.robot
        p.resetJointStatesMultiDof(robot.body, robot.arm_joints, [[float(v)] for v in q], physicsClientId=c)
        bodies = [(w.table, w.margin)] + [(b, obstacle_margin) for b in self.obstacle_bodies]
        if target_at is not None and self.target_body is not None:
            pos, quat = pose_to_pybullet(target_at @ translation(self._target_centre))
            p.resetBasePositionAndOrientation(self.target_body, pos, quat, physicsClientId=c)
            bodies.append((self.target_body, w.margin))
        for body, m in bodies:
            if any(pt[3] != -1 for pt in p.getClosestPoints(robot.body, body, m, physicsClientId=c)):
                return False
        return not robot.self_collision(None, w.margin)

    def backed_off(self, poses) -> np.ndarray:
        """The pre-grasp TCP poses: ``poses`` (K, 4, 4) moved ``pre_grasp`` m back along their approach."""
        return finite_array("poses", poses, (..., 4, 4)) @ translation([0.0, 0.0, -self.pre_grasp])

    def solve(self, poses, q_refs=None, places=None) -> list[tuple[np.ndarray, np.ndarray, np.ndarray] | None]:
        """For each TCP pose (K, 4, 4): (q at the grasp, at the pre-grasp, lifted) on one IK branch, or None.

        The IK solution tried is the free one nearest ``q_refs[k]`` (K, 6), default ``q_ref``;
        ``places[k]`` (K, 4, 4) is where the target object is then (for the pre-grasp check).
        """
        poses = finite_array("poses", poses, (None, 4, 4))
        places = [None] * len(poses) if places is None else finite_array("places", places, (len(poses), 4, 4))
        refs = np.tile(self.q_ref, (len(poses), 1)) if q_refs is None else finite_array("q_refs", q_refs, (len(poses), 6))
        out: list = [None] * len(poses)
        self.counts["poses"] += len(poses)
        if not len(poses):
            return out
        pre = self.backed_off(poses)
        ok = self._above_table(poses) & self._above_table(pre)
        self.counts["table"] += int(np.sum(~ok))
        idx = np.flatnonzero(ok)
        clear = self._clear_of_cloud(poses[idx]) & self._clear_of_cloud(pre[idx])
        self.counts["cloud"] += int(np.sum(~clear))
        idx = idx[clear]
        if not len(idx):
            return out
        up = translation([0.0, 0.0, self.lift]) @ poses[idx]
        n = len(idx)
        tool = np.concatenate([poses[idx], pre[idx], up]) @ translation([0.0, 0.0, -TCP_OFFSET])
        sols = ik_batch(tool, self.base_pose)
        q_g, q_p, q_u = sols[:n], sols[n:2 * n], sols[2 * n:]
        for row, k in enumerate(idx):
            branches = np.flatnonzero(~np.isnan(q_g[row, :, 0]))
            if not len(branches):
                self.counts["ik"] += 1
                continue
            qs = _nearest_copies(q_g[row, branches], refs[k])
            order = np.argsort(np.linalg.norm(qs - refs[k], axis=1), kind="stable")
            for q, b in zip(qs[order], branches[order]):
                if not self._free(q, self.world.margin):
                    continue
                # the nearest free solution is the one the controller will use: its branch must work
                if np.isnan(q_p[row, b, 0]) or np.isnan(q_u[row, b, 0]):
                    break
                qp, qu = _nearest_copies(np.stack([q_p[row, b], q_u[row, b]]), q)
                if max(np.max(np.abs(qp - q)), np.max(np.abs(qu - q))) < 1.0 \
                        and self._free(qp, self.clearance, places[k]) and self._free(qu, self.clearance):
                    out[k] = (q, qp, qu)
                break
            if out[k] is None:
                self.counts["collision"] += 1
            else:
                self.counts["feasible"] += 1
        return out

    def __call__(self, poses, kinds=None, rows=None, places=None) -> np.ndarray:
        """Boolean (K,): which TCP poses (K, 4, 4) are reachable without collision.

        Every place is checked against the same scene, since only the target moves. With the
        places' ``kinds`` and the grasps' graph ``rows`` given, a grasp's cells away from the
        start are solved nearest the arm's lifted configuration after picking with that grasp at
        the start, as the executing controller does (it keeps the arm on that IK branch); the
        start cells (solved nearest home) are done first and remembered per row. ``places``
        (K, 4, 4) are the object's transforms at those cells (the pre-grasp must clear it).
        """
        poses = finite_array("poses", poses, (None, 4, 4))
        out = np.zeros(len(poses), dtype=bool)
        X = None if places is None else finite_array("places", places, (len(poses), 4, 4))
        if kinds is None or rows is None:
            out[:] = [s is not None for s in self.solve(poses, places=X)]
            return out
        kinds = int_array("kinds", kinds, low=0, high=2).reshape(-1)
        rows = int_array("rows", rows, low=0).reshape(-1)
        if kinds.shape != (len(poses),) or rows.shape != (len(poses),):
            raise ValueError(f"kinds and rows must hold one entry per pose ({len(poses)}), got {kinds.shape} "
                             f"and {rows.shape}")
        first = np.flatnonzero(kinds == 0)
        for k, sol in zip(first, self.solve(poses[first], places=None if X is None else X[first])):
            out[k] = sol is not None
            if sol is not None:
                self._lifted[int(rows[k])] = sol[2]
        rest = np.flatnonzero(kinds != 0)
        refs = np.array([self._lifted.get(int(rows[k]), self.q_ref) for k in rest]).reshape(-1, 6)
        out[rest] = [s is not None for s in self.solve(poses[rest], refs, None if X is None else X[rest])]
        return out
