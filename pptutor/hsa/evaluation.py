"""Learning curves and action-selection timing for tabular HSA agents (Gualtieri 2021, Fig 5.7, Sec. 5.3.1).

* :func:`variant_curves` trains one agent per seed and summarizes each run's
  per-episode returns as means over 1,000-episode segments (Fig 5.7, left) and
  over log-spaced bins (Fig 5.7, right).
* :func:`action_selection_seconds` times how long one overt step's decisions
  take for a single episode: L sense decisions over 8 octants for standard
  HSA versus one decision over all m^3 cells for deictic image mapping, the
  logarithmic-versus-linear point of Sec. 5.3.1.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from pptutor.checks import check_fields, positive_int
from pptutor.checks import seed as seed_check
from pptutor.hsa.pegs_grid import sample_initial_states, validate_grid
from pptutor.hsa.abstraction import check_variant, grid_contents
from pptutor.hsa.tables import ValueTable
from pptutor.hsa.tabular import _choose, train_pegs_on_disks
from pptutor.progress import progress


def log_bin_edges(n_episodes: int, n_bins: int = 40) -> np.ndarray:
    """Integer episode edges 0 = e_0 < e_1 < ... = n_episodes, roughly geometric (for log-x plots)."""
    n_episodes, n_bins = positive_int("n_episodes", n_episodes), positive_int("n_bins", n_bins)
    edges = np.unique(np.round(np.geomspace(1, n_episodes, n_bins + 1)).astype(np.int64))
    return np.concatenate([[0], edges])


def bin_means(returns: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Mean of ``returns`` between consecutive ``edges`` (episodes ``e_i <= k < e_{i+1}``)."""
    c = np.concatenate([[0.0], np.cumsum(returns)])
    return (c[edges[1:]] - c[edges[:-1]]) / np.diff(edges)


@dataclass
class Curves:
    """Per-seed summaries of learning runs of one variant."""

    variant: str
    n_episodes: int
    segment: int
    segments: np.ndarray     # (seeds, n_episodes // segment) mean return per segment
    edges: np.ndarray        # (bins + 1,) log-spaced episode edges
    log_bins: np.ndarray     # (seeds, bins) mean return per log bin
    final: np.ndarray        # (seeds,) mean return over the last segment
    seconds: np.ndarray      # (seeds,) wall time of each run
    n_values: np.ndarray     # (seeds,) table entries learned

    def __post_init__(self) -> None:
        check_fields(self, skip=("log_bins",), segments=(None, None), edges=(None,), final=(None,),
                     seconds=(None,), n_values=(None,))
        check_variant(self.variant)
        positive_int("n_episodes", self.n_episodes)
        positive_int("segment", self.segment)
        n_seeds = len(self.segments)
        for name in ("final", "seconds", "n_values"):
            if len(getattr(self, name)) != n_seeds:
                raise ValueError(f"{name} must hold one entry per row of segments ({n_seeds}), "
                                 f"got {len(getattr(self, name))}")
        bins = np.asarray(self.log_bins, dtype=float)
        if bins.shape != (n_seeds, len(self.edges) - 1) or np.isinf(bins).any():
            raise ValueError(f"log_bins must be ({n_seeds}, {len(self.edges) - 1}) means (NaN for an empty bin), "
                             f"got shape {bins.shape}")


def variant_curves(m: int, n: int, variant: str, seeds, n_episodes: int, segment: int = 1000,
                   n_bins: int = 40, **train_kwargs) -> Curves:
    """Train ``variant`` once per seed in ``seeds`` and summarize the returns (see module docstring)."""
    seeds = [seed_check("seeds", s) for s in seeds]
    if not seeds:
        raise ValueError("seeds must name at least one seed")
    n_episodes, segment, n_bins = (positive_int(k, v) for k, v in
                                   (("n_episodes", n_episodes), ("segment", segment), ("n_bins", n_bins)))
    if n_episodes < segment:
        raise ValueError(f"n_episodes={n_episodes} must be at least one segment ({segment})")
    edges = log_bin_edges(n_episodes, n_bins)
    segs, logs, final, secs, vals = [], [], [], [], []
    for s in progress(seeds, desc=f"{variant} m={m} n={n}", leave=False):
        res = train_pegs_on_disks(m, n, variant, n_episodes=n_episodes, seed=s, **train_kwargs)
        k = n_episodes // segment * segment
        segs.append(res.returns[:k].reshape(-1, segment).mean(axis=1))
        logs.append(bin_means(res.returns, edges))
        final.append(res.returns[-segment:].mean())
        secs.append(res.seconds)
        vals.append(res.n_values)
    return Curves(variant=variant, n_episodes=int(n_episodes), segment=int(segment), segments=np.array(segs),
                  edges=edges, log_bins=np.array(logs), final=np.array(final), seconds=np.array(secs),
                  n_values=np.array(vals))


def action_selection_seconds(m: int, variant: str, n: int = 3, repeats: int = 50, seed: int = 0) -> float:
    """Median wall seconds to choose one overt step's cell for one episode (fresh optimistic table)."""
    check_variant(variant)
    validate_grid(m, n)
    repeats = positive_int("repeats", repeats, 100_000)
    rng = np.random.default_rng(seed)
    table = ValueTable(m, n, variant)
    pegs, disks = sample_initial_states(rng, 1, m, n)
    scene = grid_contents(pegs, disks, m)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        prefix = np.zeros(1, dtype=np.int64)
        for level in range(table.L):
            keys = table.keys(scene, prefix, level, 0, create=True)
            a = _choose(table.values[keys], 0.0, rng)
            prefix = (prefix << 3) | a
        times.append(time.perf_counter() - start)
    return float(np.median(times))
