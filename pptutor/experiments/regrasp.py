"""Regrasp planning with known shapes, executed on the UR5 under physics: Table 6.2's columns.

For one task (``canonical``, ``packing`` or ``bottles``, Sec. 6.4.1) and one
cost (``none``, ``step`` or ``gq``, Sec. 6.4), :func:`evaluate` plays fresh
seeded episodes of the task's gymnasium environment with a
:class:`~pptutor.agents.regrasp_agent.RegraspAgent` and records, per regrasp
plan, the four quantities of Table 6.2:

* place execution success -- the plan moved its object to a goal with no
  grasp failure, no drop and no step the controller could not execute;
* temporary place stable -- per temporary place: after the release the
  object did not move (centre of mass within :data:`STABLE_SHIFT` of where it
  was let go, turned by at most :data:`STABLE_TURN_DEG`; Def. 2.3);
* plan length -- grasps plus places (m of Eq 6.3);
* planning time -- wall-clock seconds of the regrasp planner (sampling, graph
  checks and search, reported apart), measured on the machine that ran it.

With ``physics=False`` plans are made but not executed (a kinematic
evaluation: with known shapes every planned grasp is antipodal and every
place stable by construction, so success means "a plan was found").

CLI: ``python -m pptutor.experiments.regrasp --task canonical --cost gq``
writes ``assets/results/regrasp_<task>_<cost>.json`` (command, settings,
library version, seeds, wall time, per-plan records and the summary);
``--quick`` runs two episodes and writes ``regrasp_<task>_<cost>_quick.json``.
"""
from __future__ import annotations

import argparse
import time
from importlib.metadata import version
from pathlib import Path

import numpy as np

from pptutor.agents.regrasp_agent import RegraspAgent
from pptutor.checks import one_of
from pptutor.envs.tabletop import TabletopEnv, action_pose
from pptutor.geometry.transforms import invert_pose
from pptutor.paths import RESULTS, save_results
from pptutor.planning.costs import make_cost
from pptutor.planning.regrasp_planner import PlannerSettings
from pptutor.progress import progress
from pptutor.stats import format_rate, mean_std, proportion_standard_error

TASKS = ("canonical", "packing", "bottles")
COST_NAMES = ("none", "step", "gq")
STABLE_SHIFT = 0.02      #: m: a stable temporary place moves its COM less than this after release
STABLE_TURN_DEG = 10.0   #: deg: ... and turns less than this
#: Alg 6.1's sizes per task: lying bottles and packed objects have few grasps reachable at their
#: start (most hands would reach under the table), so those tasks sample twice as many per iteration
PLANNER = {"canonical": PlannerSettings(), "packing": PlannerSettings(n_grasps=120),
           "bottles": PlannerSettings(n_grasps=120)}
#: episodes per cost of the stored runs (assets/results/regrasp_<task>_<cost>.json): the defaults reproduce them
EPISODES = {"canonical": 60, "packing": 5, "bottles": 15}
#: The dissertation's baselines (no cost, step cost, GQ), mean and standard error as printed, with its
#: episode counts: Table 6.2 (canonical), Table 6.3 (bin packing), Table C.5 (bottle arrangement).
#: Rows: place execution success, temporary place stable (None: no temporary places made),
#: plan length, regrasp planning time (s). Perceived shapes, kinematic execution in OpenRAVE.
DISSERTATION = {
    "canonical": {"table": "6.2", "episodes": 2000, "rows": {
        "none": [(0.727, 0.010), (0.785, 0.015), (3.061, 0.029), (2.462, 0.061)],
        "step": [(0.777, 0.009), (0.623, 0.067), (2.079, 0.009), (6.413, 0.353)],
        "gq": [(0.856, 0.008), (0.700, 0.031), (2.273, 0.016), (62.19, 0.326)]}},
    "packing": {"table": "6.3", "episodes": 230, "rows": {
        "none": [(0.651, 0.013), (0.784, 0.024), (2.665, 0.031), (4.904, 0.230)],
        "step": [(0.725, 0.012), (0.857, 0.097), (2.038, 0.008), (7.201, 0.393)],
        "gq": [(0.748, 0.012), (0.845, 0.030), (2.293, 0.021), (84.56, 0.827)]}},
    "bottles": {"table": "C.5", "episodes": 500, "rows": {
        "none": [(0.831, 0.012), (0.889, 0.043), (2.122, 0.016), (1.378, 0.032)],
        "step": [(0.824, 0.012), None, (2.000, 0.000), (1.442, 0.045)],
        "gq": [(0.860, 0.011), (0.926, 0.051), (2.061, 0.011), (31.98, 0.181)]}},
}


def make_task(task: str):
    """The tabletop task behind a name of :data:`TASKS`."""
    one_of("task", task, TASKS)
    if task == "canonical":
        from pptutor.tasks.canonical_placement import CanonicalPlacement
        return CanonicalPlacement()
    if task == "packing":
        from pptutor.tasks.bin_packing import BinPacking
        return BinPacking()
    from pptutor.tasks.bottles_on_coasters import BottlesOnCoasters
    return BottlesOnCoasters(bottles=2, coasters=2, start="mixed", t_max=12)


def task_cost(task: str, cost: str):
    """The cost object: packing adds the task cost (pile height in cm, w4 = 1) to step and GQ."""
    one_of("cost", cost, COST_NAMES)
    return make_cost(cost, w4=1.0) if task == "packing" and cost != "none" else make_cost(cost)


def _turn_deg(A: np.ndarray, B: np.ndarray) -> float:
    R = A[:3, :3].T @ B[:3, :3]
    return float(np.degrees(np.arccos(np.clip((np.trace(R) - 1) / 2, -1.0, 1.0))))


def _new_record(plan) -> dict:
    t = plan.scene_times      # over every object the planner tried, not just the one it chose
    return {"found": bool(plan.found), "length": plan.length, "cost": float(plan.cost), "object": plan.object_index,
            "regrasps": plan.n_regrasps, "iterations": plan.iterations, "expanded": t["expanded"],
            "planning_time_s": t["wall_s"], "planning_cpu_s": t["cpu_s"], "setup_s": t["setup_s"],
            "sample_s": t["sample_s"], "graph_s": t["graph_s"], "search_s": t["search_s"],
            "temporary_stable": [], "success": False, "failure": None if plan.found else "no plan",
            "grasp_probabilities": plan.grasp_probabilities}


def run_episode(env: TabletopEnv, agent: RegraspAgent, seed: int, physics: bool = True) -> dict:
    """One episode; returns {"seed", "plans": [per-plan records], "objects_placed", "task_success", ...}.

    The canonical task ends with its first plan, as in Sec. 6.4.2 (one regrasp plan per
    episode); the others re-plan after a failure until the task is done or ``t_max`` actions.
    """
    task = env.unwrapped.task if hasattr(env, "unwrapped") else env.task
    one_plan = task.name == "CanonicalPlacement"
    t0 = time.perf_counter()
    obs, _ = env.reset(seed=int(seed))
    agent.reset()
    agent.episode = int(seed)        # the planner's seeds follow the episode's, not the run order
    records: list[dict] = []
    if not physics:
        plan = agent.plan()
        rec = _new_record(plan)
        rec["success"] = bool(plan.found)
        return {"seed": int(seed), "plans": [rec], "objects_placed": int(plan.found),
                "task_success": bool(plan.found), "wall_s": time.perf_counter() - t0}
    for _ in range(task.t_max):
        n_before = len(agent.plans)
        held, in_hand = task.held, None if task.grasp_in_object is None else task.grasp_in_object.copy()
        action = agent.act(obs)
        if len(agent.plans) > n_before:
            records.append(_new_record(agent.plans[-1]))
            if not agent.plans[-1].found:
                break
        obs, _, terminated, truncated, info = env.step(action)
        ev = info["event"]
        rec = records[-1] if records else None
        if rec is not None and rec["failure"] is None and not rec["success"]:
            if ev["kind"] == "grasp" and not ev["success"]:
                rec["failure"] = ev["cause"] or "grasp failed"
            elif ev["kind"] == "no-op":
                # nothing moved; the agent may retry (a release it aimed could not be reached):
                # a second no-op in a row ends the plan
                if rec.get("_noop"):
                    rec["failure"] = ev["cause"] or "no-op"
                rec["_noop"] = ev["cause"] or "no-op"
                rec["noops"] = rec.get("noops", 0) + 1
            elif ev["kind"] == "temporary place":
                if ev["cause"] is not None:
                    rec["failure"] = ev["cause"]
                else:
                    released = action_pose(action) @ invert_pose(in_hand)
                    T = task.world.object_pose(held)
                    com = task.by_body[held].obj.center_of_mass
                    shift = float(np.linalg.norm((T[:3, :3] - released[:3, :3]) @ com + T[:3, 3] - released[:3, 3]))
                    rec["temporary_stable"].append(bool(shift <= STABLE_SHIFT and _turn_deg(T, released) <= STABLE_TURN_DEG))
            elif ev["kind"] == "place":
                if ev["success"]:
                    rec["success"] = True
                else:
                    rec["failure"] = ev["cause"] or "missed target"
            if ev["kind"] != "no-op":
                rec.pop("_noop", None)
        if terminated or truncated:
            break
        if one_plan and rec is not None and (rec["success"] or rec["failure"] is not None):
            break
    for rec in records:
        last_noop = rec.pop("_noop", None)
        if rec["found"] and not rec["success"] and rec["failure"] is None:
            rec["failure"] = last_noop or "unfinished"
    out = {"seed": int(seed), "plans": records, "objects_placed": len(task.placed),
           "task_success": bool(task.goal_reached()), "actions": task.t, "wall_s": time.perf_counter() - t0}
    if hasattr(task, "packing_height"):
        out["packing_height_m"] = task.packing_height()
    return out


def summarize(episodes: list[dict]) -> dict:
    """Table 6.2's rows with n and standard errors, plus the timing split (graph building = each
    object's planning world, sampling and feasibility checks; search = A*) and search effort."""
    plans = [p for e in episodes for p in e["plans"]]
    found = [p for p in plans if p["found"]]
    temps = [s for p in found for s in p["temporary_stable"]]
    k_succ = sum(p["success"] for p in plans)

    def ms(values):
        m, s = mean_std(values) if len(values) else (float("nan"), float("nan"))
        return {"mean": m, "se": s / np.sqrt(len(values)) if len(values) > 1 else float("nan"), "n": len(values)}

    times = [p["planning_time_s"] for p in plans]
    fails: dict[str, int] = {}
    for p in plans:
        if p["failure"]:
            fails[p["failure"]] = fails.get(p["failure"], 0) + 1
    return {
        "episodes": len(episodes), "plans": len(plans),
        "place_execution_success": {"k": k_succ, "n": len(plans), "rate": k_succ / len(plans) if plans else float("nan"),
                                    "se": proportion_standard_error(k_succ, len(plans)) if plans else float("nan")},
        "plan_found": {"k": len(found), "n": len(plans)},
        "temporary_place_stable": {"k": sum(temps), "n": len(temps),
                                   "rate": sum(temps) / len(temps) if temps else float("nan"),
                                   "se": proportion_standard_error(sum(temps), len(temps)) if temps else float("nan")},
        "plan_length": ms([p["length"] for p in found]),
        "planning_time_s": {**ms(times), "median": float(np.median(times)) if times else float("nan")},
        "planning_cpu_s": {**ms([p["planning_cpu_s"] for p in plans]),
                           "median": float(np.median([p["planning_cpu_s"] for p in plans])) if plans else float("nan")},
        "graph_time_s": {**ms([p["setup_s"] + p["sample_s"] + p["graph_s"] for p in plans]),
                         "median": float(np.median([p["setup_s"] + p["sample_s"] + p["graph_s"] for p in plans]))
                         if plans else float("nan")},
        "search_time_s": {**ms([p["search_s"] for p in plans]),
                          "median": float(np.median([p["search_s"] for p in plans])) if plans else float("nan")},
        "regrasp_fraction": float(np.mean([p["regrasps"] > 0 for p in found])) if found else float("nan"),
        "failures": dict(sorted(fails.items())),
        "task_success": {"k": sum(e["task_success"] for e in episodes), "n": len(episodes)},
        "objects_placed_mean": float(np.mean([e["objects_placed"] for e in episodes])),
        **({"packing_height_cm": ms([100 * e["packing_height_m"] for e in episodes])}
           if episodes and "packing_height_m" in episodes[0] else {}),
    }


def comparison_table(task: str, summaries: dict) -> str:
    """Table 6.2's shape for one task: a row pair per quantity (ours, then the dissertation's),
    a column per cost of :data:`COST_NAMES`. ``summaries[cost]`` is a :func:`summarize` result.

    Our rates print as rate ± standard error, the 95 % Wilson interval and n (plans, or
    temporary places); plan length as mean ± standard error (n plans found); planning time
    as the mean ± standard error of the wall-clock seconds per plan and the median CPU seconds.
    """
    one_of("task", task, TASKS)
    paper = DISSERTATION[task]

    def rate(x):
        return f"{x['rate']:.2f}±{x['se']:.2f} {format_rate(x['k'], x['n'])[5:]}" if x["n"] else "none made"

    def theirs(v, digits=3):
        return "-" if v is None else f"{v[0]:.{digits}f}±{v[1]:.{digits}f}"

    ours = {c: [rate(s["place_execution_success"]), rate(s["temporary_place_stable"]),
                f"{s['plan_length']['mean']:.2f}±{s['plan_length']['se']:.2f} n={s['plan_length']['n']}",
                f"{s['planning_time_s']['mean']:.2f}±{s['planning_time_s']['se']:.2f} (cpu {s['planning_cpu_s']['median']:.2f})"]
            for c, s in summaries.items()}
    names = ("place execution success", "temporary place stable", "plan length m", "planning time s")
    lines = [f"{task + ' task':24s} {'':6s}" + "".join(f"{c:31s}" for c in COST_NAMES)]
    for i, name in enumerate(names):
        lines.append(f"{name:24s} {'ours':6s}" + "".join(f"{ours[c][i]:31s}" for c in COST_NAMES))
        lines.append(f"{'':24s} {'T' + paper['table']:6s}" + "".join(
            f"{theirs(paper['rows'][c][i], 2 if i == 3 and paper['rows'][c][i][0] > 10 else 3):31s}"
            for c in COST_NAMES))
    return "\n".join(line.rstrip() for line in lines)


def evaluate(task: str, cost: str, seeds, physics: bool = True, settings: PlannerSettings | None = None,
             processes: int = 1, desc: str | None = None) -> dict:
    """Plan (and with ``physics`` execute) one episode per seed; Table 6.2's quantities and the records.

    Returns the :func:`summarize` keys at the top level -- ``place_execution_success``,
    ``temporary_place_stable``, ``plan_length``, ``planning_time_s`` (with its
    ``median``), ``graph_time_s``, ``search_time_s``, ``n`` (plans) -- and ``episodes``
    (the per-episode records, under ``records``). ``settings`` default to :data:`PLANNER` of the task.
    """
    seeds = [int(s) for s in seeds]
    env = TabletopEnv(make_task(task))
    settings = PLANNER[task] if settings is None else settings
    agent = RegraspAgent(env.task, task_cost(task, cost), settings, processes=processes, seed=0)
    try:
        eps = [run_episode(env, agent, s, physics) for s in progress(seeds, desc=desc or f"{task}/{cost}")]
    finally:
        env.close()
    summary = summarize(eps)
    return {**summary, "n": summary["plans"], "records": eps, "task": task, "cost": cost,
            "physics": bool(physics)}


def run(quick: bool = False, out: Path | None = RESULTS, seeds=None, tasks=TASKS, costs=COST_NAMES) -> dict:
    """Every (task, cost) cell; writes ``regrasp_<task>_<cost>[_quick].json`` per cell into ``out``."""
    report = {}
    for task in tasks:
        for cost in costs:
            s = list(range(2 if quick else EPISODES[task])) if seeds is None else [int(x) for x in seeds]
            t0 = time.perf_counter()
            res = evaluate(task, cost, s)
            res.update({"command": f"python -m pptutor.experiments.regrasp --task {task} --cost {cost}"
                                   + (" --quick" if quick else f" --episodes {len(s)}"),
                        "library_version": version("pptutor"), "seeds": s, "wall_time_s": time.perf_counter() - t0,
                        "settings": dict(PLANNER[task].__dict__),
                        "machine": "2 shared CPU cores (wall times are indicative)"})
            report[(task, cost)] = res
            if out is not None:
                save_results(f"regrasp_{task}_{cost}" + ("_quick" if quick else ""), res, Path(out))
    return {f"{t}/{c}": v for (t, c), v in report.items()}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", choices=TASKS, default="canonical")
    ap.add_argument("--cost", choices=COST_NAMES, default="step")
    ap.add_argument("--episodes", type=int, default=None, help="seeds 0 .. episodes-1 (default per task)")
    ap.add_argument("--quick", action="store_true", help="two episodes (for tests)")
    ap.add_argument("--out", default=str(RESULTS), help="folder for the JSON results")
    args = ap.parse_args(argv)
    seeds = None if args.episodes is None else range(args.episodes)
    report = run(args.quick, Path(args.out), seeds, (args.task,), (args.cost,))
    for key, r in report.items():
        pe, tp = r["place_execution_success"], r["temporary_place_stable"]
        print(f"{key}: place execution {pe['k']}/{pe['n']}, temporary stable {tp['k']}/{tp['n']}, "
              f"length {r['plan_length']['mean']:.2f}, planning median {r['planning_time_s']['median']:.2f} s, "
              f"failures {r['failures']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
