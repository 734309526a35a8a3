"""Success rates of the bottle-to-coaster task over seeded episodes, by stage and failure cause.

Run ``python -m pptutor.experiments.bottle_to_coaster`` (50 episodes per
start condition, two to three minutes on one idle core) or with ``--quick`` (1 per
condition, used by the tests). Writes ``assets/results/bottle_to_coaster.json``:
the command, the seeds, one summary per episode, and per start condition the
rates of Table 4.2's rows (grasp, place, entire task) with failure counts.
"""
from __future__ import annotations

import argparse
import json
from collections import Counter
from pathlib import Path

import numpy as np

from pptutor.progress import progress
from pptutor.tasks.bottle_to_coaster import run_bottle_to_coaster

RESULTS = Path(__file__).resolve().parents[2] / "assets" / "results"


def summarize(episodes: list[dict]) -> dict:
    """Rates (grasp, place given grasp, task) and failure counts of a list of episode summaries."""
    n = len(episodes)
    if n == 0:
        raise ValueError("episodes must not be empty")
    grasps = sum(e["grasp_success"] for e in episodes)
    places = sum(e["place_success"] for e in episodes)
    totals = [e["timings"].get("total", float("nan")) for e in episodes]
    return {
        "n": n,
        "grasp_rate": grasps / n,
        "place_rate_given_grasp": places / grasps if grasps else 0.0,
        "task_rate": sum(e["success"] for e in episodes) / n,
        "failures": dict(sorted(Counter(e["failure"] for e in episodes if e["failure"]).items())),
        "median_wall_s": float(np.median(totals)),
        "median_sim_s": float(np.median([e["sim_time"] for e in episodes])),
    }


def run(n_episodes: int, starts=("upright", "lying"), first_seed: int = 0, verbose: bool = False) -> dict:
    """Run ``n_episodes`` seeds per start condition; return the report dictionary."""
    report = {"command": f"python -m pptutor.experiments.bottle_to_coaster --episodes {n_episodes}",
              "seeds": list(range(first_seed, first_seed + n_episodes)), "conditions": {}}
    for start in starts:
        eps = []
        for seed in progress(report["seeds"], desc=start):
            r = run_bottle_to_coaster(seed, start=start)
            eps.append(r.summary())
            if verbose:
                print(f"{start} seed {seed}: success={r.success} grasp={r.grasp_success} "
                      f"place={r.place_success} failure={r.failure}", flush=True)
        report["conditions"][start] = {"summary": summarize(eps), "episodes": eps}
    return report


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--episodes", type=int, default=50)
    ap.add_argument("--quick", action="store_true", help="1 episode per start condition")
    ap.add_argument("--verbose", action="store_true", help="print one line per episode")
    ap.add_argument("--out", default=str(RESULTS), help="folder for bottle_to_coaster.json")
    args = ap.parse_args(argv)
    n = 1 if args.quick else args.episodes
    report = run(n, verbose=args.verbose)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / ("bottle_to_coaster_quick.json" if args.quick else "bottle_to_coaster.json")
    path.write_text(json.dumps(report, indent=1, default=float) + "\n")
    for start, cond in report["conditions"].items():
        s = cond["summary"]
        print(f"{start}: grasp {s['grasp_rate']:.2f}, place|grasp {s['place_rate_given_grasp']:.2f}, "
              f"task {s['task_rate']:.2f} over {s['n']}; failures {s['failures']}")
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
