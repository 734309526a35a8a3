"""Regrasp planning under perceptual uncertainty, executed on the UR5 under physics (Gualtieri 2021, Sec. 6.4, App. C.3).

Chapter 09's planner (:mod:`pptutor.planning.regrasp_planner`, driven by
:class:`~pptutor.agents.regrasp_agent.RegraspAgent`) now plans on what the
robot perceives instead of the true shapes. :class:`UncertainPerception` is
the agent's ``perceive`` step: it renders the two depth views, crops the
workspace, segments and completes the objects (:mod:`pptutor.perception.scene_perception`)
and hands the planner one :class:`~pptutor.planning.object_cloud.ObjectCloud`
per object with its U and U-bar; for the MC cost it also draws the shape
samples. Two oracles remain, as in the dissertation's simulation: the
canonical task's goal pose of an object (Sec. 6.4.1) and the agent's
re-location of the object it holds between the steps of a plan (chapter 09).

:func:`evaluate` plays fresh episodes of a task with one cost, one perception
mode and one object set and returns Table 6.2's rows (place execution
success, temporary place stability, plan length, planning time) with n and
standard errors, plus perception and MC sampling times. Episodes run in
parallel processes (``processes``) and are cached per cell, so an
interrupted run resumes. :func:`significance` is the one-sided, same-variance,
unpaired t-test of Sec. 6.4.2.

CLI::

    python -m pptutor.experiments.uncertain_regrasp --train          # the four networks
    python -m pptutor.experiments.uncertain_regrasp --report         # perception quality
    python -m pptutor.experiments.uncertain_regrasp --scores         # g_i of GQ/MC/CU/SP vs true antipodality
    python -m pptutor.experiments.uncertain_regrasp --task canonical --cost sp --episodes 60
    python -m pptutor.experiments.uncertain_regrasp --table costs    # every cost, one task/object set
    python -m pptutor.experiments.uncertain_regrasp --quick          # the smallest setting (tests)

Results: ``assets/results/uncertain_regrasp_<task>_<objects>_<perception>_<cost>.json``
(command, settings, version, seeds, wall time, episodes and summary),
``uncertain_regrasp_perception.json``, ``uncertain_regrasp_grasp_scores.json`` and
``uncertain_regrasp_training.json``.
"""
from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import time
import warnings
from dataclasses import replace
from importlib.metadata import version
from pathlib import Path

import numpy as np
from scipy import stats

from pptutor.agents.regrasp_agent import RegraspAgent
from pptutor.checks import nonneg_int, one_of, positive_int
from pptutor.envs.tabletop import TabletopEnv
from pptutor.experiments.regrasp import run_episode, summarize
from pptutor.experiments.uncertain_data import (OBJECT_SETS, TASK_NAMES, data_dir, fixture_footprints, make_scene_task,
                                               observed_cloud)
from pptutor.paths import RESULTS, save_results
from pptutor.perception.learned_models import load_model
from pptutor.perception.scene_perception import perceive_scene
from pptutor.perception.uncertainty import sample_shapes
from pptutor.perception.workspace import crop_to_workspace, workspace_mask
from pptutor.planning.object_cloud import ObjectCloud
from pptutor.planning.regrasp_planner import PlannerSettings
from pptutor.planning.uncertainty_costs import COST_NAMES, MonteCarloCost, make_any_cost
from pptutor.progress import progress
from pptutor.tasks.known_shapes import Percept, known_shape_percept

PERCEPTIONS = ("learned", "gt-seg", "gt", "no-completion")
MC_SAMPLES = 16              #: shape samples per object for MC (the original drew 50)
PLANNER = PlannerSettings()
EPISODES = {"canonical": 20, "packing": 3}
#: bin-packing episodes stop after this many move-effect actions (a few plans each; chapter 09 allows 4 per object)
PACKING_T_MAX = 10
OBSTACLE_POINTS = 1500       #: sensed points kept over the fixtures (objects already placed)
#: m: perceived clouds are noisy, so a support face is every hull point within this of its plane
#: (chapter 09's exact coplanarity finds almost no faces on a learned completion)
FACE_TOLERANCE = 0.003


class UncertainPerception:
    """The agent's ``perceive(task) -> Percept`` for a perception mode (see the module docstring).

    ``log`` gets one dict per call: perception and MC sampling wall times (s),
    how many objects were found and how many of them are one true object's
    (segment purity >= 0.9).
    """

    def __init__(self, mode: str, cost, n_samples: int = MC_SAMPLES, seed: int = 0, n_points: int = 512) -> None:
        self.mode = one_of("mode", mode, PERCEPTIONS)
        self.cost = cost
        self.n_samples = nonneg_int("n_samples", n_samples, 1000)
        self.seed = nonneg_int("seed", seed)
        self.n_points = positive_int("n_points", n_points, 20_000)
        self.calls = 0
        self.log: list[dict] = []
        self.seg = load_model("segmentation")[0] if mode == "learned" else None
        self.comp = load_model("completion")[0] if mode in ("learned", "gt-seg") else None

    def __call__(self, task) -> Percept:
        self.calls += 1
        t0 = time.perf_counter()
        if self.mode == "gt":
            p = known_shape_percept(task, self.n_points)
            if isinstance(self.cost, MonteCarloCost):       # the true shape is certain: one sample
                self.cost.set_samples({m.name: [(m.points, m.normals)] for m in p.movers})
            self.log.append({"perception_s": time.perf_counter() - t0, "sampling_s": 0.0,
                             "objects": len(p.movers), "pure": len(p.movers)})
            return p
        rng = np.random.default_rng([self.seed, task.seed, self.calls])
        cloud = observed_cloud(task)
        fixtures = fixture_footprints(task)
        work = crop_to_workspace(cloud, fixtures)
        scene = perceive_scene(work, self.mode, rng, self.seg, self.comp)
        out = Percept()
        gt = known_shape_percept(task, self.n_points)           # fixtures (known) and the pose oracle
        slots = {k: o for k, o in enumerate(task.objects)}
        names = []
        for j, po in enumerate(scene.objects):
            o = slots.get(po.true_id)
            if o is None or o.role != "mover" or o.body in task.placed:
                continue
            name = f"obj{j}"
            out.movers.append(ObjectCloud(po.points, po.normals, None, po.segmentation, po.completion, name))
            out.mover_bodies.append(o.body)
            out.mover_poses.append(task.world.object_pose(o.body))
            names.append((j, name))
        for pts, body in zip(gt.obstacles, gt.obstacle_bodies):
            if task.by_body[body].role == "target":
                out.obstacles.append(pts)
                out.obstacle_bodies.append(body)
        over = ~workspace_mask(cloud.points, fixtures, z_min=0.005) & (cloud.points[:, 2] >= 0.005) & (cloud.object_ids >= 0)
        if over.any():                                           # placed objects, as sensed points
            pts = cloud.points[over]
            keep = rng.choice(len(pts), min(len(pts), OBSTACLE_POINTS), replace=False)
            out.obstacles.append(pts[np.sort(keep)])
            out.obstacle_bodies.append(-1)
        out.targets = gt.targets
        t1 = time.perf_counter()
        if isinstance(self.cost, MonteCarloCost) and self.mode != "no-completion":
            samples = sample_shapes(self.comp, scene.points, scene.distribution, scene.labels, scene.nominal,
                                    self.n_samples, rng, resample_segmentation=self.mode == "learned")
            self.cost.set_samples({name: samples[j] for j, name in names})
        elif isinstance(self.cost, MonteCarloCost):
            self.cost.set_samples({m.name: [(m.points, m.normals)] for m in out.movers})
        self.log.append({"perception_s": t1 - t0, "sampling_s": time.perf_counter() - t1,
                         "objects": len(scene.objects), "pure": int(sum(po.purity >= 0.9 for po in scene.objects))})
        return out


def task_weight(task: str, cost: str) -> float:
    """w4: bin packing adds the pile height to every cost but "none" (chapter 09's convention)."""
    return 1.0 if task == "packing" and cost != "none" else 0.0


def cell_name(task: str, cost: str, perception: str, objects: str) -> str:
    return f"uncertain_regrasp_{task}_{objects}_{perception}_{cost}"


def _episode(args) -> dict:
    task, cost, perception, objects, seed, settings, n_samples = args
    env = TabletopEnv(make_scene_task(task, objects, **({"t_max": PACKING_T_MAX} if task == "packing" else {})))
    cost_obj = make_any_cost(cost, w4=task_weight(task, cost))
    perceive = UncertainPerception(perception, cost_obj, n_samples, seed=0)
    if perception != "gt":
        settings = replace(settings, face_tolerance=FACE_TOLERANCE)
    agent = RegraspAgent(env.task, cost_obj, settings, processes=1, seed=0, perceive=perceive)
    agent.episode = int(seed)         # the planner's seed follows the episode, not the worker
    try:
        ep = run_episode(env, agent, int(seed), physics=True)
    finally:
        env.close()
    for rec, lg in zip(ep["plans"], perceive.log):
        rec.update(lg)
    return ep


def _cache_path(name: str) -> Path:
    return data_dir() / "episodes" / f"{name}.jsonl"


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, (np.floating, np.integer, np.bool_)):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    return x


def evaluate(task: str, cost: str, seeds, perception: str = "learned", objects: str = "test",
             processes: int = 1, settings: PlannerSettings = PLANNER, n_samples: int = MC_SAMPLES,
             cache: bool = True, desc: str | None = None) -> dict:
    """Fresh episodes, one per seed, planned with ``cost`` on ``perception`` and executed under physics.

    Returns :func:`pptutor.experiments.regrasp.summarize`'s rows --
    ``place_execution_success``, ``temporary_place_stable``, ``plan_length``,
    ``planning_time_s`` (with its median), ``plan_found`` -- and ``n`` (plans),
    ``perception_time_s`` and ``sampling_time_s`` (medians per plan), the
    per-plan success list ``successes`` (for t-tests) and the episode ``records``.
    With ``cache`` episodes are read from / appended to the cell's cache file.
    """
    one_of("task", task, TASK_NAMES)
    one_of("cost", cost, COST_NAMES)
    one_of("perception", perception, PERCEPTIONS)
    one_of("objects", objects, OBJECT_SETS)
    processes = positive_int("processes", processes, 64)
    seeds = [int(s) for s in seeds]
    name = cell_name(task, cost, perception, objects)
    done: dict[int, dict] = {}
    path = _cache_path(name)
    if cache and path.exists():
        for line in path.read_text().splitlines():
            ep = json.loads(line)
            done[int(ep["seed"])] = ep
    todo = [s for s in seeds if s not in done]
    jobs = [(task, cost, perception, objects, s, settings, n_samples) for s in todo]
    bar = progress(total=len(jobs), desc=desc or name.replace("uncertain_regrasp_", ""), iterable=None)

    def keep(ep):
        done[int(ep["seed"])] = ep
        if cache:
            path.parent.mkdir(parents=True, exist_ok=True)
            with open(path, "a") as fh:
                fh.write(json.dumps(_jsonable(ep)) + "\n")
        bar.update(1)

    if processes == 1 or len(jobs) <= 1:
        for j in jobs:
            keep(_episode(j))
    else:
        with mp.get_context("fork").Pool(min(processes, len(jobs)), maxtasksperchild=1) as pool:
            for ep in pool.imap_unordered(_episode, jobs):
                keep(ep)
    bar.close()
    eps = [done[s] for s in seeds]
    summary = summarize(eps)
    plans = [p for e in eps for p in e["plans"]]

    def med(key):
        v = [p.get(key, 0.0) for p in plans]
        return float(np.median(v)) if v else float("nan")

    return {**summary, "n": summary["plans"], "task": task, "cost": cost, "perception": perception,
            "objects": objects, "perception_time_s": {"median": med("perception_s")},
            "sampling_time_s": {"median": med("sampling_s")},
            "successes": [bool(p["success"]) for p in plans],
            "temporary_stable_list": [bool(s) for p in plans for s in p["temporary_stable"]],
            "records": _jsonable(eps)}


def significance(better, baseline) -> float:
    """p-value of the one-sided, same-variance, unpaired t-test that ``better``'s mean exceeds
    ``baseline``'s (Sec. 6.4.2); nan when either sample has fewer than two values or no spread."""
    a, b = np.asarray(better, float), np.asarray(baseline, float)
    if len(a) < 2 or len(b) < 2 or (a.std() == 0 and b.std() == 0):
        return float("nan")
    with warnings.catch_warnings():       # one constant sample (all successes) is fine: the pooled variance is not 0
        warnings.simplefilter("ignore", RuntimeWarning)
        return float(stats.ttest_ind(a, b, equal_var=True, alternative="greater").pvalue)


def save_cell(res: dict, quick: bool, out: Path | None, wall: float, seeds, processes: int) -> None:
    if out is None:
        return
    name = cell_name(res["task"], res["cost"], res["perception"], res["objects"]) + ("_quick" if quick else "")
    cmd = (f"python -m pptutor.experiments.uncertain_regrasp --task {res['task']} --cost {res['cost']} "
           f"--perception {res['perception']} --objects {res['objects']} "
           + ("--quick" if quick else f"--episodes {len(seeds)} --processes {processes}"))
    save_results(name, {**res, "command": cmd, "library_version": version("pptutor"), "seeds": list(seeds),
                        "wall_time_s": wall, "settings": {**PLANNER.__dict__, "mc_samples": MC_SAMPLES, "face_tolerance_perceived": FACE_TOLERANCE,
                                     "packing_t_max": PACKING_T_MAX},
                        "machine": "2 shared CPU cores under heavy load (wall times are indicative)"}, Path(out))


def run(quick: bool = False, out: Path | None = RESULTS, seeds=None, cells=None, processes: int = 2) -> dict:
    """Evaluate ``cells`` [(task, cost, perception, objects)] (default: every table's cell) and save each."""
    if cells is None:
        cells = grid()
    if quick:
        cells = [("canonical", "cu", "learned", "test")] if cells == grid() else cells
    report = {}
    for task, cost, perception, objects in cells:
        s = ([0] if quick else list(range(EPISODES[task]))) if seeds is None else [int(x) for x in seeds]
        t0 = time.perf_counter()
        res = evaluate(task, cost, s, perception, objects, processes=1 if quick else processes, cache=not quick)
        save_cell(res, quick, out, time.perf_counter() - t0, s, processes)
        report[f"{task}/{objects}/{perception}/{cost}"] = res
    return report


def grid() -> list[tuple[str, str, str, str]]:
    """Every cell of Tables 6.1-6.3 and C.3-C.4 (ablation: packing, step cost)."""
    cells = [("packing", "step", p, "test") for p in PERCEPTIONS]
    for objects in ("test", "test2"):
        for task in TASK_NAMES:
            cells += [(task, c, "learned", objects) for c in COST_NAMES]
    seen, out = set(), []
    for c in cells:
        if c not in seen:
            seen.add(c)
            out.append(c)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--train", action="store_true", help="train the perception and SP networks")
    ap.add_argument("--report", action="store_true", help="perception quality on test and Test-2 scenes")
    ap.add_argument("--scores", action="store_true", help="how well each cost's g_i predicts true antipodality")
    ap.add_argument("--task", choices=TASK_NAMES)
    ap.add_argument("--cost", choices=COST_NAMES)
    ap.add_argument("--perception", choices=PERCEPTIONS, default="learned")
    ap.add_argument("--objects", choices=OBJECT_SETS, default="test")
    ap.add_argument("--table", choices=("ablation", "costs", "all"), help="every cell of a table (with --task/--objects)")
    ap.add_argument("--episodes", type=int, default=None)
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", default=str(RESULTS))
    args = ap.parse_args(argv)
    out = Path(args.out)
    if args.scores:
        from pptutor.experiments.uncertain_demo import grasp_score_study
        t0 = time.perf_counter()
        n = 2 if args.quick else (args.episodes or 10)
        rep = {o: grasp_score_study(o, range(n)) for o in ("test", "test2")}
        rep.update({"command": "python -m pptutor.experiments.uncertain_regrasp --scores" + (" --quick" if args.quick else f" --episodes {n}"),
                    "library_version": version("pptutor"), "wall_time_s": time.perf_counter() - t0, "scenes": n})
        save_results("uncertain_regrasp_grasp_scores" + ("_quick" if args.quick else ""), _jsonable(rep), out)
        for o in ("test", "test2"):
            print(o, {c: round(v["auc"], 3) for c, v in rep[o]["costs"].items()})
        return 0
    if args.train or args.report:
        from pptutor.experiments.uncertain_training import check_sizes, perception_report, train_all
        if args.train:
            t0 = time.perf_counter()
            rep = train_all(args.quick, None if not args.quick else data_dir() / "quick_checkpoints")
            rep.update({"command": "python -m pptutor.experiments.uncertain_regrasp --train" + (" --quick" if args.quick else ""),
                        "library_version": version("pptutor"), "wall_time_s": time.perf_counter() - t0,
                        "checkpoint_mb": check_sizes(None if not args.quick else data_dir() / "quick_checkpoints")})
            save_results("uncertain_regrasp_training" + ("_quick" if args.quick else ""), _jsonable(rep), out)
            print(f"trained in {rep['wall_time_s']:.0f} s; checkpoints {rep['checkpoint_mb']}")
        if args.report:
            seg, comp = load_model("segmentation")[0], load_model("completion")[0]
            t0 = time.perf_counter()
            rep = {o: perception_report(seg, comp, o, max_scenes=4 if args.quick else None) for o in ("test", "test2")}
            rep.update({"command": "python -m pptutor.experiments.uncertain_regrasp --report",
                        "library_version": version("pptutor"), "wall_time_s": time.perf_counter() - t0})
            save_results("uncertain_regrasp_perception" + ("_quick" if args.quick else ""), _jsonable(rep), out)
            for o in ("test", "test2"):
                r = rep[o]
                print(f"{o}: IoU {r['segmentation_mean_iou']['mean']:.3f}, Chamfer {r['chamfer_mm_gt_segments']['mean']:.1f} mm, "
                      f"ECE {r['reliability']['ece']:.3f}")
        return 0
    if args.quick and not args.task:
        report = run(True, out)
    else:
        if args.table:
            cells = grid()
            if args.table == "ablation":
                cells = [c for c in cells if c[0] == "packing" and c[1] == "step" and c[3] == "test"]
            elif args.table == "costs":
                cells = [c for c in cells if c[2] == "learned" and c[3] == args.objects]
            cells = [c for c in cells if (args.task is None or c[0] == args.task) and (args.cost is None or c[1] == args.cost)]
        else:
            if not (args.task and args.cost):
                ap.error("give --task and --cost, or --table, --train, --report or --quick")
            cells = [(args.task, args.cost, args.perception, args.objects)]
        seeds = None if args.episodes is None else range(args.episodes)
        report = run(args.quick, out, seeds, cells, args.processes)
    for key, r in report.items():
        pe, tp = r["place_execution_success"], r["temporary_place_stable"]
        print(f"{key}: place execution {pe['k']}/{pe['n']}, temporary stable {tp['k']}/{tp['n']}, "
              f"length {r['plan_length']['mean']:.2f}, planning median {r['planning_time_s']['median']:.2f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())


# -- the dissertation's numbers and our tables -------------------------------------------------------
#: Tables 6.2, 6.3, C.3, C.4: mean (standard error) per cost, rows place execution success,
#: temporary place stable, plan length, regrasp planning time (s); n = episodes.
DISSERTATION = {
    ("canonical", "test"): {"n": 2000, "rows": {
        "place_execution_success": [(0.727, 0.010), (0.777, 0.009), (0.856, 0.008), (0.852, 0.008), (0.830, 0.008), (0.913, 0.006)],
        "temporary_place_stable": [(0.785, 0.015), (0.623, 0.067), (0.700, 0.031), (0.852, 0.022), (0.885, 0.029), (0.967, 0.012)],
        "plan_length": [(3.061, 0.029), (2.079, 0.009), (2.273, 0.016), (2.286, 0.016), (2.157, 0.013), (2.239, 0.015)],
        "planning_time_s": [(2.462, 0.061), (6.413, 0.353), (62.19, 0.326), (117.6, 0.724), (54.88, 0.366), (61.54, 0.900)]}},
    ("packing", "test"): {"n": 230, "rows": {
        "place_execution_success": [(0.651, 0.013), (0.725, 0.012), (0.748, 0.012), (0.756, 0.012), (0.712, 0.013), (0.779, 0.012)],
        "temporary_place_stable": [(0.784, 0.024), (0.857, 0.097), (0.845, 0.030), (0.904, 0.028), (0.848, 0.054), (0.959, 0.018)],
        "plan_length": [(2.665, 0.031), (2.038, 0.008), (2.293, 0.021), (2.222, 0.019), (2.105, 0.013), (2.233, 0.019)],
        "planning_time_s": [(4.904, 0.230), (7.201, 0.393), (84.56, 0.827), (90.10, 0.892), (72.00, 0.835), (86.61, 1.040)]}},
    ("canonical", "test2"): {"n": 2000, "rows": {
        "place_execution_success": [(0.446, 0.011), (0.535, 0.012), (0.520, 0.012), (0.543, 0.012), (0.533, 0.012), (0.591, 0.011)],
        "temporary_place_stable": [(0.690, 0.021), (0.555, 0.046), (0.608, 0.030), (0.717, 0.032), (0.671, 0.036), (0.742, 0.027)],
        "plan_length": [(3.265, 0.035), (2.323, 0.018), (2.686, 0.025), (2.501, 0.022), (2.419, 0.020), (2.518, 0.023)],
        "planning_time_s": [(4.278, 0.156), (14.84, 0.539), (68.87, 0.657), (99.36, 0.818), (60.05, 0.633), (74.08, 0.732)]}},
    ("packing", "test2"): {"n": 200, "rows": {
        "place_execution_success": [(0.412, 0.017), (0.417, 0.017), (0.395, 0.017), (0.458, 0.017), (0.429, 0.017), (0.465, 0.017)],
        "temporary_place_stable": [(0.704, 0.051), (0.714, 0.125), (0.533, 0.075), (0.750, 0.083), (0.778, 0.101), (0.686, 0.080)],
        "plan_length": [(2.514, 0.036), (2.094, 0.015), (2.247, 0.024), (2.167, 0.020), (2.118, 0.017), (2.193, 0.022)],
        "planning_time_s": [(6.030, 0.237), (8.484, 0.408), (51.61, 1.113), (58.56, 1.064), (50.92, 1.177), (53.35, 1.159)]}},
}
#: Table 6.1 (bin packing, test objects, step and task cost): GT seg. & comp., GT seg. (Test),
#: Percep. (Test), GT seg. & no comp.; n = 200 episodes.
DISSERTATION_ABLATION = {"n": 200, "columns": ("gt", "gt-seg", "learned", "no-completion"), "rows": {
    "place_execution_success": [(0.929, 0.008), (0.747, 0.013), (0.710, 0.014), (0.508, 0.046)],
    "plan_found": [(0.957, 0.006), (0.939, 0.007), (0.941, 0.007), (0.100, 0.009)],
    "temporary_place_stable": [(1.000, 0.000), (1.000, 0.000), (0.826, 0.081), (0.500, 0.500)],
    "planning_time_s": [(35.62, 1.103), (38.68, 1.141), (35.05, 1.077), (15.86, 1.482)]}}
BASELINES = ("none", "step", "gq")
ROW_NAMES = {"place_execution_success": "Place execution success", "temporary_place_stable": "Temporary place stable",
             "plan_found": "Regrasp plan found", "plan_length": "Plan length",
             "planning_time_s": "Regrasp planning time (s)"}


def load_cell(task: str, cost: str, perception: str, objects: str, folder: Path | None = None) -> dict | None:
    """A stored cell's results, or None when it has not been run."""
    from pptutor.paths import results_path
    path = results_path(cell_name(task, cost, perception, objects), ".json", folder)
    return json.loads(path.read_text()) if path.exists() else None


def found_successes(res: dict) -> list[bool]:
    """Per found plan: did it move its object to a goal? (The dissertation's place execution
    success counts regrasp plans that were found, Table 6.1: its success rate exceeds the
    plan-found rate where plans are rare.)"""
    return [bool(p["success"]) for e in res["records"] for p in e["plans"] if p["found"]]


def _rate(k: int, n: int) -> tuple[float, float, int]:
    """(k / n, its binomial standard error, n); NaNs and 0 when n = 0."""
    return (k / n, float(np.sqrt(k / n * (1 - k / n) / n)), n) if n else (float("nan"), float("nan"), 0)


def row_value(res: dict, row: str) -> tuple[float, float, int]:
    """(mean, standard error, n) of a table row from one cell's results; place execution
    success over found plans (:func:`found_successes`)."""
    if row == "place_execution_success":
        v = found_successes(res)
        return _rate(sum(v), len(v))
    r = res[row]
    if row in ("temporary_place_stable", "plan_found"):
        return _rate(r["k"], r["n"])
    return float(r["mean"]), float(r["se"]) if r["n"] > 1 else float("nan"), int(r["n"])


def comparison(task: str, objects: str, folder: Path | None = None) -> dict:
    """Our Table 6.2/6.3/C.3/C.4 for ``task`` and ``objects``: per row and cost (mean, se, n), the
    p-values of each uncertainty-aware cost against the best baseline (success rows), and the
    dissertation's values."""
    cells = {c: load_cell(task, c, "learned", objects, folder) for c in COST_NAMES}
    out = {"task": task, "objects": objects, "rows": {}, "p_values": {}, "best_baseline": {},
           "dissertation": DISSERTATION[(task, objects)], "median_planning_time_s": {}}
    for row in ("place_execution_success", "plan_found", "temporary_place_stable", "plan_length", "planning_time_s"):
        out["rows"][row] = {c: (row_value(r, row) if r else None) for c, r in cells.items()}
    for c, r in cells.items():
        if r:
            out["median_planning_time_s"][c] = r["planning_time_s"]["median"]
    lists = {c: {"place_execution_success": found_successes(r), "temporary_place_stable": r["temporary_stable_list"]}
             for c, r in cells.items() if r}
    for row in ("place_execution_success", "temporary_place_stable"):
        base = {c: out["rows"][row][c] for c in BASELINES if out["rows"][row][c] is not None}
        if not base:
            continue
        best = max(base, key=lambda c: base[c][0] if np.isfinite(base[c][0]) else -1)
        out["best_baseline"][row] = best
        out["p_values"][row] = {c: significance(lists[c][row], lists[best][row])
                                for c in ("mc", "cu", "sp") if c in lists}
    return out


def ablation(folder: Path | None = None) -> dict:
    """Our Table 6.1 (bin packing, step and task cost, test objects) per perception mode."""
    cells = {p: load_cell("packing", "step", p, "test", folder) for p in DISSERTATION_ABLATION["columns"]}
    rows = {}
    for row in DISSERTATION_ABLATION["rows"]:
        rows[row] = {p: (row_value(r, row) if r else None) for p, r in cells.items()}
    return {"rows": rows, "dissertation": DISSERTATION_ABLATION}
