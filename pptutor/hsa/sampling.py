"""Choosing several good effector poses from a trained HSA policy (Gualtieri 2021, Eq. 5.3, Sec. 5.3.3-5.3.4).

A greedy policy returns one pose per overt stage. On a real arm that pose
may be unreachable (no IK solution, no collision-free motion), so the
dissertation draws several high-valued poses and tries them in order.

**Top-n sampling (Eq. 5.3).** Each level turns its Q-estimate into a
number in [0, 1] and multiplies it into the value of the path that led
there::

    p_l = p_{l-1} (Q_l - Q_min) / (Q_max - Q_min),   p_0 = 1,   l = 1..L

(values clipped to [Q_min, Q_max]). At every level the ``n`` best partial
paths are kept (a beam of width ``n``), so the last level returns ``n``
effector poses ranked by ``p_L``: every level votes on the final choice,
and one level's mistaken value no longer decides alone. With the
single-stage targets of fn. 6 a Q-value is the expected reward of the
stage, so ``Q_min = 0`` and ``Q_max = 1`` (the original code's values; the
text's ``Q_max = 4`` refers to whole-episode returns).

**n-trial sampling (Sec. 5.3.4).** HSA runs ``n`` times with different
samples and the trial whose last level reached the highest value wins. The
grid networks here always score the same samples, so a trial differs by a
random shift of every level's grid within one sample cell
(:func:`shifted_level`), and the networks' values are read at the shifted
poses: the spatially equivariant CNN sees its input moved instead.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from pptutor.checks import accepts, as_rng, check_fields, finite_array, finite_float, instance, int_array, positive_int
from pptutor.checks import probability
from pptutor.geometry.transforms import check_pose
from pptutor.hsa.levels import Level
from pptutor.hsa.sense import EMPTY_SCENE


@dataclass
class Candidate:
    """A ranked effector pose: ``T_e``, the product ``p`` of Eq. 5.3, the actions and inputs per level."""

    T_e: np.ndarray
    p: float
    actions: list
    inputs: list
    values: list

    def __post_init__(self) -> None:
        check_fields(self)
        check_pose(self.T_e, "T_e")
        probability("p", self.p)
        k = len(self.actions)
        int_array("actions", self.actions, (k,), 0)
        finite_array("values", self.values, (k,))
        if len(self.inputs) != k:
            raise ValueError(f"inputs must hold one entry per action ({k}), got {len(self.inputs)}")


def _candidate(T_e, p, actions, inputs, values) -> Candidate:
    """A :class:`Candidate` of :func:`top_n`'s beam (built from checked poses and network values, no re-check)."""
    c = object.__new__(Candidate)
    c.__dict__.update(T_e=T_e, p=p, actions=actions, inputs=inputs, values=values)
    return c


#: widest beam :func:`top_n` keeps (Sec. 5.3.4 uses 10; the last level of a large beam scores n x actions)
MAX_BEAM = 1000
#: most descents :func:`n_trial` runs (each is a full pass through the hierarchy)
MAX_TRIALS = 1000


_Q_BOUNDS = "Q bounds are any reals with q_min < q_max (returns may be negative or above 1, Sec. 5.3.3: Q_max = 4)"


@accepts(_Q_BOUNDS, q_min="negative", q_max="huge")
def eq53_factor(q, q_min: float = 0.0, q_max: float = 1.0) -> np.ndarray:
    """``(Q - Q_min) / (Q_max - Q_min)`` clipped to [0, 1]: one level's factor of Eq. 5.3; ``q`` one level's
    values (n_actions,)."""
    q = finite_array("q", q, (None,))
    lo, hi = _q_bounds(q_min, q_max)
    return _eq53(q, lo, hi)


def _q_bounds(q_min, q_max) -> tuple[float, float]:
    lo, hi = finite_float("q_min", q_min), finite_float("q_max", q_max)
    if hi <= lo:
        raise ValueError(f"q_max must exceed q_min, got q_min={lo}, q_max={hi}")
    return lo, hi


def _eq53(q: np.ndarray, lo: float, hi: float) -> np.ndarray:
    return np.clip((q - lo) / (hi - lo), 0.0, 1.0)


@accepts(_Q_BOUNDS, q_min="negative", q_max="huge")
@accepts(EMPTY_SCENE, points="empty")
def top_n(agent, points, holding: bool, hand_image=None, t: int = 0, n: int = 10, q_min: float = 0.0,
          q_max: float = 1.0) -> list[Candidate]:
    """The ``n`` best effector poses by Eq. 5.3's ``p_L`` (a beam of width ``n`` through the levels), best first."""
    from pptutor.hsa.deep import _stage_args
    points, holding, hand_image, t = _stage_args(agent, points, holding, hand_image, t)
    n = positive_int("n", n, MAX_BEAM)
    q_min, q_max = _q_bounds(q_min, q_max)
    beams = [_candidate(np.array(agent.h.T1, dtype=float), 1.0, [], [], [])]
    for l, level in enumerate(agent.h.levels(holding)):
        scored = []
        for b in beams:
            values, x = agent.level_values(points, b.T_e, holding, l, hand_image, t)
            p = b.p * _eq53(values, q_min, q_max)
            for a in range(level.n_actions):
                scored.append((p[a], b, a, values[a], x if x.ndim == 3 else x[a]))
        scored.sort(key=lambda s: -s[0])            # stable: ties keep the network's output order
        beams = [_candidate(level.pose(b.T_e, a), float(p), b.actions + [a], b.inputs + [x], b.values + [float(v)])
                 for p, b, a, v, x in scored[:n]]
    return beams


def shifted_level(level: Level, rng: np.random.Generator) -> Level:
    """``level`` with its position grid moved by a uniform random fraction of one sample cell (n-trial sampling)."""
    instance("level", level, Level)
    if level.kind != "position":
        return level
    step = level.spacing
    shift = as_rng("rng", rng).uniform(-0.5, 0.5, 3) * step
    offsets = level.offsets.copy()
    offsets[:, :3, 3] += shift
    return replace(level, offsets=offsets)


@accepts(EMPTY_SCENE, points="empty")
def n_trial(agent, points, holding: bool, hand_image=None, t: int = 0, n: int = 10, rng=0):
    """Sec. 5.3.4: ``n`` greedy descents with shifted grids; the trial ending at the highest value wins.

    Returns (best Decision, the last-level values of every trial). The
    agent's hierarchy is restored afterwards.
    """
    from pptutor.hsa.deep import _stage_args
    points, holding, hand_image, t = _stage_args(agent, points, holding, hand_image, t)
    n, rng = positive_int("n", n, MAX_TRIALS), as_rng("rng", rng)
    original = agent.h
    best, finals = None, []
    try:
        for k in range(n):
            if k:
                grasp = tuple(shifted_level(lv, rng) for lv in original.grasp)
                place = tuple(shifted_level(lv, rng) for lv in original.place)
                agent.h = replace(original, grasp=grasp, place=place)
            dec = agent.decide(points, holding, hand_image, t, 0.0, rng)
            finals.append(dec.values[-1])
            if best is None or dec.values[-1] > best.values[-1]:
                best = dec
    finally:
        agent.h = original
    return best, np.array(finals)
