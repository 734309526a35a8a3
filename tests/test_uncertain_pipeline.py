"""Chapter-10 pipeline checks against independent answers (issue 14): stored checkpoints, the frozen
second completion stage, SP labels from the true shapes, CU's nearest-segmented-point U, the
comparison table's rates / standard errors / t-tests, and a quick training run.

Every expected value here comes from box geometry, a brute-force search or a formula worked by
hand, never from the function under test. Torch runs on one thread throughout.
"""
import copy
import json
import pickle
import warnings

import numpy as np
import pytest
import torch
from scipy import stats

from pptutor.experiments import uncertain_regrasp as ur
from pptutor.experiments import uncertain_training as ut
from pptutor.perception import completion as pc
from pptutor.perception import instance_segmentation as seg
from pptutor.perception.learned_models import BUILDERS, NAMES, model_path
from pptutor.perception.pointnet import deterministic, load_checkpoint
from pptutor.perception.scene_perception import perceive_scene
from pptutor.perception.success_prediction import GRASP_POINTS, PLACE_POINTS
from pptutor.perception.training import train_completion
from pptutor.planning.regrasp_samplers import GraspSamples, PlaceSamples
from pptutor.sim.camera import PointCloud

torch.set_num_threads(1)
LIMIT_BYTES = 5_000_000          # issue 14: "checkpoints <= 5 MB each" (decimal MB, stricter than MiB)


# ---------------------------------------------------------------------------------------------- helpers
def box_surface(half, centre, n, rng):
    """n points uniform (by area) on the surface of an axis-aligned box, with outward unit normals."""
    half, centre = np.asarray(half, float), np.asarray(centre, float)
    areas = []
    for ax in range(3):
        o = [a for a in range(3) if a != ax]
        areas += [4 * half[o[0]] * half[o[1]]] * 2
    face = rng.choice(6, n, p=np.array(areas) / np.sum(areas))
    u = rng.uniform(-1, 1, (n, 3)) * half
    nrm = np.zeros((n, 3))
    for f in range(6):
        ax, sign = f // 2, (1 if f % 2 else -1)
        k = face == f
        u[k, ax] = sign * half[ax]
        nrm[k, ax] = sign
    return u + centre, nrm


def rot_x(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_z(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def pose(R, t=(0.0, 0.0, 0.0)):
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, t
    return T


class FixedCompletion(pc.CompletionNet):
    """A CompletionNet whose 'completion' of any input is a given world cloud (for a segment with a
    known frame offset): lets a test choose a wrong completion and see what the labels follow."""

    def __init__(self, world_points, offset):
        super().__init__(n_out=len(world_points), width=4, feature=8, hidden=8)
        self.fixed = torch.as_tensor(pc.to_network(world_points, offset))

    def forward(self, x):
        B = x.shape[0]
        return self.fixed[None].expand(B, -1, -1), torch.full((B, self.n_out), 0.5)


def scene_of(true_half, true_centre, com, rng, n_surface=3000):
    """One scene dict in uncertain_data's record format holding one true box; its seen segment is
    the box's -x side (a partial view)."""
    surf, nrm = box_surface(true_half, true_centre, n_surface, rng)
    seen = surf[surf[:, 0] < true_centre[0] - 0.5 * true_half[0]][:200]
    return {"points": seen.astype(np.float32), "labels": np.zeros(len(seen), np.int8),
            "objects": [{"surface": surf.astype(np.float32), "normals": nrm.astype(np.float32),
                         "com": np.asarray(com, float), "seen": len(seen)}]}


# ------------------------------------------------------------------- 1. the stored ch10 checkpoints
INPUTS = {"segmentation": (2, seg.N_POINTS), "completion": (2, pc.N_IN),
          "grasp_success": (3, GRASP_POINTS), "place_success": (3, PLACE_POINTS)}


@pytest.mark.parametrize("kind", sorted(NAMES))
def test_stored_checkpoint_is_small_loads_and_gives_documented_shapes(kind):
    # catches: a checkpoint over 5 MB (e.g. saved in float32 or with optimiser state), settings that
    # do not rebuild the class (load_state_dict is strict: missing/unexpected keys or shape
    # mismatches raise), non-float16 storage, NaN weights, or outputs of the wrong shape / range.
    path = model_path(kind)
    assert path.exists(), f"missing stored checkpoint {path}"
    assert path.stat().st_size <= LIMIT_BYTES, f"{path} is {path.stat().st_size / 1e6:.2f} MB"
    blob = torch.load(path, map_location="cpu", weights_only=True)
    assert all(v.dtype == torch.float16 for v in blob["state_dict"].values() if v.is_floating_point())
    net, meta = load_checkpoint(path, BUILDERS[kind])
    assert isinstance(net, BUILDERS[kind]) and not net.training
    assert all(torch.isfinite(p).all() for p in net.parameters())
    B, N = INPUTS[kind]
    x = torch.as_tensor(np.random.default_rng(0).uniform(-1, 1, (B, N, 3)).astype(np.float32))
    with torch.no_grad():
        out = net(x)
    if kind == "segmentation":
        pmask, boxes, scores, logits = out
        K = net.k_slots
        assert K == seg.K_SLOTS
        assert pmask.shape == (B, N, K) and boxes.shape == (B, K, 6) and scores.shape == (B, K)
        assert torch.allclose(pmask.sum(-1), torch.ones(B, N), atol=1e-5)      # rows are distributions
        assert torch.all(boxes[..., 3:] > boxes[..., :3])                      # (min, max) corners
        assert torch.all((scores >= 0) & (scores <= 1)) and torch.isfinite(logits).all()
        # the module docstring states the size: 46,473 parameters
        assert sum(p.numel() for p in net.parameters()) == 46_473
    elif kind == "completion":
        pts, u = out
        assert net.n_out == pc.N_OUT == 512 and pc.N_IN == 256           # documented sizes
        assert pts.shape == (B, pc.N_OUT, 3) and u.shape == (B, pc.N_OUT)
        assert torch.isfinite(pts).all() and torch.all((u >= 0) & (u <= 1))
        # trained, not a fresh init: a real completion of a partial view spans centimetres
        assert 0.1 < float(pts.std()) < 100
    else:
        assert out.shape == (B,) and torch.all((out >= 0) & (out <= 1))
        # the module docstring states the size: 16,897 parameters
        assert sum(p.numel() for p in net.parameters()) == 16_897


# --------------------------------------------- 2. the second completion stage freezes the rest
def test_uncertainty_stage_changes_only_the_uncertainty_decoder():
    # catches: a BCE stage whose optimiser (or gradients) reach the encoder or the point decoder,
    # a stage that trains nothing, or a first stage that trains nothing.
    rng = np.random.default_rng(3)
    examples = []
    for _ in range(4):
        surf, _ = box_surface(rng.uniform(0.015, 0.04, 3), [rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), 0.04],
                              400, rng)
        examples.append((surf[surf[:, 0] < surf[:, 0].mean()], surf))
    deterministic(0)
    init = pc.CompletionNet(n_out=64, width=8, feature=32, hidden=32)
    only_points, _ = train_completion(examples, n_steps=3, n_uncertainty_steps=0, batch_size=2, n_surface=64,
                                      seed=0, model=copy.deepcopy(init))
    both, log = train_completion(examples, n_steps=3, n_uncertainty_steps=6, batch_size=2, n_surface=64,
                                 seed=0, model=copy.deepcopy(init), lr_uncertainty=1e-2)
    s0, s1, s2 = init.state_dict(), only_points.state_dict(), both.state_dict()
    frozen = [k for k in s0 if not k.startswith("uncertainty.")]
    decoder = [k for k in s0 if k.startswith("uncertainty.")]
    assert any(k.startswith("enc1.") for k in frozen) and any(k.startswith("points.") for k in frozen)
    # stage 1 trains the encoder and point decoder ...
    assert any(not torch.equal(s0[k], s1[k]) for k in frozen)
    # ... and leaves the uncertainty decoder at its initial weights (it is not in stage 1's optimiser)
    assert all(torch.equal(s0[k], s1[k]) for k in decoder)
    # stage 2 leaves every encoder / point-decoder tensor bit-for-bit as stage 1 left it ...
    changed = [k for k in frozen if not torch.equal(s1[k], s2[k])]
    assert changed == [], f"the BCE stage changed {changed}"
    # ... and does train the uncertainty decoder
    assert all(not torch.equal(s1[k], s2[k]) for k in decoder)
    assert [e for e in log if "bce" in e] and all(p.requires_grad for p in both.parameters())


# ----------------------------------------------------- 3. SP labels come from the true shapes
TRUE_HALF, TRUE_CENTRE = np.array([0.02, 0.06, 0.05]), np.array([0.0, 0.0, 0.05])   # 4 x 12 x 10 cm on the table


def _patch_samplers(monkeypatch, grasps=None, places=None):
    g = GraspSamples(np.zeros((0, 4, 4)), np.zeros((0, 2), int)) if grasps is None else \
        GraspSamples(np.asarray(grasps), np.zeros((len(grasps), 2), int))
    p = PlaceSamples(np.zeros((0, 4, 4)), ()) if places is None else \
        PlaceSamples(np.asarray(places), tuple(() for _ in places))
    monkeypatch.setattr(ut, "sample_grasps", lambda *a, **k: g)
    monkeypatch.setattr(ut, "sample_temporary_places", lambda *a, **k: p)


def test_sp_grasp_labels_are_antipodality_on_the_true_box_not_the_completion(monkeypatch):
    # The true object is a 4 x 12 x 10 cm box; the (wrong) completion is a 4 x 4 x 14 cm box.
    # Hand: closing region 2.2 cm (pad width, hand x) x 8.5 cm (opening, hand y) x 5.5 cm (hand z).
    #  A: top-down at the centre, closing along x: the 4 cm x-faces face each other   -> 1 on both
    #  B: top-down at the centre, closing along y: the true y-faces are 12 cm apart, beyond the
    #     8.5 cm opening (nothing inside the closing region)                        -> 0 (completion: 1)
    #  C: closing along x at z = 13 cm, above the true 10 cm top (completion reaches 14 cm) -> 0 (completion: 1)
    # Labels computed on the completion would read [1, 1, 1]; on the truth they must be [1, 0, 0].
    rng = np.random.default_rng(0)
    scene = scene_of(TRUE_HALF, TRUE_CENTRE, TRUE_CENTRE, rng)
    comp, _ = box_surface([0.02, 0.02, 0.07], [0.0, 0.0, 0.07], 1500, rng)
    off = pc.frame_offset(scene["points"].astype(float))
    down_x = np.column_stack([[0, 1, 0], [1, 0, 0], [0, 0, -1]]).astype(float)     # hand x, y (closing), z (approach)
    down_y = np.column_stack([[-1, 0, 0], [0, 1, 0], [0, 0, -1]]).astype(float)
    grasps = [pose(down_x, (0, 0, 0.05)), pose(down_y, (0, 0, 0.05)), pose(down_x, (0, 0, 0.13))]
    _patch_samplers(monkeypatch, grasps=grasps)
    GX, Gy, PX, Py = ut.success_examples([scene], FixedCompletion(comp, off), 1, 3, 1, np.random.default_rng(1))
    assert GX.shape == (3, GRASP_POINTS, 3) and len(PX) == len(Py) == 0    # every grasp holds completion points
    assert Gy.tolist() == [1.0, 0.0, 0.0]


def test_sp_place_labels_are_stability_of_the_true_box_not_the_completion(monkeypatch):
    # The completion is the true 4 x 12 x 10 cm box turned 45 deg about the vertical through its
    # centre (an orientation error). A box (COM at its centre) is stable resting on a face and not
    # on an edge:
    #  X1 = Rx(90):            true box on its 4 x 10 face                    -> 1 (completion on an edge: 0)
    #  X2 = Rx(90) Rz(-45):    true box on an edge (COM 2.8 cm off it)        -> 0 (completion on a face: 1)
    #  X3 = identity:          true box on its bottom                         -> 1 (completion too)
    rng = np.random.default_rng(0)
    scene = scene_of(TRUE_HALF, TRUE_CENTRE, TRUE_CENTRE, rng)
    true = scene["objects"][0]["surface"].astype(float)
    comp = (true - TRUE_CENTRE) @ rot_z(np.pi / 4).T + TRUE_CENTRE
    off = pc.frame_offset(scene["points"].astype(float))
    places = [pose(rot_x(np.pi / 2)), pose(rot_x(np.pi / 2) @ rot_z(-np.pi / 4)), np.eye(4)]
    _patch_samplers(monkeypatch, places=places)
    GX, Gy, PX, Py = ut.success_examples([scene], FixedCompletion(comp[:1500], off), 1, 1, 3,
                                         np.random.default_rng(1))
    assert len(Gy) == 0 and PX.shape == (3, PLACE_POINTS, 3)
    assert Py.tolist() == [1.0, 0.0, 1.0]


# -------------------------------------- 4. CU: each completed point takes its nearest segmented point's U
SLOT_A, SLOT_B, SLOT_C = 2, 5, 7
SCORES = torch.tensor([0.05, 0.05, 0.95, 0.05, 0.05, 0.95, 0.05, 0.95])


def designed_confidence(world):
    """The row maximum of pmask the fake network gives a point: varies over a few cm, in (0.6, 0.99)."""
    return 0.6 + 0.39 * (0.5 + 0.5 * np.sin(180 * world[..., 0] + 90 * world[..., 2]))


class DesignedSegmentation(seg.SegmentationNet):
    """Slot A for y < -1 cm, slot B for y > 1 cm, slot C in between (too few points to be kept);
    the chosen slot gets designed_confidence(point), the other seven share the rest."""

    def __init__(self):
        super().__init__(width=4)

    def forward(self, x, neighbours=None):
        world = x.double().numpy() * seg.WORKSPACE_SCALE + seg.WORKSPACE_CENTRE
        f = designed_confidence(world)
        slot = np.where(world[..., 1] < -0.01, SLOT_A, np.where(world[..., 1] > 0.01, SLOT_B, SLOT_C))
        pm = np.repeat(((1 - f) / 7)[..., None], 8, -1)
        np.put_along_axis(pm, slot[..., None], f[..., None], -1)
        pm = torch.as_tensor(pm, dtype=torch.float32)
        B = x.shape[0]
        boxes = torch.cat([torch.full((B, 8, 3), -1.0), torch.full((B, 8, 3), 1.0)], -1)
        return pm, boxes, SCORES[None].expand(B, -1), pm.log()


class JitterCompletion(pc.CompletionNet):
    """'Completes' a segment as its first 128 input points moved up to 2.5 cm in fixed directions."""

    def __init__(self):
        super().__init__(n_out=128, width=4, feature=8, hidden=8)
        self.jitter = torch.as_tensor(np.random.default_rng(7).normal(0, 0.12, (128, 3)).astype(np.float32))

    def forward(self, x):
        return x[:, :128] + self.jitter[None], torch.full((x.shape[0], 128), 0.5)


def test_learned_cu_assigns_each_completed_point_its_nearest_segmented_points_u():
    # catches: U taken from the nearest point of the whole cloud (other objects, unsegmented points),
    # from a wrong index (e.g. the completed point's own index), a constant or mean U, or U-bar.
    rng = np.random.default_rng(0)
    a = rng.normal(0, 0.012, (160, 3)) + [0.05, -0.03, 0.03]
    b = rng.normal(0, 0.012, (160, 3)) + [0.05, 0.03, 0.03]
    c = np.column_stack([rng.uniform(0.03, 0.07, 10), rng.uniform(-0.008, 0.008, 10), rng.uniform(0.02, 0.04, 10)])
    a, b = a[a[:, 1] < -0.011], b[b[:, 1] > 0.011]
    pts = np.concatenate([a, b, c])
    ids = np.concatenate([np.full(len(a), 3), np.full(len(b), 4), np.full(len(c), 4)])
    assert len(pts) <= seg.N_POINTS           # every cloud point is one of the network's points
    cloud = PointCloud(pts, ids, np.tile([0.0, 0.0, 1.0], (len(pts), 1)))
    scene = perceive_scene(cloud, "learned", np.random.default_rng(1), DesignedSegmentation(), JitterCompletion())
    assert len(scene.objects) == 2            # slot C (10 points < 20) is not an object
    u_cloud = 0.95 * designed_confidence(pts)     # U = row max of pmask * score, by design
    differs = 0
    for po, own in zip(scene.objects, (a, b)):
        assert len(po.segment) == len(own) and np.allclose(np.sort(po.segment, 0), np.sort(own, 0))
        d_own = np.linalg.norm(po.points[:, None] - own[None], axis=-1)          # brute force
        expected = 0.95 * designed_confidence(own[d_own.argmin(1)])
        np.testing.assert_allclose(po.segmentation, expected, atol=1e-5)
        wrong = u_cloud[np.linalg.norm(po.points[:, None] - pts[None], axis=-1).argmin(1)]
        differs += int(np.sum(np.abs(wrong - expected) > 1e-3))
    assert differs > 0      # the case separates "nearest segmented point" from "nearest cloud point"


# ----------------------------------------------------- 5. row_value / comparison by hand
# per cost: (found-plan successes, found plans, unfound plans, temporary stable list, plan lengths)
CELLS = {"none": ([1] * 4 + [0] * 6, 2, [1, 0, 0, 1], [3, 3, 4, 2, 3, 3, 3, 4, 3, 2]),
         "step": ([1] * 6 + [0] * 4, 1, [1, 1, 0], [2] * 10),
         "gq":   ([1] * 5 + [0] * 5, 0, [0, 1], [2, 3, 2, 2, 2, 3, 2, 2, 2, 2]),
         "mc":   ([1] * 10 + [0] * 2, 3, [1, 1, 1, 0, 1], [2] * 12),
         "cu":   ([1] * 5 + [0] * 3, 0, [1], [3]),
         "sp":   ([1] * 10, 1, [1, 1, 1, 1], [2] * 10)}


def _cell(succ, unfound, temps, lengths):
    plans = [{"found": True, "success": bool(s)} for s in succ] + [{"found": False, "success": False}] * unfound
    L = np.array(lengths, float)
    return {"records": [{"seed": 0, "plans": plans}],
            "plan_found": {"k": len(succ), "n": len(succ) + unfound},
            "temporary_place_stable": {"k": int(sum(temps)), "n": len(temps)},
            "temporary_stable_list": [bool(t) for t in temps],
            "plan_length": {"mean": float(L.mean()), "se": float(L.std(ddof=1) / np.sqrt(len(L))) if len(L) > 1
                            else float("nan"), "n": len(L)},
            "planning_time_s": {"mean": 1.5, "se": 0.1, "n": len(succ) + unfound, "median": 1.25}}


def pooled_t_p(a, b):
    """One-sided p of 'mean(a) > mean(b)', Student's pooled-variance t by hand."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    n1, n2 = len(a), len(b)
    sp2 = ((n1 - 1) * a.var(ddof=1) + (n2 - 1) * b.var(ddof=1)) / (n1 + n2 - 2)
    t = (a.mean() - b.mean()) / np.sqrt(sp2 * (1 / n1 + 1 / n2))
    return stats.t.sf(t, n1 + n2 - 2)


def test_row_value_and_comparison_match_hand_computed_rates_errors_and_t_tests(tmp_path):
    # catches: place execution success over all plans instead of found plans, a wrong (e.g. sample,
    # not binomial) standard error, the wrong baseline, a two-sided or Welch test where Sec. 6.4.2 /
    # the docstring say one-sided with the same variance, p-values of the wrong direction.
    for cost, (succ, unfound, temps, lengths) in CELLS.items():
        name = ur.cell_name("canonical", cost, "learned", "test")
        (tmp_path / f"{name}.json").write_text(json.dumps(_cell(succ, unfound, temps, lengths)))
    out = ur.comparison("canonical", "test", folder=tmp_path)
    rows = out["rows"]
    # "none": 4 of 10 found plans succeed (2 more plans were not found): 0.4, se sqrt(.4 .6 / 10)
    assert rows["place_execution_success"]["none"] == pytest.approx((0.4, np.sqrt(0.024), 10))
    assert rows["place_execution_success"]["mc"] == pytest.approx((10 / 12, np.sqrt(10 / 12 * 2 / 12 / 12), 12))
    assert rows["place_execution_success"]["sp"] == pytest.approx((1.0, 0.0, 10))
    assert rows["plan_found"]["mc"] == pytest.approx((12 / 15, np.sqrt(0.8 * 0.2 / 15), 15))
    assert rows["temporary_place_stable"]["none"] == pytest.approx((0.5, np.sqrt(0.25 / 4), 4))
    # plan length of "none": mean 3.0, squared deviations sum to 4, sd^2 = 4/9 -> se sqrt(4/90)
    assert rows["plan_length"]["none"] == pytest.approx((3.0, np.sqrt(4 / 90), 10))
    m, se, n = rows["plan_length"]["cu"]
    assert (m, n) == (3.0, 1) and np.isnan(se)                 # one plan: no standard error
    assert rows["planning_time_s"]["gq"] == pytest.approx((1.5, 0.1, 10))
    assert out["median_planning_time_s"]["sp"] == 1.25
    # best baseline among none/step/gq: step (0.6) for success, step (2/3) for temporary places
    assert out["best_baseline"] == {"place_execution_success": "step", "temporary_place_stable": "step"}
    step = CELLS["step"][0]
    for cost in ("mc", "cu", "sp"):
        p = out["p_values"]["place_execution_success"][cost]
        assert p == pytest.approx(pooled_t_p(CELLS[cost][0], step), rel=1e-9)
    for cost in ("mc", "sp"):     # here the same-variance test differs from Welch's, so the test tells them apart
        with warnings.catch_warnings():          # sp's all-success sample has no spread
            warnings.simplefilter("ignore", RuntimeWarning)
            welch = stats.ttest_ind(CELLS[cost][0], step, equal_var=False, alternative="greater").pvalue
        assert abs(out["p_values"]["place_execution_success"][cost] - welch) > 1e-3
    # sp: all 10 succeed vs 6/10: pooled sd^2 = (9 * 0 + 9 * 4/15) / 18 = 2/15, t = 0.4 / sqrt(2/15 * 0.2)
    assert out["p_values"]["place_execution_success"]["sp"] == pytest.approx(stats.t.sf(0.4 / np.sqrt(2 / 75), 18))
    assert out["p_values"]["place_execution_success"]["mc"] < 0.5 < pooled_t_p(step, CELLS["mc"][0])
    for cost in ("mc", "sp"):
        assert out["p_values"]["temporary_place_stable"][cost] == pytest.approx(
            pooled_t_p(CELLS[cost][2], CELLS["step"][2]), rel=1e-9)
    assert np.isnan(out["p_values"]["temporary_place_stable"]["cu"])      # one temporary place: no test


# ----------------------------------------------------- 6. train_all(quick) into a tmp folder
def test_quick_train_all_writes_loadable_small_checkpoints(tmp_path, monkeypatch):
    # catches: checkpoints written elsewhere than ``folder`` / missing, over 5 MB, or whose stored
    # settings do not rebuild the network they hold.
    monkeypatch.setenv("PPTUTOR_CACHE", str(tmp_path / "cache"))
    rng = np.random.default_rng(0)
    scenes = []
    for k in range(2):
        pts, labels, objs = [], [], []
        for j, y in enumerate((-0.06, 0.06)):
            surf, nrm = box_surface([0.02, 0.03, 0.04], [0.05, y, 0.04], 800, rng)
            seen = surf[surf[:, 0] < 0.04][:150]
            pts.append(seen)
            labels.append(np.full(len(seen), j))
            objs.append({"surface": surf.astype(np.float32), "normals": nrm.astype(np.float32),
                         "com": np.array([0.05, y, 0.04]), "seen": len(seen), "name": f"b{j}",
                         "category": "block", "seed": k, "pose": np.eye(4)})
        scenes.append({"task": "canonical", "seed": k, "points": np.concatenate(pts).astype(np.float32),
                       "labels": np.concatenate(labels).astype(np.int8), "objects": objs, "fixtures": []})
    shard = ut.data_dir() / "canonical_train_000.pkl"
    assert str(shard).startswith(str(tmp_path))
    shard.parent.mkdir(parents=True)
    shard.write_bytes(pickle.dumps(scenes))
    folder = tmp_path / "ckpt"
    rep = ut.train_all(quick=True, folder=folder, state_dir=tmp_path / "state")
    assert rep["train_scenes"] == 2
    for kind in NAMES:
        path = model_path(kind, folder)
        assert path.parent == folder and path.exists() and path.stat().st_size <= LIMIT_BYTES
        net, _ = load_checkpoint(path, BUILDERS[kind])
        B, N = INPUTS[kind]
        with torch.no_grad():
            out = net(torch.zeros(B, N, 3))
        first = out[0] if isinstance(out, tuple) else out
        assert torch.isfinite(first).all()
    assert not model_path("segmentation").samefile(model_path("segmentation", folder))
