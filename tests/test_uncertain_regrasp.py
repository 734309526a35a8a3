"""Chapter-10 experiment: scenes (train/test/Test-2), perception modes, evaluate under physics, the t-test of Sec. 6.4.2."""
import json

import numpy as np
import pytest

from pptutor.experiments import uncertain_regrasp as ur
from pptutor.experiments.uncertain_data import fixture_footprints, make_scene_task, observed_cloud, scene_record
from pptutor.perception.scene_perception import perceive_scene
from pptutor.perception.workspace import crop_to_workspace


def test_test2_scenes_hold_blobs_and_the_crop_removes_table_and_pad():
    task = make_scene_task("canonical", "test2")
    try:
        rec = scene_record(task, 0, np.random.default_rng(0))
        assert {o["category"] for o in rec["objects"]} == {"random_urdf"}
        assert np.all(rec["points"][:, 2] >= 0.005)
        (cx, cy), (hx, hy) = rec["fixtures"][0]
        inside = (np.abs(rec["points"][:, 0] - cx) <= hx) & (np.abs(rec["points"][:, 1] - cy) <= hy)
        assert not inside.any()
        # every object's true surface lies on its mesh at its pose: the lowest point touches the table
        for o in rec["objects"]:
            assert abs(o["surface"][:, 2].min()) < 0.01
        # ground-truth modes: one perceived object per seen mover, each purely one object
        cloud = crop_to_workspace(observed_cloud(task), fixture_footprints(task))
        sp = perceive_scene(cloud, "no-completion", np.random.default_rng(0))
        assert len(sp.objects) == len({int(i) for i in np.unique(cloud.object_ids) if i >= 0})
        assert all(po.purity == 1.0 for po in sp.objects)
        assert all(np.all(po.completion == 1.0) and np.all(po.segmentation == 1.0) for po in sp.objects)
    finally:
        task.close()


def test_significance_matches_the_pooled_t_test_by_hand():
    a, b = [1, 1, 1, 0], [0, 0, 1, 0]
    t = 0.5 / np.sqrt(0.25 * 0.5)
    from scipy.stats import t as student_t
    assert ur.significance(a, b) == pytest.approx(student_t.sf(t, 6), rel=1e-12)
    assert ur.significance(b, a) == pytest.approx(1 - student_t.sf(t, 6), rel=1e-12)
    assert np.isnan(ur.significance([1], [0, 1]))


def test_grid_covers_every_table():
    cells = ur.grid()
    assert ("packing", "step", "gt", "test") in cells and ("packing", "step", "no-completion", "test") in cells
    for objects in ("test", "test2"):
        for task in ("canonical", "packing"):
            assert {c[1] for c in cells if c[0] == task and c[3] == objects and c[2] == "learned"} == set(ur.COST_NAMES)
    assert len(cells) == len(set(cells))


def test_quick_run_writes_a_result(tmp_path):
    report = ur.run(quick=True, out=tmp_path)
    (key, res), = report.items()
    assert key == "canonical/test/learned/cu"
    for k in ("place_execution_success", "temporary_place_stable", "plan_length", "planning_time_s", "n"):
        assert k in res
    assert res["n"] >= 1 and len(res["successes"]) == res["n"]
    saved = json.loads((tmp_path / "uncertain_regrasp_canonical_test_learned_cu_quick.json").read_text())
    assert saved["command"].endswith("--quick") and saved["seeds"] == [0] and "library_version" in saved
