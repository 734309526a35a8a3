"""Train GPD's antipodal classifier on simulated scenes and test it on novel objects (Alg 4.1, Sec. 4.1.1).

Run::

    .venv/bin/python -m pptutor.experiments.train_grasp_classifier          # a few minutes, 1 CPU thread
    .venv/bin/python -m pptutor.experiments.train_grasp_classifier --quick  # seconds, for tests

Training scenes hold train-split bottles, mugs and blocks (alone, or a few
dropped together); test scenes hold test-split objects, which no training
scene contains. Every candidate is sampled on the two-view cloud, labelled
on the objects' full surfaces and described by its 12-channel closing-region
descriptor. Writes

* ``<out>/checkpoints/grasp_classifier.pt``: weights plus the command, seeds
  and metrics;
* ``<out>/results/train_grasp_classifier.json``: data set sizes, accuracy /
  precision / recall of the CNN at threshold 0.5 and of the baseline that
  accepts every geometric candidate, on the test split (also re-sensed with
  depth noise), and the top-1 antipodal rate per category (as Table 5.6);
* ``<out>/results/train_grasp_classifier_test.npz``: test labels and scores.

``--quick`` writes ``*_quick`` file names so it never overwrites the real artifacts.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from pptutor.grasping.classifier import TrainConfig, binary_metrics, predict_proba, save_checkpoint, train_classifier
from pptutor.grasping.dataset import Examples, concatenate, scene_examples
from pptutor.objects.categories import make_object, split_seeds
from pptutor.objects.export import GENERATOR_VERSION
from pptutor.progress import progress

ROOT = Path(__file__).resolve().parents[2]
CATEGORIES = ("bottle", "mug", "block")
FULL = dict(isolated=24, clutter=6, test_isolated=8, test_clutter=3, per_clutter=4, n_samples=150, epochs=15)
#: depth noise of the extra test set: std NOISE_AT_1M * z**2 m (about 1.1 mm at the cameras' 0.6 m)
NOISE_AT_1M = 0.003
QUICK = dict(isolated=1, clutter=0, test_isolated=1, test_clutter=0, per_clutter=3, n_samples=60, epochs=2)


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


def build_examples(plan, n_samples: int, sigma_at_1m: float = 0.0) -> tuple[Examples, np.ndarray]:
    """Examples of every scene in ``plan`` and, per example, the index of its scene in ``plan``."""
    parts, scene_of = [], []
    for k, (objs, scene_seed) in enumerate(progress(plan, desc="scenes")):
        _, ex = scene_examples([make_object(cat, s) for cat, s in objs], seed=scene_seed, n_samples=n_samples,
                               sigma_at_1m=sigma_at_1m)
        if len(ex):
            parts.append(ex)
            scene_of.append(np.full(len(ex), k))
    return concatenate(parts), np.concatenate(scene_of)


def top1_rates(plan, scene_of: np.ndarray, labels: np.ndarray, scores: np.ndarray) -> dict:
    """Per category of single-object scenes: fraction of scenes whose best-scored candidate is antipodal.

    This is the quantity of Table 5.6 (GPD row): the label of the highest-scoring grasp.
    """
    hits: dict[str, list[bool]] = {}
    for k, (objs, _) in enumerate(plan):
        rows = np.flatnonzero(scene_of == k)
        if len(objs) != 1 or rows.size == 0:
            continue
        best = rows[np.argmax(scores[rows])]
        hits.setdefault(objs[0][0], []).append(bool(labels[best]))
    return {cat: {"rate": float(np.mean(h)), "scenes": len(h)} for cat, h in hits.items()}


def run(quick: bool = False, seed: int = 0, out: Path = ROOT / "assets", epochs: int | None = None) -> dict:
    """Build data, train, evaluate; write the artifacts under ``out`` and return the results dict."""
    p = QUICK if quick else FULL
    n_epochs = p["epochs"] if epochs is None else int(epochs)
    suffix = "_quick" if quick else ""
    t0 = time.perf_counter()
    train_plan = scene_plan("train", p["isolated"], p["clutter"], p["per_clutter"], seed)
    test_plan = scene_plan("test", p["test_isolated"], p["test_clutter"], p["per_clutter"], seed)
    train, _ = build_examples(train_plan, p["n_samples"])
    test, test_scene = build_examples(test_plan, p["n_samples"])
    noisy, _ = build_examples(test_plan, p["n_samples"], sigma_at_1m=NOISE_AT_1M)
    t_data = time.perf_counter() - t0
    t1 = time.perf_counter()
    model, history = train_classifier(train.descriptors, train.labels, TrainConfig(epochs=n_epochs, seed=seed))
    t_train = time.perf_counter() - t1
    scores = predict_proba(model, test.descriptors)
    cnn = binary_metrics(test.labels, scores > 0.5)
    baseline = binary_metrics(test.labels, np.ones(len(test), dtype=bool))
    noisy_scores = predict_proba(model, noisy.descriptors)
    train_fit = binary_metrics(train.labels, predict_proba(model, train.descriptors) > 0.5)
    command = "python -m pptutor.experiments.train_grasp_classifier" + (" --quick" if quick else "") + \
        f" --seed {seed}" + (f" --epochs {epochs}" if epochs is not None else "")
    results = {
        "command": command, "seed": seed, "object_generator_version": GENERATOR_VERSION,
        "train_scenes": [[[c, s] for c, s in objs] + [scene] for objs, scene in train_plan],
        "test_scenes": [[[c, s] for c, s in objs] + [scene] for objs, scene in test_plan],
        "n_train": len(train), "n_test": len(test),
        "train_positive_fraction": float(train.labels.mean()), "test_positive_fraction": float(test.labels.mean()),
        "epochs": n_epochs, "loss_history": [round(h, 5) for h in history],
        "train_fit": train_fit, "test_cnn": cnn, "test_accept_all": baseline,
        "noise_sigma_at_1m": NOISE_AT_1M, "n_test_noisy": len(noisy),
        "test_noisy_cnn": binary_metrics(noisy.labels, noisy_scores > 0.5),
        "test_noisy_accept_all": binary_metrics(noisy.labels, np.ones(len(noisy), dtype=bool)),
        "test_top1_cnn": top1_rates(test_plan, test_scene, test.labels, scores),
        "test_top1_random": top1_rates(test_plan, test_scene, test.labels,
                                       np.random.default_rng(seed).random(len(test))),
        "seconds_data": round(t_data, 1), "seconds_train": round(t_train, 1),
    }
    ckpt = out / "checkpoints" / f"grasp_classifier{suffix}.pt"
    save_checkpoint(ckpt, model, {k: results[k] for k in ("command", "seed", "object_generator_version",
                                                         "n_train", "n_test", "epochs",
                                                         "test_cnn", "test_accept_all")}
                    | {"train_scenes": results["train_scenes"], "descriptor_shape": list(model.shape)})
    res_dir = out / "results"
    res_dir.mkdir(parents=True, exist_ok=True)
    (res_dir / f"train_grasp_classifier{suffix}.json").write_text(json.dumps(results, indent=1) + "\n")
    np.savez_compressed(res_dir / f"train_grasp_classifier{suffix}_test.npz",
                        labels=test.labels, scores=scores.astype(np.float32), scene=test_scene)
    return results


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="tiny data set and 2 epochs (for tests)")
    parser.add_argument("--seed", type=int, default=0, help="seed of scenes, initialisation and shuffling")
    parser.add_argument("--epochs", type=int, default=None, help="override the number of epochs")
    parser.add_argument("--out", type=Path, default=ROOT / "assets", help="folder holding checkpoints/ and results/")
    args = parser.parse_args(argv)
    r = run(quick=args.quick, seed=args.seed, out=args.out, epochs=args.epochs)
    c, b = r["test_cnn"], r["test_accept_all"]
    print(f"train {r['n_train']} / test {r['n_test']} candidates "
          f"({r['test_positive_fraction']:.2f} of test candidates antipodal)")
    print(f"data {r['seconds_data']:.0f} s, training {r['seconds_train']:.0f} s", file=sys.stderr)
    print(f"CNN:        accuracy {c['accuracy']:.3f}  precision {c['precision']:.3f}  recall {c['recall']:.3f}")
    print(f"accept all: accuracy {b['accuracy']:.3f}  precision {b['precision']:.3f}  recall {b['recall']:.3f}")
    n = r["test_noisy_cnn"]
    print(f"CNN, noisy depth (sigma {r['noise_sigma_at_1m'] * 1000:.0f} mm at 1 m): accuracy {n['accuracy']:.3f}  "
          f"precision {n['precision']:.3f}  recall {n['recall']:.3f}")
    for cat, v in r["test_top1_cnn"].items():
        print(f"top-1 antipodal rate, {cat}: CNN {v['rate']:.2f}, random candidate "
              f"{r['test_top1_random'][cat]['rate']:.2f} ({v['scenes']} scenes)")


if __name__ == "__main__":
    main()
