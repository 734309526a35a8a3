"""Analytic prediction vs. physics outcome for 2D grasps and placements.

Chapter 04's headline. On held-out novel polygons (the test seed range of
:mod:`pptutor.objects.polygons2d`), grasp candidates from both samplers are
labelled by the antipodal condition (Def 2.4) and then tried in pymunk
(:func:`pptutor.sim.world2d.simulate_grasp`, Def 2.2); every convex-hull face
is predicted stable or not by Def 2.5 and then tried
(:func:`pptutor.sim.world2d.simulate_place`, Def 2.3). The script writes the
confusion matrices, agreement rates, a breakdown of the disagreements and the
per-trial features that explain them.

Run: ``python -m pptutor.experiments.grasp2d_agreement`` (500 polygons, about
3 minutes on one core) or ``--quick`` (12 polygons, for the test).
Output: ``assets/results/grasp2d_agreement[_quick].json`` and ``.npz``.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from pptutor.geometry.antipodal import contact_angles, friction_half_angle, grasp_quality
from pptutor.geometry.placement import hull_faces, stable_placements, support_margin
from pptutor.grasping.grasp2d import STRATEGIES, label_grasps, sample_grasps
from pptutor.objects.polygons2d import Polygon2D, polygon_set
from pptutor.progress import progress
from pptutor.sim.world2d import FINGER_RADIUS, simulate_grasp, simulate_place

RESULTS = Path(__file__).resolve().parents[2] / "assets" / "results"
GQ_SIGMA = np.radians(5.0)


def confusion(predicted: np.ndarray, outcome: np.ndarray) -> dict:
    """Counts of a binary prediction against the physical outcome, and the agreement rate."""
    p, o = np.asarray(predicted, bool), np.asarray(outcome, bool)
    counts = {"true_pos": int((p & o).sum()), "false_pos": int((p & ~o).sum()),
              "false_neg": int((~p & o).sum()), "true_neg": int((~p & ~o).sum())}
    counts["n"] = int(p.size)
    counts["agreement"] = round(float((p == o).mean()), 4) if p.size else float("nan")
    return counts


def _grasp_features(obj: Polygon2D, g, half: float) -> dict:
    t1, t2 = contact_angles(g.p1, g.n1, g.p2, g.n2)
    d = (g.p2 - g.p1) / g.width
    r = obj.com - g.p1
    arm = abs(float(d[0] * r[1] - d[1] * r[0]))              # com's distance from the closing line
    corner = float(min(np.linalg.norm(obj.vertices - g.p1, axis=1).min(),
                       np.linalg.norm(obj.vertices - g.p2, axis=1).min()))
    return {"cone_margin": float(half - max(t1, t2)), "torque_arm": arm, "corner_distance": corner,
            "gq": float(grasp_quality(g.p1, g.n1, g.p2, g.n2, half, GQ_SIGMA))}


def run_grasps(polygons: list[Polygon2D], mu: float, per_strategy: int, seed: int) -> dict:
    """Per-trial arrays for ``per_strategy`` candidates of each sampler on each polygon."""
    half = friction_half_angle(mu)
    rows: list[dict] = []
    for obj in progress(polygons, desc="grasps"):
        rng = np.random.default_rng([seed, obj.seed])
        for strategy in STRATEGIES:
            grasps = sample_grasps(obj, per_strategy, rng, strategy)
            for g, label in zip(grasps, label_grasps(grasps, mu)):
                out = simulate_grasp(obj, g, mu, seed=int(rng.integers(2**31)))
                rows.append({"polygon": obj.seed, "convex": obj.convex, "strategy": strategy,
                             "predicted": bool(label), "outcome": out.rigid,
                             "max_shift": out.max_shift, "max_turn": out.max_turn,
                             **_grasp_features(obj, g, half)})
    return {k: np.array([r[k] for r in rows]) for k in rows[0]}


def run_places(polygons: list[Polygon2D], seed: int) -> dict:
    """Per-face arrays: Def 2.5 prediction, physics outcome, support margin (m)."""
    rows = []
    for obj in progress(polygons, desc="places"):
        stable = stable_placements(obj.vertices, obj.com)
        for k, face in enumerate(hull_faces(obj.vertices)):
            predicted = bool(any(np.allclose(face.normal, s) for s in stable))
            outcome = simulate_place(obj, face.normal, seed=seed * 1_000_003 + obj.seed * 64 + k)
            rows.append({"polygon": obj.seed, "predicted": predicted, "outcome": outcome,
                         "margin": support_margin(obj.vertices, obj.com, face)})
    return {k: np.array([r[k] for r in rows]) for k in rows[0]}


def explain_grasp_disagreements(t: dict, edge_deg: float = 5.0) -> dict:
    """Shares of disagreeing grasp trials (and of all trials) near the cone edge, at a corner,
    or with a long torque arm."""
    wrong = t["predicted"] != t["outcome"]
    n = int(wrong.sum())
    if n == 0:
        return {"n": 0}
    near_edge = np.abs(t["cone_margin"]) < np.radians(edge_deg)
    corner = t["corner_distance"] < 2 * FINGER_RADIUS
    long_arm = t["torque_arm"] > 0.015
    features = {f"within_{edge_deg:g}deg_of_cone_edge": near_edge,
                "contact_within_2_finger_radii_of_corner": corner,
                "torque_arm_over_1.5cm": long_arm,
                "none_of_these": ~near_edge & ~corner & ~long_arm}
    # share among the disagreements, and among all trials (the base rate to compare with)
    return {"n": n, **{k: {"disagreements": round(float((m & wrong).sum() / n), 3),
                           "all_trials": round(float(m.mean()), 3)} for k, m in features.items()}}


GQ_BINS = (0.0, 0.05, 0.25, 0.5, 0.9, 1.0 + 1e-9)


def gq_ranking(t: dict) -> dict:
    """Physics success by GQ bin, and of the best-GQ candidate on polygons with an antipodal one."""
    bins = {}
    for lo, hi in zip(GQ_BINS[:-1], GQ_BINS[1:]):
        m = (t["gq"] >= lo) & (t["gq"] < hi)
        bins[f"{lo:.2f}-{min(hi, 1.0):.2f}"] = {"n": int(m.sum()),
                                                 "success": round(float(t["outcome"][m].mean()), 3) if m.any() else None}
    best, anti = [], []
    for seed in np.unique(t["polygon"]):
        m = t["polygon"] == seed
        if not (m & t["predicted"]).any():
            continue
        best.append(t["outcome"][m][np.argmax(t["gq"][m])])
        anti.extend(t["outcome"][m & t["predicted"]])
    return {"success_by_gq": bins,
            "top_gq_success": round(float(np.mean(best)), 3) if best else None,
            "any_antipodal_success": round(float(np.mean(anti)), 3) if anti else None}


def summarize(grasps: dict, places: dict, args: argparse.Namespace) -> dict:
    by_strategy = {s: confusion(grasps["predicted"][grasps["strategy"] == s],
                                grasps["outcome"][grasps["strategy"] == s]) for s in STRATEGIES}
    wrong = places["predicted"] != places["outcome"]
    small = np.abs(places["margin"]) < 0.003
    return {
        "command": "python -m pptutor.experiments.grasp2d_agreement" + (" --quick" if args.quick else ""),
        "polygons": {"split": "test", "n": args.n_polygons, "first_seed": 100_000},
        "mu": args.mu, "half_angle_deg": round(float(np.degrees(friction_half_angle(args.mu))), 2),
        "grasps_per_strategy": args.per_strategy, "seed": args.seed,
        "grasp": confusion(grasps["predicted"], grasps["outcome"]),
        "grasp_by_strategy": by_strategy,
        "grasp_disagreements": explain_grasp_disagreements(grasps),
        "gq_ranking": gq_ranking(grasps),
        "place": confusion(places["predicted"], places["outcome"]),
        "place_disagreements": {"n": int(wrong.sum()),
                                "margin_under_3mm": round(float((wrong & small).sum() / max(wrong.sum(), 1)), 3)},
    }


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="12 polygons, for tests")
    ap.add_argument("--n-polygons", type=int, default=None)
    ap.add_argument("--per-strategy", type=int, default=4)
    ap.add_argument("--mu", type=float, default=0.4)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=RESULTS)
    args = ap.parse_args(argv)
    if args.n_polygons is None:
        args.n_polygons = 12 if args.quick else 500
    polygons = polygon_set("test", args.n_polygons)
    grasps = run_grasps(polygons, args.mu, args.per_strategy, args.seed)
    places = run_places(polygons, args.seed)
    summary = summarize(grasps, places, args)
    stem = "grasp2d_agreement" + ("_quick" if args.quick else "")
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / f"{stem}.json").write_text(json.dumps(summary, indent=2) + "\n")
    np.savez_compressed(args.out / f"{stem}.npz",
                        **{f"grasp_{k}": v for k, v in grasps.items()},
                        **{f"place_{k}": v for k, v in places.items()})
    return summary


if __name__ == "__main__":
    print(json.dumps(main(sys.argv[1:]), indent=2))
