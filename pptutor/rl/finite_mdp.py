"""Finite Markov decision processes and their exact solution (Gualtieri 2021, App. A.1-A.2).

A :class:`FiniteMDP` holds the tuple of Def. A.1 as arrays: transition
probabilities ``T[s, a, s'] = Pr(s' | s, a)`` and rewards ``R[s, a, s']``, plus
an initial-state distribution, an optional set of terminal (absorbing) states
and a finite horizon ``t_max`` (the number of decisions in one episode).

Two exact solvers compute optimal action values:

* :func:`backward_induction` gives the time-indexed ``q*_t(s, a)`` of the
  finite-horizon problem (Eq. A.3 applied from the last step backwards);
* :func:`value_iteration` gives the stationary ``q*(s, a)`` that ignores the
  horizon (episodes end only in terminal states, or ``gamma < 1``).

How time enters. App. A.1 points out that in a finite-horizon MDP the state
must contain the time step, because the best action can depend on how many
steps are left. The gymnasium wrapper
:class:`~pptutor.rl.mdp_env.FiniteMDPEnv` offers both readings: with
``time_in_obs=True`` the observation is the pair ``(t, s)`` and its optimal
values are exactly :func:`backward_induction`'s; with ``time_in_obs=False`` the
observation is ``s`` alone, the horizon is a time limit the agent cannot see
(gymnasium's ``truncated``), and the stationary :func:`value_iteration` values
are the target.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from pptutor.checks import accepts, as_rng, finite_array, finite_float, integer, positive_float, positive_int, \
    probability

#: longest horizon a FiniteMDP may have (backward induction and the time-expanded MDP grow with it)
MAX_HORIZON = 100_000
#: most entries of a random_mdp's transition table, n_states**2 * n_actions (8 bytes each)
MAX_TABLE_ENTRIES = 50_000_000

_ATOL = 1e-8


class FiniteMDP:
    """A finite MDP ``<S, A, T, R>`` with initial distribution, terminal states and horizon.

    Parameters
    ----------
    transitions:
        ``(n_states, n_actions, n_states)`` array, ``T[s, a, s'] = Pr(s' | s, a)``;
        every row ``T[s, a, :]`` must be a probability vector.
    rewards:
        ``(n_states, n_actions, n_states)`` array ``R[s, a, s']`` (or an
        ``(n_states, n_actions)`` array, used for every ``s'``).
    horizon:
        ``t_max``, the number of actions in one episode (an int >= 1).
    initial:
        ``(n_states,)`` probability vector of the first state; default: state 0.
    terminal:
        Indices (or a boolean mask) of absorbing states. Entering one ends the
        episode; its own action values are 0 by definition.
    state_names, action_names:
        Optional labels used by pictures and printouts.
    """

    def __init__(self, transitions, rewards, horizon: int, initial=None, terminal=None,
                 state_names: Sequence[str] | None = None,
                 action_names: Sequence[str] | None = None) -> None:
        T = finite_array("transitions", transitions, (None, None, None))
        if T.shape[0] != T.shape[2] or T.shape[0] < 1 or T.shape[1] < 1:
            raise ValueError(f"transitions must have shape (n_states, n_actions, n_states), got {T.shape}")
        n_s, n_a = T.shape[0], T.shape[1]
        if np.any(T < -_ATOL):
            raise ValueError("transitions must hold non-negative probabilities")
        sums = T.sum(axis=2)
        if not np.allclose(sums, 1.0, atol=1e-6):
            s, a = np.argwhere(~np.isclose(sums, 1.0, atol=1e-6))[0]
            raise ValueError(f"transitions[{s}, {a}, :] must sum to 1, sums to {sums[s, a]:.6g}")
        R = finite_array("rewards", rewards)
        if R.shape == (n_s, n_a):
            R = np.repeat(R[:, :, None], n_s, axis=2)
        if R.shape != (n_s, n_a, n_s):
            raise ValueError(f"rewards must have shape {(n_s, n_a, n_s)} or {(n_s, n_a)}, got {R.shape}")
        horizon = positive_int("horizon", horizon, MAX_HORIZON)
        if initial is None:
            I = np.zeros(n_s)
            I[0] = 1.0
        else:
            I = finite_array("initial", initial, (n_s,))
            if np.any(I < 0) or not np.isclose(I.sum(), 1.0, atol=1e-6):
                raise ValueError(f"initial must be a probability vector of length {n_s}")
        term = np.zeros(n_s, dtype=bool)
        if terminal is not None:
            t_arr = np.asarray(terminal)
            if t_arr.dtype == bool:
                if t_arr.shape != (n_s,):
                    raise ValueError(f"terminal mask must have length {n_s}, got shape {t_arr.shape}")
                term = t_arr.copy()
            else:
                if t_arr.size and not np.issubdtype(t_arr.dtype, np.integer):
                    raise ValueError(f"terminal must be a boolean mask or integer state indices, "
                                     f"got {np.asarray(terminal).tolist()!r}")
                idx = t_arr.astype(int).ravel()
                if np.any(idx < 0) or np.any(idx >= n_s):
                    raise ValueError(f"terminal indices must lie in [0, {n_s}), got {idx.tolist()}")
                term[idx] = True
        if np.any(I[term] > 0):
            raise ValueError("initial must put no probability on terminal states")
        for name, labels, n in (("state_names", state_names, n_s), ("action_names", action_names, n_a)):
            if labels is not None and len(labels) != n:
                raise ValueError(f"{name} must have {n} entries, got {len(labels)}")
        self.transitions = T / sums[:, :, None]
        self.rewards = R
        self.horizon = int(horizon)
        self.initial = I / I.sum()
        self.terminal = term
        self.state_names = list(state_names) if state_names is not None else [f"s{i + 1}" for i in range(n_s)]
        self.action_names = list(action_names) if action_names is not None else [f"a{i + 1}" for i in range(n_a)]

    @property
    def n_states(self) -> int:
        """``|S|``."""
        return self.transitions.shape[0]

    @property
    def n_actions(self) -> int:
        """``|A|``."""
        return self.transitions.shape[1]

    def expected_reward(self) -> np.ndarray:
        """``(n_states, n_actions)`` array of ``E[R(s, a, s')]`` over ``s' ~ T(s, a, .)``."""
        return np.einsum("ijk,ijk->ij", self.transitions, self.rewards)

    def __repr__(self) -> str:
        return (f"FiniteMDP(n_states={self.n_states}, n_actions={self.n_actions}, "
                f"horizon={self.horizon}, terminal={np.flatnonzero(self.terminal).tolist()})")


def backward_induction(mdp: FiniteMDP, gamma: float = 1.0) -> np.ndarray:
    """Exact time-indexed optimal action values of the finite-horizon problem.

    Returns ``q`` of shape ``(horizon, n_states, n_actions)`` where ``q[t, s, a]``
    is the best expected sum of (discounted) rewards when action ``a`` is taken
    in state ``s`` at step ``t`` (0-based) and ``horizon - t - 1`` decisions
    remain afterwards: ``q[t] = E[R + gamma * max_a' q[t+1](s', a')]`` (Eq. A.3)
    with ``q[horizon] = 0`` and zero value in terminal states.
    """
    if not isinstance(mdp, FiniteMDP):
        raise TypeError(f"mdp must be a FiniteMDP, got {type(mdp).__name__}")
    gamma = probability("gamma", gamma)
    r_bar = mdp.expected_reward()
    q = np.zeros((mdp.horizon, mdp.n_states, mdp.n_actions))
    v_next = np.zeros(mdp.n_states)
    for t in reversed(range(mdp.horizon)):
        q[t] = r_bar + gamma * mdp.transitions @ v_next
        q[t][mdp.terminal] = 0.0
        v_next = q[t].max(axis=1)
    return q


def value_iteration(mdp: FiniteMDP, gamma: float = 1.0, tol: float = 1e-10,
                    max_iter: int = 100_000) -> np.ndarray:
    """Exact stationary optimal action values, ignoring the horizon.

    Iterates Eq. A.3 (``q <- E[R + gamma * max_a' q(s', a')]``, terminal
    states worth 0) from ``q = 0`` until the largest change is below ``tol``.
    Returns an ``(n_states, n_actions)`` array. With ``gamma = 1`` this
    converges when every policy worth following reaches a terminal state
    (e.g. a shortest-path problem with negative step rewards); otherwise it
    raises ``RuntimeError`` after ``max_iter`` sweeps.
    """
    if not isinstance(mdp, FiniteMDP):
        raise TypeError(f"mdp must be a FiniteMDP, got {type(mdp).__name__}")
    gamma = probability("gamma", gamma)
    tol = positive_float("tol", tol)
    max_iter = positive_int("max_iter", max_iter)
    r_bar = mdp.expected_reward()
    q = np.zeros((mdp.n_states, mdp.n_actions))
    for _ in range(int(max_iter)):
        v = q.max(axis=1)
        v[mdp.terminal] = 0.0
        q_new = r_bar + gamma * mdp.transitions @ v
        q_new[mdp.terminal] = 0.0
        if np.max(np.abs(q_new - q)) < tol:
            return q_new
        q = q_new
    raise RuntimeError(f"value_iteration did not converge in {max_iter} sweeps "
                       f"(gamma={gamma}); values may be unbounded")


def time_expanded_mdp(mdp: FiniteMDP) -> FiniteMDP:
    """The finite-horizon ``mdp`` as a process that never stops: time in the state, plus one absorbing end state.

    State ``t * n_states + s`` is "in ``s`` with ``t`` decisions taken"
    (``t < horizon``); the last index, ``horizon * n_states``, is the absorbing
    state that every episode enters after ``horizon`` decisions or on entering
    a terminal state of ``mdp`` (it pays nothing and leads only to itself).
    This is the conversion of Gualtieri 2021, Ch. 5, footnote 4: once the end
    is a state, the discounted, infinite-horizon definitions apply, and
    :func:`value_iteration` of this MDP equals :func:`backward_induction` of
    ``mdp`` for every ``gamma`` (the indexing is that of
    :class:`~pptutor.rl.mdp_env.FiniteMDPEnv` with ``time_in_obs=True``).
    """
    if not isinstance(mdp, FiniteMDP):
        raise TypeError(f"mdp must be a FiniteMDP, got {type(mdp).__name__}")
    n_s, n_a, H = mdp.n_states, mdp.n_actions, mdp.horizon
    end = H * n_s
    T = np.zeros((end + 1, n_a, end + 1))
    R = np.zeros((end + 1, n_a, end + 1))
    T[end, :, end] = 1.0
    for t in range(H):
        rows = slice(t * n_s, (t + 1) * n_s)
        for s2 in range(n_s):
            goes_to = end if (t + 1 == H or mdp.terminal[s2]) else (t + 1) * n_s + s2
            T[rows, :, goes_to] += mdp.transitions[:, :, s2]
            R[rows, :, goes_to] += mdp.transitions[:, :, s2] * mdp.rewards[:, :, s2]
        dead = t * n_s + np.flatnonzero(mdp.terminal)      # terminal states of mdp: worth 0, straight to the end
        T[dead], R[dead] = 0.0, 0.0
        T[dead, :, end] = 1.0
    with np.errstate(invalid="ignore", divide="ignore"):
        R = np.where(T > 0, R / np.where(T > 0, T, 1.0), 0.0)   # R[s, a, s'] = the mean reward on that arrow
    initial = np.zeros(end + 1)
    initial[:n_s] = mdp.initial
    names = [f"t{t} {name}" for t in range(H) for name in mdp.state_names] + ["end"]
    return FiniteMDP(T, R, H, initial=initial, terminal=[end], state_names=names, action_names=mdp.action_names)


@accepts("zero rewards everywhere are a valid (trivial) MDP", reward_scale="zero")
def random_mdp(n_states: int, n_actions: int, horizon: int, rng: np.random.Generator,
               n_terminal: int = 0, reward_scale: float = 1.0, sparsity: float = 0.0) -> FiniteMDP:
    """A random FiniteMDP for tests and exercises.

    Transition rows are Dirichlet(1) draws (entries zeroed with probability
    ``sparsity``, at least one kept); rewards are uniform in
    ``[-reward_scale, reward_scale]``. The last ``n_terminal`` states are
    terminal; the first state is the start state.
    """
    rng = as_rng("rng", rng)
    n_states, n_actions = positive_int("n_states", n_states), positive_int("n_actions", n_actions)
    if n_states * n_states * n_actions > MAX_TABLE_ENTRIES:
        raise ValueError(f"n_states**2 * n_actions must be at most {MAX_TABLE_ENTRIES} (the transition table), "
                         f"got n_states={n_states}, n_actions={n_actions}")
    positive_int("horizon", horizon, MAX_HORIZON)
    n_terminal = integer("n_terminal", n_terminal, 0, n_states - 1)
    sparsity = finite_float("sparsity", sparsity, 0.0, 1.0, open_high=True)
    reward_scale = finite_float("reward_scale", reward_scale, 0.0)
    T = rng.dirichlet(np.ones(n_states), size=(n_states, n_actions))
    if sparsity > 0:
        keep = rng.random(T.shape) >= sparsity
        keep[np.arange(n_states)[:, None], np.arange(n_actions)[None, :],
             rng.integers(n_states, size=(n_states, n_actions))] = True
        T = T * keep
        T /= T.sum(axis=2, keepdims=True)
    R = rng.uniform(-reward_scale, reward_scale, size=(n_states, n_actions, n_states))
    terminal = list(range(n_states - n_terminal, n_states))
    return FiniteMDP(T, R, horizon, terminal=terminal)


def fig_a1_mdp(horizon: int = 3) -> FiniteMDP:
    """An MDP shaped like Gualtieri 2021, Fig. A.1: states s1, s2, s3 and actions a1, a2.

    The figure writes its probabilities and rewards on its arrows; the copy
    of the text this course works from lacks the drawing, so these numbers
    are ours. s1 is the start, s3 is terminal ("done").

    ====  ======  ===========================================
    s     a       next state: probability (reward)
    ====  ======  ===========================================
    s1    a1      s2: 0.9 (+1),  s3: 0.1 (0)
    s1    a2      s1: 0.5 (0),   s3: 0.5 (+1)
    s2    a1      s3: 1.0 (+2)
    s2    a2      s1: 1.0 (+1.5)
    ====  ======  ===========================================

    With ``horizon = 3`` the optimal first action is a1 (``q*_0(s1) = (3.06, 1.85)``),
    and the best action in s2 depends on the time left: a2 with two steps to
    go (2.4 vs 2), a1 with one (2 vs 1.5).
    """
    T = np.zeros((3, 2, 3))
    R = np.zeros((3, 2, 3))
    T[0, 0, 1], T[0, 0, 2] = 0.9, 0.1
    T[0, 1, 0], T[0, 1, 2] = 0.5, 0.5
    T[1, 0, 2] = 1.0
    T[1, 1, 0] = 1.0
    T[2, :, 2] = 1.0
    R[0, 0, 1] = 1.0
    R[0, 1, 2] = 1.0
    R[1, 0, 2] = 2.0
    R[1, 1, 0] = 1.5
    return FiniteMDP(T, R, horizon, terminal=[2], state_names=["s1", "s2", "s3"], action_names=["a1", "a2"])
