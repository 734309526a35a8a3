"""A descriptor-MDP policy driving the UR5 under physics, and what the effect simulator predicted (Sec. 4.3).

:class:`DescriptorPolicyOnUR5` is an agent (``reset()``, ``act(observation)``)
for :class:`~pptutor.envs.tabletop.TabletopEnv` around
:class:`~pptutor.tasks.descriptor_pick_place.DescriptorPickPlace`. It wraps any
policy with ``choose(Observation)`` (the learned Sarsa agent or a baseline):

* hand empty: the registered cloud of the task's two cameras (robot and box
  pixels removed), normals, the detector (Alg 4.1) and the pick descriptors;
  the policy ranks the grasps (by Q for the learned one) and, as on the real
  robot, "the first reachable grasp" in that order is executed (at most
  ``max_tries`` are checked with the arm planner against the true scene, the
  controller assumption of Def. 2.1);
* holding: the policy's place (orientation and height); its position on
  the table and its turn about the vertical are free (Sec. 4.3: they change
  neither uprightness nor height) and are chosen among a few spots and turns
  for reachability; box places are centred on the box. A release lower than
  :data:`PLAN_CLEARANCE` above the floor is raised to it (the planner's
  collision margin would forbid it; the simulator's prediction uses the
  raised pose).

Before each action it asks the effect simulator what should happen, on a
:class:`~pptutor.tasks.descriptor_scenes.SensedScene` of the true poses;
:attr:`DescriptorPolicyOnUR5.predictions` keeps those predictions next to the
task's judged events, for the simulator-vs-physics agreement.
"""
from __future__ import annotations

import numpy as np

from pptutor.agents._args import observation as check_observation
from pptutor.checks import as_rng, function, instance, positive_int
from pptutor.envs._args import box_volume
from pptutor.envs import descriptor_actions as da
from pptutor.envs.descriptor_mdp import Observation, stored_detector
from pptutor.envs.effect_simulator import BOX_FLOOR, placed_pose, simulate_grasp, simulate_place
from pptutor.envs.tabletop import move_effect_action
from pptutor.geometry.pointcloud import estimate_normals
from pptutor.grasping.classifier import GraspCNN
from pptutor.geometry.transforms import apply_pose, invert_pose, rotation_about_z, translation
from pptutor.perception.sensing import cloud_from_observation
from pptutor.planning.arm_planner import PlanningWorld
from pptutor.planning.pick_place import plan_grasp_motion, plan_place_motion
from pptutor.tasks.descriptor_pick_place import DescriptorPickPlace
from pptutor.tasks.descriptor_scenes import ground_truth_scene, hull_vertices

__all__ = ["DescriptorPolicyOnUR5", "TABLE_PLACE_SPOTS", "PLACE_TURNS"]

#: table spots (m) tried for table places, clear of the starting area around the origin
TABLE_PLACE_SPOTS = ((0.05, -0.25), (0.05, 0.25), (-0.05, -0.3))
#: turns about the vertical (rad) tried for each spot
PLACE_TURNS = (0.0, np.pi / 2, -np.pi / 2, np.pi)
#: least height (m) of the held object over the floor at release: the arm planner keeps 5 mm of
#: clearance around every collision shape, so a release lower than this would count as a collision
PLAN_CLEARANCE = 0.008
_IDLE = translation([0.0, 0.0, 0.4])


class DescriptorPolicyOnUR5:
    """Drive ``task`` with ``policy`` (see the module docstring); ``volume`` is the policy's descriptor box."""

    def __init__(self, task: DescriptorPickPlace, policy, volume=da.PICK_VOLUME, n_samples: int = 100,
                 max_tries: int = 8, seed=0, detector=None) -> None:
        if not isinstance(task, DescriptorPickPlace):
            raise TypeError(f"task must be a DescriptorPickPlace, got {type(task).__name__}")
        function("policy.choose", getattr(policy, "choose", None))
        self.task, self.policy = task, policy
        self.volume = box_volume("volume", volume)
        self.n_samples = positive_int("n_samples", n_samples, 10_000)
        self.max_tries = positive_int("max_tries", max_tries, 1000)
        as_rng("seed", seed)
        self._seed = seed
        self.detector = stored_detector() if detector is None else instance("detector", detector, GraspCNN)
        self.places = da.place_set(task.spec.goal)
        self.reset()

    def reset(self) -> None:
        """Start an episode: empty state, fresh random numbers, no predictions."""
        self.rng = as_rng("seed", self._seed)
        self.state_image, self.state_place = da.initial_state(len(self.places))
        self.predictions: list[dict] = []
        self._pw, self._world = None, None
        self._grasp = None

    # -- the true scene, for reachability and for the simulator's prediction ---------------------
    def _movers(self):
        return [o for o in self.task.objects if o.role == "mover"]

    def _planning_world(self) -> tuple[PlanningWorld, dict]:
        task = self.task
        if self._world is not task.world:
            if self._pw is not None:
                self._pw.close()
            self._pw = PlanningWorld(task.robot_base, task.world.table_half_extents)
            self._obstacles = {o.body: self._pw.add_object(o.obj, task.world.object_pose(o.body)) for o in task.objects}
            self._world = task.world
        for body, obs in self._obstacles.items():
            self._pw.set_pose(obs, task.world.object_pose(body))
        return self._pw, self._obstacles

    def close(self) -> None:
        """Release the planning client."""
        if self._pw is not None:
            self._pw.close()
            self._pw, self._world = None, None

    # -- the protocol -------------------------------------------------------------------------------
    def act(self, observation: dict) -> dict:
        if check_observation(observation) and self._grasp is not None:
            return self._place(observation)
        return self._pick(observation)

    def _pick(self, observation: dict) -> dict:
        task = self.task
        cloud = cloud_from_observation(observation)
        movers = self._movers()
        slots = [k for k, o in enumerate(task.objects) if o.role == "mover"]
        keep = np.isin(cloud.object_ids, slots)
        pts, views = cloud.points[keep], cloud.viewpoints[keep]
        if len(pts) < 10:
            self.predictions.append({"kind": "grasp", "cause": "nothing seen"})
            return move_effect_action(_IDLE, close=False)
        normals = estimate_normals(pts, k=min(20, len(pts)), viewpoint=views)
        picks = da.detect_picks(pts, normals, self.detector, self.rng, n_samples=self.n_samples, volume=self.volume)
        if len(picks) == 0:
            self.predictions.append({"kind": "grasp", "cause": "no grasps detected"})
            return move_effect_action(_IDLE, close=False)
        obs = Observation(self.state_image, self.state_place, picks, False, task.t, pts, normals)
        _, first = self.policy.choose(obs, 0.0)
        if hasattr(self.policy, "values"):
            order = list(np.argsort(-self.policy.values(obs), kind="stable"))
        else:
            order = [first] + [int(i) for i in self.rng.permutation(len(picks)) if i != first]
        pw, obstacles = self._planning_world()
        chosen = order[0]
        for i in order[:self.max_tries]:
            T = picks.poses[i]
            near = pw.near(T[:3, 3], obstacles.values(), 0.02)
            if plan_grasp_motion(pw, T, task.robot.joints(), self.rng, ignore=near).failure is None:
                chosen = int(i)
                break
        T = picks.poses[chosen]
        poses = np.array([task.world.object_pose(o.body) for o in movers])
        index = np.searchsorted(slots, cloud.object_ids[keep])          # slot -> position among the movers
        scene = ground_truth_scene(task.spec, task.seed, task.split, [o.obj for o in movers], poses, pts, views, index)
        effect = simulate_grasp(scene, T)
        self.predictions.append({"kind": "grasp", "t": task.t, "success": effect.success, "cause": effect.cause})
        self._grasp = (T, poses[effect.object_index] if effect.object_index >= 0 else None,
                       movers[effect.object_index].obj if effect.object_index >= 0 else None)
        self.state_image, self.state_place = da.state_after_pick(picks.descriptors[chosen], len(self.places))
        self._last_picks = picks
        return move_effect_action(T, close=True)

    def _place_candidates(self, j: int, T_obj_in_tcp: np.ndarray, obj) -> list[np.ndarray]:
        base = self.places.poses[j]
        out = []
        if self.places.where[j] == "box":
            spots, floor = [tuple(da.BOX_SPOT)], BOX_FLOOR
        else:
            spots, floor = TABLE_PLACE_SPOTS, 0.0
        for xy in spots:
            for turn in PLACE_TURNS:
                T = base.copy()
                T[:3, :3] = rotation_about_z(turn)[:3, :3] @ base[:3, :3]
                v = apply_pose(T @ T_obj_in_tcp, hull_vertices(obj))
                centre = 0.5 * (v[:, :2].min(axis=0) + v[:, :2].max(axis=0))
                T[:2, 3] += np.asarray(xy) - centre
                T[2, 3] += max(0.0, floor + PLAN_CLEARANCE - float(v[:, 2].min()))
                out.append(T)
        return out

    def _place(self, observation: dict) -> dict:
        task = self.task
        T_grasp, T_obj, obj = self._grasp
        obs = Observation(self.state_image, self.state_place, self._last_picks, True, task.t)
        _, j = self.policy.choose(obs, 0.0)
        body = task.held
        held_obj = task.by_body[body].obj
        T_obj_in_tcp = invert_pose(task.grasp_in_object)            # where the object sits in the hand now
        pw, obstacles = self._planning_world()
        held = (obstacles[body], invert_pose(task.robot.tool_pose()) @ task.world.object_pose(body))
        cands = self._place_candidates(j, T_obj_in_tcp, held_obj)
        chosen = cands[0]
        for T in cands:
            if plan_place_motion(pw, T, task.robot.joints(), held, self.rng).failure is None:
                chosen = T
                break
        goal = bool(self.places.is_goal[j])
        if obj is not None:
            effect = simulate_place(obj, placed_pose(T_obj, T_grasp, chosen), goal, self.places.where[j], task.rule,
                                    da.BOX_SPOT)
            pred = {"success": effect.success, "temporary_ok": effect.temporary_ok, "cause": effect.cause}
        else:
            pred = {"success": False, "temporary_ok": False, "cause": "grasp predicted to fail"}
        self.predictions.append({"kind": "place" if goal else "temporary place", "t": task.t, "place": j, **pred})
        self.state_image, self.state_place = da.state_after_place(self.state_image, j, len(self.places))
        self._grasp = None
        return move_effect_action(chosen, close=False)
