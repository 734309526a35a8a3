"""Success rates of the chapter-06 pipeline placing a bottle onto a coaster, by stage and failure cause.

Run ``python -m pptutor.experiments.bottle_to_coaster`` (50 seeded episodes
per start condition and grasp source, five to eight minutes on one idle
core) or with ``--quick`` (one episode each, what the tests run). Writes
``assets/results/bottle_to_coaster.json``: the command, settings, library
version, seeds and wall time, one summary per episode, and per grasp source
and start condition the counts of Table 4.2's rows (grasp, place given a
grasp, entire task) with failure counts.
"""
from __future__ import annotations

import argparse
import time
from collections import Counter
from importlib.metadata import version
from pathlib import Path

import numpy as np

from pptutor.agents.pipeline import run_bottle_to_coaster
from pptutor.paths import RESULTS, save_results
from pptutor.progress import progress

SETTINGS = {"starts": ["upright", "lying"], "grasp_sources": ["geometric", "gpd"]}
QUICK_SETTINGS = {"starts": ["upright", "lying"], "grasp_sources": ["geometric"]}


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


def run(quick: bool = False, out: Path | None = RESULTS, seeds=range(50)) -> dict:
    """Run every seed for each start condition and grasp source; write and return the report.

    ``quick`` runs seed 0 only, geometric grasps, and writes ``bottle_to_coaster_quick.json``;
    ``out=None`` writes nothing.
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
    print(f"wall time {report['wall_time_s']:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
