"""Deep HSA experiments: upright pegs, bottles on coasters, 6-DoF block on block (Gualtieri 2021, Sec. 5.3.2-5.3.4).

Train one configuration and seed per process (so seeds run in parallel)::

    python -m pptutor.experiments.deep_hsa --domain pegs --levels 3 --seed 0
    python -m pptutor.experiments.deep_hsa --domain pegs --levels 3 --zd small --seeds 0 1 2
    python -m pptutor.experiments.deep_hsa --domain bottles --clutter --seed 0
    python -m pptutor.experiments.deep_hsa --domain 6dof --seed 0
    python -m pptutor.experiments.deep_hsa --domain pegs --levels 1 --seed 0 --stop-at 500   # a short run
    python -m pptutor.experiments.deep_hsa --summary      # re-evaluate every stored policy
    python -m pptutor.experiments.deep_hsa --summary --only pegs_L1_standard_ideal@e500   # merge one entry

Each run is resumable (its whole state goes to ``build/deep_hsa/`` every few
hundred episodes; start the same command again to continue) and writes

* ``assets/checkpoints/deep_hsa_<config>_s<seed>.pt`` -- the trained weights and settings (< 5 MB);
* ``assets/results/deep_hsa_<config>_s<seed>.json`` -- the learning curve (mean return per
  segment of episodes, wall time), the settings, seed, library version and command.

``--seeds`` runs several seeds, each in its own process (``--jobs`` at a
time). ``--summary`` (what :func:`run` does) evaluates every stored policy
greedily on held-out scenes and writes ``assets/results/deep_hsa.json``, the
file chapter 08 reads.

Sizes are set for two shared CPU cores and stated beside the dissertation's
in :data:`TRAINING` and in the chapter; :func:`evaluate` is the one entry
point the chapter's tables use.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from dataclasses import asdict
from pathlib import Path
from typing import Sequence

import numpy as np
import torch

from pptutor.checks import boolean, integer, one_of, seed as check_seed
from pptutor.hsa.deep import DeepHSA
from pptutor.hsa.deep_training import Trainer, TrainSettings, evaluate_policy, train
from pptutor.paths import CHECKPOINTS, RESULTS, ROOT, checkpoint_path, load_results, results_path, save_results
from pptutor.progress import progress
from pptutor.stats import mean_interval, mean_std

DOMAINS = ("pegs", "bottles", "6dof")
WORK = ROOT / "build" / "deep_hsa"
#: first scene seed of the held-out evaluation episodes (training scenes come from SeedSequence([seed, i]))
EVAL_SEED0 = 10 ** 8
#: network widths for two CPU cores (pptutor.hsa.qnets.WIDTHS is the default of the library)
WIDTHS = (8, 16, 16)

#: training schedule per domain (the dissertation: 100,000 episodes for pegs, 200,000 for bottles,
#: 96 GPU hours for 6-DoF; experience memories of 50,000 per network, 1 epoch per 1,000 episodes).
#: ``weight_decay`` is Adam's L2 penalty: 0 here, where the dissertation used 1e-4 (with a ten times smaller
#: step size). With 1e-4 and ``lr`` 1e-3, pegs seed 1 collapsed to near-zero networks; that run and its seed-0
#: twin are kept as ``deep_hsa_wd1e-4_pegs_L3_s{0,1}`` (their records say ``weight_decay: 1e-4``).
#: Pegs drops the step size to 1e-4 (the dissertation's) for its last 5,000 episodes (``decay_at``); the three
#: runs without the drop are kept as ``deep_hsa_lr1e-3_pegs_L3_s{0,1,2}``. Two changes tried on top of the drop
#: did not help and are kept with their commands: replay memories of 20,000 from the drop on
#: (``deep_hsa_grow_pegs_L3_s*``) and networks twice as wide (``deep_hsa_w16_pegs_L3_s*``).
TRAINING = {
    "pegs": dict(episodes=20000, explore=600, greedy=1000, steps=3, batch=32, capacity=5000, lr=1e-3,
                 weight_decay=0.0, decay_at=15000, decay=0.1),
    "bottles": dict(episodes=8000, explore=1500, greedy=500, steps=2, batch=32, capacity=6000, lr=1e-3,
                    weight_decay=0.0),
    "6dof": dict(episodes=12800, explore=1000, greedy=600, steps=2, batch=32, capacity=5000, lr=1e-3,
                 weight_decay=0.0),
}
#: the comparisons of Fig. 5.9 and Table 5.3 (every pegs configuration but L = 3 / standard / ideal) stop here,
#: after the first SHORT_EPISODES episodes of the pegs schedule (exploring throughout, as the main runs then)
SHORT_EPISODES = 3000
#: the L = 3 / standard / ideal runs store their policies at these episodes (comparisons at equal length)
SNAPSHOTS = (1500, SHORT_EPISODES)
QUICK = dict(episodes=12, explore=6, greedy=2, steps=1, batch=8, capacity=200, lr=1e-3, weight_decay=0.0)


def _library_version() -> dict:
    from importlib.metadata import PackageNotFoundError, version  # noqa: PLC0415
    try:
        pkg = version("pptutor")
    except PackageNotFoundError:  # pragma: no cover
        pkg = None
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True,
                                timeout=10).stdout.strip() or None
    except (OSError, subprocess.SubprocessError):  # pragma: no cover
        commit = None
    return {"pptutor": pkg, "git_commit": commit}


# -- configurations ---------------------------------------------------------------------------------
def config(domain: str, levels: int = 3, variant: str = "standard", zd: str = "ideal", clutter: bool = False,
           **_) -> dict:
    """The checked settings of one configuration, with its file-name ``name``."""
    domain = one_of("domain", domain, DOMAINS)
    variant = one_of("variant", variant, ("standard", "lookahead"))
    zd = one_of("zd", zd, ("small", "ideal", "large"))
    clutter = boolean("clutter", clutter)
    if domain == "pegs":
        levels = integer("levels", levels, 1, 3)
        name = f"pegs_L{levels}_{variant}_{zd}"
    else:
        if variant != "standard" or zd != "ideal":
            raise ValueError(f"the {domain} domain is run with standard HSA and its ideal z/d only")
        levels = 4 if domain == "bottles" else 6
        name = f"bottles_{'clutter' if clutter else 'clean'}" if domain == "bottles" else "6dof_blocks"
    return {"domain": domain, "levels": levels, "variant": variant, "zd": zd, "clutter": clutter, "name": name}


def build(cfg: dict, split: str = "train", distractors: int | None = None):
    """(hierarchy, domain, DeepHSA keyword arguments) of configuration ``cfg``."""
    if cfg["domain"] == "pegs":
        from pptutor.envs.sme_pegs import PegsDomain, pegs_hierarchy  # noqa: PLC0415
        return pegs_hierarchy(cfg["levels"], cfg["zd"]), PegsDomain(), {"include_time": False}
    if cfg["domain"] == "bottles":
        from pptutor.envs.sme_bottles import BottlesDomain, bottles_hierarchy  # noqa: PLC0415
        n_d = (3 if cfg["clutter"] else 0) if distractors is None else distractors
        return bottles_hierarchy(), BottlesDomain(split=split, distractors=n_d), {"include_time": True}
    from pptutor.envs.sme_blocks import BlocksDomain, blocks_hierarchy  # noqa: PLC0415
    return blocks_hierarchy(), BlocksDomain(split=split), {"include_time": False}


def _agent(cfg: dict, hierarchy, kwargs: dict, seed: int, capacity: int, lr: float,
           weight_decay: float) -> DeepHSA:
    return DeepHSA(hierarchy, cfg["variant"], seed=seed, lr=lr, weight_decay=weight_decay, capacity=capacity,
                   widths=WIDTHS, t_max=4 if cfg["domain"] != "6dof" else 2, **kwargs)


def _segments(values, size: int) -> list[float]:
    v = np.asarray(values, dtype=float)
    return [float(np.nanmean(v[k:k + size])) for k in range(0, len(v), size)]


def _command(cfg: dict, seed: int, quick: bool) -> str:
    """The command line that trains ``cfg`` with ``seed``, as stored in its results."""
    return (f"python -m pptutor.experiments.deep_hsa --domain {cfg['domain']}"
            + (f" --levels {cfg['levels']}" if cfg["domain"] == "pegs" else "")
            + (f" --variant {cfg['variant']}" if cfg["variant"] != "standard" else "")
            + (f" --zd {cfg['zd']}" if cfg["zd"] != "ideal" else "")
            + (" --clutter" if cfg["clutter"] else "") + f" --seed {seed}" + (" --quick" if quick else ""))


# -- training ---------------------------------------------------------------------------------------
def train_one(cfg: dict, seed: int, quick: bool = False, out: Path = RESULTS, checkpoints: Path = CHECKPOINTS,
              work: Path = WORK, show_progress: bool = True, stop_at: int | None = None) -> dict:
    """Train configuration ``cfg`` with ``seed`` (resumable); write its checkpoint and learning curve.

    ``stop_at``: train only the first ``stop_at`` episodes of the schedule (own resumable state) and write
    the snapshot checkpoint ``..._e<stop_at>.pt`` (for a snapshot a resumed run skipped past) and its
    learning curve ``deep_hsa_<config>_s<seed>_e<stop_at>.json`` (a short run of a costly configuration).
    """
    seed = check_seed("seed", seed)
    torch.set_num_threads(1)
    torch.use_deterministic_algorithms(True)
    sched = dict(QUICK if quick else TRAINING[cfg["domain"]])
    capacity, lr, wd = sched.pop("capacity"), sched.pop("lr"), sched.pop("weight_decay")
    main_run = cfg["domain"] != "pegs" or (cfg["levels"], cfg["variant"], cfg["zd"]) == (3, "standard", "ideal")
    if not quick and not main_run:
        # the first SHORT_EPISODES episodes of the main schedule, exactly (no greedy tail), so that they
        # compare with the main runs' snapshot at that episode
        sched["episodes"], sched["greedy"] = SHORT_EPISODES, 0
    settings = TrainSettings(**sched)
    milestones = SNAPSHOTS if (not quick and cfg["domain"] == "pegs" and main_run) else ()
    milestone = None
    if stop_at is not None:
        milestone = integer("stop_at", stop_at, 1, settings.episodes)
        milestones = (milestone,)
    hierarchy, domain, kwargs = build(cfg)
    agent = _agent(cfg, hierarchy, kwargs, seed, capacity, lr, wd)
    stem = f"deep_hsa_{cfg['name']}{'_quick' if quick else ''}_s{seed}"
    Path(work).mkdir(parents=True, exist_ok=True)
    state = Path(work) / f"{stem}.state.pt"
    snapshots = {m: checkpoint_path(f"{stem}_e{m}", ".pt", checkpoints) for m in milestones}
    snapshot = snapshots.get(milestone)

    def at_episode(trainer) -> None:
        path = snapshots.get(trainer.episode)
        if path is not None and not path.exists():
            path.parent.mkdir(parents=True, exist_ok=True)
            torch.save({"config": cfg, "seed": seed, "widths": list(WIDTHS), "episode": trainer.episode,
                        "weight_decay": wd, "agent": agent.state_dict()}, path)

    if stop_at is not None:
        # the same schedule and scenes as the full run, cut at ``stop_at`` (own state file)
        trainer = Trainer(agent, domain, settings, seed, Path(work) / f"{stem}_e{milestone}.state.pt")
        todo = range(trainer.episode, milestone)
        for _ in (progress(todo, desc=f"{stem}_e{milestone}", initial=trainer.episode, total=milestone)
                  if show_progress else todo):
            trainer.step()
            at_episode(trainer)
            if trainer.episode % 200 == 0:
                trainer.save()
        trainer.save()
        log = trainer.log
        seg = max(1, min(100, milestone // 10))
        record = {"config": cfg, "seed": seed, "training": asdict(settings), "stop_at": milestone,
                  "capacity": capacity, "lr": lr, "weight_decay": wd, "widths": list(WIDTHS), "n_px": hierarchy.n_px,
                  "outputs_per_stage": hierarchy.n_outputs(False), "segment": seg,
                  "return_segments": _segments(log.returns, seg),
                  "epsilon_segments": _segments(log.epsilons, seg),
                  "wall_segments": [float(log.wall[min(k + seg, len(log.wall)) - 1])
                                    for k in range(0, len(log.wall), seg)],
                  "wall_seconds": float(log.wall[-1]), "snapshot": snapshot.name,
                  "command": _command(cfg, seed, quick) + f" --stop-at {milestone}", "version": _library_version()}
        save_results(f"{stem}_e{milestone}", record, out)
        return record
    log = train(agent, domain, settings, seed=seed, state_path=state, save_every=200 if not quick else 5,
                show_progress=show_progress, desc=stem, on_episode=at_episode)
    seg = max(1, min(100, settings.episodes // 10))
    greedy = np.asarray(log.returns[settings.episodes - settings.greedy:]) if settings.greedy else np.zeros(0)
    command = _command(cfg, seed, quick)
    record = {"config": cfg, "seed": seed, "training": asdict(settings), "capacity": capacity, "lr": lr,
              "weight_decay": wd,
              "widths": list(WIDTHS), "n_px": hierarchy.n_px, "outputs_per_stage": hierarchy.n_outputs(False),
              "segment": seg, "return_segments": _segments(log.returns, seg),
              "wall_segments": [float(log.wall[min(k + seg, len(log.wall)) - 1]) for k in range(0, len(log.wall), seg)],
              "greedy_mean_return": float(greedy.mean()) if len(greedy) else None,
              "wall_seconds": float(log.wall[-1]), "command": command, "version": _library_version()}
    ck = checkpoint_path(stem, ".pt", checkpoints)
    ck.parent.mkdir(parents=True, exist_ok=True)
    torch.save({"config": cfg, "seed": seed, "widths": list(WIDTHS), "capacity": capacity, "lr": lr,
                "weight_decay": wd,
                "agent": agent.state_dict(), "command": command}, ck)
    save_results(stem, record, out)
    return record


# -- evaluation -------------------------------------------------------------------------------------
def _stem(cfg: dict, seed: int, quick: bool = False, snapshot: int | None = None) -> str:
    return f"deep_hsa_{cfg['name']}{'_quick' if quick else ''}_s{seed}" + (f"_e{snapshot}" if snapshot else "")


def load_policy(cfg: dict, seed: int, quick: bool = False, checkpoints: Path = CHECKPOINTS,
                snapshot: int | None = None) -> DeepHSA:
    """The stored policy of configuration ``cfg`` trained with ``seed`` (at episode ``snapshot`` if given)."""
    stem = _stem(cfg, seed, quick, snapshot)
    path = checkpoint_path(stem, ".pt", checkpoints)
    if not path.exists():
        raise FileNotFoundError(f"no stored policy {path}; train it with {_train_command(cfg, seed, quick)}")
    state = torch.load(path, weights_only=False)
    hierarchy, _, kwargs = build(cfg)
    agent = DeepHSA(hierarchy, cfg["variant"], seed=seed, widths=tuple(state["widths"]), capacity=1,
                    t_max=4 if cfg["domain"] != "6dof" else 2, **kwargs)
    agent.load_state_dict(state["agent"])
    return agent


def _train_command(cfg: dict, seed: int, quick: bool) -> str:
    return (f"python -m pptutor.experiments.deep_hsa --domain {cfg['domain']} --levels {cfg['levels']} "
            f"--variant {cfg['variant']} --zd {cfg['zd']}{' --clutter' if cfg['clutter'] else ''} --seed {seed}"
            f"{' --quick' if quick else ''}")


def stored_seeds(cfg: dict, quick: bool = False, checkpoints: Path = CHECKPOINTS,
                 snapshot: int | None = None) -> list[int]:
    """Training seeds with a stored checkpoint for ``cfg`` (of the snapshot at episode ``snapshot`` if given)."""
    stem = f"deep_hsa_{cfg['name']}{'_quick' if quick else ''}_s"
    tail = f"_e{snapshot}" if snapshot else ""
    out = []
    for p in Path(checkpoints).glob(stem + "*.pt"):
        mid = p.stem[len(stem):]
        if tail and mid.endswith(tail):
            mid = mid[:-len(tail)]
        elif tail:
            continue
        if mid.isdigit():
            out.append(int(mid))
    return sorted(out)


def evaluate(domain: str, seeds: Sequence[int] = range(100), *, levels: int = 3, variant: str = "standard",
             zd: str = "ideal", clutter: bool = False, test_clutter: bool | None = None, physics: bool = False,
             policies: Sequence[int] | None = None, top_n: int = 1, n_trials: int = 1, split: str = "test",
             quick: bool = False, checkpoints: Path = CHECKPOINTS, snapshot: int | None = None) -> dict:
    """Run stored policies greedily on the fresh episodes ``seeds`` (offset by :data:`EVAL_SEED0`).

    ``domain`` and ``levels``/``variant``/``zd``/``clutter`` pick the
    configuration; ``policies``: training seeds to evaluate (default: all
    stored); ``test_clutter``: distractors at test time (default: as trained);
    ``split``: bottles from the held-out "test" split or the "train" pool;
    ``physics``: run on the UR5 task environment instead of the geometric
    domain (:mod:`pptutor.agents.deep_hsa`); ``top_n``/``n_trials``: the
    sampling of Eq. 5.3 / Sec. 5.3.4; ``snapshot``: the policies stored at
    that training episode instead of the final ones. Returns ``mean_return`` (over all
    episodes) with ``return_interval`` (its 95 % t interval over episodes), ``return_mean_std`` (mean and
    sigma over policies),
    ``grasp_success``/``place_success`` (rates over attempts, with the counts
    ``grasp_k``/``grasp_n``/``place_k``/``place_n``), ``failures`` (why the unrewarded move-effects
    failed, summed over policies), ``repeated_failures`` (failed grasps that repeated the failed pose just
    before, :func:`pptutor.hsa.deep_training.repeated_failures`; None on the UR5), ``n`` (episodes) and
    per-policy records.
    """
    cfg = config(domain, levels, variant, zd, clutter)
    seeds = [int(s) for s in seeds]
    if not seeds:
        raise ValueError("seeds must name at least one episode")
    policies = stored_seeds(cfg, quick, checkpoints, snapshot) if policies is None else [int(p) for p in policies]
    if not policies:
        raise FileNotFoundError(f"no stored policy for {cfg['name']}; train one with {_train_command(cfg, 0, quick)}")
    torch.set_num_threads(1)
    per_policy = []
    for p in policies:
        agent = load_policy(cfg, p, quick, checkpoints, snapshot)
        if physics:
            from pptutor.agents.deep_hsa import evaluate_on_task  # noqa: PLC0415
            rec = evaluate_on_task(agent, cfg, [EVAL_SEED0 + s for s in seeds], test_clutter=test_clutter,
                                   top_n=top_n)
        else:
            n_d = None if test_clutter is None else (3 if test_clutter else 0)
            _, dom, _ = build(cfg, split=split, distractors=n_d)
            rec = evaluate_policy(agent, dom, [EVAL_SEED0 + s for s in seeds], top_n=top_n, n_trials=n_trials)
        rec["policy"] = p
        per_policy.append(rec)
    keys = ("grasp_attempts", "grasp_successes", "place_attempts", "place_successes", "objects_placed",
            "task_successes")
    tot = {k: int(sum(r[k] for r in per_policy)) for k in keys}
    returns = [x for r in per_policy for x in r["returns"]]
    failures: dict[str, int] = {}
    for r in per_policy:
        for k, v in r.get("failures", {}).items():
            failures[k] = failures.get(k, 0) + int(v)
    m, s = mean_std([r["mean_return"] for r in per_policy])
    return {"config": cfg, "physics": bool(physics), "n": len(returns), "policies": policies,
            "mean_return": float(np.mean(returns)), "return_interval": list(mean_interval(returns)[1:]),
            "return_mean_std": [m, s],
            "grasp_success": tot["grasp_successes"] / max(tot["grasp_attempts"], 1),
            "place_success": tot["place_successes"] / max(tot["place_attempts"], 1),
            "grasp_k": tot["grasp_successes"], "grasp_n": tot["grasp_attempts"],
            "place_k": tot["place_successes"], "place_n": tot["place_attempts"],
            "objects_placed_mean": tot["objects_placed"] / len(returns),
            "objects_placed_std": float(np.std([x for r in per_policy for x in r.get("placed", [])]))
            if all("placed" in r for r in per_policy) else None,
            "task_k": tot["task_successes"], "failures": failures,
            "repeated_failures": int(sum(r["repeated_failures"] for r in per_policy))
            if all("repeated_failures" in r for r in per_policy) else None, "per_policy": [
                {k: v for k, v in r.items() if k != "returns"} for r in per_policy]}


def grasp_comparison(seeds: Sequence[int] = range(100), policies: Sequence[int] | None = None, trials=(1, 10),
                     gpd_samples: int = 500, quick: bool = False, checkpoints: Path = CHECKPOINTS) -> dict:
    """Table 5.6 for blocks: grasp success of HSA (``trials``-trial sampling) and of the chapter 05 detector.

    Each scene of :class:`pptutor.envs.hsa_tasks.SquareBlockOnBlock` (test
    blocks) is rendered by the two depth cameras; both methods see the same
    sensed cloud (table points removed). The detector samples
    ``gpd_samples`` candidates and its highest-scoring one is judged; HSA's
    6-DoF policy picks one grasp per trial count. A grasp is judged on the
    blocks' complete surfaces at their settled poses
    (:meth:`pptutor.envs.sme_blocks.BlocksDomain.grasp_check`): antipodal
    within the 30-degree cone ("A") and, in addition, free of the table and
    the other block ("A and CF"). Returns counts per method.
    """
    from pptutor.agents.deep_hsa import scene_points  # noqa: PLC0415
    from pptutor.envs.hsa_tasks import SquareBlockOnBlock  # noqa: PLC0415
    from pptutor.envs.sme_blocks import BlocksDomain  # noqa: PLC0415
    from pptutor.grasping.classifier import load_checkpoint  # noqa: PLC0415
    from pptutor.grasping.detector import detect_grasps_in_cloud  # noqa: PLC0415
    from pptutor.hsa.sampling import n_trial  # noqa: PLC0415
    from pptutor.perception.sensing import cloud_from_observation  # noqa: PLC0415

    cfg = config("6dof")
    policies = stored_seeds(cfg, quick, checkpoints) if policies is None else list(policies)
    agents = {p: load_policy(cfg, p, quick, checkpoints) for p in policies}
    model = load_checkpoint()[0]
    task, dom = SquareBlockOnBlock(split="test"), BlocksDomain(split="test")
    counts = {"GPD": [0, 0, 0]}
    for k in trials:
        counts[f"HSA {k}-trial"] = [0, 0, 0]
    torch.set_num_threads(1)
    try:
        for s in seeds:
            seed = EVAL_SEED0 + int(s)
            task.reset(seed)
            dom.reset(seed)
            dom.poses = [task.world.object_pose(o.body) for o in task.objects]    # the settled scene
            obs = task.observe()
            cloud = cloud_from_observation(obs)
            cloud = cloud.select(cloud.points[:, 2] > 0.003)
            det, _ = detect_grasps_in_cloud(cloud, model, rng=np.random.default_rng([seed, 1]),
                                            n_samples=gpd_samples)
            judged = []
            if len(det.scores):
                judged.append(("GPD", det.candidates.poses[int(np.argmax(det.scores))]))
            else:
                counts["GPD"][2] += 1
            pts = scene_points(obs)
            for p, agent in agents.items():
                for k in trials:
                    dec, _ = n_trial(agent, pts, False, None, 0, k, np.random.default_rng([seed, p, k]))
                    judged.append((f"HSA {k}-trial", dec.T_e))
            for name, T in judged:
                g = dom.grasp_check(T)
                a = g["object"] is not None and g["antipodal"]
                counts[name][0] += int(a)
                counts[name][1] += int(a and g["collision_free"])
                counts[name][2] += 1
    finally:
        task.close()
    return {"counts": {k: {"antipodal": v[0], "antipodal_and_cf": v[1], "n": v[2]} for k, v in counts.items()},
            "policies": policies, "gpd_samples": gpd_samples, "scenes": len(list(seeds))}


# -- the command line -------------------------------------------------------------------------------
def run(quick: bool = False, out: Path = RESULTS, seeds: Sequence[int] | None = None,
        checkpoints: Path = CHECKPOINTS, work: Path = WORK, only: Sequence[str] | None = None) -> dict:
    """Evaluate every stored configuration on held-out scenes and write ``deep_hsa[_quick].json``.

    With ``quick`` it first trains the quick setting of upright pegs (L = 3)
    for each seed in ``seeds`` (default [0]), so the test runs the whole path.
    ``only``: evaluate just these entries (``name`` or ``name@tag``, as in the
    file) and merge them into the stored summary; each merge is listed under
    ``updates`` with its command, version and wall time.
    """
    started = time.perf_counter()
    seeds = [0] if seeds is None else [check_seed("seeds", s) for s in seeds]
    out = Path(out)
    stem = "deep_hsa_quick" if quick else "deep_hsa"
    if quick:
        for s in seeds:
            train_one(config("pegs"), s, quick=True, out=out, checkpoints=checkpoints, work=work,
                      show_progress=False)
    n_eval = 5 if quick else 200
    wanted = None if only is None else {str(k) for k in only}
    summary = {}
    for cfg_args in SUMMARY_CONFIGS:
        cfg = config(**cfg_args)
        jobs = [(cfg["name"], {})] + [(f"{cfg['name']}@{tag}", extra)
                                      for tag, extra in SUMMARY_EXTRAS.get(cfg["name"], {}).items()]
        for key, extra in jobs:
            if wanted is not None and key not in wanted:
                continue
            if stored_seeds(cfg, quick, checkpoints, extra.get("snapshot")):
                summary[key] = evaluate(seeds=range(n_eval), quick=quick, checkpoints=checkpoints,
                                        **cfg_args, **extra)
    command = "python -m pptutor.experiments.deep_hsa --summary" + (" --quick" if quick else "")
    if wanted is not None:
        missing = sorted(wanted - set(summary))
        if missing:
            raise ValueError(f"only: no stored policy or no such summary entry for {missing}")
        record = load_results(stem, out) if results_path(stem, ".json", out).exists() else {
            "command": command, "version": _library_version(), "eval_episodes": n_eval,
            "eval_seed0": EVAL_SEED0, "results": {}, "wall_seconds": 0.0}
        record["results"].update(summary)
        record.setdefault("updates", []).append({
            "command": command + " --only " + " ".join(sorted(wanted)), "entries": sorted(wanted),
            "version": _library_version(), "wall_seconds": time.perf_counter() - started})
    else:
        record = {"command": command, "version": _library_version(), "eval_episodes": n_eval,
                  "eval_seed0": EVAL_SEED0, "results": summary, "wall_seconds": time.perf_counter() - started}
    save_results(stem, record, out)
    return record


#: configurations :func:`run` summarises when their checkpoints exist
SUMMARY_CONFIGS = [dict(domain="pegs", levels=3), dict(domain="pegs", levels=2), dict(domain="pegs", levels=1),
                   dict(domain="pegs", levels=3, zd="small"), dict(domain="pegs", levels=3, zd="large"),
                   dict(domain="pegs", levels=3, variant="lookahead"),
                   dict(domain="bottles"), dict(domain="bottles", clutter=True), dict(domain="6dof")]


def physics_summary(episodes: int = 30, out: Path = RESULTS, top_n: int = 10, domains=("bottles", "pegs"),
                    policies: Sequence[int] = (0,), checkpoints: Path = CHECKPOINTS) -> dict:
    """Table 5.5: stored policies on the UR5 task environments under physics (``episodes`` fresh scenes each)."""
    started = time.perf_counter()
    results = {}
    for d in domains:
        cfg = config(d)
        if not stored_seeds(cfg, False, checkpoints):
            continue
        results[d] = evaluate(d, seeds=range(episodes), physics=True, top_n=top_n, policies=policies,
                              checkpoints=checkpoints)
    record = {"command": f"python -m pptutor.experiments.deep_hsa --physics --episodes {episodes}",
              "version": _library_version(), "episodes": episodes, "top_n": top_n, "policies": list(policies),
              "eval_seed0": EVAL_SEED0, "results": results, "wall_seconds": time.perf_counter() - started}
    save_results("deep_hsa_physics", record, out)
    return record


def grasps_summary(scenes: int = 100, out: Path = RESULTS, checkpoints: Path = CHECKPOINTS) -> dict:
    """Table 5.6 for blocks (:func:`grasp_comparison`), written to ``deep_hsa_grasps.json``."""
    started = time.perf_counter()
    rec = grasp_comparison(range(scenes), checkpoints=checkpoints)
    rec.update({"command": f"python -m pptutor.experiments.deep_hsa --grasps --episodes {scenes}",
                "version": _library_version(), "eval_seed0": EVAL_SEED0, "wall_seconds": time.perf_counter() - started})
    save_results("deep_hsa_grasps", rec, out)
    return rec


#: flat DQN costs over ten times the CPU seconds per episode of L = 3 (benchmarks/bench_deep_hsa.py), so it
#: was trained with ``--stop-at`` for this many episodes of its schedule; every other pegs configuration
#: ran its whole schedule (:data:`SHORT_EPISODES`, or :data:`TRAINING` for L = 3 / standard / ideal)
CPU_SHORT_RUNS = {"pegs_L1_standard_ideal": 500}
#: further evaluations of some configurations: top-n sampling, the snapshots at equal length, clutter at
#: test time, n-trial sampling (Sec. 5.3.4)
SUMMARY_EXTRAS = {"pegs_L3_standard_ideal": {"top10": {"top_n": 10}, **{f"e{n}": {"snapshot": n} for n in SNAPSHOTS}},
                  **{name: {f"e{n}": {"snapshot": n}} for name, n in CPU_SHORT_RUNS.items()},
                  "bottles_clean": {"top10": {"top_n": 10}, "clutter": {"test_clutter": True}},
                  "bottles_clutter": {"top10": {"top_n": 10}},
                  "6dof_blocks": {"trials10": {"n_trials": 10}}}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--domain", choices=DOMAINS, default="pegs")
    p.add_argument("--levels", type=int, default=3, help="pegs: 1 (flat DQN), 2 or 3")
    p.add_argument("--variant", choices=("standard", "lookahead"), default="standard")
    p.add_argument("--zd", choices=("small", "ideal", "large"), default="ideal", help="Table 5.3's settings")
    p.add_argument("--clutter", action="store_true", help="bottles: train with 3 distractor blocks")
    p.add_argument("--seed", type=int, default=None, help="train this seed in this process")
    p.add_argument("--seeds", type=int, nargs="+", default=None, help="train these seeds, one process each")
    p.add_argument("--jobs", type=int, default=1, help="processes at a time for --seeds")
    p.add_argument("--quick", action="store_true", help="a few episodes (seconds), for tests")
    p.add_argument("--stop-at", type=int, default=None, help="train only this many episodes and store that snapshot")
    p.add_argument("--summary", action="store_true", help="evaluate every stored policy (run())")
    p.add_argument("--only", nargs="+", default=None, help="--summary: just these entries (name or name@tag), "
                   "merged into the stored summary")
    p.add_argument("--physics", action="store_true", help="Table 5.5: stored policies on the UR5 under physics")
    p.add_argument("--grasps", action="store_true", help="Table 5.6: HSA against the grasp detector on blocks")
    p.add_argument("--episodes", type=int, default=None, help="episodes (--physics, default 30) or scenes "
                   "(--grasps, default 100)")
    p.add_argument("--out", type=Path, default=RESULTS, help="results folder (default assets/results)")
    p.add_argument("--checkpoints", type=Path, default=CHECKPOINTS, help="default assets/checkpoints")
    p.add_argument("--work", type=Path, default=WORK, help="resumable training states (default build/deep_hsa)")
    args = p.parse_args(argv)
    if args.physics:
        rec = physics_summary(args.episodes or 30, args.out, checkpoints=args.checkpoints)
        for d, r in rec["results"].items():
            print(f"{d}: grasp {r['grasp_k']}/{r['grasp_n']}, place {r['place_k']}/{r['place_n']}, "
                  f"task {r['task_k']}/{r['n']}, failures {r['failures']}")
        return 0
    if args.grasps:
        rec = grasps_summary(args.episodes or 100, args.out, args.checkpoints)
        for k, c in rec["counts"].items():
            print(f"{k}: A {c['antipodal']}/{c['n']}, A and CF {c['antipodal_and_cf']}/{c['n']}")
        return 0
    if args.summary:
        rec = run(quick=args.quick, out=args.out, checkpoints=args.checkpoints, work=args.work, only=args.only)
        for name, r in rec["results"].items():
            m, s = r["return_mean_std"]
            print(f"{name}: return {m:.2f} +- {s:.2f} over {len(r['policies'])} policies, "
                  f"grasp {r['grasp_success']:.2f}, place {r['place_success']:.2f}, n={r['n']}")
        return 0
    cfg = config(args.domain, args.levels, args.variant, args.zd, args.clutter)
    if args.seeds is not None:
        base = [sys.executable, "-m", "pptutor.experiments.deep_hsa", "--domain", args.domain, "--levels",
                str(args.levels), "--variant", args.variant, "--zd", args.zd, "--out", str(args.out),
                "--checkpoints", str(args.checkpoints), "--work", str(args.work)]
        base += ["--clutter"] * args.clutter + ["--quick"] * args.quick
        pending = [base + ["--seed", str(s)] for s in args.seeds]
        running: list[subprocess.Popen] = []
        while pending or running:
            while pending and len(running) < max(1, args.jobs):
                running.append(subprocess.Popen(pending.pop(0)))
            time.sleep(1.0)
            done = [r for r in running if r.poll() is not None]
            if any(r.returncode for r in done):
                return 1
            running = [r for r in running if r.poll() is None]
        return 0
    rec = train_one(cfg, 0 if args.seed is None else args.seed, quick=args.quick, out=args.out,
                    checkpoints=args.checkpoints, work=args.work, stop_at=args.stop_at)
    if args.stop_at is not None:
        print(f"snapshot {rec['snapshot']}")
        return 0
    print(f"{cfg['name']} seed {rec['seed']}: greedy return {rec['greedy_mean_return']}, "
          f"wall {rec['wall_seconds']:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
