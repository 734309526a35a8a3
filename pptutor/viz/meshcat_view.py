"""3D scenes with meshcat: point clouds, meshes and gripper wireframes, live or as static HTML.

Chapters show what a depth sensor sees (Gualtieri 2021, Sec. 4.1, 4.2.1) as
coloured point clouds with candidate grasps drawn as wireframe hands.
A :class:`MeshcatScene` records meshcat drawing commands in this process.
It can then

* write a self-contained HTML file (:meth:`MeshcatScene.write_html`) or
  return the HTML text (:meth:`MeshcatScene.static_html`) with *no* server
  process at all: the commands are embedded next to meshcat's viewer script,
  exactly as meshcat's own server would pack them, with object ids made
  deterministic so the same scene gives byte-identical HTML;
* be shown live in JupyterLab (:meth:`MeshcatScene.show`), which starts a
  meshcat server. meshcat 0.3.2's ``close()`` does not stop that server, so
  :class:`LiveViewer` kills ``window.server_proc`` itself; every viewer is
  also closed at interpreter exit, and :func:`close_all_viewers` closes them
  on demand. The live iframe works only where the browser runs next to the
  kernel; the book uses the static HTML.

Colour helpers return (N, 3) floats in [0, 1]: :func:`colors_by_height`,
:func:`colors_by_normal`, :func:`colors_by_id`. :func:`gripper_wireframe` gives
line segments of a parallel-jaw hand in the frame convention of
:mod:`pptutor.grasping.hand` (z approach, y closing, x up; the closing region
is centred on the origin).

One-call helpers: :func:`cloud_scene` builds a scene from a cloud and
optional grasp poses, :func:`tabletop_scene` one from a pybullet tabletop
(object meshes, table, sensed cloud); ``.write_html(path)`` for the book,
``.show()`` live.
"""
from __future__ import annotations

import atexit
import base64
import contextlib
import io
import os
import uuid
import warnings
from pathlib import Path

import numpy as np

from pptutor.checks import accepts, boolean, finite_array, finite_float, instance, point_cloud, positive_float, \
    positive_int, probability, text, unit_rows
from pptutor.geometry.transforms import check_poses

_NAMESPACE = uuid.UUID("6d1c1f0e-0000-4000-8000-70707475746f")  # fixed: deterministic object ids
_LIVE: list["LiveViewer"] = []


def _mc():
    with warnings.catch_warnings():  # meshcat 0.3.2 imports a deprecated pyzmq module
        warnings.simplefilter("ignore", DeprecationWarning)
        import meshcat  # noqa: PLC0415 - heavy import (zmq, tornado) only when drawing
        import meshcat.geometry as g  # noqa: PLC0415
    return meshcat, g


def _points(name: str, value, ncols: int = 3) -> np.ndarray:
    return finite_array(name, value, (None, ncols))


def _cmap(name: str, value) -> str:
    import matplotlib  # noqa: PLC0415
    text(name, value)
    if value not in matplotlib.colormaps:
        raise ValueError(f"{name} must name a matplotlib colormap (e.g. 'viridis'), got {value!r}")
    return value


def _scene_args(grasps, point_size) -> list | None:
    positive_float("point_size", point_size, 1.0)
    if grasps is None:
        return None
    T = check_poses(np.zeros((0, 4, 4)) if isinstance(grasps, (list, tuple)) and not grasps else grasps, "grasps")
    if T.ndim != 3:
        raise ValueError(f"grasps must be a batch of 4x4 poses (M, 4, 4), got {T.shape}")
    return list(T)


def colors_by_height(points, lo: float | None = None, hi: float | None = None, cmap: str = "viridis") -> np.ndarray:
    """(N, 3) colours of ``points`` by their z (m), mapped from [lo, hi] (default: data range)."""
    import matplotlib  # noqa: PLC0415

    z = _points("points", points)[:, 2]
    lo = None if lo is None else finite_float("lo", lo)
    hi = None if hi is None else finite_float("hi", hi)
    cmap = _cmap("cmap", cmap)
    lo = float(z.min()) if lo is None and len(z) else (0.0 if lo is None else lo)
    hi = float(z.max()) if hi is None and len(z) else (1.0 if hi is None else hi)
    t = np.clip((z - lo) / max(hi - lo, 1e-12), 0.0, 1.0)
    return np.asarray(matplotlib.colormaps[cmap](t))[:, :3]


def colors_by_normal(normals) -> np.ndarray:
    """(N, 3) colours (n + 1) / 2 of unit ``normals``: x red, y green, z blue."""
    n = unit_rows("normals", normals, shape=(None, 3))
    return np.clip((n + 1.0) / 2.0, 0.0, 1.0)


@accepts("ids may be negative (-1 is pybullet's 'no object')", ids="negative")
def colors_by_id(ids, cmap: str = "tab10") -> np.ndarray:
    """(N, 3) colours, one per distinct integer id in ``ids`` (same id, same colour)."""
    import matplotlib  # noqa: PLC0415

    ids = np.asarray(ids)
    if ids.ndim != 1 or not np.issubdtype(ids.dtype, np.integer):
        raise ValueError(f"ids must be a 1-D integer array, got shape {ids.shape} dtype {ids.dtype}")
    cmap = _cmap("cmap", cmap)
    table = np.asarray(matplotlib.colormaps[cmap].colors)[:, :3]
    return table[np.mod(ids, len(table))]


def gripper_wireframe(pose, half_opening: float = 0.0425, finger_length: float = 0.055,
                      stem: float = 0.04) -> np.ndarray:
    """(5, 2, 3) world-frame segments of a hand at 4x4 ``pose``: two fingers, palm bar, stem.

    Fingers run along z at y = +-``half_opening`` from z = -L/2 to L/2 (L =
    ``finger_length``); the palm joins them at z = -L/2 and the stem leaves it
    backwards by ``stem`` (m), so the drawing points along the approach.
    """
    from pptutor.geometry.transforms import apply_pose, check_pose  # noqa: PLC0415

    from pptutor.checks import finite_float, positive_float  # noqa: PLC0415
    T = check_pose(pose, "pose")
    half_opening = positive_float("half_opening", half_opening)
    finger_length = positive_float("finger_length", finger_length)
    stem = finite_float("stem", stem, 0.0)
    h, L = half_opening, finger_length / 2
    local = np.array([
        [[0, -h, -L], [0, -h, L]], [[0, h, -L], [0, h, L]], [[0, -h, -L], [0, h, -L]],
        [[0, 0, -L], [0, 0, -L - stem]], [[-0.005, 0, -L - stem], [0.005, 0, -L - stem]],
    ], dtype=float)
    return apply_pose(T, local.reshape(-1, 3)).reshape(-1, 2, 3)


def _rgb(name: str, value) -> np.ndarray:
    """``value`` as one finite RGB colour (3,) (entries in [0, 1]; an alpha entry is dropped)."""
    c = finite_array(name, value, (None,))
    if len(c) not in (3, 4):
        raise ValueError(f"{name} must be an RGB colour (3 numbers in [0, 1]), got {len(c)} numbers")
    return c[:3]


def _hex(rgb) -> int:
    r, g, b = (int(round(255 * float(np.clip(c, 0, 1)))) for c in rgb[:3])
    return (r << 16) | (g << 8) | b


class MeshcatScene:
    """An in-process list of meshcat drawing commands (names are "/"-separated paths)."""

    def __init__(self) -> None:
        self._commands: dict[str, list[dict]] = {}
        self._uuids: dict[str, str] = {}

    # -- building ---------------------------------------------------------------
    def _deterministic(self, obj):
        if isinstance(obj, dict):
            return {k: (self._uuid(v) if k == "uuid" or k in ("geometry", "material") and isinstance(v, str)
                        else self._deterministic(v)) for k, v in obj.items()}
        if isinstance(obj, list):
            return [self._deterministic(v) for v in obj]
        return obj

    def _uuid(self, old: str) -> str:
        if old not in self._uuids:
            self._uuids[old] = str(uuid.uuid5(_NAMESPACE, str(len(self._uuids))))
        return self._uuids[old]

    def _set(self, name: str, meshcat_object) -> None:
        meshcat, _ = _mc()
        from meshcat.commands import SetObject  # noqa: PLC0415
        from meshcat.path import Path as MPath  # noqa: PLC0415

        if not name or not isinstance(name, str):
            raise ValueError(f"name must be a non-empty string, got {name!r}")
        path = MPath(("meshcat",) + tuple(p for p in name.split("/") if p))
        self._commands[name] = [self._deterministic(SetObject(meshcat_object, path=path).lower())]

    def add_points(self, name: str, points, colors=None, size: float = 0.003) -> "MeshcatScene":
        """Draw ``points`` (N, 3) with per-point ``colors`` (N, 3) in [0, 1] (default grey), ``size`` m."""
        _, g = _mc()
        pts = _points("points", points)
        size = positive_float("size", size, 1.0)
        col = np.full_like(pts, 0.6) if colors is None else _points("colors", colors)
        if len(col) != len(pts):
            raise ValueError(f"colors must have one row per point ({len(pts)}), got {len(col)}")
        geom = g.PointsGeometry(pts.T.astype(np.float32), color=col.T.astype(np.float32))
        self._set(name, g.Points(geom, g.PointsMaterial(size=float(size))))
        return self

    def add_segments(self, name: str, segments, color=(0.1, 0.1, 0.1)) -> "MeshcatScene":
        """Draw line ``segments`` (M, 2, 3) in one ``color`` (RGB in [0, 1]) or one colour per segment (M, 3)."""
        _, g = _mc()
        seg = finite_array("segments", segments, (None, 2, 3))
        col = finite_array("color", color)
        if col.shape != (3,) and col.shape != (len(seg), 3):
            raise ValueError(f"color must be one RGB colour (3,) or one per segment ({len(seg)}, 3), "
                             f"got shape {col.shape}")
        col = np.repeat(np.broadcast_to(col, (len(seg), 3)), 2, axis=0)
        geom = g.PointsGeometry(seg.reshape(-1, 3).T.astype(np.float32), color=col.T.astype(np.float32))
        self._set(name, g.LineSegments(geom, g.LineBasicMaterial(vertexColors=True)))
        return self

    def add_grippers(self, name: str, poses, colors=None, **hand) -> "MeshcatScene":
        """Draw a wireframe hand (:func:`gripper_wireframe`) per 4x4 pose, coloured per pose (K, 3)."""
        poses = list(poses)
        if not poses:
            raise ValueError("poses must hold at least one 4x4 pose")
        segs = np.concatenate([gripper_wireframe(T, **hand) for T in poses])
        col = np.tile([0.1, 0.1, 0.1], (len(poses), 1)) if colors is None else _points("colors", colors)
        if len(col) != len(poses):
            raise ValueError(f"colors must have one row per pose ({len(poses)}), got {len(col)}")
        return self.add_segments(name, segs, np.repeat(col, len(segs) // len(poses), axis=0))

    def add_mesh(self, name: str, vertices, faces, color=(0.7, 0.7, 0.7), opacity: float = 1.0,
                 pose=None) -> "MeshcatScene":
        """Draw a triangle mesh (vertices (V, 3) m, faces (F, 3) ints), optionally moved by 4x4 ``pose``."""
        _, g = _mc()
        from pptutor.geometry.transforms import apply_pose, check_pose  # noqa: PLC0415

        v = _points("vertices", vertices)
        if pose is not None:
            v = apply_pose(check_pose(pose, "pose"), v)
        if isinstance(faces, (str, bytes)) or faces is None:
            raise TypeError(f"faces must be an (F, 3) integer array, got {type(faces).__name__}")
        f = np.asarray(faces)
        if f.ndim != 2 or f.shape[1] != 3 or not np.issubdtype(f.dtype, np.integer):
            raise ValueError(f"faces must be an (F, 3) integer array, got shape {f.shape}")
        if f.size and (f.min() < 0 or f.max() >= len(v)):
            raise ValueError(f"faces must index the {len(v)} vertices, got indices {f.min()} to {f.max()}")
        color = _rgb("color", color)
        opacity = probability("opacity", opacity)
        material = g.MeshLambertMaterial(color=_hex(color), opacity=float(opacity), transparent=opacity < 1)
        self._set(name, g.Mesh(g.TriangularMeshGeometry(v, f), material))
        return self

    def _property(self, path: str, key: str, value) -> None:
        self._commands[f"{path}#{key}"] = [{"type": "set_property", "path": path, "property": key,
                                            "value": value}]

    def set_camera(self, position, target=(0.0, 0.0, 0.0)) -> "MeshcatScene":
        """Place the viewer's camera at world ``position`` (m, z up) orbiting ``target``."""
        t = finite_array("target", target, (3,))
        pos = finite_array("position", position, (3,)) - t
        T = np.eye(4)
        T[:3, 3] = t
        self._commands["/Cameras/default#transform"] = [{"type": "set_transform", "path": "/Cameras/default",
                                                         "matrix": [float(v) for v in T.T.ravel()]}]
        # meshcat's camera lives in a y-up frame: world (x, y, z) is (x, z, -y) there
        self._property("/Cameras/default/rotated/<object>", "position",
                       [float(pos[0]), float(pos[2]), float(-pos[1])])
        return self

    def show_grid(self, visible: bool = True) -> "MeshcatScene":
        """Show or hide meshcat's ground grid and axes."""
        visible = boolean("visible", visible)
        for path in ("/Grid", "/Axes"):
            self._property(path, "visible", bool(visible))
        return self

    def add_command(self, key: str, command: dict) -> "MeshcatScene":
        """Append a raw meshcat command (e.g. ``SetAnimation(...).lower()``) under ``key``.

        Commands are sent in the order their keys were first added; adding under
        an existing key replaces that key's commands.
        """
        text("key", key)
        if not isinstance(command, dict) or "type" not in command:
            raise TypeError("command must be a lowered meshcat command (a dict with a 'type')")
        self._commands.pop(key, None)
        self._commands[key] = [command]
        return self

    @property
    def names(self) -> list[str]:
        """Names of the drawn items, in drawing order."""
        return [n for n in self._commands if "#" not in n]

    # -- output -----------------------------------------------------------------
    def _packed(self) -> list[bytes]:
        import umsgpack  # noqa: PLC0415 - meshcat's own dependency

        return [umsgpack.packb(c) for cmds in self._commands.values() for c in cmds]

    def static_html(self) -> str:
        """Self-contained HTML page of the scene (meshcat viewer script inlined), no server needed."""
        meshcat, _ = _mc()
        viewer_js = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"
        # decoded synchronously, so commands run strictly in order (objects before animations)
        script = ("function _ppBytes(s) { const b = atob(s); const a = new Uint8Array(b.length);\n"
                  "  for (let i = 0; i < b.length; i++) a[i] = b.charCodeAt(i); return a; }\n"
                  + "".join('viewer.handle_command_bytearray(_ppBytes("' + base64.b64encode(b).decode("ascii")
                            + '"));\n' for b in self._packed()))
        return ("<!DOCTYPE html>\n<html>\n<head><meta charset=utf-8><title>pptutor scene</title>\n"
                "<style>body {margin: 0;} #meshcat-pane {width: 100vw; height: 100vh; overflow: hidden;}</style>\n"
                "</head>\n<body>\n<div id=\"meshcat-pane\"></div>\n<script>\n" + viewer_js.read_text()
                + "\n</script>\n<script>\nvar viewer = new MeshCat.Viewer(document.getElementById(\"meshcat-pane\"));\n"
                + script + "</script>\n</body>\n</html>\n")

    def write_html(self, path) -> Path:
        """Write :meth:`static_html` to ``path`` (parents created); return the path."""
        path = Path(instance("path", path, (str, os.PathLike), "str or path"))
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(self.static_html())
        return path

    def display_static(self, height: int = 400):
        """IPython HTML with the static scene in an iframe (for a notebook cell's output)."""
        from IPython.display import HTML  # noqa: PLC0415

        height = positive_int("height", height, 4096)
        doc = self.static_html().replace("&", "&amp;").replace('"', "&quot;")
        return HTML(f'<div style="height: {int(height)}px; width: 100%;"><iframe srcdoc="{doc}" '
                    f'style="width: 100%; height: 100%; border: none"></iframe></div>')

    def show(self, height: int = 400) -> "LiveViewer":
        """Start a meshcat server, send the scene to it and return the :class:`LiveViewer`.

        Make it the last expression of a cell to get the live iframe; call
        ``.close()`` (or :func:`close_all_viewers`) when done.
        """
        viewer = LiveViewer(positive_int("height", height, 4096))
        viewer.draw(self)
        return viewer


class LiveViewer:
    """A running meshcat server plus client, closed for real by :meth:`close`."""

    def __init__(self, height: int = 400) -> None:
        height = positive_int("height", height, 4096)         # before a server starts
        meshcat, _ = _mc()
        with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints its URL
            self.vis = meshcat.Visualizer()
        self.height = height
        _LIVE.append(self)

    @property
    def server_proc(self):
        """The server's ``subprocess.Popen`` (None once closed)."""
        return getattr(self.vis.window, "server_proc", None) if self.vis is not None else None

    def draw(self, scene: MeshcatScene) -> None:
        """Replace what the viewer shows by ``scene``."""
        instance("scene", scene, MeshcatScene)
        if self.vis is None:
            raise RuntimeError("this viewer is closed")
        window = self.vis.window
        window.zmq_socket.send_multipart([b"delete", b"/meshcat", __import__("umsgpack").packb(
            {"type": "delete", "path": "/meshcat"})])
        window.zmq_socket.recv()
        for cmds in scene._commands.values():
            for c in cmds:
                import umsgpack  # noqa: PLC0415

                window.zmq_socket.send_multipart([c["type"].encode(), c["path"].encode(), umsgpack.packb(c)])
                window.zmq_socket.recv()

    def server_html(self) -> str:
        """The static HTML as the running server packs it (meshcat's own ``static_html``)."""
        return self.vis.static_html()

    def _repr_html_(self) -> str:
        return self.vis.jupyter_cell(self.height).data if self.vis is not None else "<p>(viewer closed)</p>"

    def close(self) -> None:
        """Stop the server process and close the socket (safe to call twice)."""
        if self.vis is None:
            return
        proc = self.server_proc
        with contextlib.suppress(Exception):
            self.vis.window.zmq_socket.close(linger=0)
        if proc is not None and proc.poll() is None:
            proc.kill()
            proc.wait(timeout=10)
        if proc is not None:
            for stream in (proc.stdout, proc.stderr):
                with contextlib.suppress(Exception):
                    stream.close()
        self.vis = None
        if self in _LIVE:
            _LIVE.remove(self)

    def __enter__(self) -> "LiveViewer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def close_all_viewers() -> int:
    """Close every :class:`LiveViewer` still open; return how many were closed."""
    n = len(_LIVE)
    for v in list(_LIVE):
        v.close()
    return n


atexit.register(close_all_viewers)


def _grasp_colors(grasp_colors, grasps) -> None:
    """``grasp_colors`` (K, 3) RGB, one row per grasp; only with ``grasps``."""
    if grasp_colors is None:
        return
    if grasps is None:
        raise ValueError("grasp_colors needs grasps to colour (grasps is None)")
    col = _points("grasp_colors", grasp_colors)
    if len(col) != len(grasps):
        raise ValueError(f"grasp_colors must have one row per grasp ({len(grasps)}), got {len(col)}")


def cloud_scene(points, colors=None, grasps=None, grasp_colors=None, point_size: float = 0.003) -> MeshcatScene:
    """Scene with a point cloud ``points`` (N >= 1, 3) and optional wireframe hands at 4x4 ``grasps``."""
    grasps = _scene_args(grasps, point_size)
    point_cloud("points", points)
    _grasp_colors(grasp_colors, grasps)
    scene = MeshcatScene().add_points("cloud", points, colors, size=point_size)
    if grasps is not None and len(grasps):
        scene.add_grippers("grasps", grasps, grasp_colors)
    pts = _points("points", points)
    if len(pts):
        centre = (pts.min(axis=0) + pts.max(axis=0)) / 2
        reach = max(float(np.ptp(pts, axis=0).max()), 0.05)
        scene.set_camera(centre + reach * np.array([0.9, -0.9, 0.8]), centre)
    return scene.show_grid(False)


def tabletop_scene(world, cloud=None, colors=None, grasps=None, grasp_colors=None, mesh_opacity: float = 0.35,
                   point_size: float = 0.003) -> MeshcatScene:
    """Scene of a :class:`pptutor.sim.tabletop.Tabletop`: object meshes at their poses, table top, cloud.

    ``cloud`` is a :class:`pptutor.sim.camera.PointCloud` or (N, 3) points;
    without ``colors`` a PointCloud is coloured by object id.
    """
    from pptutor.sim.tabletop import Tabletop  # noqa: PLC0415
    instance("world", world, Tabletop)
    grasps = _scene_args(grasps, point_size)
    mesh_opacity = probability("mesh_opacity", mesh_opacity)
    if cloud is not None:
        point_cloud("cloud", getattr(cloud, "points", cloud), 0)
    elif colors is not None:
        raise ValueError("colors needs a cloud to colour (cloud is None)")
    if colors is not None:
        col = _points("colors", colors)
        if len(col) != len(getattr(cloud, "points", cloud)):
            raise ValueError(f"colors must have one row per point of cloud ({len(getattr(cloud, 'points', cloud))}), "
                             f"got {len(col)}")
    _grasp_colors(grasp_colors, grasps)
    scene = MeshcatScene()
    for k, (bid, obj) in enumerate(world.objects.items()):
        scene.add_mesh(f"objects/{obj.name}_{bid}", obj.mesh.vertices, obj.mesh.faces,
                       color=colors_by_id(np.array([bid]))[0], opacity=mesh_opacity, pose=world.object_pose(bid))
    hx, hy = world.table_half_extents[:2]
    scene.add_mesh("table", [[-hx, -hy, -0.001], [hx, -hy, -0.001], [hx, hy, -0.001], [-hx, hy, -0.001]],
                   np.array([[0, 1, 2], [0, 2, 3]]), color=(0.85, 0.8, 0.7))
    if cloud is not None:
        pts = getattr(cloud, "points", cloud)
        if colors is None and hasattr(cloud, "object_ids"):
            colors = colors_by_id(cloud.object_ids)
        scene.add_points("cloud", pts, colors, size=point_size)
    if grasps is not None and len(grasps):
        scene.add_grippers("grasps", grasps, grasp_colors)
    return scene.set_camera((0.35, -0.35, 0.35), (0.0, 0.0, 0.03)).show_grid(False)
