"""Sarsa over the descriptor-based MDP with a labelled experience database (Gualtieri 2021, Alg 4.2, Sec. 4.2.2).

Alg 4.2 in four moves per training round:

1. play ``nEpisodes`` episodes with the epsilon-greedy policy of the current
   Q-network (picks when the hand is empty, places when it holds an object),
   storing each ``(s, a, r, s', a')``; here every sensed scene is replayed for
   ``episodes_per_scene`` episodes, as the original code reused each cloud;
2. prune the database to ``maxExperiences`` (oldest first);
3. label every entry with ``r + gamma * Q(s', a')`` using the latest weights;
4. run ``nIterations`` SGD steps (Adam here) on the labelled database.

Exploration (Sec. 4.2.2): epsilon falls linearly from 1.0 to 0.1 over the first
quarter of the rounds and is 0 in the last rounds, where the database also
keeps only the latest round's experiences (the original code's "unbias"
rounds), so the network estimates the greedy policy's own values.

:class:`DescriptorSarsaAgent` acts through the common agent protocol
(``reset()``, ``act(observation)``) on :class:`~pptutor.envs.descriptor_mdp.DescriptorMDPEnv`
observations, and through :meth:`DescriptorSarsaAgent.choose` on the
library's own :class:`~pptutor.envs.descriptor_mdp.Observation`.
"""
from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import torch

from pptutor.checks import (accepts, as_rng, check_fields, finite_float, function, instance, nonneg_int,
                            positive_float, positive_int, probability)
from pptutor.checks import seed as check_seed
from pptutor.envs.descriptor_actions import PickActions
from pptutor.envs.descriptor_mdp import DescriptorMDP, Observation
from pptutor.progress import progress
from pptutor.rl.descriptor_qnet import (MAX_BATCH, MAX_EXPERIENCES, MAX_FIT_STEPS, MAX_THREADS, DescriptorQNetwork,
                                        ExperienceDatabase, fit_labels, label_database, q_values)
from pptutor.rl.dqn import set_deterministic

__all__ = ["SarsaSettings", "epsilon_schedule", "DescriptorSarsaAgent", "RoundRecord", "train_descriptor_sarsa",
           "save_agent", "load_agent", "MAX_ROUNDS", "MAX_EPISODES"]

MAX_ROUNDS = 10_000        #: training rounds of Alg 4.2 (the dissertation ran 70)
MAX_EPISODES = 1_000_000   #: episodes of one round, or replays of one scene (the dissertation played 1000)
MAX_T = 10_000             #: temporary places of one episode (the scenarios' t_max is at most 10)


@accepts("zero SGD steps plays and labels a round without fitting (an evaluation round)", sgd_steps="zero")
@dataclass
class SarsaSettings:
    """Sizes of Alg 4.2 (dissertation: 70 rounds x 1000 episodes x 5000 SGD steps, batch 32, 25k experiences)."""

    rounds: int = 24
    episodes_per_round: int = 300
    episodes_per_scene: int = 15
    sgd_steps: int = 600
    batch: int = 32
    max_experiences: int = 6000
    gamma: float = 1.0
    lr: float = 1e-3
    epsilon_start: float = 1.0
    epsilon_end: float = 0.1
    greedy_rounds: int = 3
    seed: int = 0
    n_threads: int = 1

    def __post_init__(self) -> None:
        for name, most in (("rounds", MAX_ROUNDS), ("episodes_per_round", MAX_EPISODES),
                           ("episodes_per_scene", MAX_EPISODES), ("batch", MAX_BATCH),
                           ("max_experiences", MAX_EXPERIENCES), ("n_threads", MAX_THREADS)):
            positive_int(name, getattr(self, name), most)
        nonneg_int("sgd_steps", self.sgd_steps, MAX_FIT_STEPS)
        nonneg_int("greedy_rounds", self.greedy_rounds, self.rounds)
        for name in ("gamma", "epsilon_start", "epsilon_end"):
            probability(name, getattr(self, name))
        positive_float("lr", self.lr, 1.0)
        check_seed("seed", self.seed)


def epsilon_schedule(round_index: int, n_rounds: int, start: float = 1.0, end: float = 0.1,
                     greedy_rounds: int = 3) -> float:
    """Exploration rate of round ``round_index`` (0-based) out of ``n_rounds`` (Sec. 4.2.2).

    Linear from ``start`` (round 0) to ``end`` at the end of the first quarter
    of the rounds (``max(1, n_rounds // 4)`` rounds), ``end`` afterwards, and 0
    in the last ``greedy_rounds`` rounds.
    """
    n = positive_int("n_rounds", n_rounds, MAX_ROUNDS)
    i = nonneg_int("round_index", round_index, n - 1)
    g = nonneg_int("greedy_rounds", greedy_rounds, n)
    s, e = probability("start", start), probability("end", end)
    if i >= n - g:
        return 0.0
    ramp = max(1, n // 4)
    return e if i >= ramp else s + (e - s) * i / ramp


class DescriptorSarsaAgent:
    """Epsilon-greedy policy of a :class:`DescriptorQNetwork`; ties broken at random by ``rng``."""

    def __init__(self, net: DescriptorQNetwork, epsilon: float = 0.0, rng=0, max_picks: int = 64) -> None:
        self.net = instance("net", net, DescriptorQNetwork)
        self.epsilon = probability("epsilon", epsilon)
        self.rng = as_rng("rng", rng)
        self.max_picks = positive_int("max_picks", max_picks)

    def reset(self) -> None:
        """Nothing to forget between episodes: the state is in the observation."""

    def values(self, obs: Observation) -> np.ndarray:
        """Q of every available action: the picks when the hand is empty, else the places."""
        if obs.holding:
            return q_values(self.net, obs.state_image, obs.state_place, action_places=np.arange(self.net.n_places))
        return q_values(self.net, obs.state_image, obs.state_place, action_images=obs.picks.descriptors)

    def choose(self, obs: Observation, epsilon: float | None = None) -> tuple[str, int]:
        """``("pick", i)`` or ``("place", j)``: random with probability epsilon, else the best (Eq. A.5)."""
        instance("obs", obs, Observation)
        eps = self.epsilon if epsilon is None else probability("epsilon", epsilon)
        kind = "place" if obs.holding else "pick"
        n = self.net.n_places if obs.holding else len(obs.picks)
        if n == 0:
            return kind, 0
        if self.rng.random() < eps:
            return kind, int(self.rng.integers(n))
        q = self.values(obs)
        best = np.flatnonzero(q >= q.max() - 1e-12)
        return kind, int(best[self.rng.integers(len(best))])

    def act(self, observation: dict) -> int:
        """Action index for a :class:`~pptutor.envs.descriptor_mdp.DescriptorMDPEnv` observation dict."""
        instance("observation", observation, dict)
        missing = {"pick_mask", "pick_images", "state_image", "state_place", "holding"} - set(observation)
        if missing:
            raise ValueError(f"observation must hold the DescriptorMDPEnv keys; missing {sorted(missing)}")
        mask = np.asarray(observation["pick_mask"], bool)
        n = int(mask.sum())
        picks = PickActions(np.tile(np.eye(4), (n, 1, 1)), np.zeros(n), np.asarray(observation["pick_images"])[:n])
        obs = Observation(np.asarray(observation["state_image"]), np.asarray(observation["state_place"]),
                          picks, bool(observation["holding"]), 0)
        kind, i = self.choose(obs)
        return i if kind == "pick" else self.max_picks + i


@accepts("a measured duration: no work grows with it", seconds="huge")
@accepts("NaN: CPU time not measured (the default)", cpu_seconds="nan")
@accepts("NaN: a round without SGD steps has no loss", loss_first="nan", loss_last="nan")
@dataclass
class RoundRecord:
    """Learning-curve entry of one round: rates over its training episodes, database size, losses, time."""

    round: int
    epsilon: float
    episodes: int
    mean_reward: float
    place_success: float
    grasp_success: float
    temporary_places: float
    experiences: int
    loss_first: float
    loss_last: float
    seconds: float
    cpu_seconds: float = float("nan")

    def __post_init__(self) -> None:
        check_fields(self, skip=("loss_first", "loss_last"))
        nonneg_int("round", self.round, MAX_ROUNDS - 1)
        probability("epsilon", self.epsilon)
        positive_int("episodes", self.episodes, MAX_EPISODES)
        for name in ("mean_reward", "place_success", "grasp_success"):
            probability(name, getattr(self, name))
        finite_float("temporary_places", self.temporary_places, 0.0, MAX_T)
        nonneg_int("experiences", self.experiences, MAX_EXPERIENCES)
        for name in ("loss_first", "loss_last"):          # NaN: a round without SGD steps has no loss
            value = getattr(self, name)
            if not (isinstance(value, (float, np.floating)) and np.isnan(value)):
                finite_float(name, value, 0.0)
        finite_float("seconds", self.seconds, 0.0)
        if not np.isnan(self.cpu_seconds):
            finite_float("cpu_seconds", self.cpu_seconds, 0.0)


def _play(mdp: DescriptorMDP, agent: DescriptorSarsaAgent, db: ExperienceDatabase | None, eps: float) -> dict:
    """One episode from ``mdp.start()``; adds its experiences to ``db`` when given. Returns outcome counters."""
    obs = mdp.start()
    if len(obs.picks) == 0:
        return {"reward": 0.0, "success": False, "grasp": False, "temporary": 0, "skipped": True}
    s = (-1, -1)
    kind, i = agent.choose(obs, eps)
    a, a_img = _encode(db, obs, kind, i)
    total, grasped, success, temp = 0.0, False, False, 0
    while True:
        obs2, r, done, info = mdp.step(kind, i)
        total += r
        grasped |= info.grasp_success
        success |= info.place_success
        temp = info.temporary_places
        if kind == "pick":
            s2 = (a_img, -1)
        else:
            s2 = (s[0], i)
        if done:
            if db is not None:
                db.add(s, a, r, (-1, -1), (-1, -1), True)
            break
        kind2, i2 = agent.choose(obs2, eps)
        a2, a2_img = _encode(db, obs2, kind2, i2)
        if db is not None:
            db.add(s, a, r, s2, a2, False)
        s, kind, i, a, a_img = s2, kind2, i2, a2, a2_img
    return {"reward": total, "success": success, "grasp": grasped, "temporary": temp, "skipped": False}


def _encode(db, obs: Observation, kind: str, i: int) -> tuple[tuple[int, int], int]:
    """Database form of an action: a pick stores its descriptor once and refers to its id."""
    if kind == "place":
        return (-1, i), -1
    img = db.add_image(obs.picks.descriptors[i]) if db is not None else -1
    return (img, -1), img


def _paths(work: Path) -> dict:
    return {"state": work / "state.pt", "db": work / "database.npz", "log": work / "rounds.json"}


def _save_state(work: Path, net, opt, db: ExperienceDatabase, history, settings, rng_state) -> None:
    work.mkdir(parents=True, exist_ok=True)
    p = _paths(work)
    db.prune()
    torch.save({"net": net.state_dict(), "opt": opt.state_dict() if opt is not None else None,
                "config": net.config(), "rng": rng_state}, p["state"])
    imgs = np.stack(db._images) if db._images else np.zeros((0, *db.image_shape), np.float16)
    np.savez(p["db"], images=imgs, first=db._first_image, reward=db.reward, terminal=db.terminal,
             **{f: db.cols[f] for f in db.FIELDS})
    p["log"].write_text(json.dumps({"settings": asdict(settings), "history": [asdict(h) for h in history]}, indent=1))


def _load_state(work: Path, settings: SarsaSettings, net, db: ExperienceDatabase):
    p = _paths(work)
    if not (p["state"].exists() and p["db"].exists() and p["log"].exists()):
        return None
    log = json.loads(p["log"].read_text())
    if log["settings"] != asdict(settings):
        return None
    blob = torch.load(p["state"], map_location="cpu", weights_only=False)
    net.load_state_dict(blob["net"])
    z = np.load(p["db"])
    db._images = list(z["images"])
    db._first_image = int(z["first"])
    db.reward, db.terminal = z["reward"], z["terminal"]
    db.cols = {f: z[f] for f in db.FIELDS}
    return blob, [RoundRecord(**h) for h in log["history"]]


@accepts("a scene-seed offset of any size is a valid numpy seed; it adds no work", scene_seed_offset="huge")
def train_descriptor_sarsa(mdp: DescriptorMDP, settings: SarsaSettings, work: Path | None = None,
                           scene_seed_offset: int = 0, on_round=None) -> tuple[DescriptorQNetwork, list[RoundRecord]]:
    """Alg 4.2 on ``mdp`` with ``settings``; resumable from ``work`` (state after every finished round).

    Scene seeds are ``scene_seed_offset + settings.seed * 10**6 + round * 1000 + k``.
    ``on_round(record)`` is called after each round (progress reporting).
    """
    instance("mdp", mdp, DescriptorMDP)
    st = instance("settings", settings, SarsaSettings)
    if work is not None:
        _path("work", work)
    check_seed("scene_seed_offset", scene_seed_offset)
    if on_round is not None:
        function("on_round", on_round)
    set_deterministic(st.n_threads, st.seed)
    net = DescriptorQNetwork(mdp.n_places, mdp.shape, seed=st.seed)
    db = ExperienceDatabase(st.max_experiences, (12, *mdp.shape))
    rng = np.random.default_rng([st.seed, 42])
    opt, history, first = None, [], 0
    if work is not None:
        loaded = _load_state(Path(work), st, net, db)
        if loaded is not None:
            blob, history = loaded
            first = len(history)
            opt = torch.optim.Adam(net.parameters(), lr=st.lr)
            if blob["opt"] is not None:
                opt.load_state_dict(blob["opt"])
            rng.bit_generator.state = blob["rng"]
    agent = DescriptorSarsaAgent(net, rng=rng)
    n_scenes = -(-st.episodes_per_round // st.episodes_per_scene)
    for rnd in progress(range(first, st.rounds), desc="rounds", initial=first, total=st.rounds):
        t0, c0 = time.perf_counter(), time.process_time()
        eps = epsilon_schedule(rnd, st.rounds, st.epsilon_start, st.epsilon_end, st.greedy_rounds)
        if rnd >= st.rounds - st.greedy_rounds:
            db.max_experiences = 2 * st.episodes_per_round * max(1, mdp.spec.t_max // 2)
        outcomes = []
        for k in range(n_scenes):
            mdp.new_scene(scene_seed_offset + st.seed * 10**6 + rnd * 1000 + k)
            for _ in range(min(st.episodes_per_scene, st.episodes_per_round - len(outcomes))):
                outcomes.append(_play(mdp, agent, db, eps))
        db.prune()
        labels = label_database(net, db, st.gamma)
        losses, opt = fit_labels(net, db, labels, st.sgd_steps, rng, st.batch, st.lr, opt)
        played = [o for o in outcomes if not o["skipped"]] or [{"reward": 0, "success": 0, "grasp": 0, "temporary": 0}]
        rec = RoundRecord(rnd, eps, len(outcomes), float(np.mean([o["reward"] for o in played])),
                          float(np.mean([o["success"] for o in played])), float(np.mean([o["grasp"] for o in played])),
                          float(np.mean([o["temporary"] for o in played])), len(db),
                          losses[0] if losses else float("nan"), float(np.mean(losses[-50:])) if losses else float("nan"),
                          time.perf_counter() - t0, time.process_time() - c0)
        history.append(rec)
        if work is not None:
            _save_state(Path(work), net, opt, db, history, st, rng.bit_generator.state)
        if on_round is not None:
            on_round(rec)
    return net.eval(), history


def _path(name: str, value) -> Path:
    if isinstance(value, bool) or not isinstance(value, (str, Path)):
        raise TypeError(f"{name} must be a str or pathlib.Path, got {type(value).__name__} {value!r}")
    return Path(value)


def save_agent(path, net: DescriptorQNetwork, meta: dict) -> Path:
    """Write the network's weights, its configuration and JSON-serialisable ``meta`` to ``path``."""
    path = _path("path", path)
    instance("net", net, DescriptorQNetwork)
    instance("meta", meta, dict)
    try:
        json.dumps(meta)
    except (TypeError, ValueError) as err:
        raise TypeError(f"meta must be JSON-serialisable: {err}") from None
    path.parent.mkdir(parents=True, exist_ok=True)
    torch.save({"state_dict": {k: v.clone() for k, v in net.state_dict().items()}, "config": net.config(),
                "meta": meta}, path)
    return path


def load_agent(path) -> tuple[DescriptorQNetwork, dict]:
    """(network in eval mode, meta) from :func:`save_agent`'s file."""
    path = _path("path", path)
    if not path.is_file():
        raise ValueError(f"path must be an existing file written by save_agent, got {str(path)!r}")
    blob = torch.load(path, map_location="cpu", weights_only=True)
    c = blob["config"]
    net = DescriptorQNetwork(c["n_places"], tuple(c["shape"]), c["channels"], tuple(c["conv"]))
    net.load_state_dict(blob["state_dict"])
    return net.eval(), blob["meta"]
