"""Regrasp costs: Eq 6.3 terms as edge costs, GQ as Eq 6.4 (Sec. 6.3.1-6.3.2)."""
import numpy as np
import pytest
from scipy.stats import truncnorm

from pptutor.planning.costs import GQ_SIGMA, GraspQualityCost, NoCost, RegraspCost, StepCost, make_cost
from pptutor.planning.object_cloud import ObjectCloud
from pptutor.planning.regrasp_samplers import GraspSamples, PlaceSamples
from pptutor.planning.search import plan_cost


def slab_object(tilt_deg: float):
    """Two contacts 4 cm apart on x; the right contact's normal tilted ``tilt_deg`` about z."""
    t = np.radians(tilt_deg)
    pts = np.array([[0.0, 0, 0], [0.04, 0, 0], [0.02, 0.03, 0], [0.02, 0, 0.03]])
    nrm = np.array([[-1.0, 0, 0], [np.cos(t), np.sin(t), 0], [0, 1.0, 0], [0, 0, 1.0]])
    return ObjectCloud(pts, nrm)


def test_eq_6_3_by_hand():
    c = RegraspCost(w1=1.0, w2=2.0, w3=3.0, w4=0.5)
    J = c.plan_cost([0.5, 0.8], [0.9, 1.0], task_cost=4.0)
    by_hand = 1.0 * 4 + 2.0 * (np.log(2) - np.log(0.8)) + 3.0 * (-np.log(0.9)) + 0.5 * 4.0
    assert J == pytest.approx(by_hand, rel=1e-12)


def test_edge_costs_add_up_to_eq_6_3():
    class Fixed(RegraspCost):
        def grasp_probabilities(self, obj, grasps):
            return np.array([0.5, 0.9])

        def place_probabilities(self, obj, places):
            return np.array([0.7, 0.95][:len(places)])

    cost = Fixed(1.0, 1.0, 1.0, 2.0)
    obj = slab_object(0)
    gc = cost.grasp_costs(obj, GraspSamples(np.zeros((2, 4, 4)), np.zeros((2, 2), np.int64)))
    temp = cost.place_costs(obj, PlaceSamples(np.zeros((1, 4, 4)), ((),)))
    goal = cost.place_costs(obj, PlaceSamples(np.zeros((2, 4, 4)), ((), ())), task_costs=[3.0, 1.0])
    # plan: grasp 0 -> temporary place (p 0.7) -> grasp 1 -> goal 1 (p 0.95, c 1.0)
    steps = [(0, 1), (1, 3)]
    pc = np.array([0.0, temp[0], goal[0], goal[1]])
    assert plan_cost(steps, gc, pc) == pytest.approx(cost.plan_cost([0.5, 0.9], [0.7, 0.95], 1.0), rel=1e-12)


def test_gq_is_the_truncated_normal_cdf_product():
    cost = GraspQualityCost()
    for tilt in (0.0, 6.0, 12.0, 20.0):
        obj = slab_object(tilt)
        g = cost.pair_probabilities(obj, np.array([[0, 1]]))[0]
        mu = np.radians(tilt)      # left contact straight, right contact tilted
        F = lambda m: truncnorm.cdf(np.radians(12.0), (0 - m) / GQ_SIGMA, (np.pi - m) / GQ_SIGMA,
                                    loc=m, scale=GQ_SIGMA)
        assert g == pytest.approx(F(0.0) * F(mu), rel=1e-9)
    # Fig. 6.4: never 1, and falling as the contact angle grows
    gs = [cost.pair_probabilities(slab_object(t), np.array([[0, 1]]))[0] for t in (0, 6, 12)]
    assert gs[0] < 1.0 and gs[0] > gs[1] > gs[2]


def test_named_costs_and_their_weights():
    assert (NoCost().w1, NoCost().w2) == (0.0, 0.0)
    assert StepCost().w1 == 1.0 and StepCost().w2 == 0.0
    assert GraspQualityCost().w2 == 1.0
    assert isinstance(make_cost("gq"), GraspQualityCost)
    with pytest.raises(ValueError, match="name"):
        make_cost("sp")
    with pytest.raises(ValueError, match="w1"):
        RegraspCost(w1=-1.0)


def test_lower_bound_is_one_best_grasp_and_the_cheapest_goal():
    cost = StepCost()
    obj = slab_object(0)
    assert cost.lower_bound(obj, np.array([[0, 1]]), [1.0, 3.0]) == 2.0
    assert cost.lower_bound(obj, np.zeros((0, 2)), [1.0]) == np.inf
    assert NoCost().lower_bound(obj, np.array([[0, 1]]), [0.0]) == 0.0
