"""Regrasp costs that use perceptual uncertainty: MC, CU and SP (Gualtieri 2021, Sec. 6.3.2).

All three plug into the planner of Alg 6.1 as :class:`~pptutor.planning.costs.RegraspCost`
subclasses: Eq 6.3 with w2 = w3 = 1 (the grasp and place log-probabilities), a
tie-breaking step weight w1 = :data:`TIE_STEP` (1e-3, the original MC setting)
and the task weight w4 of the task. They differ in where g_i and p_i come from.

* :class:`MonteCarloCost` (MC) -- shape samples drawn from the perception's
  uncertainty (:func:`pptutor.perception.uncertainty.sample_shapes`) are handed
  over per object name with :meth:`MonteCarloCost.set_samples`; g_i is the
  share of samples on which grasp i is antipodal and p_i the share on which
  place i is stable (:mod:`pptutor.planning.shape_checks`). Like the
  original code, one pseudo-count is added, (1 + #antipodal) / (1 + M), so
  that a grasp no sample supports is very costly but not infinitely so.
* :class:`ContactUncertaintyCost` (CU) -- only the contacts count: with
  q_j = U_j U-bar_j the probability that completed point j was segmented
  correctly and lies within beta of the surface (U assigned from the nearest
  segmented point, Sec. 6.3.2), g_i = q_l q_r over the two pad contacts
  (Eq 6.7) and p_i = q_t1 q_t2 q_t3 over three support points (Eq 6.8,
  :func:`~pptutor.planning.shape_checks.place_contacts`).
* :class:`SuccessPredictionCost` (SP) -- two small networks read the completed
  cloud in the grasp frame and in the place frame and predict g_i and p_i
  (:mod:`pptutor.perception.success_prediction`).

For the planner's early exit (Alg 6.1 line 7) each cost's best possible grasp
probability is 1 (MC, SP) or the best contact pair's (CU), so the lower
bound stays below every plan's cost.
"""
from __future__ import annotations

import numpy as np

from pptutor.checks import accepts, finite_float, function, instance, int_array, sequence
from pptutor.geometry.antipodal import REGRASP_CONE_HALF_ANGLE
from pptutor.planning.costs import COSTS, RegraspCost, make_cost
from pptutor.planning.object_cloud import ObjectCloud
from pptutor.planning.regrasp_samplers import GraspSamples, PlaceSamples
from pptutor.planning.shape_checks import antipodal_on_shape, place_contacts, stable_at

TIE_STEP = 1e-3
COST_NAMES = ("none", "step", "gq", "mc", "cu", "sp")


@accepts("a zero half-angle is the frictionless cone (only exactly opposed contacts count)", half_angle="zero")
class MonteCarloCost(RegraspCost):
    """g_i, p_i as shares of shape samples on which the grasp is antipodal / the place stable."""

    name = "mc"

    def __init__(self, w1: float = TIE_STEP, w4: float = 0.0, half_angle: float = REGRASP_CONE_HALF_ANGLE) -> None:
        super().__init__(w1=w1, w2=1.0, w3=1.0, w4=w4)
        self.half_angle = finite_float("half_angle", half_angle, 0.0, np.pi / 2)
        self.samples: dict[str, list] = {}

    def set_samples(self, samples: dict) -> None:
        """``samples`` = {object name: [(points (m, 3), normals (m, 3)), ...]} in the world frame at
        the objects' current poses (the frame of the planner's clouds)."""
        instance("samples", samples, dict, "dict {object name: [(points, normals), ...]}")
        self.samples = {str(k): sequence(f"samples[{k!r}]", v) for k, v in samples.items()}

    def _shapes(self, obj: ObjectCloud) -> list:
        if obj.name not in self.samples:
            raise KeyError(f"no shape samples for object {obj.name!r}; call set_samples first")
        return self.samples[obj.name]

    def grasp_probabilities(self, obj: ObjectCloud, grasps: GraspSamples) -> np.ndarray:
        shapes = self._shapes(obj)
        count = np.zeros(len(grasps))
        if len(grasps):
            for pts, nrm in shapes:
                count += antipodal_on_shape(grasps.poses, pts, nrm, self.half_angle)
        return (1.0 + count) / (1.0 + len(shapes))

    def place_probabilities(self, obj: ObjectCloud, places: PlaceSamples) -> np.ndarray:
        shapes = self._shapes(obj)
        count = np.zeros(len(places))
        for pts, _ in shapes:
            count += [stable_at(X, pts) for X in places.transforms]
        return (1.0 + count) / (1.0 + len(shapes))


class ContactUncertaintyCost(RegraspCost):
    """Eqs 6.7-6.8: products of U_j U-bar_j over the grasp's two contacts and the place's three."""

    name = "cu"

    def __init__(self, w1: float = TIE_STEP, w4: float = 0.0) -> None:
        super().__init__(w1=w1, w2=1.0, w3=1.0, w4=w4)

    @staticmethod
    def point_probabilities(obj: ObjectCloud) -> np.ndarray:
        """q_j = U_j U-bar_j per completed point (1 where the cloud carries no probabilities)."""
        q = np.ones(len(obj.points))
        if obj.segmentation is not None:
            q = q * obj.segmentation
        if obj.completion is not None:
            q = q * obj.completion
        return q

    def pair_probabilities(self, obj: ObjectCloud, pairs: np.ndarray) -> np.ndarray:
        instance("obj", obj, ObjectCloud)
        pairs = int_array("pairs", pairs, low=0, high=len(obj.points) - 1).reshape(-1, 2)
        q = self.point_probabilities(obj)
        return q[pairs[:, 0]] * q[pairs[:, 1]]

    def grasp_probabilities(self, obj: ObjectCloud, grasps: GraspSamples) -> np.ndarray:
        return self.pair_probabilities(obj, grasps.contacts)

    def place_probabilities(self, obj: ObjectCloud, places: PlaceSamples) -> np.ndarray:
        q = self.point_probabilities(obj)
        return np.array([float(np.prod(q[place_contacts(X, obj.points)])) for X in places.transforms])


class SuccessPredictionCost(RegraspCost):
    """g_i, p_i from the grasp and place success networks on the completed cloud."""

    name = "sp"

    def __init__(self, grasp_net=None, place_net=None, w1: float = TIE_STEP, w4: float = 0.0) -> None:
        super().__init__(w1=w1, w2=1.0, w3=1.0, w4=w4)
        if grasp_net is None or place_net is None:
            from pptutor.perception.learned_models import load_success_nets
            g, p = load_success_nets()
            grasp_net = g if grasp_net is None else grasp_net
            place_net = p if place_net is None else place_net
        self.grasp_net, self.place_net = function("grasp_net", grasp_net), function("place_net", place_net)

    def grasp_probabilities(self, obj: ObjectCloud, grasps: GraspSamples) -> np.ndarray:
        from pptutor.perception.success_prediction import predict_grasps
        return predict_grasps(self.grasp_net, grasps.poses, obj.points) if len(grasps) else np.zeros(0)

    def place_probabilities(self, obj: ObjectCloud, places: PlaceSamples) -> np.ndarray:
        from pptutor.perception.success_prediction import predict_places
        return predict_places(self.place_net, places.transforms, obj.points) if len(places) else np.zeros(0)


UNCERTAIN_COSTS = {"mc": MonteCarloCost, "cu": ContactUncertaintyCost, "sp": SuccessPredictionCost}


def make_any_cost(name: str, w4: float = 0.0, **kwargs) -> RegraspCost:
    """One of the six costs of Sec. 6.4 by name (:data:`COST_NAMES`); ``w4`` (the task weight)
    goes to every cost but "none"."""
    if name in UNCERTAIN_COSTS:
        return UNCERTAIN_COSTS[name](w4=w4, **kwargs)
    if name in COSTS:
        return make_cost(name, **kwargs) if name == "none" or w4 == 0 else make_cost(name, w4=w4, **kwargs)
    raise ValueError(f"name must be one of {COST_NAMES}, got {name!r}")
