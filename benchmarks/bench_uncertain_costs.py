"""Time to score grasps with each chapter-10 cost (GQ, MC, CU, SP), as ratios to GQ in the same run.

On ``--scenes`` canonical test scenes perceived with the learned networks,
grasps are sampled on every perceived object and each cost computes g_i for
all of them (MC includes drawing its ``--samples`` shape samples per scene,
which the planner does once per plan). Reported: seconds per grasp per cost
and the ratio to GQ. The machine may be shared: the ratios are the figure to
read, not the absolute times.

Run: .venv/bin/python benchmarks/bench_uncertain_costs.py [--scenes 3] [--samples 16]
The last line is the headline: seconds per grasp per cost and the ratio to GQ.
"""
from __future__ import annotations

import argparse
import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from pptutor.experiments.uncertain_demo import SCORED_COSTS, perceive_demo, score_grasps  # noqa: E402
from pptutor.perception.pointnet import deterministic  # noqa: E402


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenes", type=int, default=3)
    ap.add_argument("--samples", type=int, default=16)
    ap.add_argument("--grasps", type=int, default=60)
    args = ap.parse_args(argv)
    deterministic(0)
    total = {c: 0.0 for c in SCORED_COSTS}
    n = 0
    for seed in range(args.scenes):
        r = score_grasps(perceive_demo("canonical", "test", seed), args.grasps, args.samples, seed=seed)
        n += len(r["labels"])
        for c in SCORED_COSTS:
            total[c] += r["times_s"][c]
    per = {c: total[c] / max(n, 1) for c in SCORED_COSTS}
    print(f"{n} grasps on {args.scenes} scenes, MC with {args.samples} shape samples")
    print("headline: " + ", ".join(f"{c.upper()} {per[c] * 1e3:.2f} ms/grasp ({per[c] / per['gq']:.1f}x GQ)"
                                   for c in SCORED_COSTS))
    return per


if __name__ == "__main__":
    main()
