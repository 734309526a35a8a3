"""Train GPD's antipodal classifier on simulated scenes and test it on novel objects (Alg 4.1, Sec. 4.1.1).

Run::

    .venv/bin/python -m pptutor.experiments.train_grasp_classifier          # about 10 min, 1 CPU thread
    .venv/bin/python -m pptutor.experiments.train_grasp_classifier --quick  # seconds, for tests

Training scenes hold train-split bottles, mugs and blocks (alone, or a few
dropped together); test scenes hold test-split objects, which no training
scene contains. Every candidate is sampled on the two-view cloud, labelled
on the objects' full surfaces and described by its 12-channel closing-region
descriptor. Labels use the detector's cone,
:data:`pptutor.grasping.labels.GPD_LABEL_HALF_ANGLE` (the 30-degree cone of
Sec. 5.3.3 fn. 7); the same candidates are also labelled under the other
cones of :data:`CONES` and one network is trained per cone, so that the
chapter can show how the detector's accuracy depends on the cone.

Writes (``<out>`` defaults to ``assets/results``, ``<checkpoints>`` to
``assets/checkpoints``):

* ``<checkpoints>/grasp_classifier.pt``: the first seed's weights at the
  detector's cone, plus the command, seeds and metrics;
* ``<out>/train_grasp_classifier.json``: settings, library version, seeds,
  wall times and command; data set sizes; confusion counts of the CNN at
  threshold 0.5 and of the baseline that accepts every geometric candidate,
  on the test split (also re-sensed with depth noise), per training seed and
  per cone; the top-1 antipodal rate per category (as Table 5.6);
* ``<out>/train_grasp_classifier_test.npz``: test labels, scores, scene index
  and each candidate's required half-angle.

``quick=True`` writes ``*_quick`` file names so it never overwrites the real artifacts.
"""
from __future__ import annotations

import argparse
import importlib.metadata
import os
import sys
import time
from pathlib import Path

import numpy as np

from pptutor.checks import seed as check_seed
from pptutor.geometry.antipodal import REGRASP_CONE_HALF_ANGLE, friction_half_angle
from pptutor.grasping.classifier import TrainConfig, binary_metrics, predict_proba, save_checkpoint, train_classifier
from pptutor.grasping.dataset import GraspExamples, concatenate, scene_examples
from pptutor.grasping.labels import GPD_LABEL_HALF_ANGLE
from pptutor.objects.categories import make_object, split_seeds
from pptutor.objects.export import GENERATOR_VERSION
from pptutor.paths import CHECKPOINTS, RESULTS, checkpoint_path, results_path, save_results
from pptutor.progress import progress

NAME = "train_grasp_classifier"
CATEGORIES = ("bottle", "mug", "block")
FULL = dict(isolated=24, clutter=6, test_isolated=30, test_clutter=6, per_clutter=4, n_samples=150, epochs=15)
QUICK = dict(isolated=1, clutter=0, test_isolated=1, test_clutter=0, per_clutter=3, n_samples=60, epochs=2)
#: depth noise of the extra test set: std NOISE_AT_1M * z**2 m (about 1.1 mm at the cameras' 0.6 m)
NOISE_AT_1M = 0.003
#: friction-cone half-angles (rad) of the cone sweep, by the cone's full angle: a narrow one, the
#: dissertation's two, a wider one, and the cone of mu = 0.5 that earlier versions of this course used
CONES = {"10 deg": float(np.radians(5.0)),
         "24 deg (Sec. 6.3.2)": REGRASP_CONE_HALF_ANGLE,
         "30 deg (Sec. 5.3.3 fn. 7)": GPD_LABEL_HALF_ANGLE,
         "40 deg": float(np.radians(20.0)),
         "53 deg (mu = 0.5)": float(friction_half_angle(0.5))}
DATA_SEED = 0


def scene_plan(split: str, n_isolated: int, n_clutter: int, per_clutter: int, seed: int) -> list[tuple[list, int]]:
    """[(objects, scene seed)]: ``n_isolated`` single objects per category, then ``n_clutter`` mixed piles."""
    plan = []
    offset = 0 if split == "train" else 1_000_000
    for c, cat in enumerate(CATEGORIES):
        for k, s in enumerate(split_seeds(split, n_isolated)):
            plan.append(([(cat, s)], offset + seed * 10_000 + c * 1000 + k))
    rng = np.random.default_rng(seed + (0 if split == "train" else 1))
    pool = split_seeds(split, n_isolated + 50 * max(n_clutter, 1), start=0)
    for k in range(n_clutter):
        cats = rng.choice(len(CATEGORIES), size=per_clutter)
        objs = [(CATEGORIES[c], int(rng.choice(pool[n_isolated:]))) for c in cats]
        plan.append((objs, offset + seed * 10_000 + 5000 + k))
    return plan


def build_examples(plan, n_samples: int, sigma_at_1m: float = 0.0, desc: str = "scenes") -> tuple[GraspExamples, np.ndarray]:
    """Examples of every scene in ``plan`` and, per example, the index of its scene in ``plan``."""
    parts, scene_of = [], []
    for k, (objs, scene_seed) in enumerate(progress(plan, desc=desc)):
        _, ex = scene_examples([make_object(cat, s) for cat, s in objs], seed=scene_seed, n_samples=n_samples,
                               sigma_at_1m=sigma_at_1m)
        if len(ex):
            parts.append(ex)
            scene_of.append(np.full(len(ex), k))
    return concatenate(parts), np.concatenate(scene_of)


def top1_hits(plan, scene_of: np.ndarray, labels: np.ndarray, scores: np.ndarray) -> dict:
    """Per category of single-object scenes: {"k": scenes whose best-scored candidate is antipodal, "n": scenes}.

    This is the quantity of Table 5.6 (GPD row): the label of the highest-scoring grasp.
    """
    hits: dict[str, list[bool]] = {}
    for k, (objs, _) in enumerate(plan):
        rows = np.flatnonzero(scene_of == k)
        if len(objs) != 1 or rows.size == 0:
            continue
        best = rows[np.argmax(scores[rows])]
        hits.setdefault(objs[0][0], []).append(bool(labels[best]))
    return {cat: {"k": int(np.sum(h)), "n": len(h)} for cat, h in hits.items()}


def _counts(labels, accepted) -> dict:
    m = binary_metrics(labels, accepted)
    return {k: m[k] for k in ("tp", "fp", "fn", "tn", "n")}


def _train(ex: GraspExamples, labels: np.ndarray, epochs: int, seed: int):
    t = time.perf_counter()
    model, history = train_classifier(ex.descriptors, labels, TrainConfig(epochs=epochs, seed=seed, n_threads=1))
    return model, history, time.perf_counter() - t


def run(quick: bool = False, out: Path = RESULTS, seeds=(0, 1, 2), checkpoints: Path = CHECKPOINTS,
        epochs: int | None = None) -> dict:
    """Build data, train (one network per seed at the detector's cone, one per other cone), evaluate, write.

    ``seeds``: seeds of initialisation and shuffling (the scenes are fixed by
    :data:`DATA_SEED`); the first seed's network is the stored checkpoint.
    Returns the results dict that is also written to ``out``.
    """
    t_start = time.perf_counter()
    seeds = [check_seed("seeds[i]", s) for s in seeds]
    if not seeds:
        raise ValueError("seeds must hold at least one seed")
    p = QUICK if quick else FULL
    n_epochs = p["epochs"] if epochs is None else int(epochs)
    suffix = "_quick" if quick else ""
    train_plan = scene_plan("train", p["isolated"], p["clutter"], p["per_clutter"], DATA_SEED)
    test_plan = scene_plan("test", p["test_isolated"], p["test_clutter"], p["per_clutter"], DATA_SEED)
    train, _ = build_examples(train_plan, p["n_samples"], desc="training scenes")
    test, test_scene = build_examples(test_plan, p["n_samples"], desc="test scenes")
    noisy, _ = build_examples(test_plan, p["n_samples"], sigma_at_1m=NOISE_AT_1M, desc="noisy test scenes")
    t_data = time.perf_counter() - t_start
    accept_all = np.ones(len(test), dtype=bool)

    runs, models, scores_by_seed = {}, {}, {}
    for s in progress(seeds, desc="training seeds"):
        model, history, secs = _train(train, train.labels, n_epochs, s)
        scores = predict_proba(model, test.descriptors)
        noisy_scores = predict_proba(model, noisy.descriptors)
        runs[str(s)] = {
            "loss_history": [round(h, 4) for h in history], "seconds_train": round(secs, 1),
            "train_fit": _counts(train.labels, predict_proba(model, train.descriptors) > 0.5),
            "test_cnn": _counts(test.labels, scores > 0.5),
            "test_noisy_cnn": _counts(noisy.labels, noisy_scores > 0.5),
            "test_top1_cnn": top1_hits(test_plan, test_scene, test.labels, scores)}
        models[s], scores_by_seed[s] = model, scores

    cones = {}
    for name, half in progress(list(CONES.items()), desc="cones"):
        y_train, y_test = train.labels_at(half), test.labels_at(half)
        if half == GPD_LABEL_HALF_ANGLE:
            scores, secs = scores_by_seed[seeds[0]], runs[str(seeds[0])]["seconds_train"]
        else:
            model, _, secs = _train(train, y_train, n_epochs, seeds[0])
            scores = predict_proba(model, test.descriptors)
        cones[name] = {"half_angle_deg": round(float(np.degrees(half)), 4), "seed": seeds[0],
                       "train_positives": int(y_train.sum()), "n_train": len(train),
                       "test_cnn": _counts(y_test, scores > 0.5), "test_accept_all": _counts(y_test, accept_all),
                       "detector_network": _counts(y_test, scores_by_seed[seeds[0]] > 0.5),
                       "seconds_train": round(secs, 1)}

    first = seeds[0]
    command = f"python -m pptutor.experiments.{NAME}" + (" --quick" if quick else "") + \
        " --seeds " + " ".join(map(str, seeds)) + (f" --epochs {epochs}" if epochs is not None else "")
    results = {
        "command": command, "library_version": importlib.metadata.version("pptutor"),
        "object_generator_version": GENERATOR_VERSION,
        "settings": dict(p, epochs=n_epochs, noise_sigma_at_1m=NOISE_AT_1M, threshold=0.5, data_seed=DATA_SEED,
                         label_half_angle_deg=round(float(np.degrees(GPD_LABEL_HALF_ANGLE)), 4),
                         descriptor_shape=list(train.descriptors.shape[2:]), torch_threads=1,
                         deterministic=True),
        "seeds": seeds, "checkpoint_seed": first,
        "train_scenes": [[[c, s] for c, s in objs] + [scene] for objs, scene in train_plan],
        "test_scenes": [[[c, s] for c, s in objs] + [scene] for objs, scene in test_plan],
        "n_train": len(train), "n_test": len(test), "n_test_noisy": len(noisy),
        "train_positives": int(train.labels.sum()), "test_positives": int(test.labels.sum()),
        "test_accept_all": _counts(test.labels, accept_all),
        "test_noisy_accept_all": _counts(noisy.labels, np.ones(len(noisy), dtype=bool)),
        "test_top1_random": top1_hits(test_plan, test_scene, test.labels, np.random.default_rng(first).random(len(test))),
        "runs": runs, "cones": cones,
        "seconds_data": round(t_data, 1),
        "wall_seconds": None,  # filled in below
        "machine": f"{os.cpu_count()} CPU cores visible, torch on 1 thread (shared machine: times are indicative)",
    }
    results["wall_seconds"] = round(time.perf_counter() - t_start, 1)
    ckpt = checkpoint_path(f"grasp_classifier{suffix}", folder=checkpoints)
    save_checkpoint(ckpt, models[first], {
        "command": command, "seed": first, "object_generator_version": GENERATOR_VERSION,
        "n_train": len(train), "n_test": len(test), "epochs": n_epochs,
        "label_half_angle_deg": results["settings"]["label_half_angle_deg"],
        "test_cnn": runs[str(first)]["test_cnn"], "test_accept_all": results["test_accept_all"],
        "train_scenes": results["train_scenes"], "descriptor_shape": list(models[first].shape)})
    save_results(f"{NAME}{suffix}", results, folder=out)
    np.savez_compressed(results_path(f"{NAME}{suffix}_test", ".npz", folder=out), labels=test.labels,
                        scores=scores_by_seed[first].astype(np.float32), scene=test_scene,
                        required_angles=test.required_angles.astype(np.float32))
    return results


def _rates(c: dict) -> str:
    acc = (c["tp"] + c["tn"]) / c["n"]
    prec = c["tp"] / (c["tp"] + c["fp"]) if c["tp"] + c["fp"] else 0.0
    rec = c["tp"] / (c["tp"] + c["fn"]) if c["tp"] + c["fn"] else 0.0
    return f"accuracy {acc:.3f}  precision {prec:.3f}  recall {rec:.3f}  (n={c['n']})"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="tiny data set and 2 epochs (for tests)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2],
                        help="seeds of initialisation and shuffling (the first one is checkpointed)")
    parser.add_argument("--epochs", type=int, default=None, help="override the number of epochs")
    parser.add_argument("--out", type=Path, default=RESULTS, help="results folder")
    parser.add_argument("--checkpoints", type=Path, default=CHECKPOINTS, help="checkpoint folder")
    args = parser.parse_args(argv)
    r = run(quick=args.quick, out=args.out, seeds=args.seeds, checkpoints=args.checkpoints, epochs=args.epochs)
    print(f"train {r['n_train']} / test {r['n_test']} candidates; {r['test_positives']} test candidates antipodal "
          f"under the {r['settings']['label_half_angle_deg']:.0f} deg half-angle")
    print(f"data {r['seconds_data']:.0f} s, whole run {r['wall_seconds']:.0f} s", file=sys.stderr)
    print(f"accept all: {_rates(r['test_accept_all'])}")
    for s, run_ in r["runs"].items():
        print(f"seed {s}: CNN {_rates(run_['test_cnn'])}; noisy depth {_rates(run_['test_noisy_cnn'])}")
    for name, c in r["cones"].items():
        print(f"cone {name}: CNN {_rates(c['test_cnn'])}; accept all {_rates(c['test_accept_all'])}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
