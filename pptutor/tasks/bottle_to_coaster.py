"""Place a novel bottle upright onto a coaster with the UR5, under contact physics (Sec. 5.3.3, 6.4.1).

One episode closes the loop of a modular pick-and-place system
(Gualtieri 2021, Sec. 2.2): sense -> estimate -> choose a grasp -> plan ->
execute. The bottle is a test-split object (never seen by anything trained
on train seeds); it stands upright or lies on its side, the coaster lies
elsewhere on the table. The hand holds the bottle only by friction.

Success is judged after the gripper withdrew and the scene settled:

* upright: the bottle's axis within :data:`MAX_TILT_DEG` = 20 degrees of
  vertical (the place test of Sec. 4.2.1);
* centred: its centre of mass, seen from above, at least
  :data:`RIM_MARGIN` = 2 cm inside the coaster's rim (footnote 7, Sec. 5.3.3);
* on the coaster: its bottom within :data:`BOTTOM_TOL` = 2 cm of the coaster
  top (footnote 7; Sec. 4.3 tightened Sec. 4.2.1's 3 cm to 2 cm);
* released: no contact between the gripper and the bottle (Sec. 5.3.3: the
  bottle stays there after the gripper withdrew).

A grasp succeeds when the bottle is lifted clear of the table and both pads
still touch it. Every loop is bounded by iterations or simulated steps.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from pptutor.geometry.transforms import rotation_about_x, rotation_about_z, translation
from pptutor.objects.categories import make_object, split_seeds
from pptutor.planning.arm_planner import PlanningWorld
from pptutor.sim.camera import (CameraIntrinsics, DepthImage, add_depth_noise, point_cloud, register, render,
                                two_view_cameras)
from pptutor.sim.tabletop import Tabletop
from pptutor.sim.ur5 import HOME_Q, UR5
from pptutor.tasks import bottle_grasps as bg
from pptutor.tasks.bottle_estimates import estimate_coaster, estimate_lying_bottle, estimate_upright_bottle
from pptutor.tasks.episode_motion import Executor

MAX_TILT_DEG = 20.0     # upright within this angle (deg)
RIM_MARGIN = 0.02       # COM at least this far inside the coaster rim (m), Sec. 5.3.3 fn. 7
BOTTOM_TOL = 0.02       # bottom within this height of the coaster top (m)
ROBOT_BASE = translation([-0.45, 0.0, 0.0])   # the arm stands at the table's back edge
MAX_CANDIDATES = 40     # grasp candidates tried for reachability, best first


@dataclass
class EpisodeResult:
    """Outcome of one episode; ``failure`` is a short cause or None; times in s."""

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
    states: list = field(default_factory=list)     # replay: per sample {body: 4x4}, joints

    def summary(self) -> dict:
        """Plain-data view (no images) for JSON reports."""
        return {k: getattr(self, k) for k in ("seed", "start", "success", "grasp_success", "place_success",
                                              "failure", "timings", "sim_time", "tilt_deg", "centre_offset",
                                              "n_candidates", "grasp_source")}


def scene_layout(seed: int) -> dict:
    """Test-split bottle and coaster seeds and reachable, well-separated table positions for ``seed``."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative int, got {seed!r}")
    rng = np.random.default_rng([int(seed), 606])
    base = ROBOT_BASE[:2, 3]

    def spot() -> np.ndarray:
        r, ang = rng.uniform(0.40, 0.58), rng.uniform(-0.8, 0.8)
        return base + r * np.array([np.cos(ang), np.sin(ang)])

    b = spot()
    c = spot()
    for _ in range(100):  # bounded rejection sampling
        if np.linalg.norm(b - c) >= 0.20:
            break
        c = spot()
    return {"bottle_seed": split_seeds("test", 1, start=int(seed))[0],
            "coaster_seed": split_seeds("test", 1, start=int(seed))[0],
            "bottle_xy": b, "coaster_xy": c, "bottle_yaw": float(rng.uniform(-np.pi, np.pi)),
            "noise_seed": int(rng.integers(2 ** 31))}


def _sense(world: Tabletop, rng: np.random.Generator, robot: UR5):
    cams = two_view_cameras(target=(0.05, 0.0, 0.05), distance=0.75, elevation=np.radians(50),
                            azimuth=-np.pi / 4, intrinsics=CameraIntrinsics.from_fov(320, 240, 50.0))
    clouds = []
    for cam in cams:
        img = render(world.client, cam)
        noisy = add_depth_noise(img.depth, rng, sigma_at_1m=0.001)
        clouds.append(point_cloud(DepthImage(noisy, img.segmentation), cam))
    return register(clouds)


def looks_lying(points) -> bool:
    """True when a bottle's visible ``points`` (N, 3) are lower than they are long across the table."""
    pts = np.asarray(points, float)
    if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) < 2 or not np.all(np.isfinite(pts)):
        raise ValueError(f"points must be a finite (N, 3) array with N >= 2, got shape {pts.shape}")
    xy = pts[:, :2] - pts[:, :2].mean(axis=0)
    _, _, vt = np.linalg.svd(xy, full_matrices=False)
    return bool(pts[:, 2].max() < 0.8 * np.ptp(xy @ vt[0]))


def judge_place(world: Tabletop, robot: UR5, bottle: int, coaster: int) -> tuple[bool, str | None, float, float]:
    """(success, cause, tilt in degrees, COM offset from the coaster centre in m) of the settled scene."""
    T_b = world.object_pose(bottle)
    T_c = world.object_pose(coaster)
    obj_c = world.objects[coaster]
    tilt = float(np.degrees(np.arccos(np.clip(T_b[2, 2], -1, 1))))
    com = T_b[:3, :3] @ world.objects[bottle].center_of_mass + T_b[:3, 3]
    offset = float(np.linalg.norm(com[:2] - T_c[:2, 3]))
    top = T_c[2, 3] + obj_c.params["height"]
    if robot.gripper.contacts(bottle):
        return False, "not released", tilt, offset
    if tilt > MAX_TILT_DEG:
        return False, "fell over" if tilt > 60 else "tilted", tilt, offset
    if offset > obj_c.params["diameter"] / 2 - RIM_MARGIN or abs(T_b[2, 3] - top) > BOTTOM_TOL:
        return False, "missed coaster", tilt, offset
    return True, None, tilt, offset


def run_bottle_to_coaster(seed: int, start: str = "upright", grasp_source: str = "geometric",
                          record: bool = False, force: float = 40.0) -> EpisodeResult:
    """Run one seeded episode; ``start`` is "upright" or "lying"; ``grasp_source`` "geometric" or "gpd".

    With ``record`` the result carries a filmstrip (RGB frames of key moments)
    and per-step states for a replay.
    """
    if start not in ("upright", "lying"):
        raise ValueError(f"start must be 'upright' or 'lying', got {start!r}")
    if grasp_source not in ("geometric", "gpd"):
        raise ValueError(f"grasp_source must be 'geometric' or 'gpd', got {grasp_source!r}")
    if isinstance(force, bool) or not isinstance(force, (int, float, np.integer, np.floating)) \
            or not (np.isfinite(force) and force > 0):
        raise ValueError(f"force must be a positive number of newtons, got {force!r}")
    t0 = time.perf_counter()
    lay = scene_layout(seed)   # checks seed
    res = EpisodeResult(seed=int(seed), start=start, grasp_source=grasp_source)
    world = Tabletop()
    plan_world = None
    try:
        robot = UR5(world.client, ROBOT_BASE)
        robot.hold(HOME_Q)
        bottle_obj = make_object("bottle", lay["bottle_seed"])
        coaster_obj = make_object("coaster", lay["coaster_seed"])
        coaster = world.add(coaster_obj, translation([*lay["coaster_xy"], 0.0]))
        if start == "upright":
            T_b = translation([*lay["bottle_xy"], 0.0]) @ rotation_about_z(lay["bottle_yaw"])
        else:
            R = rotation_about_z(lay["bottle_yaw"]) @ rotation_about_x(np.pi / 2)
            z = -(bottle_obj.mesh.vertices @ R[:3, :3].T)[:, 2].min() + 0.002
            T_b = translation([*lay["bottle_xy"], z]) @ R
        bottle = world.add(bottle_obj, T_b)
        world.settle(max_steps=1500)
        ex = Executor(world, robot, record=record, result=res)
        ex.snapshot("scene")
        res.timings["setup"] = time.perf_counter() - t0

        # -- sense and estimate ------------------------------------------------------------------
        t1 = time.perf_counter()
        cloud = _sense(world, np.random.default_rng(lay["noise_seed"]), robot)
        pts_b = cloud.points[cloud.object_ids == bottle]
        view_b = cloud.viewpoints[cloud.object_ids == bottle]
        pts_c = cloud.points[cloud.object_ids == coaster]
        if len(pts_b) < 30 or len(pts_c) < 10:
            res.failure = "not seen"
            return res
        est = estimate_lying_bottle(pts_b) if looks_lying(pts_b) else estimate_upright_bottle(pts_b)
        coast = estimate_coaster(pts_c)
        res.timings["sense"] = time.perf_counter() - t1

        # -- grasp candidates ---------------------------------------------------------------------
        t2 = time.perf_counter()
        from pptutor.geometry.pointcloud import estimate_normals

        normals = estimate_normals(pts_b, k=15, viewpoint=view_b)
        if grasp_source == "gpd":
            cands = bg.gpd_grasps(pts_b, normals, np.random.default_rng(int(seed)))
        else:
            cands = bg.geometric_grasps(est)
        if len(cands):
            keep = bg.task_filter(cands, est) & bg.antipodal_filter(cands, pts_b, normals)
            cands = cands[keep]
        res.n_candidates = int(len(cands))
        if len(cands) == 0:
            res.failure = "no grasp candidates"
            return res
        cands = cands[bg.rank_grasps(cands, est, ROBOT_BASE[:2, 3])][:MAX_CANDIDATES]
        res.timings["grasps"] = time.perf_counter() - t2

        # -- plan ---------------------------------------------------------------------------------
        t3 = time.perf_counter()
        plan_world = PlanningWorld(ROBOT_BASE, world.table_half_extents)
        coaster_obs = plan_world.add_cylinder(coast.radius + 0.005, coast.centre[2],
                                              translation([coast.centre[0], coast.centre[1], 0.0]))
        bottle_obs = plan_world.add_cylinder(est.max_radius + 0.003, est.length, est.pose)
        from pptutor.tasks.episode_motion import plan_pick_and_place

        plan = plan_pick_and_place(plan_world, cands, est, coast, bottle_obs, coaster_obs,
                                   np.random.default_rng([int(seed), 1]))
        res.timings["plan"] = time.perf_counter() - t3
        if isinstance(plan, str):
            res.failure = plan
            return res

        # -- execute ------------------------------------------------------------------------------
        t4 = time.perf_counter()
        cause = ex.pick(plan, bottle, force)
        res.grasp_success = cause is None
        if cause is None:
            cause = ex.place(plan, bottle)
        world.settle(max_steps=480)
        ex.snapshot("final")
        ok, why, res.tilt_deg, res.centre_offset = judge_place(world, robot, bottle, coaster)
        res.place_success = res.grasp_success and cause is None and ok
        res.success = res.place_success
        res.failure = cause if cause is not None else why
        res.sim_time = ex.steps * world.time_step
        res.timings["execute"] = time.perf_counter() - t4
        return res
    finally:
        res.timings["total"] = time.perf_counter() - t0
        if plan_world is not None:
            plan_world.close()
        world.close()
