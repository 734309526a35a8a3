"""The chapter 04 experiment in its reduced setting: geometric prediction vs. physics, by cone."""
import json

import numpy as np
import pytest

from pptutor.experiments import grasp2d_agreement as exp
from pptutor.geometry.antipodal import REGRASP_CONE_HALF_ANGLE
from pptutor.geometry.placement import hull_faces
from pptutor.objects.polygons2d import polygon_set


def test_confusion_counts_hand_case():
    c = exp.confusion(np.array([1, 1, 0, 0, 1], bool), np.array([1, 0, 0, 1, 1], bool))
    assert (c["true_pos"], c["false_pos"], c["false_neg"], c["true_neg"]) == (2, 1, 1, 1)
    assert c["agreement"] == 0.6 and c["agree"] == 3
    assert c["outcome_true"] == 3 and c["accept_all"] == 0.6          # 3 of 5 held: accept-all agrees on 3


def test_quick_run_agrees_with_physics(tmp_path):
    assert exp.main(["--quick", "--out", str(tmp_path)]) == 0
    saved = json.loads((tmp_path / "grasp2d_agreement_quick.json").read_text())
    assert saved["command"].endswith("--quick") and saved["seeds"] == [0]
    assert saved["library_version"] and saved["wall_seconds"] > 0
    assert [c["name"] for c in saved["by_cone"]] == list(exp.QUICK_CONES)
    head = saved["by_cone"][0]
    assert saved["headline"] == exp.HEADLINE and head["half_angle_deg"] == pytest.approx(12.0)
    g, p = head["grasp"], saved["place"]
    assert g["n"] == 12 * 2 * 4
    assert g["true_pos"] + g["false_pos"] + g["false_neg"] + g["true_neg"] == g["n"]
    assert p["n"] == sum(len(hull_faces(o.vertices)) for o in polygon_set("test", 12))
    # the physical claim of the chapter (agreement >= 90 %), on a small sample, at both cones
    for c in saved["by_cone"]:
        assert c["grasp"]["agreement"] >= 0.90
    assert p["agreement"] >= 0.90 and p["true_pos"] > 0 and p["true_neg"] > 0
    # a wider cone (and matching friction) holds more grasps in physics: paired trials
    assert saved["by_cone"][1]["grasp"]["outcome_true"] > g["outcome_true"]
    arrays = np.load(tmp_path / "grasp2d_agreement_quick.npz")
    assert arrays["grasp_predicted"].shape == arrays["grasp_outcome"].shape == (2, g["n"])
    # the stored labels are the antipodal test on the stored contact angles
    np.testing.assert_array_equal(arrays["grasp_predicted"][0],
                                  np.maximum(arrays["grasp_theta1"], arrays["grasp_theta2"])
                                  <= REGRASP_CONE_HALF_ANGLE + 1e-12)
    # high-GQ grasps succeed in physics more often than low-GQ ones
    gq = exp.gq_values(arrays["grasp_theta1"], arrays["grasp_theta2"], REGRASP_CONE_HALF_ANGLE)
    hi = gq > 0.5
    assert arrays["grasp_outcome"][0][hi].mean() > arrays["grasp_outcome"][0][~hi].mean()


def test_run_rejects_unknown_cones_and_seeds():
    with pytest.raises(ValueError, match="cones"):
        exp.run(quick=True, out=None, cones=("45 deg",))
    with pytest.raises(TypeError, match="seeds"):
        exp.run(quick=True, out=None, seeds=("a",))
