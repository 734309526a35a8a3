"""Tabular pegs-on-disks experiments (Gualtieri 2021, Sec. 5.3.1, Fig 5.7, Theorem 5.2).

Run: ``python -m pptutor.experiments.pegs_tabular`` (36 minutes on one core of
a shared, busy 2-core machine; the results record the wall time) or with
``--quick`` (seconds; what the test runs). Writes
``assets/results/pegs_tabular.npz`` (learning-curve summaries and timings) and
``assets/results/pegs_tabular.json`` (settings, seeds, library version,
command, wall times, summaries, Q* checks, exact policy returns).

* Fig 5.7 left: standard HSA vs the faulty sensor, m=16, n=3, L=4, Sarsa.
* Fig 5.7 right: standard vs lookahead HSA vs deictic image mapping (L=1).
* The same left panel on a smaller grid run much longer (m=8, n=2, 400,000
  episodes), to see where the two sensors end up.
* Time to choose one overt action for one episode as m grows, standard vs deictic.
* Theorem 5.2 checked exactly on m=4 (n=1: every disk layout; n=2: a random
  subset of disk layouts), standard and faulty sensors.
* What the faulty sensor allows: the exact return of an observation-only
  policy (:func:`pptutor.hsa.exact_policy.two_peg_policy`) over every initial
  layout of m=4, n=2, and over random layouts of m=8 and m=16.

Sarsa runs use ``alpha = 0.5`` and 256 episodes side by side (the trainer's
defaults); ``--seeds`` replaces the seed list (e.g. ``--seeds 0 1`` for a shorter run).
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import time
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Sequence

import numpy as np

from pptutor.checks import seed as seed_check
from pptutor.hsa.evaluation import action_selection_seconds, variant_curves
from pptutor.hsa.exact_policy import exact_policy_return, sampled_policy_return, two_peg_policy
from pptutor.hsa.qstar import check_q_irrelevance
from pptutor.paths import ROOT, RESULTS, results_path, save_results
from pptutor.progress import progress
from pptutor.stats import mean_std

ALPHA, BATCH, SEGMENT = 0.5, 256, 1000
FULL = dict(m=16, n=3, seeds=list(range(10)),
            episodes={"standard": 300_000, "faulty": 300_000, "lookahead": 50_000, "deictic": 20_000},
            small=dict(m=8, n=2, episodes=400_000),
            timing_m=[2, 4, 8, 16, 32, 64], q_checks=[(4, 1, None), (4, 2, 60)],
            policy_exact=[(4, 2)], policy_sampled=[(8, 2, 100_000), (16, 2, 100_000)])
QUICK = dict(m=4, n=1, seeds=[0, 1],
             episodes={"standard": 2000, "faulty": 2000, "lookahead": 1000, "deictic": 1000},
             small=dict(m=4, n=2, episodes=2000),
             timing_m=[2, 4], q_checks=[(2, 1, None), (2, 2, None)],
             policy_exact=[(2, 2)], policy_sampled=[(4, 2, 1000)])


def _library_version() -> dict:
    """The installed pptutor version and, when run from a git checkout, its commit."""
    try:
        pkg = version("pptutor")
    except PackageNotFoundError:  # pragma: no cover - running from a bare source tree
        pkg = None
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True,
                                timeout=10).stdout.strip() or None
    except (OSError, subprocess.SubprocessError):  # pragma: no cover
        commit = None
    return {"pptutor": pkg, "git_commit": commit}


def _curves(m: int, n: int, variant: str, seeds: list[int], n_ep: int, arrays: dict, prefix: str) -> dict:
    """Train one variant on every seed; store its curves in ``arrays`` and return its summary."""
    start = time.perf_counter()
    seg = min(SEGMENT, n_ep)
    c = variant_curves(m, n, variant, seeds, n_ep, segment=seg, learner="sarsa", alpha=ALPHA, batch=BATCH)
    arrays[f"{prefix}{variant}_segments"] = c.segments.astype(np.float32)
    arrays[f"{prefix}{variant}_log_bins"] = c.log_bins.astype(np.float32)
    arrays[f"{prefix}{variant}_edges"] = c.edges
    mean, std = mean_std(c.final)
    return {"episodes": n_ep, "segment": seg, "final_mean": mean, "final_std": std,
            "final_per_seed": [float(x) for x in c.final], "seconds_per_run": float(c.seconds.mean()),
            "n_values": int(c.n_values.mean()), "wall_seconds": time.perf_counter() - start}


def _policy_record(res, how: str) -> dict:
    return {"m": res.m, "n": res.n, "variant": res.variant, "layouts": how, "n_layouts": res.n_layouts,
            "mean_return": res.mean_return, "n_below_optimum": res.n_below_optimum,
            "reaches_optimum": res.reaches_optimum}


def run(quick: bool = False, out: Path = RESULTS, seeds: Sequence[int] | None = None) -> dict:
    """Run every experiment of the module docstring; write ``pegs_tabular[_quick].json/.npz`` under ``out``.

    Returns the JSON record (settings, seeds, version, wall time, command and results).
    """
    settings = QUICK if quick else FULL
    seeds = [seed_check("seeds", s) for s in (settings["seeds"] if seeds is None else seeds)]
    if not seeds:
        raise ValueError("seeds must name at least one seed")
    stem = "pegs_tabular_quick" if quick else "pegs_tabular"
    command = "python -m pptutor.experiments.pegs_tabular" + (" --quick" if quick else "")
    if seeds != settings["seeds"]:
        command += " --seeds " + " ".join(map(str, seeds))
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    m, n, small = settings["m"], settings["n"], settings["small"]
    meta: dict = {"command": command, "version": _library_version(), "m": m, "n": n, "seeds": seeds,
                  "episodes": settings["episodes"], "learner": "sarsa", "alpha": ALPHA, "batch": BATCH,
                  "segment": SEGMENT, "small": dict(small), "runs": {}, "small_runs": {}}
    arrays: dict[str, np.ndarray] = {}
    jobs = [("runs", m, n, v, e, "") for v, e in settings["episodes"].items()]
    jobs += [("small_runs", small["m"], small["n"], v, small["episodes"], "small_") for v in ("standard", "faulty")]
    for section, mm, nn, variant, n_ep, prefix in progress(jobs, desc="pegs_tabular"):
        meta[section][variant] = _curves(mm, nn, variant, seeds, n_ep, arrays, prefix)
    ms = settings["timing_m"]
    arrays["timing_m"] = np.array(ms)
    for variant in ("standard", "deictic"):
        arrays[f"timing_{variant}"] = np.array([action_selection_seconds(mm, variant, n=1) for mm in ms])
    meta["q_star"] = []
    for mm, nn, cap in settings["q_checks"]:
        for variant in ("standard", "faulty"):
            rep = check_q_irrelevance(mm, nn, variant=variant, max_disk_layouts=cap, seed=0)
            meta["q_star"].append({"m": mm, "n": nn, "variant": variant, "disk_layouts": rep.n_disk_layouts,
                                   "states": rep.n_states, "observations": rep.n_observations,
                                   "conflicting": rep.n_conflicting, "holds": rep.holds,
                                   "counterexample": rep.counterexample})
    meta["two_peg_policy"] = []
    for variant in ("faulty", "standard"):
        for mm, nn in settings["policy_exact"]:
            meta["two_peg_policy"].append(_policy_record(exact_policy_return(two_peg_policy, mm, nn, variant),
                                                         "all"))
        for mm, nn, k in settings["policy_sampled"]:
            res = sampled_policy_return(two_peg_policy, mm, nn, k, seed=0, variant=variant)
            meta["two_peg_policy"].append(_policy_record(res, "random, seed 0"))
    meta["wall_seconds"] = time.perf_counter() - started
    np.savez_compressed(results_path(stem, ".npz", out), **arrays)
    save_results(stem, meta, out)
    return meta


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="tiny sizes (seconds), for tests")
    parser.add_argument("--out", type=Path, default=RESULTS, help="output folder (default: assets/results)")
    parser.add_argument("--seeds", type=int, nargs="+", default=None, help="seeds (default: 0..9, quick: 0 1)")
    args = parser.parse_args(argv)
    meta = run(quick=args.quick, out=args.out, seeds=args.seeds)
    for section in ("runs", "small_runs"):
        for variant, r in meta[section].items():
            print(f"{section} {variant}: last {r['segment']} episodes {r['final_mean']:.3f} +- "
                  f"{r['final_std']:.3f} over {len(meta['seeds'])} seeds", flush=True)
    print(f"wall time {meta['wall_seconds']:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
