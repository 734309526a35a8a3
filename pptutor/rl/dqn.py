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

from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np
import torch
from gymnasium import spaces
from torch import nn

from pptutor.checks import as_rng, finite_array, one_of, positive_float, positive_int, probability

__all__ = ["ReplayMemory", "DQNResult", "mlp_q_network", "dqn_targets", "train_dqn", "linear_epsilon",
           "set_deterministic"]


#: most SGD steps per environment step (replay ratios above a few dozen only overfit the memory)
MAX_UPDATES_PER_STEP = 1000


def set_deterministic(n_threads: int = 1, seed: int | None = None) -> None:
    """Fix torch's thread count, switch on deterministic algorithms and (optionally) seed torch."""
    torch.set_num_threads(positive_int("n_threads", n_threads))
    torch.use_deterministic_algorithms(True)
    if seed is not None:
        torch.manual_seed(int(seed))


class ReplayMemory:
    """Fixed-capacity experience database ``D`` of Alg A.4; the oldest entry goes first when full.

    Stores float observations (``obs_dim`` values each), integer actions,
    rewards, next observations, the next action taken (for Eq A.8) and
    whether ``s'`` is terminal.
    """

    def __init__(self, capacity: int, obs_dim: int) -> None:
        self.capacity = positive_int("capacity", capacity)
        d = positive_int("obs_dim", obs_dim)
        self.obs = np.zeros((self.capacity, d), dtype=np.float32)
        self.next_obs = np.zeros((self.capacity, d), dtype=np.float32)
        self.action = np.zeros(self.capacity, dtype=np.int64)
        self.next_action = np.zeros(self.capacity, dtype=np.int64)
        self.reward = np.zeros(self.capacity, dtype=np.float32)
        self.terminal = np.zeros(self.capacity, dtype=bool)
        self._next = 0
        self.size = 0

    def add(self, obs, action: int, reward: float, next_obs, terminal: bool, next_action: int = 0) -> None:
        """Append one transition, overwriting the oldest one when the memory is full."""
        i = self._next
        self.obs[i], self.next_obs[i] = obs, next_obs
        self.action[i], self.next_action[i] = int(action), int(next_action)
        self.reward[i], self.terminal[i] = float(reward), bool(terminal)
        self._next = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, batch: int, rng: np.random.Generator) -> np.ndarray:
        """Indices of ``batch`` entries drawn uniformly with replacement (line 14 of Alg A.4)."""
        if self.size == 0:
            raise ValueError("cannot sample from an empty replay memory")
        return rng.integers(self.size, size=positive_int("batch", batch))

    def __len__(self) -> int:
        return self.size


def mlp_q_network(obs_dim: int, n_actions: int, hidden: int = 64, seed: int = 0) -> nn.Module:
    """A small ``obs_dim -> hidden -> hidden -> n_actions`` ReLU network, seeded initialisation."""
    torch.manual_seed(int(seed))
    h = positive_int("hidden", hidden)
    return nn.Sequential(nn.Linear(positive_int("obs_dim", obs_dim), h), nn.ReLU(), nn.Linear(h, h), nn.ReLU(),
                         nn.Linear(h, positive_int("n_actions", n_actions)))


def dqn_targets(rewards, next_q, terminal, gamma: float, next_actions=None) -> np.ndarray:
    """Regression targets of Eq A.7 (``next_actions`` None) or Eq A.8 (Sarsa), one per transition.

    ``next_q`` (B, n_actions) holds ``Q(s', .; theta_hat)``; ``terminal`` (B,)
    marks transitions whose ``s'`` ends the episode (their target is ``r``).
    """
    r = finite_array("rewards", rewards, (None,))
    q = finite_array("next_q", next_q, (len(r), None))
    done = np.asarray(terminal, dtype=bool)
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
    """``epsilon(i)`` falling linearly from ``start`` to ``end`` over the first ``over`` episodes, then flat."""
    s, e, n = probability("start", start), probability("end", end), positive_int("over", over)
    return lambda i: e if i >= n else s + (e - s) * i / n


@dataclass
class DQNResult:
    """Trained network, per-episode undiscounted returns, mean loss per episode, steps taken."""

    network: nn.Module
    returns: np.ndarray
    losses: np.ndarray
    steps: int
    settings: dict = field(default_factory=dict)

    def q_values(self, observations) -> np.ndarray:
        """``Q(s, .)`` (B, n_actions) for already-encoded observations (B, obs_dim)."""
        with torch.no_grad():
            return self.network(torch.as_tensor(np.asarray(observations, np.float32))).double().numpy()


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
    n_ep, g = positive_int("n_episodes", n_episodes), probability("gamma", gamma)
    batch, k_target = positive_int("batch", batch), positive_int("target_every", target_every)
    per_step, max_steps = positive_int("updates_per_step", updates_per_step, MAX_UPDATES_PER_STEP), positive_int("max_steps", max_steps)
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
