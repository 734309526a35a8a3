"""The antipodal CNN, its metrics and checkpoints, detection, and the training script (Alg 4.1 step 2)."""
from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from pptutor.geometry.pointcloud import estimate_normals
from pptutor.grasping.classifier import (GraspCNN, TrainConfig, binary_metrics, load_checkpoint, predict_proba,
                                         save_checkpoint, train_classifier)
from pptutor.grasping.detector import describe_candidates, detect_grasps
from pptutor.grasping.sampler import sample_grasps
from pptutor.paths import checkpoint_path, load_results, results_path


def _stripes(rng, n):
    """Synthetic descriptors: positives hold a bright column pair in channel 0, negatives a row pair."""
    X = rng.random((n, 12, 8, 8)).astype(np.float32) * 0.3
    y = rng.random(n) < 0.4
    for i in range(n):
        c = rng.integers(1, 7)
        if y[i]:
            X[i, 0, :, c] += 1.0
        else:
            X[i, 0, c, :] += 1.0
    return X, y


def test_cnn_rejects_bad_shapes_and_maps_batches_to_logits():
    with pytest.raises(ValueError, match="shape"):
        GraspCNN((10, 12))
    m = GraspCNN((8, 12))
    assert m(torch.zeros(5, 12, 8, 12)).shape == (5,)
    with pytest.raises(ValueError, match="descriptors"):
        predict_proba(m, np.zeros((2, 11, 8, 12)))
    with pytest.raises(ValueError, match="descriptors"):
        predict_proba(m, np.zeros((2, 12, 8, 8)))
    with pytest.raises(ValueError, match="n_threads"):
        predict_proba(m, np.zeros((2, 12, 8, 12)), n_threads=0)


def test_training_learns_a_separable_problem_and_is_deterministic():
    rng = np.random.default_rng(0)
    X, y = _stripes(rng, 400)
    Xt, yt = _stripes(rng, 200)
    cfg = TrainConfig(epochs=6, batch_size=32, lr=3e-3, seed=1)
    model, hist = train_classifier(X, y, cfg)
    assert hist[-1] < hist[0]
    acc = binary_metrics(yt, predict_proba(model, Xt) > 0.5)["accuracy"]
    assert acc > 0.95
    model2, hist2 = train_classifier(X, y, cfg)
    assert hist == hist2
    for a, b in zip(model.state_dict().values(), model2.state_dict().values()):
        assert torch.equal(a, b)
    with pytest.raises(ValueError, match="labels"):
        train_classifier(X, y[:-1], cfg)


def test_binary_metrics_by_hand():
    m = binary_metrics([1, 1, 0, 0, 1], [1, 0, 1, 0, 1])
    assert (m["tp"], m["fp"], m["fn"], m["tn"]) == (2, 1, 1, 1)
    assert m["accuracy"] == pytest.approx(3 / 5)
    assert m["precision"] == pytest.approx(2 / 3)
    assert m["recall"] == pytest.approx(2 / 3)
    none = binary_metrics([0, 0], [0, 0])
    assert none["precision"] == 0.0 and none["recall"] == 0.0 and none["accuracy"] == 1.0


def test_checkpoint_round_trip(tmp_path):
    rng = np.random.default_rng(2)
    X, _ = _stripes(rng, 10)
    torch.manual_seed(0)
    m = GraspCNN((8, 8))
    path = save_checkpoint(tmp_path / "c.pt", m, {"command": "x", "seeds": [1, 2]})
    m2, meta = load_checkpoint(path)
    assert meta == {"command": "x", "seeds": [1, 2]}
    np.testing.assert_array_equal(predict_proba(m, X), predict_proba(m2, X))
    with pytest.raises(TypeError):
        save_checkpoint(tmp_path / "d.pt", m, {"bad": object()})


def test_detection_accepts_exactly_the_candidates_scored_above_threshold():
    rng = np.random.default_rng(3)
    theta = rng.uniform(-np.pi / 2, np.pi / 2, 3000)             # the half of a cylinder facing +x
    z = rng.uniform(0, 0.15, 3000)
    pts = np.column_stack([0.03 * np.cos(theta), 0.03 * np.sin(theta), z])
    nrm = estimate_normals(pts, viewpoint=[1.0, 0.0, 0.1])
    torch.manual_seed(0)
    model = GraspCNN((24, 24))
    det = detect_grasps(pts, nrm, model, np.random.default_rng(4), n_samples=40, threshold=0.5)
    assert len(det.candidates) > 5
    np.testing.assert_array_equal(det.accepted, det.scores > 0.5)
    again = describe_candidates(pts, nrm, det.candidates)
    np.testing.assert_array_equal(again, det.descriptors)
    assert det.descriptors[:, 0].max() > 0                       # the closing regions see the surface
    assert len(det.grasps) == det.accepted.sum()
    with pytest.raises(ValueError, match="threshold"):
        detect_grasps(pts, nrm, model, np.random.default_rng(4), threshold=1.5)


def test_detector_over_a_two_view_cloud_estimates_outward_normals_and_uses_the_stored_model():
    from pptutor.grasping.detector import detect_grasps_in_cloud
    from pptutor.objects import make_object
    from pptutor.sim.camera import PointCloud, capture, two_view_cameras
    from pptutor.sim.tabletop import Tabletop
    with Tabletop() as world:
        world.place(make_object("bottle", split_seeds_test(1)))
        cloud = capture(world.client, two_view_cameras(target=(0.0, 0.0, 0.06), distance=0.6),
                        table_id=world.table_id)
    det, normals = detect_grasps_in_cloud(cloud, rng=np.random.default_rng(0), n_samples=40)
    assert isinstance(cloud, PointCloud) and normals.shape == cloud.points.shape
    # every normal faces the camera that saw its point
    assert np.all(np.einsum("ij,ij->i", normals, cloud.viewpoints - cloud.points) >= 0)
    model, _ = load_checkpoint()
    again = detect_grasps(cloud.points, normals, model, np.random.default_rng(0), n_samples=40)
    np.testing.assert_array_equal(det.scores, again.scores)
    assert len(det.candidates) > 0
    with pytest.raises(TypeError, match="cloud"):
        detect_grasps_in_cloud(cloud.points)


def split_seeds_test(k: int) -> int:
    from pptutor.objects.categories import split_seeds
    return split_seeds("test", 1, start=k)[0]


def test_training_script_quick_writes_small_artifacts(tmp_path):
    from pptutor.experiments.train_grasp_classifier import CONES, main, run
    r = run(quick=True, out=tmp_path, checkpoints=tmp_path, seeds=(0,))
    ckpt = tmp_path / "grasp_classifier_quick.pt"
    assert ckpt.exists() and ckpt.stat().st_size < 2_000_000
    saved = json.loads((tmp_path / "train_grasp_classifier_quick.json").read_text())
    assert saved["command"].endswith("--quick --seeds 0")
    for key in ("settings", "library_version", "seeds", "wall_seconds", "command"):
        assert key in saved
    assert saved["settings"]["label_half_angle_deg"] == pytest.approx(15.0)
    assert saved["n_train"] == r["n_train"] > 0 and saved["n_test"] > 0
    # the accept-all baseline accepts everything: tp = antipodal test candidates, no negatives predicted
    b = saved["test_accept_all"]
    assert b["tp"] == saved["test_positives"] and b["fn"] == b["tn"] == 0 and b["n"] == saved["n_test"]
    # labels under a wider cone are a superset: positives never decrease with the half-angle
    pos = [saved["cones"][name]["test_accept_all"]["tp"] for name in CONES]
    assert pos == sorted(pos)
    _, meta = load_checkpoint(ckpt)
    assert meta["train_scenes"] == saved["train_scenes"]
    # no test object appears in a training scene
    train_objs = {tuple(o) for s in saved["train_scenes"] for o in s[:-1]}
    test_objs = {tuple(o) for s in saved["test_scenes"] for o in s[:-1]}
    assert not train_objs & test_objs
    test = np.load(tmp_path / "train_grasp_classifier_quick_test.npz")
    np.testing.assert_array_equal(test["labels"], test["required_angles"] <= np.float32(np.radians(15.0)))
    assert main(["--quick", "--seeds", "1", "--out", str(tmp_path / "cli"), "--checkpoints", str(tmp_path)]) == 0
    assert (tmp_path / "cli" / "train_grasp_classifier_quick.json").exists()


def _stored():
    return load_results("train_grasp_classifier"), np.load(results_path("train_grasp_classifier_test", ".npz"))


def test_stored_results_agree_with_stored_scores_and_beat_accepting_everything():
    res, test = _stored()
    first = res["runs"][str(res["checkpoint_seed"])]
    m = binary_metrics(test["labels"], test["scores"] > 0.5)
    assert {k: m[k] for k in ("tp", "fp", "fn", "tn")} == {k: first["test_cnn"][k] for k in ("tp", "fp", "fn", "tn")}
    assert res["test_accept_all"]["tp"] == int(test["labels"].sum())
    np.testing.assert_array_equal(test["labels"], test["required_angles"] <= np.float32(np.radians(15.0)))
    for run_ in res["runs"].values():
        c, b = run_["test_cnn"], res["test_accept_all"]
        assert (c["tp"] + c["tn"]) / c["n"] >= 0.8 > (b["tp"] + b["tn"]) / b["n"]
    assert checkpoint_path("grasp_classifier").stat().st_size < 5_000_000


def test_stored_checkpoint_beats_accepting_everything_on_fresh_novel_objects():
    from pptutor.grasping.dataset import concatenate, scene_examples
    from pptutor.objects.categories import make_object, split_seeds
    model, meta = load_checkpoint()
    assert meta["label_half_angle_deg"] == pytest.approx(15.0)
    parts = []
    for k, cat in enumerate(("bottle", "mug", "block")):
        seed = split_seeds("test", 1, start=700 + k)[0]           # far from the seeds the script used
        parts.append(scene_examples([make_object(cat, seed)], seed=424242 + k, n_samples=80)[1])
    ex = concatenate(parts)
    assert len(ex) >= 40
    cnn = binary_metrics(ex.labels, predict_proba(model, ex.descriptors) > 0.5)
    everything = binary_metrics(ex.labels, np.ones(len(ex), dtype=bool))
    assert cnn["accuracy"] >= 0.75
    assert cnn["accuracy"] > everything["accuracy"] + 0.1
    assert cnn["precision"] > everything["precision"]
