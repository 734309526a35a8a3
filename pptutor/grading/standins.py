"""Stand-ins: what a check passes when the exercise needs an object, not just data.

A check must never hand student code an object that can compute the answer
(a :class:`pptutor.rl.FiniteMDPEnv` knows ``q_star()``, a
:class:`pptutor.planning.motion.BoxWorld` knows ``segment_hits``). A stand-in
is a recipe of plain data; the student's side builds a small object from it
(:data:`pptutor.grading._kernel_side.STANDINS`) that offers only what the
exercise is about::

    env = FiniteMDPEnv(mdp, time_in_obs=True)            # grader side: q_star() for the answer
    got = student.call("q_learning_table", tabular_env(env), 2000, 0.5, 1.0, 1.0, seed)

To add one, write its class in ``_kernel_side.py`` (standard library and numpy
only, data kept out of sight in closures), register it in ``STANDINS`` there,
and add a constructor here.
"""
from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np


@dataclasses.dataclass(frozen=True)
class StandIn:
    """``kind`` (a key of ``_kernel_side.STANDINS``) and the keyword data its class is built from."""

    kind: str
    data: dict

    def build(self) -> Any:
        """The student-side object, built in this process (for the in-notebook self-check)."""
        from pptutor.grading._kernel_side import decode_args
        from pptutor.grading.codec import encode_args

        req, resolve = decode_args(encode_args("_", [((self,), {})]), {})
        return resolve(req["calls"][0][0])[0]


def tabular_env(env) -> StandIn:
    """A :class:`pptutor.rl.FiniteMDPEnv` as a stand-in: same dynamics and seeds, no model, no ``q_star``."""
    mdp = env.mdp
    return StandIn("tabular_env", {
        "transitions": np.asarray(mdp.transitions, dtype=float), "rewards": np.asarray(mdp.rewards, dtype=float),
        "initial": np.asarray(mdp.initial, dtype=float), "terminal": np.asarray(mdp.terminal, dtype=bool),
        "horizon": int(mdp.horizon), "time_in_obs": bool(env.time_in_obs)})


def box_obstacles(lower, upper) -> StandIn:
    """``is_free(q)`` for axis-aligned boxes ``lower``/``upper`` (m, n), like calling a ``BoxWorld``."""
    lo, hi = np.atleast_2d(np.asarray(lower, float)), np.atleast_2d(np.asarray(upper, float))
    if lo.shape != hi.shape:
        raise ValueError(f"lower and upper must have equal shapes, got {lo.shape} and {hi.shape}")
    return StandIn("box_obstacles", {"lower": lo, "upper": hi})
