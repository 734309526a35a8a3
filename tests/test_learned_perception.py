"""Chapter-10 perception: BoNet-interface segmentation, PCN-style completion, Chamfer, calibration (Sec. 6.2.1, App. C.1)."""
import numpy as np
import pytest
import torch

from pptutor.perception import completion as pc
from pptutor.perception import instance_segmentation as seg
from pptutor.perception.pointnet import chamfer, chamfer_np, deterministic, load_checkpoint, save_checkpoint
from pptutor.perception.training import train_segmentation
from pptutor.perception.workspace import Footprint, resample, workspace_mask


def test_chamfer_by_hand():
    a = np.array([[0.0, 0, 0], [1.0, 0, 0]])
    b = np.array([[0.0, 0, 0], [1.0, 0, 0], [3.0, 0, 0]])
    # a -> b: 0, 0 ; b -> a: 0, 0, 2  => 0.5 * (0 + 2/3)
    assert chamfer_np(a, b) == pytest.approx(1.0 / 3.0, rel=1e-8)
    assert chamfer_np(b, b) == pytest.approx(0.0, abs=1e-5)
    x = torch.tensor(a[None], requires_grad=True)
    chamfer(x, torch.tensor(b[None] + [0.0, 0.5, 0.0])).sum().backward()
    assert torch.all(torch.isfinite(x.grad)) and x.grad[0, :, 1].sum() < 0    # pulled toward +y


def test_within_beta_and_reliability_by_hand():
    surface = np.array([[0.0, 0, 0]])
    pts = np.array([[0.005, 0, 0], [0.007, 0, 0], [0.0, 0.0059, 0]])
    assert pc.within_beta(pts, surface).tolist() == [True, False, True]
    rel = pc.reliability([0.05, 0.15, 0.95, 0.95], [0, 0, 1, 0], n_bins=10)
    assert rel["count"][0] == 1 and rel["count"][1] == 1 and rel["count"][9] == 2
    assert rel["observed_rate"][9] == pytest.approx(0.5)
    # ECE = (|0.05-0| + |0.15-0| + 2 |0.95-0.5|) / 4
    assert rel["ece"] == pytest.approx((0.05 + 0.15 + 0.9) / 4)


def test_workspace_crop_drops_table_and_fixtures():
    pts = np.array([[0.0, 0, 0.001], [0.0, 0, 0.02], [0.5, 0.5, 0.02], [0.55, 0.5, 0.02]])
    keep = workspace_mask(pts, [Footprint((0.5, 0.5), (0.02, 0.02))], margin=0.01)
    assert keep.tolist() == [False, True, False, True]          # 0.55 is 5 cm from the centre: 3 cm past the rim
    idx = resample(3, 5, np.random.default_rng(0))
    assert sorted(set(idx.tolist())) == [0, 1, 2] and len(idx) == 5


def test_segmentation_interface_and_matching():
    deterministic(0)
    net = seg.SegmentationNet()
    x = torch.randn(2, 64, 3)
    pmask, boxes, scores, _ = net(x)
    assert pmask.shape == (2, 64, seg.K_SLOTS) and torch.allclose(pmask.sum(-1), torch.ones(2, 64), atol=1e-6)
    assert boxes.shape == (2, seg.K_SLOTS, 6) and torch.all(boxes[..., 3:] > boxes[..., :3])
    assert torch.all((scores > 0) & (scores < 1))
    # Hungarian matching: slot 2 holds object 0's points, slot 5 object 1's
    labels = np.array([0] * 10 + [1] * 10)
    pm = torch.full((20, 8), 0.01)
    pm[:10, 2] = 0.93
    pm[10:, 5] = 0.93
    gt = np.zeros((2, 6), np.float32)
    assert seg.match_slots(pm, torch.zeros(8, 6), labels, gt).tolist() == [2, 5]


def test_segmentation_accuracy_ignores_label_names():
    truth = np.array([0, 0, 0, 1, 1, 1])
    assert seg.segmentation_accuracy(np.array([4, 4, 4, 2, 2, 2]), truth)["mean_iou"] == pytest.approx(1.0)
    r = seg.segmentation_accuracy(np.array([1, 1, 0, 0, 0, 0]), truth)
    # object 0 best matched by pred 1 (IoU 2/3), object 1 by pred 0 (IoU 3/4)
    assert r["mean_iou"] == pytest.approx((2 / 3 + 3 / 4) / 2)
    assert r["point_accuracy"] == pytest.approx(5 / 6)


def two_clusters(rng, n=300):
    a = rng.normal(size=(n // 2, 3)) * 0.01 + [0.05, -0.06, 0.03]
    b = rng.normal(size=(n // 2, 3)) * 0.01 + [0.05, 0.06, 0.03]
    order = rng.permutation(n)
    return np.concatenate([a, b])[order], np.repeat([0, 1], n // 2)[order]


def test_segmentation_learns_two_separate_objects():
    rng = np.random.default_rng(0)
    scenes = [two_clusters(rng) for _ in range(8)]
    net, log = train_segmentation(scenes, n_steps=60, batch_size=4, lr=3e-3, seed=0)
    assert log[-1]["mask_ce"] < log[0]["mask_ce"]
    p, l = two_clusters(np.random.default_rng(9))
    res = seg.segment_cloud(net, p, np.random.default_rng(1), score_threshold=0.3)
    assert seg.segmentation_accuracy(res.labels, l)["point_accuracy"] > 0.9
    assert res.uncertainty.shape == (len(p),) and np.all(res.uncertainty <= 1.0)


def test_completion_frames_and_checkpoint_round_trip(tmp_path):
    deterministic(0)
    net = pc.CompletionNet(n_out=32, width=8, feature=16, hidden=16)
    partial = np.random.default_rng(0).normal(size=(50, 3)) * 0.02 + [0.3, -0.2, 0.05]
    (c, u), = pc.complete(net, [partial], np.random.default_rng(0))
    assert c.shape == (32, 3) and u.shape == (32,) and np.all((u > 0) & (u < 1))
    off = pc.frame_offset(partial)
    assert off[2] == 0.0 and np.allclose(off[:2], partial.mean(0)[:2])
    assert np.allclose(pc.from_network(pc.to_network(partial, off), off), partial, atol=1e-6)
    path = save_checkpoint(net, tmp_path / "c.pt", {"n_out": 32, "width": 8, "feature": 16, "hidden": 16})
    back, _ = load_checkpoint(path, pc.CompletionNet)
    (c2, _), = pc.complete(back, [partial], np.random.default_rng(0))
    assert np.allclose(c, c2, atol=2e-3 * np.abs(c).max())     # float16 storage
