"""MC, CU and SP costs (Sec. 6.3.2, Eqs 6.7-6.8) as RegraspCost objects, against hand-worked cases."""
import numpy as np
import pytest
import torch

from pptutor.geometry.transforms import rotation_about_x, translation
from pptutor.perception.success_prediction import SuccessNet
from pptutor.planning.costs import GraspQualityCost, NoCost, StepCost
from pptutor.planning.object_cloud import ObjectCloud
from pptutor.planning.regrasp_samplers import GraspSamples, PlaceSamples
from pptutor.planning.uncertainty_costs import (COST_NAMES, TIE_STEP, ContactUncertaintyCost, MonteCarloCost,
                                                SuccessPredictionCost, make_any_cost)
from test_shape_checks import box_cloud, hand_closing_along_x


def box_object(seg=None, comp=None, name="box"):
    pts, nrm = box_cloud()
    return ObjectCloud(pts, nrm, None, seg, comp, name)


def test_cu_grasp_is_the_product_over_both_contacts():
    obj = box_object(seg=np.full(864, 0.9), comp=np.full(864, 0.8))
    q = obj.segmentation * obj.completion
    seg = obj.segmentation.copy()
    seg[5] = 0.5
    obj = box_object(seg=seg, comp=obj.completion)
    cost = ContactUncertaintyCost()
    g = cost.grasp_probabilities(obj, GraspSamples(np.zeros((2, 4, 4)), np.array([[5, 7], [1, 2]])))
    assert g[0] == pytest.approx(0.5 * 0.8 * 0.9 * 0.8, rel=1e-12)     # Eq 6.7 by hand
    assert g[1] == pytest.approx(q[1] * q[2], rel=1e-12)


def test_cu_place_multiplies_three_support_points():
    pts, nrm = box_cloud()
    comp = np.ones(len(pts))
    comp[pts[:, 2] < 1e-9] = 0.5                  # the bottom face is uncertain
    obj = ObjectCloud(pts, nrm, None, None, comp, "box")
    cost = ContactUncertaintyCost()
    p = cost.place_probabilities(obj, PlaceSamples(np.stack([np.eye(4), rotation_about_x(np.pi)]), ((), ())))
    assert p[0] == pytest.approx(0.5 ** 3)        # resting on the uncertain face
    assert p[1] == pytest.approx(1.0)             # upside down: resting on the certain top face


def test_mc_counts_samples_with_one_pseudo_count():
    obj = box_object(name="b")
    pts, nrm = obj.points, obj.normals
    cost = MonteCarloCost()
    G = GraspSamples(hand_closing_along_x()[None], np.zeros((1, 2), np.int64))
    # three samples: the box itself twice and once turned 45 deg (the grasp then misses the cone)
    from pptutor.geometry.transforms import rotation_about_z
    R = rotation_about_z(np.pi / 4)
    turned = (pts @ R[:3, :3].T, nrm @ R[:3, :3].T)
    cost.set_samples({"b": [(pts, nrm), (pts, nrm), turned]})
    g = cost.grasp_probabilities(obj, G)
    assert g[0] == pytest.approx((1 + 2) / (1 + 3))
    places = PlaceSamples(np.stack([np.eye(4), rotation_about_x(np.pi / 4)]), ((), ()))
    assert np.allclose(cost.place_probabilities(obj, places), [(1 + 3) / 4, 1 / 4])
    with pytest.raises(KeyError, match="no shape samples"):
        cost.grasp_probabilities(box_object(name="other"), G)


class Constant(SuccessNet):
    """A success network that answers ``p`` for every descriptor (SP's cost reads what its networks say)."""

    def __init__(self, p):
        super().__init__(width=1)
        self.p = p

    def forward(self, x):
        return torch.full((x.shape[0],), self.p, dtype=torch.float32)


def test_sp_reads_its_networks_and_empty_hands_get_zero():
    obj = box_object()
    cost = SuccessPredictionCost(grasp_net=Constant(0.25), place_net=Constant(0.5))
    G = GraspSamples(np.stack([hand_closing_along_x(), translation([1.0, 0, 0]) @ hand_closing_along_x()]),
                     np.zeros((2, 2), np.int64))
    assert np.allclose(cost.grasp_probabilities(obj, G), [0.25, 0.0])
    assert np.allclose(cost.place_probabilities(obj, PlaceSamples(np.eye(4)[None], ((),))), [0.5])


def test_six_costs_by_name_with_the_task_weight():
    assert COST_NAMES == ("none", "step", "gq", "mc", "cu", "sp")
    assert isinstance(make_any_cost("none", w4=1.0), NoCost) and make_any_cost("none", w4=1.0).w4 == 0
    assert isinstance(make_any_cost("step", w4=1.0), StepCost) and make_any_cost("step", w4=1.0).w4 == 1.0
    assert isinstance(make_any_cost("gq"), GraspQualityCost)
    mc = make_any_cost("mc", w4=1.0)
    assert (mc.w1, mc.w2, mc.w3, mc.w4) == (TIE_STEP, 1.0, 1.0, 1.0)
    assert isinstance(make_any_cost("cu"), ContactUncertaintyCost)
    with pytest.raises(ValueError, match="name must be one of"):
        make_any_cost("bogus")


def test_lower_bound_stays_below_a_real_plan():
    obj = box_object(seg=np.full(864, 0.9), comp=np.full(864, 0.7))
    cost = ContactUncertaintyCost()
    pairs = np.array([[0, 1], [2, 3]])
    lb = cost.lower_bound(obj, pairs, [0.4])
    g = cost.pair_probabilities(obj, pairs).max()
    plan = cost.plan_cost([g], [0.9 * 0.7], 0.0) + 0.0
    assert lb <= plan + 1e-12
