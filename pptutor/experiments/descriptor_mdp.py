"""Learning pick-and-place over detected grasps: train Alg 4.2 on every scenario, then Table 4.1 (Gualtieri 2021, Ch. 4).

Run::

    .venv/bin/python -m pptutor.experiments.descriptor_mdp              # train all scenarios, evaluate
    .venv/bin/python -m pptutor.experiments.descriptor_mdp --quick      # tiny sizes, seconds (the test)
    .venv/bin/python -m pptutor.experiments.descriptor_mdp --stage train --scenarios bottles-isolation

Physics (``--stage physics``) plays the learned policies on the UR5 under
pybullet physics (:func:`physics_table`, Table 4.2's rows and the simulator's
agreement) and writes ``assets/results/descriptor_mdp_ur5.json``.

Training (``--stage train``) runs :func:`~pptutor.agents.descriptor_sarsa.train_descriptor_sarsa`
for each scenario, descriptor volume (standard, and LV for the two-step
scenarios) and seed, one after the other, resumable from the last finished
round (state under ``--work``, outside the repository), and writes
``assets/checkpoints/descriptor_mdp_<scenario>[-lv]_s<seed>.pt`` (about
0.6 MB each). Evaluation (``--stage evaluate``) plays fresh episodes on
test-split objects with every method of Table 4.1 and writes
``assets/results/descriptor_mdp.json`` with the settings, seeds, library
version, the command, learning curves (one record per round), wall and CPU
times, and the counts behind every rate.

Sizes, scaled for two CPU cores (the dissertation's in brackets): 24 rounds
[70] of 300 episodes [1000] and 600 SGD steps [5000] of batch 32 [32], at
most 6000 experiences [25 000], descriptors 12 x 24 x 24 [12 x 60 x 60]; the
multi-step scenario 40 rounds [150] of 300 episodes [1000], 12 000 experiences
[50 000], gamma 0.98, and its 42 places are 21 temporary side places on the
table and 21 goal top places into the box (the original code's split).
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from collections import Counter
from dataclasses import asdict
from importlib.metadata import version
from pathlib import Path

import numpy as np

from pptutor.agents.descriptor_baselines import ShapePrimitivesAgent, UniformAgent
from pptutor.agents.descriptor_sarsa import (DescriptorSarsaAgent, SarsaSettings, load_agent, save_agent,
                                             train_descriptor_sarsa)
from pptutor.checks import nonneg_int, one_of, positive_int
from pptutor.envs import descriptor_actions as da
from pptutor.envs.descriptor_mdp import DescriptorMDP
from pptutor.objects.export import cache_dir
from pptutor.paths import CHECKPOINTS, RESULTS, checkpoint_path, save_results
from pptutor.progress import progress
from pptutor.tasks.descriptor_scenes import SCENARIOS, make_scene, scenario

__all__ = ["SCENARIO_NAMES", "METHODS", "FULL", "QUICK", "EVAL_SEED_OFFSET", "settings_for", "checkpoint_name",
           "load_policy", "evaluate", "evaluate_methods", "train", "run", "main"]

SCENARIO_NAMES = tuple(SCENARIOS)
METHODS = ("learned", "learned-lv", "shape-primitives", "random")
TWO_STEP = {"rounds": 24, "episodes_per_round": 300, "episodes_per_scene": 15, "sgd_steps": 600,
            "max_experiences": 6000, "gamma": 1.0, "greedy_rounds": 3}
MULTI_STEP = {"rounds": 40, "episodes_per_round": 300, "episodes_per_scene": 10, "sgd_steps": 600,
              "max_experiences": 12_000, "gamma": 0.98, "greedy_rounds": 4}
FULL = {"two_step": TWO_STEP, "multi_step": MULTI_STEP, "eval_episodes": 300, "train_seeds": [0],
        "physics_episodes": {"two_step": 50, "multi_step": 50}, "probe": ["bottles-isolation", "mugs-isolation"],
        "probe_episodes": 50,
        "lv": ["bottles-isolation", "bottles-clutter", "mugs-isolation", "mugs-clutter"]}
QUICK = {"two_step": {"rounds": 2, "episodes_per_round": 4, "episodes_per_scene": 2, "sgd_steps": 5,
                      "max_experiences": 100, "gamma": 1.0, "greedy_rounds": 1},
         "multi_step": {"rounds": 2, "episodes_per_round": 2, "episodes_per_scene": 2, "sgd_steps": 5,
                        "max_experiences": 100, "gamma": 0.98, "greedy_rounds": 1},
         "eval_episodes": 2, "train_seeds": [0], "lv": ["bottles-isolation"],
         "physics_episodes": {"two_step": 1, "multi_step": 1}, "probe": ["bottles-isolation"], "probe_episodes": 1}
#: evaluation scenes use seeds from here on (training scenes: seed * 10**6 + round * 1000 + k)
EVAL_SEED_OFFSET = 900_000_000


def settings_for(name: str, seed: int = 0, quick: bool = False) -> SarsaSettings:
    """The Alg 4.2 sizes used for scenario ``name`` (two-step or multi-step) and training ``seed``."""
    table = QUICK if quick else FULL
    part = table["multi_step"] if scenario(name).multistep else table["two_step"]
    return SarsaSettings(seed=int(seed), **part)


def checkpoint_name(name: str, lv: bool = False, seed: int = 0, quick: bool = False) -> str:
    """File stem of the stored policy trained on scenario ``name``."""
    return f"descriptor_mdp_{name}{'-lv' if lv else ''}_s{int(seed)}{'_quick' if quick else ''}"


def load_policy(name: str, lv: bool = False, seed: int = 0, folder: Path | None = None, quick: bool = False):
    """(network, meta) of the stored policy trained on ``name`` (see :func:`checkpoint_name`)."""
    path = checkpoint_path(checkpoint_name(name, lv, seed, quick), folder=folder)
    if not path.exists():
        raise FileNotFoundError(f"no stored policy {path}; train it with python -m pptutor.experiments.descriptor_mdp "
                                f"--stage train --scenarios {name}")
    return load_agent(path)


def _agent(method: str, trained_with: str, spec, mdp: DescriptorMDP, seed: int, folder, quick: bool):
    if method in ("learned", "learned-lv"):
        net, _ = load_policy(trained_with, method == "learned-lv", seed, folder, quick)
        return DescriptorSarsaAgent(net, 0.0, rng=0)
    if method == "shape-primitives":
        return ShapePrimitivesAgent(mdp.places, k=1 if spec.n_objects == 1 else 7, rng=0)
    return UniformAgent(mdp.n_places, rng=0)


def _episode(mdp: DescriptorMDP, agent) -> dict:
    obs = mdp.start()
    if len(obs.picks) == 0:
        return {"place": False, "grasp": False, "reward": 0.0, "cause": "no grasps detected", "temporary": 0,
                "steps": 0}
    total, grasp, info = 0.0, False, None
    while True:
        kind, i = agent.choose(obs)
        obs, r, done, info = mdp.step(kind, i)
        total += r
        grasp |= info.grasp_success
        if done:
            break
    cause = info.cause
    if not info.place_success and cause is None:
        cause = "t > t_max"
    return {"place": bool(info.place_success), "grasp": grasp, "reward": total, "cause": cause,
            "temporary": info.temporary_places, "steps": mdp.t}


def evaluate_methods(name: str, entries, seeds, rule: str = "standard", policy_seed: int = 0,
                     folder: Path | None = None, quick: bool = False) -> list[dict]:
    """Evaluate several ``(method, trained_with)`` entries on the same fresh test scenes of ``name``.

    Each seed is one scene (test-split objects, scene seed ``EVAL_SEED_OFFSET + seed``)
    and one greedy episode per entry; see :func:`evaluate` for the keys.
    """
    spec = scenario(name)
    seeds = [int(s) for s in seeds]
    mdp = DescriptorMDP(name, split="test", rule=rule)
    plan = []
    for method, trained in entries:
        one_of("method", method, METHODS)
        trained = name if trained is None else trained
        plan.append((method, trained, _agent(method, trained, spec, mdp, policy_seed, folder, quick)))
    results = [[] for _ in plan]
    for s in progress(seeds, desc=f"evaluate {name}"):
        scene = make_scene(spec, EVAL_SEED_OFFSET + s, "test")
        picks = mdp._picks(scene, [EVAL_SEED_OFFSET + s, 7])
        lv = None
        for k, (method, trained, agent) in enumerate(plan):
            volume = da.LV_PICK_VOLUME if method == "learned-lv" else da.PICK_VOLUME
            if method == "learned-lv" and lv is None:
                lv = da.PickActions(picks.poses, picks.scores,
                                    da.descriptor_stack(scene.points, scene.normals, picks.poses, volume, mdp.shape))
            mdp.volume = volume
            mdp.use_scene(scene, lv if method == "learned-lv" else picks)
            agent.rng = np.random.default_rng([s, k])
            agent.reset()
            results[k].append(_episode(mdp, agent) | {"seed": s})
    out = []
    for (method, trained, _), eps in zip(plan, results):
        n = len(eps)
        places, grasps = sum(e["place"] for e in eps), sum(e["grasp"] for e in eps)
        out.append({"scenario": name, "method": method, "trained_with": trained if method.startswith("learned") else None,
                    "policy_seed": int(policy_seed) if method.startswith("learned") else None, "rule": rule,
                    "n": n, "place_successes": places, "grasp_successes": grasps,
                    "place_success": places / n if n else float("nan"),
                    "grasp_success": grasps / n if n else float("nan"),
                    "temporary_places": float(np.mean([e["temporary"] for e in eps])) if n else float("nan"),
                    "causes": dict(sorted(Counter(e["cause"] for e in eps if e["cause"]).items())),
                    "seeds": seeds})
    return out


def evaluate(scenario: str, method: str, seeds, trained_with: str | None = None, rule: str = "standard",
             policy_seed: int = 0, folder: Path | None = None, quick: bool = False) -> dict:
    """Play one greedy episode of ``method`` per seed on fresh test-split scenes of ``scenario``.

    ``method`` is one of :data:`METHODS`; ``learned``/``learned-lv`` load the
    stored policy trained on ``trained_with`` (default: the same scenario).
    Returns ``place_success`` (rate of goal places), ``grasp_success``, ``n``,
    their counts ``place_successes``/``grasp_successes``, failure ``causes``
    (Table 4.2's names plus the simulator's), mean ``temporary_places``, and the settings.
    """
    return evaluate_methods(scenario, [(method, trained_with)], seeds, rule, policy_seed, folder, quick)[0]


def physics_episode(env, agent, seed: int) -> dict:
    """One UR5 episode under physics (Def 4.2's ending: t_max, a goal place, or a failed grasp or place).

    Returns the task's Table 4.2 counts (``outcome``), the judged events, and
    the effect simulator's prediction for each executed action.
    """
    obs, _ = env.reset(seed=int(seed))
    agent.reset()
    task = env.task
    while True:
        obs, _, terminated, truncated, info = env.step(agent.act(obs))
        ev = info["event"]
        failed = (ev["kind"] in ("grasp", "place", "temporary place") and not ev["success"]) or ev["kind"] == "no-op"
        if terminated or truncated or failed:
            break
    outcome = task.judge().as_dict()
    if failed:   # Def 4.2: the failure ended the episode, not the step limit (the judge counts both otherwise)
        outcome["failures"].pop("t > t_max", None)
    events = [e.as_dict() for e in task.events]
    return {"seed": int(seed), "outcome": outcome, "events": events, "predictions": agent.predictions}


def _agreement(episodes: list[dict]) -> dict:
    """Counts of (predicted, observed) success per action kind, over actions both sides report."""
    out = {}
    for ep in episodes:
        preds = [p for p in ep["predictions"] if "success" in p]
        acts = [e for e in ep["events"] if e["kind"] in ("grasp", "place", "temporary place")]
        for p, e in zip(preds, acts):
            if p["kind"] != e["kind"] and not (p["kind"] in ("place", "temporary place")
                                              and e["kind"] in ("place", "temporary place")):
                continue
            key = "grasp" if e["kind"] == "grasp" else "place"
            said = bool(p["success"] if e["kind"] != "temporary place" else p.get("temporary_ok", p["success"]))
            cell = out.setdefault(key, {"both": 0, "sim_only": 0, "physics_only": 0, "neither": 0})
            cell["both" if said and e["success"] else "sim_only" if said else
                 "physics_only" if e["success"] else "neither"] += 1
    for cell in out.values():
        n = sum(cell.values())
        cell["n"], cell["agree"] = n, cell["both"] + cell["neither"]
    return out


class ProbePolicy:
    """A random probe of the effect simulator: a uniformly random detected grasp, then with probability
    1/2 a place the simulator predicts to succeed for it (from the true scene) and otherwise a uniformly
    random place -- so that the sample holds both predicted successes and predicted failures."""

    def __init__(self, task, rng=0) -> None:
        self.task, self.rng = task, np.random.default_rng(rng)
        self.places = da.place_set(task.spec.goal)
        self._j = 0

    def choose(self, obs, epsilon=None):
        from pptutor.envs.effect_simulator import placed_pose, simulate_grasp, simulate_place
        from pptutor.tasks.descriptor_scenes import ground_truth_scene

        if obs.holding:
            return "place", self._j
        i = int(self.rng.integers(len(obs.picks)))
        self._j = int(self.rng.integers(len(self.places)))
        if self.rng.random() < 0.5:
            movers = [o for o in self.task.objects if o.role == "mover"]
            poses = np.array([self.task.world.object_pose(o.body) for o in movers])
            scene = ground_truth_scene(self.task.spec, 0, "test", [o.obj for o in movers], poses,
                                       np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0))
            g = simulate_grasp(scene, obs.picks.poses[i])
            if g.success:
                T_obj = poses[g.object_index]
                good = [j for j, P in enumerate(self.places.poses)
                        if self.places.is_goal[j] and simulate_place(
                            movers[g.object_index].obj, placed_pose(T_obj, obs.picks.poses[i], P), True,
                            self.places.where[j], "standard", da.BOX_SPOT).success]
                if good:
                    self._j = int(good[self.rng.integers(len(good))])
        return "pick", i


def physics_table(name: str, method: str = "learned", seeds=range(10), policy_seed: int = 0,
                  folder: Path | None = None, quick: bool = False, rule: str = "standard") -> dict:
    """Table 4.2 on the UR5 for scenario ``name``: episode outcomes under physics and the simulator's agreement.

    ``method`` is one of :data:`METHODS` or ``"probe"`` (:class:`ProbePolicy`, for the agreement study).
    """
    from pptutor.agents.descriptor_ur5 import DescriptorPolicyOnUR5
    from pptutor.envs.tabletop import TabletopEnv
    from pptutor.tasks.descriptor_pick_place import DescriptorPickPlace
    from pptutor.tasks.outcome import Outcome, summarize_outcomes

    spec = scenario(name)
    env = TabletopEnv(DescriptorPickPlace(name, rule=rule, split="test"))
    mdp = DescriptorMDP(name, split="test", rule=rule)
    policy = ProbePolicy(env.task) if method == "probe" else _agent(method, name, spec, mdp, policy_seed, folder, quick)
    agent = DescriptorPolicyOnUR5(env.task, policy, da.LV_PICK_VOLUME if method == "learned-lv" else da.PICK_VOLUME)
    t0 = time.perf_counter()
    episodes = []
    try:
        for s in progress([int(x) for x in seeds], desc=f"UR5 {name}"):
            policy.rng = np.random.default_rng([s, 1])
            episodes.append(physics_episode(env, agent, EVAL_SEED_OFFSET + s))
    finally:
        agent.close()
        env.close()
    outcomes = [Outcome(**e["outcome"]) for e in episodes]
    return {"scenario": name, "method": method, "rule": rule, "n": len(episodes),
            "summary": summarize_outcomes(outcomes) if outcomes else {}, "agreement": _agreement(episodes),
            "episodes": episodes, "wall_seconds": time.perf_counter() - t0}


def train(name: str, lv: bool, seed: int, quick: bool, folder: Path | None, work: Path) -> dict:
    """Train (or resume) one policy and store it; returns its learning curve and times."""
    st = settings_for(name, seed, quick)
    mdp = DescriptorMDP(name, split="train", volume=da.LV_PICK_VOLUME if lv else da.PICK_VOLUME)
    stem = checkpoint_name(name, lv, seed, quick)
    t0, c0 = time.perf_counter(), time.process_time()
    net, history = train_descriptor_sarsa(mdp, st, work / stem)
    record = {"scenario": name, "lv": lv, "seed": seed, "settings": asdict(st),
              "history": [asdict(h) for h in history],
              "wall_seconds": float(sum(h.seconds for h in history)),
              "cpu_seconds": float(np.nansum([h.cpu_seconds for h in history])),
              "this_call_wall_seconds": time.perf_counter() - t0, "this_call_cpu_seconds": time.process_time() - c0,
              "descriptor_volume_m": (da.LV_PICK_VOLUME if lv else da.PICK_VOLUME).tolist(),
              "descriptor_shape": list(da.PICK_SHAPE)}
    save_agent(checkpoint_path(stem, folder=folder), net,
               {k: record[k] for k in ("scenario", "lv", "seed", "settings", "descriptor_volume_m", "descriptor_shape")}
               | {"command": "python -m pptutor.experiments.descriptor_mdp --stage train --scenarios " + name})
    return record


def _table(quick: bool, seeds, policy_seed: int, folder, lv_names, scenarios, methods=METHODS) -> dict:
    """Table 4.1 cells: for every tested scenario, every method in ``methods`` (and trained-with scenario with
    a stored policy)."""
    cells = {}

    def stored(method, trained):
        if not method.startswith("learned"):
            return True
        return checkpoint_path(checkpoint_name(trained, method == "learned-lv", policy_seed, quick), folder=folder).exists()

    for tested in scenarios:
        spec = scenario(tested)
        if spec.multistep:
            entries = [("learned", tested), ("random", None)]
        else:
            other = tested.replace("isolation", "clutter") if "isolation" in tested else tested.replace("clutter", "isolation")
            entries = [("learned", tested), ("learned", other)]
            entries += [("learned-lv", t) for t in (tested, other) if t in lv_names]
            entries += [("shape-primitives", None), ("random", None)]
        entries = [e for e in entries if stored(*e) and e[0] in methods]
        cells[tested] = evaluate_methods(tested, entries, seeds, policy_seed=policy_seed, folder=folder, quick=quick)
    return cells


def run(quick: bool = False, out: Path | None = RESULTS, seeds=None, checkpoints: Path | None = None,
        scenarios=SCENARIO_NAMES, stage: str = "all", work: Path | None = None,
        variants=("std", "lv"), train_seeds=None, methods=METHODS, physics_episodes: int | None = None,
        command: str | None = None, policy_seed: int | None = None) -> dict:
    """Train every policy (``stage`` "train" or "all") and evaluate Table 4.1 ("evaluate" or "all").

    ``seeds`` are the evaluation episodes (default 0..299; ``quick``: 0..1);
    ``checkpoints`` the folder for policies (default :data:`~pptutor.paths.CHECKPOINTS`);
    ``methods`` the methods to evaluate (their cells replace stored ones, the others are kept);
    ``variants`` which descriptor volumes to train ("std", "lv"); ``train_seeds`` the
    training seeds (default ``[0]``; extra seeds give the learning curves their spread);
    ``command`` is recorded as the command that made the results (default: the plain CLI call);
    ``physics_episodes`` replaces the UR5 episode counts of the physics stage (learned policy and probe alike);
    ``policy_seed`` the training seed of the learned policies that the evaluate stage plays (default: the
    first training seed, 0); cells are kept per (method, trained_with, policy_seed);
    results go to ``out``/descriptor_mdp[_quick].json (``out=None`` writes nothing).
    """
    table = QUICK if quick else FULL
    if physics_episodes is not None:
        n_ur5 = positive_int("physics_episodes", physics_episodes)
        table = table | {"physics_episodes": {"two_step": n_ur5, "multi_step": n_ur5}, "probe_episodes": n_ur5}
    one_of("stage", stage, ("train", "evaluate", "physics", "all"))
    policy_seed = None if policy_seed is None else nonneg_int("policy_seed", policy_seed)
    seeds = list(range(table["eval_episodes"])) if seeds is None else [int(s) for s in seeds]
    folder = Path(checkpoints) if checkpoints is not None else CHECKPOINTS
    work = Path(work) if work is not None else cache_dir() / "descriptor_mdp"
    stem = "descriptor_mdp_quick" if quick else "descriptor_mdp"
    prev = {}
    if out is not None and (Path(out) / f"{stem}.json").exists():
        prev = json.loads((Path(out) / f"{stem}.json").read_text())
    command = command or "python -m pptutor.experiments.descriptor_mdp" + (" --quick" if quick else "")
    report = {"command": command,
              "library_version": version("pptutor"), "settings": table, "eval_seeds": seeds,
              "eval_seed_offset": EVAL_SEED_OFFSET, "training": prev.get("training", {}),
              "table_4_1": prev.get("table_4_1", {})}
    # every command that wrote into this file, oldest first (cells of earlier commands are kept)
    report["commands"] = [c for c in prev.get("commands", [prev["command"]] if "command" in prev else [])] + [command]
    t0 = time.perf_counter()
    if stage in ("train", "all"):
        for name in scenarios:
            for lv in (False, True):
                if (lv and name not in table["lv"]) or ("lv" if lv else "std") not in variants:
                    continue
                for seed in (table["train_seeds"] if train_seeds is None else [int(t) for t in train_seeds]):
                    rec = train(name, lv, seed, quick, folder, work)
                    report["training"][checkpoint_name(name, lv, seed)] = rec
                    if out is not None:
                        save_results(stem, report, Path(out))
    if stage in ("evaluate", "all"):
        pseed = table["train_seeds"][0] if policy_seed is None else policy_seed
        new = _table(quick, seeds, pseed, folder, table["lv"], scenarios, methods)

        def key(c):
            return c["method"], c["trained_with"], c.get("policy_seed", 0 if c["method"].startswith("learned") else None)

        for tested, cells in new.items():
            keys = {key(c) for c in cells}
            kept = [c for c in report["table_4_1"].get(tested, []) if key(c) not in keys]
            report["table_4_1"][tested] = kept + [c | {"command": command} for c in cells]
    report["wall_time_s"] = time.perf_counter() - t0
    if out is not None and stage != "physics":
        save_results(stem, report, Path(out))
    if stage in ("physics", "all"):
        report["table_4_2"] = physics_report(quick, scenarios, folder, table, out, command)
    return report


def physics_report(quick: bool, scenarios, folder, table: dict, out: Path | None, command: str | None = None) -> dict:
    """Table 4.2 on the UR5 for every scenario with a stored policy; writes ``descriptor_mdp_ur5[_quick].json``."""
    stem = "descriptor_mdp_ur5_quick" if quick else "descriptor_mdp_ur5"
    path = None if out is None else Path(out) / f"{stem}.json"
    rep = json.loads(path.read_text()) if path is not None and path.exists() else {
        "library_version": version("pptutor"), "eval_seed_offset": EVAL_SEED_OFFSET, "scenarios": {}}
    rep["command"] = command or "python -m pptutor.experiments.descriptor_mdp --stage physics" + (" --quick" if quick else "")
    rep["settings"] = {k: table[k] for k in ("physics_episodes", "probe", "probe_episodes") if k in table}
    for name in scenarios:
        ckpt = checkpoint_path(checkpoint_name(name, False, table["train_seeds"][0], quick), folder=folder)
        if not ckpt.exists():
            continue
        n = table["physics_episodes"]["multi_step" if scenario(name).multistep else "two_step"]
        rep["scenarios"][name] = physics_table(name, "learned", range(n), table["train_seeds"][0], folder,
                                               quick) | {"command": rep["command"]}
        if name in table["probe"]:
            rep.setdefault("probe", {})[name] = physics_table(name, "probe", range(n, n + table["probe_episodes"]),
                                                             quick=quick) | {"command": rep["command"]}
        rep["library_version"] = version("pptutor")
        if path is not None:
            save_results(stem, rep, Path(out))
    return rep


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="tiny sizes (seconds), what the test runs")
    ap.add_argument("--stage", default="all", choices=("train", "evaluate", "physics", "all"))
    ap.add_argument("--scenarios", nargs="+", default=list(SCENARIO_NAMES), choices=SCENARIO_NAMES)
    ap.add_argument("--episodes", type=int, default=None, help="evaluation episodes per cell (default 300)")
    ap.add_argument("--out", default=str(RESULTS), help="folder for descriptor_mdp.json")
    ap.add_argument("--checkpoints", default=str(CHECKPOINTS), help="folder for the policies")
    ap.add_argument("--work", default=None, help="folder for resumable training state (default: the object cache)")
    ap.add_argument("--variants", nargs="+", default=["std", "lv"], choices=("std", "lv"),
                    help="descriptor volumes to train")
    ap.add_argument("--train-seeds", nargs="+", type=int, default=None, help="training seeds (default 0)")
    ap.add_argument("--methods", nargs="+", default=list(METHODS), choices=METHODS, help="methods to evaluate")
    ap.add_argument("--policy-seed", type=int, default=None,
                    help="training seed of the learned policies to evaluate (default 0)")
    ap.add_argument("--physics-episodes", type=int, default=None,
                    help="UR5 episodes per scenario and for the probe in the physics stage (default 50, as stored)")
    args = ap.parse_args(argv)
    seeds = None if args.episodes is None else range(args.episodes)
    report = run(args.quick, Path(args.out), seeds, Path(args.checkpoints), args.scenarios, args.stage,
                 None if args.work is None else Path(args.work), args.variants, args.train_seeds, args.methods,
                 args.physics_episodes, "python -m pptutor.experiments.descriptor_mdp " + " ".join(
                     sys.argv[1:] if argv is None else argv), args.policy_seed)
    for name, rec in report["training"].items():
        last = rec["history"][-1]
        print(f"{name}: last round place success {last['place_success']:.2f}, "
              f"{rec['wall_seconds'] / 60:.1f} min wall, {rec['cpu_seconds'] / 60:.1f} min CPU", file=sys.stderr)
    for tested, cells in report["table_4_1"].items():
        for c in cells:
            who = c["method"] + (f" ({c['trained_with']}, seed {c['policy_seed']})" if c["trained_with"] else "")
            print(f"{tested:18s} {who:40s} {c['place_successes']:4d}/{c['n']} placed, {c['grasp_successes']} grasped")
    return 0


if __name__ == "__main__":
    sys.exit(main())
