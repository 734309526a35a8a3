"""Pictures for the UR5 chapter: stick-figure arms, IK branches, reachability, paths, filmstrips, stages.

All functions draw on matplotlib axes and return the data they drew, so
notebooks and tests can check numbers rather than pixels. The arm is drawn
as the polyline through the origins of its DH frames (Gualtieri 2021,
Sec. 4.3 uses the same UR5), which shows the elbow and wrist branches of the
closed-form IK at a glance. The last group draws what each stage of the
pick-and-place pipeline (:mod:`pptutor.agents.pipeline`) produced: the
cloud, the fitted primitive, the grasp candidates and the planned paths.
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import trimesh

from pptutor.checks import accepts, finite_array, finite_float, instance, int_array, integer, point_cloud, \
    positive_float, positive_int, sequence, text
from pptutor.geometry.transforms import check_pose, check_poses, rotation_about_x, translation
from pptutor.planning.motion import interpolate
from pptutor.sim import ur5_kinematics as kin
from pptutor.sim.ur5 import UR5
from pptutor.sim.ur5_urdf import TCP_OFFSET
from pptutor.tasks.base import ROBOT_BASE
from pptutor.viz.meshcat_view import MeshcatScene
from pptutor.viz.ur5_replay import CATEGORY_COLORS, episode_objects
from pptutor.checks import axes as check_axes
from pptutor.viz._args import color as check_color
from pptutor.viz._args import figure as check_figure


def arm_polyline(q, base_pose=None) -> np.ndarray:
    """(8, 3) points (m, world frame): the origins of DH frames 0-6, then the grasp centre (TCP)."""
    B = np.eye(4) if base_pose is None else check_pose(base_pose, "base_pose")
    frames = np.array([B @ F for F in kin.fk_frames(q)])
    tcp = frames[-1] @ np.array([0.0, 0.0, TCP_OFFSET, 1.0])
    return np.vstack([frames[:, :3, 3], tcp[:3]])


def draw_arm(ax, q, base_pose=None, color="tab:blue", label: str | None = None) -> np.ndarray:
    """Draw the arm at ``q`` on a 3D axis in ``color`` (a matplotlib colour); returns the polyline drawn."""
    check_axes("ax", ax)
    check_color("color", color)
    if label is not None:
        text("label", label)
    pts = arm_polyline(q, base_pose)
    ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], "-o", color=color, ms=3, lw=2, label=label)
    ax.plot(*pts[-2:].T, "-", color="k", lw=3)
    return pts


def draw_base_3d(ax, base_pose=None, radius: float = 0.06, height: float = 0.089) -> None:
    """The arm's base as a grey cylinder (m) on a 3D axis, with the base frame's x, y, z arrows."""
    check_axes("ax", ax)
    B = np.eye(4) if base_pose is None else check_pose(base_pose, "base_pose")
    radius, height = positive_float("radius", radius), positive_float("height", height)
    th = np.linspace(0, 2 * np.pi, 25)
    for z in (0.0, height):
        ring = B[:3, :3] @ np.stack([radius * np.cos(th), radius * np.sin(th), np.full_like(th, z)]) + B[:3, 3:4]
        ax.plot(*ring, color="0.4", lw=1)
    for axis, color in zip(np.eye(3), ("tab:red", "tab:green", "tab:blue")):
        ax.quiver(*B[:3, 3], *(0.15 * B[:3, :3] @ axis), color=color, lw=1.5)


def plot_ik_solutions(T, fig=None) -> np.ndarray:
    """One 3D panel per IK solution of flange pose ``T`` (up to 8), with the base, axes in m; returns them."""
    if fig is not None:
        check_figure("fig", fig)
    sols = kin.ik(T)
    fig = fig or plt.figure(figsize=(12, 6.5))
    for k, q in enumerate(sols):
        ax = fig.add_subplot(2, 4, k + 1, projection="3d")
        draw_base_3d(ax)
        draw_arm(ax, q)
        ax.scatter(*T[:3, 3], color="red", s=30)
        ax.set_xlim(-0.8, 0.8), ax.set_ylim(-0.8, 0.8), ax.set_zlim(-0.4, 0.9)
        ax.set_box_aspect((1.6, 1.6, 1.3))          # metres look the same on every axis
        ax.set_xticks([-0.5, 0, 0.5]), ax.set_yticks([-0.5, 0, 0.5]), ax.set_zticks([0, 0.5])
        ax.tick_params(labelsize=6, pad=0)
        ax.set_xlabel("x (m)", fontsize=7, labelpad=-6), ax.set_ylabel("y (m)", fontsize=7, labelpad=-6)
        ax.set_zlabel("z (m)", fontsize=7, labelpad=-6)
        shoulder = "right" if np.cos(q[0] - sols[0][0]) > 0 else "left"
        ax.set_title(f"{k + 1}: shoulder {shoulder}, wrist {'+' if q[4] > 0 else '-'}, "
                     f"elbow {'+' if q[2] > 0 else '-'}", fontsize=8)
    fig.text(0.5, 0.01, "grey: base (DH frame 0, arrows x, y, z); blue: the links through the DH frame origins; "
             "black: flange to grasp centre; red dot: the flange position asked for", ha="center", fontsize=8)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    return sols


def draw_base_2d(ax_xy, ax_xz, base_pose=None, radius: float = 0.06, height: float = 0.089) -> None:
    """The arm's base as a disk in a top view and a rectangle in a side view (m)."""
    check_axes("ax_xy", ax_xy)
    check_axes("ax_xz", ax_xz)
    B = np.eye(4) if base_pose is None else check_pose(base_pose, "base_pose")
    radius, height = positive_float("radius", radius), positive_float("height", height)
    x, y = B[0, 3], B[1, 3]
    ax_xy.add_patch(plt.Circle((x, y), radius, color="0.5", alpha=0.6, label="arm base"))
    ax_xz.add_patch(plt.Rectangle((x - radius, B[2, 3]), 2 * radius, height, color="0.5", alpha=0.6))


def reachability_grid(robot, xs, ys, height: float = 0.15) -> np.ndarray:
    """Number of collision-free IK solutions (len(ys), len(xs)) of a top-down grasp at each (x, y, height).

    The grasp centre (TCP) is at the point, ``height`` > 0 m above the table top (z = 0), the hand
    pointing straight down.
    """
    instance("robot", robot, UR5)
    xs, ys = finite_array("xs", xs, (None,)), finite_array("ys", ys, (None,))
    height = positive_float("height", height)
    down = rotation_about_x(np.pi)
    out = np.zeros((len(ys), len(xs)), dtype=int)
    for i, y in enumerate(ys):
        for j, x in enumerate(xs):
            T_tool = robot.tool_from_tcp(translation([x, y, height]) @ down)
            out[i, j] = sum(not robot.in_collision(q) for q in robot.ik(T_tool))
    return out


def plot_tool_trace(ax_xy, ax_xz, robot, path, resolution: float = 0.02, **style) -> np.ndarray:
    """Trace of the TCP along joint ``path`` in top (x-y) and side (x-z) views; returns the (M, 3) trace."""
    check_axes("ax_xy", ax_xy)
    check_axes("ax_xz", ax_xz)
    instance("robot", robot, UR5)
    path = finite_array("path", path, (None, 6), min_rows=2)
    resolution = positive_float("resolution", resolution)
    pts = np.vstack([interpolate(a, b, resolution) for a, b in zip(path[:-1], path[1:])])
    trace = np.array([robot.tcp_from_tool(robot.fk(q))[:3, 3] for q in pts])
    ax_xy.plot(trace[:, 0], trace[:, 1], **style)
    ax_xz.plot(trace[:, 0], trace[:, 2], **style)
    return trace


def plot_filmstrip(frames, fig=None) -> list[str]:
    """Show (label, RGB image) pairs in one row; returns the labels.

    Each image is (H, W) grey, or (H, W, 3) / (H, W, 4) colour (floats in [0, 1] or uint8).
    """
    frames = sequence("frames", frames, 1)
    for k, fr in enumerate(frames):
        if isinstance(fr, (str, bytes)) or not hasattr(fr, "__len__") or len(fr) != 2:
            raise TypeError(f"frames[{k}] must be a (label, image) pair, got {type(fr).__name__}")
        text(f"frames[{k}] label", fr[0])
        img = np.asarray(fr[1]) if not isinstance(fr[1], (str, bytes)) else None
        if img is None or img.dtype.kind not in "uif" or not (img.ndim == 2 or (img.ndim == 3 and
                                                                                 img.shape[2] in (3, 4))):
            raise ValueError(f"frames[{k}] image must be an (H, W) or (H, W, 3|4) array of numbers, "
                             f"got {getattr(img, 'shape', type(fr[1]).__name__)}")
        if img.dtype.kind == "f" and not np.isfinite(img).all():
            raise ValueError(f"frames[{k}] image must be finite (no NaN or inf)")
    if fig is not None:
        check_figure("fig", fig)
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
    if not hasattr(result, "states"):
        raise TypeError(f"result must be an episode result with recorded states, got {type(result).__name__}")
    n_poses = positive_int("n_poses", n_poses, 1000)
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


# -- pictures of the pipeline's stages (chapter 06) -------------------------------------------------
def tcp_trace(path, base_pose=ROBOT_BASE, resolution: float = 0.02) -> np.ndarray:
    """(M, 3) grasp-centre positions (m) along joint ``path``, densely interpolated (pure kinematics)."""
    path = finite_array("path", path, (None, 6), min_rows=1)
    resolution = positive_float("resolution", resolution)
    base_pose = check_pose(base_pose, "base_pose")
    pts = np.vstack([interpolate(a, b, resolution) for a, b in zip(path[:-1], path[1:])]) if len(path) > 1 else path
    B = np.asarray(base_pose, float)
    return np.array([(B @ kin.fk(q) @ translation([0.0, 0.0, TCP_OFFSET]))[:3, 3] for q in pts])


@accepts("labels are any ints (-1 is pybullet's 'no object')", labels="negative")
def plot_cloud_views(ax_xy, ax_xz, points, labels, names: dict | None = None, size: float = 1.0) -> dict:
    """Scatter a cloud from above (x-y) and from the side (x-z), one colour per label; returns {label: count}.

    ``names`` maps labels to legend entries (labels not in it are drawn grey, as "other").
    """
    check_axes("ax_xy", ax_xy)
    check_axes("ax_xz", ax_xz)
    points = point_cloud("points", points)
    labels = int_array("labels", labels, (None,))
    if len(labels) != len(points):
        raise ValueError(f"labels must have one entry per row of points ({len(points)}), got {len(labels)}")
    if names is not None:
        instance("names", names, dict)
    size = positive_float("size", size)
    names = names or {}
    counts = {}
    palette = plt.get_cmap("tab10")
    for k, lab in enumerate(sorted(set(labels.tolist()), key=lambda v: (v not in names, v))):
        m = labels == lab
        counts[lab] = int(m.sum())
        color = palette(k % 10) if lab in names else "0.75"
        name = names.get(lab, "other")
        ax_xy.scatter(points[m, 0], points[m, 1], s=size, color=color, label=f"{name} ({m.sum()} points)")
        ax_xz.scatter(points[m, 0], points[m, 2], s=size, color=color)
    for ax, (a, b) in ((ax_xy, ("x", "y")), (ax_xz, ("x", "z"))):
        ax.set_aspect("equal")
        ax.set_xlabel(f"{a} (m)"), ax.set_ylabel(f"{b} (m)")
    ax_xy.legend(fontsize=7, markerscale=6, loc="best")
    return counts


def plot_cylinder_fit(ax_top, ax_profile, points, est) -> np.ndarray:
    """A fitted cylinder (:class:`~pptutor.perception.primitives.BottleEstimate`): the points across its
    axis with the fitted circles, and the fitted radius along the axis; returns the slab radii (m)."""
    from pptutor.perception.primitives import BottleEstimate  # noqa: PLC0415
    check_axes("ax_top", ax_top)
    check_axes("ax_profile", ax_profile)
    pts = point_cloud("points", points)
    instance("est", est, BottleEstimate)
    T = est.pose
    local = (pts - T[:3, 3]) @ T[:3, :3]               # object frame: z along the axis from the bottom
    sc = ax_top.scatter(local[:, 0], local[:, 1], s=1, c=local[:, 2], cmap="viridis")
    th = np.linspace(0, 2 * np.pi, 80)
    for r in est.slab_r:
        ax_top.plot(r * np.cos(th), r * np.sin(th), color="tab:red", lw=0.5, alpha=0.6)
    ax_top.set_aspect("equal")
    ax_top.set_xlabel("across the axis, $x$ (m)"), ax_top.set_ylabel("across the axis, $y$ (m)")
    ax_top.set_title("visible points and fitted circles", fontsize=9)
    plt.colorbar(sc, ax=ax_top, label="$s$, distance along the axis (m)")
    ax_profile.plot(est.slab_s, est.slab_r, "o-", color="tab:red", ms=3, label="fitted radius per slab")
    ax_profile.set_xlabel("$s$, distance from the estimated bottom (m)"), ax_profile.set_ylabel("radius (m)")
    ax_profile.set_ylim(0, max(0.05, 1.2 * est.max_radius))
    ax_profile.set_title("radius along the axis (wide end = bottom)", fontsize=9)
    ax_profile.legend(fontsize=7)
    return np.asarray(est.slab_r)


@accepts("no candidates: the points alone are drawn and 0 is returned", poses="empty")
def plot_grasp_candidates(ax_xy, ax_xz, points, poses, chosen: int | None = None, length: float = 0.05) -> int:
    """The object's points and each candidate hand as an approach arrow ending at its grasp centre
    (top and side views, m); the ``chosen`` one in red. Returns the number drawn."""
    check_axes("ax_xy", ax_xy)
    check_axes("ax_xz", ax_xz)
    pts = point_cloud("points", points)
    poses = check_poses(poses, "poses")
    if poses.ndim != 3:
        raise ValueError(f"poses must have shape (M, 4, 4), got {poses.shape}")
    if chosen is not None:
        integer("chosen", chosen, 0, len(poses) - 1)
    length = positive_float("length", length)
    for ax, (i, j), (a, b) in ((ax_xy, (0, 1), ("x", "y")), (ax_xz, (0, 2), ("x", "z"))):
        ax.scatter(pts[:, i], pts[:, j], s=1, color="tab:blue", label="object points")
        tail = poses[:, :3, 3] - length * poses[:, :3, 2]
        ax.quiver(tail[:, i], tail[:, j], length * poses[:, i, 2], length * poses[:, j, 2], angles="xy",
                  scale_units="xy", scale=1, color="0.45", width=0.004, label="candidate approach")
        if chosen is not None and len(poses):
            P = poses[chosen]
            ax.quiver(P[i, 3] - length * P[i, 2], P[j, 3] - length * P[j, 2], length * P[i, 2], length * P[j, 2],
                      angles="xy", scale_units="xy", scale=1, color="tab:red", width=0.008, label="first with a plan")
        ax.set_aspect("equal")
        ax.set_xlabel(f"{a} (m)"), ax.set_ylabel(f"{b} (m)")
    ax_xy.legend(fontsize=7, loc="best")
    return len(poses)


def plot_plan(ax_xy, ax_xz, plan, base_pose=ROBOT_BASE) -> dict:
    """The grasp centre's path through every piece of a :class:`~pptutor.planning.pick_place.PickPlacePlan`
    (top and side views, m, with the arm's base); returns {piece: (M, 3) trace}."""
    check_axes("ax_xy", ax_xy)
    check_axes("ax_xz", ax_xz)
    from pptutor.planning.pick_place import PickPlacePlan  # noqa: PLC0415
    instance("plan", plan, PickPlacePlan)
    base_pose = check_pose(base_pose, "base_pose")
    pieces = {"to pre-grasp": plan.grasp.to_pre, "approach": plan.grasp.approach, "lift": plan.grasp.lift,
              "transfer (object in hand)": plan.place.transfer, "descend": plan.place.descend,
              "retreat": plan.place.retreat, "home": plan.place.home}
    traces = {}
    for k, (name, path) in enumerate(pieces.items()):
        tr = tcp_trace(path, base_pose)
        traces[name] = tr
        color = plt.get_cmap("tab10")(k)
        ax_xy.plot(tr[:, 0], tr[:, 1], color=color, lw=2 if "transfer" in name else 1.2, label=name)
        ax_xz.plot(tr[:, 0], tr[:, 2], color=color, lw=2 if "transfer" in name else 1.2)
    draw_base_2d(ax_xy, ax_xz, base_pose)
    for ax, (a, b) in ((ax_xy, ("x", "y")), (ax_xz, ("x", "z"))):
        ax.set_aspect("equal")
        ax.set_xlabel(f"{a} (m)"), ax.set_ylabel(f"{b} (m)")
    ax_xz.axhline(0.0, color="0.3", lw=0.8)
    ax_xz.legend(*ax_xy.get_legend_handles_labels(), fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    return traces
