"""A trained deep HSA policy driving the UR5 task environments under physics (Gualtieri 2021, Sec. 5.3.3 "Real robot").

The policies of :mod:`pptutor.hsa.deep` are trained in the fast geometric
domains of :mod:`pptutor.envs` (as the dissertation trained in simulation
and tested on a real arm). :class:`DeepHSAAgent` runs one on a
:class:`~pptutor.envs.tabletop.TabletopEnv`: from each observation it
rebuilds the registered two-camera cloud
(:func:`pptutor.perception.sensing.cloud_from_observation`), drops the
table's points (the policy's images add the table analytically) and the
robot's, runs the L sense decisions and answers with the move-effect action
of Def. 2.1 (close when the hand is empty, open when it holds something).
The arm's controller plans and executes the motion under pybullet physics;
grasps and places are judged by the task (Table 4.2's rows).

**Top-n sampling** (Eq. 5.3): with ``top_n > 1`` the agent ranks ``n``
effector poses and sends the first one that passes a reachability check
(hand above the table, closed-form UR5 IK at the pose and at the pre-grasp
pose 8 cm back along the approach), as Sec. 5.3.3 checked its samples
for IK and motion plans in order; the controller's own planning stays the
final word.

The hand image a place decision needs is the cloud seen from the grasp pose
just before closing (:meth:`pptutor.hsa.deep.DeepHSA.hand_image`), kept
from the last close that left the hand holding something.
"""
from __future__ import annotations

import numpy as np

from pptutor.agents._args import observation as check_observation
from pptutor.checks import as_rng, finite_float, instance, nonneg_int, positive_int, seed_list
from pptutor.envs.tabletop import move_effect_action
from pptutor.geometry.transforms import check_pose, check_poses, translation
from pptutor.grasping.hand import HandGeometry
from pptutor.hsa import sampling
from pptutor.hsa.deep import DeepHSA
from pptutor.perception.sensing import cloud_from_observation
from pptutor.planning.reachability import PRE_GRASP, ROBOT_BASE
from pptutor.sim.ur5_ik_batch import ik_batch
from pptutor.sim.ur5_urdf import TCP_OFFSET

TABLE_POINTS_Z = 0.003   #: m: cloud points this close to the table top count as table
#: m the hand is raised for places on the UR5 (see :class:`DeepHSAAgent`): the training domains accept a
#: bottom 1 cm (pegs, fn. 5) or 2 cm (bottles, fn. 7) below the target's top
PLACE_CLEARANCE = {"pegs": 0.01, "bottles": 0.02}


def scene_points(obs: dict) -> np.ndarray:
    """The observed cloud without table and robot points (world frame, m)."""
    instance("obs", obs, dict)
    cloud = cloud_from_observation(obs)
    pts = cloud.points
    return pts[pts[:, 2] > TABLE_POINTS_Z]


def reachable(poses, base_pose=ROBOT_BASE, hand: HandGeometry | None = None) -> np.ndarray:
    """Boolean (K,): hand above the table and an IK solution at each TCP pose and at its pre-grasp pose."""
    poses = check_poses(poses, "poses")
    if poses.ndim != 3:
        raise ValueError(f"poses must have shape (K, 4, 4), got {poses.shape}")
    base_pose = check_pose(base_pose, "base_pose")
    hand = HandGeometry() if hand is None else instance("hand", hand, HandGeometry)
    corners = np.c_[hand.corners(), np.ones(8)]
    pre = poses @ translation([0.0, 0.0, -PRE_GRASP])
    ok = np.ones(len(poses), dtype=bool)
    for P in (poses, pre):
        z = np.einsum("kj,mij->mki", corners, P[:, :3, :])[..., 2]
        ok &= z.min(axis=1) >= 0.0
    tool = np.concatenate([poses, pre]) @ translation([0.0, 0.0, -TCP_OFFSET])
    sols = ik_batch(tool, base_pose)
    has = ~np.all(np.isnan(sols[..., 0]), axis=1)
    return ok & has[:len(poses)] & has[len(poses):]


class DeepHSAAgent:
    """A :class:`~pptutor.hsa.deep.DeepHSA` policy as an agent with ``reset()`` / ``act(obs)``.

    ``top_n``: effector poses ranked by Eq. 5.3 (1: the greedy descent);
    ``place_clearance``: metres the hand is raised for an open. The
    training domains accept a carried object's bottom from 1-2 cm *below*
    the target's top (fn. 5 and 7 bound the height, not contact), which a
    physical arm cannot reach without pushing the object into the target,
    so the agent releases that much higher and lets the object drop.
    """

    def __init__(self, policy: DeepHSA, top_n: int = 1, place_clearance: float = 0.01, seed=0) -> None:
        if not isinstance(policy, DeepHSA):
            raise TypeError(f"policy must be a pptutor.hsa.deep.DeepHSA, got {type(policy).__name__}")
        self.policy = policy
        self.top_n = positive_int("top_n", top_n, 10_000)
        self.place_clearance = finite_float("place_clearance", place_clearance, 0.0, 0.1)
        self._seed = seed
        self.reset()

    def reset(self) -> None:
        self.rng = as_rng("seed", self._seed)
        self.hand_image: np.ndarray | None = None
        self._pending: np.ndarray | None = None
        self.last: dict = {}

    def act(self, observation: dict) -> dict:
        holding = check_observation(observation)
        if holding and self._pending is not None:
            self.hand_image, self._pending = self._pending, None
        if holding and self.hand_image is None:           # holding without having seen the grasp
            self.hand_image = np.zeros((len(self.policy.h.directions), self.policy.h.n_px, self.policy.h.n_px),
                                       dtype=np.float32)
        t = nonneg_int("observation['t']", observation.get("t", 0))
        pts = scene_points(observation)
        hand = self.hand_image if holding else None
        lift = translation([0.0, 0.0, self.place_clearance if holding else 0.0])
        if self.top_n > 1:
            cands = sampling.top_n(self.policy, pts, holding, hand, t, self.top_n)
            poses = np.stack([lift @ c.T_e for c in cands])
            ok = reachable(poses)
            k = int(np.argmax(ok)) if ok.any() else 0
            T_e = poses[k]
            self.last = {"candidates": len(cands), "reachable": int(ok.sum()), "chosen": k}
        else:
            T_e = lift @ self.policy.decide(pts, holding, hand, t, 0.0, self.rng).T_e
            self.last = {"candidates": 1, "reachable": int(reachable(T_e[None])[0]), "chosen": 0}
        if not holding:
            self._pending = self.policy.hand_image(pts, T_e)
        T_e = np.round(T_e, 9)                             # last-bit noise must not reach the simulator
        return move_effect_action(T_e, close=not holding)


def evaluate_on_task(policy: DeepHSA, cfg: dict, seeds, test_clutter: bool | None = None, top_n: int = 1) -> dict:
    """Run ``policy`` on the UR5 task environment of ``cfg["domain"]`` for each scene seed (physics).

    Returns Table 5.5's tallies (as :func:`pptutor.hsa.deep_training.evaluate_policy`
    does for the geometric domains) plus the failure causes the task's judge reported.
    """
    from collections import Counter  # noqa: PLC0415

    from pptutor.agents.base import run_episode  # noqa: PLC0415
    from pptutor.envs.hsa_tasks import physics_env  # noqa: PLC0415

    seeds = seed_list("seeds", seeds)
    env = physics_env(cfg, test_clutter)
    agent = DeepHSAAgent(policy, top_n=top_n, place_clearance=PLACE_CLEARANCE[cfg["domain"]])
    keys = ("grasp_attempts", "grasp_successes", "place_attempts", "place_successes")
    tot = dict.fromkeys(keys, 0)
    returns, placed, tasks, causes = [], [], 0, Counter()
    try:
        for s in seeds:
            log = run_episode(env, agent, seed=int(s), max_steps=env.task.t_max)
            out = log.info.get("outcome") or env.task.judge().as_dict()
            for k in keys:
                tot[k] += int(out[k])
            returns.append(log.total_reward)
            placed.append(int(out["objects_placed"]))
            tasks += int(out["task_success"])
            causes.update(out["failures"])
    finally:
        env.close()
    return {"returns": returns, "placed": placed, "mean_return": float(np.mean(returns)), "n": len(returns),
            **tot, "objects_placed": int(sum(placed)), "task_successes": tasks, "episodes": len(returns),
            "failures": dict(sorted(causes.items()))}
