"""Pictures for the UR5 chapter: stick-figure arms, IK branches, reachability, paths, filmstrips.

All functions draw on matplotlib axes and return the data they drew, so
notebooks and tests can check numbers rather than pixels. The arm is drawn
as the polyline through the origins of its DH frames (Gualtieri 2021,
Sec. 4.3 uses the same UR5), which shows the elbow and wrist branches of the
closed-form IK at a glance.
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import trimesh

from pptutor.geometry.transforms import rotation_about_x, translation
from pptutor.planning.motion import interpolate
from pptutor.sim import ur5_kinematics as kin
from pptutor.sim.ur5 import UR5
from pptutor.sim.ur5_urdf import TCP_OFFSET
from pptutor.tasks.base import ROBOT_BASE
from pptutor.viz.meshcat_view import MeshcatScene
from pptutor.viz.ur5_replay import CATEGORY_COLORS, episode_objects


def arm_polyline(q, base_pose=None) -> np.ndarray:
    """(8, 3) points (m, world frame): the origins of DH frames 0-6, then the grasp centre (TCP)."""
    B = np.eye(4) if base_pose is None else np.asarray(base_pose, float)
    frames = np.array([B @ F for F in kin.fk_frames(q)])
    tcp = frames[-1] @ np.array([0.0, 0.0, TCP_OFFSET, 1.0])
    return np.vstack([frames[:, :3, 3], tcp[:3]])


def draw_arm(ax, q, base_pose=None, color="tab:blue", label=None) -> np.ndarray:
    """Draw the arm at ``q`` on a 3D axis; returns the polyline drawn."""
    pts = arm_polyline(q, base_pose)
    ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], "-o", color=color, ms=3, lw=2, label=label)
    ax.plot(*pts[-2:].T, "-", color="k", lw=3)
    return pts


def plot_ik_solutions(T, fig=None) -> np.ndarray:
    """One 3D panel per IK solution of flange pose ``T`` (up to 8); returns the solutions."""
    sols = kin.ik(T)
    fig = fig or plt.figure(figsize=(12, 6))
    for k, q in enumerate(sols):
        ax = fig.add_subplot(2, 4, k + 1, projection="3d")
        draw_arm(ax, q)
        ax.scatter(*T[:3, 3], color="red", s=30)
        ax.set_xlim(-0.8, 0.8), ax.set_ylim(-0.8, 0.8), ax.set_zlim(-0.4, 0.9)
        ax.set_xticks([]), ax.set_yticks([]), ax.set_zticks([])
        shoulder = "right" if np.cos(q[0] - sols[0][0]) > 0 else "left"
        ax.set_title(f"{k + 1}: shoulder {shoulder}, wrist {'+' if q[4] > 0 else '-'}, "
                     f"elbow {'+' if q[2] > 0 else '-'}", fontsize=8)
    fig.tight_layout()
    return sols


def reachability_grid(robot, xs, ys, height: float = 0.15) -> np.ndarray:
    """Number of collision-free IK solutions (len(ys), len(xs)) of a top-down grasp at each (x, y, height).

    The grasp centre (TCP) is at the point, the hand pointing straight down.
    """
    down = rotation_about_x(np.pi)
    out = np.zeros((len(ys), len(xs)), dtype=int)
    for i, y in enumerate(ys):
        for j, x in enumerate(xs):
            T_tool = robot.tool_from_tcp(translation([x, y, height]) @ down)
            out[i, j] = sum(not robot.in_collision(q) for q in robot.ik(T_tool))
    return out


def plot_tool_trace(ax_xy, ax_xz, robot, path, resolution: float = 0.02, **style) -> np.ndarray:
    """Trace of the TCP along joint ``path`` in top (x-y) and side (x-z) views; returns the (M, 3) trace."""
    pts = np.vstack([interpolate(a, b, resolution) for a, b in zip(path[:-1], path[1:])])
    trace = np.array([robot.tcp_from_tool(robot.fk(q))[:3, 3] for q in pts])
    ax_xy.plot(trace[:, 0], trace[:, 1], **style)
    ax_xz.plot(trace[:, 0], trace[:, 2], **style)
    return trace


def plot_filmstrip(frames, fig=None) -> list[str]:
    """Show (label, RGB image) pairs in one row; returns the labels."""
    fig = fig or plt.figure(figsize=(3 * len(frames), 2.6))
    for k, (label, img) in enumerate(frames):
        ax = fig.add_subplot(1, len(frames), k + 1)
        ax.imshow(img)
        ax.set_title(label)
        ax.axis("off")
    fig.tight_layout()
    return [f[0] for f in frames]


def episode_trail_scene(result, n_poses: int = 12):
    """Static meshcat scene of a recorded episode: the table, the coaster, and the bottle and the
    open/closed hand at ``n_poses`` moments spread over the recording (later = darker)."""
    if not result.states:
        raise ValueError("result has no recorded states: run the episode with record=True")
    objs = episode_objects(result)
    bottle, coaster = objs["bottle_0"], objs["coaster_0"]
    scene = MeshcatScene()
    table = trimesh.creation.box((1.0, 1.0, 0.01))
    scene.add_mesh("table", table.vertices, table.faces, color=(0.85, 0.8, 0.7), pose=translation([0, 0, -0.005]))
    first = result.states[0]["objects"]
    scene.add_mesh("coaster", coaster.mesh.vertices, coaster.mesh.faces, color=CATEGORY_COLORS["coaster"],
                   pose=first["coaster_0"])
    idx = np.linspace(0, len(result.states) - 1, int(n_poses)).round().astype(int)
    hands = []
    for k, i in enumerate(idx):
        st = result.states[i]
        shade = 0.85 - 0.6 * k / max(len(idx) - 1, 1)
        scene.add_mesh(f"bottle/{k:02d}", bottle.mesh.vertices, bottle.mesh.faces,
                       color=tuple(shade * c for c in CATEGORY_COLORS["bottle"]), opacity=0.5,
                       pose=st["objects"]["bottle_0"])
        hands.append(UR5.tcp_from_tool(ROBOT_BASE @ kin.fk(st["q"])))
    shades = np.linspace(0.8, 0.1, len(hands))[:, None] * np.ones((1, 3))
    scene.add_grippers("hands", hands, colors=shades)
    scene.set_camera([0.9, -0.9, 0.7], target=[0.0, 0.0, 0.1])
    return scene
