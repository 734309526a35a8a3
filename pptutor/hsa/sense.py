"""The virtual sensor of a sense-move-effect system (Gualtieri 2021, Defs 5.1-5.2, Sec. 5.2.1, Fig. 5.16).

Def. 5.2 gives the robot a movable, zoomable sensor: ``sense(T_s, z)``
looks at the points of the scene cloud that fall inside a box of size ``z``
(m, three side lengths) placed at pose ``T_s`` and returns a small image of
fixed resolution. Footnote 1 spells the image out as three steps,
``I = Proj(Crop(Trans(T_s^-1, C), z))``:

* **Trans** -- express the cloud in the sensor frame (``T_s^-1`` applied to every point);
* **Crop** -- keep the points with ``|x| <= z_x/2``, ``|y| <= z_y/2``, ``|z| <= z_z/2``;
* **Proj** -- project orthographically onto one image per view direction.

Conventions here. The sensor frame is the hand frame of
:mod:`pptutor.grasping.hand` (z the approach, y the closing direction, x
across the pads), so a sensor pose is also a candidate hand pose. A view
looks along one of the frame's axes from the face of the box it enters by;
each pixel holds ``1 - s / depth`` for the nearest cropped point along its
ray (``s`` its distance from that face, ``depth`` the box's extent along
the ray): 1 at the entry face, near 0 at the far face, and 0 where nothing
was hit. With the sensor looking straight down this is a height map of the
box, scaled to [0, 1]. ``directions`` picks the views: ``("z",)`` gives the
single height map of Secs 5.3.2-5.3.3, ``("z", "y", "x")`` the three
projections of Fig. 5.16 (along the approach, the closing axis and the
third axis).

Image axes: for the "z" view, rows follow the sensor's x and columns its y;
for "y", rows x and columns z; for "x", rows y and columns z. Pixel ``k`` of
an axis of length ``a`` covers ``[-a/2 + k a/n, -a/2 + (k+1) a/n)``.

A table (the plane ``z_world = table_z``) can be added analytically: every
pixel whose ray meets the plane inside the box sees it, so the background
of a height map tells the network how far the sensor is above the table
(the point clouds of the dissertation's simulations include the table's
height the same way).
"""
from __future__ import annotations

import numpy as np

from pptutor.checks import accepts, finite_array, finite_float, one_of, point_cloud, positive_int, sequence
from pptutor.geometry.transforms import check_pose

#: view directions and (row axis, column axis, ray axis) in the sensor frame
VIEWS: dict[str, tuple[int, int, int]] = {"z": (0, 1, 2), "y": (0, 2, 1), "x": (1, 2, 0)}
#: largest image side (pixels)
MAX_PX = 1024

_EMPTY = "an empty cloud (or an empty crop) is a box with nothing in it: blank images, not an error"
#: why an empty scene cloud is not an error for a deep HSA decision either
EMPTY_SCENE = "an empty cloud is a scene with nothing to see: blank images, the networks still rank the offsets"


def _box_size(name: str, z) -> np.ndarray:
    """``z`` (three side lengths in m, or one number for a cube) as a positive (3,) float array."""
    arr = finite_array(name, z)
    if arr.shape not in ((), (1,), (3,)):
        raise ValueError(f"{name} must be one side length or three (m), got shape {arr.shape}")
    arr = np.broadcast_to(arr, (3,)).astype(float)
    if np.any(arr <= 0):
        raise ValueError(f"{name} must hold three positive side lengths (m), got {arr}")
    return arr


def _view_directions(directions) -> tuple[str, ...]:
    """``directions`` as a non-empty tuple of view names ("z", "y", "x")."""
    items = sequence("directions", directions, 1)
    return tuple(one_of(f"directions[{i}]", d, tuple(VIEWS)) for i, d in enumerate(items))


def _sense_args(points, T_s, z, n, directions, table_z):
    pts = point_cloud("points", points, min_points=0)
    T = check_pose(T_s, "T_s")
    size = _box_size("z", z)
    n = positive_int("n", n, MAX_PX)
    dirs = _view_directions(directions)
    tz = None if table_z is None else finite_float("table_z", table_z)
    return pts, T, size, n, dirs, tz


@accepts(_EMPTY, points="empty")
def to_sensor_frame(points: np.ndarray, T_s: np.ndarray) -> np.ndarray:
    """Trans of fn. 1: points (N, 3) in world coordinates expressed in the frame of pose ``T_s``."""
    return _to_sensor_frame(point_cloud("points", points, min_points=0), check_pose(T_s, "T_s"))


def _to_sensor_frame(points: np.ndarray, T_s: np.ndarray) -> np.ndarray:
    return (points - T_s[:3, 3]) @ T_s[:3, :3]


@accepts(_EMPTY, local="empty")
def crop_mask(local: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Crop of fn. 1: which sensor-frame points (N, 3) lie in the box of side lengths ``z`` about the origin."""
    return _crop_mask(finite_array("local", local, (None, 3)), _box_size("z", z))


def _crop_mask(local: np.ndarray, z: np.ndarray) -> np.ndarray:
    return ((np.abs(local[:, 0]) <= 0.5 * z[0]) & (np.abs(local[:, 1]) <= 0.5 * z[1])
            & (np.abs(local[:, 2]) <= 0.5 * z[2]))


def _table_image(T_s: np.ndarray, z: np.ndarray, n: int, rows: int, cols: int, ray: int,
                 table_z: float) -> np.ndarray:
    """Values ``1 - s/depth`` where each pixel's ray meets the plane z_world = ``table_z`` inside the box."""
    centres_r = -0.5 * z[rows] + (np.arange(n) + 0.5) * z[rows] / n
    centres_c = -0.5 * z[cols] + (np.arange(n) + 0.5) * z[cols] / n
    normal = T_s[2, :3]                       # world z axis seen in the sensor frame
    offset = table_z - T_s[2, 3]              # plane: normal . q = offset (q in the sensor frame)
    along = normal[ray]
    out = np.zeros((n, n))
    if abs(along) < 1e-12:                    # rays parallel to the table
        return out
    start = -0.5 * z[ray]
    s = (offset - normal[rows] * centres_r[:, None] - normal[cols] * centres_c[None, :]
         - normal[ray] * start) / along       # distance from the entry face along +ray
    hit = (s >= 0.0) & (s <= z[ray])
    out[hit] = 1.0 - s[hit] / z[ray]
    return out


@accepts(_EMPTY, local="empty")
def project(local: np.ndarray, z: np.ndarray, n: int, direction: str = "z") -> np.ndarray:
    """Proj of fn. 1 for one view: (n, n) image of cropped sensor-frame points ``local`` (N, 3).

    Each pixel keeps the nearest point along the view's ray (the largest value ``1 - s/depth``).
    """
    local = finite_array("local", local, (None, 3))
    z = _box_size("z", z)
    n = positive_int("n", n, MAX_PX)
    direction = one_of("direction", direction, tuple(VIEWS))
    return _project(local, z, n, direction)


def _project(local: np.ndarray, z: np.ndarray, n: int, direction: str = "z") -> np.ndarray:
    rows, cols, ray = VIEWS[direction]
    img = np.zeros(n * n)
    if len(local) == 0:
        return img.reshape(n, n)
    r = np.minimum(((local[:, rows] / z[rows] + 0.5) * n).astype(np.int64), n - 1)
    c = np.minimum(((local[:, cols] / z[cols] + 0.5) * n).astype(np.int64), n - 1)
    value = 0.5 - local[:, ray] / z[ray]      # 1 at the entry face (ray coordinate -z/2), 0 at the far face
    np.maximum.at(img, r * n + c, value)
    return img.reshape(n, n)


@accepts(_EMPTY, points="empty")
def sense_fast(points: np.ndarray, T_s: np.ndarray, z: np.ndarray, n: int, directions=("z",),
               table_z: float | None = None) -> np.ndarray:
    """:func:`sense` as float32 (len(directions), n, n), with ``n`` required (the agents' inner loop calls an
    unchecked twin of it)."""
    return _sense_fast(*_sense_args(points, T_s, z, n, directions, table_z))


def _sense_fast(points: np.ndarray, T_s: np.ndarray, z: np.ndarray, n: int, directions=("z",),
                table_z: float | None = None) -> np.ndarray:
    local = _to_sensor_frame(points, T_s)
    local = local[_crop_mask(local, z)]
    out = np.empty((len(directions), n, n), dtype=np.float32)
    for k, d in enumerate(directions):
        img = _project(local, z, n, d)
        if table_z is not None:
            rows, cols, ray = VIEWS[d]
            img = np.maximum(img, _table_image(T_s, z, n, rows, cols, ray, table_z))
        out[k] = img
    return out


@accepts(_EMPTY, points="empty")
def sense_shifted(points: np.ndarray, T_s: np.ndarray, shifts: np.ndarray, z: np.ndarray, n: int,
                  directions=("z",), table_z: float | None = None) -> np.ndarray:
    """``sense(T_s @ translation(shift), z)`` for many ``shifts`` (K, 3) (sensor frame, m) at once, float32
    (K, len(directions), n, n): the candidate images of lookahead HSA (Sec. 5.2.3) in one pass."""
    points, T_s, z, n, directions, table_z = _sense_args(points, T_s, z, n, directions, table_z)
    shifts = finite_array("shifts", shifts, (None, 3), min_rows=1)
    return _sense_shifted(points, T_s, shifts, z, n, directions, table_z)


def _sense_shifted(points: np.ndarray, T_s: np.ndarray, shifts: np.ndarray, z: np.ndarray, n: int,
                   directions=("z",), table_z: float | None = None) -> np.ndarray:
    local = _to_sensor_frame(points, T_s)
    K = len(shifts)
    out = np.zeros((K, len(directions), n, n), dtype=np.float32)
    for k0 in range(0, K, 16):                                  # 16 candidates at a time bound the memory
        sh = shifts[k0:k0 + 16]
        moved = local[None, :, :] - sh[:, None, :]                       # (k, N, 3)
        inside = ((np.abs(moved[..., 0]) <= 0.5 * z[0]) & (np.abs(moved[..., 1]) <= 0.5 * z[1])
                  & (np.abs(moved[..., 2]) <= 0.5 * z[2]))
        cand, idx = np.nonzero(inside)
        pts = moved[cand, idx]
        for j, d in enumerate(directions):
            rows, cols, ray = VIEWS[d]
            flat = np.zeros(len(sh) * n * n)
            if len(pts):
                r = np.minimum(((pts[:, rows] / z[rows] + 0.5) * n).astype(np.int64), n - 1)
                c = np.minimum(((pts[:, cols] / z[cols] + 0.5) * n).astype(np.int64), n - 1)
                np.maximum.at(flat, cand * n * n + r * n + c, 0.5 - pts[:, ray] / z[ray])
            img = flat.reshape(len(sh), n, n)
            if table_z is not None:
                # the plane's offset in each shifted frame; the rest as in _table_image, for all shifts at once
                normal = T_s[2, :3]
                along = normal[ray]
                if abs(along) >= 1e-12:
                    cr = -0.5 * z[rows] + (np.arange(n) + 0.5) * z[rows] / n
                    cc = -0.5 * z[cols] + (np.arange(n) + 0.5) * z[cols] / n
                    offset = table_z - (T_s[2, 3] + sh @ normal)
                    dist = (offset[:, None, None] - normal[rows] * cr[None, :, None] - normal[cols] * cc[None, None, :]
                            + normal[ray] * 0.5 * z[ray]) / along
                    hit = (dist >= 0.0) & (dist <= z[ray])
                    img = np.maximum(img, np.where(hit, 1.0 - dist / z[ray], 0.0))
            out[k0:k0 + len(sh), j] = img
    return out


@accepts(_EMPTY, points="empty")
def sense(points, T_s, z, n: int = 32, directions=("z",), table_z: float | None = None) -> np.ndarray:
    """``sense(T_s, z)`` of Def. 5.2: images (len(directions), n, n) in [0, 1] of the box ``z`` at ``T_s``.

    ``points`` (N, 3): the scene cloud, world frame (m). ``T_s``: 4x4 sensor
    pose. ``z``: the box's side lengths (3,) in m, or one number for a cube.
    ``n``: pixels per image side. ``directions``: any of "z", "y", "x" (see
    the module docstring). ``table_z``: height (m) of a table plane to add,
    or None.
    """
    return _sense_fast(*_sense_args(points, T_s, z, n, directions, table_z))


def pixel_of(local_xy, z, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(row, column) of the "z" view's pixel holding sensor-frame positions ``local_xy`` (..., 2), for drawing."""
    xy = finite_array("local_xy", local_xy, (..., 2))
    size = _box_size("z", z)
    n = positive_int("n", n, MAX_PX)
    r = np.clip(((xy[..., 0] / size[0] + 0.5) * n).astype(int), 0, n - 1)
    c = np.clip(((xy[..., 1] / size[1] + 0.5) * n).astype(int), 0, n - 1)
    return r, c
