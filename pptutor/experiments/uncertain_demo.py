"""One scene, perceived and scored: the worked examples of chapter 10 (Gualtieri 2021, Sec. 6.2.1, 6.3.2).

:func:`perceive_demo` resets a task scene, renders it, crops the workspace and
runs a perception mode, keeping the ground truth beside it (each seen
object's true surface, normals and centre of mass). :func:`score_grasps`
samples grasps on the perceived objects and asks every cost for g_i (GQ, MC,
CU, SP) while the true surface says whether each grasp is actually antipodal
(Def. 2.4, the label of Sec. 6.4.2): a direct test of which g_i predicts real
success. :func:`grasp_score_study` repeats that over held-out scenes and
reports each cost's ROC AUC (the probability that a random truly antipodal
grasp scores higher than a random failing one; 0.5 is chance).
:func:`kinematic_check` plans one scene with one cost and judges the plan on
the true shapes without physics, the way the dissertation's simulation did.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from pptutor.checks import nonneg_int, positive_int
from pptutor.experiments.uncertain_data import fixture_footprints, make_scene_task, observed_cloud
from pptutor.objects import full_view_cloud
from pptutor.perception.learned_models import load_model
from pptutor.perception.scene_perception import ScenePerception, perceive_scene
from pptutor.perception.uncertainty import sample_shapes
from pptutor.perception.workspace import crop_to_workspace
from pptutor.planning.costs import GraspQualityCost
from pptutor.planning.object_cloud import ObjectCloud
from pptutor.planning.regrasp_planner import PlannerSettings
from pptutor.planning.regrasp_samplers import sample_grasps
from pptutor.planning.shape_checks import antipodal_on_shape
from pptutor.planning.uncertainty_costs import ContactUncertaintyCost, MonteCarloCost, SuccessPredictionCost
from pptutor.progress import progress
from pptutor.sim.camera import PointCloud

SCORED_COSTS = ("gq", "mc", "cu", "sp")


@dataclass(eq=False)
class Demo:
    """A perceived scene: the full cloud, the workspace cloud, the perception and, per perceived
    object, its true (surface, normals, com) (None when the segment is not one mover)."""

    task_name: str
    seed: int
    cloud: PointCloud
    workspace: PointCloud
    scene: ScenePerception
    truth: list
    categories: list


def perceive_demo(task: str = "canonical", objects: str = "test", seed: int = 0, mode: str = "learned",
                  rng_seed: int = 0) -> Demo:
    """Reset ``task`` (``objects`` set) with ``seed``, perceive it in ``mode``; see the module docstring."""
    sim = make_scene_task(task, objects)
    try:
        sim.reset(int(seed))
        cloud = observed_cloud(sim)
        work = crop_to_workspace(cloud, fixture_footprints(sim))
        seg = load_model("segmentation")[0] if mode == "learned" else None
        comp = load_model("completion")[0] if mode != "no-completion" else None
        scene = perceive_scene(work, mode, np.random.default_rng(rng_seed), seg, comp)
        truth, cats = [], []
        for j, po in enumerate(scene.objects):
            o = sim.objects[po.true_id] if 0 <= po.true_id < len(sim.objects) else None
            if o is None or o.role != "mover":
                truth.append(None)
                cats.append(None)
                continue
            T = sim.world.object_pose(o.body)
            s, n = full_view_cloud(o.obj, T, 2048, seed=int(seed) * 16 + j)
            truth.append((s, n, T[:3, :3] @ o.obj.center_of_mass + T[:3, 3]))
            cats.append(o.obj.category)
    finally:
        sim.close()
    return Demo(task, int(seed), cloud, work, scene, truth, cats)


def object_clouds(demo: Demo) -> list[ObjectCloud]:
    """The planner's view of the perceived objects (named obj0, obj1, ...)."""
    return [ObjectCloud(po.points, po.normals, None, po.segmentation, po.completion, f"obj{j}")
            for j, po in enumerate(demo.scene.objects)]


def score_grasps(demo: Demo, n_grasps: int = 30, n_samples: int = 8, seed: int = 0, costs=SCORED_COSTS) -> dict:
    """Grasps sampled on each perceived mover's completion, scored by each cost, labelled on the truth.

    Returns {"labels": (G,) antipodal on the true surface, "object": (G,) perceived object index,
    cost name: (G,) g_i, "times_s": {cost: wall seconds to score all grasps}}.
    """
    n_grasps = positive_int("n_grasps", n_grasps, 10_000)
    n_samples = nonneg_int("n_samples", n_samples, 1000)
    rng = np.random.default_rng([int(seed), demo.seed])
    objs = object_clouds(demo)
    made = {"gq": GraspQualityCost(), "cu": ContactUncertaintyCost()}
    if "sp" in costs:
        made["sp"] = SuccessPredictionCost()
    times = {c: 0.0 for c in costs}
    if "mc" in costs:
        t0 = time.perf_counter()
        comp = load_model("completion")[0]
        samples = sample_shapes(comp, demo.scene.points, demo.scene.distribution, demo.scene.labels,
                                demo.scene.nominal, n_samples, rng,
                                resample_segmentation=bool(np.any(demo.scene.distribution.max(1) < 1.0)))
        made["mc"] = MonteCarloCost()
        made["mc"].set_samples({o.name: samples[j] for j, o in enumerate(objs)})
        times["mc"] += time.perf_counter() - t0
    out = {c: [] for c in costs}
    labels, which = [], []
    for j, (obj, truth) in enumerate(zip(objs, demo.truth)):
        if truth is None:
            continue
        G = sample_grasps(obj.points, obj.normals, rng, n_grasps, com=obj.centre_of_mass,
                          max_com_offset=PlannerSettings().max_com_offset)
        if not len(G):
            continue
        labels.append(antipodal_on_shape(G.poses, truth[0], truth[1]))
        which.append(np.full(len(G), j))
        for c in costs:
            t0 = time.perf_counter()
            out[c].append(np.asarray(made[c].grasp_probabilities(obj, G), float))
            times[c] += time.perf_counter() - t0
    cat = lambda v: np.concatenate(v) if v else np.zeros(0)
    return {"labels": cat(labels).astype(bool), "object": cat(which).astype(int),
            **{c: cat(out[c]) for c in costs}, "times_s": times}


def auc(scores, labels) -> float:
    """ROC AUC by ranks (ties count one half): P(score of a positive > score of a negative)."""
    s, y = np.asarray(scores, float), np.asarray(labels, bool)
    pos, neg = s[y], s[~y]
    if not len(pos) or not len(neg):
        return float("nan")
    greater = (pos[:, None] > neg[None, :]).sum() + 0.5 * (pos[:, None] == neg[None, :]).sum()
    return float(greater / (len(pos) * len(neg)))


def grasp_score_study(objects: str = "test", seeds=range(10), task: str = "canonical", n_grasps: int = 30,
                      n_samples: int = 8) -> dict:
    """:func:`score_grasps` over the scenes of ``seeds``: pooled AUC and mean g per label for each cost."""
    pooled = {c: [] for c in SCORED_COSTS}
    labels, times = [], {c: 0.0 for c in SCORED_COSTS}
    for s in progress(list(seeds), desc=f"grasp scores {objects}"):
        r = score_grasps(perceive_demo(task, objects, int(s)), n_grasps, n_samples, seed=int(s))
        labels.append(r["labels"])
        for c in SCORED_COSTS:
            pooled[c].append(r[c])
            times[c] += r["times_s"][c]
    y = np.concatenate(labels) if labels else np.zeros(0, bool)
    out = {"objects": objects, "task": task, "scenes": len(list(seeds)), "grasps": int(len(y)),
           "antipodal_rate": float(y.mean()) if len(y) else float("nan"), "costs": {}}
    for c in SCORED_COSTS:
        g = np.concatenate(pooled[c]) if pooled[c] else np.zeros(0)
        out["costs"][c] = {"auc": auc(g, y), "mean_g_antipodal": float(g[y].mean()) if y.any() else float("nan"),
                           "mean_g_failing": float(g[~y].mean()) if (~y).any() else float("nan"),
                           "seconds_per_grasp": times[c] / max(len(y), 1)}
    return out


def kinematic_check(task: str, cost: str, seed: int, objects: str = "test", perception: str = "learned",
                    n_samples: int = 16) -> dict:
    """Plan one scene with ``cost`` on ``perception`` and judge the plan on the true shapes, as the
    dissertation's kinematic simulation did (Sec. 6.4.2): every grasp antipodal on the true surface
    at the pose the object then has, every temporary place stable for the true object. No physics."""
    from dataclasses import replace

    from pptutor.agents.regrasp_agent import arrangement_goals, free_spot
    from pptutor.experiments.uncertain_regrasp import FACE_TOLERANCE, PLANNER, UncertainPerception, task_weight
    from pptutor.planning.regrasp_planner import Scene, plan_scene
    from pptutor.planning.regrasp_graph import GOAL
    from pptutor.planning.shape_checks import stable_at
    from pptutor.planning.uncertainty_costs import make_any_cost

    sim = make_scene_task(task, objects)
    try:
        sim.reset(int(seed))
        cost_obj = make_any_cost(cost, w4=task_weight(task, cost))
        percept = UncertainPerception(perception, cost_obj, n_samples)(sim)
        goals = arrangement_goals(sim, percept) if percept.movers else []
        settings = replace(PLANNER, temporary_xy=free_spot(sim, percept),
                           face_tolerance=0.0 if perception == "gt" else FACE_TOLERANCE)
        t0 = time.perf_counter()
        plan, _ = plan_scene(percept.movers, goals, cost_obj, seed=int(seed), settings=settings,
                             scene=Scene(sim.robot_base, tuple(percept.obstacles)))
        planning_s = time.perf_counter() - t0
        out = {"cost": cost, "seed": int(seed), "found": bool(plan.found), "length": plan.length,
               "planning_s": planning_s, "grasps_ok": [], "temporary_ok": [], "g": list(plan.grasp_probabilities)}
        if plan.found:
            body = percept.mover_bodies[plan.object_index]
            o = sim.by_body[body]
            T = sim.world.object_pose(body)
            surf, nrm = full_view_cloud(o.obj, T, 2048, seed=int(seed))
            com = T[:3, :3] @ o.obj.center_of_mass + T[:3, 3]
            here = np.eye(4)
            for k, pick in enumerate(plan.pick_poses):
                R, t = here[:3, :3], here[:3, 3]
                ok = antipodal_on_shape(pick[None], surf @ R.T + t, nrm @ R.T)[0]
                out["grasps_ok"].append(bool(ok))
                X = plan.place_transforms[k]
                if plan.place_kinds[k] != GOAL:
                    out["temporary_ok"].append(bool(stable_at(X, surf, com)))
                here = X
        out["success"] = bool(plan.found and all(out["grasps_ok"]) and all(out["temporary_ok"]))
    finally:
        sim.close()
    return out
