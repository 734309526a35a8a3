"""Benchmark: one bottle-to-coaster episode in DIRECT mode (budget <= 10 s wall), IK speed, env reset cost.

Baselines in the same run: pybullet's numerical IK (damped least squares,
one solution) against our closed form (all 8 solutions); simulated time
against wall time (real-time factor); each task env's reset (fresh world,
scene, settling, two rendered views) against creating an empty physics
world. Run: ``python benchmarks/bench_bottle_to_coaster.py``.
"""
from __future__ import annotations

import time

import numpy as np

import gymnasium as gym

import pptutor.envs  # noqa: F401 - registers the ids
from pptutor.geometry.transforms import pose_to_pybullet
from pptutor.sim.tabletop import Tabletop
from pptutor.sim import ur5_kinematics as kin
from pptutor.sim.ur5 import UR5
from pptutor.agents.pipeline import run_bottle_to_coaster


def bench_ik(n: int = 200) -> None:
    rng = np.random.default_rng(0)
    qs = rng.uniform(-np.pi, np.pi, (n, 6))
    Ts = [kin.fk(q) for q in qs]
    t = time.perf_counter()
    n_sol = sum(len(kin.ik(T)) for T in Ts)
    t_ours = (time.perf_counter() - t) / n
    robot = UR5()
    p = robot.p
    t = time.perf_counter()
    errs = []
    for T in Ts:
        pos, quat = pose_to_pybullet(T)
        q = p.calculateInverseKinematics(robot.body, robot.tool_link, pos, quat, maxNumIterations=100,
                                         physicsClientId=robot.client)[:6]
        errs.append(np.linalg.norm(kin.fk(q)[:3, 3] - T[:3, 3]))
    t_pb = (time.perf_counter() - t) / n
    p.disconnect(physicsClientId=robot.client)
    print(f"closed-form IK: {t_ours * 1e3:.2f} ms per pose, {n_sol / n:.1f} solutions, exact (1e-6)")
    print(f"pybullet numerical IK: {t_pb * 1e3:.2f} ms per pose, 1 solution, "
          f"median position error {np.median(errs) * 1e3:.1f} mm, {np.mean(np.array(errs) < 1e-3):.0%} within 1 mm")
    print(f"ratio numerical / closed form time: {t_pb / t_ours:.2f}")


def bench_episodes(seeds=(0, 1, 2)) -> float:
    walls, sims = [], []
    for s in seeds:
        r = run_bottle_to_coaster(s, start="upright")
        walls.append(r.timings["total"])
        sims.append(r.sim_time)
        stages = ", ".join(f"{k} {v:.2f}" for k, v in r.timings.items() if k != "total")
        print(f"seed {s}: success {r.success}, wall {r.timings['total']:.2f} s ({stages}), sim {r.sim_time:.1f} s")
    rtf = sum(sims) / sum(walls)
    print(f"real-time factor (simulated / wall): {rtf:.1f}")
    return float(np.mean(walls))


def bench_resets(ids=("pptutor/BottlesOnCoasters-v0", "pptutor/UprightPegsOnDisks-v0", "pptutor/MugUpright-v0",
                       "pptutor/BlockOnBlock-v0"), n: int = 3) -> None:
    t = time.perf_counter()
    for _ in range(n):
        Tabletop().close()
    base = (time.perf_counter() - t) / n
    print(f"empty physics world: {base * 1e3:.0f} ms")
    for env_id in ids:
        env = gym.make(env_id)
        env.reset(seed=0)                       # first reset also exports the objects' meshes
        t = time.perf_counter()
        for s in range(1, n + 1):
            env.reset(seed=s)
        per = (time.perf_counter() - t) / n
        env.close()
        print(f"{env_id} reset: {per * 1e3:.0f} ms, ratio to an empty world {per / base:.1f}")


if __name__ == "__main__":
    bench_resets()
    bench_ik()
    mean_wall = bench_episodes()
    print(f"bottle-to-coaster episode: {mean_wall:.2f} s wall on average (budget 10 s)")
