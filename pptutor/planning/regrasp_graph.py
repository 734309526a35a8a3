"""The regrasp graph: which grasp works at which place (Gualtieri 2021, Sec. 6.3, Fig. 6.3).

Following Tournassoud et al., the planner keeps a matrix with one row per
grasp and one column per place, the columns ordered [start | temporary |
goal]. A cell is *feasible* when the arm can hold the object with that grasp
at that place (a collision-free IK solution, :mod:`pptutor.planning.reachability`).
Nodes of the graph are the feasible cells; from a cell the object may change
place keeping the grasp (move along a row while it is held) or change grasp
keeping the place (move along a column while it rests, only at a temporary
place). :mod:`pptutor.planning.search` walks this graph.

The dissertation's planner grows the matrix over its sampling iterations
(Alg 6.1 line 5, ``UpdateRegraspGraph``): new grasps add rows, new temporary
places and goals add columns, and only the new cells are checked.
:meth:`RegraspGraph.add` does exactly that; every cell keeps its state
(:data:`UNKNOWN`, :data:`FEASIBLE`, :data:`INFEASIBLE`) and is checked once.

Costs live beside the matrix: each grasp has the cost of picking with it and
each place the cost of putting the object there (Eq 6.3's terms, from
:mod:`pptutor.planning.costs`); the start column has cost 0 and is never a
destination.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from pptutor.checks import finite_array, function, instance, int_array, integer
from pptutor.planning.regrasp_samplers import GraspSamples, PlaceSamples

START, TEMPORARY, GOAL = 0, 1, 2
KIND_NAMES = {START: "start", TEMPORARY: "temporary", GOAL: "goal"}
UNKNOWN, FEASIBLE, INFEASIBLE = 0, 1, -1

#: checker(hand poses (K, 4, 4), place kinds (K,), grasp rows (K,), place transforms (K, 4, 4)) -> bool (K,)
Checker = Callable[[np.ndarray, int], np.ndarray]


def _costs(name: str, values, n: int) -> np.ndarray:
    c = finite_array(name, np.zeros(n) if values is None else values, (n,))
    if np.any(c < 0):
        raise ValueError(f"{name} must be >= 0 (A* needs non-negative edge costs), got min {c.min():g}")
    return c


class RegraspGraph:
    """Grasps x places feasibility matrix with grasp and place costs; starts with the start column only."""

    def __init__(self) -> None:
        self.grasps = GraspSamples.empty()
        self.grasp_costs = np.zeros(0)
        self.places = np.eye(4)[None].copy()          # (P, 4, 4) transforms of the start cloud
        self.kinds = np.array([START], dtype=np.int8)
        self.place_costs = np.zeros(1)
        self.support: list[tuple[int, ...]] = [()]    # hull-face indices per place (() if unknown)
        self.goal_ids = np.array([-1], dtype=np.int64)  # arrangement-goal index of each goal column
        self.table = np.zeros((0, 1), dtype=np.int8)
        self.checks = 0                                 # cells checked so far

    # -- shape ----------------------------------------------------------------------------------
    @property
    def n_grasps(self) -> int:
        return len(self.grasps)

    @property
    def n_places(self) -> int:
        return len(self.kinds)

    @property
    def feasible(self) -> np.ndarray:
        """Boolean (n_grasps, n_places): cells known to be feasible."""
        return self.table == FEASIBLE

    def columns(self, kind: int) -> np.ndarray:
        """Indices of the columns of ``kind`` (START, TEMPORARY or GOAL)."""
        kind = integer("kind", kind, START, GOAL)
        return np.flatnonzero(self.kinds == kind)

    def hand_pose(self, grasp: int, place: int) -> np.ndarray:
        """World TCP pose of ``grasp`` with the object at ``place``: place transform times grasp pose."""
        grasp = integer("grasp", grasp, 0, self.n_grasps - 1)
        place = integer("place", place, 0, self.n_places - 1)
        return self.places[place] @ self.grasps.poses[grasp]

    # -- growth ---------------------------------------------------------------------------------
    def add(self, checker: Checker, grasps: GraspSamples | None = None, grasp_costs=None,
            temporary: PlaceSamples | None = None, temporary_costs=None,
            goals=None, goal_costs=None, goal_ids=None) -> int:
        """Add rows and columns, then check every cell still UNKNOWN; returns how many were checked.

        ``goals`` (K, 4, 4) are transforms of the start cloud to goal poses
        (from an arrangement planner) with ``goal_costs`` (K,) and the
        arrangement's ``goal_ids`` (K,); temporary columns are inserted before
        the goal columns so the order stays [start | temporary | goal].
        """
        function("checker", checker)
        g = GraspSamples.empty() if grasps is None else instance("grasps", grasps, GraspSamples)
        t = PlaceSamples.empty() if temporary is None else instance("temporary", temporary, PlaceSamples)
        G = np.zeros((0, 4, 4)) if goals is None else finite_array("goals", goals, (None, 4, 4))
        gc = _costs("grasp_costs", grasp_costs, len(g))
        tc = _costs("temporary_costs", temporary_costs, len(t))
        oc = _costs("goal_costs", goal_costs, len(G))
        ids = np.arange(len(G)) if goal_ids is None else int_array("goal_ids", goal_ids, (len(G),), low=0)
        # rows
        self.grasps = self.grasps.concat(g)
        self.grasp_costs = np.concatenate([self.grasp_costs, gc])
        self.table = np.concatenate([self.table, np.zeros((len(g), self.n_places), np.int8)])
        # temporary columns go before the first goal column
        cut = int(np.searchsorted(self.kinds, GOAL))
        self._insert(cut, t.transforms, TEMPORARY, tc, list(t.support), np.full(len(t), -1))
        self._insert(self.n_places, G, GOAL, oc, [()] * len(G), ids)
        return self.check(checker)

    def _insert(self, at: int, X: np.ndarray, kind: int, costs: np.ndarray, support: list, ids) -> None:
        n = len(X)
        if n == 0:
            return
        self.places = np.concatenate([self.places[:at], X, self.places[at:]])
        self.kinds = np.concatenate([self.kinds[:at], np.full(n, kind, np.int8), self.kinds[at:]])
        self.place_costs = np.concatenate([self.place_costs[:at], costs, self.place_costs[at:]])
        self.support = self.support[:at] + support + self.support[at:]
        self.goal_ids = np.concatenate([self.goal_ids[:at], ids, self.goal_ids[at:]])
        new = np.zeros((self.n_grasps, n), np.int8)
        self.table = np.concatenate([self.table[:, :at], new, self.table[:, at:]], axis=1)

    def check(self, checker: Checker) -> int:
        """Check every UNKNOWN cell with one call of ``checker``; returns the number checked."""
        function("checker", checker)
        rows, cols = np.nonzero(self.table == UNKNOWN)
        if len(rows):
            poses = self.places[cols] @ self.grasps.poses[rows]
            ok = np.asarray(checker(poses, self.kinds[cols], rows, self.places[cols]))
            if ok.size != len(rows):
                raise ValueError(f"checker must return one bool per pose ({len(rows)},), got shape {ok.shape}")
            ok = ok.astype(bool).reshape(len(rows))
            self.table[rows, cols] = np.where(ok, FEASIBLE, INFEASIBLE)
        self.checks += len(rows)
        return int(len(rows))

    # -- views ----------------------------------------------------------------------------------
    def summary(self) -> dict:
        """Counts of grasps, places by kind and feasible cells by column kind."""
        f = self.feasible
        return {"grasps": self.n_grasps,
                **{f"{KIND_NAMES[k]}_places": int(np.sum(self.kinds == k)) for k in (START, TEMPORARY, GOAL)},
                **{f"feasible_at_{KIND_NAMES[k]}": int(f[:, self.kinds == k].sum()) for k in (START, TEMPORARY, GOAL)}}
