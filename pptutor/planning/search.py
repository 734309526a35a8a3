"""A* over the regrasp graph, with a consistent heuristic (Gualtieri 2021, Sec. 6.3.1, Alg 6.1 line 6).

States. The object starts at the start place with the hand empty (the
*root*). Picking it with grasp ``g`` while it rests at place ``p`` gives the
state *held(g, p)*; putting it down at place ``q`` (a row move: same grasp,
new place) gives *rest(g, q)*. At a temporary place the hand may pick it
again with another grasp (a column move: same place, new grasp); a rest
state at a goal place ends the plan. Both moves need the cell (grasp, place)
to be feasible. A plan is the list of pick-place steps ``[(g1, q1), (g2, q2),
...]``; its length in the dissertation's sense (grasps plus places) is
``m = 2 * len(steps)``.

Costs. Each pick with grasp g costs ``grasp_costs[g]`` and each place at q
costs ``place_costs[q]``, so a plan costs the sum of Eq 6.3's terms when the
costs are ``w1 - w2 log g_i`` and ``w1 - w3 log p_i (+ w4 c at a goal)``
(:mod:`pptutor.planning.costs`). All costs must be >= 0.

Heuristic (admissible and consistent, so A* returns an optimal plan and
never reopens a state). With ``G`` the cheapest grasp, ``T`` the cheapest
temporary place, ``O`` the cheapest goal place and ``O(g)`` the cheapest goal
feasible for grasp g:

* h(held(g, .)) = min(O(g), T + G + O): either place at a goal now, or at
  least one temporary place, one more grasp and one goal place remain;
* h(rest(., q)) = min over grasps h feasible at q of grasp_costs[h] + h(held(h));
* h(root) likewise over the grasps feasible at the start; h(goal) = 0.

Each bound is at most the cost of any edge plus the bound after it (checked
in the tests on random graphs). The frontier is a binary heap with *lazy
deletion*: an improved path pushes a new entry and stale entries are skipped
when popped (the original implementation edited keys inside its heap instead,
and ordered it by path cost alone). Ties in f go to the entry with the larger
path cost (nearer a goal), then to the older entry, so with all costs zero
the search is breadth-first.
"""
from __future__ import annotations

import heapq
import itertools
from dataclasses import dataclass, field

import numpy as np

from pptutor.checks import (accepts, boolean, check_fields, finite_array, int_array, integer, nonneg_int, positive_int,
                            sequence)
from pptutor.planning.regrasp_graph import GOAL, START, TEMPORARY


#: most pick-place steps :func:`exhaustive_search` enumerates (its work grows exponentially with them)
MAX_EXHAUSTIVE_STEPS = 8


def _cost(name: str, value) -> float:
    """A path cost or a bound on one: a real number >= 0, or inf (no plan); NaN refused (also the
    plan-cost check of :mod:`pptutor.planning.regrasp_planner`)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} must be a real number (inf when there is no plan), got {type(value).__name__} "
                        f"{value!r}")
    if not float(value) >= 0.0:
        raise ValueError(f"{name} must be >= 0 (inf when there is no plan), got {value!r}")
    return float(value)


@accepts("inf is the cost of no plan (the default)", cost="inf")
@accepts("counts of what happened; no work grows with them", expanded="huge", generated="huge")
@dataclass
class SearchResult:
    """Outcome of one search: ``steps`` [(grasp, place), ...], its ``cost`` (sum of its edges),
    states ``expanded`` and ``generated``, and whether a plan was ``found``."""

    steps: list[tuple[int, int]] = field(default_factory=list)
    cost: float = float("inf")
    expanded: int = 0
    generated: int = 0
    found: bool = False

    def __post_init__(self) -> None:
        check_fields(self, skip=("cost",))
        _cost("cost", self.cost)
        nonneg_int("expanded", self.expanded)
        nonneg_int("generated", self.generated)


def _steps(name: str, steps) -> list[tuple[int, int]]:
    """``steps`` as a list of (grasp, place) int pairs (indices not yet checked against a graph)."""
    items = sequence(name, steps)
    out = []
    for n, step in enumerate(items):
        if isinstance(step, (str, bytes)) or not hasattr(step, "__len__") or len(step) != 2:
            raise TypeError(f"{name}[{n}] must be a (grasp, place) pair of ints, got {step!r}")
        out.append((integer(f"{name}[{n}][0]", step[0]), integer(f"{name}[{n}][1]", step[1])))
    return out


def _graph(feasible, kinds):
    F = np.asarray(feasible) if not isinstance(feasible, (str, bytes)) and feasible is not None else None
    if F is None or F.ndim != 2 or F.dtype != bool:
        raise ValueError(f"feasible must be a 2D bool array (grasps x places), got "
                         f"{type(feasible).__name__ if F is None else f'{F.dtype} {F.shape}'}")
    M, P = F.shape
    k = int_array("kinds", kinds).reshape(-1)
    if k.shape != (P,) or not np.all(np.isin(k, (START, TEMPORARY, GOAL))) or np.sum(k == START) != 1:
        raise ValueError(f"kinds must give each of the {P} places (columns of feasible) a kind in "
                         f"(START, TEMPORARY, GOAL), with exactly one START; got {k.tolist()}")
    return F, k


def _inputs(feasible, kinds, grasp_costs, place_costs):
    F, k = _graph(feasible, kinds)
    M, P = F.shape
    gc = finite_array("grasp_costs", grasp_costs, (None,))
    if gc.shape != (M,):
        raise ValueError(f"grasp_costs must hold one cost per row of feasible ({M},), got shape {gc.shape}")
    pc = finite_array("place_costs", place_costs, (None,))
    if pc.shape != (P,):
        raise ValueError(f"place_costs must hold one cost per column of feasible ({P},), got shape {pc.shape}")
    if np.any(gc < 0) or np.any(pc < 0):
        raise ValueError("grasp_costs and place_costs must be >= 0")
    return F, k, gc, pc


def heuristic_tables(feasible, kinds, grasp_costs, place_costs) -> dict:
    """The heuristic's pieces: ``held`` (M,) for held states, ``rest`` (P,) for rest states at
    each place (0 at goals), ``root``; inf where no goal can be reached."""
    F, k, gc, pc = _inputs(feasible, kinds, grasp_costs, place_costs)
    goal, temp = k == GOAL, k == TEMPORARY
    inf = np.inf
    best_grasp = gc.min() if len(gc) else inf
    best_temp = pc[temp].min() if temp.any() else inf
    best_goal = pc[goal].min() if goal.any() else inf
    goal_of = np.where(F[:, goal], pc[goal][None, :], inf).min(axis=1) if goal.any() else np.full(len(gc), inf)
    held = np.minimum(goal_of, best_temp + best_grasp + best_goal)
    via = gc + held                                           # pick with h now, then h(held(h))
    rest = np.where(F, via[:, None], inf).min(axis=0) if len(gc) else np.full(len(k), inf)
    rest[goal] = 0.0
    root = float(rest[k == START][0])
    return {"held": held, "rest": rest, "root": root}


def _plan_cost(steps, grasp_costs, place_costs) -> float:
    return float(sum(grasp_costs[g] + place_costs[q] for g, q in steps))


@accepts("an empty plan costs 0", steps="empty")
def plan_cost(steps, grasp_costs, place_costs) -> float:
    """Cost of a plan [(grasp, place), ...]: the sum of its pick and place edge costs."""
    steps = _steps("steps", steps)
    gc = finite_array("grasp_costs", grasp_costs, (None,))
    pc = finite_array("place_costs", place_costs, (None,))
    for n, (g, q) in enumerate(steps):
        if not (0 <= g < len(gc) and 0 <= q < len(pc)):
            raise ValueError(f"steps[{n}] = {(g, q)} indexes outside grasp_costs ({len(gc)}) or "
                             f"place_costs ({len(pc)})")
    return _plan_cost(steps, gc, pc)


@accepts("an empty plan, or a graph without grasps, has no legal plan (False)", steps="empty", feasible="empty")
@accepts("a step outside the graph (a negative index too) makes an illegal plan (False)", steps="negative")
def is_valid_plan(steps, feasible, kinds) -> bool:
    """True when ``steps`` is a legal plan: every pick and place feasible, regrasps only at
    temporary places, a new place each step, and the last place a goal."""
    steps = _steps("steps", steps)
    F, k = _graph(feasible, kinds)
    here, prev_grasp = int(np.flatnonzero(k == START)[0]), None
    if not steps:
        return False
    for n, (g, q) in enumerate(steps):
        if not (0 <= g < F.shape[0] and 0 <= q < F.shape[1]) or k[q] == START or q == here:
            return False
        if not (F[g, here] and F[g, q]) or g == prev_grasp:
            return False
        if (k[q] == GOAL) != (n == len(steps) - 1):
            return False
        here, prev_grasp = q, g
    return True


@accepts("a cap on the expansions; no work grows with it", max_expansions="huge")
def regrasp_search(feasible, kinds, grasp_costs, place_costs, use_heuristic: bool = True,
                   max_expansions: int | None = None) -> SearchResult:
    """Cheapest plan in the regrasp graph: A* (``use_heuristic``) or uniform-cost search (h = 0)."""
    F, k, gc, pc = _inputs(feasible, kinds, grasp_costs, place_costs)
    use_heuristic = boolean("use_heuristic", use_heuristic)
    if max_expansions is not None:
        max_expansions = nonneg_int("max_expansions", max_expansions)
    M, P = F.shape
    start = int(np.flatnonzero(k == START)[0])
    if use_heuristic:
        h = heuristic_tables(F, k, gc, pc)
        h_held, h_rest, h_root = h["held"], h["rest"], h["root"]
    else:
        h_held, h_rest, h_root = np.zeros(M), np.zeros(P), 0.0
    result = SearchResult()
    if not np.isfinite(h_root):
        return result
    # state ids: 0 root; 1 + g*P + p held(g, p); 1 + M*P + g*P + q rest(g, q)
    HELD, REST = 1, 1 + M * P
    best = {0: 0.0}
    parent: dict[int, int] = {}
    closed = set()
    tie = itertools.count()
    frontier = [(h_root, -0.0, next(tie), 0)]
    rows_at = [np.flatnonzero(F[:, j]) for j in range(P)]
    cols_of = [np.flatnonzero(F[g] & (k != START)) for g in range(M)]
    while frontier:
        f, _, _, s = heapq.heappop(frontier)
        if s in closed:
            continue                                   # a stale entry (lazy deletion)
        closed.add(s)
        g_s = best[s]
        if s >= REST and k[(s - REST) % P] == GOAL:
            result.found, result.cost = True, g_s
            break
        result.expanded += 1
        if max_expansions is not None and result.expanded > max_expansions:
            break
        succ = []
        if s == 0:
            succ = [(HELD + g * P + start, gc[g], h_held[g]) for g in rows_at[start]]
        elif s < REST:
            g, p = divmod(s - HELD, P)
            succ = [(REST + g * P + q, pc[q], h_rest[q]) for q in cols_of[g] if q != p]
        else:
            g, q = divmod(s - REST, P)
            if k[q] == TEMPORARY:
                succ = [(HELD + r * P + q, gc[r], h_held[r]) for r in rows_at[q] if r != g]
        for t, c, ht in succ:
            if t in closed or not np.isfinite(ht):
                continue
            new = g_s + c
            if new < best.get(t, np.inf):
                best[t] = new
                parent[t] = s
                result.generated += 1
                heapq.heappush(frontier, (new + ht, -new, next(tie), t))
    if result.found:
        result.steps = _unwind(s, parent, M, P, HELD, REST)
        result.cost = _plan_cost(result.steps, gc, pc)
    return result


def _unwind(s: int, parent: dict, M: int, P: int, HELD: int, REST: int) -> list[tuple[int, int]]:
    steps = []
    while s != 0:
        if s >= REST:
            steps.append(divmod(s - REST, P))
        s = parent[s]
    return [(int(g), int(q)) for g, q in steps[::-1]]


def exhaustive_search(feasible, kinds, grasp_costs, place_costs, max_steps: int = 4) -> SearchResult:
    """Cheapest legal plan of at most ``max_steps`` pick-places by enumerating them all (tests only)."""
    F, k, gc, pc = _inputs(feasible, kinds, grasp_costs, place_costs)
    max_steps = positive_int("max_steps", max_steps, MAX_EXHAUSTIVE_STEPS)
    start = int(np.flatnonzero(k == START)[0])
    best = SearchResult()

    def extend(steps, here, prev):
        nonlocal best
        if steps and k[steps[-1][1]] == GOAL:
            c = _plan_cost(steps, gc, pc)
            if c < best.cost:
                best = SearchResult(list(steps), c, found=True)
            return
        if len(steps) >= max_steps:
            return
        for g in np.flatnonzero(F[:, here]):
            if g == prev:
                continue
            for q in np.flatnonzero(F[g]):
                if k[q] != START and q != here:
                    extend(steps + [(int(g), int(q))], int(q), int(g))

    extend([], start, None)
    return best
