"""The agent protocol every method of the course follows, a random agent, and an episode loop.

A method is an agent: it sees observations and returns actions, nothing else
(the ravens split of task and agent). Chapter 06's hand-built pipeline, the
learned descriptor-MDP policy, deep HSA and the regrasp planners all
implement::

    agent.reset()                 # forget the last episode
    action = agent.act(obs)       # one action for one observation

and :func:`run_episode` runs any of them on any environment.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import gymnasium as gym

from pptutor.checks import as_rng, check_fields, finite_float, instance, positive_int
from pptutor.checks import seed as check_seed


@runtime_checkable
class Agent(Protocol):
    """What every agent provides: ``reset()`` before an episode, ``act(observation) -> action``."""

    def reset(self) -> None: ...

    def act(self, observation: Any) -> Any: ...


class RandomAgent:
    """Uniformly random actions from ``action_space`` (the random baseline of Table 4.1), seeded by ``seed``."""

    def __init__(self, action_space: gym.Space, seed=0) -> None:
        if not isinstance(action_space, gym.Space):
            raise TypeError(f"action_space must be a gymnasium Space, got {type(action_space).__name__}")
        self.action_space = action_space
        self._seed = seed
        self.reset()

    def reset(self) -> None:
        """Restart the action sequence from the seed."""
        self.action_space.seed(int(as_rng("seed", self._seed).integers(2 ** 31)))

    def act(self, observation: Any) -> Any:
        return self.action_space.sample()


@dataclass
class EpisodeLog:
    """Rewards per step, whether the episode ended by the goal (``terminated``), and the last info."""

    rewards: list = field(default_factory=list)
    terminated: bool = False
    truncated: bool = False
    info: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        check_fields(self)
        for i, r in enumerate(self.rewards):
            finite_float(f"rewards[{i}]", r)

    @property
    def total_reward(self) -> float:
        return float(sum(self.rewards))


def run_episode(env: gym.Env, agent: Agent, seed: int | None = None, max_steps: int = 1000) -> EpisodeLog:
    """Reset ``env`` (with ``seed``) and ``agent``, then step until the episode ends or ``max_steps``."""
    if not isinstance(agent, Agent):
        raise TypeError(f"agent must have reset() and act(observation), got {type(agent).__name__}")
    instance("env", env, gym.Env, "gymnasium.Env")
    max_steps = positive_int("max_steps", max_steps, 10_000_000)
    if seed is not None:
        seed = check_seed("seed", seed)
    obs, info = env.reset(seed=seed)
    agent.reset()
    log = EpisodeLog(info=info)
    for _ in range(max_steps):
        obs, reward, terminated, truncated, info = env.step(agent.act(obs))
        log.rewards.append(float(reward))
        log.terminated, log.truncated, log.info = bool(terminated), bool(truncated), info
        if terminated or truncated:
            break
    return log
