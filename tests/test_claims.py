"""Prose claims checked against the stored results (design.md, "Numbers in prose").

A chapter's prose restates results: "lookahead HSA reaches the optimal return
of 3", "agrees with physics on 96 % of grasps". Each such sentence is a
:class:`Claim`: a regular expression that must match the chapter's markdown
(so the claim is really made, and its numbers are captured) and a predicate
that re-reads the stored results (``assets/results``) or the notebook's
stored outputs and must hold for the captured text. Editing a sentence so
that it no longer matches the data fails this test; so does deleting the
data behind it. ``test_a_false_claim_fails`` shows the mechanism catching an
edited sentence.

Add a chapter's claims to ``CLAIMS`` in one block per chapter.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Callable

import nbformat
import pytest

from pptutor.paths import CHAPTERS, load_results
from pptutor.stats import wilson_interval


@dataclass(frozen=True)
class Claim:
    """One prose claim: ``pattern`` must match the chapter's markdown; ``holds(match)`` the data."""

    chapter: str                                   # notebook stem, e.g. "03_pegs_on_disks_hsa"
    pattern: str                                   # regex over the joined markdown (whitespace collapsed)
    holds: Callable[[re.Match], bool]              # re-reads stored results / outputs
    why: str                                       # what the sentence says, for the failure message


def markdown_text(chapter: str) -> str:
    """All markdown cells of ``chapters/<chapter>.ipynb``, joined, whitespace collapsed to single spaces."""
    nb = nbformat.read(CHAPTERS / f"{chapter}.ipynb", as_version=4)
    text = " ".join(c.source for c in nb.cells if c.cell_type == "markdown")
    return re.sub(r"\s+", " ", text)


def output_text(chapter: str) -> str:
    """All stored text outputs (streams and text/plain) of a chapter, joined with newlines."""
    nb = nbformat.read(CHAPTERS / f"{chapter}.ipynb", as_version=4)
    parts = []
    for c in nb.cells:
        for o in c.get("outputs", []):
            if o.get("output_type") == "stream":
                parts.append(o.get("text", ""))
            elif "data" in o and "text/plain" in o["data"]:
                parts.append(o["data"]["text/plain"])
    return "\n".join(parts)


def claim_holds(claim: Claim, text: str) -> tuple[bool, str]:
    """(holds, reason) for ``claim`` against the markdown ``text``."""
    m = re.search(claim.pattern, text)
    if m is None:
        return False, f"the sentence is gone from {claim.chapter} (pattern {claim.pattern!r})"
    try:
        ok = bool(claim.holds(m))
    except Exception as exc:  # missing results, wrong keys: the claim is unsupported
        return False, f"could not check {claim.why!r}: {exc!r}"
    return ok, ("" if ok else f"the data does not support {m.group(0)!r} ({claim.why})")


def _pegs_run(variant: str) -> dict:
    return load_results("pegs_tabular")["runs"][variant]


def _grasp() -> dict:
    return load_results("train_grasp_classifier")


def _accuracy(c: dict) -> float:
    return (c["tp"] + c["tn"]) / c["n"]


def _cone(name_start: str) -> dict:
    return next(c for name, c in _grasp()["cones"].items() if name.startswith(name_start))


def _threshold_trade() -> bool:
    """Precision rises and recall falls from threshold 0.5 to 0.95 on the stored test scores."""
    import numpy as np

    from pptutor.paths import results_path
    t = np.load(results_path("train_grasp_classifier_test", ".npz"))
    y, s = t["labels"], t["scores"]
    prec = [float((y & (s > th)).sum() / (s > th).sum()) for th in (0.5, 0.95)]
    rec = [float((y & (s > th)).sum() / y.sum()) for th in (0.5, 0.95)]
    return prec[1] > prec[0] and rec[1] < rec[0]


def _agree2d() -> dict:
    return load_results("grasp2d_agreement")


def _cones2d() -> list[dict]:
    """The 2D grasp experiment's cones, narrowest first."""
    return sorted(_agree2d()["by_cone"], key=lambda c: c["half_angle_deg"])


def _head2d() -> dict:
    return next(c for c in _agree2d()["by_cone"] if c["name"] == _agree2d()["headline"])


def _rate(k: int, n: int) -> float:
    return k / n


def _best_test_cone_deg() -> float:
    """Full angle (deg) of the test cone that agrees best with pymunk at the headline cone (stored trials)."""
    import numpy as np

    from pptutor.paths import results_path
    t = np.load(results_path("grasp2d_agreement", ".npz"))
    worst = np.maximum(t["grasp_theta1"], t["grasp_theta2"])
    i = [c["name"] for c in _agree2d()["by_cone"]].index(_agree2d()["headline"])
    held = t["grasp_outcome"][i]
    cones = np.arange(4, 41, 1.0)
    return 2 * float(cones[int(np.argmax([np.mean((worst <= np.radians(h)) == held) for h in cones]))])


def _out01(pattern: str) -> re.Match:
    m = re.search(pattern, output_text("01_the_problem"))
    if m is None:
        raise ValueError(f"chapter 01's stored outputs lack {pattern!r}")
    return m


def _out02(pattern: str) -> list[tuple[str, ...]]:
    """All matches of ``pattern`` in chapter 02's stored outputs (at least one)."""
    found = re.findall(pattern, output_text("02_mdps_tabular_rl"))
    if not found:
        raise ValueError(f"chapter 02's stored outputs lack {pattern!r}")
    return found


def _ch02_bias() -> dict[str, tuple[float, float, int, int]]:
    """Chapter 02's printed Q(t0, s1, a1) - q* per learner: (mean, sigma, seeds below q*, seeds)."""
    rows = _out02(r"(Q-learning|Sarsa|Monte Carlo|3-step Sarsa)\s+([-+]\d\.\d+) ± (\d\.\d+)\s+(\d+) of (\d+)")
    return {r[0]: (float(r[1]), float(r[2]), int(r[3]), int(r[4])) for r in rows}


def _ch02_sarsa_gap_hidden() -> bool:
    """Sarsa's exact expected shortfall is smaller than its seed spread, and Sarsa and Q-learning are
    within two standard errors of each other on that entry."""
    gap = abs(float(_out02(r"changes it by ([-+]\d\.\d+)")[0]))
    b = _ch02_bias()
    (ms, ss, _, n), (mq, sq, _, _) = b["Sarsa"], b["Q-learning"]
    return gap < ss and abs(ms - mq) < 2 * ((ss ** 2 + sq ** 2) / n) ** 0.5


def _pegs() -> dict:
    return load_results("pegs_tabular")


def _pegs_segments(key: str):
    import numpy as np

    from pptutor.paths import results_path
    return np.load(results_path("pegs_tabular", ".npz"))[key].astype(float)



def _b2c() -> dict:
    return load_results("bottle_to_coaster")


def _out06(pattern: str) -> re.Match:
    m = re.search(pattern, output_text("06_ur5_pick_and_place"))
    if m is None:
        raise ValueError(f"chapter 06's stored outputs lack {pattern!r}")
    return m


def _b2c_pooled_lower() -> float:
    """Lower end of the 95 % Wilson interval of the one-bottle pipeline's task rate, both starts pooled."""
    from pptutor.stats import wilson_interval
    runs = _b2c()["runs"]["geometric"]
    k = sum(runs[s]["summary"]["successes"] for s in ("upright", "lying"))
    n = sum(runs[s]["summary"]["n"] for s in ("upright", "lying"))
    return wilson_interval(k, n)[0]


def _rg(task: str, cost: str) -> dict:
    """Chapter 09's stored regrasp results, summarised again from the per-plan records."""
    from pptutor.experiments.regrasp import summarize
    return summarize(load_results(f"regrasp_{task}_{cost}")["records"])


def _rg_plans(task: str, cost: str) -> list[dict]:
    return [p for e in load_results(f"regrasp_{task}_{cost}")["records"] for p in e["plans"]]


def _rg_wilson(task: str, cost: str) -> tuple[float, float]:
    from pptutor.stats import wilson_interval
    x = _rg(task, cost)["place_execution_success"]
    return wilson_interval(x["k"], x["n"])


def _rg_cpu(task: str) -> dict:
    return {c: _rg(task, c)["planning_cpu_s"]["median"] for c in ("none", "step", "gq")}


def _rg_five(task: str, cost: str) -> float:
    """Fraction of a cell's plans that used all of Alg 6.1's iterations."""
    n_it = load_results(f"regrasp_{task}_{cost}")["settings"]["n_iterations"]
    plans = _rg_plans(task, cost)
    return sum(p["iterations"] == n_it for p in plans) / len(plans)


def _dh() -> dict:
    """Chapter 08's stored greedy summary (python -m pptutor.experiments.deep_hsa --summary)."""
    return load_results("deep_hsa")


def _dh_run(name: str, snapshot: int | None = None) -> dict:
    """A stored deep-HSA training curve, seed 0 (``..._e<snapshot>`` for a --stop-at run)."""
    return load_results(f"deep_hsa_{name}_s0" + (f"_e{snapshot}" if snapshot else ""))


def _dh_configs() -> dict:
    from pptutor.experiments.deep_hsa import SUMMARY_CONFIGS, config
    return {config(**c)["name"]: config(**c) for c in SUMMARY_CONFIGS}


def _dh_bottle_failures() -> dict[str, dict]:
    """Chapter 08's live bottles diagnosis per split: grasp/place counts and failure counts from its output."""
    out = {}
    for m in re.finditer(r"(train|test) bottles: grasps (\d+)/(\d+), places (\d+)/(\d+); failures: (.*)",
                         output_text("08_deep_hsa")):
        fails = {k: int(v) for k, v in re.findall(r"([a-z][a-z -]*?) (\d+)(?:, |$)", m.group(6))}
        out[m.group(1)] = {"grasp": (int(m.group(2)), int(m.group(3))), "place": (int(m.group(4)), int(m.group(5))),
                           "failures": fails}
    return out


def _dh_hand_heights() -> dict:
    """Chapter 08's live first-grasp offsets (counts and median heights, cm) from its output."""
    text = output_text("08_deep_hsa")
    a = re.search(r"first grasps on 30 training scenes: (\d+) held a bottle, (\d+) did not; (\d+) of those", text)
    b = re.search(r"held ([\d.]+) cm \(median\), missed over a bottle ([\d.]+) cm \(median\); level 1's height "
                  r"layers are (\d+) cm apart", text)
    return {"held": int(a.group(1)), "missed": int(a.group(2)), "over": int(a.group(3)), "held_cm": float(b.group(1)),
            "missed_cm": float(b.group(2)), "layer_cm": float(b.group(3))}


def _dh_drop_pairs() -> list[tuple[dict, dict]]:
    """(run with the step-size drop, the same seed without it) for the three pegs L=3 seeds."""
    return [(load_results(f"deep_hsa_pegs_L3_standard_ideal_s{s}"), load_results(f"deep_hsa_lr1e-3_pegs_L3_s{s}"))
            for s in (0, 1, 2)]


def _dh_tried() -> list[tuple[dict, dict, dict]]:
    """(drop alone, drop + memories of 20,000, drop + twice-as-wide networks) records for pegs L=3 seeds 0-2."""
    return [tuple(load_results(n.format(s)) for n in ("deep_hsa_pegs_L3_standard_ideal_s{}", "deep_hsa_grow_pegs_L3_s{}",
                                                      "deep_hsa_w16_pegs_L3_s{}")) for s in (0, 1, 2)]


def _dh_tried_summary() -> dict:
    """Seed means of the greedy tails and of the training return over episodes 10,000-15,000 of :func:`_dh_tried`."""
    import numpy as np
    runs = _dh_tried()
    before = lambda r: float(np.mean(r["return_segments"][10_000 // r["segment"]:15_000 // r["segment"]]))
    return {"drop": np.mean([d["greedy_mean_return"] for d, _, _ in runs]),
            "grow": np.mean([g["greedy_mean_return"] for _, g, _ in runs]),
            "wide": np.mean([w["greedy_mean_return"] for _, _, w in runs]),
            "max_move": max(abs(g["greedy_mean_return"] - d["greedy_mean_return"]) for d, g, _ in runs),
            "d_before": np.mean([before(d) for d, _, _ in runs]), "w_before": np.mean([before(w) for _, _, w in runs])}


def _dh_repeats() -> tuple[tuple[int, int], tuple[int, int]]:
    """Chapter 08's live (failed grasps, repeats of the failed pose) for greedy and for top-10, from its output."""
    text = output_text("08_deep_hsa")
    return tuple(tuple(int(x) for x in re.search(rf"{how}: (\d+) failed grasps, (\d+) of them at the pose that had "
                                                 rf"just failed", text).groups()) for how in ("greedy", "top-10"))


_DH_NAMES = ("pegs_L3_standard_ideal", "pegs_L2_standard_ideal", "pegs_L1_standard_ideal", "pegs_L3_lookahead_ideal",
             "pegs_L3_standard_small", "pegs_L3_standard_large", "bottles_clean", "bottles_clutter", "6dof_blocks")


def _dh_seeds(name: str) -> list[dict]:
    """The stored training records of every seed of configuration ``name`` (its --stop-at run where it has one)."""
    from pptutor.experiments.deep_hsa import CPU_SHORT_RUNS, stored_seeds
    stop = CPU_SHORT_RUNS.get(name)
    return [load_results(f"deep_hsa_{name}_s{s}" + (f"_e{stop}" if stop else ""))
            for s in stored_seeds(_dh_configs()[name], snapshot=stop)]


def _dh_mean_abs(stem: str, key: tuple[int, int]) -> float:
    """Mean |w| of network ``key`` = (holding, level) of the stored pegs L=3 policy ``stem``."""
    import torch
    from pptutor.envs.sme_pegs import pegs_hierarchy
    from pptutor.hsa.deep import DeepHSA
    from pptutor.paths import checkpoint_path
    state = torch.load(checkpoint_path(stem, ".pt"), weights_only=False)
    agent = DeepHSA(pegs_hierarchy(3), widths=tuple(state["widths"]), capacity=1)
    agent.load_state_dict(state["agent"])
    return float(torch.cat([p.detach().abs().flatten() for p in agent.networks[key].parameters()]).mean())


def _dh_wall_at(runs: list[dict], n: int) -> float:
    """Mean over ``runs`` of the wall time (s) after their first ``n`` episodes (interpolated between segments)."""
    import numpy as np
    return float(np.mean([np.interp(n, [0] + [r["segment"] * (k + 1) for k in range(len(r["wall_segments"]))],
                                    [0.0] + r["wall_segments"]) for r in runs]))


_TABLE_6_2_PLACE = {"none": 0.727, "step": 0.777, "gq": 0.856}      # dissertation Table 6.2
_RG_TASKS = ("canonical", "packing", "bottles")
_RG_COSTS = ("none", "step", "gq")


CLAIMS: list[Claim] = [
    # -- 09 regrasp planning -------------------------------------------------------------------
    Claim("09_regrasp_planning", r"The benchmark reaches that only in CPU seconds and only for no cost and the step cost; GQ "
          r"needs\s+more, and in wall-clock seconds, taken while other jobs shared the two cores, every cost is above\s+1 s",
          lambda m: (lambda b: all(b[c]["cpu"] <= 1.0 for c in ("none", "step")) and b["gq"]["cpu"] > 1.0
                     and all(b[c]["wall"] > 1.0 for c in _RG_COSTS))(load_results("regrasp_bench")),
          "bench medians: CPU <= 1 s for none and step, > 1 s for GQ; wall > 1 s for all three"),
    Claim("09_regrasp_planning", r"Three quarters or more of every plan's time goes into\s+building the graph",
          lambda m: all(load_results("regrasp_bench")[c]["graph"] >= 0.75 * load_results("regrasp_bench")[c]["wall"]
                        for c in _RG_COSTS),
          "bench medians: graph building >= 75 % of the wall time for every cost"),
    Claim("09_regrasp_planning", r"A\*\s+itself takes a few hundredths of a second at most",
          lambda m: all(load_results("regrasp_bench")[c]["search"] <= 0.05 for c in _RG_COSTS),
          "bench medians: search <= 0.05 s for every cost"),
    Claim("09_regrasp_planning", r"The step cost gives the\s+shortest plans on the canonical and the packing task",
          lambda m: all(_rg(t, "step")["plan_length"]["mean"] <= min(_rg(t, c)["plan_length"]["mean"] for c in ("none", "gq"))
                        for t in ("canonical", "packing")),
          "mean plan length is lowest with the step cost on the canonical and packing tasks"),
    Claim("09_regrasp_planning", r"Measured in median CPU seconds per plan, no cost plans\s+fastest on those two tasks",
          lambda m: all(_rg_cpu(t)["none"] < min(_rg_cpu(t)["step"], _rg_cpu(t)["gq"]) for t in ("canonical", "packing")),
          "median CPU planning time: no cost lowest on canonical and packing"),
    Claim("09_regrasp_planning", r"on bottles no cost and the step cost are equally fast",
          lambda m: abs(_rg_cpu("bottles")["none"] - _rg_cpu("bottles")["step"]) <= 0.05,
          "bottles: median CPU planning times of no cost and step cost within 0.05 s"),
    Claim("09_regrasp_planning", r"GQ plans slowest on all three tasks",
          lambda m: all(_rg_cpu(t)["gq"] > max(_rg_cpu(t)["none"], _rg_cpu(t)["step"]) for t in _RG_TASKS),
          "median CPU planning time: GQ highest on every task"),
    Claim("09_regrasp_planning", r"in most\s+canonical scenes GQ samples all five iterations, while no cost and the step "
          r"cost mostly stop\s+earlier",
          lambda m: load_results("regrasp_canonical_gq")["settings"]["n_iterations"] == 5
          and _rg_five("canonical", "gq") >= 0.75 and max(_rg_five("canonical", c) for c in ("none", "step")) < 0.5,
          "canonical: >= 75 % of GQ plans used all 5 iterations, < 50 % for no cost and step cost"),
    Claim("09_regrasp_planning", r"about a fifth of its canonical plans go\s+through a temporary place",
          lambda m: 0.15 <= _rg("canonical", "none")["regrasp_fraction"] <= 0.25,
          "15-25 % of no cost's canonical plans contain a regrasp"),
    Claim("09_regrasp_planning", r"one of them can\s+nearly always be moved in a single pick-and-place",
          lambda m: _rg("canonical", "step")["regrasp_fraction"] <= 0.05,
          "at most 5 % of the step cost's canonical plans contain a regrasp"),
    Claim("09_regrasp_planning", r"On the canonical task, place execution success is higher than the\s+dissertation's in "
          r"every column",
          lambda m: all(_rg("canonical", c)["place_execution_success"]["rate"] > v for c, v in _TABLE_6_2_PLACE.items()),
          "our canonical place execution success exceeds Table 6.2's for none, step and GQ"),
    Claim("09_regrasp_planning", r"for no cost and the step cost even the lower end of our 95 %\s+interval lies above its "
          r"value, while GQ's interval contains it",
          lambda m: all(_rg_wilson("canonical", c)[0] > _TABLE_6_2_PLACE[c] for c in ("none", "step"))
          and _rg_wilson("canonical", "gq")[0] <= _TABLE_6_2_PLACE["gq"] <= _rg_wilson("canonical", "gq")[1],
          "Wilson lower bounds above Table 6.2 for none/step; GQ's interval contains 0.856"),
    Claim("09_regrasp_planning", r"reports 0\.929 for\s+packing \(Table 6\.1\) and 0\.970 for bottles \(Table C\.2\); the 95 % "
          r"interval of our step-cost\s+packing rate contains the first, and those of our bottle rates contain the second",
          lambda m: _rg_wilson("packing", "step")[0] <= 0.929 <= _rg_wilson("packing", "step")[1]
          and all(_rg_wilson("bottles", c)[0] <= 0.970 <= _rg_wilson("bottles", c)[1] for c in ("none", "step", "gq")),
          "packing/step's interval contains 0.929; every bottles interval contains 0.970"),
    Claim("09_regrasp_planning", r"GQ is nowhere\s+better than the step cost here",
          lambda m: all(_rg(t, "gq")["place_execution_success"]["rate"] <= _rg(t, "step")["place_execution_success"]["rate"]
                        for t in _RG_TASKS),
          "GQ's place execution success is at most the step cost's on every task"),
    Claim("09_regrasp_planning", r"GQ plans only a few times slower than no cost, where Table 6.2 has\s+it 25 times slower",
          lambda m: 2.0 <= _rg_cpu("canonical")["gq"] / _rg_cpu("canonical")["none"] <= 5.0 and round(62.19 / 2.462) == 25,
          "canonical: GQ's median CPU planning time is 2-5x no cost's; Table 6.2's ratio is 25"),
    Claim("09_regrasp_planning", r"our sampling budget per iteration and our number of iterations are\s+far smaller",
          lambda m: all(load_results(f"regrasp_{t}_{c}")["settings"]["n_grasps"] <= 500 / 4
                        and load_results(f"regrasp_{t}_{c}")["settings"]["n_iterations"] <= 20 / 2
                        for t in _RG_TASKS for c in ("none", "step", "gq")),
          "every cell sampled at most 125 grasps per iteration (500 in the original) and at most 10 iterations (20)"),
    Claim("09_regrasp_planning", r"Our temporary places held still in every cell but one \(packing with the step cost,\s+"
          r"where one of four moved\)",
          lambda m: all((x["k"], x["n"]) == (3, 4) if (t, c) == ("packing", "step") else x["k"] == x["n"]
                        for t in _RG_TASKS for c in ("none", "step", "gq")
                        for x in [_rg(t, c)["temporary_place_stable"]]),
          "temporary place stable k == n in every cell except packing/step (3 of 4)"),
    Claim("09_regrasp_planning", r"a consistent heuristic makes A\* find it with fewer expansions",
          lambda m: load_results("regrasp_bench")["a_star_expanded"] < load_results("regrasp_bench")["ucs_expanded"],
          "on the benchmark's graphs A* expanded fewer states than uniform-cost search"),
    Claim("09_regrasp_planning", r"happens while building the graph; searching it is cheap",
          lambda m: all(_rg("canonical", c)["search_time_s"]["median"] <= 0.1 * _rg("canonical", c)["graph_time_s"]["median"]
                        for c in ("none", "step", "gq")),
          "canonical: median search time at most a tenth of the median graph-building time, every cost"),
    Claim("09_regrasp_planning", r"The flipped block above finds its\s+first plan only in the last iteration",
          lambda m: re.search(r"none: plan length m = \d+, iterations 5/5, J = 0\.000", output_text("09_regrasp_planning"))
          is not None,
          "no cost (which stops at its first plan) used all 5 iterations on the flipped block"),
    Claim("09_regrasp_planning", r"With no cost and the step cost, the first object with a one-pick plan ends the whole "
          r"scene: the objects after it are never sampled\s+\(0 iterations\)\. GQ's bound is harder to reach, so it "
          r"samples\s+every object, most of them for all five iterations",
          lambda m: all(re.search(rf"{c}\s*: object \S+, m = 2; iterations per object \[(\d), (\d), 0, 0, 0\], "
                                  r"plans found \[False, True, False, False, False\]", output_text("09_regrasp_planning"))
                        for c in ("none", "step"))
          and (lambda it: it is not None and all(int(x) > 0 for x in it.groups())
               and sum(x == "5" for x in it.groups()) >= 3)(
              re.search(r"gq\s*: object \S+, m = \d+; iterations per object \[(\d), (\d), (\d), (\d), (\d)\]",
                        output_text("09_regrasp_planning"))),
          "scene output: none/step stop after the second object's one-pick plan; GQ samples all five objects, >= 3 fully"),
    Claim("09_regrasp_planning", r"60, 5 and 15: see `n` in the tables above",
          lambda m: [len(load_results(f"regrasp_{t}_{c}")["seeds"]) for t in _RG_TASKS for c in ("none", "step", "gq")]
          == [60] * 3 + [5] * 3 + [15] * 3,
          "episodes per cost: canonical 60, packing 5, bottles 15"),

    # -- 06 the UR5 and a physical pick-and-place -----------------------------------------------
    Claim("06_ur5_pick_and_place",
          r"on noisy visible normals it is much stricter, as the check below shows",
          lambda m: bool(_out06(r"fn\. 7's 30-degree cone \(15 deg half-angle\) keeps fewer than three quarters "
                                r"of them: True")),
          "the printed check: the 30-degree cone keeps under 3/4 of the candidates the pads' cone keeps"),
    Claim("06_ur5_pick_and_place",
          r"runs the pipeline on seeds 0–49 for each start\s+condition and grasp source, and the agent on 30 "
          r"two-bottle scenes",
          lambda m: _b2c()["seeds"] == list(range(50))
          and all(_b2c()["runs"][g][s]["summary"]["n"] == 50 for g in ("geometric", "gpd") for s in ("upright", "lying"))
          and all(len(p["episodes"]) == 30 for p in _b2c()["two_bottles"].values()),
          "50 seeds per start and grasp source, 30 episodes per two-bottle setting"),
    Claim("06_ur5_pick_and_place",
          r"the shape-primitives baseline of\s+Table 4\.1 .* which did far worse there",
          lambda m: _b2c_pooled_lower() > 0.43 + 0.2,
          "our pooled one-bottle task rate is more than 0.2 above Table 4.1's 0.43 even at its Wilson lower end"),
    Claim("06_ur5_pick_and_place",
          r"in the two-bottle scenes the most frequent one is a place the arm\s+controller could not reach",
          lambda m: (lambda c: max(c, key=c.get) == "no reachable place")(
              {k: sum(p["summary"]["failures"].get(k, 0) for p in _b2c()["two_bottles"].values())
               for k in set().union(*(p["summary"]["failures"] for p in _b2c()["two_bottles"].values())) - {"t > t_max"}}),
          "summed over both two-bottle settings, 'no reachable place' is the most frequent cause besides running out of steps"),
    Claim("06_ur5_pick_and_place",
          r"lying bottles often get no usable candidate at all",
          lambda m: _b2c()["runs"]["gpd"]["lying"]["summary"]["failures"].get("no grasp candidates", 0) >= 10,
          "at least 10 of the 50 lying GPD episodes end with no grasp candidates"),
    # -- 02 MDPs and tabular RL ---------------------------------------------------------------
    Claim("02_mdps_tabular_rl",
          r"Every learner ends with the optimal greedy policy on every seed",
          lambda m: (lambda rows: len(rows) == 4 and all(k == n for k, n in rows))(
              _out02(r"(?m)^(?:Q-learning|Sarsa|Monte Carlo|3-step Sarsa)\s+\d\.\d+ ± \d\.\d+\s+(\d+) of (\d+)$")),
          "the printed count of seeds whose greedy(Q) is optimal is n of n for all four learners"),
    Claim("02_mdps_tabular_rl",
          r"\*\*Monte Carlo\*\*: it sits below \$q\^\*\$ on every seed, by more than \$\\epsilon = 0\.1\$ alone",
          lambda m: (lambda b, gap: b[2] == b[3] and b[0] + b[1] < -abs(gap))(
              _ch02_bias()["Monte Carlo"], float(_out02(r"changes it by ([-+]\d\.\d+)")[0])),
          "Monte Carlo's Q(t0, s1, a1) is below q* on every seed, by more than the exact epsilon=0.1 shortfall"),
    Claim("02_mdps_tabular_rl",
          r"far smaller than the spread that the step size leaves from seed to seed, so 20 seeds cannot tell Sarsa",
          lambda m: _ch02_sarsa_gap_hidden(),
          "Sarsa's exact expected shortfall < its seed sigma, and Sarsa vs Q-learning within 2 standard errors"),
    Claim("02_mdps_tabular_rl",
          r"detour stops paying once \$1\.5 \+ 0\.9\\gamma < 2\$, i\.e\. below \$\\gamma = 5/9",
          lambda m: _out02(r"a2 beats a1 from gamma = (\d\.\d+)")[0] == "0.56",
          "the printed crossing of q*(s2, a1) and q*(s2, a2) in gamma is 5/9 to two digits"),
    Claim("02_mdps_tabular_rl",
          r"so it catches up slowly and varies most across seeds",
          lambda m: (lambda rows: rows["Monte Carlo"] == max(rows.values()))(
              {r[0]: float(r[1]) for r in _out02(r"(?m)^(\S+(?: \S+)?)\s+episodes 1-50: .*episodes 251-300:\s+"
                                                 r"-?\d+\.\d ±\s+(\d+\.\d)")}),
          "Monte Carlo has the largest seed sigma over episodes 251-300 in the maze"),
    Claim("02_mdps_tabular_rl",
          r"here 4-step Sarsa is no better than Sarsa",
          lambda m: (lambda rows: rows["4-step Sarsa"] <= rows["Sarsa"])(
              {r[0]: float(r[1]) for r in _out02(r"(?m)^(\S+(?: \S+)?)\s+episodes 1-50: .*episodes 251-300:\s+"
                                                 r"(-?\d+\.\d)")}),
          "4-step Sarsa's mean return over episodes 251-300 is not above Sarsa's"),
    Claim("02_mdps_tabular_rl",
          r"By the end the one-step methods need one or two steps more per episode than the optimum \(about \$-9\$\)",
          lambda m: (lambda rows, best: all(0.5 <= best - rows[k] <= 2.5 for k in ("Q-learning", "Sarsa"))
                     and round(best) == -9)(
              {r[0]: float(r[1]) for r in _out02(r"(?m)^(\S+(?: \S+)?)\s+episodes 1-50: .*episodes 251-300:\s+"
                                                 r"(-?\d+\.\d)")},
              float(_out02(r"optimum (-\d+\.\d)\)")[0])),
          "Q-learning and Sarsa end 0.5-2.5 below the maze optimum, which rounds to -9"),
    Claim("02_mdps_tabular_rl",
          r"\$\\epsilon=0\$ does slightly better than\s*\$\\epsilon=0\.05\$ only by luck",
          lambda m: (lambda g: g["0.00"] > g["0.05"])(
              {r[0]: float(r[1]) for r in _out02(r"epsilon (\d\.\d\d): training .* greedy afterwards\s+(\d+\.\d+)")}),
          "the greedy return after training is higher at epsilon 0 than at 0.05"),
    # -- 03 pegs on disks ---------------------------------------------------------------------
    Claim("03_pegs_on_disks_hsa",
          r"Lookahead and deictic HSA reach the optimal return of 3 on every seed",
          lambda m: all(x == 3.0 for v in ("lookahead", "deictic") for x in _pegs_run(v)["final_per_seed"]),
          "every seed's last 1,000 episodes average 3 for lookahead and deictic (m=16, n=3)"),
    Claim("03_pegs_on_disks_hsa",
          r"Standard HSA gets close but, on every seed, stays below it within its budget, and its curve is still rising",
          lambda m: (all(2.85 < x < 3.0 for x in _pegs_run("standard")["final_per_seed"])
                     and _pegs_segments("standard_segments").mean(0)[275:].mean()
                     > _pegs_segments("standard_segments").mean(0)[250:275].mean()),
          "standard's per-seed finals lie in (2.85, 3) and its last 25k episodes beat the 25k before"),
    Claim("03_pegs_on_disks_hsa",
          r"After 30,000 episodes neither agent has finished learning \(the long runs below rise well beyond these",
          lambda m: all(_pegs_segments(f"small_{v}_segments").mean(0)[300:].mean()
                        > _pegs_segments(f"small_{v}_segments").mean(0)[25:30].mean() + 0.1
                        for v in ("standard", "faulty")),
          "m=8, n=2: both sensors' episodes 300k-400k beat episodes 25k-30k by more than 0.1"),
    Claim("03_pegs_on_disks_hsa",
          r"Standard HSA gets to within a few thousandths of the optimum\. The faulty agent gains only a little over the\s*"
          r"last 200,000 episodes",
          lambda m: (2 - _pegs()["small_runs"]["standard"]["final_mean"] < 0.01
                     and 0 <= _pegs_segments("small_faulty_segments").mean(0)[300:].mean()
                     - _pegs_segments("small_faulty_segments").mean(0)[200:300].mean() < 0.03),
          "m=8, n=2: standard ends within 0.01 of 2; faulty gains less than 0.03 from 200k-300k to 300k-400k"),
    Claim("03_pegs_on_disks_hsa",
          r"stays clearly below the standard one on every seed",
          lambda m: max(_pegs()["small_runs"]["faulty"]["final_per_seed"])
          < min(_pegs()["small_runs"]["standard"]["final_per_seed"]) - 0.05,
          "m=8, n=2 after 400k episodes: the best faulty seed is 0.05 below the worst standard seed"),
    Claim("03_pegs_on_disks_hsa",
          r"at \$n = 2\$ the faulty sensor costs nothing in principle: the best return over its observations is the\s*"
          r"optimum itself \(exactly, at \$m = 4\$; on every sampled layout at \$m = 8\$\)",
          lambda m: any(r["m"] == 4 and r["variant"] == "faulty" and r["layouts"] == "all" and r["reaches_optimum"]
                        and r["n_layouts"] == 3_812_256 for r in _pegs()["two_peg_policy"])
          and any(r["m"] == 8 and r["variant"] == "faulty" and r["reaches_optimum"] for r in _pegs()["two_peg_policy"]),
          "the two-peg policy earns 2 on all 3,812,256 layouts of m=4 and on the stored sample of m=8 (faulty)"),
    Claim("03_pegs_on_disks_hsa",
          r"The faulty sensor stays far below, as in the dissertation; at this size its curve is still climbing too",
          lambda m: (max(_pegs_run("faulty")["final_per_seed"]) < min(_pegs_run("standard")["final_per_seed"]) - 0.5
                     and _pegs_segments("faulty_segments").mean(0)[275:].mean()
                     > _pegs_segments("faulty_segments").mean(0)[250:275].mean()),
          "m=16: every faulty seed is 0.5 below every standard seed, and the faulty curve still rises"),
    Claim("03_pegs_on_disks_hsa",
          r"the agent below stores well under a million values",
          lambda m: _pegs_run("standard")["n_values"] < 1_000_000,
          "the full-size standard table holds fewer than 10^6 values"),
    # -- 08 deep HSA ---------------------------------------------------------------------------
    Claim("08_deep_hsa", r"three seeds of the three-level\s+standard run \(([\d,]+) episodes each;",
          lambda m: [r["seed"] for r in _dh_seeds("pegs_L3_standard_ideal")] == [0, 1, 2]
          and all(r["training"]["episodes"] == int(m.group(1).replace(",", "")) for r in _dh_seeds("pegs_L3_standard_ideal")),
          "seeds 0, 1, 2 of L=3 standard ideal are stored, each trained that many episodes"),
    Claim("08_deep_hsa", r"(\d+) to (\d+) minutes of wall time per seed, depending on what else shared the\s+two cores",
          lambda m: (lambda w: round(min(w) / 60) == int(m.group(1)) and round(max(w) / 60) == int(m.group(2)))(
              [r["wall_seconds"] for r in _dh_seeds("pegs_L3_standard_ideal")]),
          "the fastest and slowest L=3 seed's wall time in minutes"),
    Claim("08_deep_hsa", r"Bottles on coasters \(with and without clutter\) and the 6-DoF block task were trained with one "
          r"seed each, for ([\d,]+) and ([\d,]+) episodes",
          lambda m: all(len(_dh_seeds(n)) == 1 for n in ("bottles_clean", "bottles_clutter", "6dof_blocks"))
          and all(r["training"]["episodes"] == int(m.group(1).replace(",", "")) for r in _dh_seeds("bottles_clean") + _dh_seeds("bottles_clutter"))
          and _dh_seeds("6dof_blocks")[0]["training"]["episodes"] == int(m.group(2).replace(",", "")),
          "one seed each; bottles and 6-DoF schedules as stated"),
    Claim("08_deep_hsa", r"One overt stage of a stored \$L = 3\$ policy \(training seed 0, ([\d,]+) episodes\)",
          lambda m: _dh_run("pegs_L3_standard_ideal")["training"]["episodes"] == int(m.group(1).replace(",", ""))
          and _dh_run("pegs_L3_standard_ideal")["seed"] == 0,
          "the stored L=3 run of seed 0 trained that many episodes"),
    Claim("08_deep_hsa", r"Level 1 picks a (\d+) cm cell of the workspace, level 2 a ([\d.]+) cm cell inside it, "
          r"level 3 the final position at ([\d.]+) mm spacing",
          lambda m: (lambda h: [round(100 * lv.d[0] / 4, 4) for lv in h.grasp]
                     == [float(m.group(1)), float(m.group(2)), 0.5625] and abs(float(m.group(3)) - 5.625) < 0.05)(
              __import__("pptutor.envs.sme_pegs", fromlist=["pegs_hierarchy"]).pegs_hierarchy(3)),
          "the levels' sample spacings are 9, 2.25 and 0.5625 cm"),
    Claim("08_deep_hsa", r"Every fourfold refinement multiplies the flat count by 64 and adds 64 to HSA's",
          lambda m: (lambda P: all(
              P.flat_samples([0.36] * 3, p / 4) == 64 * P.flat_samples([0.36] * 3, p)
              and P.hsa_parameters([0.36] * 3, p / 4, 4).outputs_per_stage
              == P.hsa_parameters([0.36] * 3, p, 4).outputs_per_stage + 64
              for p in (0.0225, 0.005625, 0.00140625)))(
              __import__("pptutor.hsa.parameters", fromlist=["flat_samples"])),
          "from 22.5 mm to 0.35 mm each step multiplies the flat count by 64 and adds one level of 64"),
    Claim("08_deep_hsa", r"\$4\^3\$ outputs per level\s+for \$L = 3\$; \$4\^3\$ and \$4\^6\$ for \$L = 2\$; \$4\^9\$ for "
          r"\$L = 1\$, flat DQN, on 64 × 64 images",
          lambda m: (lambda H: H(3).n_outputs() == 3 * 4 ** 3 and H(2).n_outputs() == 4 ** 3 + 4 ** 6
                     and H(1).n_outputs() == 4 ** 9 and H(1).n_px == 64)(
              __import__("pptutor.envs.sme_pegs", fromlist=["pegs_hierarchy"]).pegs_hierarchy),
          "the three hierarchies' output counts and the flat image size"),
    # weight decay
    Claim("08_deep_hsa", r"With the penalty, seed 0 learned \(its last 500 training episodes, greedy, averaged ([\d.]+)\)",
          lambda m: (lambda r: r["weight_decay"] == 1e-4 and r["training"]["greedy"] == 500
                     and f"{r['greedy_mean_return']:.2f}" == m.group(1))(load_results("deep_hsa_wd1e-4_pegs_L3_s0")),
          "the held-back seed-0 run used 1e-4 and its 500 greedy episodes averaged that"),
    Claim("08_deep_hsa", r"seed 1 never\s+averaged more than ([\d.]+) over any 100 of its ([\d,]+) episodes",
          lambda m: (lambda r: r["weight_decay"] == 1e-4 and r["segment"] == 100 and r["seed"] == 1
                     and max(r["return_segments"]) <= float(m.group(1))
                     and r["training"]["episodes"] == int(m.group(2).replace(",", "")))(
              load_results("deep_hsa_wd1e-4_pegs_L3_s1")),
          "every 100-episode segment of the held-back seed-1 run is at most that"),
    Claim("08_deep_hsa", r"its level-1 grasp network ended with weights\s+over a thousand times smaller than seed 0's",
          lambda m: _dh_mean_abs("deep_hsa_wd1e-4_pegs_L3_s1", (0, 0)) < 1e-3 * _dh_mean_abs("deep_hsa_wd1e-4_pegs_L3_s0", (0, 0)),
          "mean |w| of the level-1 grasp network: seed 1 below a thousandth of seed 0's"),
    Claim("08_deep_hsa", r"Without the penalty the same seed, on the same scenes, learned like\s+the others",
          lambda m: (lambda rs: rs[1]["seed"] == 1 and all(r["weight_decay"] == 0.0 for r in rs)
                     and abs(rs[1]["greedy_mean_return"] - (rs[0]["greedy_mean_return"] + rs[2]["greedy_mean_return"]) / 2) < 0.3)(
              [load_results(f"deep_hsa_lr1e-3_pegs_L3_s{s}") for s in (0, 1, 2)]),
          "seed 1 without weight decay (and without the step-size drop) ends within 0.3 of the other seeds' mean"),
    Claim("08_deep_hsa", r"every policy below was\s+trained without one",
          lambda m: all(r.get("weight_decay") == 0.0 for name in _DH_NAMES for r in _dh_seeds(name)),
          "every stored run of every summarised configuration records weight_decay 0"),
    # bottles
    Claim("08_deep_hsa", r"On held-out bottles both greedy policies grasp in about one attempt in six and almost never\s+"
          r"place: (\d+) of (\d+) places without clutter",
          lambda m: all(0.13 <= _dh()["results"][k]["grasp_success"] <= 0.2 for k in ("bottles_clean", "bottles_clutter"))
          and (_dh()["results"]["bottles_clean"]["place_k"], _dh()["results"]["bottles_clean"]["place_n"])
          == (int(m.group(1)), int(m.group(2))),
          "greedy grasp rates in [0.13, 0.20]; the clean policy's place counts"),
    Claim("08_deep_hsa", r"Top-10 sampling raises the grasp rate a little",
          lambda m: all(0 < _dh()["results"][f"{k}@top10"]["grasp_success"] - _dh()["results"][k]["grasp_success"] < 0.1
                        for k in ("bottles_clean", "bottles_clutter")),
          "top-10 grasp rate above greedy's by less than 0.1, both policies"),
    Claim("08_deep_hsa", r"in clutter both policies place at most ([\d.]+) bottles per episode",
          lambda m: all(_dh()["results"][k]["objects_placed_mean"] <= float(m.group(1))
                        for k in ("bottles_clean@clutter", "bottles_clutter")),
          "bottles placed per episode in clutter, both policies"),
    Claim("08_deep_hsa", r"On the bottles it was trained on, the policy fails as it does on new ones: most grasps close the hand "
          r"on nothing",
          lambda m: (lambda f: set(f) == {"train", "test"} and all(
              max(v["failures"], key=v["failures"].get) == "no object in the hand"
              and v["failures"]["no object in the hand"] > v["grasp"][1] / 2 for v in f.values())
              and abs(f["train"]["grasp"][0] / f["train"]["grasp"][1] - f["test"]["grasp"][0] / f["test"]["grasp"][1]) < 0.1)(
              _dh_bottle_failures()),
          "both splits: 'no object in the hand' is the commonest failure and over half the grasps; grasp rates within 0.1"),
    Claim("08_deep_hsa", r"the few places tilt the bottle or miss a free coaster about equally often",
          lambda m: (lambda f: (lambda t, c: 1 / 3 <= t / (t + c) <= 2 / 3)(
              sum(v["failures"].get("bottle tilted", 0) for v in f.values()),
              sum(v["failures"].get("not upright on a free coaster", 0) for v in f.values()))
              and all(v["place"][0] <= 0.1 * v["place"][1] for v in f.values()))(_dh_bottle_failures()),
          "tilted vs off-coaster place failures, both splits summed: each a third to two thirds; places at most 10 %"),
    Claim("08_deep_hsa", r"Most empty grasps come down over a bottle and stop several centimetres too high: about one of "
          r"level 1's height\s+layers",
          lambda m: (lambda h: h["over"] > h["missed"] / 2 and 0.7 * h["layer_cm"] <= h["missed_cm"] <= 1.4 * h["layer_cm"]
                     and h["held_cm"] < 0.5 * h["missed_cm"] and h["held"] + h["missed"] == 30)(_dh_hand_heights()),
          "most misses within 1 cm of a bottle in x-y; their median height 0.7-1.4 layers; held grasps' under half that"),
    Claim("08_deep_hsa", r"The finer levels, whose ranges together span one layer, cannot undo that first choice",
          lambda m: (lambda g: abs(g[1].d[2] - g[0].spacing[2]) < 1e-9 and g[2].d[2] <= g[1].spacing[2] + 1e-9)(
              __import__("pptutor.envs.sme_bottles", fromlist=["bottles_hierarchy"]).bottles_hierarchy().grasp),
          "level 2's height range equals level 1's layer spacing, level 3's lies within one of level 2's"),
    Claim("08_deep_hsa", r"Both training curves\s+flattened near 0\.6 after about 5,000 episodes",
          lambda m: all((lambda s: 0.5 <= sum(s[50:]) / len(s[50:]) <= 0.7
                         and abs(sum(s[50:65]) / 15 - sum(s[65:80]) / 15) < 0.1)(r["return_segments"])
                        and r["segment"] == 100 for r in _dh_seeds("bottles_clean") + _dh_seeds("bottles_clutter")),
          "segments after episode 5,000 average 0.5-0.7, and their halves differ by less than 0.1"),
    Claim("08_deep_hsa", r"On the arm the weak bottles policy does worse still: (\d+) of (\d+) grasps lifted a bottle, (\d+) "
          r"places were tried and\s+none stood, and no episode placed both bottles",
          lambda m: (lambda b: (b["grasp_k"], b["grasp_n"], b["place_n"]) == tuple(int(g) for g in m.groups())
                     and b["place_k"] == 0 and b["task_k"] == 0)(load_results("deep_hsa_physics")["results"]["bottles"]),
          "the stored UR5 bottles counts"),
    Claim("08_deep_hsa", r"Most\s+attempts ended with nothing lifted between the fingers, and (\d+) times none of the ten "
          r"best place poses\s+was reachable",
          lambda m: (lambda b, f: max(f, key=f.get) == "grasp failed" and f["no reachable place"] == int(m.group(1))
                     and load_results("deep_hsa_physics")["top_n"] == 10)(
              load_results("deep_hsa_physics")["results"]["bottles"], load_results("deep_hsa_physics")["results"]["bottles"]["failures"]),
          "'grasp failed' is the commonest cause; the count of unreachable places; top-10"),
    Claim("08_deep_hsa", r"the same command also runs the upright-pegs policy, which\s+did learn, on its UR5 task, and there "
          r"most places succeed",
          lambda m: (lambda p: wilson_interval(p["place_k"], p["place_n"])[0] > 0.5)(
              load_results("deep_hsa_physics")["results"]["pegs"]),
          "pegs on the UR5: the place-success interval lies above 0.5"),
    # pegs results
    Claim("08_deep_hsa", r"All learners see the same \$\\epsilon\$ schedule \(1 falling to ([\d.]+) over the first "
          r"(\d+) episodes\)",
          lambda m: all(r["training"]["eps_min"] == float(m.group(1)) and r["training"]["explore"] == int(m.group(2))
                        for name in _DH_NAMES if name.startswith("pegs") for r in _dh_seeds(name)),
          "every stored pegs run used that exploration schedule"),
    Claim("08_deep_hsa", r"The greedy evaluations below \((\d+) fresh scenes per policy",
          lambda m: _dh()["eval_episodes"] == int(m.group(1))
          and all(r["n"] == int(m.group(1)) * len(r["policies"]) for r in _dh()["results"].values()),
          "every summary entry ran that many held-out episodes per policy"),
    Claim("08_deep_hsa", r"The three full runs end close together, at a greedy return of ([\d.]+) ± ([\d.]+) of 4, short "
          r"of Table 5\.3's 3\.91 ± 0\.01 and of the 3\.8 this book aimed for",
          lambda m: (lambda r: len(r["policies"]) == 3 and f"{r['mean_return']:.2f}" == m.group(1)
                     and f"{r['return_mean_std'][1]:.2f}" == m.group(2) and r["return_interval"][1] < 3.8)(
              _dh()["results"]["pegs_L3_standard_ideal"]),
          "mean and sigma over the three seeds as stated; the 95 % interval of the return ends below 3.8"),
    Claim("08_deep_hsa", r"Switching\s+exploration off for the last 1,000 episodes lifts the training curves by about 0\.3",
          lambda m: (lambda d: 0.15 <= sum(d) / len(d) <= 0.45)(
              [sum(r["return_segments"][190:]) / 10 - sum(r["return_segments"][170:190]) / 20
               for r in _dh_seeds("pegs_L3_standard_ideal")]),
          "the greedy 1,000 average 0.15-0.45 above the 2,000 before, mean over seeds"),
    Claim("08_deep_hsa", r"At 3,000 episodes two levels and three earn about the same greedy return",
          lambda m: abs(_dh()["results"]["pegs_L2_standard_ideal"]["mean_return"]
                        - _dh()["results"]["pegs_L3_standard_ideal@e3000"]["mean_return"]) < 0.3,
          "L=2 and L=3 at 3,000 episodes differ by less than 0.3 in greedy return"),
    Claim("08_deep_hsa", r"the two-level policies grasp more often and place less often",
          lambda m: (lambda W, a, b: W(a["grasp_k"], a["grasp_n"])[0] > W(b["grasp_k"], b["grasp_n"])[1]
                     and W(a["place_k"], a["place_n"])[1] < W(b["place_k"], b["place_n"])[0])(
              wilson_interval, _dh()["results"]["pegs_L2_standard_ideal"], _dh()["results"]["pegs_L3_standard_ideal@e3000"]),
          "L=2's grasp interval lies above L=3's and its place interval below, at 3,000 episodes"),
    Claim("08_deep_hsa", r"Lookahead HSA is the surprise: after 3,000 episodes its\s+two seeds return ([\d.]+), about what "
          r"standard HSA reaches after 20,000",
          lambda m: (lambda la, st: f"{la['mean_return']:.2f}" == m.group(1) and la["policies"] == [0, 1]
                     and la["return_interval"][0] <= st["return_interval"][1] and st["return_interval"][0] <= la["return_interval"][1]
                     and abs(la["mean_return"] - st["mean_return"]) < 0.15
                     and all(r["training"]["episodes"] == 3000 for r in _dh_seeds("pegs_L3_lookahead_ideal"))
                     and all(r["training"]["episodes"] == 20000 for r in _dh_seeds("pegs_L3_standard_ideal")))(
              _dh()["results"]["pegs_L3_lookahead_ideal"], _dh()["results"]["pegs_L3_standard_ideal"]),
          "two lookahead seeds at 3,000 episodes; their return interval overlaps standard's at 20,000, means within 0.15"),
    Claim("08_deep_hsa", r"its 3,000 episodes took less wall time than\s+standard HSA's 20,000",
          lambda m: max(r["wall_seconds"] for r in _dh_seeds("pegs_L3_lookahead_ideal"))
          < min(r["wall_seconds"] for r in _dh_seeds("pegs_L3_standard_ideal")),
          "every lookahead run's wall time is below every full standard run's"),
    Claim("08_deep_hsa", r"a lookahead episode cost two to three times a standard one",
          lambda m: 2.0 <= (sum(r["wall_seconds"] / 3000 for r in _dh_seeds("pegs_L3_lookahead_ideal"))
                            / len(_dh_seeds("pegs_L3_lookahead_ideal")))
          / (sum(r["wall_seconds"] / 20000 for r in _dh_seeds("pegs_L3_standard_ideal")) / 3) <= 3.5,
          "wall seconds per episode, lookahead over standard, between 2 and 3.5"),
    Claim("08_deep_hsa", r"Over the same first (\d+) episodes, all still mostly exploring, flat DQN needed more than ten "
          r"times the wall time of\s+three levels",
          lambda m: (lambda n: all(r["stop_at"] == n for r in _dh_seeds("pegs_L1_standard_ideal"))
                     and _dh_wall_at(_dh_seeds("pegs_L1_standard_ideal"), n) > 10 * _dh_wall_at(_dh_seeds("pegs_L3_standard_ideal"), n))(
              int(m.group(1))),
          "flat DQN's first N episodes took over 10x L=3's mean wall time"),
    Claim("08_deep_hsa", r"HSA reached the target; flat DQN, given three times HSA's time, played about a fifth as many "
          r"episodes and\s+stayed well short of it, so the measured ratio is a lower bound, and it lies above the "
          r"dissertation's 2\.55 h\s+against 1\.29 h",
          lambda m: (lambda b, h, f: h["reached"] is not None and f["reached"] is None and b["flat_factor"] == 3
                     and f["wall"] >= 0.99 * b["flat_factor"] * h["reached"]["wall"]
                     and 0.12 <= f["episodes"] / h["episodes"] <= 0.3 and f["final_window_mean"] < 0.5 * b["target"]
                     and f["wall"] / h["reached"]["wall"] > 2.55 / 1.29)(
              load_results("deep_hsa_bench"), load_results("deep_hsa_bench")["side_by_side"]["HSA L=3"],
              load_results("deep_hsa_bench")["side_by_side"]["flat DQN L=1"]),
          "bench: HSA reached the target, flat DQN did not within 3x HSA's time, played 12-30 % of HSA's episodes, "
          "ended below half the target, and the wall ratio bound exceeds 2.55/1.29"),
    Claim("08_deep_hsa", r"both learners without the L2 penalty\) is read from",
          lambda m: load_results("deep_hsa_bench")["weight_decay"] == 0.0,
          "the stored bench records Adam's L2 penalty 0"),
    Claim("08_deep_hsa", r"one overt stage's decisions cost about the same\s+with one level as with three",
          lambda m: 0.5 <= (lambda d: d["L=1 (flat DQN)"]["seconds"] / d["L=3"]["seconds"])(
              load_results("deep_hsa_bench")["decision_times"]) <= 2.0,
          "bench: flat DQN's decision time is within a factor 2 of L=3's"),
    Claim("08_deep_hsa", r"per\s+episode flat DQN used over ten times HSA's CPU time",
          lambda m: (lambda h, f: f["cpu"] / f["episodes"] > 10 * h["cpu"] / h["episodes"])(
              load_results("deep_hsa_bench")["side_by_side"]["HSA L=3"],
              load_results("deep_hsa_bench")["side_by_side"]["flat DQN L=1"]),
          "bench: CPU seconds per episode, flat over ten times HSA's"),
    Claim("08_deep_hsa", r"at that CPU cost per episode, our ([\d,]+)-episode schedule would take flat DQN hours",
          lambda m: (lambda f: f["cpu"] / f["episodes"] * int(m.group(1).replace(",", "")) > 2 * 3600)(
              load_results("deep_hsa_bench")["side_by_side"]["flat DQN L=1"])
          and __import__("pptutor.experiments.deep_hsa", fromlist=["TRAINING"]).TRAINING["pegs"]["episodes"]
          == int(m.group(1).replace(",", "")),
          "bench: flat DQN's CPU seconds per episode x the schedule's episodes exceed two hours"),
    Claim("08_deep_hsa", r"python benchmarks/bench_deep_hsa\.py --budget 600 --target 1\.0 --flat-factor 3 --save",
          lambda m: load_results("deep_hsa_bench")["command"].startswith(
              "python benchmarks/bench_deep_hsa.py --budget 600.0 --target 1.0 --flat-factor 3.0"),
          "the stored bench was made by the command the chapter names"),
    Claim("08_deep_hsa", r"so one level's mistake no longer decides alone\. That shows even in the\s+geometric domain",
          lambda m: (lambda g, t: t["mean_return"] > g["mean_return"]
                     and wilson_interval(g["task_k"], g["n"])[1] < wilson_interval(t["task_k"], t["n"])[0])(
              _dh()["results"]["pegs_L3_standard_ideal"], _dh()["results"]["pegs_L3_standard_ideal@top10"]),
          "top-10 beats greedy on return, and the task-success intervals do not overlap"),
    Claim("08_deep_hsa", r"although it learned more from each of them: over those episodes its training returns lie above "
          r"the\s+three-level runs'",
          lambda m: (lambda f, n: sum(f["return_segments"]) / len(f["return_segments"])
                     > max(sum(r["return_segments"][:n // 100]) / (n // 100) for r in _dh_seeds("pegs_L3_standard_ideal")))(
              _dh_seeds("pegs_L1_standard_ideal")[0], _dh_seeds("pegs_L1_standard_ideal")[0]["stop_at"]),
          "flat DQN's mean training return over its 500 episodes beats every L=3 seed's over its first 500"),
    Claim("08_deep_hsa", r"After its (\d+) episodes it grasps nine times in ten but has not learned to place",
          lambda m: (lambda r: wilson_interval(r["grasp_k"], r["grasp_n"])[0] > 0.85
                     and wilson_interval(r["place_k"], r["place_n"])[1] < 0.1)(
              _dh()["results"][f"pegs_L1_standard_ideal@e{m.group(1)}"]),
          "flat DQN at its stop: grasp interval above 0.85, place interval below 0.1"),
    Claim("08_deep_hsa", r"the greedy policy earns ([\d.]+) of 2 on test blocks, with a rewarded\s+grasp in (\d+) of (\d+) "
          r"attempts and no rewarded place, and ten trials per decision only raise the grasps to (\d+)\s+of (\d+)",
          lambda m: (lambda g, t: f"{g['mean_return']:.2f}" == m.group(1)
                     and (g["grasp_k"], g["grasp_n"], t["grasp_k"], t["grasp_n"]) == tuple(int(x) for x in m.groups()[1:])
                     and g["place_k"] == 0 and t["place_k"] == 0)(_dh()["results"]["6dof_blocks"], _dh()["results"]["6dof_blocks@trials10"]),
          "the 6-DoF summary entries, greedy and 10-trial"),
    Claim("08_deep_hsa", r"Its training curve never averaged more than 0\.1 over any 100 episodes",
          lambda m: all(r["segment"] == 100 and max(r["return_segments"]) <= 0.1 for r in _dh_seeds("6dof_blocks")),
          "every 100-episode segment of the 6-DoF run is at most 0.1"),
    Claim("08_deep_hsa", r"The run took (\d+) minutes of\s+wall time, longer than the 30 this book allowed",
          lambda m: all(round(r["wall_seconds"] / 60) == int(m.group(1)) > 30 for r in _dh_seeds("6dof_blocks")),
          "the 6-DoF run's wall time in minutes"),
    Claim("08_deep_hsa", r"The detector of chapter 05 found an antipodal grasp in (\d+) of (\d+) scenes, and every one of "
          r"them was also free of\s+the table and the other block",
          lambda m: (lambda c: (c["antipodal"], c["n"]) == (int(m.group(1)), int(m.group(2)))
                     and c["antipodal_and_cf"] == c["antipodal"] and load_results("deep_hsa_grasps")["gpd_samples"] == 500)(
              load_results("deep_hsa_grasps")["counts"]["GPD"]),
          "GPD's counts; A and CF equals A; 500 samples"),
    Claim("08_deep_hsa", r"found almost none \((\d+) and (\d+) of (\d+) with one and ten trials\)",
          lambda m: (lambda c: (c["HSA 1-trial"]["antipodal"], c["HSA 10-trial"]["antipodal"], c["HSA 1-trial"]["n"])
                     == tuple(int(g) for g in m.groups()) and c["HSA 10-trial"]["antipodal"] <= 0.05 * c["HSA 10-trial"]["n"])(
              load_results("deep_hsa_grasps")["counts"]),
          "HSA's antipodal counts with 1 and 10 trials, at most 5 %"),
    Claim("08_deep_hsa", r"Both settings away from the rule learned less in 3,000 episodes than the ideal one, the direction "
          r"of Table 5\.3:\s+greedy returns of ([\d.]+) \(small\) and ([\d.]+) \(large\) against ([\d.]+) for the ideal "
          r"setting's policies stored at the same\s+episode, three seeds each",
          lambda m: (lambda R: all(f"{R[k]['mean_return']:.2f}" == g for k, g in zip(
              ("pegs_L3_standard_small", "pegs_L3_standard_large", "pegs_L3_standard_ideal@e3000"), m.groups()))
              and all(R[k]["mean_return"] < R["pegs_L3_standard_ideal@e3000"]["mean_return"]
                      for k in ("pegs_L3_standard_small", "pegs_L3_standard_large"))
              and all(len(R[k]["policies"]) == 3
                      for k in ("pegs_L3_standard_small", "pegs_L3_standard_large", "pegs_L3_standard_ideal@e3000"))
              and all(r["training"]["episodes"] == 3000 for k in ("pegs_L3_standard_small", "pegs_L3_standard_large")
                      for r in _dh_seeds(k)))(_dh()["results"]),
          "small and large returns as stated and below the ideal snapshot's; three seeds each; 3,000 episodes"),
    Claim("08_deep_hsa", r"The small setting's interval lies well below the ideal one's; the large setting's only\s+just reaches "
          r"it, and its seeds spread widely \(([\d.]+) to ([\d.]+)\)",
          lambda m: (lambda R: R["pegs_L3_standard_small"]["return_interval"][1] + 0.5
                     < R["pegs_L3_standard_ideal@e3000"]["return_interval"][0]
                     <= R["pegs_L3_standard_large"]["return_interval"][1]
                     < R["pegs_L3_standard_ideal@e3000"]["return_interval"][0] + 0.05
                     and (lambda v: (f"{min(v):.2f}", f"{max(v):.2f}") == m.groups())(
                         [p["mean_return"] for p in R["pegs_L3_standard_large"]["per_policy"]]))(_dh()["results"]),
          "small's interval ends over 0.5 below ideal's; large's upper end within 0.05 above ideal's lower end; "
          "large's per-seed range"),
    Claim("08_deep_hsa", r"Of the (\d+) failed greedy grasps, (\d+) repeated the pose that had just failed: (\d+) first "
          r"mistakes cost (\d+) grasp\s+stages\. Top-10 sampling makes fewer first mistakes, and when it does fail it is "
          r"just as stuck \((\d+) of its (\d+) failed\s+grasps are repeats\)",
          lambda m: (lambda g, t: (g[0], g[1], g[0] - g[1], g[0], t[1], t[0]) == tuple(int(x) for x in m.groups())
                     and t[0] - t[1] < g[0] - g[1] and t[1] / t[0] >= 0.5)(*_dh_repeats()),
          "the live counts (failed, repeated) of greedy and top-10; top-10 has fewer first mistakes and at least half "
          "of its failures are repeats"),
    # the step-size drop
    Claim("08_deep_hsa", r"up to episode 15,000 the two versions\s+are one and the same computation, and their learning "
          r"curves agree segment for segment",
          lambda m: all(new["training"]["decay_at"] == 15000 and old["training"]["decay_at"] is None
                        and new["return_segments"][:150] == old["return_segments"][:150]
                        and new["return_segments"][150:] != old["return_segments"][150:]
                        for new, old in _dh_drop_pairs()),
          "every seed: drop at 15,000 vs none; the first 150 segments of 100 are equal, the rest are not"),
    Claim("08_deep_hsa", r"With the smaller step every curve climbs again within a few thousand episodes",
          lambda m: all((lambda n, o: sum(n[170:190]) / 20 - sum(n[140:150]) / 10 > 0.15
                         and sum(n[150:190]) / 40 > sum(o[150:190]) / 40 + 0.1)(new["return_segments"], old["return_segments"])
                        for new, old in _dh_drop_pairs()),
          "every seed: episodes 17,000-19,000 over 0.15 above 14,000-15,000 and the exploring post-drop segments "
          "over 0.1 above the run without the drop"),
    Claim("08_deep_hsa", r"the greedy episodes at the end\s+gain ([\d.]+) to ([\d.]+) \(from ([\d.]+) to ([\d.]+) averaged "
          r"over the seeds\)",
          lambda m: (lambda g, o, n: (f"{min(g):.2f}", f"{max(g):.2f}", f"{sum(o) / 3:.2f}", f"{sum(n) / 3:.2f}") == m.groups())(
              [n["greedy_mean_return"] - o["greedy_mean_return"] for n, o in _dh_drop_pairs()],
              [o["greedy_mean_return"] for _, o in _dh_drop_pairs()], [n["greedy_mean_return"] for n, _ in _dh_drop_pairs()]),
          "per-seed gains of the last 1,000 greedy episodes and the seed means, with and without the drop"),
    Claim("08_deep_hsa", r"each network's replay memory \(([\d,]+) entries here, 50,000 there\) and the networks' widths "
          r"\(Table 5\.2 has\s+two to four times as many channels per layer\)",
          lambda m: (lambda X: X.TRAINING["pegs"]["capacity"] == int(m.group(1).replace(",", "")) and X.WIDTHS == (8, 16, 16))(
              __import__("pptutor.experiments.deep_hsa", fromlist=["TRAINING"])),
          "the schedule's 5,000-entry memories; widths 8, 16, 16 against Table 5.2's 32, 64, 32"),
    Claim("08_deep_hsa", r"A\s+memory that stops discarding experience at the drop \(`TrainSettings\(grow_at=15000, "
          r"grow_to=20000\)`\) leaves the\s+first 15,000 episodes the same computation as before; networks with 16, 32 "
          r"and 32 channels change the run from its\s+first update",
          lambda m: all(g["training"]["grow_at"] == 15000 == g["training"]["decay_at"] and g["training"]["grow_to"] == 20000
                        and g["return_segments"][:150] == d["return_segments"][:150] and g["widths"] == d["widths"]
                        and w["widths"] == [16, 32, 32] and w["training"]["grow_at"] is None
                        and w["training"]["decay_at"] == 15000 and w["return_segments"][:10] != d["return_segments"][:10]
                        and g["seed"] == w["seed"] == d["seed"] for d, g, w in _dh_tried()),
          "three seeds each: the bigger-memory runs grow at the drop and equal the drop runs' first 150 segments; "
          "the wide runs have widths 16, 32, 32, the same drop, and differ from the first 1,000 episodes"),
    Claim("08_deep_hsa", r"Neither change helps\. With the bigger memory the greedy episodes end at (\d\.\d\d), against "
          r"(\d\.\d\d) for the drop alone,\s+every seed a little lower \(by at most (\d\.\d\d)\)\.",
          lambda m: (lambda t: (f"{t['grow']:.2f}", f"{t['drop']:.2f}", f"{t['max_move']:.2f}") == m.groups()
                     and all(g["greedy_mean_return"] < d["greedy_mean_return"] for d, g, _ in _dh_tried()))(
              _dh_tried_summary()),
          "greedy-tail means over the three seeds; every seed's bigger-memory run below its drop run; the largest change"),
    Claim("08_deep_hsa", r"The wider networks learned more slowly before the drop \(a training\s+return of (\d\.\d\d) "
          r"against (\d\.\d\d) over episodes 10,000–15,000\) and end lower, at (\d\.\d\d) \(seed (\d) at (\d\.\d\d)\)\.",
          lambda m: (lambda t, w: (f"{t['w_before']:.2f}", f"{t['d_before']:.2f}", f"{t['wide']:.2f}") == m.groups()[:3]
                     and t["w_before"] < t["d_before"] and t["wide"] < t["drop"]
                     and (str(min(w, key=lambda r: r["greedy_mean_return"])["seed"]),
                          f"{min(r['greedy_mean_return'] for r in w):.2f}") == m.groups()[3:])(
              _dh_tried_summary(), [w for _, _, w in _dh_tried()]),
          "mean training return over episodes 10,000-15,000 and greedy tail, wide against the drop runs; the lowest seed"),
    Claim("08_deep_hsa", r"a bigger replay memory and wider\s+networks, tried the same way, did not",
          lambda m: (lambda t: t["grow"] <= t["drop"] + 0.02 and t["wide"] < t["drop"])(_dh_tried_summary()),
          "neither variant's greedy-tail mean is above the drop alone's"),
    Claim("08_deep_hsa", r"with top-10 sampling \(Sec\. 7\) the same policies return (\d\.\d\d)",
          lambda m: (lambda g, t: f"{t['mean_return']:.2f}" == m.group(1) and t["policies"] == g["policies"] == [0, 1, 2])(
              _dh()["results"]["pegs_L3_standard_ideal"], _dh()["results"]["pegs_L3_standard_ideal@top10"]),
          "the top-10 entry evaluates the same three policies and returns that"),
    Claim("08_deep_hsa", r"a ten times smaller step size for the last quarter of training raised\s+every seed's greedy return, "
          r"on exactly the same first 15,000 episodes",
          lambda m: all(n["greedy_mean_return"] > o["greedy_mean_return"] + 0.1 and n["training"]["decay"] == 0.1
                        and n["training"]["decay_at"] == 15000 == 0.75 * n["training"]["episodes"]
                        and n["return_segments"][:150] == o["return_segments"][:150] for n, o in _dh_drop_pairs()),
          "every seed gains over 0.1 with the drop to a tenth at 3/4 of training; same curves before it"),
    # -- 05 seeing in 3D ----------------------------------------------------------------------
    Claim("05_seeing_in_3d",
          r"at least a quarter of every object's surface stays unseen",
          lambda m: int(re.search(r"unseen with both views: (\d+)% to (\d+)%",
                                  output_text("05_seeing_in_3d")).group(1)) >= 25,
          "the smallest unseen share printed by the coverage cell is at least 25 %"),
    Claim("05_seeing_in_3d",
          r"Widening the cone makes more candidates antipodal",
          lambda m: (lambda pos: all(a < b for a, b in zip(pos, pos[1:])))(
              [c["test_accept_all"]["tp"] for c in sorted(_grasp()["cones"].values(),
                                                          key=lambda c: c["half_angle_deg"])]),
          "antipodal test candidates strictly increase with the cone's half-angle"),
    Claim("05_seeing_in_3d",
          r"a network trained for any of these cones is right on about nine test candidates in ten, "
          r"far above accepting everything",
          lambda m: all(0.85 <= _accuracy(c["test_cnn"]) <= 0.95
                        and _accuracy(c["test_cnn"]) >= _accuracy(c["test_accept_all"]) + 0.3
                        for c in _grasp()["cones"].values()),
          "every per-cone network has test accuracy in [0.85, 0.95], at least 0.3 above accept-all"),
    Claim("05_seeing_in_3d",
          r"agrees about as well with the \$24\^\\circ\$ and \$40\^\\circ\$ labels as with its own, "
          r"and less with the narrowest and the widest cones",
          lambda m: (lambda own: all(abs(_accuracy(_cone(k)["detector_network"]) - own) <= 0.01 for k in ("24", "40"))
                     and all(_accuracy(_cone(k)["detector_network"]) < own - 0.01 for k in ("10", "53")))(
              _accuracy(_cone("30")["detector_network"])),
          "the 30-degree network is within 0.01 of its own-cone accuracy at 24/40 deg, > 0.01 below at 10/53 deg"),
    Claim("05_seeing_in_3d",
          r"between \$(\d+)\^\\circ\$ and \$([\d.]+)\^\\circ\$ off a contact normal",
          lambda m: abs(float(m.group(1)) - _grasp()["settings"]["label_half_angle_deg"]) < 0.05
          and abs(float(m.group(2)) - _cone("53")["half_angle_deg"]) < 0.05,
          "the band dropped by the 30-degree cone runs from its half-angle to arctan(0.5)"),
    Claim("05_seeing_in_3d",
          r"on every category a learned score picks an antipodal grasp more often than a random geometric "
          r"candidate does",
          lambda m: all(v["k"] / v["n"] > _grasp()["test_top1_random"][cat]["k"] / _grasp()["test_top1_random"][cat]["n"]
                        for cat, v in _grasp()["runs"][str(_grasp()["checkpoint_seed"])]["test_top1_cnn"].items()),
          "the stored detector's top-1 antipodal rate beats a random candidate's for bottles, mugs and blocks"),
    Claim("05_seeing_in_3d",
          r"a higher threshold buys precision with recall",
          lambda m: _threshold_trade(),
          "precision rises and recall falls from threshold 0.5 to 0.95 on the stored test scores"),
    # -- 01 the problem -----------------------------------------------------------------------
    Claim("01_the_problem",
          r"On the left the line between the fingers stays inside both of them\. On the right it runs well "
          r"inside the upper finger's cone but too far from the bottom edge's normal",
          lambda m: _out01(r"left : line vs inward normals +([\d.]+) and +([\d.]+) deg -> antipodal: True")
          and (lambda r: float(r.group(1)) < 12 < float(r.group(2)))(
              _out01(r"right: line vs inward normals +([\d.]+) and +([\d.]+) deg -> antipodal: False")),
          "the left grasp is antipodal; the right one is inside the first cone (< 12 deg), outside the second"),
    Claim("01_the_problem",
          r"A wider cone \(rubber pads\) would accept the right-hand grasp too; the narrow cone of the "
          r"dissertation's simulations does not",
          lambda m: 0.213 < float(_out01(r"right: .*holds for any mu >= ([\d.]+)").group(1)) < 1.0,
          "the right grasp needs a friction coefficient between tan(12 deg) and 1"),
    Claim("01_the_problem",
          r"Resting on its short base the parallelogram overhangs.*so those two faces are the only stable ones",
          lambda m: bool(_out01(r"normal \(\+0\.000, -1\.000\): support [^\n]*margin -[\d.]+ cm, stable: False"))
          and output_text("01_the_problem").count("stable: True") == 2,
          "the base has a negative margin and exactly two faces are stable"),
    Claim("01_the_problem",
          r"In the row, only the length-wise grasp from above is free",
          lambda m: _out01(r"feasible at the start: (\[[^\]]*\])").group(1) == "['close z, palm +x']",
          "the one grasp feasible at the start closes along the block's long axis z with the palm on top (+x)"),
    Claim("01_the_problem",
          r"The search therefore puts the block down on a long side in open space",
          lambda m: _out01(r"move so the block is at temporary, on ([+-][xyz]); open").group(1)[1] in "xy",
          "the plan's temporary placement rests on an x or y face, a long side of the 4 x 4 x 12 cm block"),
    Claim("01_the_problem",
          r"so with equal probabilities the cheapest path is the one with fewest steps",
          lambda m: bool(_out01(r"most probable plan = shortest plan: True")),
          "with equal probabilities the library's most probable plan is the shortest one"),
    Claim("01_the_problem",
          r"The two-step plan through temporary place A multiplies three good factors and beats the\s+single risky grasp",
          lambda m: float(_out01(r"most probable plan: 2 pick-place\(s\) \[G1 to temporary A, G2 to goal\], "
                                 r"probability ([\d.]+)").group(1))
          > float(_out01(r"shortest +plan: 1 pick-place\(s\) \[G0 to goal\], probability ([\d.]+)").group(1)),
          "the most probable plan goes through A in two steps and is more probable than the one-step plan"),
    Claim("01_the_problem",
          r"a small \$\\sigma\$ favours well-centred grasps over short plans and a large one\s+the reverse",
          lambda m: bool(_out01(r"sigma = 0\.05 rad: most probable plan has 2 pick-place"))
          and bool(_out01(r"sigma = 0\.30 rad: most probable plan has 1 pick-place")),
          "the sweep picks the two-step plan at sigma 0.05 rad and the one-step plan at 0.30 rad"),
    # -- 04 antipodal grasps in 2D -------------------------------------------------------------
    Claim("04_antipodal_2d",
          r"runs the same comparison on the first\s+(\d+) polygons of the \*\*test\*\* seed range.*with (\d+) "
          r"candidates from each sampler per polygon",
          lambda m: _agree2d()["settings"]["polygons"]["n"] == int(m.group(1))
          and _agree2d()["settings"]["grasps_per_strategy_per_seed"] == int(m.group(2)),
          "the stored run used that many test polygons and candidates per sampler"),
    Claim("04_antipodal_2d",
          r"The run takes roughly a\s+quarter of an hour on one shared core",
          lambda m: 600 <= _agree2d()["wall_seconds"] <= 1500,
          "the stored run's wall time is between 10 and 25 minutes"),
    Claim("04_antipodal_2d",
          r"the object turns in the fingers while they close, by more\s+than the turn tolerance",
          lambda m: "rigid: False  (drift within tolerance: shift True, turn False; fell out of the grip: False)"
          in output_text("04_antipodal_2d"),
          "the second filmstrip's trial fails on the turn, not the shift, and the object does not fall"),
    Claim("04_antipodal_2d",
          r"so only a small share holds in pymunk, and a \"test\" that rejects every grasp\s+already agrees with "
          r"physics on most trials\. The antipodal test beats that",
          lambda m: (lambda g: g["outcome_true"] / g["n"] < 0.1 and g["agree"] > g["n"] - g["outcome_true"])(
              _head2d()["grasp"]),
          "under 10 % of candidates hold at the headline cone, and the test agrees more often than reject-all"),
    Claim("04_antipodal_2d",
          r"most grasps it accepts really hold \(precision\), and it finds\s+most of the grasps that hold \(recall\)",
          lambda m: (lambda g: g["true_pos"] / (g["true_pos"] + g["false_pos"]) > 0.5
                     and g["true_pos"] / g["outcome_true"] > 0.5)(_head2d()["grasp"]),
          "precision and recall at the headline cone both exceed one half"),
    Claim("04_antipodal_2d",
          r"For placements the trivial predictor is \"always\s+stable\", and Def 2\.5 beats it clearly",
          lambda m: (lambda p: (p["agree"] - p["outcome_true"]) / p["n"] > 0.1)(_agree2d()["place"]),
          "Def 2.5's agreement is more than 0.1 above the always-stable baseline"),
    Claim("04_antipodal_2d",
          r"Widening the cone \(and raising \$\\mu\$ with it\) makes more candidates hold, and the test's\s+"
          r"precision and recall both rise\. The raw agreement moves the other way",
          lambda m: (lambda gs: all(a["outcome_true"] < b["outcome_true"]
                                    and a["true_pos"] / (a["true_pos"] + a["false_pos"])
                                    < b["true_pos"] / (b["true_pos"] + b["false_pos"])
                                    and a["true_pos"] / a["outcome_true"] < b["true_pos"] / b["outcome_true"]
                                    and a["agree"] > b["agree"] for a, b in zip(gs, gs[1:])))(
              [c["grasp"] for c in _cones2d()]),
          "from each cone to the next wider one: more held, higher precision and recall, lower agreement"),
    Claim("04_antipodal_2d",
          r"The best-agreeing cone lies within a few\s+degrees of the true one, slightly wider",
          lambda m: 24 < _best_test_cone_deg() <= 32,
          "with pymunk at the 24-degree cone the best test cone is wider, by at most 8 degrees"),
    Claim("04_antipodal_2d",
          r"Contacts near a corner are common on\s+these small polygons \(more than half of all trials have one\) "
          r"and only slightly more\s+common among the disagreements",
          lambda m: (lambda e: e["all_trials"] / _agree2d()["grasp_disagreements"]["n_trials"] > 0.5
                     and 0 <= e["disagreements"] / _agree2d()["grasp_disagreements"]["n"]
                     - e["all_trials"] / _agree2d()["grasp_disagreements"]["n_trials"] < 0.1)(
              _agree2d()["grasp_disagreements"]["contact_within_2_finger_radii_of_corner"]),
          "corner contacts: over half of all trials, and under 0.1 more common among disagreements"),
    Claim("04_antipodal_2d",
          r"long lever arms are \*less\* common\s+among the disagreements than overall",
          lambda m: (lambda d: d["torque_arm_over_1.5cm"]["disagreements"] / d["n"]
                     < d["torque_arm_over_1.5cm"]["all_trials"] / d["n_trials"])(_agree2d()["grasp_disagreements"]),
          "the long-arm share among disagreements is below its share among all trials"),
    Claim("04_antipodal_2d",
          r"The place test \(Def 2\.5\) fails mostly on faces where the centre of mass projects within a\s+few "
          r"millimetres of the face's end",
          lambda m: (lambda d: d["margin_under_3mm"] / d["n"] > 0.5)(_agree2d()["place_disagreements"]),
          "most disagreeing placements have a support margin under 3 mm"),
    Claim("04_antipodal_2d",
          r"The share held rises with GQ, and the bin that contains grasps on the cone edge\s+"
          r"\(\$g \\approx 0\.25\$–\$0\.5\$\) held in only about three trials of five",
          lambda m: (lambda b: all(x["held"] / x["n"] <= y["held"] / y["n"]
                                   for x, y in zip([v for v in b.values() if v["n"]], [v for v in b.values() if v["n"]][1:]))
                     and 0.5 <= b["0.25-0.50"]["held"] / b["0.25-0.50"]["n"] <= 0.7)(
              _head2d()["gq_ranking"]["success_by_gq"]),
          "held shares rise over the non-empty GQ bins; the 0.25-0.50 bin is between 0.5 and 0.7"),
    Claim("04_antipodal_2d",
          r"Choosing\s+the candidate with the highest GQ on each polygon does about as well as taking any\s+"
          r"antipodal candidate \(the intervals overlap\)",
          lambda m: (lambda a, b: a[0] <= b[1] and b[0] <= a[1])(
              __import__("pptutor.stats", fromlist=["wilson_interval"]).wilson_interval(
                  _head2d()["gq_ranking"]["top_gq"]["held"], _head2d()["gq_ranking"]["top_gq"]["n"]),
              __import__("pptutor.stats", fromlist=["wilson_interval"]).wilson_interval(
                  _head2d()["gq_ranking"]["any_antipodal"]["held"], _head2d()["gq_ranking"]["any_antipodal"]["n"])),
          "the 95 % Wilson intervals of the best-GQ and any-antipodal success rates overlap"),
    Claim("04_antipodal_2d",
          r"the test beats the trivial baseline on unseen\s+shapes at every cone we tried \(only just at the narrowest\)",
          lambda m: (lambda gs: all(g["agree"] > g["n"] - g["outcome_true"] for g in gs)
                     and (gs[0]["agree"] - (gs[0]["n"] - gs[0]["outcome_true"])) / gs[0]["n"] < 0.005)(
              [c["grasp"] for c in _cones2d()]),
          "agreement exceeds reject-all at every cone, by under 0.5 points at the narrowest"),
    # -- 07 learning pick-and-place over detected grasps ------------------------------------------
    Claim("07_learning_pick_and_place", r"Q-learning's greedy policy walks the edge of the cliff in the optimal 8 steps",
          lambda m: "optimal return (value iteration): -8\n" in _out07()
          and "DQN, Q-learning (Eq. A.7): greedy return of the learned Q: -8\n" in _out07(),
          "printed: value iteration's optimum -8 and DQN Q-learning's greedy return -8"),
    Claim("07_learning_pick_and_place", r"learns a detour one row further from the cliff \(10 steps\)",
          lambda m: "DQN, Sarsa (Eq. A.8): greedy return of the learned Q: -10\n" in _out07(),
          "printed: DQN Sarsa's greedy return -10"),
    Claim("07_learning_pick_and_place", r"two hand orientations .*times 21 heights of the hand from 5 to 25 cm, so \$M = 42\$",
          lambda m: "place actions M = 42: ['side', 'top'] x heights 5-25 cm in 1 cm steps" in _out07(),
          "printed place set: 42 = 2 orientations x 21 heights, 5-25 cm"),
    Claim("07_learning_pick_and_place", r"descriptors of 12 × 24 × 24 pixels",
          lambda m: re.search(r"descriptor stack shape \(\d+, 12, 24, 24\)", _out07()) is not None
          and _ch07_training()["descriptor_shape"] == [24, 24],
          "printed descriptor stack and the stored policy's descriptor shape are 12 x 24 x 24"),
    Claim("07_learning_pick_and_place", r"with the 30° friction cone the detector's\s?labels use",
          lambda m: "friction cone 30 deg (half-angle 15)" in _out07(),
          "printed: the simulator's cone is 30 degrees"),
    Claim("07_learning_pick_and_place",
          r"only a narrow band of heights works: lower and the bottle is pushed into the table, higher and it drops "
          r"too far; the other orientation turns it on its side or upside down",
          lambda m: _ch07_band(),
          "printed place codes: one orientation c..c+..+h..h with at most 6 successes, the other only c/s/u"),
    Claim("07_learning_pick_and_place", r"Two LeNet-like branches .*then 100\s?outputs.*two 60-unit ReLU layers to one scalar",
          lambda m: "(1): Linear(in_features=512, out_features=100, bias=True)" in _out07()
          and _out07().count("out_features=60, bias=True)") == 2 and "in_features=60, out_features=1, bias=True" in _out07(),
          "printed network: branch ends in 100 features; head 60, 60, 1"),
    Claim("07_learning_pick_and_place",
          r"Exploration falls linearly from 1\.0 to 0\.1 over the first quarter of the rounds and is switched off in the last few",
          lambda m: (lambda e: e[0] == 1.0 and e[6] == 0.1 and all(a > b for a, b in zip(e[:6], e[1:7]))
                     and e[-3:] == [0.0, 0.0, 0.0] and set(e[6:-3]) == {0.1})(_ch07_eps_printed()),
          "printed schedule over 24 rounds: 1.0 down to 0.1 by round 6 (24 // 4), 0.1, then 0 in the last 3"),
    Claim("07_learning_pick_and_place", r"but is far too short to learn anything",
          lambda m: (lambda r: len(r) == 2 and all(int(k) <= 2 for k, n in r))(
              re.findall(r"round \d: epsilon [\d.]+, placed (\d+)/(\d+)", _out07())),
          "printed miniature run: at most 2 of 20 placed in each of its two rounds"),
    Claim("07_learning_pick_and_place",
          r"Success climbs as \$\\epsilon\$ falls, wobbles at \$\\epsilon = 0\.1\$ .*and jumps in the\s?last rounds",
          lambda m: _ch07_curve_shape(),
          "stored curve: low at first, a drop of > 0.1 between rounds at epsilon 0.1, greedy rounds above every earlier round"),
    Claim("07_learning_pick_and_place", r"Each\s+two-step scenario was trained this way with three training seeds \(seed 0, then `--train-seeds 1 2`",
          lambda m: all(sorted(k for k in load_results("descriptor_mdp")["training"]
                               if k.startswith(f"descriptor_mdp_{t}_s")) == [f"descriptor_mdp_{t}_s{i}" for i in range(3)]
                        for t in ("bottles-isolation", "bottles-clutter", "mugs-isolation", "mugs-clutter"))
          and any("--train-seeds 1 2" in c for c in load_results("descriptor_mdp")["commands"]),
          "training records for seeds 0, 1, 2 of every two-step scenario, seeds 1 and 2 trained with --train-seeds"),
    Claim("07_learning_pick_and_place", r"Clutter lies below isolation for both objects",
          lambda m: all(_ch07_greedy(f"{o}-clutter").mean() < _ch07_greedy(f"{o}-isolation").mean() for o in ("bottles", "mugs")),
          "mean over seeds of the greedy-round place success: clutter below isolation for bottles and mugs"),
    Claim("07_learning_pick_and_place", r"the three seeds of one scenario end as much as 0\.25 apart \(bottles in clutter: 0\.65 to 0\.90\)",
          lambda m: (lambda spans: max(spans, key=spans.get) == "bottles-clutter" and round(spans["bottles-clutter"], 2) == 0.25
                     and [round(x, 2) for x in sorted(_ch07_greedy("bottles-clutter"))][::2] == [0.65, 0.90])(
              {t: float(_ch07_greedy(t).max() - _ch07_greedy(t).min())
               for t in ("bottles-isolation", "bottles-clutter", "mugs-isolation", "mugs-clutter")}),
          "greedy-round rates per seed: the widest spread is bottles in clutter, 0.65 to 0.90"),
    Claim("07_learning_pick_and_place", r"--scenarios bottles-isolation --episodes 300`",
          lambda m: "python -m pptutor.experiments.descriptor_mdp --stage evaluate --scenarios bottles-isolation "
                    "--episodes 300" in load_results("descriptor_mdp")["commands"]
          and all(c["n"] == 300 for c in _ch07_cells().values()),
          "the stored evaluation was made by this command, 300 episodes per method"),
    Claim("07_learning_pick_and_place", r"places a test mug upright in 241 of 300 episodes\. The dissertation's 0\.84 lies at the upper end of\s+"
          r"our 95 % interval",
          lambda m: (lambda c: c["place_successes"] == 241 and c["n"] == 300
                     and 0.8 * wilson_interval(241, 300)[1] + 0.2 * wilson_interval(241, 300)[0] <= 0.84 <= wilson_interval(241, 300)[1])(
              _ch07_cells("mugs-isolation")["learned"]),
          "mugs in isolation: 241/300 stored; 0.84 inside the Wilson interval, in its upper fifth"),
    Claim("07_learning_pick_and_place", r"most of its failures are mugs put down upside down",
          lambda m: (lambda c: c["causes"].get("upside down", 0) > 0.5 * (c["n"] - c["place_successes"]))(
              _ch07_cells("mugs-isolation")["shape-primitives"]),
          "mugs: more than half of the shape-primitives failures are 'upside down'"),
    Claim("07_learning_pick_and_place", r"It still lands far more\s+mugs than the dissertation's baseline did",
          lambda m: wilson_interval(_ch07_cells("mugs-isolation")["shape-primitives"]["place_successes"], 300)[0] > 0.08,
          "mugs: the shape-primitives interval lies above the dissertation's 0.08"),
    Claim("07_learning_pick_and_place", r"the\s+isolation-trained policy falls to 47 of 100, below the dissertation's 0\.60 \(outside our interval\)\s+"
          r"yet above both baselines, whose intervals lie entirely below ours",
          lambda m: (lambda c: c["learned"]["place_successes"] == 47 and c["learned"]["n"] == 100
                     and c["learned"]["trained_with"] == "mugs-isolation"
                     and wilson_interval(47, 100)[1] < 0.60
                     and all(wilson_interval(c[b]["place_successes"], c[b]["n"])[1] < wilson_interval(47, 100)[0]
                             for b in ("shape-primitives", "random")))(_ch07_cells("mugs-clutter")),
          "mugs in clutter: 47/100 stored, interval below 0.60, both baselines' intervals below the learned one"),
    Claim("07_learning_pick_and_place", r"among dumped bottles the clutter-trained policy places 77 of 100 and the isolation-trained one 83,\s+"
          r"and among dumped mugs both place 47 of 100",
          lambda m: [(_ch07_learned(t, w)["place_successes"], _ch07_learned(t, w)["n"]) for t, w in
                     (("bottles-clutter", "bottles-clutter"), ("bottles-clutter", "bottles-isolation"),
                      ("mugs-clutter", "mugs-clutter"), ("mugs-clutter", "mugs-isolation"))]
          == [(77, 100), (83, 100), (47, 100), (47, 100)],
          "stored clutter cells of the clutter- and isolation-trained policies"),
    Claim("07_learning_pick_and_place", r"\(bottles 265 against 283 of 300, mugs 192 against 241\)",
          lambda m: [_ch07_learned(t, w)["place_successes"] for t, w in
                     (("bottles-isolation", "bottles-clutter"), ("bottles-isolation", "bottles-isolation"),
                      ("mugs-isolation", "mugs-clutter"), ("mugs-isolation", "mugs-isolation"))] == [265, 283, 192, 241]
          and all(_ch07_learned(t, w)["n"] == 300 for t in ("bottles-isolation", "mugs-isolation")
                  for w in (t, t.replace("isolation", "clutter"))),
          "stored isolation cells of the clutter- and isolation-trained policies, 300 episodes each"),
    Claim("07_learning_pick_and_place", r"it did worse than the standard descriptor everywhere: trained alone, it placed 216 of 300 "
          r"single bottles and 108 of 300 single mugs, and 26 and 18 of 100 in clutter",
          lambda m: [(c["place_successes"], c["n"]) for c in (
              [c for c in load_results("descriptor_mdp")["table_4_1"][t] if c["method"] == "learned-lv"
               and c["trained_with"] == t.replace("clutter", "isolation")][0]
              for t in ("bottles-isolation", "mugs-isolation", "bottles-clutter", "mugs-clutter"))]
          == [(216, 300), (108, 300), (26, 100), (18, 100)]
          and all(_ch07_learned(t, t.replace("clutter", "isolation"))["place_successes"] > k for t, k in
                  (("bottles-isolation", 216), ("mugs-isolation", 108), ("bottles-clutter", 26), ("mugs-clutter", 18))),
          "stored LV cells (trained in isolation), each below the standard descriptor's cell"),
    Claim("07_learning_pick_and_place", r"trained in clutter, 232 and 125 of 300 alone and 37 and 24 of 100 in clutter",
          lambda m: [(_ch07_lv(t, w)["place_successes"], _ch07_lv(t, w)["n"]) for t, w in
                     (("bottles-isolation", "bottles-clutter"), ("mugs-isolation", "mugs-clutter"),
                      ("bottles-clutter", "bottles-clutter"), ("mugs-clutter", "mugs-clutter"))]
          == [(232, 300), (125, 300), (37, 100), (24, 100)]
          and all(_ch07_lv(t, w)["place_successes"] < _ch07_learned(t, w)["place_successes"] for t, w in
                  (("bottles-isolation", "bottles-clutter"), ("mugs-isolation", "mugs-clutter"),
                   ("bottles-clutter", "bottles-clutter"), ("mugs-clutter", "mugs-clutter"))),
          "stored LV cells of the clutter-trained policies, each below the standard descriptor's clutter-trained cell"),
    Claim("07_learning_pick_and_place", r"Training in clutter helped our LV policies in clutter, the direction of Table 4\.1, but not\s+"
          r"by more than the noise \(the intervals overlap\)",
          lambda m: all(_ch07_lv(t, t)["place_successes"] > _ch07_lv(t, t.replace("clutter", "isolation"))["place_successes"]
                        and wilson_interval(_ch07_lv(t, t)["place_successes"], 100)[0]
                        < wilson_interval(_ch07_lv(t, t.replace("clutter", "isolation"))["place_successes"], 100)[1]
                        for t in ("bottles-clutter", "mugs-clutter")),
          "in clutter: clutter-trained LV beats isolation-trained LV for both objects, with overlapping intervals"),
    Claim("07_learning_pick_and_place", r"40 × 20 × 20 cm instead of 20 × 10 × 10 cm",
          lambda m: __import__("numpy").allclose(__import__("pptutor.envs.descriptor_actions", fromlist=["x"]).LV_PICK_VOLUME,
                                                 [0.4, 0.2, 0.2])
          and __import__("numpy").allclose(__import__("pptutor.envs.descriptor_actions", fromlist=["x"]).PICK_VOLUME,
                                           [0.2, 0.1, 0.1]),
          "descriptor volumes as stated"),
    Claim("07_learning_pick_and_place", r"the clutter differences lie within the noise \(the two bottle\s+intervals overlap\)",
          lambda m: wilson_interval(77, 100)[1] > wilson_interval(83, 100)[0],
          "Wilson intervals of 77/100 and 83/100 overlap"),
    Claim("07_learning_pick_and_place", r"`--scenarios\s+bottles-clutter --episodes 100` and `mugs-clutter`",
          lambda m: all(c["n"] == 100 and re.search(rf"--scenarios {t}( --methods learned(-lv)?)? --episodes 100$", c["command"])
                        for t in ("bottles-clutter", "mugs-clutter") for c in load_results("descriptor_mdp")["table_4_1"][t]),
          "the stored clutter cells: 100 episodes each, made by this command (learned cells: with --methods learned[-lv])"),
    Claim("07_learning_pick_and_place", r"which reproduced every cell of the policies stored\s+before exactly",
          lambda m: [(_ch07_learned(t, w)["place_successes"], _ch07_learned(t, w)["grasp_successes"]) for t, w in
                     (("bottles-isolation", "bottles-isolation"), ("bottles-clutter", "bottles-isolation"),
                      ("mugs-isolation", "mugs-isolation"), ("mugs-clutter", "mugs-isolation"))]
          == [(283, 300), (83, 95), (241, 268), (47, 77)]
          and all("--methods learned" in _ch07_learned(t, w)["command"] for t, w in
                  (("bottles-isolation", "bottles-isolation"), ("mugs-clutter", "mugs-isolation"))),
          "re-played isolation-trained cells equal the first evaluation (283/300, 83/100, 241/300, 47/100 placed)"),
    Claim("07_learning_pick_and_place", r"trained only on single bottles, still places most\s?of them and again far "
          r"more than either baseline",
          lambda m: _ch07_ci("learned", "bottles-clutter")[0] > 0.5
          and _ch07_ci("learned", "bottles-clutter")[0] > max(_ch07_ci(b, "bottles-clutter")[1]
                                                              for b in ("shape-primitives", "random")),
          "clutter: learned (trained in isolation) above 0.5 and above both baselines' intervals"),
    Claim("07_learning_pick_and_place", r"it even does better than the dissertation's\s?isolation-trained policy in clutter",
          lambda m: _ch07_ci("learned", "bottles-clutter")[0] > 0.67,
          "clutter: our isolation-trained policy's interval lies above Table 4.1's 0.67"),
    Claim("07_learning_pick_and_place", r"grasps that\s?pinch two bottles at once",
          lambda m: _ch07_cells("bottles-clutter")["learned"]["causes"].get("two objects", 0) > 0
          and _ch07_cells()["learned"]["causes"].get("two objects", 0) == 0,
          "the 'two objects' grasp failure occurs in clutter, not in isolation"),
    Claim("07_learning_pick_and_place", r"--physics-episodes 50`",
          lambda m: load_results("descriptor_mdp_ur5")["command"].endswith("--physics-episodes 50")
          and _ch07_ur5()["n"] == 50,
          "the stored UR5 run was made by this command, 50 episodes"),
    Claim("07_learning_pick_and_place", r"at most eight grasps in\s?\$Q\$ order are tried",
          lambda m: __import__("inspect").signature(
              __import__("pptutor.agents.descriptor_ur5", fromlist=["x"]).DescriptorPolicyOnUR5).parameters[
              "max_tries"].default == 8,
          "DescriptorPolicyOnUR5 tries max_tries = 8 grasps"),
    Claim("07_learning_pick_and_place",
          r"the learned policy of training seed 0 clearly beats the shape-primitives baseline, which in turn\s?clearly beats random choice: "
          r"the ordering of Table 4\.1, with intervals that do not overlap",
          lambda m: _ch07_ci("learned")[0] > _ch07_ci("shape-primitives")[1]
          and _ch07_ci("shape-primitives")[0] > _ch07_ci("random")[1],
          "Wilson intervals: learned above shape primitives above random, no overlap"),
    Claim("07_learning_pick_and_place", r"The\s?random baseline lands a bottle upright about as rarely as the dissertation's did",
          lambda m: _ch07_ci("random")[0] <= 0.02 <= _ch07_ci("random")[1],
          "Table 4.1's 0.02 lies inside our random baseline's Wilson interval"),
    Claim("07_learning_pick_and_place", r"Our learned rate stays below the dissertation's perfect score",
          lambda m: _ch07_ci("learned")[1] < 1.0,
          "the learned rate's Wilson interval ends below 1.00"),
    Claim("07_learning_pick_and_place", r"we trained for 24 rounds of 300 episodes where the dissertation used 70 rounds of\s?1,000",
          lambda m: _ch07_training()["settings"]["rounds"] == 24 and _ch07_training()["settings"]["episodes_per_round"] == 300
          and len(_ch07_training()["history"]) == 24,
          "the stored training record: 24 rounds of 300 episodes"),
    Claim("07_learning_pick_and_place", r"uniform random play earns it in\s+1 of 300 test episodes",
          lambda m: (_ch07_ms()["random"]["place_successes"], _ch07_ms()["random"]["n"]) == (1, 300),
          "multi-step: the random cell is 1 of 300"),
    Claim("07_learning_pick_and_place", r"40 rounds of 300 episodes, a\s+database of 12,000 experiences and \$\\gamma = 0\.98\$",
          lambda m: (lambda st: (st["rounds"], st["episodes_per_round"], st["max_experiences"], st["gamma"])
                     == (40, 300, 12_000, 0.98))(_ch07_ms_training()["settings"])
          and len(_ch07_ms_training()["history"]) == 40,
          "multi-step: the stored training ran 40 rounds of 300 episodes, 12,000 experiences, gamma 0.98"),
    Claim("07_learning_pick_and_place", r"In its 12,000 training episodes the mug reached the box upright 250 times, and\s+"
          r"the greedy policy manages it in 12 of 300 test episodes \(random play: 1 of 300\), far from the "
          r"dissertation's\s+0\.84",
          lambda m: (lambda h, c: sum(x["episodes"] for x in h) == 12_000
                     and sum(round(x["place_success"] * x["episodes"]) for x in h) == 250
                     and (c["place_successes"], c["n"]) == (12, 300)
                     and wilson_interval(c["place_successes"], c["n"])[1] < 0.84)(
              _ch07_ms_training()["history"], _ch07_ms()["learned"]),
          "multi-step: 250 goal places in 12,000 training episodes, 12/300 at test, interval far below 0.84"),
    Claim("07_learning_pick_and_place", r"0\.37 successful ones per test episode against random play's 0\.04, but half of\s+its test "
          r"episodes end with a temporary place that fails",
          lambda m: f"{_ch07_ms()['learned']['temporary_places']:.2f}" == "0.37"
          and f"{_ch07_ms()['random']['temporary_places']:.2f}" == "0.04"
          and 0.45 <= _ch07_ms()["learned"]["causes"]["temporary place failed"] / _ch07_ms()["learned"]["n"] <= 0.55,
          "multi-step: temporary places per test episode 0.37 vs 0.04; 45-55 % end in a failed temporary place"),
    Claim("07_learning_pick_and_place", r"this\s+run took 27 minutes of wall time \(18 of CPU\) on our shared machine, "
          r"and a run of the dissertation's length\s+would take hours",
          lambda m: round(_ch07_ms_training()["wall_seconds"] / 60) == 27 and round(_ch07_ms_training()["cpu_seconds"] / 60) == 18
          and _ch07_ms_training()["cpu_seconds"] * 150_000 / 12_000 > 2 * 3600,
          "multi-step: 27 min wall, 18 min CPU; scaled to 150,000 episodes over two CPU hours"),
    Claim("07_learning_pick_and_place", r"Most of\s?the learned policy's failures are places that release the bottle too high",
          lambda m: (lambda c: c.get("too high", 0) > sum(c.values()) / 2)(_ch07_cells()["learned"]["causes"]),
          "'too high' is more than half of the learned policy's failed episodes"),
    Claim("07_learning_pick_and_place", r"Our shape-primitives baseline\s?does better than the dissertation's",
          lambda m: _ch07_ci("shape-primitives")[0] > 0.43,
          "our shape-primitives Wilson interval lies above Table 4.1's 0.43"),
    Claim("07_learning_pick_and_place", r"its failures are mostly places that drive the bottle into\s?the table .*and up "
          r"guesses that were wrong",
          lambda m: (lambda c: max(c, key=c.get) == "collision" and c.get("collision", 0) > sum(c.values()) / 2
                     and sorted(c, key=c.get)[-2] == "upside down")(_ch07_cells()["shape-primitives"]["causes"]),
          "shape primitives' failures: collision more than half, upside down second"),
    Claim("07_learning_pick_and_place", r"as in the scene above, can be much\s?shorter than the bottle",
          lambda m: (lambda f: f is not None and float(f.group(1)) < 0.8 * float(f.group(2)))(
              re.search(r"fitted cylinder: radius [\d.]+ cm, length ([\d.]+) cm \(bottle: ([\d.]+) cm tall\)", _out07())),
          "printed fit: cylinder length under 80 % of the bottle's height"),
    Claim("07_learning_pick_and_place", r"On the UR5 all but one of the 301 grasps the arm executed held",
          lambda m: (lambda g: (sum(x["k"] for x in g), sum(x["n"] for x in g)) == (300, 301))(
              [_ch07_ur5(t)["summary"]["rows"]["grasp"] for t in UR5_COLUMNS]),
          "UR5: 300 of 301 executed grasps held over the five columns"),
    Claim("07_learning_pick_and_place", r"in the two-step columns the placing errors were mostly objects put down upside down",
          lambda m: all((lambda f: f.get("upside down", 0) > 0 and all(f.get(o, 0) < f["upside down"]
                                                                        for o in ("sideways", "fell over", "tilted")))(
              _ch07_ur5(t)["summary"]["failures"]) for t in UR5_COLUMNS[:4]),
          "UR5 two-step columns: upside down is the most frequent placing failure in each"),
    Claim("07_learning_pick_and_place", r"in 20 of 50 single-bottle episodes none of the eight best grasps\s+could be reached by "
          r"the arm.*\(in clutter\s+this happened in 5 of 50",
          lambda m: _ch07_ur5("bottles-isolation")["summary"]["failures"]["no reachable grasp"] == 20
          and _ch07_ur5("bottles-clutter")["summary"]["failures"]["no reachable grasp"] == 5
          and all(_ch07_ur5(t)["n"] == 50 for t in UR5_COLUMNS),
          "UR5: 20 and 5 episodes of 50 without a reachable grasp"),
    Claim("07_learning_pick_and_place", r"Mugs in clutter beat the simulation\s+by far: 41 of 50 UR5 episodes put a mug upright, "
          r"against 47 of 100 with simulated effects \(single mugs: 43 of 50\s+against 241 of 300\)",
          lambda m: [_ch07_ur5(t)["summary"]["rows"]["entire task"]["k"] for t in ("mugs-clutter", "mugs-isolation")] == [41, 43]
          and [(_ch07_learned(t, "mugs-isolation")["place_successes"], _ch07_learned(t, "mugs-isolation")["n"])
               for t in ("mugs-clutter", "mugs-isolation")] == [(47, 100), (241, 300)]
          and wilson_interval(41, 50)[0] > wilson_interval(47, 100)[1],
          "UR5 mug task counts 41 and 43 of 50; the clutter interval lies above the simulated clutter interval"),
    Claim("07_learning_pick_and_place", r"on both probes every place it approved also stood the object up under physics,\s+"
          r"but some that it rejected worked there too",
          lambda m: all((lambda a: a["both"] > 0 and a["sim_only"] == 0 and a["physics_only"] > 0)(_ch07_probe(t)["place"])
                        for t in ("bottles-isolation", "mugs-isolation")),
          "probe places (bottles and mugs): no simulator-only successes, some physics-only successes"),
    Claim("07_learning_pick_and_place", r"on single bottles it agreed with physics on every grasp the probe\s+executed, while on "
          r"single mugs physics held 8 grasps that it rejected",
          lambda m: (lambda b, g: b["n"] > 0 and b["agree"] == b["n"] and g["physics_only"] == 8 and g["sim_only"] == 0)(
              _ch07_probe("bottles-isolation")["grasp"], _ch07_probe("mugs-isolation")["grasp"]),
          "probe grasps: all agree on bottles; on mugs 8 physics-only, none simulator-only"),
    Claim("07_learning_pick_and_place", r"3 of 50 episodes end with the mug upright in the box \(dissertation 0\.68\)\. The arm\s+"
          r"carries out its temporary places almost without fault \(106 of 107\), but most of its final places put the mug in\s+"
          r"sideways, and 10 episodes ran out of steps",
          lambda m: (lambda u: u["rows"]["entire task"]["k"] == 3 and (u["rows"]["temporary placement"]["k"],
                                                                        u["rows"]["temporary placement"]["n"]) == (106, 107)
                     and u["failures"]["sideways"] > u["rows"]["final placement"]["n"] / 2
                     and u["failures"]["t > t_max"] == 10)(_ch07_ur5("mugs-multistep")["summary"])
          and _ch07_ur5("mugs-multistep")["n"] == 50,
          "UR5 regrasp: 3/50 tasks, 106/107 temporary places, sideways > half the final places, 10 out of steps"),
    Claim("07_learning_pick_and_place", r"the three isolation-trained policies place 283, 132 and 172 of 300\s+"
          r"\(0\.65 ± 0\.26 over seeds\), so only seed 0 beats the shape-primitives baseline's 172, and seed 1's failures are\s+"
          r"nearly all releases too high",
          lambda m: (lambda cs, sp: [c["place_successes"] for c in cs] == [283, 132, 172] and sp["place_successes"] == 172
                     and f"{_np().mean([c['place_successes'] / 300 for c in cs]):.2f}" == "0.65"
                     and f"{_np().std([c['place_successes'] / 300 for c in cs], ddof=1):.2f}" == "0.26"
                     and cs[1]["causes"]["too high"] >= 0.85 * (cs[1]["n"] - cs[1]["place_successes"]))(
              _ch07_seeds("bottles-isolation", "bottles-isolation"), _ch07_cells()["shape-primitives"]),
          "seed cells 283/132/172 of 300, mean 0.65, sample sigma 0.26; shape primitives 172; seed 1: >= 85 % too high"),
    Claim("07_learning_pick_and_place", r"On mugs the seeds agree far better \(241, 229 and 206 of 300\), and all three stay\s+"
          r"well above the baseline's 105",
          lambda m: (lambda cs, sp: [c["place_successes"] for c in cs] == [241, 229, 206] and sp["place_successes"] == 105
                     and all(wilson_interval(c["place_successes"], c["n"])[0] > wilson_interval(105, 300)[1] for c in cs))(
              _ch07_seeds("mugs-isolation", "mugs-isolation"), _ch07_cells("mugs-isolation")["shape-primitives"]),
          "mug seed cells 241/229/206, each interval above the shape-primitives interval of 105/300"),
    Claim("07_learning_pick_and_place", r"bottles seed 1 ended its greedy rounds\s+at 0\.87 on training bottles\. Those rates "
          r"come from only 60 scenes per policy \(20 per round, each replayed 15\s+times\)",
          lambda m: f"{_ch07_greedy('bottles-isolation')[1]:.2f}" == "0.87"
          and (lambda st: st["episodes_per_round"] // st["episodes_per_scene"] == 20 and st["episodes_per_scene"] == 15
               and st["greedy_rounds"] == 3)(_ch07_training()["settings"]),
          "seed 1's greedy rounds average 0.87; 300/15 = 20 scenes per round, 3 greedy rounds"),
    Claim("07_learning_pick_and_place", r"the clutter-trained bottle policies place 265, 108 and 251 single bottles, on\s+"
          r"average no fewer than those trained alone, while the mug policies place 192, 151 and 194",
          lambda m: [c["place_successes"] for c in _ch07_seeds("bottles-isolation", "bottles-clutter")] == [265, 108, 251]
          and [c["place_successes"] for c in _ch07_seeds("mugs-isolation", "mugs-clutter")] == [192, 151, 194]
          and sum(c["place_successes"] for c in _ch07_seeds("bottles-isolation", "bottles-clutter"))
          >= sum(c["place_successes"] for c in _ch07_seeds("bottles-isolation", "bottles-isolation"))
          and sum(c["place_successes"] for c in _ch07_seeds("mugs-isolation", "mugs-clutter"))
          < sum(c["place_successes"] for c in _ch07_seeds("mugs-isolation", "mugs-isolation")),
          "clutter-trained seed cells on single objects; bottle sum >= isolation-trained sum, mug sum below"),
    # -- 10 regrasp planning under perceptual uncertainty ---------------------------------------
    Claim("10_regrasp_under_uncertainty", r"retrains the four networks\s+\(about 12 minutes on our shared two-core machine\)",
          lambda m: 10 <= load_results("uncertain_regrasp_training")["wall_time_s"] / 60 <= 14,
          "the stored training run took 10-14 minutes"),
    Claim("10_regrasp_under_uncertainty", r"and that is where \$U\$ drops",
          lambda m: "their mean U is lower than the rest's: True" in _ch10_out(),
          "in the demo scene the wrongly segmented points have lower mean U"),
    Claim("10_regrasp_under_uncertainty", r"one network trained on 800 scenes for 3000 steps",
          lambda m: load_results("uncertain_regrasp_training")["train_scenes"] == 800
          and load_results("uncertain_regrasp_training")["settings"]["seg_steps"] == 3000,
          "segmentation trained on 800 scenes for 3000 steps"),
    Claim("10_regrasp_under_uncertainty", r"tends to split an object rather than merge two, more so on the blobs of Test-2",
          lambda m: 0 < _ch10_rep("test")["objects_found_minus_true"]["mean"] < _ch10_rep("test2")["objects_found_minus_true"]["mean"],
          "more segments than objects on average, more so on Test-2"),
    Claim("10_regrasp_under_uncertainty", r"the expected calibration error \(the bin-weighted\s+gap\) is about one percent",
          lambda m: _ch10_rep("test")["reliability"]["ece"] < 0.015,
          "test ECE below 0.015"),
    Claim("10_regrasp_under_uncertainty", r"over-states the truth by about a quarter",
          lambda m: 0.2 <= _ch10_rep("test2")["u_bar_mean"] - _ch10_rep("test2")["within_beta_observed"] <= 0.3,
          "Test-2: mean U-bar exceeds the observed within-beta share by 0.2-0.3"),
    Claim("10_regrasp_under_uncertainty", r"Learned segments make completion worse\s+than true segments",
          lambda m: all(_ch10_rep(o)["chamfer_mm_learned_segments"]["median"] > _ch10_rep(o)["chamfer_mm_gt_segments"]["median"]
                        for o in ("test", "test2")),
          "median Chamfer on learned segments above that on true segments, both object sets"),
    Claim("10_regrasp_under_uncertainty", r"On test objects SP ranks grasps best and MC second; all four are better than a coin toss",
          lambda m: (lambda a: a["sp"] > a["mc"] > max(a["gq"], a["cu"]) and min(a.values()) > 0.5)(_ch10_auc("test")),
          "test AUC: SP > MC > GQ, CU > 0.5"),
    Claim("10_regrasp_under_uncertainty", r"GQ, which only reads the nominal completion's normals, falls almost\s+to chance, "
          r"while MC and SP keep part of their edge",
          lambda m: (lambda a: a["gq"] < 0.6 and min(a["mc"], a["sp"]) > 0.65)(_ch10_auc("test2")),
          "Test-2 AUC: GQ below 0.6, MC and SP above 0.65"),
    Claim("10_regrasp_under_uncertainty", r"These AUCs rest on (\d+) and (\d+)\s+grasps",
          lambda m: (int(m.group(1)), int(m.group(2))) == (load_results("uncertain_regrasp_grasp_scores")["test"]["grasps"],
                                                          load_results("uncertain_regrasp_grasp_scores")["test2"]["grasps"]),
          "grasp counts of the score study"),
    Claim("10_regrasp_under_uncertainty", r"takes tens of seconds on a shared core, so each of our canonical cells holds 20 episodes and\s+each packing cell at most 10",
          lambda m: all(c["episodes"] == 20 and 10 <= _median([e["wall_s"] for e in c["records"]]) <= 60
                        for c in _ch10_cells()) and all(c["episodes"] <= 10 for c in _ch10_packing()),
          "every canonical cell has 20 episodes, each cell's median episode wall time 10-60 s"),
    Claim("10_regrasp_under_uncertainty", r"A segmenter\s+with BoNet's interface and 46,473 parameters puts more than four in five points",
          lambda m: load_results("uncertain_regrasp_training")["segmentation"]["parameters"] == 46473
          and _ch10_rep("test")["segmentation_point_accuracy"]["mean"] > 0.8,
          "46,473 parameters; test point accuracy above 0.8"),
    Claim("10_regrasp_under_uncertainty", r"A 0\.93 M-parameter\s+PCN-style completion reaches about 3 mm Chamfer distance on true segments",
          lambda m: round(load_results("uncertain_regrasp_training")["completion"]["parameters"] / 1e6, 2) == 0.93
          and 2.5 <= _ch10_rep("test")["chamfer_mm_gt_segments"]["mean"] <= 3.5,
          "0.93 M parameters; test Chamfer on true segments 2.5-3.5 mm"),
    Claim("10_regrasp_under_uncertainty", r"every cost's place\s+execution success lies between 0\.9 and 1",
          lambda m: all(_ch10_rate(c) >= 0.9 for c in _ch10_cells()),
          "place execution success over found plans at least 0.9 in every canonical cell"),
    Claim("10_regrasp_under_uncertainty", r"at most two of each cost's plans contain a regrasp",
          lambda m: all(sum(p["regrasps"] > 0 for e in c["records"] for p in e["plans"] if p["found"]) <= 2 for c in _ch10_cells()),
          "at most 2 found plans per canonical cell have a temporary place"),
    Claim("10_regrasp_under_uncertainty", r"No\s+uncertainty-aware cost is significantly better than the best baseline",
          lambda m: all(not (p <= 0.05) for p in _ch10_cmp()["p_values"]["place_execution_success"].values()),
          "no MC/CU/SP p-value at or below 0.05"),
    Claim("10_regrasp_under_uncertainty", r"in any of Tables 6\.2, 6\.3, C\.3 and C\.4, on place execution success or on temporary\s+"
          r"place stability \(most of those tests are undefined",
          lambda m: (lambda ps: all(not (p <= 0.05) for p in ps) and sum(p != p for p in ps) > len(ps) / 2)(
              [p for t, o in (("canonical", "test"), ("packing", "test"), ("canonical", "test2"), ("packing", "test2"))
               for row in ur_comparison(t, o)["p_values"].values() for p in row.values()]),
          "no p <= 0.05 in any of the four tables' success rows, and more than half of the tests undefined (NaN)"),
    Claim("10_regrasp_under_uncertainty", r"in about a quarter of the episodes the planner finds\s+none on the perceived clouds, for every cost alike",
          lambda m: all(0.15 <= 1 - c["plan_found"]["k"] / c["plan_found"]["n"] <= 0.35 for c in _ch10_cells()),
          "15-35 % of plans not found in every canonical cell"),
    Claim("10_regrasp_under_uncertainty", r"with about 15 plans per cell, a 95 % interval at a rate of 0\.9 is still\s+about 0\.3 wide",
          lambda m: all(13 <= len(_found(c)) <= 18 for c in _ch10_cells())
          and 0.25 <= (lambda lo, hi: hi - lo)(*__import__("pptutor.stats", fromlist=["w"]).wilson_interval(14, 15)) <= 0.35,
          "13-18 found plans per cell; Wilson width at 14/15 is 0.25-0.35"),
    Claim("10_regrasp_under_uncertainty", r"16 Monte Carlo samples per object",
          lambda m: all(c["settings"]["mc_samples"] == 16 for c in _ch10_cells()),
          "the cells ran with 16 MC samples"),
    Claim("10_regrasp_under_uncertainty", r"even with a 3 mm face tolerance",
          lambda m: all(c["settings"]["face_tolerance_perceived"] == 0.003 for c in _ch10_cells()),
          "perceived clouds planned with a 3 mm face tolerance"),
    Claim("10_regrasp_under_uncertainty", r"Planning on the canonical test scenes takes under three CPU\s+seconds per plan \(median\) with every cost, MC the slowest",
          lambda m: (lambda t: max(t.values()) < 3.0 and max(t, key=t.get) == "mc")(
              {c["cost"]: c["planning_cpu_s"]["median"] for c in _ch10_cells()}),
          "median CPU planning time below 3 s in every canonical cell, highest for MC"),
    Claim("10_regrasp_under_uncertainty", r"MC's 16 shape samples cost about two more seconds before planning starts",
          lambda m: 1.0 <= next(c for c in _ch10_cells() if c["cost"] == "mc")["sampling_time_s"]["median"] <= 3.0,
          "MC's median shape-sampling time per plan is 1-3 s"),
    Claim("10_regrasp_under_uncertainty", r"With the true shapes a plan was found\s+at every attempt and all but one of the plans "
          r"succeeded under physics, packing most of the five\s+objects per episode",
          lambda m: (lambda r: r["plan_found"]["k"] == r["plan_found"]["n"] > 0 and sum(_found(r)) == len(_found(r)) - 1
                     and sum(e["objects_placed"] for e in r["records"]) / len(r["records"]) >= 3)(_ch10_pack("gt")),
          "packing with true shapes: every plan found, all but one successful, at least 3 objects packed per episode"),
    Claim("10_regrasp_under_uncertainty", r"With the learned completion, after true or after learned segmentation\s+"
          r"alike, plans were found at only a small share of the attempts, and without completion at none",
          lambda m: all(_ch10_pack(p)["plan_found"]["k"] <= 0.25 * _ch10_pack(p)["plan_found"]["n"] for p in ("gt-seg", "learned"))
          and _ch10_pack("no-completion")["plan_found"]["k"] == 0,
          "packing: plan found in at most a quarter of attempts with learned completion, never without completion"),
    Claim("10_regrasp_under_uncertainty", r"the same network lets the planner find plans three\s+times in four on the canonical task",
          lambda m: all(0.65 <= c["plan_found"]["k"] / c["plan_found"]["n"] <= 0.85 for c in _ch10_cells()),
          "canonical: plans found in 65-85 % of attempts in every cell"),
    Claim("10_regrasp_under_uncertainty", r"On the Test-2 blobs the planner found a plan at fewer than one\s+attempt in four, with every cost we ran",
          lambda m: len(_ch10_t2()) >= 3 and all(c["plan_found"]["k"] < 0.25 * c["plan_found"]["n"] for c in _ch10_t2()),
          "canonical Test-2: at least 3 cells run, plan found below a quarter of attempts in each"),
    Claim("10_regrasp_under_uncertainty", r"With at most five found plans per cost",
          lambda m: all(len(_found(c)) <= 5 for c in _ch10_t2()),
          "canonical Test-2: at most 5 found plans per cell"),
    Claim("10_regrasp_under_uncertainty", r"a grasp slipped or missed under physics",
          lambda m: all(c["failures"].get("grasp failed", 0) >= 1 for c in _ch10_t2()),
          "canonical Test-2: every cell has at least one physical grasp failure"),
    Claim("10_regrasp_under_uncertainty", r"with learned\s+perception every packing cost we ran found a plan at no more than two of its attempts",
          lambda m: len(_ch10_pack_costs()) >= 2 and all(c["plan_found"]["k"] <= 2 for c in _ch10_pack_costs()),
          "packing, learned perception, test objects: at least 2 costs run, each with at most 2 plans found"),
    Claim("10_regrasp_under_uncertainty", r"Bin packing with Test-2\s+objects \(Table C\.4\) found no plan at all in the episodes we ran, with any cost",
          lambda m: len(_ch10_pack_t2()) >= 2 and all(c["plan_found"]["k"] == 0 for c in _ch10_pack_t2()),
          "packing, Test-2: at least 2 cells run, none found a plan"),
    Claim("10_regrasp_under_uncertainty", r"Every cell of Tables 6\.1–6\.3 and C\.3–C\.4 was run, but at 5 to 20\s+episodes per cell",
          lambda m: all(c is not None and 5 <= c["episodes"] <= 20 for c in _ch10_grid()),
          "every grid cell has a stored result with 5-20 episodes"),
    Claim("10_regrasp_under_uncertainty", r"outside the\s+canonical test table most rates rest on one to four found plans",
          lambda m: (lambda v: sum(1 <= x <= 4 for x in v) > len(v) / 2)(
              [len(_found(c)) for c in _ch10_grid() if not (c["task"] == "canonical" and c["objects"] == "test")]),
          "more than half of the other cells have 1-4 found plans"),
]


# -- helpers of the chapter-10 claims (looked up when a claim runs) ---------------------------------
def _ch10_rep(objects: str) -> dict:
    return load_results("uncertain_regrasp_perception")[objects]


def _ch10_auc(objects: str) -> dict:
    return {c: v["auc"] for c, v in load_results("uncertain_regrasp_grasp_scores")[objects]["costs"].items()}


def _ch10_cells() -> list[dict]:
    """The canonical / test / learned cost-comparison cells that were run."""
    from pptutor.experiments import uncertain_regrasp as ur
    cells = [ur.load_cell("canonical", c, "learned", "test") for c in ur.COST_NAMES]
    return [c for c in cells if c is not None]


def _found(cell: dict) -> list[bool]:
    from pptutor.experiments.uncertain_regrasp import found_successes
    return found_successes(cell)


def _ch10_rate(cell: dict) -> float:
    v = _found(cell)
    return sum(v) / len(v)


def _ch10_cmp() -> dict:
    return ur_comparison("canonical", "test")


def ur_comparison(task: str, objects: str) -> dict:
    from pptutor.experiments.uncertain_regrasp import comparison
    return comparison(task, objects)


def _ch10_out() -> str:
    return output_text("10_regrasp_under_uncertainty")


def _median(values) -> float:
    from statistics import median
    return float(median(values))


def _ch10_pack(perception: str) -> dict:
    from pptutor.experiments.uncertain_regrasp import load_cell
    return load_cell("packing", "step", perception, "test")


def _ch10_t2() -> list[dict]:
    """The canonical / Test-2 cells that were run."""
    from pptutor.experiments import uncertain_regrasp as ur
    cells = [ur.load_cell("canonical", c, "learned", "test2") for c in ur.COST_NAMES]
    return [c for c in cells if c is not None]


def _ch10_packing() -> list[dict]:
    """Every packing cell that was run (any cost, perception and object set)."""
    from pptutor.experiments import uncertain_regrasp as ur
    cells = [ur.load_cell("packing", c, p, o) for c in ur.COST_NAMES for p in ur.PERCEPTIONS for o in ("test", "test2")]
    return [c for c in cells if c is not None]


def _ch10_pack_costs() -> list[dict]:
    """The packing / test / learned cost-comparison cells that were run."""
    from pptutor.experiments import uncertain_regrasp as ur
    cells = [ur.load_cell("packing", c, "learned", "test") for c in ur.COST_NAMES]
    return [c for c in cells if c is not None]


def _ch10_pack_t2() -> list[dict]:
    from pptutor.experiments import uncertain_regrasp as ur
    cells = [ur.load_cell("packing", c, "learned", "test2") for c in ur.COST_NAMES]
    return [c for c in cells if c is not None]


def _ch10_grid() -> list:
    """Every cell of the chapter's tables (None where not run)."""
    from pptutor.experiments import uncertain_regrasp as ur
    return [ur.load_cell(*cell) for cell in ur.grid()]


# -- end of chapter-10 helpers


# -- helpers of the chapter-07 claims (looked up when a claim runs) ---------------------------------
def _out07() -> str:
    return output_text("07_learning_pick_and_place")


def _ch07_training() -> dict:
    return load_results("descriptor_mdp")["training"]["descriptor_mdp_bottles-isolation_s0"]


def _ch07_learned(tested: str, trained_with: str) -> dict:
    """The stored Table 4.1 cell of the learned policy trained on ``trained_with``, tested on ``tested``."""
    (cell,) = [c for c in load_results("descriptor_mdp")["table_4_1"][tested]
               if c["method"] == "learned" and c["trained_with"] == trained_with and c["policy_seed"] == 0]
    return cell


def _ch07_cells(tested: str = "bottles-isolation") -> dict:
    """Stored Table 4.1 cells tested on ``tested``, by method (the policy trained in isolation on the same object)."""
    return {c["method"]: c for c in load_results("descriptor_mdp")["table_4_1"][tested]
            if c["trained_with"] in (None, tested.replace("clutter", "isolation")) and c["policy_seed"] in (0, None)}


def _ch07_ci(method: str, tested: str = "bottles-isolation") -> tuple[float, float]:
    from pptutor.stats import wilson_interval
    c = _ch07_cells(tested)[method]
    return wilson_interval(c["place_successes"], c["n"])


def _ch07_ur5(name: str = "bottles-isolation") -> dict:
    return load_results("descriptor_mdp_ur5")["scenarios"][name]


def _ch07_probe(name: str = "bottles-isolation") -> dict:
    return load_results("descriptor_mdp_ur5")["probe"][name]["agreement"]


def _ch07_lv(tested: str, trained_with: str) -> dict:
    """The stored Table 4.1 cell of the LV policy (training seed 0) trained on ``trained_with``, tested on ``tested``."""
    (cell,) = [c for c in load_results("descriptor_mdp")["table_4_1"][tested]
               if c["method"] == "learned-lv" and c["trained_with"] == trained_with and c["policy_seed"] == 0]
    return cell


UR5_COLUMNS = ("bottles-isolation", "bottles-clutter", "mugs-isolation", "mugs-clutter", "mugs-multistep")


def _np():
    return __import__("numpy")


def _ch07_greedy(name: str):
    """Per training seed (0, 1, 2): mean place success over the greedy (last) rounds of scenario ``name``."""
    tr = load_results("descriptor_mdp")["training"]
    recs = [tr[f"descriptor_mdp_{name}_s{i}"] for i in range(3)]
    return _np().array([_np().mean([h["place_success"] for h in r["history"][-r["settings"]["greedy_rounds"]:]])
                        for r in recs])


def _ch07_seeds(tested: str, trained_with: str) -> list[dict]:
    """The learned cells of training seeds 0, 1, 2 (in that order) trained on ``trained_with``, tested on ``tested``."""
    cells = {c["policy_seed"]: c for c in load_results("descriptor_mdp")["table_4_1"][tested]
             if c["method"] == "learned" and c["trained_with"] == trained_with}
    return [cells[i] for i in range(3)]


def _ch07_ms() -> dict:
    """The stored multi-step cells (tested on mugs-multistep) by method."""
    return {c["method"]: c for c in load_results("descriptor_mdp")["table_4_1"]["mugs-multistep"]}


def _ch07_ms_training() -> dict:
    return load_results("descriptor_mdp")["training"]["descriptor_mdp_mugs-multistep_s0"]


def _ch07_eps_printed() -> list[float]:
    m = re.search(r"epsilon per round, ours \(24 rounds\): \[([^\]]*)\]", _out07())
    return [float(x) for x in m.group(1).split(",")]


def _ch07_band() -> bool:
    """The printed place codes of one grasp: one orientation works in a narrow band, the other never."""
    rows = dict(re.findall(r"^\s*(side|top) place\s*: ([+chusf]{21})$", _out07(), flags=re.M))
    good = [k for k, v in rows.items() if "+" in v]
    if len(rows) != 2 or len(good) != 1:
        return False
    bad = next(k for k in rows if k not in good)
    return bool(re.fullmatch(r"c+\++h+", rows[good[0]])) and rows[good[0]].count("+") <= 6 and set(rows[bad]) <= set("csu")


def _ch07_curve_shape() -> bool:
    h = _ch07_training()["history"]
    placed = [r["place_success"] for r in h]
    greedy = [r["epsilon"] == 0.0 for r in h]
    at_01 = [i for i, r in enumerate(h) if r["epsilon"] == 0.1]
    earlier = [p for p, g in zip(placed, greedy) if not g]
    wobble = any(placed[i] < placed[i - 1] - 0.1 for i in at_01[1:])
    return placed[0] < 0.1 and wobble and min(p for p, g in zip(placed, greedy) if g) > max(earlier)


@pytest.mark.parametrize("claim", CLAIMS, ids=[f"{c.chapter}:{c.why[:40]}" for c in CLAIMS])
def test_claim_is_made_and_supported(claim):
    ok, reason = claim_holds(claim, markdown_text(claim.chapter))
    assert ok, reason


def test_a_false_claim_fails():
    """Edit a true sentence into a false one: the same claim must now fail."""
    number = Claim("demo", r"standard HSA ends at ([\d.]+)",
                   lambda m: abs(float(m.group(1)) - _pegs_run("standard")["final_mean"]) < 0.005,
                   "standard HSA's final greedy return, to 2 decimals")
    true_text = f"After 300k episodes standard HSA ends at {_pegs_run('standard')['final_mean']:.2f} of 3."
    assert claim_holds(number, true_text)[0]
    assert not claim_holds(number, true_text.replace("ends at 2.91", "ends at 3.00"))[0]
    assert not claim_holds(number, "standard HSA learns the optimum.")[0]    # sentence gone: fails too
