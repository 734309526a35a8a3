"""Tabletop tasks as gymnasium environments: depth images in, move-effect actions out (Def. 2.1, Def. 5.1).

:class:`TabletopEnv` wraps any :class:`~pptutor.tasks.base.TabletopTask`.

Action (Def. 2.1, move-binary-effect): a dict

* ``"pose"``: the grasp centre's target pose as ``(x, y, z, rx, ry, rz)`` --
  position in m (world frame, inside the workspace box) and a rotation
  vector in rad (axis times angle, ``|r| <= pi``); the hand frame is that of
  :mod:`pptutor.grasping.hand` (z approach, y closing);
* ``"close"``: 1 closes the gripper there, 0 opens it.

:func:`move_effect_action` builds one from a 4x4 pose, :func:`action_pose`
reads the pose back.

Observation: the task's :meth:`~pptutor.tasks.base.TabletopTask.observe`
-- ``depth`` (views, H, W) in m with 0 where a ray hit nothing,
``segmentation`` (views, H, W) with the object slot of each pixel (-1
table or nothing, -2 the robot: ground truth from the renderer),
``categories`` (slot -> index into ``task.categories``, -1 unused),
``camera_poses`` (views, 4, 4), ``intrinsics`` (views, 4) as fx, fy, cx,
cy in px, ``holding`` (the effector status of Def. 2.1) and ``t``.
:func:`pptutor.perception.sensing.cloud_from_observation` turns it into the
registered point cloud.

Reward, termination and ``info`` come from the task: terminated when the
goal test holds, truncated after ``t_max`` actions; ``info["event"]`` is
the action's judged :class:`~pptutor.tasks.outcome.Event` (as a dict) and,
at the end, ``info["outcome"]`` the episode's Table 4.2 row counts.

Cost: a reset builds a fresh physics world, loads and settles the scene and
renders two 320 x 240 views -- 3 to 7 times the cost of an empty physics
world (``benchmarks/bench_bottle_to_coaster.py`` prints both; about 0.1 s
for the empty world on an idle core). An executed grasp or place plans and
simulates the arm, a second or two; an unreachable action costs only the
inverse-kinematics checks.
"""
from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from pptutor.checks import boolean, finite_array, instance, integer
from pptutor.envs._args import reset_args
from pptutor.geometry.transforms import check_pose, check_rotation
from pptutor.sim.camera import render
from pptutor.tasks.base import TabletopTask
from pptutor.tasks.execution import FILM_CAMERA

#: workspace box of the grasp centre (m): over the table, in front of the arm
WORKSPACE_LOW = np.array([-0.45, -0.5, 0.0])
WORKSPACE_HIGH = np.array([0.45, 0.5, 0.5])


def rotation_vector(R: np.ndarray) -> np.ndarray:
    """Axis times angle (rad, angle in [0, pi]) of a 3x3 rotation matrix."""
    R = check_rotation(R, "R")
    angle = float(np.arccos(np.clip((np.trace(R) - 1) / 2, -1.0, 1.0)))
    if angle < 1e-9:
        return np.zeros(3)
    if np.pi - angle < 1e-6:   # near pi the skew part vanishes: use the symmetric part
        B = (R + np.eye(3)) / 2
        axis = np.sqrt(np.clip(np.diag(B), 0.0, None))
        k = int(np.argmax(axis))
        axis = B[:, k] / np.sqrt(max(B[k, k], 1e-12))
        return angle * axis / np.linalg.norm(axis)
    axis = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / (2 * np.sin(angle))
    return angle * axis


def rotation_from_vector(r) -> np.ndarray:
    """3x3 rotation for rotation vector ``r`` (rad), by Rodrigues' formula."""
    r = finite_array("r", r, (3,))
    angle = float(np.linalg.norm(r))
    if angle < 1e-12:
        return np.eye(3)
    k = r / angle
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def move_effect_action(T_tcp, close: bool) -> dict:
    """The action dict for grasp-centre pose ``T_tcp`` (4x4) and close (True) or open (False)."""
    T = check_pose(T_tcp, "T_tcp")
    close = boolean("close", close)
    return {"pose": np.concatenate([T[:3, 3], rotation_vector(T[:3, :3])]), "close": int(close)}


def action_pose(action: dict) -> np.ndarray:
    """The 4x4 grasp-centre pose of an action dict."""
    instance("action", action, dict, "dict with a 'pose' entry")
    if "pose" not in action:
        raise ValueError(f"action must hold a 'pose' entry, got keys {sorted(action)}")
    pose = finite_array("action['pose']", action["pose"], (6,))
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = rotation_from_vector(pose[3:]), pose[:3]
    return T


class TabletopEnv(gym.Env):
    """A :class:`~pptutor.tasks.base.TabletopTask` as a gymnasium env (see the module docstring)."""

    metadata = {"render_modes": ["rgb_array"]}

    def __init__(self, task: TabletopTask, render_mode: str | None = None) -> None:
        if not isinstance(task, TabletopTask):
            raise TypeError(f"task must be a TabletopTask, got {type(task).__name__}")
        self.task = task
        self.render_mode = render_mode
        views = len(task.cameras)
        K = task.cameras[0].intrinsics
        img = (views, K.height, K.width)
        self.observation_space = spaces.Dict({
            "depth": spaces.Box(0.0, 10.0, img, np.float64),
            "segmentation": spaces.Box(-2, task.max_objects - 1, img, np.int64),
            "categories": spaces.Box(-1, max(len(task.categories) - 1, 0), (task.max_objects,), np.int64),
            "camera_poses": spaces.Box(-10.0, 10.0, (views, 4, 4), np.float64),
            "intrinsics": spaces.Box(0.0, 1e5, (views, 4), np.float64),
            "holding": spaces.Discrete(2),
            "t": spaces.Discrete(task.t_max + 1),
        })
        self.action_space = spaces.Dict({
            "pose": spaces.Box(np.concatenate([WORKSPACE_LOW, [-np.pi] * 3]),
                               np.concatenate([WORKSPACE_HIGH, [np.pi] * 3]), (6,), np.float64),
            "close": spaces.Discrete(2),
        })

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """A new episode; ``seed`` fixes the scene (the same seed, the same scene and sensor noise)."""
        reset_args(seed, options)
        super().reset(seed=seed)
        episode = int(seed) if seed is not None else int(self.np_random.integers(0, 2 ** 31 - 1))
        self.task.reset(episode)
        return self.task.observe(), {"seed": episode}

    def step(self, action):
        task = self.task
        if task.world is None:
            raise RuntimeError("call reset() before step()")
        if task.t >= task.t_max or task.goal_reached():
            raise RuntimeError("the episode is over; call reset()")
        instance("action", action, dict, "dict with 'pose' and 'close' entries")
        if "close" not in action:
            raise ValueError(f"action must hold a 'close' entry, got keys {sorted(map(str, action))}")
        close = action["close"]
        if isinstance(close, np.ndarray) and close.ndim == 0:
            close = close[()]
        close = bool(close) if isinstance(close, (bool, np.bool_)) else bool(integer("action['close']", close, 0, 1))
        pose = finite_array("action['pose']", action.get("pose"), (6,)) if "pose" in action else action_pose(action)
        pose = np.clip(pose, self.action_space["pose"].low, self.action_space["pose"].high)
        event = task.move_effect(action_pose({"pose": pose}), close)
        terminated = task.goal_reached()
        truncated = not terminated and task.t >= task.t_max
        info = {"event": event.as_dict()}
        if terminated or truncated:
            info["outcome"] = task.judge().as_dict()
        return task.observe(), float(event.reward), terminated, truncated, info

    def render(self):
        """An RGB picture of the scene (the filmstrip camera), when ``render_mode="rgb_array"``."""
        if self.render_mode != "rgb_array" or self.task.world is None:
            return None
        return render(self.task.world.client, FILM_CAMERA, with_rgb=True).rgb

    def close(self) -> None:
        self.task.close()
