"""Training and judging the chapter-10 perception networks (Gualtieri 2021, Sec. 6.2.1, 6.3.2, App. C.1).

:func:`train_all` trains, in order and each resumable,

1. the instance segmentation net on the training scenes' clouds and object labels;
2. the completion net on every training object seen by at least
   :data:`MIN_SEEN` points: its ground-truth segment (partial) and its true
   surface; first the points (Chamfer), then the uncertainty decoder (BCE);
3. the SP grasp and place networks on actions sampled on the trained net's
   completions of training objects, labelled on the true surfaces
   (:func:`success_examples`);

and writes the float16 checkpoints named in :mod:`pptutor.perception.learned_models`.
:func:`perception_report` measures them on held-out scenes: segmentation
(mean IoU, point accuracy), completion (Chamfer distance, mm) and the
calibration of U-bar (reliability bins, expected calibration error), for the
test objects and for the Test-2 blobs.

Data: :mod:`pptutor.experiments.uncertain_data` (scenes in the cache folder).
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from pptutor.experiments.uncertain_data import TASK_NAMES, data_dir, load_scenes
from pptutor.experiments.uncertain_regrasp import FACE_TOLERANCE
from pptutor.perception import completion as pc
from pptutor.perception.instance_segmentation import segment_cloud, segmentation_accuracy
from pptutor.perception.learned_models import model_path
from pptutor.perception.pointnet import chamfer_np, deterministic, save_checkpoint
from pptutor.perception.success_prediction import grasp_descriptors, place_descriptors
from pptutor.perception.training import train_completion, train_segmentation, train_success
from pptutor.planning.regrasp_planner import PlannerSettings
from pptutor.planning.regrasp_samplers import sample_grasps, sample_temporary_places, support_faces
from pptutor.planning.shape_checks import antipodal_on_shape, stable_at
from pptutor.progress import progress

MIN_SEEN = 30
#: full and quick sizes: training shards per task, optimisation steps, SP examples
FULL = {"shards": 8, "seg_steps": 3000, "comp_steps": 3500, "unc_steps": 1500, "sp_objects": 3000,
        "sp_grasps": 48, "sp_places": 4, "sp_steps": 6000}
QUICK = {"shards": 1, "seg_steps": 3, "comp_steps": 3, "unc_steps": 2, "sp_objects": 4,
         "sp_grasps": 4, "sp_places": 2, "sp_steps": 3}


def segmentation_examples(scenes: list[dict]) -> list[tuple[np.ndarray, np.ndarray]]:
    return [(s["points"], s["labels"].astype(np.int64)) for s in scenes if len(s["points"])]


def completion_examples(scenes: list[dict], min_seen: int = MIN_SEEN) -> list[tuple[np.ndarray, np.ndarray]]:
    """(ground-truth segment, true surface) per object seen by at least ``min_seen`` points."""
    out = []
    for s in scenes:
        for j, o in enumerate(s["objects"]):
            seg = s["points"][s["labels"] == j]
            if len(seg) >= min_seen:
                out.append((seg.astype(float), o["surface"].astype(float)))
    return out


def success_examples(scenes: list[dict], comp_model, n_objects: int, n_grasps: int, n_places: int, rng):
    """SP training data: for up to ``n_objects`` training objects, complete the ground-truth
    segment, sample grasps and temporary places on the completion, and label them on the true
    surface (antipodal / stable, Defs 2.4-2.5). Returns (grasp X, grasp y, place X, place y)."""
    objs = [(s, j) for s in scenes for j, o in enumerate(s["objects"]) if o["seen"] >= MIN_SEEN]
    pick = rng.permutation(len(objs))[:n_objects]
    GX, Gy, PX, Py = [], [], [], []
    for k in progress(pick, desc="SP examples"):
        s, j = objs[k]
        o = s["objects"][j]
        seg = s["points"][s["labels"] == j]
        if len(seg) < MIN_SEEN:
            continue
        (c, _), = pc.complete(comp_model, [seg], rng)
        n = pc.outward_normals(c)
        sub = rng.choice(len(c), min(len(c), 300), replace=False)
        G = sample_grasps(c[sub], n[sub], rng, n_grasps, com=c.mean(0), max_com_offset=PlannerSettings().max_com_offset)
        if len(G):
            d, has = grasp_descriptors(G.poses, c)
            lab = antipodal_on_shape(G.poses, o["surface"].astype(float), _unit(o["normals"]))
            GX.append(d[has])
            Gy.append(lab[has])
        faces = support_faces(c, c.mean(0), flat_tol=FACE_TOLERANCE)     # as the planner does on completions
        P = sample_temporary_places(c, rng, n_places, (0.0, 0.0), faces=faces)
        if len(P):
            PX.append(place_descriptors(P.transforms, c))
            Py.append(np.array([stable_at(X, o["surface"].astype(float), o["com"]) for X in P.transforms]))
    cat = lambda a, shape: np.concatenate(a) if a else np.zeros(shape, np.float32)
    return cat(GX, (0, 64, 3)), cat(Gy, (0,)).astype(np.float32), cat(PX, (0, 128, 3)), cat(Py, (0,)).astype(np.float32)


def _unit(n) -> np.ndarray:
    n = np.asarray(n, float)
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def train_all(quick: bool = False, folder: Path | None = None, seed: int = 0, state_dir: Path | None = None) -> dict:
    """Train the four networks (see the module docstring); returns their training logs and sizes."""
    cfg = QUICK if quick else FULL
    state_dir = Path(state_dir or data_dir() / ("state_quick" if quick else "state"))
    scenes = []
    for t in TASK_NAMES:
        scenes += load_scenes(t, "train", cfg["shards"])
    if not scenes:
        raise FileNotFoundError(f"no training scenes in {data_dir()}; run python -m pptutor.experiments.uncertain_data")
    report = {"train_scenes": len(scenes), "settings": dict(cfg), "seed": seed}
    t0 = time.perf_counter()
    seg_model, log = train_segmentation(segmentation_examples(scenes), cfg["seg_steps"], seed=seed,
                                        state_path=state_dir / "segmentation.pt")
    save_checkpoint(seg_model, model_path("segmentation", folder),
                    {"k_slots": seg_model.k_slots, "k_neighbours": seg_model.k_neighbours},
                    {"steps": cfg["seg_steps"], "scenes": len(scenes)})
    report["segmentation"] = {"log": log, "wall_s": time.perf_counter() - t0,
                              "parameters": sum(p.numel() for p in seg_model.parameters())}
    t0 = time.perf_counter()
    ex = completion_examples(scenes)
    comp_model, log = train_completion(ex, cfg["comp_steps"], cfg["unc_steps"], n_surface=512, seed=seed,
                                       state_path=state_dir / "completion.pt")
    save_checkpoint(comp_model, model_path("completion", folder), {"n_out": comp_model.n_out},
                    {"steps": cfg["comp_steps"], "uncertainty_steps": cfg["unc_steps"], "examples": len(ex)})
    report["completion"] = {"log": log, "wall_s": time.perf_counter() - t0, "examples": len(ex),
                            "parameters": sum(p.numel() for p in comp_model.parameters())}
    t0 = time.perf_counter()
    cache = state_dir / "success_examples.npz"
    if cache.exists():
        z = np.load(cache)
        GX, Gy, PX, Py = z["GX"], z["Gy"], z["PX"], z["Py"]
    else:
        deterministic(seed)
        GX, Gy, PX, Py = success_examples(scenes, comp_model, cfg["sp_objects"], cfg["sp_grasps"],
                                          cfg["sp_places"], np.random.default_rng([seed, 5]))
        cache.parent.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(cache, GX=GX, Gy=Gy, PX=PX, Py=Py)
    report["success_examples"] = {"grasps": int(len(Gy)), "grasp_positive": float(Gy.mean()) if len(Gy) else None,
                                  "places": int(len(Py)), "place_positive": float(Py.mean()) if len(Py) else None,
                                  "wall_s": time.perf_counter() - t0}
    for kind, X, y in (("grasp_success", GX, Gy), ("place_success", PX, Py)):
        t0 = time.perf_counter()
        if len(y) == 0:      # nothing sampled (only with untrained quick-mode completions): an untrained net
            from pptutor.perception.success_prediction import SuccessNet
            deterministic(seed)
            net, log = SuccessNet().eval(), []
        else:
            net, log = train_success(X, y, cfg["sp_steps"], seed=seed, state_path=state_dir / f"{kind}.pt")
        save_checkpoint(net, model_path(kind, folder), {}, {"steps": cfg["sp_steps"], "examples": int(len(y))})
        report[kind] = {"log": log, "wall_s": time.perf_counter() - t0}
    return report


def perception_report(seg_model, comp_model, objects: str = "test", n_shards: int = 3, max_scenes: int | None = None,
                      seed: int = 0) -> dict:
    """Segmentation, completion and calibration on held-out scenes of ``objects`` ("test"/"test2")."""
    rng = np.random.default_rng([seed, 11])
    scenes = []
    for t in TASK_NAMES:
        scenes += load_scenes(t, objects, n_shards)[:max_scenes]
    ious, accs, chamfers, chamfers_learned, n_true, n_pred = [], [], [], [], [], []
    preds, obs = [], []
    for s in progress(scenes, desc=f"perception {objects}"):
        res = segment_cloud(seg_model, s["points"], rng)
        acc = segmentation_accuracy(res.labels, s["labels"].astype(np.int64))
        ious.append(acc["mean_iou"])
        accs.append(acc["point_accuracy"])
        n_true.append(acc["n_true"])
        n_pred.append(acc["n_pred"])
        segs = [(j, s["points"][s["labels"] == j]) for j in range(len(s["objects"]))]
        segs = [(j, p) for j, p in segs if len(p) >= MIN_SEEN]
        for (j, _), (c, u) in zip(segs, pc.complete(comp_model, [p for _, p in segs], rng)):
            surf = s["objects"][j]["surface"].astype(float)
            chamfers.append(1000 * chamfer_np(c, surf))
            preds.append(u)
            obs.append(pc.within_beta(c, surf))
        # learned segments: each matched to the object most of its points belong to
        lsegs = [res.segment(j) for j in range(res.n_objects)]
        owners = [np.bincount(s["labels"][res.labels == j].clip(0), minlength=1).argmax() for j in range(res.n_objects)]
        for (c, _), owner in zip(pc.complete(comp_model, lsegs, rng), owners):
            chamfers_learned.append(1000 * chamfer_np(c, s["objects"][int(owner)]["surface"].astype(float)))
    rel = pc.reliability(np.concatenate(preds) if preds else [], np.concatenate(obs) if obs else [])

    def ms(v):
        v = np.asarray(v, float)
        v = v[np.isfinite(v)]
        return {"mean": float(v.mean()) if len(v) else float("nan"),
                "se": float(v.std(ddof=1) / np.sqrt(len(v))) if len(v) > 1 else float("nan"),
                "median": float(np.median(v)) if len(v) else float("nan"), "n": int(len(v))}

    return {"objects": objects, "scenes": len(scenes), "segmentation_mean_iou": ms(ious),
            "segmentation_point_accuracy": ms(accs),
            "objects_found_minus_true": ms(np.array(n_pred) - np.array(n_true)),
            "chamfer_mm_gt_segments": ms(chamfers), "chamfer_mm_learned_segments": ms(chamfers_learned),
            "within_beta_observed": float(np.mean(np.concatenate(obs))) if obs else float("nan"),
            "u_bar_mean": float(np.mean(np.concatenate(preds))) if preds else float("nan"),
            "reliability": rel, "beta_m": pc.BETA}


def check_sizes(folder: Path | None = None, limit_mb: float = 5.0) -> dict:
    """Sizes (MB) of the stored checkpoints; raises if one exceeds ``limit_mb``."""
    out = {}
    for kind in ("segmentation", "completion", "grasp_success", "place_success"):
        p = model_path(kind, folder)
        if p.exists():
            out[kind] = p.stat().st_size / 1e6
            if out[kind] > limit_mb:
                raise ValueError(f"checkpoint {p} is {out[kind]:.1f} MB > {limit_mb} MB")
    return out


def n_parameters(model) -> int:
    return int(sum(p.numel() for p in model.parameters()))

