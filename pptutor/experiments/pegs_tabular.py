"""Full-size tabular pegs-on-disks experiments (Gualtieri 2021, Sec. 5.3.1, Fig 5.7, Theorem 5.2).

Run: ``.venv/bin/python -m pptutor.experiments.pegs_tabular`` (roughly 5 to 20
minutes on one core, depending on load; the JSON records seconds per run) or
with ``--quick`` (seconds; what the test runs). Writes
``assets/results/pegs_tabular.npz`` (learning-curve summaries and timings) and
``assets/results/pegs_tabular.json`` (settings, seeds, command, Q* checks).

* Fig 5.7 left: standard HSA vs the faulty sensor, m=16, n=3, L=4, Sarsa.
* Fig 5.7 right: standard vs lookahead HSA vs deictic image mapping (L=1).
* Time to choose one overt action for one episode as m grows, standard vs deictic.
* Theorem 5.2 checked exactly on m=4 (n=1: every disk layout; n=2: a random
  subset of disk layouts), standard and faulty sensors.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from pptutor.hsa.evaluation import action_selection_seconds, learning_curves
from pptutor.hsa.qstar import check_q_irrelevance

FULL = dict(m=16, n=3, seeds=list(range(10)),
            episodes={"standard": 300_000, "faulty": 300_000, "lookahead": 50_000, "deictic": 20_000},
            timing_m=[2, 4, 8, 16, 32, 64], q_checks=[(4, 1, None), (4, 2, 60)])
ALPHA, BATCH = 0.5, 256  # Sarsa step size and episodes played side by side (the trainer's defaults)
QUICK = dict(m=4, n=1, seeds=[0, 1], episodes={"standard": 2000, "faulty": 2000, "lookahead": 1000, "deictic": 1000},
             timing_m=[2, 4], q_checks=[(2, 1, None), (2, 2, None)])


def run(settings: dict, out_dir: Path, stem: str = "pegs_tabular", progress: bool = True) -> dict:
    """Run every experiment in ``settings`` and write ``stem``.npz/.json under ``out_dir``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    arrays: dict[str, np.ndarray] = {}
    meta: dict = {"command": "python -m pptutor.experiments.pegs_tabular" + (" --quick" if settings is QUICK else ""),
                  "m": settings["m"], "n": settings["n"], "seeds": settings["seeds"],
                  "episodes": settings["episodes"], "learner": "sarsa", "alpha": ALPHA, "batch": BATCH,
                  "segment": 1000, "runs": {}}
    for variant, n_ep in settings["episodes"].items():
        start = time.perf_counter()
        seg = min(1000, n_ep)
        c = learning_curves(settings["m"], settings["n"], variant, settings["seeds"], n_ep, segment=seg,
                            learner="sarsa", alpha=ALPHA, batch=BATCH)
        arrays[f"{variant}_segments"] = c.segments.astype(np.float32)
        arrays[f"{variant}_log_bins"] = c.log_bins.astype(np.float32)
        arrays[f"{variant}_edges"] = c.edges
        meta["runs"][variant] = {"episodes": n_ep, "segment": seg, "final_mean": float(c.final.mean()),
                                 "final_std": float(c.final.std()), "seconds_per_run": float(c.seconds.mean()),
                                 "n_values": int(c.n_values.mean())}
        if progress:
            print(f"{variant}: final {c.final.mean():.3f} +- {c.final.std():.3f}, "
                  f"{time.perf_counter() - start:.0f} s", flush=True)
    ms = settings["timing_m"]
    arrays["timing_m"] = np.array(ms)
    for variant in ("standard", "deictic"):
        arrays[f"timing_{variant}"] = np.array([action_selection_seconds(m, variant, n=1) for m in ms])
    meta["q_star"] = []
    for m, n, cap in settings["q_checks"]:
        for variant in ("standard", "faulty"):
            rep = check_q_irrelevance(m, n, variant=variant, max_disk_layouts=cap, seed=0)
            meta["q_star"].append({"m": m, "n": n, "variant": variant, "disk_layouts": rep.n_disk_layouts,
                                   "states": rep.n_states, "observations": rep.n_observations,
                                   "conflicting": rep.n_conflicting, "holds": rep.holds,
                                   "counterexample": rep.counterexample})
            if progress:
                print(f"Q* check m={m} n={n} {variant}: holds={rep.holds} over {rep.n_states} states", flush=True)
    np.savez_compressed(out_dir / f"{stem}.npz", **arrays)
    (out_dir / f"{stem}.json").write_text(json.dumps(meta, indent=1))
    return meta


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="tiny sizes (seconds), for tests")
    parser.add_argument("--out", default="assets/results", help="output folder")
    args = parser.parse_args(argv)
    run(QUICK if args.quick else FULL, Path(args.out), stem="pegs_tabular_quick" if args.quick else "pegs_tabular")
    return 0


if __name__ == "__main__":
    sys.exit(main())
