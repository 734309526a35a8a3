"""Chapter 06's modular pick-and-place as seven stages (Gualtieri 2021, Sec. 2.2, 4.3, 6.2).

A modular system (Sec. 2.2, 6.2) perceives, decides and moves in separate
steps. Each stage here is one function a notebook cell can call and show:

1. :func:`sense` -- the registered two-view cloud (:func:`pptutor.sim.camera.capture`);
2. :func:`segment` -- one :class:`~pptutor.perception.segmentation.Segment` per object
   (ground truth from the renderer);
3. :func:`estimate` -- shape primitives for the object to move and its target
   (:mod:`pptutor.perception.primitives`);
4. :func:`grasp_candidates` -- hand poses around the primitive (or from the
   GPD-style sampler), filtered by the antipodal check on the visible points
   (Def. 2.4) and by the task, ranked;
5. :func:`plan` -- the first candidate with a complete collision-free plan
   in the planner's model of the scene (the primitives as obstacles), as a
   :class:`~pptutor.planning.pick_place.PickPlacePlan` whose ``failure``
   names what went wrong;
6. :func:`execute` -- the plan played under physics, the object held by friction;
7. :func:`judge` -- the task's verdict (Table 4.2's rows).

:func:`run_bottle_to_coaster` composes them into one episode of chapter 06.
"""
from __future__ import annotations

import time
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np

from pptutor.agents.primitive_grasps import (antipodal_filter, geometric_grasps, gpd_grasps, place_poses,
                                             rank_bottle_grasps, task_filter)
from pptutor.checks import accepts, check_fields, finite_array, instance, integer, nonneg_int, one_of, text, unit_rows
from pptutor.checks import seed as check_seed
from pptutor.geometry.transforms import check_poses
from pptutor.geometry.pointcloud import estimate_normals
from pptutor.geometry.transforms import translation
from pptutor.perception.primitives import BottleEstimate, CoasterEstimate, estimate_bottle, estimate_coaster
from pptutor.perception.segmentation import Segment, ground_truth_segments
from pptutor.planning.arm_planner import PlanningWorld
from pptutor.planning.pick_place import PickPlacePlan, plan_pick_and_place
from pptutor.sim.camera import PointCloud, capture
from pptutor.tasks.base import GRASP_FORCE, ROBOT_BASE, TabletopTask
from pptutor.tasks.bottles_on_coasters import BottlesOnCoasters
from pptutor.tasks.outcome import Event, Outcome

MAX_CANDIDATES = 40     # grasp candidates tried for reachability, best first
MIN_BOTTLE_POINTS, MIN_COASTER_POINTS = 30, 10


@dataclass
class Estimates:
    """What stage 3 inferred: the mover's cylinder and the target's disk, or why it could not."""

    mover: BottleEstimate | None = None
    target: CoasterEstimate | None = None
    mover_segment: Segment | None = None
    failure: str | None = None

    def __post_init__(self) -> None:
        check_fields(self)


@accepts("no candidate passed the filters: an empty batch", poses="empty")
@accepts("counts of what happened; no work grows with them", sampled="huge")
@dataclass
class Candidates:
    """Stage 4's ranked grasps (M, 4, 4, at most :data:`MAX_CANDIDATES`), how many were sampled and
    how many passed the filters, and the normals estimated on the visible points."""

    poses: np.ndarray
    sampled: int = 0
    passed: int = 0
    normals: np.ndarray | None = None

    def __post_init__(self) -> None:
        poses = check_poses(self.poses, "poses")
        if poses.ndim != 3:
            raise ValueError(f"poses must have shape (M, 4, 4), got {poses.shape}")
        if len(poses) > MAX_CANDIDATES:
            raise ValueError(f"poses must hold at most {MAX_CANDIDATES} candidates, got {len(poses)}")
        sampled = nonneg_int("sampled", self.sampled)
        nonneg_int("passed", self.passed, sampled)
        if self.normals is not None:
            unit_rows("normals", self.normals, shape=(None, 3))


def sense(task: TabletopTask) -> PointCloud:
    """Stage 1: the registered, noisy two-view cloud of the task's scene (table included)."""
    instance("task", task, TabletopTask)
    return capture(task.world.client, task.cameras, None, task.sensor_rng, sigma_at_1m=task.depth_noise)


def segment(cloud: PointCloud, task: TabletopTask) -> dict[str, Segment]:
    """Stage 2: {object name: its points}, from the renderer's ground-truth ids."""
    instance("cloud", cloud, PointCloud)
    instance("task", task, TabletopTask)
    segs = ground_truth_segments(cloud, {o.body: o.obj.category for o in task.objects})
    return {o.name: s for o, s in zip(task.objects, segs)}


def estimate(segments: dict[str, Segment], mover: str = "bottle_0", target: str = "coaster_0") -> Estimates:
    """Stage 3: a cylinder fitted to ``mover``'s points (upright or lying) and a disk to ``target``'s."""
    instance("segments", segments, dict)
    for name, key in (("mover", mover), ("target", target)):
        if text(name, key) not in segments:
            raise ValueError(f"{name} must name one of the segments ({', '.join(map(repr, segments))}); got {key!r}")
        instance(f"segments[{key!r}]", segments[key], Segment)
    m, t = segments[mover], segments[target]
    if len(m) < MIN_BOTTLE_POINTS or len(t) < MIN_COASTER_POINTS:
        return Estimates(failure="not seen")
    return Estimates(estimate_bottle(m.points), estimate_coaster(t.points), m)


def grasp_candidates(est: Estimates, source: str = "geometric", rng: np.random.Generator | None = None,
                     robot_base_xy=ROBOT_BASE[:2, 3]) -> Candidates:
    """Stage 4: candidates that pass the antipodal and task filters, ranked, at most :data:`MAX_CANDIDATES`.

    ``rng`` drives the GPD-style sampler; ranking prefers approaches pointing
    away from the arm at ``robot_base_xy`` (m).
    """
    source = one_of("source", source, ("geometric", "gpd"))
    instance("est", est, Estimates)
    if est.mover is None or est.mover_segment is None:
        raise ValueError(f"est must hold the mover's estimate and segment (est.failure: {est.failure!r})")
    if rng is not None:
        instance("rng", rng, np.random.Generator)
    elif source == "gpd":
        raise TypeError("rng must be a numpy Generator for source 'gpd', got None")
    robot_base_xy = finite_array("robot_base_xy", robot_base_xy, (2,))
    pts, views = est.mover_segment.points, est.mover_segment.viewpoints
    normals = estimate_normals(pts, k=15, viewpoint=views)
    cands = gpd_grasps(pts, normals, rng) if source == "gpd" else geometric_grasps(est.mover)
    sampled = len(cands)
    if sampled:
        cands = cands[task_filter(cands, est.mover) & antipodal_filter(cands, pts, normals)]
    if len(cands) == 0:
        return Candidates(np.zeros((0, 4, 4)), sampled, 0, normals)
    order = rank_bottle_grasps(cands, est.mover, robot_base_xy)
    return Candidates(cands[order][:MAX_CANDIDATES], sampled, len(cands), normals)


def planning_world(task: TabletopTask, est: Estimates) -> tuple[PlanningWorld, int]:
    """The planner's model of the scene: the table, the target disk and the mover's cylinder (its id)."""
    instance("task", task, TabletopTask)
    instance("est", est, Estimates)
    if est.mover is None or est.target is None:
        raise ValueError(f"est must hold the mover's and the target's estimates (est.failure: {est.failure!r})")
    pw = PlanningWorld(task.robot_base, task.world.table_half_extents)
    c = est.target.centre
    pw.add_cylinder(est.target.radius + 0.005, c[2], translation([c[0], c[1], 0.0]))
    return pw, pw.add_cylinder(est.mover.max_radius + 0.003, est.mover.length, est.mover.pose)


def plan(task: TabletopTask, est: Estimates, cands: Candidates, rng: np.random.Generator) -> PickPlacePlan:
    """Stage 5: the first ranked candidate with a complete plan; places stand the mover on the target."""
    instance("task", task, TabletopTask)
    instance("est", est, Estimates)
    instance("cands", cands, Candidates)
    instance("rng", rng, np.random.Generator)
    if est.failure is not None:
        return PickPlacePlan(failure=est.failure)
    pw, mover = planning_world(task, est)
    try:
        return plan_pick_and_place(pw, cands.poses, lambda T: place_poses(T, est.mover.pose, est.target.centre),
                                   mover, est.mover.pose, rng)
    finally:
        pw.close()


def execute(task: TabletopTask, the_plan: PickPlacePlan, body: int | None = None) -> list[Event]:
    """Stage 6: play the plan under physics (the grasp on ``body``, default the first mover); the events."""
    instance("task", task, TabletopTask)
    instance("the_plan", the_plan, PickPlacePlan)
    if body is not None and integer("body", body) not in [o.body for o in task.objects]:
        raise ValueError(f"body must be the pybullet id of one of the task's objects, got {body}")
    if not the_plan.ok:
        return []
    events = [task.execute_grasp(the_plan.grasp, task.movers[0] if body is None else body)]
    if events[0].success:
        events.append(task.execute_place(the_plan.place))
    return events


def judge(task: TabletopTask) -> Outcome:
    """Stage 7: the task's verdict on the episode (:meth:`~pptutor.tasks.base.TabletopTask.judge`)."""
    instance("task", task, TabletopTask)
    return task.judge()


@accepts("NaN: no place was made (the default, 'not measured')", tilt_deg="nan", centre_offset="nan")
@accepts("a measured duration: no work grows with it", sim_time="huge")
@accepts("counts of what happened; no work grows with them", n_candidates="huge")
@dataclass
class EpisodeResult:
    """Outcome of one chapter-06 episode; ``failure`` is a short cause or None; times in s."""

    seed: int
    start: str
    success: bool = False
    grasp_success: bool = False
    place_success: bool = False
    failure: str | None = None
    timings: dict = field(default_factory=dict)
    sim_time: float = 0.0
    tilt_deg: float = float("nan")
    centre_offset: float = float("nan")
    n_candidates: int = 0
    grasp_source: str = "geometric"
    frames: list = field(default_factory=list)     # (label, RGB array) filmstrip, when recorded
    states: list = field(default_factory=list)     # replay: per sample {"q", "fingers", "objects": {name: 4x4}}

    def __post_init__(self) -> None:
        check_fields(self)
        check_seed("seed", self.seed)
        one_of("start", self.start, ("upright", "lying"))
        one_of("grasp_source", self.grasp_source, ("geometric", "gpd"))
        nonneg_int("n_candidates", self.n_candidates)
        if self.sim_time < 0:
            raise ValueError(f"sim_time must be >= 0 s, got {self.sim_time}")

    def summary(self) -> dict:
        """Plain-data view (no images) for JSON reports."""
        return {k: getattr(self, k) for k in ("seed", "start", "success", "grasp_success", "place_success",
                                              "failure", "timings", "sim_time", "tilt_deg", "centre_offset",
                                              "n_candidates", "grasp_source")}

    def record(self, task: TabletopTask, the_plan: PickPlacePlan, events: list[Event]) -> "EpisodeResult":
        """Fill in the verdict from the plan, the executed events and the task's recording."""
        instance("task", task, TabletopTask)
        instance("the_plan", the_plan, PickPlacePlan)
        for i, e in enumerate(instance("events", events, list)):
            instance(f"events[{i}]", e, Event)
        grasps = [e for e in events if e.kind == "grasp"]
        places = [e for e in events if e.kind != "grasp"]
        self.grasp_success = bool(grasps and grasps[0].success)
        self.place_success = self.success = bool(self.grasp_success and places and places[0].success)
        causes = [e.cause for e in events if not e.success and e.cause is not None]
        self.failure = the_plan.failure or (causes[0] if causes else None)
        if places:
            self.tilt_deg = places[0].details.get("tilt_deg", float("nan"))
            self.centre_offset = places[0].details.get("centre_offset", float("nan"))
        self.sim_time = task.executor.steps * task.world.time_step
        self.frames, self.states = task.executor.frames, task.executor.states
        return self


@accepts("any label names a stage", stage="option")
def timed(timings: dict, stage: str):
    """Add the wall time (s) of the ``with`` block to ``timings[stage]``."""
    return _timed(instance("timings", timings, dict), text("stage", stage))


@contextmanager
def _timed(timings: dict, stage: str):
    t0 = time.perf_counter()
    try:
        yield
    finally:
        timings[stage] = timings.get(stage, 0.0) + time.perf_counter() - t0


def run_bottle_to_coaster(seed: int, start: str = "upright", grasp_source: str = "geometric",
                          record: bool = False, force: float = GRASP_FORCE) -> EpisodeResult:
    """One chapter-06 episode: a test-split bottle (``start`` "upright" or "lying") onto a coaster.

    The seven stages in order; ``grasp_source`` "geometric" or "gpd"; with
    ``record`` the result carries a filmstrip and the states of a 3D replay.
    """
    seed, start = check_seed("seed", seed), one_of("start", start, ("upright", "lying"))
    one_of("grasp_source", grasp_source, ("geometric", "gpd"))
    task = BottlesOnCoasters(start=start, force=force, record=record)
    res = EpisodeResult(seed=seed, start=start, grasp_source=grasp_source)
    try:
        with timed(res.timings, "total"):
            with timed(res.timings, "setup"):
                task.reset(seed)
            with timed(res.timings, "sense"):
                est = estimate(segment(sense(task), task))
            with timed(res.timings, "grasps"):
                cands = grasp_candidates(est, grasp_source, np.random.default_rng(seed)) if est.failure is None \
                    else Candidates(np.zeros((0, 4, 4)))
            res.n_candidates = cands.passed
            with timed(res.timings, "plan"):
                the_plan = plan(task, est, cands, np.random.default_rng([seed, 1]))
            with timed(res.timings, "execute"):
                events = execute(task, the_plan)
        return res.record(task, the_plan, events)
    finally:
        task.close()
