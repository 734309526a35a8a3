"""Deep Q-learning on a small problem (Gualtieri 2021, App. A.3.2, Alg A.4, Eqs A.7-A.8).

DQN keeps the loop of tabular Q-learning (Alg A.1) and changes three things:

1. the table becomes a network ``Q(s, a; theta)`` with one output per action;
2. every transition ``(s, a, r, s', done)`` goes into a replay memory ``D``
   (oldest dropped when full, ``PruneDatabase``), and each update uses a random
   mini-batch of ``M`` transitions from it rather than the latest one;
3. targets use an outdated copy ``theta_hat`` of the weights, refreshed every
   ``K`` gradient steps, so the regression target does not move with every step.

The loss of one mini-batch is the mean squared difference between the target
and the current estimate:

* Eq A.7 (Q-learning): ``y = r + gamma * max_a' Q(s', a'; theta_hat)``;
* Eq A.8 (Sarsa):      ``y = r + gamma * Q(s', a'; theta_hat)`` with ``a'`` the
  action the behaviour policy actually took in ``s'``.

(The dissertation prints ``Q(s, a'; .)`` inside both targets and no discount;
the next state ``s'`` is meant, and ``gamma = 1`` recovers its form.) A
terminal ``s'`` contributes 0; a time-limit truncation still bootstraps.

:func:`train_dqn` runs Alg A.4 on any gymnasium env with a ``Discrete`` action
space and either ``Discrete`` observations (fed to the network one-hot) or
flat ``Box`` observations. It trains in seconds on the chapter 02 gridworld.
Determinism: one torch thread, deterministic algorithms, seeded initialisation
and a seeded ``numpy.random.Generator`` for exploration and batches.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np
import torch
from gymnasium import spaces
from torch import nn

from pptutor.checks import accepts, as_rng, bool_array, boolean, check_fields, finite_array, finite_float, instance, \
    integer, nonneg_int, one_of, positive_float, positive_int, probability
from pptutor.checks import seed as check_seed

__all__ = ["ReplayMemory", "DQNResult", "mlp_q_network", "dqn_targets", "train_dqn", "linear_epsilon",
           "set_deterministic"]


#: most SGD steps per environment step (replay ratios above a few dozen only overfit the memory)
MAX_UPDATES_PER_STEP = 1000
#: bounds on the sizes a call may ask for (each bounds memory or time, far above the course's runs)
MAX_EPISODES = 1_000_000
MAX_STEPS = 1_000_000          #: most environment steps per episode
MAX_BATCH = 65_536
MAX_CAPACITY = 10_000_000
MAX_ENTRIES = 100_000_000      #: most stored floats per replay array (capacity * obs_dim)
MAX_WIDTH = 65_536             #: most observation values, actions or hidden units of a network
MAX_TARGET_EVERY = 10_000_000
MAX_THREADS = 256


def set_deterministic(n_threads: int = 1, seed: int | None = None) -> None:
    """Fix torch's thread count, switch on deterministic algorithms and (optionally) seed torch."""
    n_threads = positive_int("n_threads", n_threads, MAX_THREADS)
    if seed is not None:
        seed = check_seed("seed", seed)
    torch.set_num_threads(n_threads)
    torch.use_deterministic_algorithms(True)
    if seed is not None:
        torch.manual_seed(seed)


class ReplayMemory:
    """Fixed-capacity experience database ``D`` of Alg A.4; the oldest entry goes first when full.

    Stores float observations (``obs_dim`` values each), integer actions,
    rewards, next observations, the next action taken (for Eq A.8) and
    whether ``s'`` is terminal. ``capacity`` <= MAX_CAPACITY, ``obs_dim`` <= MAX_WIDTH and
    ``capacity * obs_dim`` <= MAX_ENTRIES.
    """

    def __init__(self, capacity: int, obs_dim: int) -> None:
        self.capacity = positive_int("capacity", capacity, MAX_CAPACITY)
        d = positive_int("obs_dim", obs_dim, MAX_WIDTH)
        if self.capacity * d > MAX_ENTRIES:
            raise ValueError(f"capacity * obs_dim must be at most {MAX_ENTRIES} stored values, "
                             f"got {self.capacity} * {d}")
        self.obs = np.zeros((self.capacity, d), dtype=np.float32)
        self.next_obs = np.zeros((self.capacity, d), dtype=np.float32)
        self.action = np.zeros(self.capacity, dtype=np.int64)
        self.next_action = np.zeros(self.capacity, dtype=np.int64)
        self.reward = np.zeros(self.capacity, dtype=np.float32)
        self.terminal = np.zeros(self.capacity, dtype=bool)
        self._next = 0
        self.size = 0

    def add(self, obs, action: int, reward: float, next_obs, terminal: bool, next_action: int = 0) -> None:
        """Append one transition, overwriting the oldest one when the memory is full.

        ``obs``/``next_obs`` are finite (obs_dim,) vectors, ``reward`` finite, the actions ints >= 0.
        """
        obs, next_obs = self._row("obs", obs), self._row("next_obs", next_obs)
        action, next_action = integer("action", action, 0), integer("next_action", next_action, 0)
        reward, terminal = finite_float("reward", reward), boolean("terminal", terminal)
        i = self._next
        self.obs[i], self.next_obs[i] = obs, next_obs
        self.action[i], self.next_action[i] = action, next_action
        self.reward[i], self.terminal[i] = reward, terminal
        self._next = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def _row(self, name: str, x) -> np.ndarray:
        """``x`` as a finite (obs_dim,) vector; a float array passes with one sum (called every env step)."""
        d = self.obs.shape[1]
        if type(x) is np.ndarray and x.shape == (d,) and x.dtype.kind == "f" and math.isfinite(x.sum()):
            return x
        return finite_array(name, x, (d,))

    def sample(self, batch: int, rng: np.random.Generator) -> np.ndarray:
        """Indices of ``batch`` entries drawn uniformly with replacement (line 14 of Alg A.4)."""
        batch = positive_int("batch", batch, MAX_BATCH)
        instance("rng", rng, np.random.Generator)
        if self.size == 0:
            raise ValueError("cannot sample from an empty replay memory")
        return rng.integers(self.size, size=batch)

    def __len__(self) -> int:
        return self.size


def mlp_q_network(obs_dim: int, n_actions: int, hidden: int = 64, seed: int = 0) -> nn.Module:
    """A small ``obs_dim -> hidden -> hidden -> n_actions`` ReLU network, seeded initialisation.

    Each width is at most :data:`MAX_WIDTH`; ``seed`` a non-negative int.
    """
    d, n_act = positive_int("obs_dim", obs_dim, MAX_WIDTH), positive_int("n_actions", n_actions, MAX_WIDTH)
    h = positive_int("hidden", hidden, MAX_WIDTH)
    torch.manual_seed(check_seed("seed", seed))
    return nn.Sequential(nn.Linear(d, h), nn.ReLU(), nn.Linear(h, h), nn.ReLU(), nn.Linear(h, n_act))


@accepts("rewards are any finite numbers (a pair of rewards is no unit vector)", rewards="unit")
@accepts("any number of actions: an extra column of next_q is one more action", next_q="shape")
def dqn_targets(rewards, next_q, terminal, gamma: float, next_actions=None) -> np.ndarray:
    """Regression targets of Eq A.7 (``next_actions`` None) or Eq A.8 (Sarsa), one per transition.

    ``next_q`` (B, n_actions) holds ``Q(s', .; theta_hat)``; ``terminal`` (B,)
    marks transitions whose ``s'`` ends the episode (their target is ``r``).
    """
    r = finite_array("rewards", rewards, (None,))
    q = finite_array("next_q", next_q, (None, None))
    if len(q) != len(r):
        raise ValueError(f"next_q must have one row per entry of rewards ({len(r)}), got shape {q.shape}")
    if q.shape[1] == 0:
        raise ValueError(f"next_q must have at least one action column, got shape {q.shape}")
    done = bool_array("terminal", terminal)
    if done.shape != r.shape:
        raise ValueError(f"terminal must have shape {r.shape}, got {done.shape}")
    g = probability("gamma", gamma)
    if next_actions is None:
        boot = q.max(axis=1)
    else:
        a = np.asarray(next_actions)
        if a.shape != r.shape or not np.issubdtype(a.dtype, np.integer) or np.any((a < 0) | (a >= q.shape[1])):
            raise ValueError(f"next_actions must be {r.shape} ints in [0, {q.shape[1]})")
        boot = q[np.arange(len(r)), a]
    return r + g * np.where(done, 0.0, boot)


def linear_epsilon(start: float, end: float, over: int):
    """``epsilon(i)`` falling linearly from ``start`` to ``end`` over the first ``over`` episodes, then flat.

    ``over`` is at most :data:`MAX_EPISODES` (a longer schedule never ends within a run).
    """
    s, e, n = probability("start", start), probability("end", end), positive_int("over", over, MAX_EPISODES)
    return lambda i: e if i >= n else s + (e - s) * i / n


@accepts("NaN is the loss of an episode without a gradient step (still in warm-up)", losses="nan")
@dataclass
class DQNResult:
    """Trained network, per-episode undiscounted returns, mean loss per episode, steps taken.

    ``losses`` (one per episode, like ``returns``) is NaN for an episode without a gradient step;
    ``steps`` counts environment steps, at least one per episode.
    """

    network: nn.Module
    returns: np.ndarray
    losses: np.ndarray
    steps: int
    settings: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        check_fields(self, skip=("losses",), returns=(None,))
        if isinstance(self.losses, (str, bytes)) or self.losses is None:
            raise TypeError(f"losses must be an array of numbers, got {type(self.losses).__name__}")
        try:
            losses = np.asarray(self.losses, dtype=float)
        except (TypeError, ValueError):
            raise TypeError("losses must be an array of numbers") from None
        if losses.shape != np.shape(self.returns):
            raise ValueError(f"losses must have one entry per episode of returns ({len(self.returns)}), "
                             f"got shape {losses.shape}")
        if np.isinf(losses).any():
            raise ValueError("losses must be finite or NaN (no gradient step), got inf")
        n_ep = len(self.returns)
        nonneg_int("steps", self.steps)
        if not n_ep <= self.steps <= n_ep * MAX_STEPS:
            raise ValueError(f"steps must count the environment steps of the {n_ep} episodes "
                             f"(between {n_ep} and {n_ep} * MAX_STEPS), got {self.steps}")

    def q_values(self, observations) -> np.ndarray:
        """``Q(s, .)`` (B, n_actions) for already-encoded finite observations (B, obs_dim)."""
        obs = finite_array("observations", observations, (None, None)).astype(np.float32)
        with torch.no_grad():
            return self.network(torch.from_numpy(obs)).double().numpy()


def _encoder(space: spaces.Space):
    if isinstance(space, spaces.Discrete):
        n, start = int(space.n), int(space.start)
        eye = np.eye(n, dtype=np.float32)
        return n, lambda obs: eye[int(obs) - start]
    if isinstance(space, spaces.Box) and len(space.shape) == 1:
        return int(space.shape[0]), lambda obs: np.asarray(obs, dtype=np.float32)
    raise ValueError(f"env.observation_space must be Discrete or a flat Box, got {space}")


def train_dqn(env: gym.Env, n_episodes: int, *, rule: str = "q", gamma: float = 1.0, epsilon=0.1,
              batch: int = 32, updates_per_step: int = 1, target_every: int = 100, capacity: int = 5000,
              lr: float = 1e-3, hidden: int = 64, max_steps: int = 200, warmup: int = 64, seed: int = 0,
              n_threads: int = 1) -> DQNResult:
    """Alg A.4 on ``env``: epsilon-greedy episodes, replay, ``updates_per_step`` SGD steps per env step.

    ``rule`` is ``"q"`` (Eq A.7) or ``"sarsa"`` (Eq A.8); ``epsilon`` a number
    or a function of the episode index (see :func:`linear_epsilon`);
    ``target_every`` is K, the gradient steps between copies of theta into
    theta_hat; ``batch`` is M. No update happens until ``warmup`` transitions
    are stored. Adam with step size ``lr`` performs the gradient steps.
    """
    one_of("rule", rule, ("q", "sarsa"))
    if not all(hasattr(env, a) for a in ("action_space", "observation_space", "reset", "step")):
        raise TypeError(f"env must be a gymnasium Env (action_space, observation_space, reset, step), "
                        f"got {type(env).__name__}")
    n_ep, g = positive_int("n_episodes", n_episodes, MAX_EPISODES), probability("gamma", gamma)
    batch, k_target = positive_int("batch", batch, MAX_BATCH), positive_int("target_every", target_every,
                                                                           MAX_TARGET_EVERY)
    per_step = positive_int("updates_per_step", updates_per_step, MAX_UPDATES_PER_STEP)
    max_steps = positive_int("max_steps", max_steps, MAX_STEPS)
    capacity = positive_int("capacity", capacity, MAX_CAPACITY)
    warmup = nonneg_int("warmup", warmup)
    if warmup > capacity:
        raise ValueError(f"warmup must be at most capacity ({capacity}): the memory never holds more, "
                         f"got {warmup}")
    hidden = positive_int("hidden", hidden, MAX_WIDTH)
    positive_int("n_threads", n_threads, MAX_THREADS)
    check_seed("seed", seed)
    lr = positive_float("lr", lr)
    eps_at = epsilon if callable(epsilon) else (lambda i, e=probability("epsilon", epsilon): e)
    if not isinstance(env.action_space, spaces.Discrete):
        raise ValueError(f"env.action_space must be Discrete, got {env.action_space}")
    n_act = int(env.action_space.n)
    obs_dim, encode = _encoder(env.observation_space)
    rng = as_rng("seed", seed)
    set_deterministic(n_threads, seed)
    net = mlp_q_network(obs_dim, n_act, hidden, seed)
    target = mlp_q_network(obs_dim, n_act, hidden, seed)
    target.load_state_dict(net.state_dict())                      # line 3: theta_hat <- theta
    opt = torch.optim.Adam(net.parameters(), lr=lr)
    memory = ReplayMemory(capacity, obs_dim)
    returns, losses, k, steps = np.zeros(n_ep), np.zeros(n_ep), 0, 0

    def act(x: np.ndarray, eps: float) -> int:
        if rng.random() < eps:
            return int(rng.integers(n_act))
        with torch.no_grad():
            q = net(torch.from_numpy(x[None]))[0].numpy()
        best = np.flatnonzero(q == q.max())
        return int(best[rng.integers(len(best))])

    for i in range(n_ep):
        eps = probability("epsilon", eps_at(i))
        obs, _ = env.reset(seed=int(rng.integers(2**31 - 1)))
        x = encode(obs)
        a = act(x, eps)
        ep_losses = []
        for _ in range(max_steps):
            obs2, r, terminated, truncated, _ = env.step(a)
            x2 = encode(obs2)
            a2 = act(x2, eps)                                     # a' of Eq A.8 (also the next action taken)
            memory.add(x, a, r, x2, terminated, a2)              # line 10; full memory drops the oldest
            returns[i] += r
            steps += 1
            if len(memory) >= warmup:
                for _ in range(per_step):                        # lines 12-20
                    idx = memory.sample(batch, rng)
                    with torch.no_grad():
                        next_q = target(torch.from_numpy(memory.next_obs[idx])).double().numpy()
                    y = dqn_targets(memory.reward[idx], next_q, memory.terminal[idx], g,
                                    memory.next_action[idx] if rule == "sarsa" else None)
                    q = net(torch.from_numpy(memory.obs[idx])).gather(
                        1, torch.from_numpy(memory.action[idx])[:, None])[:, 0]
                    loss = torch.mean((torch.from_numpy(y.astype(np.float32)) - q) ** 2)
                    opt.zero_grad()
                    loss.backward()
                    opt.step()
                    ep_losses.append(float(loss.detach()))
                    k += 1
                    if k >= k_target:
                        k = 0
                        target.load_state_dict(net.state_dict())
            if terminated or truncated:
                break
            x, a = x2, a2
        losses[i] = np.mean(ep_losses) if ep_losses else np.nan
    settings = dict(rule=rule, gamma=g, batch=batch, target_every=k_target, capacity=memory.capacity, lr=lr,
                    hidden=hidden, updates_per_step=per_step, warmup=warmup, seed=seed, n_episodes=n_ep)
    return DQNResult(net.eval(), returns, losses, steps, settings)
