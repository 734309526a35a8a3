"""Vectorized Proj (App. B, Alg B.3) against a per-point transcription, same run, same input.

Run: .venv/bin/python benchmarks/bench_project.py [--n 20000] [--repeats 5]
The last line is the headline: speed-up and whether the outputs are identical.
"""
from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from pptutor.geometry.descriptors import project
from pptutor.paths import ROOT

sys.path.insert(0, str(ROOT / "tests"))
from test_descriptors import reference_project  # noqa: E402  (the transcription kept in the tests)


def _best_time(fn, repeats: int) -> float:
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--n", type=int, default=20000, help="points in the cloud")
    parser.add_argument("--repeats", type=int, default=5, help="best of this many runs")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    d = np.array([0.10, 0.08, 0.12])
    pts = (rng.random((args.n, 3)) - 0.5) * d
    nrm = rng.normal(size=(args.n, 3))
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    shape = (60, 60)
    fast = project(d, pts, nrm, shape)
    slow = reference_project(d, pts, nrm, *shape)
    identical = bool(np.array_equal(fast, slow))
    t_fast = _best_time(lambda: project(d, pts, nrm, shape), args.repeats)
    t_slow = _best_time(lambda: reference_project(d, pts, nrm, *shape), max(1, args.repeats // 2))
    print(f"points: {args.n}, image: {shape[0]}x{shape[1]}x12")
    print(f"transcription of Alg B.3: {t_slow * 1e3:.1f} ms")
    print(f"vectorized project:       {t_fast * 1e3:.2f} ms")
    print(f"project speed-up {t_slow / t_fast:.0f}x on {args.n} points, identical output: {identical}")


if __name__ == "__main__":
    main()
