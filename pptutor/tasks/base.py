"""Tabletop tasks: a scene, a robot, sensors, rewards and a judge (Gualtieri 2021, Def. 2.1, Sec. 4.3, 5.3).

A task owns one move-binary-effect system (Def. 2.1): a pybullet table
with objects from :mod:`pptutor.objects`, a UR5 with a parallel-jaw gripper
standing at its back edge (:data:`ROBOT_BASE`), and two depth cameras 90
degrees apart (Sec. 4.2.1). Subclasses say what the scene holds and what
counts as success; this class does the rest:

* :meth:`TabletopTask.reset` builds a fresh world for a seed (same seed,
  same scene, bit for bit) and lets it settle;
* :meth:`TabletopTask.observe` renders the depth images, with the
  renderer's ground-truth segmentation and the effector status;
* :meth:`TabletopTask.execute_grasp` / :meth:`TabletopTask.execute_place`
  play planned arm motions under physics and record an
  :class:`~pptutor.tasks.outcome.Event` judged by the subclass rules;
* :meth:`TabletopTask.move_effect` is the action of Def. 2.1 (hand pose plus
  close or open): it plans the arm motion itself, against the true object
  shapes (the controller of a move-effect system moves the hand where it is
  told when a collision-free motion exists, Def. 2.1's assumptions), and
  executes it;
* :meth:`TabletopTask.judge` reports Table 4.2's rows for the episode.

Subclasses implement :meth:`~TabletopTask.layout` (objects, poses and
roles for a seed), :meth:`~TabletopTask.on_target` (the goal test for one
object on one target) and may refine :meth:`~TabletopTask.grasp_allowed`
and :meth:`~TabletopTask.upright`. Roles: ``"mover"`` (objects to place),
``"target"`` (where they go), ``"distractor"`` (anything else).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pptutor.checks import accepts, boolean, check_fields, finite_array, finite_float, generator, instance, integer, \
    one_of, positive_float, positive_int, sequence
from pptutor.checks import seed as check_seed
from pptutor.geometry.transforms import check_pose, invert_pose, translation
from pptutor.objects.categories import CATEGORIES as CATEGORY_NAMES, SPLITS, NovelObject, make_object, split_seeds
from pptutor.planning.pick_place import GraspMotion, PlaceMotion
from pptutor.sim.camera import (CameraIntrinsics, DepthCamera, DepthImage, add_depth_noise, render,
                                two_view_cameras)
from pptutor.sim.tabletop import FELL_OFF_Z, Tabletop, random_rotation
from pptutor.sim.ur5 import HOME_Q, UR5
from pptutor.tasks.controller import ArmController
from pptutor.tasks.execution import Executor
from pptutor.tasks.outcome import Event, Outcome, judge_events

ROBOT_BASE = translation([-0.45, 0.0, 0.0])   #: the arm stands at the table's back edge (m)
MAX_TILT_DEG = 20.0     #: upright means the object's axis within this angle of vertical (Sec. 4.2.1)
SETTLE_STEPS = 480      #: simulation steps (2 s) allowed for a released object to come to rest
GRASP_FORCE = 40.0      #: N per pad when closing
ROLES = ("mover", "target", "distractor")   #: roles of a :class:`SceneObject`
MAX_SPOT_TRIES = 100_000  #: most redraws :func:`sample_spots` may make per spot


def tabletop_cameras(width: int = 320, height: int = 240, fov_y_deg: float = 50.0) -> list[DepthCamera]:
    """The two sensors of every task: 90 degrees apart, 50 degrees above the table, 0.75 m from the work area."""
    width, height = positive_int("width", width, 4096), positive_int("height", height, 4096)
    fov_y_deg = finite_float("fov_y_deg", fov_y_deg, 0.0, 180.0, open_low=True, open_high=True)
    return two_view_cameras(target=(0.05, 0.0, 0.05), distance=0.75, elevation=np.radians(50),
                            azimuth=-np.pi / 4, intrinsics=CameraIntrinsics.from_fov(width, height, fov_y_deg))


def sample_spots(rng: np.random.Generator, separations, base_xy=ROBOT_BASE[:2, 3],
                 radius=(0.40, 0.58), angle=(-0.8, 0.8), tries: int = 100) -> list[np.ndarray]:
    """Table positions (2,) in reach of the arm, one per entry of ``separations`` (m).

    Each position is drawn at a distance ``radius`` (m) and bearing ``angle``
    (rad) from the arm's base and redrawn (at most ``tries`` times) until it
    keeps its separation from all earlier ones.
    """
    generator("rng", rng)
    separations = [finite_float(f"separations[{i}]", d, 0.0)
                   for i, d in enumerate(sequence("separations", separations))]
    base_xy = finite_array("base_xy", base_xy, (2,))
    radius = _interval("radius", radius, 0.0)
    angle = _interval("angle", angle)
    tries = positive_int("tries", tries, MAX_SPOT_TRIES)

    def spot() -> np.ndarray:
        r, ang = rng.uniform(*radius), rng.uniform(*angle)
        return base_xy + r * np.array([np.cos(ang), np.sin(ang)])

    spots: list[np.ndarray] = []
    for sep in separations:
        p = spot()
        for _ in range(tries):  # bounded rejection sampling
            if all(np.linalg.norm(p - q) >= sep for q in spots):
                break
            p = spot()
        spots.append(p)
    return spots


def _interval(name: str, value, low: float | None = None) -> tuple[float, float]:
    """A (low, high) pair of finite floats with low <= high (and both >= ``low`` when given)."""
    pair = finite_array(name, value, (2,))
    if pair[0] > pair[1] or (low is not None and pair[0] < low):
        raise ValueError(f"{name} must be a (low, high) pair with {'' if low is None else f'{low:g} <= '}"
                         f"low <= high, got {tuple(pair)}")
    return float(pair[0]), float(pair[1])


def resting_pose(obj: NovelObject, xy, R: np.ndarray, lift: float = 0.002) -> np.ndarray:
    """Pose turning ``obj`` by rotation ``R`` (4x4) with its lowest point ``lift`` m above the table at ``xy``."""
    instance("obj", obj, NovelObject)
    xy = finite_array("xy", xy, (None,))
    if len(xy) not in (2, 3):
        raise ValueError(f"xy must hold a table position (x, y) in m, got shape {xy.shape}")
    R = check_pose(R, "R")
    lift = finite_float("lift", lift)
    z = -(obj.mesh.vertices @ R[:3, :3].T)[:, 2].min() + lift
    return translation([xy[0], xy[1], z]) @ R


@dataclass
class SceneObject:
    """One object of an episode: ``name`` ("bottle_0"), ``role``, the object, its start pose, its body id."""

    name: str
    role: str
    obj: NovelObject
    pose: np.ndarray
    body: int = -1

    def __post_init__(self) -> None:
        check_fields(self, skip=("pose",))
        one_of("role", self.role, ROLES)
        check_pose(self.pose, "pose")
        integer("body", self.body, -1, 2**31 - 1)   # a pybullet id (int32), -1 before loading


@accepts("a count in a seed formula; no work grows with it", per_episode="huge")
def object_seed(split: str, episode_seed: int, k: int, per_episode: int) -> int:
    """Seed of the ``k``-th of ``per_episode`` objects of one category in episode ``episode_seed``."""
    one_of("split", split, SPLITS)
    per_episode = positive_int("per_episode", per_episode)
    k = integer("k", k, 0, per_episode - 1)
    episode_seed = check_seed("episode_seed", episode_seed)
    n = len(SPLITS[split])
    return split_seeds(split, 1, start=(episode_seed * per_episode + k) % n)[0]


def random_movers(rng: np.random.Generator, split: str, episode_seed: int, spots, categories) -> list["SceneObject"]:
    """One "mover" per spot: a random category of ``categories`` (names may repeat, to weight them),
    a uniformly random orientation, resting on the table at the spot (xy, m); named ``block_0``, ...

    Draws the categories, then the rotations, from ``rng`` (canonical placement and bin packing).
    """
    generator("rng", rng)
    one_of("split", split, SPLITS)
    episode_seed = check_seed("episode_seed", episode_seed)
    spots = finite_array("spots", spots, (None, 2), min_rows=1)
    categories = [one_of(f"categories[{i}]", c, CATEGORY_NAMES) for i, c in enumerate(sequence("categories", categories, 1))]
    n = len(spots)
    cats = [categories[int(c)] for c in rng.integers(0, len(categories), n)]
    rotations = [random_rotation(rng) for _ in range(n)]
    count: dict[str, int] = {}
    movers = []
    for k, (cat, xy, R) in enumerate(zip(cats, spots, rotations)):
        count[cat] = count.get(cat, 0) + 1
        obj = make_object(cat, object_seed(split, episode_seed, k, n))
        T = np.eye(4)
        T[:3, :3] = R
        movers.append(SceneObject(f"{cat}_{count[cat] - 1}", "mover", obj, resting_pose(obj, xy, T, lift=0.004)))
    return movers


class TabletopTask:
    """Base class of the tabletop tasks (see the module docstring).

    ``split``: objects from the "train" or "test" seeds of :mod:`pptutor.objects`;
    ``t_max``: move-effect actions per episode; ``force``: squeeze per pad (N);
    ``depth_noise``: sensor noise std at 1 m (m); ``image_size``: (width, height) px;
    ``record``: keep a filmstrip and a replay of the arm's motions.
    """

    name = "tabletop"
    categories: tuple[str, ...] = ()     # category vocabulary of the observations
    max_objects = 8                       # object slots in an observation
    default_t_max = 2
    target_capacity: int | None = 1       # movers one target can hold (None: any number)
    grasp_reward = 1.0                    # for grasping an unplaced mover (Sec. 5.3.2, 5.3.3); 0 where grasps earn nothing

    def __init__(self, *, split: str = "test", t_max: int | None = None, force: float = GRASP_FORCE,
                 depth_noise: float = 0.001, image_size=(320, 240), record: bool = False) -> None:
        self.split = one_of("split", split, ("train", "test"))
        self.t_max = positive_int("t_max", self.default_t_max if t_max is None else t_max, 100)
        self.force = positive_float("force", force)
        self.depth_noise = finite_float("depth_noise", depth_noise, 0.0, 0.05)
        size = sequence("image_size", image_size)
        if len(size) != 2:
            raise ValueError(f"image_size must be (width, height) in px, got {len(size)} items")
        w, h = size
        self.cameras = tabletop_cameras(positive_int("image_size[0]", w, 2048), positive_int("image_size[1]", h, 2048))
        self.recording = boolean("record", record)
        self.robot_base = ROBOT_BASE.copy()
        self.world: Tabletop | None = None
        self.objects: list[SceneObject] = []

    # -- what a subclass says ---------------------------------------------------------------------
    def layout(self, seed: int) -> tuple[list[SceneObject], int]:
        """The objects of episode ``seed`` (loaded in this order) and the seed of its sensor noise."""
        raise NotImplementedError

    def on_target(self, body: int, target: int, T: np.ndarray) -> tuple[bool, dict]:
        """Goal test: is mover ``body``, resting at pose ``T``, placed on ``target``? (and measurements)."""
        raise NotImplementedError

    def grasp_allowed(self, body: int, T_grasp_in_obj: np.ndarray) -> bool:
        """Whether a grasp at ``T_grasp_in_obj`` (TCP in the object frame) can serve a goal place."""
        return True

    def upright(self, body: int, T: np.ndarray) -> float:
        """Angle (deg) between the object's up axis (its z) at pose ``T`` and vertical."""
        return float(np.degrees(np.arccos(np.clip(T[2, 2], -1.0, 1.0))))

    def goal_reached(self) -> bool:
        """Every mover placed, or every target taken."""
        return len(self.placed) >= min(len(self.movers), len(self.targets))

    # -- the episode ------------------------------------------------------------------------------
    def reset(self, seed: int) -> None:
        """Build the scene of ``seed`` in a fresh physics world with the arm at home, and let it settle."""
        seed = check_seed("seed", seed)
        self.close()
        self.seed = seed
        objects, noise_seed = self.layout(seed)
        if len(objects) > self.max_objects:
            raise ValueError(f"{self.name} holds at most {self.max_objects} objects, layout gave {len(objects)}")
        self.world = Tabletop()
        self.robot = UR5(self.world.client, self.robot_base)
        self.robot.hold(HOME_Q)
        for o in objects:
            o.body = self.world.add(o.obj, o.pose)
        self.objects = objects
        self.world.settle(max_steps=1500)
        self.by_body = {o.body: o for o in objects}
        self.movers = [o.body for o in objects if o.role == "mover"]
        self.targets = [o.body for o in objects if o.role == "target"]
        self.placed: dict[int, int] = {}          # mover body -> target body
        self.held: int | None = None
        self.grasp_in_object: np.ndarray | None = None   # TCP pose in the held object's frame
        self.events: list[Event] = []
        self.sensor_rng = np.random.default_rng(noise_seed)
        self.plan_rng = np.random.default_rng([seed, 2])
        self.executor = Executor(self.world, self.robot, record=self.recording, names={o.body: o.name for o in objects})
        self.executor.snapshot("scene")
        self._controller = None

    def close(self) -> None:
        """Release the physics (and planning) clients."""
        if getattr(self, "_controller", None) is not None:
            self._controller.close()
            self._controller = None
        if self.world is not None:
            self.world.close()
            self.world = None

    @property
    def t(self) -> int:
        """Move-effect actions taken so far."""
        return len(self.events)

    def category_code(self, body: int) -> int:
        return self.categories.index(self.by_body[body].obj.category)

    # -- sensing ----------------------------------------------------------------------------------
    def render_views(self) -> list[DepthImage]:
        """One noisy depth image per camera (noise from the episode's sensor generator)."""
        out = []
        for cam in self.cameras:
            img = render(self.world.client, cam)
            if self.depth_noise > 0:
                img = DepthImage(add_depth_noise(img.depth, self.sensor_rng, self.depth_noise), img.segmentation)
            out.append(img)
        return out

    def observe(self) -> dict:
        """Depth images (m, 0 = no return), instance slots per pixel (-2 robot, -1 table or nothing),
        each slot's category code (-1 unused), camera poses and intrinsics, effector status, step."""
        views = self.render_views()
        slot = {o.body: k for k, o in enumerate(self.objects)}
        seg = np.full((len(views),) + views[0].depth.shape, -1, dtype=np.int64)
        for v, img in enumerate(views):
            for body, k in slot.items():
                seg[v][img.segmentation == body] = k
            seg[v][img.segmentation == self.robot.body] = -2
        cats = np.full(self.max_objects, -1, dtype=np.int64)
        cats[:len(self.objects)] = [self.category_code(o.body) for o in self.objects]
        K = [[c.intrinsics.fx, c.intrinsics.fy, c.intrinsics.cx, c.intrinsics.cy] for c in self.cameras]
        return {"depth": np.stack([np.nan_to_num(img.depth, nan=0.0) for img in views]),
                "segmentation": seg, "categories": cats,
                "camera_poses": np.stack([c.pose for c in self.cameras]),
                "intrinsics": np.asarray(K, float),
                "holding": int(self.held is not None), "t": int(min(self.t, self.t_max))}

    # -- executing and judging --------------------------------------------------------------------
    def execute_grasp(self, motion: GraspMotion, body: int | None = None) -> Event:
        """Play ``motion`` (close on ``body``, or on whatever lies between the pads) and judge the grasp.

        Reward (Sec. 5.3.2, 5.3.3): +1 for grasping an unplaced mover where a
        goal place is possible, -1 for grasping a placed one, 0 otherwise.
        """
        cause, held = self.executor.pick(motion, body, self.force)
        if cause is not None:
            return self.record(Event(self.t, "grasp", False, 0.0, cause, body))
        self.held = held
        T_tcp = self.robot.tcp_from_tool(self.robot.tool_pose())      # hand and object were lifted together
        local = invert_pose(self.world.object_pose(held)) @ T_tcp
        self.grasp_in_object = local
        if held in self.placed:
            del self.placed[held]
            return self.record(Event(self.t, "grasp", True, -1.0, "grasped a placed object", held))
        if held in self.movers and not self.grasp_allowed(held, local):
            return self.record(Event(self.t, "grasp", True, 0.0, "grasp too low", held))
        return self.record(Event(self.t, "grasp", True, self.grasp_reward if held in self.movers else 0.0, None, held))

    def execute_place(self, motion: PlaceMotion) -> Event:
        """Play ``motion`` with the held object, let the scene settle, and judge where the object ended."""
        body = self.held
        if body is None:
            raise RuntimeError("execute_place needs an object in the hand; grasp one first")
        cause, released = self.executor.place(motion, body)
        self.executor.settle(SETTLE_STEPS)
        self.executor.snapshot("final")
        if cause is None and self.robot.gripper.contacts(body):
            cause = "not released"
        if cause != "not released":
            self.held = None
        T = self.world.object_pose(body)
        aimed = self._aimed_target(body, motion.tcp @ invert_pose(self.grasp_in_object))
        details = {"tilt_deg": self.upright(body, T)}
        if body in self.movers and cause is None:
            for target in self.targets:
                if target == body or self._full(target):
                    continue
                ok, info = self.on_target(body, target, T)
                if target == aimed or ok:
                    details.update(info)
                if ok:
                    self.placed[body] = target
                    return self.record(Event(self.t, "place", True, 1.0, None, body, details))
        if cause is None and T[2, 3] < FELL_OFF_Z:
            cause = "fell off the table"
        if aimed is None:
            return self.record(Event(self.t, "temporary place", cause is None, 0.0, cause, body, details))
        if cause is None:
            cause = self._place_failure(body, released, T)
        return self.record(Event(self.t, "place", False, 0.0, cause, body, details))

    def _full(self, target: int) -> bool:
        """Whether ``target`` holds as many movers as it can."""
        cap = self.target_capacity
        return cap is not None and sum(t == target for t in self.placed.values()) >= cap

    def z_range(self, body: int, T: np.ndarray) -> tuple[float, float]:
        """Lowest and highest z (m) of object ``body``'s mesh at pose ``T``."""
        z = self.by_body[body].obj.mesh.vertices @ T[2, :3] + T[2, 3]
        return float(z.min()), float(z.max())

    def _aimed_target(self, body: int, T_obj: np.ndarray) -> int | None:
        """The target under the object's centre of mass at pose ``T_obj`` (within 2 cm of its rim), if any."""
        com = T_obj[:3, :3] @ self.by_body[body].obj.center_of_mass + T_obj[:3, 3]
        for target in self.targets:
            if target == body:
                continue
            T_t = self.world.object_pose(target)
            ext = self.by_body[target].obj.extents
            if np.linalg.norm(com[:2] - T_t[:2, 3]) <= 0.5 * max(ext[0], ext[1]) + 0.02:
                return target
        return None

    def _place_failure(self, body: int, released: np.ndarray, T: np.ndarray) -> str:
        """Table 4.2's error types: how the object was let go and how it ended."""
        at_release, now = self.upright(body, released), self.upright(body, T)
        if at_release > 120:
            return "upside down"
        if at_release > MAX_TILT_DEG:
            return "sideways"
        if now > 60:
            return "fell over"
        if now > MAX_TILT_DEG:
            return "tilted"
        return "missed target"

    def record(self, event: Event) -> Event:
        """Append ``event`` to the episode's history and return it."""
        self.events.append(event)
        return event

    def noop_event(self, cause: str) -> Event:
        """An action that moved nothing (the planner found no motion, or open/close made no sense)."""
        return Event(self.t, "no-op", False, 0.0, cause, self.held)

    def judge(self) -> Outcome:
        """Table 4.2's rows for the episode so far (:func:`pptutor.tasks.outcome.judge_events`)."""
        return judge_events(self.events, len(self.placed), self.goal_reached(), self.t_max)

    # -- the move-effect action of Def. 2.1 -------------------------------------------------------
    def move_effect(self, T_tcp, close: bool) -> Event:
        """Move the hand's grasp centre to 4x4 ``T_tcp`` and close (``close=True``) or open it.

        Closing with an object in the hand or opening an empty hand changes
        nothing (a "no-op" event). When no collision-free motion exists the
        arm stays where it is ("no-op" with the planner's cause).
        """
        T_tcp = check_pose(T_tcp, "T_tcp")
        close = boolean("close", close)
        if close and self.held is not None:
            return self.record(self.noop_event("already holding"))
        if not close and self.held is None:
            return self.record(self.noop_event("hand empty"))
        if self._controller is None:
            self._controller = ArmController(self)
        return self._controller.grasp(T_tcp) if close else self._controller.release(T_tcp)
