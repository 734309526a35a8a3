"""Success rates of the chapter-06 pipeline placing bottles onto coasters, by stage and failure cause.

Run ``python -m pptutor.experiments.bottle_to_coaster`` or with ``--quick``
(one episode per condition, what the tests run). Two parts:

* one bottle, one coaster (Table 4.2's first column): 50 seeded episodes per
  start condition (upright, lying) and grasp source (geometric, GPD-style),
  through :func:`~pptutor.agents.pipeline.run_bottle_to_coaster`;
* two bottles, two coasters, upright with probability 1/3 (Sec. 5.3.3,
  Table 5.5 and Table 6.5's setting): 30 episodes of the
  :class:`~pptutor.agents.scripted.ScriptedPipeline` agent on
  ``pptutor/BottlesOnCoasters-v0`` with ``t_max`` = 4, without and with
  three distractor blocks (Fig. 5.11).

Writes ``assets/results/bottle_to_coaster.json``: the command, settings,
library version, seeds and wall time, one summary per episode, and the
counts behind every rate (grasp, place, entire task) with failure counts.
The full run takes about 20 minutes of one idle core.
"""
from __future__ import annotations

import argparse
import time
from collections import Counter
from importlib.metadata import version
from pathlib import Path

import numpy as np

from pptutor.agents.base import run_episode
from pptutor.agents.pipeline import run_bottle_to_coaster
from pptutor.agents.scripted import ScriptedPipeline
from pptutor.envs.tabletop import TabletopEnv
from pptutor.paths import RESULTS, save_results
from pptutor.progress import progress
from pptutor.tasks.bottles_on_coasters import BottlesOnCoasters
from pptutor.tasks.outcome import Outcome, summarize_outcomes

SETTINGS = {"starts": ["upright", "lying"], "grasp_sources": ["geometric", "gpd"],
            "two_bottles": {"episodes": 30, "distractors": [0, 3], "start": "mixed", "t_max": 4}}
QUICK_SETTINGS = {"starts": ["upright", "lying"], "grasp_sources": ["geometric"],
                  "two_bottles": {"episodes": 1, "distractors": [0], "start": "mixed", "t_max": 4}}


def summarize(episodes: list[dict]) -> dict:
    """Counts and rates (grasp, place given grasp, task) and failure counts of a list of episode summaries."""
    n = len(episodes)
    if n == 0:
        raise ValueError("episodes must not be empty")
    grasps = sum(e["grasp_success"] for e in episodes)
    places = sum(e["place_success"] for e in episodes)
    tasks = sum(e["success"] for e in episodes)
    totals = [e["timings"].get("total", float("nan")) for e in episodes]
    return {
        "n": n, "grasps": grasps, "places": places, "successes": tasks,
        "grasp_rate": grasps / n,
        "place_rate_given_grasp": places / grasps if grasps else 0.0,
        "task_rate": tasks / n,
        "failures": dict(sorted(Counter(e["failure"] for e in episodes if e["failure"]).items())),
        "median_wall_s": float(np.median(totals)),
        "median_sim_s": float(np.median([e["sim_time"] for e in episodes])),
    }


def two_bottle_episodes(seeds, distractors: int, start: str = "mixed", t_max: int = 4) -> dict:
    """The scripted pipeline on 2 bottles and 2 coasters: per-episode outcomes and their Table 4.2 rows."""
    env = TabletopEnv(BottlesOnCoasters(bottles=2, coasters=2, start=start, distractors=distractors, t_max=t_max))
    agent = ScriptedPipeline(env.task)
    episodes = []
    try:
        for s in progress(list(seeds), desc=f"2 bottles, {distractors} distractors"):
            log = run_episode(env, agent, seed=int(s))
            episodes.append({"seed": int(s), "return": log.total_reward, **log.info["outcome"]})
    finally:
        env.close()
    outcomes = [Outcome(**{k: v for k, v in e.items() if k not in ("seed", "return")}) for e in episodes]
    return {"summary": summarize_outcomes(outcomes), "episodes": episodes}


def run(quick: bool = False, out: Path | None = RESULTS, seeds=range(50)) -> dict:
    """Run every part of the experiment (see the module docstring); write and return the report.

    ``seeds`` are the one-bottle episodes' seeds; the two-bottle part uses
    seeds 0..29. ``quick`` runs one episode per condition, geometric grasps,
    and writes ``bottle_to_coaster_quick.json``; ``out=None`` writes nothing.
    """
    settings = QUICK_SETTINGS if quick else SETTINGS
    seeds = [0] if quick else [int(s) for s in seeds]
    t0 = time.perf_counter()
    report = {"command": "python -m pptutor.experiments.bottle_to_coaster" + (" --quick" if quick else ""),
              "library_version": version("pptutor"), "settings": settings, "seeds": seeds, "runs": {}}
    for source in settings["grasp_sources"]:
        report["runs"][source] = {}
        for start in settings["starts"]:
            eps = [run_bottle_to_coaster(s, start=start, grasp_source=source).summary()
                   for s in progress(seeds, desc=f"{source}/{start}")]
            report["runs"][source][start] = {"summary": summarize(eps), "episodes": eps}
    two = settings["two_bottles"]
    report["two_bottles"] = {f"{d} distractors": two_bottle_episodes(range(two["episodes"]), d, two["start"], two["t_max"])
                             for d in two["distractors"]}
    report["wall_time_s"] = time.perf_counter() - t0
    if out is not None:
        save_results("bottle_to_coaster_quick" if quick else "bottle_to_coaster", report, Path(out))
    return report


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=50, help="seeds 0 .. episodes-1 per condition")
    ap.add_argument("--quick", action="store_true", help="one episode per start condition (for tests)")
    ap.add_argument("--out", default=str(RESULTS), help="folder for bottle_to_coaster.json")
    args = ap.parse_args(argv)
    report = run(quick=args.quick, out=Path(args.out), seeds=range(args.episodes))
    for source, runs in report["runs"].items():
        for start, cond in runs.items():
            s = cond["summary"]
            print(f"{source}/{start}: grasp {s['grasp_rate']:.2f}, place|grasp {s['place_rate_given_grasp']:.2f}, "
                  f"task {s['task_rate']:.2f} over {s['n']}; failures {s['failures']}")
    for name, part in report["two_bottles"].items():
        rows = part["summary"]["rows"]
        print(f"2 bottles, {name}: " + ", ".join(f"{r} {v['k']}/{v['n']}" for r, v in rows.items())
              + f"; bottles placed per episode {part['summary']['objects_placed_mean']:.2f}")
    print(f"wall time {report['wall_time_s']:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
