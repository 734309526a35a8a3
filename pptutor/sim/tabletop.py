"""A pybullet tabletop: objects placed alone or dropped into clutter and settled.

The scenes of Gualtieri 2021 (Sec. 4.2: objects in isolation and in clutter;
Sec. 5.3.3 / 6.4: bottles and coasters on a table) start with objects resting
on a table. :class:`Tabletop` opens a headless (DIRECT) pybullet client with
gravity -z and a static table slab whose top face is the plane z = 0.

Usage::

    from pptutor.objects import make_object
    from pptutor.sim.tabletop import Tabletop

    with Tabletop() as world:
        bid = world.place(make_object("bottle", 3), xy=(0.0, 0.0), yaw=0.5)
        ids = world.drop_clutter([make_object("mug", s) for s in range(4)], seed=7)
        poses = world.object_poses()          # {body id: 4x4 object-to-world}

Determinism: a fresh :class:`Tabletop` given the same calls with the same
seeds yields bit-identical poses (pybullet is deterministic within one build;
``deterministicOverlappingPairs`` is switched on). Settling is bounded:
:meth:`Tabletop.settle` steps until every object's linear and angular speeds
stay below thresholds for a number of consecutive steps, or ``max_steps``.

Pitfall handled here: pybullet's ``getBasePositionAndOrientation`` and
``resetBasePositionAndOrientation`` use the centre-of-mass frame, not the URDF
link frame; :meth:`Tabletop.object_pose` and :meth:`Tabletop.set_object_pose`
convert, so poses are always object-frame-to-world (base centre at z = 0
for an upright object). Collision hulls are shrunk by Bullet's 1 mm margin
(:mod:`pptutor.objects.export`), so resting objects touch z = 0 (to ~0.02 mm).
"""
from __future__ import annotations

import numpy as np

from pptutor.checks import boolean, finite_array, generator, positive_float
from pptutor.geometry.transforms import (check_pose, invert_pose, pose_from_pybullet, pose_to_pybullet,
                                         rotation_about_z, translation)
from pptutor.objects.categories import NovelObject
from pptutor.objects.export import export_urdf
from pptutor.objects.sampling import full_view_cloud
from pptutor.sim.bullet import check_client, connect_direct, import_pybullet

TIME_STEP = 1.0 / 240.0  # s, pybullet's default step
TABLE_HALF_EXTENTS = (0.5, 0.5, 0.025)  # m; top face at z = 0
FELL_OFF_Z = -0.05  # m; an object below this height has fallen off the table
TABLE_FRICTION = (0.8, 0.01)  # lateral, rolling (m): rolling resistance stops bottles rolling off
DEFAULT_DAMPING = 0.04  # pybullet's default linear and angular damping
SETTLE_DAMPING = 0.5  # damping while a clutter heap settles (kills contact jitter, stops rolling)


def load_object(obj: NovelObject, client: int, pose=None, fixed: bool = False) -> int:
    """Load ``obj`` (exported to the URDF cache) into ``client`` at 4x4 ``pose``; return the body id."""
    p = import_pybullet()
    if not isinstance(obj, NovelObject):
        raise TypeError(f"obj must be a NovelObject, got {type(obj).__name__}")
    client = check_client(client)
    fixed = boolean("fixed", fixed)
    T = np.eye(4) if pose is None else check_pose(pose, "pose")
    pos, quat = pose_to_pybullet(T)
    return p.loadURDF(str(export_urdf(obj)), pos, quat, useFixedBase=bool(fixed),
                      flags=p.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client)


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """Uniformly random 3x3 rotation (from a normalised Gaussian quaternion)."""
    q = generator("rng", rng).normal(size=4)
    q /= np.linalg.norm(q)
    x, y, z, w = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


class Tabletop:
    """A DIRECT pybullet world with a table (top at z = 0) and objects on it.

    Attributes: ``client`` (pybullet client id), ``table_id`` (body id of the
    table), ``objects`` ({body id: NovelObject}, in loading order).
    """

    def __init__(self, time_step: float = TIME_STEP, table_half_extents=TABLE_HALF_EXTENTS):
        time_step = positive_float("time_step", time_step)
        he = finite_array("table_half_extents", table_half_extents, (3,))
        if not np.all(he > 0):
            raise ValueError(f"table_half_extents must be three positive lengths, got {table_half_extents!r}")
        self._p = import_pybullet()
        self.client = connect_direct()
        self.time_step = float(time_step)
        p, c = self._p, self.client
        p.setGravity(0, 0, -9.81, physicsClientId=c)
        p.setTimeStep(self.time_step, physicsClientId=c)
        p.setPhysicsEngineParameter(deterministicOverlappingPairs=1, physicsClientId=c)
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=he.tolist(), physicsClientId=c)
        visual = p.createVisualShape(p.GEOM_BOX, halfExtents=he.tolist(), rgbaColor=[0.85, 0.8, 0.7, 1],
                                     physicsClientId=c)
        self.table_id = p.createMultiBody(0, shape, visual, [0, 0, -he[2]], physicsClientId=c)
        p.changeDynamics(self.table_id, -1, lateralFriction=TABLE_FRICTION[0], rollingFriction=TABLE_FRICTION[1],
                         physicsClientId=c)
        self.table_half_extents = he
        self.objects: dict[int, NovelObject] = {}

    # -- lifetime -----------------------------------------------------------
    def close(self) -> None:
        """Disconnect the pybullet client (safe to call twice)."""
        if self.client is not None:
            try:
                self._p.disconnect(physicsClientId=self.client)
            except Exception:  # already disconnected
                pass
            self.client = None

    def __enter__(self) -> "Tabletop":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self) -> None:  # pragma: no cover - best effort
        try:
            self.close()
        except Exception:
            pass

    # -- objects ------------------------------------------------------------
    def add(self, obj: NovelObject, pose) -> int:
        """Load ``obj`` with its object frame at 4x4 ``pose``; return its body id."""
        bid = load_object(obj, self.client, pose)
        self.objects[bid] = obj
        return bid

    def place(self, obj: NovelObject, xy=(0.0, 0.0), yaw: float = 0.0, settle: bool = True) -> int:
        """Stand ``obj`` upright on the table at ``xy`` (m) turned by ``yaw`` (rad); return its id."""
        xy = np.asarray(xy, dtype=float)
        if xy.shape != (2,) or not np.all(np.isfinite(xy)):
            raise ValueError(f"xy must be two finite coordinates in m, got {xy!r}")
        bid = self.add(obj, translation([xy[0], xy[1], 0.0]) @ rotation_about_z(yaw))
        if settle:
            self.settle()
        return bid

    def remove(self, body_id: int) -> None:
        """Remove object ``body_id`` from the world."""
        if body_id not in self.objects:
            raise ValueError(f"body_id {body_id!r} is not an object of this world")
        self._p.removeBody(body_id, physicsClientId=self.client)
        del self.objects[body_id]

    def clear(self) -> None:
        """Remove every object (the table stays)."""
        for bid in list(self.objects):
            self.remove(bid)

    def drop_clutter(self, objects, seed: int = 0, region=(0.25, 0.25), height=(0.03, 0.10),
                     max_steps: int = 4000) -> list[int]:
        """Drop ``objects`` one by one from random poses over ``region`` and let them settle.

        Each object gets a uniformly random orientation and a position with x,
        y uniform in +-region/2 (m) and its lowest point ``height`` (m,
        uniform range) above the top of the heap so far (so it never starts
        inside another object); after each drop the world is stepped
        for 60 steps (0.25 s), and at the end :meth:`settle` runs with
        ``max_steps``. While the heap settles the objects' linear and angular
        damping are raised to :data:`SETTLE_DAMPING` (then reset to pybullet's
        default), which stops long rolls and the contact jitter of objects
        wedged into each other. Objects that fall off the table are removed. Returns the
        ids of the objects left on the table, in dropping order.
        """
        objs = list(objects)
        if not all(isinstance(o, NovelObject) for o in objs):
            raise TypeError("objects must be NovelObject instances")
        reg = np.asarray(region, dtype=float)
        if reg.shape != (2,) or not np.all(reg > 0):
            raise ValueError(f"region must be two positive lengths in m, got {region!r}")
        h = np.asarray(height, dtype=float)
        if h.shape != (2,):
            raise ValueError(f"height must be a range (lo, hi) in m, got {height!r}")
        lo, hi = float(h[0]), float(h[1])
        if not 0 <= lo <= hi:
            raise ValueError(f"height must be a range 0 <= lo <= hi in m, got {height!r}")
        rng = np.random.default_rng(seed)
        ids = []
        for obj in objs:
            R = random_rotation(rng)
            xy = (rng.uniform(-0.5, 0.5, size=2) * reg)
            top = max([self._p.getAABB(b, physicsClientId=self.client)[1][2] for b in ids], default=0.0)
            z = max(top, 0.0) + rng.uniform(lo, hi) - (obj.mesh.vertices @ R.T)[:, 2].min()
            T = np.eye(4)
            T[:3, :3], T[:3, 3] = R, [xy[0], xy[1], z]
            ids.append(self.add(obj, T))
            self._damping(ids, SETTLE_DAMPING)
            self.step(60)
        self.settle(max_steps)
        self._damping(ids, DEFAULT_DAMPING)
        for bid in list(ids):
            if self.object_pose(bid)[2, 3] < FELL_OFF_Z:
                self.remove(bid)
                ids.remove(bid)
        return ids

    def _damping(self, ids, value: float) -> None:
        for bid in ids:
            self._p.changeDynamics(bid, -1, linearDamping=value, angularDamping=value,
                                   physicsClientId=self.client)

    # -- physics ------------------------------------------------------------
    def step(self, n: int = 1) -> None:
        """Advance the simulation ``n`` steps of ``time_step`` s."""
        for _ in range(int(n)):
            self._p.stepSimulation(physicsClientId=self.client)

    def settle(self, max_steps: int = 2000, lin_tol: float = 5e-3, ang_tol: float = 5e-2,
               calm_steps: int = 20) -> int:
        """Step until all objects are at rest; return the number of steps taken.

        At rest means linear speed < ``lin_tol`` (m/s) and angular speed <
        ``ang_tol`` (rad/s) for every object during ``calm_steps`` consecutive
        steps. Stops after ``max_steps`` regardless (then some may still move;
        check :meth:`at_rest`).
        """
        calm = 0
        for k in range(int(max_steps)):
            self.step()
            calm = calm + 1 if self.at_rest(lin_tol, ang_tol) else 0
            if calm >= calm_steps:
                return k + 1
        return int(max_steps)

    def at_rest(self, lin_tol: float = 5e-3, ang_tol: float = 5e-2) -> bool:
        """True when every object moves slower than ``lin_tol`` m/s and ``ang_tol`` rad/s.

        Objects that fell off the table (centre of mass below z = -5 cm) are
        ignored: they fall forever and would otherwise never be at rest.
        """
        for bid in self.objects:
            if self._p.getBasePositionAndOrientation(bid, physicsClientId=self.client)[0][2] < FELL_OFF_Z:
                continue
            v, w = self._p.getBaseVelocity(bid, physicsClientId=self.client)
            if np.linalg.norm(v) >= lin_tol or np.linalg.norm(w) >= ang_tol:
                return False
        return True

    # -- state --------------------------------------------------------------
    def _com_in_object(self, body_id: int) -> np.ndarray:
        try:
            info = self._p.getDynamicsInfo(body_id, -1, physicsClientId=self.client)
        except self._p.error:
            raise ValueError(f"body_id {body_id!r} is not a body of this world") from None
        return pose_from_pybullet(info[3], info[4])

    def object_pose(self, body_id: int) -> np.ndarray:
        """4x4 pose (object frame to world) of body ``body_id``.

        pybullet reports the pose of the centre-of-mass frame; this converts it
        back to the object (URDF link) frame used everywhere in pptutor.
        """
        com = self._com_in_object(body_id)
        pos, quat = self._p.getBasePositionAndOrientation(body_id, physicsClientId=self.client)
        return pose_from_pybullet(pos, quat) @ invert_pose(com)

    def object_poses(self) -> dict[int, np.ndarray]:
        """{body id: 4x4 pose} of every object."""
        return {bid: self.object_pose(bid) for bid in self.objects}

    def full_view_clouds(self, n_points: int = 2000, seed: int = 0) -> dict[int, tuple[np.ndarray, np.ndarray]]:
        """{body id: (points (n, 3), outward normals (n, 3))} sampled from each object's mesh, world frame.

        The complete surface, seen or not: ground truth for labels (Sec. 4.2.1).
        """
        return {bid: full_view_cloud(obj, self.object_pose(bid), n_points, seed + k)
                for k, (bid, obj) in enumerate(self.objects.items())}

    def set_object_pose(self, body_id: int, pose) -> None:
        """Teleport body ``body_id`` to 4x4 ``pose`` and zero its velocity."""
        pos, quat = pose_to_pybullet(check_pose(pose, "pose") @ self._com_in_object(body_id))
        self._p.resetBasePositionAndOrientation(body_id, pos, quat, physicsClientId=self.client)
        self._p.resetBaseVelocity(body_id, [0, 0, 0], [0, 0, 0], physicsClientId=self.client)
