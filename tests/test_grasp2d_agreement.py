"""The chapter 04 experiment in its reduced setting: analytic vs. physics agreement."""
import json

import numpy as np

from pptutor.experiments import grasp2d_agreement as exp
from pptutor.geometry.placement import hull_faces
from pptutor.objects.polygons2d import polygon_set


def test_confusion_counts_hand_case():
    c = exp.confusion(np.array([1, 1, 0, 0, 1], bool), np.array([1, 0, 0, 1, 1], bool))
    assert (c["true_pos"], c["false_pos"], c["false_neg"], c["true_neg"]) == (2, 1, 1, 1)
    assert c["agreement"] == 0.6


def test_quick_run_agrees_with_physics(tmp_path):
    summary = exp.main(["--quick", "--out", str(tmp_path)])
    saved = json.loads((tmp_path / "grasp2d_agreement_quick.json").read_text())
    assert saved == summary and summary["command"].endswith("--quick")
    g, p = summary["grasp"], summary["place"]
    assert g["n"] == 12 * 2 * 4
    assert g["true_pos"] + g["false_pos"] + g["false_neg"] + g["true_neg"] == g["n"]
    assert p["n"] == sum(len(hull_faces(o.vertices)) for o in polygon_set("test", 12))
    # the physical claim of the chapter (agreement >= 90%), on a small sample
    assert g["agreement"] >= 0.90 and p["agreement"] >= 0.90
    assert g["true_pos"] > 0 and g["true_neg"] > 0 and p["true_pos"] > 0 and p["true_neg"] > 0
    arrays = np.load(tmp_path / "grasp2d_agreement_quick.npz")
    assert arrays["grasp_predicted"].shape == (g["n"],)
    # high-GQ grasps succeed in physics more often than low-GQ ones
    hi = arrays["grasp_gq"] > 0.5
    assert arrays["grasp_outcome"][hi].mean() > arrays["grasp_outcome"][~hi].mean()
