"""Scenes of the descriptor-based MDP experiments: objects, their starting poses, the two-view cloud (Sec. 4.2.1).

Gualtieri 2021, Sec. 4.2.1 defines three scenarios, each for bottles and mugs
(procedural objects of :mod:`pptutor.objects` here, train split for learning,
test split for evaluation):

* *two-step isolation*: one object in a random pose on the table; one pick,
  then one place (``t_max = 2``);
* *two-step clutter*: seven objects of one category dumped on the table
  (:meth:`pptutor.sim.tabletop.Tabletop.drop_clutter`), same two steps;
* *multi-step isolation* (mugs only): up to ten actions, temporary places on
  the table allowed, the goal is upright inside a box.

A single object starts in one of six poses as the original scripts did
(upright, upside down or lying on one of four sides, then a random turn
about the vertical), resting on the table; pybullet settles it briefly so
that the pose is physical. Each scene is seen as in Sec. 4.2.1: two depth
cameras 45 degrees above the table and 90 degrees apart, registered into one
cloud with the table removed (as the dissertation did for every method),
normals estimated toward each point's camera.

A :class:`SensedScene` keeps the ground truth that the effect simulator
(:mod:`pptutor.envs.effect_simulator`) needs and the robot never sees: each
object's pose, a complete surface cloud with outward normals, and the
vertices of its convex hull (object frame, m).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pptutor.checks import boolean, check_fields, finite_array, generator, instance, int_array, integer, one_of, \
    positive_int, sequence, unit_rows
from pptutor.checks import seed as check_seed
from pptutor.geometry.pointcloud import estimate_normals
from pptutor.geometry.transforms import apply_pose, check_poses, rotation_about_x, rotation_about_z, translation
from pptutor.objects.categories import CATEGORIES, NovelObject, make_object, split_seeds
from pptutor.objects.sampling import full_view_cloud
from pptutor.sim.camera import capture, two_view_cameras
from pptutor.sim.tabletop import Tabletop

__all__ = ["Scenario", "SCENARIOS", "SensedScene", "TRAIN_OBJECTS", "scenario", "draw_objects",
           "isolated_pose", "settled_layout", "make_scene", "sense_objects", "ground_truth_scene", "hull_vertices"]

#: training objects per category (the dissertation's 75 % of 73 bottles / 75 mugs is about 55)
TRAIN_OBJECTS = 55
#: complete-surface samples per object for the simulator's grasp checks
SURFACE_POINTS = 3000
#: where the cameras look (m); objects start around the table centre
VIEW_TARGET = (0.0, 0.0, 0.05)
CLUTTER_REGION = (0.30, 0.30)       # m, x and y range of the dumped heap
MAX_SCENE_OBJECTS = 64              #: most objects one scenario may drop on the table
MAX_T_MAX = 100                     #: most actions per episode a scenario may allow
MAX_K_NORMALS = 200                 #: most neighbours per point for the normal estimate
GOALS = ("table", "box")            #: goals of a :class:`Scenario`
SPLIT_NAMES = ("train", "test")
POSE_ATOL = 1e-4                    #: rigidity tolerance of the simulator's object poses


@dataclass(frozen=True)
class Scenario:
    """One experimental scenario of Sec. 4.2.1: category, object count, horizon and goal (``table`` or ``box``)."""

    name: str
    category: str
    n_objects: int
    t_max: int
    goal: str

    def __post_init__(self) -> None:
        check_fields(self)
        one_of("category", self.category, CATEGORIES)
        positive_int("n_objects", self.n_objects, MAX_SCENE_OBJECTS)
        positive_int("t_max", self.t_max, MAX_T_MAX)
        one_of("goal", self.goal, GOALS)

    @property
    def multistep(self) -> bool:
        """True when temporary (non-goal) places are allowed."""
        return self.t_max > 2


SCENARIOS: dict[str, Scenario] = {s.name: s for s in (
    Scenario("bottles-isolation", "bottle", 1, 2, "table"),
    Scenario("bottles-clutter", "bottle", 7, 2, "table"),
    Scenario("mugs-isolation", "mug", 1, 2, "table"),
    Scenario("mugs-clutter", "mug", 7, 2, "table"),
    Scenario("mugs-multistep", "mug", 1, 10, "box"),
)}


def scenario(name) -> Scenario:
    """The :class:`Scenario` called ``name`` (a key of :data:`SCENARIOS`), or the Scenario itself."""
    return _spec("name", name)


def _spec(param: str, value) -> Scenario:
    if isinstance(value, Scenario):
        return value
    return SCENARIOS[one_of(param, value, tuple(SCENARIOS))]


@dataclass(eq=False)
class SensedScene:
    """What the robot sees (``points``, ``normals``, ``viewpoints``) and the ground truth behind it.

    ``object_index`` (N,) says which entry of ``objects`` each point lies on;
    ``poses`` (K, 4, 4) are object-to-world; ``surfaces`` are complete
    (points, outward normals) per object in the world frame.
    """

    scenario: Scenario
    seed: int
    split: str
    objects: list[NovelObject]
    poses: np.ndarray
    points: np.ndarray
    normals: np.ndarray
    viewpoints: np.ndarray
    object_index: np.ndarray
    surfaces: list[tuple[np.ndarray, np.ndarray]]

    def __post_init__(self) -> None:
        check_fields(self, skip=("objects", "poses", "surfaces"))
        check_seed("seed", self.seed)
        one_of("split", self.split, SPLIT_NAMES)
        k = len(sequence("objects", self.objects, of=NovelObject))
        poses = check_poses(self.poses, "poses", POSE_ATOL)
        if poses.shape != (k, 4, 4):
            raise ValueError(f"poses must be ({k}, 4, 4), one per entry of objects, got {poses.shape}")
        n = len(finite_array("points", self.points, (None, 3)))
        for name in ("normals", "viewpoints"):
            if finite_array(name, getattr(self, name), (None, 3)).shape[0] != n:
                raise ValueError(f"{name} must have one row per row of points ({n}), "
                                 f"got {np.shape(getattr(self, name))}")
        if n >= 3:
            unit_rows("normals", self.normals)
        int_array("object_index", self.object_index, (n,), 0, k - 1 if k else None)
        surfaces = sequence("surfaces", self.surfaces)
        if len(surfaces) != k:
            raise ValueError(f"surfaces must hold one (points, normals) pair per entry of objects ({k}), "
                             f"got {len(surfaces)}")
        for i, pair in enumerate(surfaces):
            pair = sequence(f"surfaces[{i}]", pair)
            if len(pair) != 2:
                raise ValueError(f"surfaces[{i}] must be a (points, normals) pair, got {len(pair)} items")
            pts = finite_array(f"surfaces[{i}] points", pair[0], (None, 3))
            finite_array(f"surfaces[{i}] normals", pair[1], pts.shape)

    def __len__(self) -> int:
        return len(self.points)


_HULLS: dict[str, np.ndarray] = {}
_OBJECTS: dict[tuple[str, int], NovelObject] = {}


def _object(category: str, seed: int) -> NovelObject:
    key = (category, int(seed))
    if key not in _OBJECTS:
        if len(_OBJECTS) > 512:
            _OBJECTS.clear()
        _OBJECTS[key] = make_object(category, int(seed))
    return _OBJECTS[key]


def hull_vertices(obj: NovelObject) -> np.ndarray:
    """(V, 3) vertices of the convex hull of ``obj``'s mesh in its object frame (m), cached by name."""
    instance("obj", obj, NovelObject)
    if obj.name not in _HULLS:
        _HULLS[obj.name] = np.asarray(obj.mesh.convex_hull.vertices, dtype=float)
    return _HULLS[obj.name]


def draw_objects(spec: Scenario, split: str, rng: np.random.Generator) -> list[NovelObject]:
    """The scenario's objects: from the first :data:`TRAIN_OBJECTS` train seeds, or any test seed."""
    instance("spec", spec, Scenario)
    one_of("split", split, SPLIT_NAMES)
    generator("rng", rng)
    n_pool = TRAIN_OBJECTS if split == "train" else len(range(100_000))
    picks = rng.integers(n_pool, size=spec.n_objects)
    return [_object(spec.category, split_seeds(split, 1, start=int(k))[0]) for k in picks]


def isolated_pose(obj: NovelObject, rng: np.random.Generator, xy=(0.0, 0.0)) -> np.ndarray:
    """One of six resting orientations (upright, upside down, four sides), a random yaw, lowest point at z = 0."""
    instance("obj", obj, NovelObject)
    generator("rng", rng)
    xy = finite_array("xy", xy, (2,))
    k = int(rng.integers(6))
    if k == 0:
        R = np.eye(4)
    elif k == 1:
        R = rotation_about_x(np.pi)
    else:
        R = rotation_about_z(np.pi / 2 * (k - 2)) @ rotation_about_x(np.pi / 2)   # on a side, roll by k
    T = rotation_about_z(float(rng.uniform(0, 2 * np.pi))) @ R
    z = -apply_pose(T, hull_vertices(obj))[:, 2].min()
    return translation([xy[0], xy[1], z + 1e-4]) @ T


def sense_objects(spec: Scenario, objects: list[NovelObject], poses, seed: int, split: str,
                  settle: bool = False, k_normals: int = 20) -> SensedScene:
    """Put ``objects`` at ``poses`` on a fresh pybullet table, optionally settle, and sense the two-view cloud.

    The camera pair's azimuth comes from ``seed``; normals use the ``k_normals``
    nearest neighbours and face the camera that saw each point.
    """
    spec = _spec("spec", spec)
    objects, poses = _objects_and_poses(objects, poses)
    rng = np.random.default_rng([check_seed("seed", seed), 45])
    one_of("split", split, SPLIT_NAMES)
    settle = boolean("settle", settle)
    integer("k_normals", k_normals, 3, MAX_K_NORMALS)
    with Tabletop() as world:
        ids = [world.add(o, T) for o, T in zip(objects, poses)]
        if settle:
            world.settle(max_steps=600)
        final = np.array([world.object_pose(b) for b in ids]).reshape(-1, 4, 4)
        cams = two_view_cameras(target=VIEW_TARGET, distance=0.6, azimuth=float(rng.uniform(0, 2 * np.pi)))
        cloud = capture(world.client, cams, table_id=world.table_id)
    return _scene(spec, seed, split, list(objects), final, cloud, ids, k_normals)


def _objects_and_poses(objects, poses) -> tuple[list[NovelObject], np.ndarray]:
    objects = sequence("objects", objects, of=NovelObject)
    poses = check_poses(poses, "poses", POSE_ATOL)
    if poses.ndim != 3 or len(poses) != len(objects):
        raise ValueError(f"poses must be ({len(objects)}, 4, 4), one per entry of objects, got {poses.shape}")
    return objects, poses


def _scene(spec, seed, split, objects, poses, cloud, ids, k_normals) -> SensedScene:
    index = np.full(len(cloud), -1, dtype=np.int64)
    for k, b in enumerate(ids):
        index[cloud.object_ids == b] = k
    keep = index >= 0
    return ground_truth_scene(spec, seed, split, objects, poses, cloud.points[keep], cloud.viewpoints[keep],
                              index[keep], k_normals)


def ground_truth_scene(name, seed: int, split: str, objects: list[NovelObject], poses, points, viewpoints,
                       object_index, k_normals: int = 20) -> SensedScene:
    """A :class:`SensedScene` from a cloud seen elsewhere (e.g. a UR5 task's cameras) and the true object poses.

    Normals of ``points`` (N, 3) are estimated toward ``viewpoints``; the
    complete surfaces are sampled at ``poses``.
    """
    spec = _spec("name", name)
    seed = check_seed("seed", seed)
    one_of("split", split, SPLIT_NAMES)
    objects, poses = _objects_and_poses(objects, poses)
    pts = finite_array("points", points, (None, 3))
    views = finite_array("viewpoints", viewpoints, (None, 3))
    if len(views) != len(pts):
        raise ValueError(f"viewpoints must have one row per row of points ({len(pts)}), got {views.shape}")
    object_index = int_array("object_index", object_index, (len(pts),), 0, len(objects) - 1 if objects else None)
    k_normals = integer("k_normals", k_normals, 3, MAX_K_NORMALS)
    normals = (estimate_normals(pts, k=min(k_normals, len(pts)), viewpoint=views)
               if len(pts) >= 3 else np.zeros_like(pts))
    surfaces = [full_view_cloud(o, T, n_points=SURFACE_POINTS, seed=int(seed) * 7 + k)
                for k, (o, T) in enumerate(zip(objects, poses))]
    return SensedScene(spec, int(seed), split, list(objects), poses, pts, normals, views,
                       np.asarray(object_index, dtype=np.int64).reshape(-1), surfaces)


def settled_layout(name, seed: int, split: str = "train") -> tuple[list[NovelObject], np.ndarray]:
    """Objects of scene ``seed`` of scenario ``name`` and their poses (K, 4, 4) once physics let them settle.

    Isolation: one object in an :func:`isolated_pose`, settled. Clutter: the
    scenario's objects dropped one by one from random poses over a
    30 cm x 30 cm area and settled (objects that roll off the table are gone).
    The UR5 tasks (:mod:`pptutor.tasks.descriptor_pick_place`) start from the same layout.
    """
    spec = _spec("name", name)
    s = check_seed("seed", seed)
    one_of("split", split, SPLIT_NAMES)
    rng = np.random.default_rng([s, 4, 2, 1, integer("n_objects", spec.n_objects, 1)])
    objects = draw_objects(spec, split, rng)
    with Tabletop() as world:
        if spec.n_objects == 1:
            ids = [world.add(objects[0], isolated_pose(objects[0], rng))]
            world.settle(max_steps=600)
        else:
            ids = world.drop_clutter(objects, seed=int(rng.integers(2**31)), region=CLUTTER_REGION)
        kept = [world.objects[b] for b in ids]
        poses = np.array([world.object_pose(b) for b in ids]).reshape(-1, 4, 4)
    return kept, poses


def make_scene(name, seed: int, split: str = "train") -> SensedScene:
    """A fresh, seeded scene of scenario ``name`` with objects from ``split`` ("train" or "test"), sensed.

    The layout of :func:`settled_layout`, seen by the two cameras of :func:`sense_objects`.
    """
    spec = _spec("name", name)
    objects, poses = settled_layout(spec, seed, split)
    return sense_objects(spec, objects, poses, seed, split)
