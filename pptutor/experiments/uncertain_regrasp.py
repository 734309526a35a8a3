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
    python -m pptutor.experiments.uncertain_regrasp --task canonical --cost sp --episodes 60
    python -m pptutor.experiments.uncertain_regrasp --table costs    # every cost, one task/object set
    python -m pptutor.experiments.uncertain_regrasp --quick          # the smallest setting (tests)

Results: ``assets/results/uncertain_regrasp_<task>_<objects>_<perception>_<cost>.json``
(command, settings, version, seeds, wall time, episodes and summary),
``uncertain_regrasp_perception.json`` and ``uncertain_regrasp_training.json``.
"""
from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import time
from importlib.metadata import version
from pathlib import Path

import numpy as np
from scipy import stats

from pptutor.agents.regrasp_agent import RegraspAgent
from pptutor.checks import nonneg_int, one_of, positive_int
from pptutor.envs.tabletop import TabletopEnv
from pptutor.experiments.regrasp import run_episode, summarize
from pptutor.experiments.uncertain_data import OBJECT_SETS, TASK_NAMES, data_dir, fixture_footprints, make_scene_task
from pptutor.paths import RESULTS, save_results
from pptutor.perception.learned_models import load_model
from pptutor.perception.scene_perception import perceive_scene
from pptutor.perception.sensing import cloud_from_observation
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
EPISODES = {"canonical": 40, "packing": 6}
OBSTACLE_POINTS = 1500       #: sensed points kept over the fixtures (objects already placed)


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
        cloud = cloud_from_observation(task.observe())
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
    env = TabletopEnv(make_scene_task(task, objects))
    cost_obj = make_any_cost(cost, w4=task_weight(task, cost))
    perceive = UncertainPerception(perception, cost_obj, n_samples, seed=0)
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
    return float(stats.ttest_ind(a, b, equal_var=True, alternative="greater").pvalue)


def save_cell(res: dict, quick: bool, out: Path | None, wall: float, seeds, processes: int) -> None:
    if out is None:
        return
    name = cell_name(res["task"], res["cost"], res["perception"], res["objects"]) + ("_quick" if quick else "")
    cmd = (f"python -m pptutor.experiments.uncertain_regrasp --task {res['task']} --cost {res['cost']} "
           f"--perception {res['perception']} --objects {res['objects']} "
           + ("--quick" if quick else f"--episodes {len(seeds)} --processes {processes}"))
    save_results(name, {**res, "command": cmd, "library_version": version("pptutor"), "seeds": list(seeds),
                        "wall_time_s": wall, "settings": {**PLANNER.__dict__, "mc_samples": MC_SAMPLES},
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
