"""Small experiments over seeds: learning curves and the exploration trade-off (Gualtieri 2021, App. A.2-A.3).

* :func:`train_over_seeds` trains several learners for the same number of
  episodes on fresh seeds; :func:`learning_curves` stacks their per-episode
  returns (a picture shows the mean and spread across seeds) and
  :func:`final_tables` their learned tables (to compare with the exact answer).
* :func:`epsilon_study` trains one learner with different fixed exploration
  rates and reports, for each rate, what exploring cost during training
  (mean training return), what it bought (exact or sampled return of the
  greedy policy afterwards) and where the agent went (visit counts).
* :class:`VisitCounter` is the gymnasium wrapper that counts visits.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import gymnasium as gym
import numpy as np

from pptutor.checks import accepts, check_fields, finite_array, function, instance, positive_int, probability, \
    seed_list, sequence, text
from pptutor.rl.mdp_env import FiniteMDPEnv
from pptutor.rl.tabular import MAX_EPISODES, LearningResult, discrete_sizes, greedy_policy, greedy_return, q_learning

Learner = Callable[..., LearningResult]


class VisitCounter(gym.Wrapper):
    """Counts how often each (Discrete) observation is seen, at resets and after steps, in ``counts``."""

    def __init__(self, env: gym.Env) -> None:
        instance("env", env, gym.Env, "gymnasium.Env")
        super().__init__(env)
        n_obs, _ = discrete_sizes(env)
        self.counts = np.zeros(n_obs, dtype=np.int64)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        self.counts[int(obs)] += 1
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.counts[int(obs)] += 1
        return obs, reward, terminated, truncated, info


def _learners(learners) -> dict:
    instance("learners", learners, Mapping, "mapping {name: learner}")
    for name, learn in learners.items():
        text("learners key", name)
        function(f"learners[{name!r}]", learn)
    return dict(learners)


def train_over_seeds(make_env: Callable[[], gym.Env], learners: Mapping[str, Learner], n_episodes: int,
                     seeds: Sequence[int], **kwargs) -> dict[str, list[LearningResult]]:
    """Every learner trained once per seed: ``{name: [LearningResult, one per seed]}``.

    Every learner is called as ``learner(make_env(), n_episodes, seed=seed, **kwargs)``
    (so ``kwargs`` holds ``alpha``, ``epsilon``, ...), on a fresh env per run.
    """
    function("make_env", make_env)
    learners = _learners(learners)
    positive_int("n_episodes", n_episodes, MAX_EPISODES)
    seeds = seed_list("seeds", seeds)
    return {name: [learn(make_env(), n_episodes, seed=seed, **kwargs) for seed in seeds]
            for name, learn in learners.items()}


def learning_curves(make_env: Callable[[], gym.Env], learners: Mapping[str, Learner], n_episodes: int,
                    seeds: Sequence[int], **kwargs) -> dict[str, np.ndarray]:
    """Per-episode training returns of each learner, ``{name: (len(seeds), n_episodes) array}`` (see
    :func:`train_over_seeds`)."""
    runs = train_over_seeds(make_env, learners, n_episodes, seeds, **kwargs)
    return {name: np.stack([r.returns for r in results]) for name, results in runs.items()}


def final_tables(make_env: Callable[[], gym.Env], learners: Mapping[str, Learner], n_episodes: int,
                 seeds: Sequence[int], **kwargs) -> dict[str, np.ndarray]:
    """The learned tables after training, ``{name: (len(seeds), n_obs, n_actions) array}`` (see
    :func:`train_over_seeds`)."""
    runs = train_over_seeds(make_env, learners, n_episodes, seeds, **kwargs)
    return {name: np.stack([r.q for r in results]) for name, results in runs.items()}


@accepts("a window wider than the series averages all of it", window="huge")
@accepts("series of any shape (the last axis is time)", x="shape")
def smooth(x: np.ndarray, window: int) -> np.ndarray:
    """Trailing moving average along the last axis (the first ``window - 1`` points average what exists)."""
    window = positive_int("window", window)
    x = finite_array("x", x, (..., None))
    if x.shape[-1] == 0:
        raise ValueError("x must hold at least one value along its last axis")
    c = np.cumsum(x, axis=-1)
    out = c.copy()
    out[..., window:] = c[..., window:] - c[..., :-window]
    n = np.minimum(np.arange(1, x.shape[-1] + 1), window)
    return out / n


@accepts("returns may be negative or zero", train_return="negative", greedy_return="negative")
@accepts("a curve of any number of episodes (the last axis)", curve="shape")
@dataclass
class EpsilonOutcome:
    """What one exploration rate led to, averaged over seeds."""

    epsilon: float
    train_return: float          # mean undiscounted return per training episode (over seeds)
    greedy_return: float         # mean return of the greedy policy after training (over seeds)
    visits: np.ndarray           # mean visit count per observation, per seed
    curve: np.ndarray            # (n_seeds, n_episodes) training returns
    greedy_returns: np.ndarray   # (n_seeds,) return of each seed's greedy policy

    def __post_init__(self) -> None:
        check_fields(self, visits=(None,), curve=(None, None), greedy_returns=(None,))
        probability("epsilon", self.epsilon)
        finite_array("visits", self.visits, (None,), min_rows=1)
        if len(self.greedy_returns) != len(self.curve) or 0 in np.shape(self.curve):
            raise ValueError(f"curve (n_seeds, n_episodes) and greedy_returns (n_seeds,) must agree and be "
                             f"non-empty, got {np.shape(self.curve)} and {np.shape(self.greedy_returns)}")


def epsilon_study(make_env: Callable[[], gym.Env], epsilons: Sequence[float], n_episodes: int,
                  seeds: Sequence[int], alpha: float = 0.5, learner: Learner = q_learning,
                  **kwargs) -> list[EpsilonOutcome]:
    """Train ``learner`` with each fixed ``epsilon`` on every seed; summarize cost and benefit of exploring.

    The greedy return is exact (:meth:`FiniteMDPEnv.expected_return`) when
    ``make_env()`` is a :class:`FiniteMDPEnv`, else the mean of 100 greedy
    episodes.
    """
    function("make_env", make_env)
    epsilons = [probability(f"epsilons[{i}]", e) for i, e in enumerate(sequence("epsilons", epsilons, 1))]
    positive_int("n_episodes", n_episodes, MAX_EPISODES)
    seeds = seed_list("seeds", seeds)
    alpha = probability("alpha", alpha)
    function("learner", learner)
    out = []
    for eps in epsilons:
        curves, finals, visits = [], [], []
        for seed in seeds:
            env = make_env()
            counter = VisitCounter(env)
            res = learner(counter, n_episodes, alpha, eps, seed=int(seed), **kwargs)
            curves.append(res.returns)
            visits.append(counter.counts)
            if isinstance(env, FiniteMDPEnv):
                finals.append(env.expected_return(greedy_policy(res.q)))
            else:
                finals.append(greedy_return(env, res.q, seed=int(seed), n_episodes=100))
        out.append(EpsilonOutcome(float(eps), float(np.mean(curves)), float(np.mean(finals)),
                                  np.mean(visits, axis=0), np.stack(curves), np.array(finals, dtype=float)))
    return out
