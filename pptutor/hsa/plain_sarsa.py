"""Sarsa across the levels of hierarchical spatial attention, one episode at a time (Gualtieri 2021, Sec. 5.3.1).

This is the learner of the tabular pegs-on-disks experiments written the way
one would explain it: a dictionary from (observation, action) to a value,
one episode after another, one decision after another. It is Alg. A.2 run on
the sense-move-effect MDP:

* each overt step is ``L = log2(m)`` sense decisions; at level ``l`` the agent
  sees ``observe(...)`` (level, step, holding bit and the three octant grids)
  and picks one of 8 octants greedily, ties broken uniformly at random;
* the value of the level-``l`` choice is moved toward the value of the choice
  made at level ``l + 1`` (no reward between sense decisions), and the value
  of the last level's choice toward the ground reward plus the value of the
  first choice of the next overt step (0 after the last step);
* there is no epsilon: every value starts at the optimistic
  ``ceil((t_max - t) / 2)``, so untried octants look at least as good as any
  tried one, and exploration comes from those values and from the coin flips
  between ties (Sec. 5.3.1).

:func:`pptutor.hsa.tabular.train_pegs_on_disks` is the fast version used for
the real runs: it plays hundreds of episodes side by side on integer arrays.
With ``batch=1`` it draws from its generator in the same order as this
function (the layout, then 8 uniforms per decision for the tie-break) and so
plays the very same episodes and learns the very same values; a test and
chapter 03 check that.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pptutor.checks import check_fields, finite_float, one_of, positive_int
from pptutor.checks import seed as seed_check
from pptutor.hsa.pegs_grid import sample_initial_states, step_batch, validate_grid
from pptutor.hsa.abstraction import cell_of_actions, observe, refine_focus
from pptutor.hsa.tables import optimistic_values

#: the most episodes one call may run: a bound on the work of this one-episode-at-a-time loop
MAX_EPISODES = 1_000_000


@dataclass
class PlainSarsaResult:
    """Per-episode returns and the learned table ``q[(observation, action)]`` of :func:`plain_sarsa`."""

    returns: np.ndarray
    q: dict = field(repr=False)

    def __post_init__(self) -> None:
        check_fields(self, returns=(None,))
        if len(self.returns) == 0:
            raise ValueError("returns must hold at least one episode's return, got none")


def plain_sarsa(m: int, n: int, n_episodes: int, seed: int = 0, alpha: float = 0.5,
                variant: str = "standard", learner: str = "sarsa") -> PlainSarsaResult:
    """Learn pegs on disks through HSA one episode at a time (see the module docstring).

    ``m`` grid side (a power of two), ``n`` pegs (= disks), ``alpha`` the
    constant step size, ``variant`` ``"standard"`` or ``"faulty"`` (the sensor),
    ``learner`` ``"sarsa"`` (target: the value of the action taken next) or
    ``"q_learning"`` (target: the best value of the next observation).
    """
    L = validate_grid(m, n)
    n_episodes = positive_int("n_episodes", n_episodes, MAX_EPISODES)
    alpha = finite_float("alpha", alpha, 0.0, 1.0, open_low=True)
    one_of("variant", variant, ("standard", "faulty"))
    one_of("learner", learner, ("sarsa", "q_learning"))
    rng = np.random.default_rng(seed_check("seed", seed))
    t_max = 2 * n
    start_value = optimistic_values(t_max).tolist()
    q: dict = {}
    returns = np.zeros(n_episodes)

    def choose(obs, t):
        """Greedy octant for ``obs``, ties broken at random; unseen pairs enter the table optimistically."""
        row = np.array([q.setdefault((obs, a), start_value[t]) for a in range(8)])
        tied = row >= row.max() - 1e-12
        return int(np.argmax(np.where(tied, rng.random(8), -1.0)))

    def target_of(obs, a):
        """What a preceding decision is moved toward: Q(obs, a) (Sarsa) or max_a' Q(obs, a') (Q-learning)."""
        return q[(obs, a)] if learner == "sarsa" else max(q[(obs, b)] for b in range(8))

    def update(step, reward, following):
        """Sarsa/Q-learning across the L decisions of one overt step; ``following`` = next step's first decision."""
        for level, (obs, a) in enumerate(step):
            if level < L - 1:
                target = target_of(*step[level + 1])
            else:
                target = reward + (0.0 if following is None else target_of(*following))
            q[(obs, a)] += alpha * (target - q[(obs, a)])

    for episode in range(n_episodes):
        pegs, disks = sample_initial_states(rng, 1, m, n)
        pegs, disks = pegs[0], disks[0]
        previous = None                                  # (decisions of the last overt step, its reward)
        for t in range(t_max):
            focus, step = np.zeros(3, dtype=np.int64), []
            for level in range(L):                       # L sense decisions narrow the focus to one cell
                obs = observe(pegs, disks, t, focus, level, m, variant)
                a = choose(obs, t)
                step.append((obs, a))
                focus = refine_focus(focus, level, a, m)
            cell = cell_of_actions([a for _, a in step], m)
            new_pegs, reward = step_batch(pegs[None], disks[None], np.array([cell]), m)   # move-effect
            pegs = new_pegs[0]
            if previous is not None:
                update(*previous, following=step[0])
            previous = (step, float(reward[0]))
            returns[episode] += float(reward[0])
        update(*previous, following=None)
    return PlainSarsaResult(returns=returns, q=q)
