"""Benchmark: deep HSA against flat DQN on upright pegs on disks (Gualtieri 2021, Sec. 5.3.2, Table 5.1).

Two measurements, both in this one process so that they see the same machine:

1. **Time per decision** -- one overt stage's L sense decisions (images
   sensed and networks evaluated) for standard HSA with L = 3 (192 outputs),
   L = 2 (4,160) and L = 1 (flat DQN, 262,144), and lookahead HSA with L = 3
   (64 candidate images per level), median over scenes.
2. **Wall time to the same return** -- HSA (L = 3) and flat DQN (L = 1)
   train side by side with the experiment's settings
   (:data:`pptutor.experiments.deep_hsa.TRAINING`), one episode at a time,
   always advancing the learner that has used less time, until each has
   HSA reached ``--target`` (mean return of its last 200 episodes; at most
   ``--budget`` seconds) and flat DQN reached it too or used
   ``--flat-factor`` times as long. Returned: the seconds (wall and CPU)
   each needed; a learner that did not get there is reported as "> its
   budget", and the ratio is then a lower bound.

Run: ``.venv/bin/python benchmarks/bench_deep_hsa.py [--budget 300] [--target 2.0] [--flat-factor 3] [--save]``;
``--save`` writes ``assets/results/deep_hsa_bench.json`` (chapter 08 shows it). The machine is
shared: wall seconds include waiting for a core, CPU seconds do not. The last line is the headline:
``hsa_seconds_to_<target>=... flat_seconds_to_<target>=... ratio>=...``.
"""
from __future__ import annotations

import argparse
import json
import time

import numpy as np
import torch

from pptutor.envs.sme_pegs import PegsDomain, pegs_hierarchy
from pptutor.experiments.deep_hsa import TRAINING, WIDTHS
from pptutor.hsa.deep import DeepHSA
from pptutor.hsa.deep_training import Trainer, TrainSettings
from pptutor.paths import save_results

WINDOW = 200


def decision_times(n_scenes: int = 10) -> dict:
    """Median seconds of one overt stage's decisions per configuration (untrained weights: the cost is the same)."""
    dom = PegsDomain()
    out = {}
    for name, L, variant in (("L=3", 3, "standard"), ("L=2", 2, "standard"), ("L=1 (flat DQN)", 1, "standard"),
                             ("L=3 lookahead", 3, "lookahead")):
        h = pegs_hierarchy(L)
        agent = DeepHSA(h, variant, widths=WIDTHS, capacity=1)
        times = []
        for s in range(n_scenes):
            dom.reset(s)
            pts = dom.points()
            t0 = time.perf_counter()
            agent.decide(pts, False, None, 0, 0.0, np.random.default_rng(s))
            times.append(time.perf_counter() - t0)
        out[name] = {"seconds": float(np.median(times)), "outputs": h.n_outputs(False), "levels": L,
                     "variant": variant}
    return out


def side_by_side(budget: float, target: float, seed: int = 0, flat_factor: float = 3.0) -> dict:
    """Train HSA (L=3) and flat DQN (L=1) alternately, always advancing the one that used less time.

    HSA stops when it reaches ``target`` (or after ``budget`` s); flat DQN then goes on until it reaches
    the target or has used ``flat_factor`` times HSA's time to it (``budget`` s if HSA never got there).
    """
    sched = dict(TRAINING["pegs"])
    capacity, lr, wd = sched.pop("capacity"), sched.pop("lr"), sched.pop("weight_decay")
    settings = TrainSettings(**sched)
    learners = {}
    for name, L in (("HSA L=3", 3), ("flat DQN L=1", 1)):
        agent = DeepHSA(pegs_hierarchy(L), seed=seed, lr=lr, weight_decay=wd, capacity=capacity, widths=WIDTHS)
        learners[name] = {"trainer": Trainer(agent, PegsDomain(), settings, seed), "cpu": 0.0,
                          "curve": [], "reached": None}
    def limit(name: str) -> float:
        hsa = learners["HSA L=3"]["reached"]
        if name == "HSA L=3":
            return hsa["wall"] if hsa else budget
        return flat_factor * hsa["wall"] if hsa else budget

    while True:
        live = [k for k, v in learners.items()
                if not v["trainer"].done and v["reached"] is None and v["trainer"].seconds < limit(k)]
        if not live:
            break
        name = min(live, key=lambda k: learners[k]["trainer"].seconds)
        rec = learners[name]
        tr = rec["trainer"]
        c0 = time.process_time()
        tr.step()
        rec["cpu"] += time.process_time() - c0
        window = tr.log.returns[-WINDOW:]
        mean = float(np.mean(window))
        if tr.episode % 25 == 0:
            rec["curve"].append([tr.episode, tr.seconds, rec["cpu"], mean])
        if rec["reached"] is None and len(window) == WINDOW and mean >= target:
            rec["reached"] = {"episode": tr.episode, "wall": tr.seconds, "cpu": rec["cpu"]}
    out = {}
    for name, rec in learners.items():
        tr = rec["trainer"]
        out[name] = {"episodes": tr.episode, "wall": tr.seconds, "cpu": rec["cpu"], "reached": rec["reached"],
                     "final_window_mean": float(np.mean(tr.log.returns[-WINDOW:])), "curve": rec["curve"]}
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--budget", type=float, default=300.0, help="most seconds of training for HSA")
    p.add_argument("--flat-factor", type=float, default=3.0, help="flat DQN's budget in units of HSA's time "
                   "to the target")
    p.add_argument("--target", type=float, default=2.0, help="mean return (last 200 episodes) to reach")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--save", action="store_true", help="write assets/results/deep_hsa_bench.json")
    args = p.parse_args()
    torch.set_num_threads(1)
    torch.use_deterministic_algorithms(True)
    started = time.perf_counter()
    dec = decision_times()
    for name, r in dec.items():
        print(f"decision {name}: {r['outputs']} outputs, {1e3 * r['seconds']:.1f} ms per overt stage")
    race = side_by_side(args.budget, args.target, args.seed, args.flat_factor)
    for name, r in race.items():
        got = f"{r['reached']['wall']:.0f} s" if r["reached"] else f"> {r['wall']:.0f} s (not reached)"
        print(f"{name}: {r['episodes']} episodes in {r['wall']:.0f} s wall ({r['cpu']:.0f} s CPU), "
              f"last-{WINDOW} mean return {r['final_window_mean']:.2f}, time to {args.target}: {got}")
    hsa, flat = race["HSA L=3"], race["flat DQN L=1"]
    t_h = hsa["reached"]["wall"] if hsa["reached"] else float("nan")
    t_f = flat["reached"]["wall"] if flat["reached"] else flat["wall"]
    bound = ">=" if not flat["reached"] else "="
    if args.save:
        save_results("deep_hsa_bench", {
            "command": "python benchmarks/bench_deep_hsa.py --budget {} --target {} --flat-factor {} --seed {} "
                       "--save".format(args.budget, args.target, args.flat_factor, args.seed),
            "budget": args.budget, "flat_factor": args.flat_factor, "target": args.target, "window": WINDOW, "seed": args.seed,
            "weight_decay": TRAINING["pegs"]["weight_decay"],
            "decision_times": dec, "side_by_side": race, "wall_seconds": time.perf_counter() - started,
            "machine": "2 shared CPU cores (other jobs running), torch 1 thread"})
    print(f"hsa_seconds_to_{args.target}={t_h:.0f} flat_seconds_to_{args.target}={t_f:.0f}"
          f"{'+' if not flat['reached'] else ''} ratio{bound}{t_f / t_h:.1f}")


if __name__ == "__main__":
    main()
