"""Batch antipodal checks (Def 2.4) per second: the library against plain numpy, same run.

``is_antipodal`` validates its inputs (shapes, unit and NaN-free normals,
half-angle range) on every call; the baseline is the textbook formula with
``arccos`` and no checks. Both run on the same 10^6 random 3D contact pairs
on one core; the outputs are compared element by element.

Run: .venv/bin/python benchmarks/bench_antipodal.py [--n 1000000] [--repeats 5]
The last line is the headline: pairs per second of each and their ratio.
"""
from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from pptutor.geometry.antipodal import BOTTLE_CONE_HALF_ANGLE, is_antipodal  # noqa: E402


def plain_numpy(p1, n1, p2, n2, half_angle):
    """Baseline: angles by arccos of normalised dot products, no validation."""
    d = p2 - p1
    d = d / np.linalg.norm(d, axis=-1, keepdims=True)
    a1 = np.arccos(np.clip(-(d * n1).sum(-1), -1, 1))
    a2 = np.arccos(np.clip((d * n2).sum(-1), -1, 1))
    return (a1 <= half_angle) & (a2 <= half_angle)


def best_rate(fn, args, n: int, repeats: int) -> tuple[float, np.ndarray]:
    best = np.inf
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn(*args)
        best = min(best, time.perf_counter() - t)
    return n / best, out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=1_000_000)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    p1, p2 = rng.normal(size=(2, args.n, 3)) * 0.05
    n1, n2 = rng.normal(size=(2, args.n, 3))
    n1 /= np.linalg.norm(n1, axis=1, keepdims=True)
    n2 /= np.linalg.norm(n2, axis=1, keepdims=True)
    # aim half of the normals roughly at the partner so that both outcomes occur
    half = args.n // 2
    d = (p2 - p1)[:half] / np.linalg.norm((p2 - p1)[:half], axis=1, keepdims=True)
    n1[:half] = -d + 0.3 * n1[:half]
    n2[:half] = d + 0.3 * n2[:half]
    n1 /= np.linalg.norm(n1, axis=1, keepdims=True)
    n2 /= np.linalg.norm(n2, axis=1, keepdims=True)
    angle = BOTTLE_CONE_HALF_ANGLE                     # the 30-degree cone of Sec. 5.3.3 fn. 7
    data = (p1, n1, p2, n2, angle)
    lib_rate, lib = best_rate(is_antipodal, data, args.n, args.repeats)
    base_rate, base = best_rate(plain_numpy, data, args.n, args.repeats)
    same = float((lib == base).mean())
    print(f"pairs={args.n} antipodal_fraction={lib.mean():.3f} identical_fraction={same:.6f}")
    print(f"is_antipodal {lib_rate / 1e6:.1f} M pairs/s (validated) | plain numpy {base_rate / 1e6:.1f} "
          f"M pairs/s | ratio {lib_rate / base_rate:.2f}")


if __name__ == "__main__":
    main()
