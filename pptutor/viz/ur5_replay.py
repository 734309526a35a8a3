"""Replay a recorded bottle-to-coaster episode as a meshcat animation (live or static HTML).

An episode run with ``record=True`` (:func:`pptutor.agents.pipeline.run_bottle_to_coaster`)
keeps, every few simulation steps, the arm's joint angles, the gripper opening
and the object poses. :func:`episode_animation` turns them into a meshcat
scene whose nodes are rigid bodies -- table, objects, the six arm links
(simple cylinders along their DH segments, as in our URDF), the palm and the
two fingers -- plus a meshcat animation that moves those nodes frame by frame.
The static HTML of :class:`pptutor.viz.meshcat_view.MeshcatScene` then plays
it in the browser without any server: use the viewer's "Animations" controls
to replay or scrub.

Arm link i is drawn in its own URDF frame, which is DH frame i-1 turned by
theta_i; its world pose at each frame is base @ T_0..(i-1) @ Rz(theta_i).
"""
from __future__ import annotations

import warnings

import numpy as np
import trimesh

from pptutor.checks import finite_array, finite_float, instance, integer, positive_int, text
from pptutor.geometry.transforms import check_pose, rotation_about_z, translation
from pptutor.objects.categories import NovelObject
from pptutor.sim import ur5_kinematics as kin
from pptutor.sim.ur5_urdf import FINGER_LENGTH, PAD_THICKNESS, PAD_WIDTH, PALM_LENGTH
from pptutor.tasks.base import ROBOT_BASE
from pptutor.tasks.bottles_on_coasters import BottlesOnCoasters
from pptutor.viz.meshcat_view import MeshcatScene

with warnings.catch_warnings():  # meshcat 0.3.2 imports a deprecated pyzmq module
    warnings.simplefilter("ignore", DeprecationWarning)
    from meshcat.animation import Animation
    from meshcat.commands import SetAnimation
    from meshcat.path import Path as MPath

#: colours of the object categories in the 3D views
CATEGORY_COLORS = {"bottle": (0.2, 0.55, 0.85), "coaster": (0.6, 0.4, 0.25), "distractor": (0.5, 0.5, 0.5),
                   "mug": (0.9, 0.55, 0.2), "block": (0.3, 0.7, 0.4), "peg": (0.85, 0.45, 0.2),
                   "disk": (0.35, 0.35, 0.75)}


class AnimatedScene(MeshcatScene):
    """A :class:`MeshcatScene` that also carries one meshcat animation (sent after all objects)."""

    def set_animation(self, animation, play: bool = True, repetitions: int = 1) -> "AnimatedScene":
        """Attach a ``meshcat.animation.Animation``; it plays when the page loads if ``play``."""
        return self.add_command("#animation", SetAnimation(animation, play=play, repetitions=repetitions).lower())


def _link_meshes():
    """(name, trimesh) per moving part of the robot, each in its own frame."""
    parts = []
    radii = [0.06, 0.054, 0.045, 0.04, 0.04, 0.035]
    for i in range(6):
        end = np.array([kin.A[i], 0.0, kin.D[i]])
        if np.linalg.norm(end) < 1e-9:
            end = np.array([0.0, 0.0, 0.02])
        seg = np.array([[0.0, 0.0, 0.0], end])
        parts.append((f"robot/link_{i + 1}", trimesh.creation.cylinder(radii[i], segment=seg, sections=16)))
    palm = trimesh.creation.box((0.05, 0.125, PALM_LENGTH - 0.04))
    palm.apply_translation([0, 0, 0.04 + (PALM_LENGTH - 0.04) / 2])
    parts.append(("robot/palm", palm))
    for name, sign in (("left", 1.0), ("right", -1.0)):
        pad = trimesh.creation.box((PAD_WIDTH, PAD_THICKNESS, FINGER_LENGTH))
        pad.apply_translation([0, sign * PAD_THICKNESS / 2, FINGER_LENGTH / 2])
        parts.append((f"robot/finger_{name}", pad))
    return parts


def robot_part_poses(q, opening: float, base_pose) -> dict[str, np.ndarray]:
    """World poses (4x4) of every drawn robot part for joints ``q`` (rad) and pad distance ``opening`` (m)."""
    q = finite_array("q", q, (6,))
    opening = finite_float("opening", opening, 0.0, 1.0)
    B = check_pose(base_pose, "base_pose")
    frames = kin.fk_frames(q)
    out = {f"robot/link_{i + 1}": B @ frames[i] @ rotation_about_z(q[i]) for i in range(6)}
    tool = B @ frames[6]
    out["robot/palm"] = tool
    out["robot/finger_left"] = tool @ translation([0.0, opening / 2, PALM_LENGTH])
    out["robot/finger_right"] = tool @ translation([0.0, -opening / 2, PALM_LENGTH])
    return out


#: most animation frames per second and frames per animation
MAX_FPS = 240
MAX_FRAMES = 10_000


def _episode(name: str, result, fields: tuple[str, ...]):
    """``result`` when it has the recorded-episode ``fields`` (an EpisodeResult of chapter 06)."""
    missing = [f for f in fields if not hasattr(result, f)]
    if missing:
        raise TypeError(f"{name} must be a recorded episode result (with {', '.join(fields)}), "
                        f"got {type(result).__name__}")
    return result


def episode_objects(result) -> dict:
    """{name: NovelObject} of a recorded chapter-06 episode, rebuilt from its seed and start."""
    _episode("result", result, ("seed", "start"))
    objects, _ = BottlesOnCoasters(start=result.start).layout(result.seed)
    return {o.name: o.obj for o in objects}


def episode_animation(result, fps: int = 15, max_frames: int = 150, objects: dict | None = None) -> AnimatedScene:
    """Meshcat scene + animation of a recorded episode (``result.states``), at most ``max_frames`` frames.

    ``objects`` ({name: NovelObject}) defaults to :func:`episode_objects`.
    """
    _episode("result", result, ("states",))
    fps, max_frames = positive_int("fps", fps, MAX_FPS), integer("max_frames", max_frames, 2, MAX_FRAMES)
    if objects is not None:
        instance("objects", objects, dict)
        for key, obj in objects.items():
            text("objects key", key)
            instance(f"objects[{key!r}]", obj, NovelObject)
    if not result.states:
        raise ValueError("result has no recorded states: run the episode with record=True")
    objs = episode_objects(result) if objects is None else objects
    scene = AnimatedScene()
    table = trimesh.creation.box((1.0, 1.0, 0.01))
    scene.add_mesh("table", table.vertices, table.faces, color=(0.85, 0.8, 0.7), pose=translation([0, 0, -0.005]))
    for name, obj in objs.items():
        scene.add_mesh(name, obj.mesh.vertices, obj.mesh.faces, color=CATEGORY_COLORS.get(obj.category, (0.7, 0.7, 0.7)))
    for name, mesh in _link_meshes():
        color = (0.15, 0.15, 0.15) if ("finger" in name or "palm" in name) else (0.55, 0.7, 0.85)
        scene.add_mesh(name, mesh.vertices, mesh.faces, color=color)
    idx = np.unique(np.linspace(0, len(result.states) - 1, max_frames).round().astype(int))
    anim = Animation(default_framerate=fps)

    class _Root:
        path = MPath(("meshcat",))

    for frame, i in enumerate(idx):
        st = result.states[i]
        poses = dict(robot_part_poses(st["q"], st["fingers"], ROBOT_BASE))
        poses.update({name: st["objects"][name] for name in objs})
        with anim.at_frame(_Root(), frame) as fv:
            for name, T in poses.items():
                node = fv
                for part in name.split("/"):
                    node = node[part]
                node.set_transform(np.asarray(T, float))
    scene.set_camera([0.7, -0.8, 0.6], target=[-0.05, 0.0, 0.1])
    return scene.set_animation(anim)
