"""The regrasp planner of Alg 6.1 (Gualtieri 2021, Sec. 6.3): sample, grow the graph, search, repeat.

For one object (a completed cloud) and the goals the arrangement planner
proposed for it, :func:`plan_regrasp` runs N iterations of

1. sample grasps on the cloud and their costs (line 3);
2. sample temporary places and their costs (line 4);
3. add them (and, the first time, the goals) to the regrasp graph, checking
   only the new cells (line 5, :class:`~pptutor.planning.regrasp_graph.RegraspGraph`);
4. A* for the cheapest plan in the graph so far (line 6, :mod:`pptutor.planning.search`);
5. stop early once the plan's cost reaches a lower bound no plan can beat (line 7).

:func:`plan_scene` runs it for every object that has a goal and keeps the
cheapest plan; with ``processes > 1`` the objects are planned in parallel
worker processes ("Algorithm 6.1 is run in parallel for each object"), and a
worker stops as soon as another one has found a plan at most as costly as
the best it could still achieve. Times are wall-clock seconds, split into
sampling, graph checks and search, plus the set-up of each object's planning
world; ``cpu_s`` is the process's CPU time for the same work (less sensitive
to a busy machine than wall time).
"""
from __future__ import annotations

import multiprocessing as mp
import time
from dataclasses import dataclass, field

import numpy as np

from pptutor.checks import (accepts, as_rng, check_fields, finite_array, finite_float, function, instance,
                            integer, nonneg_int, point_cloud, positive_int, sequence)
from pptutor.checks import seed as check_seed
from pptutor.geometry.transforms import check_pose, translation
from pptutor.geometry.antipodal import REGRASP_CONE_HALF_ANGLE
from pptutor.planning.costs import RegraspCost
from pptutor.planning.object_cloud import ObjectCloud
from pptutor.planning.reachability import ROBOT_BASE, ArmReachability
from pptutor.planning.regrasp_graph import GOAL, RegraspGraph
from pptutor.planning.regrasp_samplers import (PlaceSamples, antipodal_pairs, sample_grasps,
                                               sample_temporary_places, support_faces)
from pptutor.planning.search import _cost as _plan_cost
from pptutor.planning.search import regrasp_search

#: plans within this much of the lower bound count as reaching it
INSIGNIFICANT_COST = 1e-9


@accepts("no temporary places: the planner looks for a single pick and place only", n_temporary="zero")
@accepts("a zero half-angle is the frictionless cone (only exactly opposed contacts count)", half_angle="zero")
@dataclass(frozen=True)
class PlannerSettings:
    """Sizes of Alg 6.1: ``n_iterations`` (N), grasp and temporary-place samples per iteration,
    the spot (x, y) m where temporary places go, the friction half-angle (rad), the cloud size and
    the air (m) left under the object when the hand lets go of it at a temporary place (the
    graph checks the regrasp with the object resting on the table, ``place_clearance`` lower), and
    the largest distance (m) between a grasp's closing axis and the centre of mass (None: any)."""

    n_iterations: int = 5
    n_grasps: int = 60
    n_temporary: int = 2
    temporary_xy: tuple[float, float] = (0.0, -0.30)
    half_angle: float = REGRASP_CONE_HALF_ANGLE
    max_points: int = 400
    place_clearance: float = 0.008
    max_com_offset: float | None = 0.025
    face_tolerance: float = 0.0     #: m; > 0 for noisy (perceived) clouds, see support_faces(flat_tol=...)

    def __post_init__(self) -> None:
        positive_int("n_iterations", self.n_iterations, 1000)
        positive_int("n_grasps", self.n_grasps, 100_000)
        integer("n_temporary", self.n_temporary, 0, 1000)
        finite_array("temporary_xy", self.temporary_xy, (2,))
        finite_float("half_angle", self.half_angle, 0.0, np.pi / 2)
        positive_int("max_points", self.max_points, 5000)
        finite_float("place_clearance", self.place_clearance, 0.0)
        if self.max_com_offset is not None:
            finite_float("max_com_offset", self.max_com_offset, 0.0)
        finite_float("face_tolerance", self.face_tolerance, 0.0)


@accepts("an object's index is a label; no work grows with it", object_index="huge")
@dataclass(frozen=True)
class Goal:
    """One arrangement goal: move object ``object_index`` by ``transform`` (4x4, applied to its
    start cloud), with task cost ``cost`` (Sec. 6.2.2's triple (T, c, i))."""

    object_index: int
    transform: np.ndarray
    cost: float = 0.0

    def __post_init__(self) -> None:
        nonneg_int("object_index", self.object_index)
        object.__setattr__(self, "transform", check_pose(self.transform, "transform"))
        finite_float("cost", self.cost)


@accepts("inf is the cost and bound of no plan (the defaults)", cost="inf", lower_bound="inf")
@accepts("indices and counts of what happened; no work grows with them", object_index="huge", goal="huge",
         iterations="huge", expanded="huge", generated="huge")
@dataclass
class RegraspPlan:
    """A plan and how it was found. ``steps`` [(grasp, place)] index ``graph``; ``pick_poses`` and
    ``place_poses`` are the world TCP poses of each step (``steps`` index the graph as it was when
    the plan was found: later columns shift them); ``place_transforms`` move the start cloud to
    where the object rests after each step; ``length`` is m = grasps + places."""

    found: bool = False
    object_index: int = -1
    goal: int = -1
    cost: float = float("inf")
    lower_bound: float = float("inf")
    steps: list = field(default_factory=list)
    pick_poses: list = field(default_factory=list)
    place_poses: list = field(default_factory=list)
    place_transforms: list = field(default_factory=list)
    place_kinds: list = field(default_factory=list)
    grasp_probabilities: list = field(default_factory=list)
    place_probabilities: list = field(default_factory=list)
    iterations: int = 0
    expanded: int = 0
    generated: int = 0
    times: dict = field(default_factory=lambda: {"sample_s": 0.0, "graph_s": 0.0, "search_s": 0.0, "total_s": 0.0,
                                                 "cpu_s": 0.0, "setup_s": 0.0})
    graph: RegraspGraph | None = None
    scene_times: dict = field(default_factory=dict)   # set by plan_scene: totals over all objects

    def __post_init__(self) -> None:
        check_fields(self, skip=("cost", "lower_bound"))
        for name in ("object_index", "goal"):
            integer(name, getattr(self, name), -1)
        for name in ("cost", "lower_bound"):
            _plan_cost(name, getattr(self, name))
        for name in ("iterations", "expanded", "generated"):
            nonneg_int(name, getattr(self, name))

    @property
    def length(self) -> int:
        return 2 * len(self.steps)

    @property
    def n_regrasps(self) -> int:
        return max(0, len(self.steps) - 1)


def plan_regrasp(obj: ObjectCloud, goals: list[Goal], cost: RegraspCost, checker, rng,
                 settings: PlannerSettings = PlannerSettings(), stop=None) -> RegraspPlan:
    """Alg 6.1 for one object. ``goals`` are this object's goals; ``checker(poses, kind)`` tells
    reachable hand poses; ``stop()`` (optional) returns a cost that another planner already
    achieved, so this one may quit when it cannot do better. Uses only ``rng``."""
    rng = as_rng("rng", rng)
    instance("obj", obj, ObjectCloud)
    goals = sequence("goals", goals, 1, of=Goal)
    instance("cost", cost, RegraspCost)
    function("checker", checker)
    instance("settings", settings, PlannerSettings)
    if stop is not None:
        function("stop", stop)
    t0, c0 = time.perf_counter(), time.process_time()
    plan = RegraspPlan(object_index=goals[0].object_index if goals else -1)
    if len(obj.points) > settings.max_points:
        keep = np.sort(rng.choice(len(obj.points), settings.max_points, replace=False))
        obj = ObjectCloud(obj.points[keep], obj.normals[keep], obj.centre_of_mass,
                          None if obj.segmentation is None else obj.segmentation[keep],
                          None if obj.completion is None else obj.completion[keep], obj.name)
    pairs = antipodal_pairs(obj.points, obj.normals, settings.half_angle)
    faces = support_faces(obj.points, obj.centre_of_mass, flat_tol=settings.face_tolerance)
    goal_X = np.array([g.transform for g in goals]).reshape(-1, 4, 4)
    goal_places = PlaceSamples(goal_X, ((),) * len(goals))
    goal_costs = cost.place_costs(obj, goal_places, [g.cost for g in goals])
    plan.lower_bound = cost.lower_bound(obj, pairs, goal_costs)
    graph = RegraspGraph()
    plan.graph = graph
    for it in range(settings.n_iterations):
        if stop is not None and stop() <= plan.lower_bound + INSIGNIFICANT_COST:
            break                                        # another object already has a plan this good
        ts = time.perf_counter()
        G = sample_grasps(obj.points, obj.normals, rng, settings.n_grasps, settings.half_angle, pairs=pairs,
                          com=obj.centre_of_mass, max_com_offset=settings.max_com_offset)
        Ptemp = sample_temporary_places(obj.points, rng, settings.n_temporary, settings.temporary_xy,
                                        obj.centre_of_mass, faces=faces)
        gc, pc = cost.grasp_costs(obj, G), cost.place_costs(obj, Ptemp)
        tg = time.perf_counter()
        first = it == 0
        graph.add(checker, G, gc, Ptemp, pc, goal_X if first else None, goal_costs if first else None,
                  np.arange(len(goals)) if first else None)
        tq = time.perf_counter()
        res = regrasp_search(graph.feasible, graph.kinds, graph.grasp_costs, graph.place_costs)
        te = time.perf_counter()
        plan.times["sample_s"] += tg - ts
        plan.times["graph_s"] += tq - tg
        plan.times["search_s"] += te - tq
        plan.iterations = it + 1
        plan.expanded += res.expanded
        plan.generated += res.generated
        if res.found and res.cost < plan.cost - INSIGNIFICANT_COST:
            _fill(plan, res, graph, goals, cost, obj, settings.place_clearance)   # now: columns shift later
        if plan.found and plan.cost <= plan.lower_bound + INSIGNIFICANT_COST:
            break
    plan.times["total_s"] = time.perf_counter() - t0
    plan.times["cpu_s"] = time.process_time() - c0
    return plan


def _fill(plan: RegraspPlan, res, graph: RegraspGraph, goals: list[Goal], cost: RegraspCost,
          obj: ObjectCloud, clearance: float) -> None:
    plan.found, plan.cost, plan.steps = True, float(res.cost), list(res.steps)
    for name in ("pick_poses", "place_poses", "place_transforms", "place_kinds", "grasp_probabilities"):
        setattr(plan, name, [])
    here = int(graph.columns(0)[0])
    g_prob = cost.grasp_probabilities(obj, graph.grasps)
    for g, q in res.steps:
        plan.pick_poses.append(graph.hand_pose(g, here))
        release = graph.hand_pose(g, q)
        if graph.kinds[q] != GOAL:         # let go just above the table; regrasp it resting on it
            release = translation([0.0, 0.0, clearance]) @ release
        plan.place_poses.append(release)
        plan.place_transforms.append(graph.places[q].copy())
        plan.place_kinds.append(int(graph.kinds[q]))
        plan.grasp_probabilities.append(float(g_prob[g]))
        here = q
    temp = PlaceSamples(np.array(plan.place_transforms), tuple(graph.support[q] for _, q in res.steps))
    plan.place_probabilities = [float(p) for p in cost.place_probabilities(obj, temp)]
    last = res.steps[-1][1]
    assert graph.kinds[last] == GOAL
    plan.goal = int(graph.goal_ids[last])
    plan.object_index = goals[plan.goal].object_index


# -- many objects ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class Scene:
    """What the arm must avoid: the robot base pose and fixed obstacle clouds (box walls, coasters),
    besides the other objects' clouds, which :func:`plan_scene` adds per target object."""

    base_pose: np.ndarray = field(default_factory=lambda: ROBOT_BASE.copy())
    fixed_obstacles: tuple = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "base_pose", check_pose(self.base_pose, "base_pose"))
        obstacles = instance("fixed_obstacles", self.fixed_obstacles, tuple, "tuple of (N, 3) clouds")
        for i, c in enumerate(obstacles):
            point_cloud(f"fixed_obstacles[{i}]", c, 4)


def _checker_for(scene: Scene, objects: list[ObjectCloud], target: int) -> ArmReachability:
    others = [o.points for i, o in enumerate(objects) if i != target]
    return ArmReachability(list(others) + list(scene.fixed_obstacles), scene.base_pose, target=objects[target].points)


_SHARED = None   # best cost found by any worker (a multiprocessing.Value in workers)


def _init_worker(shared) -> None:
    global _SHARED
    _SHARED = shared


def _worker(args) -> RegraspPlan:
    objects, target, goals, cost, scene, settings, seed, keep_graph = args
    t0, c0 = time.perf_counter(), time.process_time()
    checker = _checker_for(scene, objects, target)
    setup, setup_cpu = time.perf_counter() - t0, time.process_time() - c0
    try:
        stop = (lambda: _SHARED.value) if _SHARED is not None else None
        plan = plan_regrasp(objects[target], goals, cost, checker, np.random.default_rng(seed), settings, stop)
    finally:
        checker.close()
    plan.times["setup_s"] = setup               # the planning world of the arm and the obstacles
    plan.times["total_s"] += setup
    plan.times["cpu_s"] += setup_cpu
    if plan.found and _SHARED is not None:
        with _SHARED.get_lock():
            _SHARED.value = min(_SHARED.value, plan.cost)
    if not keep_graph:
        plan.graph = None       # large; not sent back between processes
    return plan


@accepts("no goal (and no object) is no plan: found False, cost inf", goals="empty")
def plan_scene(objects: list[ObjectCloud], goals: list[Goal], cost: RegraspCost, seed: int,
               scene: Scene = Scene(), settings: PlannerSettings = PlannerSettings(),
               processes: int = 1) -> tuple[RegraspPlan, list[RegraspPlan]]:
    """The cheapest plan over all objects with goals, and each object's plan (in object order).

    Object ``i`` is planned with seed ``[seed, i]`` against the other objects'
    clouds and ``scene.fixed_obstacles``. With ``processes == 1`` objects are
    planned one after another and an object whose lower bound cannot beat
    the best plan so far is skipped; with more, a process pool plans them at
    once and shares the best cost found (and the plans come back without their ``graph``).
    ``best.scene_times`` sums each time over the
    objects and adds ``wall_s``, the wall-clock time of the whole call.
    """
    positive_int("processes", processes, 64)
    objects = sequence("objects", objects, of=ObjectCloud)
    goals = sequence("goals", goals, of=Goal)
    instance("cost", cost, RegraspCost)
    seed = check_seed("seed", seed)
    instance("scene", scene, Scene)
    instance("settings", settings, PlannerSettings)
    for k, g in enumerate(goals):
        if g.object_index >= len(objects):
            raise ValueError(f"goals[{k}].object_index must index objects (0..{len(objects) - 1}), "
                             f"got {g.object_index}")
    t0 = time.perf_counter()
    targets = sorted({g.object_index for g in goals})
    jobs = [(objects, i, [g for g in goals if g.object_index == i], cost, scene, settings, [int(seed), i],
             processes == 1) for i in targets]
    if processes == 1 or len(jobs) <= 1:
        plans, best_cost = [], float("inf")
        global _SHARED
        for job in jobs:
            _SHARED = _ValueBox(best_cost)
            try:
                plan = _worker(job)
            finally:
                _SHARED = None
            plans.append(plan)
            if plan.found:
                best_cost = min(best_cost, plan.cost)
    else:
        shared = mp.get_context("fork").Value("d", float("inf"))
        with mp.get_context("fork").Pool(min(processes, len(jobs)), _init_worker, (shared,)) as pool:
            plans = pool.map(_worker, jobs)
    found = [p for p in plans if p.found]
    best = min(found, key=lambda p: (p.cost, p.length)) if found else RegraspPlan()
    best.scene_times = {"wall_s": time.perf_counter() - t0,
                        **{k: float(sum(p.times[k] for p in plans)) for k in RegraspPlan().times},
                        "expanded": int(sum(p.expanded for p in plans)), "objects": len(plans)}
    return best, plans


class _ValueBox:
    """Stand-in for a shared ``multiprocessing.Value`` inside one process."""

    def __init__(self, value: float) -> None:
        self.value = value

    def get_lock(self):
        import contextlib
        return contextlib.nullcontext()
