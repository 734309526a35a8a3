"""Benchmark: tabular standard HSA on pegs on disks, m=16, n=3, L=4 (Gualtieri 2021, Sec. 5.3.1).

Wall time until the mean return over a 2,000-episode window reaches 2.9 (the
optimum is 3), from a fresh seed, on one core:

1. ours -- :func:`pptutor.hsa.tabular.train_pegs_on_disks` (vectorized, alpha=0.5);
2. the original code's settings (Sarsa, alpha=0.02, the same optimistic values, greedy; the
   dissertation gives no step size, these are from mgualti/Seq6DofManip,
   PegsOnDisksTabular/python/train_params_hsa.py) in our vectorized representation;
3. the original code's settings in a one-episode-at-a-time, dictionary-keyed
   Sarsa written the straightforward way (tuples as keys, Python loops); it runs
   for a bounded time only and its time to 2.9 is extrapolated from its
   episodes per second and the episode count of run 2 (same algorithm).

Run: ``.venv/bin/python benchmarks/bench_pegs_tabular.py [--seed S] [--dict-seconds 20]``; the
numbers are also written to ``assets/results/pegs_tabular_bench.json`` (the chapter shows them).
The last line is the headline: ``seconds_to_2.9=<float> episodes=<int>``.
"""
from __future__ import annotations

import argparse
import json
import random
import time
from pathlib import Path

import numpy as np

from pptutor.hsa.tabular import train_pegs_on_disks

M, N, T_MAX, ALPHA_DISS = 16, 3, 6, 0.02   # ALPHA_DISS: the original code's step size (see the docstring)


def dict_sarsa(seconds: float, seed: int) -> tuple[int, float]:
    """Straightforward dictionary Sarsa for ``seconds``; returns (episodes, mean return of the last 1000)."""
    rng = random.Random(seed)
    L, hand = 4, M ** 3
    init = [float(np.ceil((T_MAX - t) / 2)) for t in range(T_MAX)]
    Q: dict = {}

    def coords(c):
        return (c // (M * M), (c // M) % M, c % M)

    def observe(pegs, disks, focus, level, t, h):
        side = M >> (level + 1)
        p, d, counts = [False] * 8, [False] * 8, [0] * 8
        for c in set(pegs) | disks:                  # every occupied cell once (placed pairs share one)
            if c == hand:
                continue
            x = coords(c)
            rel = [x[i] - focus[i] for i in range(3)]
            if not all(0 <= r < 2 * side for r in rel):
                continue
            a = 4 * (rel[0] // side) + 2 * (rel[1] // side) + rel[2] // side
            counts[a] += 1
            if c in disks:
                d[a] = d[a] or c not in pegs         # unoccupied disk
            else:
                p[a] = True                          # a peg off every disk
        return (level, t, h, tuple(p), tuple(d), tuple(k < side ** 3 for k in counts))

    def decide(pegs, disks, t):
        h = hand in pegs
        focus, keys = (0, 0, 0), []
        for level in range(L):
            o = observe(pegs, disks, focus, level, t, h)
            vals = [Q.setdefault((o, a), init[t]) for a in range(8)]
            top = max(vals)
            a = rng.choice([i for i, v in enumerate(vals) if v == top])
            keys.append((o, a))
            side = M >> (level + 1)
            focus = (focus[0] + side * (a >> 2), focus[1] + side * ((a >> 1) & 1), focus[2] + side * (a & 1))
        return keys, (focus[0] * M + focus[1]) * M + focus[2]

    episodes, returns, start = 0, [], time.perf_counter()
    while time.perf_counter() - start < seconds:
        cells = rng.sample(range(hand), 2 * N)
        pegs, disks, total = cells[:N], set(cells[N:]), 0.0
        keys, cell = decide(pegs, disks, 0)
        for t in range(T_MAX):
            r = 0.0
            if hand in pegs:
                if cell not in pegs:
                    pegs[pegs.index(hand)] = cell
                    r = 1.0 if cell in disks else 0.0
            elif cell in pegs:
                pegs[pegs.index(cell)] = hand
                r = -1.0 if cell in disks else 0.0
            total += r
            nxt = decide(pegs, disks, t + 1) if t + 1 < T_MAX else (None, None)
            targets = [Q[k] for k in keys[1:]] + [r + (Q[nxt[0][0]] if nxt[0] else 0.0)]
            for k, y in zip(keys, targets):
                Q[k] += ALPHA_DISS * (y - Q[k])
            keys, cell = nxt
        episodes += 1
        returns.append(total)
    return episodes, float(np.mean(returns[-1000:]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=2026)
    parser.add_argument("--dict-seconds", type=float, default=20.0)
    parser.add_argument("--max-episodes", type=int, default=1_500_000)
    parser.add_argument("--out", default="",
                        help="where to record the numbers, e.g. assets/results/pegs_tabular_bench.json "
                             "(default: nowhere, so `make bench` leaves the stored record alone)")
    args = parser.parse_args()

    base = train_pegs_on_disks(M, N, "standard", n_episodes=args.max_episodes, seed=args.seed,
                               alpha=ALPHA_DISS, batch=1024, target_return=2.9, window=2000)
    print(f"dissertation settings (alpha={ALPHA_DISS}), vectorized: seconds_to_2.9="
          f"{base.seconds_to_target:.1f} episodes={base.episodes_to_target}", flush=True)

    eps, last = dict_sarsa(args.dict_seconds, args.seed)
    rate = eps / args.dict_seconds
    need = base.episodes_to_target or args.max_episodes
    print(f"dissertation settings, dict-based one episode at a time: {eps} episodes in "
          f"{args.dict_seconds:.0f} s ({rate:.0f} episodes/s, last-1000 mean return {last:.2f}); "
          f"extrapolated seconds_to_2.9~{need / rate:.0f} for {need} episodes", flush=True)

    ours = train_pegs_on_disks(M, N, "standard", n_episodes=args.max_episodes, seed=args.seed,
                               alpha=0.5, batch=1024, target_return=2.9, window=2000)
    print(f"speed-up over the dict-based baseline: {need / rate / ours.seconds_to_target:.0f}x "
          f"(dissertation, Table 5.1: 0.23 h = 828 s on its workstation)")
    record = {"command": "python benchmarks/bench_pegs_tabular.py --out assets/results/pegs_tabular_bench.json", "seed": args.seed, "m": M, "n": N,
              "ours": {"alpha": 0.5, "seconds": ours.seconds_to_target, "episodes": ours.episodes_to_target},
              "dissertation_settings_vectorized": {"alpha": ALPHA_DISS, "seconds": base.seconds_to_target,
                                                   "episodes": base.episodes_to_target},
              "dict_baseline": {"alpha": ALPHA_DISS, "episodes_run": eps, "seconds_run": args.dict_seconds,
                                "episodes_per_second": rate, "extrapolated_seconds": need / rate}}
    if args.out:
        Path(args.out).write_text(json.dumps(record, indent=1))
    print(f"seconds_to_2.9={ours.seconds_to_target:.1f} episodes={ours.episodes_to_target}")


if __name__ == "__main__":
    main()
