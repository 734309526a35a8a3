"""Small statistics for reporting results honestly: intervals for rates, spreads over seeds.

Every rate a chapter shows carries its sample size and a 95 % interval
(design.md, "Numbers in prose"); a mean over seeds carries its spread.

    k, n = 47, 50
    lo, hi = wilson_interval(k, n)          # (0.838, 0.979)
    print(f"{k/n:.2f} [{lo:.2f}, {hi:.2f}], n={n}")
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from pptutor.checks import accepts, finite_array, finite_float, nonneg_int

__all__ = ["wilson_interval", "proportion_standard_error", "mean_std", "mean_interval", "format_rate", "format_mean"]


@accepts("no successes is a rate of 0; a count of trials costs no work", k="zero", n="huge")
def wilson_interval(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval for ``k`` successes in ``n`` trials (default 95 %).

    Unlike the normal approximation p +- 1.96 sqrt(p(1-p)/n) it stays inside
    [0, 1] and does not collapse to a point when k = 0 or k = n, which is
    exactly where small robot experiments often land.
    """
    k, n = nonneg_int("k", k), nonneg_int("n", n)
    if n == 0:
        raise ValueError("n must be at least 1 trial")
    if k > n:
        raise ValueError(f"k must not exceed n, got k={k}, n={n}")
    c = finite_float("confidence", confidence, 0.0, 1.0, open_low=True, open_high=True)
    from scipy.stats import norm

    z = float(norm.ppf(0.5 + c / 2))
    p = k / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


@accepts("no successes is a rate of 0; a count of trials costs no work", k="zero", n="huge")
def proportion_standard_error(k: int, n: int) -> float:
    """Standard error sqrt(p (1 - p) / n) of the rate k / n (as the dissertation's Table 6.2 reports)."""
    k, n = nonneg_int("k", k), nonneg_int("n", n)
    if n == 0 or k > n:
        raise ValueError(f"need 0 <= k <= n and n >= 1, got k={k}, n={n}")
    p = k / n
    return math.sqrt(p * (1 - p) / n)


def mean_std(values: Sequence[float]) -> tuple[float, float]:
    """Mean and sample standard deviation (ddof = 1; 0.0 for a single value) of ``values``."""
    v = finite_array("values", values, (None,), min_rows=1)
    return float(v.mean()), float(v.std(ddof=1)) if len(v) > 1 else 0.0


def mean_interval(values: Sequence[float], confidence: float = 0.95) -> tuple[float, float, float]:
    """Mean of ``values`` and its Student-t interval (default 95 %): mean +- t_{n-1} s / sqrt(n).

    For per-episode returns of a policy (episodes are independent scenes).
    With one value, or values that are all equal, the interval is the mean itself.
    """
    v = finite_array("values", values, (None,), min_rows=1)
    c = finite_float("confidence", confidence, 0.0, 1.0, open_low=True, open_high=True)
    m = float(v.mean())
    if len(v) < 2:
        return m, m, m
    from scipy.stats import t  # noqa: PLC0415

    half = float(t.ppf(0.5 + c / 2, len(v) - 1)) * float(v.std(ddof=1)) / math.sqrt(len(v))
    return m, m - half, m + half


def format_mean(values: Sequence[float], digits: int = 2) -> str:
    """``"3.31 [3.18, 3.44], n=200"``: the mean, its 95 % t interval (:func:`mean_interval`) and n."""
    m, lo, hi = mean_interval(values)
    d = nonneg_int("digits", digits, 6)
    return f"{m:.{d}f} [{lo:.{d}f}, {hi:.{d}f}], n={len(values)}"


@accepts("no successes is a rate of 0; a count of trials costs no work", k="zero", n="huge")
def format_rate(k: int, n: int, digits: int = 2) -> str:
    """``"0.94 [0.84, 0.98], n=50"``: the rate, its 95 % Wilson interval and the sample size."""
    lo, hi = wilson_interval(k, n)
    d = nonneg_int("digits", digits, 6)
    return f"{k / n:.{d}f} [{lo:.{d}f}, {hi:.{d}f}], n={n}"
