"""Training and evaluating deep HSA on a move-effect domain (Gualtieri 2021, Alg. 5.1 with Monte Carlo targets).

:func:`play_episode` runs ``t_max`` overt stages of a
:class:`~pptutor.hsa.deep.DeepHSA` policy in a domain (anything with the
interface of :mod:`pptutor.envs.sme_domain`); the hand image is the
last-level image sensed just before the latest successful grasp.
:func:`train` repeats episodes with an epsilon schedule and updates the
networks between them:

* epsilon falls linearly from 1 to ``eps_min`` (0.04, Sec. 5.3.2) over the
  first ``explore`` episodes, stays there, and is 0 for the last ``greedy``
  episodes (Fig. 5.9's last 5,000 of 100,000; the original lowers epsilon
  with the size of the replay memory instead of the episode count);
* after every ``train_every`` episodes each network takes ``steps`` Adam
  steps on mini-batches of ``batch`` from its replay memory;
* from episode ``decay_at`` on (if given) Adam's step size is the agent's
  ``lr`` times ``decay`` (a single step down, as the dissertation's smaller
  final step size of 1e-4; chapter 08 measures what it buys);
* from episode ``grow_at`` on (if given) every replay memory holds
  ``grow_to`` entries (a memory nearer the dissertation's 50,000 for the
  final phase, when the two CPU cores can afford it; chapter 08 measures it).

Training is resumable: with ``state_path`` the whole state (weights,
optimisers, memories, random generator, log) is written every
``save_every`` episodes and picked up again by the next call with the same
path. Scenes of training episode ``i`` come from seed ``[seed, i]``; held-out
evaluation uses other seeds (:func:`evaluate_policy`).
"""
from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import torch

from pptutor.checks import (accepts, as_rng, boolean, check_fields, function, instance, nonneg_int, positive_float,
                            positive_int, probability, seed_list, text)
from pptutor.checks import seed as seed_check
from pptutor.hsa import sampling
from pptutor.hsa.deep import MAX_CAPACITY, Decision, DeepHSA, _stage_args
from pptutor.hsa.sense import EMPTY_SCENE
from pptutor.progress import progress

#: most training episodes one run takes
MAX_EPISODES = 10_000_000
#: most Adam steps per update and largest mini-batch
MAX_STEPS = 10_000
MAX_BATCH = 1 << 16
#: what a move-effect domain must offer (pptutor.envs.sme_domain)
_DOMAIN_API = ("reset", "points", "move_effect", "t_max", "holding")


def _domain(domain, extra: tuple[str, ...] = ()):
    """``domain`` when it has the move-effect interface of :mod:`pptutor.envs.sme_domain`, else a TypeError."""
    missing = [a for a in _DOMAIN_API + extra if not hasattr(domain, a)]
    if missing:
        raise TypeError(f"domain must be a move-effect domain (pptutor.envs.sme_domain), got "
                        f"{type(domain).__name__} without {', '.join(missing)}")
    return domain


@accepts("0 is a schedule: no exploration ramp (explore), no greedy tail (greedy), no network updates (steps), "
         "a step-size drop (decay_at) or a bigger memory (grow_at) before the first episode", explore="zero",
         greedy="zero", steps="zero", decay_at="zero", grow_at="zero")
@dataclass
class TrainSettings:
    """Episodes and schedule of :func:`train` (see the module docstring for each field)."""

    episodes: int = 3000
    explore: int = 1000
    greedy: int = 300
    eps_min: float = 0.04
    gamma: float = 0.0
    batch: int = 64
    steps: int = 1
    train_every: int = 1
    decay_at: int | None = None
    decay: float = 0.1
    grow_at: int | None = None
    grow_to: int = 20000

    def __post_init__(self) -> None:
        positive_int("episodes", self.episodes, MAX_EPISODES)
        nonneg_int("explore", self.explore, MAX_EPISODES)
        nonneg_int("greedy", self.greedy, self.episodes)
        probability("eps_min", self.eps_min)
        probability("gamma", self.gamma)
        positive_int("batch", self.batch, MAX_BATCH)
        nonneg_int("steps", self.steps, MAX_STEPS)
        positive_int("train_every", self.train_every, MAX_EPISODES)
        if self.decay_at is not None:
            self.decay_at = nonneg_int("decay_at", self.decay_at, MAX_EPISODES)   # past the end: never
        self.decay = positive_float("decay", self.decay, 1.0)
        if self.grow_at is not None:
            self.grow_at = nonneg_int("grow_at", self.grow_at, MAX_EPISODES)     # past the end: never
        self.grow_to = positive_int("grow_to", self.grow_to, MAX_CAPACITY)

    def capacity(self, i: int, base: int) -> int:
        """Entries per replay memory in training episode ``i`` (0-based) of an agent built with ``base``."""
        return self.grow_to if self.grow_at is not None and i >= self.grow_at else base

    def lr_factor(self, i: int) -> float:
        """What Adam's step size is multiplied by in training episode ``i`` (0-based): ``decay`` from ``decay_at``."""
        return self.decay if self.decay_at is not None and i >= self.decay_at else 1.0

    def epsilon(self, i: int) -> float:
        """Exploration rate of training episode ``i`` (0-based)."""
        if i >= self.episodes - self.greedy:
            return 0.0
        if self.explore == 0 or i >= self.explore:
            return self.eps_min
        return 1.0 + (self.eps_min - 1.0) * i / self.explore


@dataclass
class TrainingLog:
    """Per-episode return, epsilon, mean loss and cumulative wall time (s) of a training run."""

    returns: list = field(default_factory=list)
    epsilons: list = field(default_factory=list)
    losses: list = field(default_factory=list)
    wall: list = field(default_factory=list)

    def __post_init__(self) -> None:
        check_fields(self)
        n = len(self.returns)
        for name in ("epsilons", "losses", "wall"):
            if len(getattr(self, name)) != n:
                raise ValueError(f"{name} must hold one entry per episode ({n}, as returns), "
                                 f"got {len(getattr(self, name))}")

    def as_dict(self) -> dict:
        return asdict(self)


@accepts(EMPTY_SCENE, points="empty")
def choose(agent: DeepHSA, points, holding: bool, hand_image, t: int, epsilon: float, rng: np.random.Generator,
           top_n: int = 1, n_trials: int = 1) -> Decision:
    """One overt stage's decision: epsilon-greedy, or the best of Eq. 5.3's top-n beam, or the best of n trials."""
    points, holding, hand_image, t = _stage_args(agent, points, holding, hand_image, t)
    epsilon = probability("epsilon", epsilon)
    rng = as_rng("rng", rng)
    top_n = positive_int("top_n", top_n, sampling.MAX_BEAM)
    n_trials = positive_int("n_trials", n_trials, sampling.MAX_TRIALS)
    if top_n > 1:
        best = sampling.top_n(agent, points, holding, hand_image, t, top_n)[0]
        dec = Decision(best.T_e, best.inputs, best.actions, best.values)
        dec.last_image = agent.hand_image(points, best.T_e)
        return dec
    if n_trials > 1:
        return sampling.n_trial(agent, points, holding, hand_image, t, n_trials, rng)[0]
    return agent.decide(points, holding, hand_image, t, epsilon, rng)


def play_episode(agent: DeepHSA, domain, seed: int, epsilon: float, rng: np.random.Generator,
                 learn: bool = False, gamma: float = 0.0, top_n: int = 1,
                 n_trials: int = 1) -> tuple[list[float], list]:
    """One episode of ``t_max`` overt stages; returns (rewards, [(holding, Decision)]); stores them if ``learn``."""
    instance("agent", agent, DeepHSA)
    _domain(domain)
    seed = seed_check("seed", seed)
    epsilon = probability("epsilon", epsilon)
    rng = as_rng("rng", rng)
    learn = boolean("learn", learn)
    gamma = probability("gamma", gamma)
    top_n = positive_int("top_n", top_n, sampling.MAX_BEAM)
    n_trials = positive_int("n_trials", n_trials, sampling.MAX_TRIALS)
    domain.reset(seed)
    hand_image = None
    rewards, decisions = [], []
    for t in range(domain.t_max):
        holding = domain.holding
        dec = choose(agent, domain.points(), holding, hand_image if holding else None, t, epsilon, rng,
                     top_n, n_trials)
        r = domain.move_effect(dec.T_e)
        if not holding and domain.holding:
            hand_image = dec.last_image
        rewards.append(r)
        decisions.append((holding, dec))
    if learn:
        agent.remember(decisions, rewards, gamma)
    return rewards, decisions


def _save(path: Path, agent: DeepHSA, rng: np.random.Generator, episode: int, log: TrainingLog) -> None:
    tmp = path.with_suffix(".tmp")
    torch.save({"agent": agent.state_dict(with_memories=True), "rng": rng.bit_generator.state,
                "episode": episode, "log": log.as_dict()}, tmp)
    tmp.replace(path)


class Trainer:
    """Alg. 5.1's loop one episode at a time (:meth:`step`), so two learners can be timed side by side.

    ``state_path``: resume from (and :meth:`save` to) this file.
    """

    def __init__(self, agent: DeepHSA, domain, settings: TrainSettings, seed: int = 0,
                 state_path: Path | None = None) -> None:
        instance("agent", agent, DeepHSA)
        _domain(domain)
        instance("settings", settings, TrainSettings)
        self.agent, self.domain, self.settings = agent, domain, settings
        self.seed = nonneg_int("seed", seed)
        self.rng = as_rng("seed", self.seed)
        self.log, self.episode = TrainingLog(), 0
        self._lr_factor: float | None = None     # the step-size factor last applied (step sets it when it changes)
        self.state_path = None if state_path is None else Path(state_path)
        self._base_capacity = agent.capacity
        if self.state_path is not None and self.state_path.exists():
            state = torch.load(self.state_path, weights_only=False)
            if int(state["episode"]) > 0:       # memories as they were after the last episode played
                agent.set_capacity(settings.capacity(int(state["episode"]) - 1, self._base_capacity))
            agent.load_state_dict(state["agent"])
            self.rng.bit_generator.state = state["rng"]
            self.episode, self.log = int(state["episode"]), TrainingLog(**state["log"])
        self.seconds = self.log.wall[-1] if self.log.wall else 0.0

    @property
    def done(self) -> bool:
        return self.episode >= self.settings.episodes

    def step(self) -> float:
        """Play training episode ``self.episode`` and update the networks; returns the episode's return."""
        t0 = time.perf_counter()
        i, st = self.episode, self.settings
        eps = st.epsilon(i)
        factor = st.lr_factor(i)
        if factor != self._lr_factor:               # the first episode of a session, and at the drop
            self.agent.set_lr(self.agent.lr * factor)
            self._lr_factor = factor
        capacity = st.capacity(i, self._base_capacity)
        if capacity != self.agent.capacity:         # at grow_at
            self.agent.set_capacity(capacity)
        scene = int(np.random.SeedSequence([self.seed, i]).generate_state(1)[0])
        rewards, _ = play_episode(self.agent, self.domain, scene, eps, self.rng, learn=True, gamma=st.gamma)
        loss = float("nan")
        if st.steps and (i + 1) % st.train_every == 0:
            loss = self.agent.update(st.steps, st.batch, self.rng)
        self.seconds += time.perf_counter() - t0
        self.log.returns.append(float(sum(rewards)))
        self.log.epsilons.append(eps)
        self.log.losses.append(loss)
        self.log.wall.append(self.seconds)
        self.episode += 1
        return self.log.returns[-1]

    def save(self) -> None:
        if self.state_path is not None:
            _save(self.state_path, self.agent, self.rng, self.episode, self.log)


def train(agent: DeepHSA, domain, settings: TrainSettings, seed: int = 0, state_path: Path | None = None,
          save_every: int = 200, show_progress: bool = True, desc: str = "deep HSA", on_episode=None) -> TrainingLog:
    """Train ``agent`` in ``domain`` (module docstring); resumes from ``state_path`` when it exists.

    The log's ``wall`` counts only the seconds spent in training episodes
    (summed over resumed sessions); ``on_episode(trainer)`` is called after each episode.
    """
    instance("agent", agent, DeepHSA)
    _domain(domain)
    instance("settings", settings, TrainSettings)
    save_every = positive_int("save_every", save_every, MAX_EPISODES)
    show_progress = boolean("show_progress", show_progress)
    desc = text("desc", desc)
    if on_episode is not None:
        function("on_episode", on_episode)
    trainer = Trainer(agent, domain, settings, seed, state_path)
    todo = range(trainer.episode, settings.episodes)
    bar = progress(todo, desc=desc, initial=trainer.episode, total=settings.episodes) if show_progress else todo
    for _ in bar:
        trainer.step()
        if on_episode is not None:
            on_episode(trainer)
        if trainer.episode % save_every == 0 or trainer.done:
            trainer.save()
    return trainer.log


def evaluate_policy(agent: DeepHSA, domain, seeds, epsilon: float = 0.0, rng=0, top_n: int = 1,
                    n_trials: int = 1) -> dict:
    """Run the policy (greedy by default) on each scene seed; returns, objects placed, counts, mean return,
    ``failures``: why the move-effects that earned nothing failed, where the domain tallies it, and
    ``repeated_failures``: failed grasps at exactly the pose of the failed grasp just before (a failed
    grasp leaves the scene as it was, so a deterministic policy chooses the same pose again)."""
    instance("agent", agent, DeepHSA)
    _domain(domain, ("counts", "n_placed"))
    seeds = seed_list("seeds", seeds)
    epsilon = probability("epsilon", epsilon)
    rng = as_rng("rng", rng)
    top_n = positive_int("top_n", top_n, sampling.MAX_BEAM)
    n_trials = positive_int("n_trials", n_trials, sampling.MAX_TRIALS)
    before = domain.counts.as_dict()
    failed = dict(getattr(domain, "failures", {}))
    returns, placed, repeats = [], [], 0
    for s in seeds:
        rewards, decisions = play_episode(agent, domain, int(s), epsilon, rng, top_n=top_n, n_trials=n_trials)
        returns.append(float(sum(rewards)))
        placed.append(domain.n_placed())
        repeats += repeated_failures(decisions, domain.holding)
    after = domain.counts.as_dict()
    counts = {k: after[k] - before[k] for k in after}
    failures = {k: v - failed.get(k, 0) for k, v in getattr(domain, "failures", {}).items() if v > failed.get(k, 0)}
    return {"returns": returns, "placed": placed, "mean_return": float(np.mean(returns)), "n": len(returns),
            "failures": failures, "repeated_failures": repeats, **counts}


@accepts("an episode of no stages has no repeated failure (0)", decisions="empty")
def repeated_failures(decisions: list, holding_at_end: bool) -> int:
    """Grasp stages of one episode that failed at exactly the pose of a failed grasp in the stage just before.

    ``decisions``: :func:`play_episode`'s [(holding, Decision)] per stage; ``holding_at_end``: whether the
    hand holds an object after the last stage (the status after stage t is the next stage's ``holding``).
    """
    instance("decisions", decisions, list)
    for k, item in enumerate(decisions):
        if not (isinstance(item, tuple) and len(item) == 2 and isinstance(item[1], Decision)):
            raise TypeError(f"decisions[{k}] must be a (holding, Decision) pair, as play_episode returns, "
                            f"got {type(item).__name__}")
        boolean(f"decisions[{k}][0]", item[0])
    holding_at_end = boolean("holding_at_end", holding_at_end)
    after = [h for h, _ in decisions[1:]] + [holding_at_end]
    failed = [not h and not a for (h, _), a in zip(decisions, after)]
    return sum(1 for t in range(1, len(decisions)) if failed[t] and failed[t - 1]
               and np.array_equal(decisions[t][1].T_e, decisions[t - 1][1].T_e))
