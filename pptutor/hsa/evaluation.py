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

from pptutor.checks import check_fields, finite_array, int_array, positive_int, sequence
from pptutor.checks import seed as seed_check
from pptutor.hsa.pegs_grid import grid_side, sample_initial_states, validate_grid
from pptutor.hsa.abstraction import check_variant, grid_contents
from pptutor.hsa.tables import ValueTable
from pptutor.hsa.tabular import MAX_TRAIN_EPISODES, _choose, train_pegs_on_disks

#: most log bins a curve is cut into
MAX_BINS = 10_000
from pptutor.progress import progress


def log_bin_edges(n_episodes: int, n_bins: int = 40) -> np.ndarray:
    """Integer episode edges 0 = e_0 < e_1 < ... = n_episodes, roughly geometric (for log-x plots)."""
    n_episodes = positive_int("n_episodes", n_episodes, MAX_TRAIN_EPISODES)
    n_bins = positive_int("n_bins", n_bins, MAX_BINS)
    edges = np.unique(np.round(np.geomspace(1, n_episodes, n_bins + 1)).astype(np.int64))
    return np.concatenate([[0], edges])


def bin_means(returns: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Mean of ``returns`` between consecutive ``edges`` (episodes ``e_i <= k < e_{i+1}``)."""
    returns = finite_array("returns", returns, (None,), min_rows=1)
    edges = _edges(edges, len(returns))
    c = np.concatenate([[0.0], np.cumsum(returns)])
    return (c[edges[1:]] - c[edges[:-1]]) / np.diff(edges)


def _edges(edges, n_episodes: int) -> np.ndarray:
    """``edges`` as increasing ints (at least two) in 0 .. ``n_episodes``."""
    edges = int_array("edges", edges, (None,), 0, n_episodes)
    if len(edges) < 2 or np.any(np.diff(edges) <= 0):
        raise ValueError(f"edges must be at least two increasing episode counts, got {edges.tolist()[:10]}")
    return edges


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
        check_fields(self, skip=("log_bins", "edges", "n_values"), segments=(None, None), final=(None,),
                     seconds=(None,))
        check_variant(self.variant)
        positive_int("n_episodes", self.n_episodes, MAX_TRAIN_EPISODES)
        positive_int("segment", self.segment, self.n_episodes)
        n_seeds = len(self.segments)
        if n_seeds < 1 or self.segments.shape[1] != self.n_episodes // self.segment:
            raise ValueError(f"segments must be (seeds, n_episodes // segment) = (>=1, "
                             f"{self.n_episodes // self.segment}), got {self.segments.shape}")
        edges = _edges(self.edges, self.n_episodes)
        if edges[0] != 0 or edges[-1] != self.n_episodes:
            raise ValueError(f"edges must run from 0 to n_episodes={self.n_episodes}, "
                             f"got {edges[0]} .. {edges[-1]}")
        int_array("n_values", self.n_values, (None,), 0)
        for name in ("final", "seconds", "n_values"):
            if len(getattr(self, name)) != n_seeds:
                raise ValueError(f"{name} must hold one entry per row of segments ({n_seeds}), "
                                 f"got {len(getattr(self, name))}")
        finite_array("log_bins", self.log_bins, (n_seeds, len(edges) - 1))


def variant_curves(m: int, n: int, variant: str, seeds, n_episodes: int, segment: int = 1000,
                   n_bins: int = 40, **train_kwargs) -> Curves:
    """Train ``variant`` once per seed in ``seeds`` and summarize the returns (see module docstring)."""
    seeds = [seed_check(f"seeds[{i}]", s) for i, s in enumerate(sequence("seeds", seeds))]
    if not seeds:
        raise ValueError("seeds must name at least one seed")
    n_episodes, segment, n_bins = (positive_int(k, v, top) for k, v, top in
                                   (("n_episodes", n_episodes, MAX_TRAIN_EPISODES), ("segment", segment, None),
                                    ("n_bins", n_bins, MAX_BINS)))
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
    m = grid_side(m)
    validate_grid(m, n)
    repeats = positive_int("repeats", repeats, 100_000)
    rng = np.random.default_rng(seed_check("seed", seed))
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
