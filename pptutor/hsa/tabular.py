"""Fast tabular HSA learners for pegs on disks (Gualtieri 2021, Sec. 5.3.1, Fig 5.7).

:func:`train_pegs_on_disks` runs ``batch`` episodes side by side: all ground
states live in (batch, n) integer arrays, every sense decision is a gather
from a dense value array (:class:`~pptutor.hsa.tables.ValueTable`), and the
update of a whole stage of decisions is one grouped numpy operation. The
algorithm is the dissertation's: Sarsa (or Q-learning / constant-alpha Monte
Carlo), greedy actions with random tie-breaking, exploration only through
optimistic initial values. The same algorithm one episode at a time, written
to be read, is :func:`pptutor.hsa.plain_sarsa.plain_sarsa`; with ``batch=1``
the two play the same episodes and learn the same values.

Choices, and why:

* Initial values ``ceil((t_max - t) / 2)`` at overt step t: the largest return
  still reachable, i.e. the tightest value that is optimistic for every state
  (:func:`~pptutor.hsa.tables.optimistic_values`); the original code
  (mgualti/Seq6DofManip, PegsOnDisksTabular/python/train_params_hsa.py) uses the same numbers.
* Step size ``alpha = 0.5`` by default (the dissertation gives none; the original code: 0.02). Under a
  Q*-irrelevant abstraction (Theorem 5.2) the one-step target of a greedy agent
  at the fixed point is the same number in every ground state behind an
  observation, so there is little noise to average away and a large step is
  safe; every target built from optimistic values stays optimistic, so values
  fall toward Q* without overshooting below it. In practice the step size
  hardly matters here (measured: alpha = 0.02 ... 1 give the same curves within
  noise on m=8, n=2 and 245k-266k episodes to 2.9 on m=16, n=3): with
  optimistic values and greedy choice, *any* decrease of a tried action's value
  sends the agent to an untried one, so exploration order is set by the ties,
  not by alpha. alpha < 1 keeps some damping for the faulty sensor.
* Within one batch, several episodes may update the same value: they move it
  toward the mean of their targets (one step of size alpha), which reduces to
  the sequential rule for a batch of one.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from pptutor.checks import check_fields, finite_float, instance, integer, one_of, positive_int, probability
from pptutor.checks import seed as seed_check
from pptutor.hsa.pegs_grid import MAX_BATCH, _sample_initial_states, _step_batch, grid_side, validate_grid
from pptutor.hsa.abstraction import _grid_contents, cell_of_morton, check_variant
from pptutor.hsa.tables import ValueTable

LEARNERS = ("sarsa", "q_learning", "monte_carlo")
#: most greedy episodes one evaluate_greedy call may play
MAX_EVAL_EPISODES = 10_000_000
#: most episodes (and the longest window) one train_pegs_on_disks call takes (its returns array: 80 MB)
MAX_TRAIN_EPISODES = 10_000_000
#: a wall time above this (about three years) is a unit slip, not a measurement
MAX_SECONDS = 1e8


@dataclass
class PegsTrainResult:
    """Outcome of :func:`train_pegs_on_disks`: per-episode returns and the learned table."""

    m: int
    n: int
    variant: str
    learner: str
    alpha: float
    seed: int
    returns: np.ndarray                 # (episodes,) float, sum of rewards per episode
    table: ValueTable = field(repr=False)
    seconds: float = 0.0                # wall time of the whole run
    episodes_to_target: int | None = None
    seconds_to_target: float | None = None

    def __post_init__(self) -> None:
        check_fields(self, returns=(None,))
        if len(self.returns) == 0:
            raise ValueError("returns must hold at least one episode's return, got none")
        validate_grid(self.m, self.n)
        check_variant(self.variant)
        one_of("learner", self.learner, LEARNERS)
        probability("alpha", self.alpha)
        seed_check("seed", self.seed)
        finite_float("seconds", self.seconds, 0.0, MAX_SECONDS)
        if self.episodes_to_target is not None:
            integer("episodes_to_target", self.episodes_to_target, 0)
        if self.seconds_to_target is not None:
            finite_float("seconds_to_target", self.seconds_to_target, 0.0, MAX_SECONDS)

    @property
    def n_values(self) -> int:
        """Number of state-action values stored."""
        return self.table.n_learned


def _choose(q: np.ndarray, epsilon: float, rng: np.random.Generator) -> np.ndarray:
    """Greedy column per row of ``q`` with uniform random tie-breaking; epsilon-random if epsilon > 0."""
    best = q >= q.max(axis=1, keepdims=True) - 1e-12
    a = np.argmax(np.where(best, rng.random(q.shape), -1.0), axis=1)
    if epsilon > 0:
        rand = rng.random(len(q)) < epsilon
        a[rand] = rng.integers(0, q.shape[1], size=int(rand.sum()))
    return a


def run_episodes(table: ValueTable, batch: int, rng: np.random.Generator, epsilon: float = 0.0,
                 learner: str | None = None, alpha: float = 0.0) -> np.ndarray:
    """Play ``batch`` episodes at once with ``table``'s greedy policy; learn if ``learner`` is given.

    Returns the (batch,) episode returns. With ``learner=None`` the table is not
    changed (unseen observations read the optimistic initial value).
    """
    instance("table", table, ValueTable)
    batch = positive_int("batch", batch, MAX_BATCH)
    instance("rng", rng, np.random.Generator, "numpy.random.Generator")
    epsilon = probability("epsilon", epsilon)
    if learner is not None:
        one_of("learner", learner, LEARNERS)
    alpha = probability("alpha", alpha)
    return _run_episodes(table, batch, rng, epsilon, learner, alpha)


def _run_episodes(table: ValueTable, batch: int, rng: np.random.Generator, epsilon: float,
                  learner: str | None, alpha: float) -> np.ndarray:
    m, n, L, T = table.m, table.n, table.L, table.t_max
    learn = learner is not None
    pegs, disks = _sample_initial_states(rng, batch, m, n)
    rows = np.arange(batch)
    chosen = np.zeros((batch, T, L), dtype=np.int64)   # key of the value of each decision
    best = np.zeros((batch, T, L))                     # max over actions at each decision
    rewards = np.zeros((batch, T))
    for t in range(T):
        scene = _grid_contents(pegs, disks, m, faulty=table.variant == "faulty")
        prefix = np.zeros(batch, dtype=np.int64)
        for level in range(L):
            keys = table.keys(scene, prefix, level, t, create=learn)
            q = table.values[keys]
            a = _choose(q, epsilon, rng)
            chosen[:, t, level] = keys[rows, a]
            best[:, t, level] = q.max(axis=1)
            prefix = (prefix << 3) | a
        cells = prefix if table.variant == "deictic" else cell_of_morton(m)[prefix]
        pegs, rewards[:, t] = _step_batch(pegs, disks, cells, m)
        if learn and learner != "monte_carlo" and t > 0:
            _td_update(table, learner, alpha, chosen[:, t - 1], best[:, t - 1], rewards[:, t - 1],
                       chosen[:, t, 0], best[:, t, 0])
    if learn and learner == "monte_carlo":
        to_go = np.cumsum(rewards[:, ::-1], axis=1)[:, ::-1]
        table.update(chosen, np.repeat(to_go[:, :, None], L, axis=2), alpha)
    elif learn:
        _td_update(table, learner, alpha, chosen[:, T - 1], best[:, T - 1], rewards[:, T - 1], None, None)
    return rewards.sum(axis=1)


def _td_update(table, learner, alpha, keys, best, reward, next_key, next_best) -> None:
    """Sarsa / Q-learning update of one overt stage's L decisions (targets: next level, then next stage)."""
    values = table.values
    nxt = np.empty_like(best)
    if learner == "sarsa":
        nxt[:, :-1] = values[keys[:, 1:]]
        nxt[:, -1] = 0.0 if next_key is None else values[next_key]
    else:
        nxt[:, :-1] = best[:, 1:]
        nxt[:, -1] = 0.0 if next_best is None else next_best
    nxt[:, -1] += reward
    table.update(keys, nxt, alpha)


def train_pegs_on_disks(m: int, n: int, variant: str = "standard", n_episodes: int = 20_000, seed: int = 0,
                        learner: str = "sarsa", *, alpha: float = 0.5, epsilon: float = 0.0,
                        batch: int = 256, target_return: float | None = None,
                        window: int = 2000) -> PegsTrainResult:
    """Learn pegs on disks with a tabular HSA agent; returns a :class:`PegsTrainResult`.

    ``m`` grid side (power of two), ``n`` pegs (= disks), ``variant`` one of
    standard / faulty / lookahead / deictic, ``learner`` one of sarsa /
    q_learning / monte_carlo. ``batch`` episodes are played side by side. If
    ``target_return`` is given, training stops at the first episode where the
    mean return over the last ``window`` episodes reaches it (recorded in
    ``episodes_to_target`` / ``seconds_to_target``); otherwise after ``n_episodes``.
    """
    m = grid_side(m)
    validate_grid(m, n)
    check_variant(variant)
    one_of("learner", learner, LEARNERS)
    n_episodes, batch, window = (positive_int(k, v, top) for k, v, top in
                                 (("n_episodes", n_episodes, MAX_TRAIN_EPISODES), ("batch", batch, MAX_BATCH),
                                  ("window", window, MAX_TRAIN_EPISODES)))
    alpha = finite_float("alpha", alpha, 0.0, 1.0, open_low=True)
    epsilon = probability("epsilon", epsilon)
    if target_return is not None:
        target_return = finite_float("target_return", target_return)
    rng = np.random.default_rng(seed_check("seed", seed))
    table = ValueTable(m, n, variant)
    returns = np.zeros(int(n_episodes))
    done, hit, hit_s = 0, None, None
    start = time.perf_counter()
    while done < n_episodes:
        b = int(min(batch, n_episodes - done))
        returns[done: done + b] = _run_episodes(table, b, rng, epsilon, learner, alpha)
        done += b
        if target_return is not None and done >= window:
            c = np.concatenate([[0.0], np.cumsum(returns[:done])])
            ends = np.arange(max(window, done - b + 1), done + 1)
            ok = np.flatnonzero((c[ends] - c[ends - window]) / window >= target_return - 1e-9)
            if len(ok):
                hit, hit_s = int(ends[ok[0]]), time.perf_counter() - start
                returns = returns[:done]
                break
    table.compact()
    return PegsTrainResult(m=int(m), n=int(n), variant=variant, learner=learner, alpha=float(alpha),
                           seed=int(seed), returns=returns, table=table, seconds=time.perf_counter() - start,
                           episodes_to_target=hit, seconds_to_target=hit_s)


def evaluate_greedy(result: PegsTrainResult, n_episodes: int = 1000, seed: int = 0) -> float:
    """Mean return of a trained table's greedy policy (random tie-breaking, no learning) over fresh episodes.

    Observations the table never saw read the optimistic initial value, so the
    agent picks among their actions at random.
    """
    if not isinstance(result, PegsTrainResult):
        raise TypeError(f"result must be a PegsTrainResult, got {type(result).__name__}")
    n_episodes = positive_int("n_episodes", n_episodes, MAX_EVAL_EPISODES)
    rng = np.random.default_rng(seed_check("seed", seed))
    result.table.restore()
    total, done = 0.0, 0
    while done < n_episodes:
        b = int(min(1024, n_episodes - done))
        total += float(_run_episodes(result.table, b, rng, 0.0, None, 0.0).sum())
        done += b
    result.table.compact()
    return total / n_episodes
