"""Benchmark: the descriptor-MDP effect simulator and the Q-network trainer (Gualtieri 2021, Sec. 4.1.4-4.1.6).

Two ratios, each against a plain baseline in the same run, on one core:

1. episodes per second of the effect simulator (one pick and one place on a
   sensed bottle scene, Sec. 4.1.4) against the same pick and place played by
   the UR5 under pybullet physics (:mod:`pptutor.tasks.descriptor_pick_place`:
   planning, execution, settling) -- why Alg 4.2 learns on simulated effects;
2. SGD steps per second of :func:`pptutor.rl.descriptor_qnet.fit_labels` (each
   all-zero descriptor, the state before a pick and the action part of a
   place, pushed through its branch once per batch) against the plain step
   that runs both branches on every image of the batch (same network, same
   batches, same loss).

Run: ``.venv/bin/python benchmarks/bench_descriptor_mdp.py [--episodes 200] [--physics 3] [--steps 200]``.
With ``--out`` the numbers are written to ``<out>/descriptor_mdp_bench.json``.
The last line is the headline:
``sim_episodes_per_s=<float> physics_ratio=<float> sgd_steps_per_s=<float> sgd_ratio=<float>``.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
import torch

from pptutor.agents.descriptor_baselines import UniformAgent
from pptutor.envs.descriptor_mdp import DescriptorMDP
from pptutor.rl.descriptor_qnet import DescriptorQNetwork, ExperienceDatabase, _places, fit_labels
from pptutor.rl.dqn import set_deterministic


def sim_episodes(n: int, seed: int) -> tuple[float, int]:
    """Seconds for ``n`` uniform-random two-step episodes on one sensed scene (scene building excluded)."""
    mdp = DescriptorMDP("bottles-isolation", split="test")
    mdp.new_scene(seed)
    agent = UniformAgent(mdp.n_places, rng=seed)
    t0 = time.perf_counter()
    for _ in range(n):
        obs = mdp.start()
        done = False
        while not done:
            kind, i = agent.choose(obs)
            obs, _, done, _ = mdp.step(kind, i)
    return time.perf_counter() - t0, len(mdp.picks)


def physics_episodes(n: int, seed: int) -> float:
    """Seconds per pick-and-place played by the UR5 under physics (scene reset excluded)."""
    from pptutor.agents.descriptor_ur5 import DescriptorPolicyOnUR5
    from pptutor.envs.tabletop import TabletopEnv
    from pptutor.tasks.descriptor_pick_place import DescriptorPickPlace

    env = TabletopEnv(DescriptorPickPlace("bottles-isolation", split="test"))
    agent = DescriptorPolicyOnUR5(env.task, UniformAgent(42, rng=seed), max_tries=2)
    total = 0.0
    try:
        for k in range(n):
            obs, _ = env.reset(seed=seed + k)
            agent.reset()
            t0 = time.perf_counter()
            for _ in range(2):
                obs, _, term, trunc, _ = env.step(agent.act(obs))
                if term or trunc:
                    break
            total += time.perf_counter() - t0
    finally:
        agent.close()
        env.close()
    return total / n


def _database(n: int, rng) -> ExperienceDatabase:
    db = ExperienceDatabase(2 * n)
    for _ in range(n):
        i = db.add_image(rng.random((12, 24, 24)))
        j = int(rng.integers(42))
        db.add((-1, -1), (i, -1), 0.0, (i, -1), (-1, j), False)
        db.add((i, -1), (-1, j), float(rng.random() < 0.3), (-1, -1), (-1, -1), True)
    db.flush()
    return db


def plain_steps(net, db, labels, steps: int, rng, batch: int = 32) -> float:
    """Seconds for ``steps`` Adam steps that run both branches on every image of the batch."""
    opt = torch.optim.Adam(net.parameters(), lr=1e-3)
    t0 = time.perf_counter()
    for _ in range(steps):
        rows = rng.integers(len(labels), size=batch)
        q = net(db.images(db.cols["s_img"][rows]), _places(db.cols["s_pl"][rows], net.n_places),
                db.images(db.cols["a_img"][rows]), _places(db.cols["a_pl"][rows], net.n_places))
        loss = torch.mean((q - torch.from_numpy(labels[rows].astype(np.float32))) ** 2)
        opt.zero_grad()
        loss.backward()
        opt.step()
    return time.perf_counter() - t0


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=200, help="simulated episodes")
    ap.add_argument("--physics", type=int, default=3, help="UR5 episodes under physics")
    ap.add_argument("--steps", type=int, default=200, help="SGD steps per trainer")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=None, help="folder for descriptor_mdp_bench.json")
    args = ap.parse_args(argv)
    set_deterministic(1, args.seed)
    sim_s, n_picks = sim_episodes(args.episodes, args.seed)
    sim_rate = args.episodes / sim_s
    phys_s = physics_episodes(args.physics, args.seed)
    rng = np.random.default_rng(args.seed)
    db = _database(1000, rng)
    labels = rng.random(len(db.reward))
    net = DescriptorQNetwork(42, seed=args.seed)
    t0 = time.perf_counter()
    fit_labels(net, db, labels, args.steps, np.random.default_rng(1))
    ours = time.perf_counter() - t0
    plain = plain_steps(DescriptorQNetwork(42, seed=args.seed), db, labels, args.steps, np.random.default_rng(1))
    res = {"sim_episodes_per_s": sim_rate, "picks_on_scene": n_picks, "physics_seconds_per_episode": phys_s,
           "physics_ratio": sim_rate * phys_s, "sgd_steps_per_s": args.steps / ours,
           "plain_sgd_steps_per_s": args.steps / plain, "sgd_ratio": plain / ours, "settings": vars(args)}
    print(f"effect simulator: {sim_rate:.1f} episodes/s ({n_picks} picks on the scene); "
          f"UR5 under physics: {phys_s:.1f} s per episode")
    print(f"SGD: {res['sgd_steps_per_s']:.1f} steps/s (zero descriptors once per batch) vs "
          f"{res['plain_sgd_steps_per_s']:.1f} steps/s (both branches on every image)")
    if args.out:
        Path(args.out).mkdir(parents=True, exist_ok=True)
        (Path(args.out) / "descriptor_mdp_bench.json").write_text(json.dumps(res, indent=1) + "\n")
    print(f"sim_episodes_per_s={sim_rate:.1f} physics_ratio={res['physics_ratio']:.0f} "
          f"sgd_steps_per_s={res['sgd_steps_per_s']:.1f} sgd_ratio={res['sgd_ratio']:.2f}")
    return res


if __name__ == "__main__":
    main()
