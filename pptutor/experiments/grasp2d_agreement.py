"""Geometric prediction vs. physics outcome for 2D grasps and placements, by friction cone.

Chapter 04's headline (Defs 2.2-2.5). On held-out novel polygons (the test
seed range of :mod:`pptutor.objects.polygons2d`), grasp candidates from both
samplers of :mod:`pptutor.grasping.grasp2d` are labelled by the antipodal
condition (Def 2.4) and tried in pymunk (:func:`pptutor.sim.world2d.simulate_grasp`,
Def 2.2) once per friction cone of :data:`CONES`, with the physical friction
coefficient ``mu = tan(half-angle)`` matching the cone of the test. The
headline cone is the dissertation's regrasp cone, 24 degrees
(:data:`pptutor.geometry.antipodal.REGRASP_CONE_HALF_ANGLE`, Sec. 6.3.2 /
6.4.2); the other cones show how the agreement depends on it. Every
convex-hull face is predicted stable or not by Def 2.5 and tried
(:func:`pptutor.sim.world2d.simulate_place`, Def 2.3; no cone involved).

The same candidates and palm-noise seeds are used for every cone, so the
cones are compared on paired trials. The results record the confusion
counts, agreement and the accept-all / always-stable baselines, the
disagreements' features at the headline cone, physics success by GQ bin
(Eq 6.4 with the scale of Fig. 6.4), and per-trial arrays.

Run: ``python -m pptutor.experiments.grasp2d_agreement`` (500 polygons, 4000
grasps x 6 cones; the stored run took about 15 minutes on one core of a busy
2-core machine, its JSON records the wall time) or ``--quick`` (12 polygons,
2 cones; seconds, what the test and chapter 04 run).
Writes ``assets/results/grasp2d_agreement[_quick].json`` and ``.npz``.
"""
from __future__ import annotations

import argparse
import dataclasses
import importlib.metadata
import sys
import time
from pathlib import Path

import numpy as np

from pptutor.checks import positive_int, seed as check_seed
from pptutor.geometry.antipodal import (BOTTLE_CONE_HALF_ANGLE, REGRASP_CONE_HALF_ANGLE, contact_angles,
                                        friction_half_angle, truncated_normal_cdf)
from pptutor.geometry.placement import face_is_stable, hull_faces, support_margin
from pptutor.grasping.grasp2d import STRATEGIES, label_grasps_2d, sample_grasps_2d
from pptutor.objects.polygons2d import TEST_SEEDS, Polygon2D, polygon_set
from pptutor.paths import RESULTS, results_path, save_results
from pptutor.progress import progress
from pptutor.sim.world2d import FINGER_RADIUS, GripperSettings, simulate_grasp, simulate_place

NAME = "grasp2d_agreement"
#: friction-cone half-angles (rad) of the sweep, keyed by the cone's full angle: two narrow ones,
#: the dissertation's two (Sec. 6.3.2 / 6.4.2 and Sec. 5.3.3 fn. 7), the cone of mu = 0.4 that
#: earlier versions of this chapter used, and a wide one
CONES = {"8 deg": float(np.radians(4.0)),
         "16 deg": float(np.radians(8.0)),
         "24 deg (Sec. 6.3.2)": REGRASP_CONE_HALF_ANGLE,
         "30 deg (Sec. 5.3.3 fn. 7)": BOTTLE_CONE_HALF_ANGLE,
         "43.6 deg (mu = 0.4)": float(friction_half_angle(0.4)),
         "60 deg": float(np.radians(30.0))}
#: the cone the chapter's headline numbers use
HEADLINE = "24 deg (Sec. 6.3.2)"
QUICK_CONES = (HEADLINE, "43.6 deg (mu = 0.4)")
#: GQ scale (rad): the sigma = 0.10 of Fig. 6.4
GQ_SIGMA = 0.10
GQ_BINS = (0.0, 0.05, 0.25, 0.5, 0.9, 1.0 + 1e-9)
#: release settings of simulate_place (its defaults), recorded with the results
PLACE_SETTINGS = {"table_mu": 0.5, "angle_noise_deg": 1.0, "drop_height_m": 5e-4, "settle_time_s": 2.0}


def confusion(predicted, outcome) -> dict:
    """Counts of a binary prediction against the physical outcome, the agreement and the baselines.

    ``agree`` = true positives + true negatives (the numerator of ``agreement``);
    ``outcome_true`` is the number of physical successes, i.e. the agreement
    count of the accept-all (always-stable) baseline.
    """
    p, o = np.asarray(predicted, bool), np.asarray(outcome, bool)
    counts = {"true_pos": int((p & o).sum()), "false_pos": int((p & ~o).sum()),
              "false_neg": int((~p & o).sum()), "true_neg": int((~p & ~o).sum())}
    counts["n"] = int(p.size)
    counts["agree"] = counts["true_pos"] + counts["true_neg"]
    counts["outcome_true"] = int(o.sum())
    counts["agreement"] = round(counts["agree"] / p.size, 4) if p.size else None
    counts["accept_all"] = round(counts["outcome_true"] / p.size, 4) if p.size else None
    return counts


def _features(obj: Polygon2D, g) -> dict:
    t1, t2 = contact_angles(g.p1, g.n1, g.p2, g.n2)
    d = (g.p2 - g.p1) / g.width
    r = obj.com - g.p1
    arm = abs(float(d[0] * r[1] - d[1] * r[0]))              # com's distance from the closing line
    corner = float(min(np.linalg.norm(obj.vertices - g.p1, axis=1).min(),
                       np.linalg.norm(obj.vertices - g.p2, axis=1).min()))
    return {"theta1": float(t1), "theta2": float(t2), "torque_arm": arm, "corner_distance": corner}


def run_grasps(polygons: list[Polygon2D], cones: dict[str, float], per_strategy: int, seed: int) -> dict:
    """Per-trial arrays: geometry of each candidate, and per cone its label and pymunk outcome.

    ``predicted``, ``outcome``, ``max_shift`` (m) and ``max_turn`` (rad) have shape
    (len(cones), n_trials); the rest (n_trials,).
    """
    rows: list[dict] = []
    halves = list(cones.values())
    for obj in progress(polygons, desc=f"grasps (seed {seed})"):
        rng = np.random.default_rng([seed, obj.seed])
        for strategy in STRATEGIES:
            grasps = sample_grasps_2d(obj, per_strategy, rng, strategy)
            for g in grasps:
                palm_seed = int(rng.integers(2**31))
                outs = [simulate_grasp(obj, g, float(np.tan(h)), seed=palm_seed) for h in halves]
                rows.append({"polygon": obj.seed, "convex": obj.convex, "strategy": strategy, "seed": seed,
                             "predicted": [bool(label_grasps_2d([g], h)[0]) for h in halves],
                             "outcome": [o.rigid for o in outs], "max_shift": [o.max_shift for o in outs],
                             "max_turn": [o.max_turn for o in outs], **_features(obj, g)})
    out = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    for k in ("predicted", "outcome", "max_shift", "max_turn"):
        out[k] = out[k].T.copy()
    return out


def run_places(polygons: list[Polygon2D], seed: int) -> dict:
    """Per-face arrays: Def 2.5 prediction, physics outcome, support margin (m)."""
    rows = []
    for obj in progress(polygons, desc=f"places (seed {seed})"):
        for k, face in enumerate(hull_faces(obj.vertices)):
            outcome = simulate_place(obj, face.normal, seed=seed * 1_000_003 + obj.seed * 64 + k)
            rows.append({"polygon": obj.seed, "seed": seed, "predicted": face_is_stable(obj.vertices, obj.com, face),
                         "outcome": outcome, "margin": support_margin(obj.vertices, obj.com, face)})
    return {k: np.array([r[k] for r in rows]) for k in rows[0]}


def explain_grasp_disagreements(predicted, outcome, cone_margin, corner_distance, torque_arm,
                                edge_deg: float = 3.0) -> dict:
    """Shares of disagreeing grasp trials (and of all trials) near the cone edge, at a corner,
    or with a long torque arm; ``cone_margin`` is in radians."""
    wrong = np.asarray(predicted) != np.asarray(outcome)
    n = int(wrong.sum())
    near_edge = np.abs(cone_margin) < np.radians(edge_deg)
    corner = corner_distance < 2 * FINGER_RADIUS
    long_arm = torque_arm > 0.015
    features = {f"within_{edge_deg:g}deg_of_cone_edge": near_edge,
                "contact_within_2_finger_radii_of_corner": corner,
                "torque_arm_over_1.5cm": long_arm,
                "none_of_these": ~near_edge & ~corner & ~long_arm}
    # counts among the disagreements, and among all trials (the base rate to compare with)
    return {"n": n, "n_trials": int(wrong.size),
            **{k: {"disagreements": int((m & wrong).sum()), "all_trials": int(m.sum())}
               for k, m in features.items()}}


def gq_values(theta1, theta2, half_angle: float, sigma: float = GQ_SIGMA) -> np.ndarray:
    """Eq 6.4 from stored contact angles (rad): the product of both truncated-normal factors."""
    return truncated_normal_cdf(half_angle, theta1, sigma) * truncated_normal_cdf(half_angle, theta2, sigma)


def gq_ranking(polygon, predicted, outcome, gq) -> dict:
    """Physics successes by GQ bin, and of the best-GQ candidate on polygons with an antipodal one."""
    bins = {}
    for lo, hi in zip(GQ_BINS[:-1], GQ_BINS[1:]):
        m = (gq >= lo) & (gq < hi)
        bins[f"{lo:.2f}-{min(hi, 1.0):.2f}"] = {"n": int(m.sum()), "held": int(outcome[m].sum())}
    best, anti = [], []
    for s in np.unique(polygon):
        m = polygon == s
        if not (m & predicted).any():
            continue
        best.append(bool(outcome[m][np.argmax(gq[m])]))
        anti.extend(outcome[m & predicted].tolist())
    return {"success_by_gq": bins,
            "top_gq": {"n": len(best), "held": int(np.sum(best))},
            "any_antipodal": {"n": len(anti), "held": int(np.sum(anti))}}


def summarize_cone(t: dict, i: int, half: float) -> dict:
    """Everything the chapter reads about cone number ``i`` (half-angle ``half`` rad)."""
    pred, out = t["predicted"][i], t["outcome"][i]
    gq = gq_values(t["theta1"], t["theta2"], half)
    return {"half_angle_deg": round(float(np.degrees(half)), 4), "mu": round(float(np.tan(half)), 4),
            "grasp": confusion(pred, out),
            "grasp_by_strategy": {s: confusion(pred[t["strategy"] == s], out[t["strategy"] == s])
                                  for s in STRATEGIES},
            "gq_ranking": gq_ranking(t["polygon"], pred, out, gq)}


def _concat(parts: list[dict]) -> dict:
    """Pool per-seed trial arrays along the trial axis (the last one)."""
    return {k: np.concatenate([p[k] for p in parts], axis=-1) for k in parts[0]}


def run(quick: bool = False, out: Path | None = RESULTS, seeds=(0,), n_polygons: int | None = None,
        per_strategy: int = 4, cones: tuple[str, ...] | None = None) -> dict:
    """Run the comparison and (unless ``out`` is None) write ``NAME[_quick].json`` and ``.npz`` to ``out``.

    ``seeds``: each seed samples its own candidates and palm noise on the same
    polygons (the trials are pooled). ``cones``: names from :data:`CONES`
    (default: all of them, or :data:`QUICK_CONES` with ``quick``); the first
    500 (quick: 12) test polygons unless ``n_polygons`` says otherwise.
    Returns the summary dict that is written as JSON.
    """
    t_start = time.perf_counter()
    seeds = [check_seed("seeds[i]", s) for s in seeds]
    if not seeds:
        raise ValueError("seeds must hold at least one seed")
    n_polygons = positive_int("n_polygons", (12 if quick else 500) if n_polygons is None else n_polygons)
    per_strategy = positive_int("per_strategy", per_strategy)
    names = list(QUICK_CONES if quick else CONES) if cones is None else list(cones)
    for c in names:
        if c not in CONES:
            raise ValueError(f"cones must be names from CONES ({', '.join(CONES)}), got {c!r}")
    chosen = {c: CONES[c] for c in names}
    polygons = polygon_set("test", n_polygons)
    grasps = _concat([run_grasps(polygons, chosen, per_strategy, s) for s in seeds])
    places = _concat([run_places(polygons, s) for s in seeds])

    by_cone = [{"name": c, **summarize_cone(grasps, i, h)} for i, (c, h) in enumerate(chosen.items())]
    head = names.index(HEADLINE) if HEADLINE in names else 0
    half = list(chosen.values())[head]
    margin = half - np.maximum(grasps["theta1"], grasps["theta2"])
    wrong = places["predicted"] != places["outcome"]
    small = np.abs(places["margin"]) < 0.003
    command = (f"python -m pptutor.experiments.{NAME}" + (" --quick" if quick else "")
               + (" --seeds " + " ".join(map(str, seeds)) if seeds != [0] else "")
               + (f" --n-polygons {n_polygons}" if n_polygons != (12 if quick else 500) else "")
               + (f" --per-strategy {per_strategy}" if per_strategy != 4 else "")
               + (" --cones " + " ".join(repr(c) for c in names) if cones is not None else ""))
    summary = {
        "command": command, "library_version": importlib.metadata.version("pptutor"), "seeds": seeds,
        "settings": {"polygons": {"split": "test", "n": n_polygons, "first_seed": TEST_SEEDS[0]},
                     "grasps_per_strategy_per_seed": per_strategy, "strategies": list(STRATEGIES),
                     "cones": [[c, round(float(np.degrees(h)), 4)] for c, h in chosen.items()],
                     "physics_mu": "tan(half-angle) of the cone under test",
                     "headline_cone": names[head], "gq_sigma_rad": GQ_SIGMA,
                     "gripper": dataclasses.asdict(GripperSettings()), "place": PLACE_SETTINGS},
        "by_cone": by_cone,                      # a list, in the order of settings["cones"]
        "headline": names[head],
        "grasp_disagreements": explain_grasp_disagreements(
            grasps["predicted"][head], grasps["outcome"][head], margin, grasps["corner_distance"],
            grasps["torque_arm"]),
        "place": confusion(places["predicted"], places["outcome"]),
        "place_disagreements": {"n": int(wrong.sum()), "margin_under_3mm": int((wrong & small).sum()),
                                "all_faces_margin_under_3mm": int(small.sum())},
        "wall_seconds": None,
    }
    summary["wall_seconds"] = round(time.perf_counter() - t_start, 1)
    if out is not None:
        stem = NAME + ("_quick" if quick else "")
        save_results(stem, summary, folder=out)
        np.savez_compressed(results_path(stem, ".npz", folder=out),
                            cone_half_angles=np.array(list(chosen.values())),
                            **{f"grasp_{k}": (v.astype(np.float32) if k in ("max_shift", "max_turn") else v)
                               for k, v in grasps.items()},
                            **{f"place_{k}": v for k, v in places.items()})
    return summary


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="12 polygons and 2 cones, for tests")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0])
    ap.add_argument("--n-polygons", type=int, default=None)
    ap.add_argument("--per-strategy", type=int, default=4)
    ap.add_argument("--cones", nargs="+", default=None, help=f"names from {list(CONES)}")
    ap.add_argument("--out", type=Path, default=RESULTS)
    args = ap.parse_args(argv)
    s = run(quick=args.quick, out=args.out, seeds=args.seeds, n_polygons=args.n_polygons,
            per_strategy=args.per_strategy, cones=args.cones)
    for c in s["by_cone"]:
        g = c["grasp"]
        print(f"cone {c['name']:26s} grasps: agreement {g['agreement']:.3f}, accept-all {g['accept_all']:.3f} "
              f"(n={g['n']})")
    p = s["place"]
    print(f"places: agreement {p['agreement']:.3f}, always-stable {p['accept_all']:.3f} (n={p['n']})")
    print(f"whole run {s['wall_seconds']:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
