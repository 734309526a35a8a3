"""Regrasp plan costs: Eq 6.3 with the grasp and place probabilities of Eqs 6.1-6.2 (Gualtieri 2021, Sec. 6.3).

A regrasp plan of m steps (grasps plus places) succeeds when every grasp is
antipodal and every place stable. Taking those events as independent, the
plan's success probability is the product of the grasp probabilities g_i and
place probabilities p_i (Eq 6.1); its negative log is a sum (Eq 6.2), which
is what a shortest-path search needs. The planner minimises

    J = w1 m - w2 sum_i log g_i - w3 sum_i log p_i + w4 c          (Eq 6.3)

with c the arrangement planner's cost of the chosen goal. In the graph every
pick with grasp i costs ``w1 - w2 log g_i`` and every place ``w1 - w3 log p_i``,
plus ``w4 c`` at a goal, so the edge costs add up to J.

A cost is an object with the four weights and two probability methods; the
costs of this chapter are

* :class:`NoCost` -- all weights 0: the first plan found is as good as any;
* :class:`StepCost` -- w1 = 1: the shortest plan;
* :class:`GraspQualityCost` -- w2 = 1 and g_i from Eq 6.4 (the truncated-normal
  model of the contact angles, sigma = 0.10 rad and the 12 degree half-angle
  of Fig. 6.4 / Sec. 6.4.2); places count as certain.

Costs that model perceptual uncertainty (later in the course) subclass
:class:`RegraspCost` and override :meth:`RegraspCost.grasp_probabilities` /
:meth:`RegraspCost.place_probabilities`, reading the per-point probabilities
of :class:`~pptutor.planning.object_cloud.ObjectCloud`.
"""
from __future__ import annotations

import numpy as np

from pptutor.checks import accepts, finite_array, finite_float, instance, int_array
from pptutor.geometry.antipodal import REGRASP_CONE_HALF_ANGLE, grasp_quality
from pptutor.planning.object_cloud import ObjectCloud
from pptutor.planning.regrasp_samplers import GraspSamples, PlaceSamples

#: probabilities are clipped to at least this before the log, so a cost stays finite
MIN_PROBABILITY = 1e-12
#: Fig. 6.4's scale of the contact-angle distribution (rad)
GQ_SIGMA = 0.10


class RegraspCost:
    """Eq 6.3 with weights ``w1`` (per step), ``w2`` (grasp log-probabilities), ``w3`` (place
    log-probabilities) and ``w4`` (task cost); g_i = p_i = 1 unless a subclass says otherwise."""

    name = "custom"

    def __init__(self, w1: float = 0.0, w2: float = 0.0, w3: float = 0.0, w4: float = 0.0) -> None:
        self.w1, self.w2, self.w3, self.w4 = (finite_float(n, v, 0.0) for n, v in
                                              (("w1", w1), ("w2", w2), ("w3", w3), ("w4", w4)))

    def __repr__(self) -> str:
        return f"{type(self).__name__}(w1={self.w1:g}, w2={self.w2:g}, w3={self.w3:g}, w4={self.w4:g})"

    # -- probabilities (override these) ---------------------------------------------------------
    def grasp_probabilities(self, obj: ObjectCloud, grasps: GraspSamples) -> np.ndarray:
        """g_i for each grasp (M,): the probability it is antipodal."""
        return np.ones(len(grasps))

    def pair_probabilities(self, obj: ObjectCloud, pairs: np.ndarray) -> np.ndarray:
        """g for contact index pairs (K, 2), as if a grasp touched exactly there (for the lower bound)."""
        return np.ones(len(pairs))

    def place_probabilities(self, obj: ObjectCloud, places: PlaceSamples) -> np.ndarray:
        """p_i for each place (K,): the probability the object rests stably there."""
        return np.ones(len(places))

    # -- edge costs -------------------------------------------------------------------------------
    def _neg_log(self, p) -> np.ndarray:
        return -np.log(np.clip(np.asarray(p, dtype=float), MIN_PROBABILITY, 1.0))

    @staticmethod
    def _probabilities(name: str, p, n: int | None = None) -> np.ndarray:
        """``p`` as a finite 1-D array of probabilities (``n`` of them when given)."""
        p = finite_array(name, p, (None,) if n is None else (n,))
        if np.any((p < 0.0) | (p > 1.0)):
            raise ValueError(f"{name} must hold probabilities in [0, 1], got values from {p.min():g} to {p.max():g}")
        return p

    def grasp_costs(self, obj: ObjectCloud, grasps: GraspSamples) -> np.ndarray:
        """Cost of picking with each grasp: w1 - w2 log g_i."""
        instance("obj", obj, ObjectCloud)
        instance("grasps", grasps, GraspSamples)
        g = self._probabilities(f"{type(self).__name__}.grasp_probabilities", self.grasp_probabilities(obj, grasps),
                                len(grasps))
        return self.w1 + self.w2 * self._neg_log(g)

    def place_costs(self, obj: ObjectCloud, places: PlaceSamples, task_costs=None) -> np.ndarray:
        """Cost of each place: w1 - w3 log p_i (+ w4 c_i for goals with task costs ``task_costs``)."""
        instance("obj", obj, ObjectCloud)
        instance("places", places, PlaceSamples)
        if task_costs is not None:
            task_costs = finite_array("task_costs", task_costs, (len(places),))
        p = self._probabilities(f"{type(self).__name__}.place_probabilities", self.place_probabilities(obj, places),
                                len(places))
        c = self.w1 + self.w3 * self._neg_log(p)
        if task_costs is not None:
            c = c + self.w4 * task_costs
        return c

    def plan_cost(self, grasp_probs, place_probs, task_cost: float = 0.0) -> float:
        """Eq 6.3 for a plan with these grasp and place probabilities (m = their total count)."""
        g, p = self._probabilities("grasp_probs", grasp_probs), self._probabilities("place_probs", place_probs)
        task_cost = finite_float("task_cost", task_cost)
        m = len(g) + len(p)
        return float(self.w1 * m + self.w2 * self._neg_log(g).sum() + self.w3 * self._neg_log(p).sum()
                     + self.w4 * task_cost)

    def lower_bound(self, obj: ObjectCloud, pairs: np.ndarray, goal_costs) -> float:
        """A cost no plan can beat: one pick with the best possible contact pair, one goal place
        (Alg 6.1 line 7's costLowerBound). inf when there is no pair or no goal."""
        instance("obj", obj, ObjectCloud)
        pairs = int_array("pairs", pairs, low=0, high=len(obj.points) - 1).reshape(-1, 2)
        goal_costs = finite_array("goal_costs", goal_costs, (None,))
        if len(pairs) == 0 or len(goal_costs) == 0:
            return float("inf")
        best_g = float(self.pair_probabilities(obj, pairs).max())
        return float(self.w1 + self.w2 * self._neg_log(best_g) + goal_costs.min())


class NoCost(RegraspCost):
    """Every plan costs 0: the planner stops at the first plan it finds (Sec. 6.4, "no cost")."""

    name = "none"

    def __init__(self) -> None:
        super().__init__()


class StepCost(RegraspCost):
    """w1 = 1: the plan with the fewest grasps and places (Sec. 6.4, "step cost")."""

    name = "step"

    def __init__(self, w4: float = 0.0) -> None:
        super().__init__(w1=1.0, w4=w4)


@accepts("a zero half-angle is the frictionless cone (g near 0 for every grasp)", half_angle="zero")
class GraspQualityCost(RegraspCost):
    """w2 = 1 with g_i = Eq 6.4: the product over both contacts of P(theta_j <= theta_max) for a
    normal of mode mu_j (the nominal contact angle) and scale ``sigma``, truncated to [0, pi]."""

    name = "gq"

    def __init__(self, sigma: float = GQ_SIGMA, half_angle: float = REGRASP_CONE_HALF_ANGLE,
                 w1: float = 0.0, w4: float = 0.0) -> None:
        super().__init__(w1=w1, w2=1.0, w4=w4)
        self.sigma = finite_float("sigma", sigma, 0.0, open_low=True)
        self.half_angle = finite_float("half_angle", half_angle, 0.0, np.pi)

    def pair_probabilities(self, obj: ObjectCloud, pairs: np.ndarray) -> np.ndarray:
        instance("obj", obj, ObjectCloud)
        pairs = int_array("pairs", pairs, low=0, high=len(obj.points) - 1).reshape(-1, 2)
        if len(pairs) == 0:
            return np.zeros(0)
        P, N = obj.points, obj.normals
        return grasp_quality(P[pairs[:, 0]], N[pairs[:, 0]], P[pairs[:, 1]], N[pairs[:, 1]],
                             self.half_angle, self.sigma)

    def grasp_probabilities(self, obj: ObjectCloud, grasps: GraspSamples) -> np.ndarray:
        return self.pair_probabilities(obj, grasps.contacts)


COSTS = {"none": NoCost, "step": StepCost, "gq": GraspQualityCost}


def make_cost(name: str, **kwargs) -> RegraspCost:
    """The cost called ``name`` ("none", "step" or "gq"), with keyword arguments for its class."""
    if name not in COSTS:
        raise ValueError(f"name must be one of {tuple(COSTS)}, got {name!r}")
    return COSTS[name](**kwargs)
