"""Pick descriptors: Trans, Crop and Proj of a point cloud (Gualtieri 2021, Def 4.1, App. B).

A descriptor summarises the points near a candidate gripper pose ``T`` as 12
orthographic images taken in the gripper's own frame:

    I = Proj(Crop(size, Trans(T^-1, C)))

* :func:`transform` is Alg B.1 (``R p + d`` for each point),
* :func:`crop` is Alg B.2 (keep points inside an origin-centred box, bounds
  inclusive),
* :func:`project` is Alg B.3 (three height maps, then three blocks of three
  normal channels).

Points are (N, 3) rows in metres (the dissertation stores them as 3 x N
columns); ``size`` is the box's full length, width and height in metres.
Indices of Alg B.3 are used 0-based: a point on the box's lower face lands in
row/column 0, a point on its upper face in row/column ``n - 1`` (in exact
arithmetic). The index is evaluated as ``((c + d/2) * (n - 1)) / d``, multiplying
first. Rounding can move a point that lies exactly on a cell boundary (an
upper-face point, for about one box size in ten) one cell down, and computing
``(n - 1) / d`` first rounds differently on such points, so a transcription
that is to match element for element must use the same order.
"""
from __future__ import annotations

import numpy as np

from pptutor.checks import accepts, finite_array, integer, point_cloud
from pptutor.geometry.transforms import check_pose, check_poses, invert_pose

N_CHANNELS = 12
#: the normal channels copy the given normals as they are (zero normals give the height maps alone)
_COPIES_NORMALS = "the normal channels copy the normals as given (zeros give the height maps alone)"
#: image size of the dissertation's descriptors: 12 images of 60 x 60 pixels (Fig 4.2, Sec. 4.1.5)
DISSERTATION_SHAPE = (60, 60)
#: the two pick-descriptor volumes of Sec. 4.2.2 (m): "standard" 10 x 10 x 20 cm and
#: "large-volume" (LV) 20 x 20 x 40 cm, as Def 4.1's (length, width, height). We lay them
#: on the hand frame's (x up, y closing, z approach) axes in that order; the dissertation
#: does not say which hand axis the longest side follows.
STANDARD_PICK_VOLUME = (0.10, 0.10, 0.20)
LARGE_PICK_VOLUME = (0.20, 0.20, 0.40)


def _cloud(name: str, points) -> np.ndarray:
    return point_cloud(name, points, min_points=0)


def _size(size) -> np.ndarray:
    d = finite_array("size", size, (3,))
    if np.any(d <= 0):
        raise ValueError(f"size must be three positive lengths (length, width, height in m), got {d.tolist()}")
    return d


def _shape(shape) -> tuple[int, int]:
    try:
        nx, ny = shape
    except (TypeError, ValueError):
        raise ValueError(f"shape must be a pair of integers (nx, ny), got {shape!r}") from None
    return integer("shape[0]", nx, 2), integer("shape[1]", ny, 2)


def transform(T, points) -> np.ndarray:
    """Alg B.1: map each row p of ``points`` (N, 3) to ``R p + d`` for the pose ``T`` (4, 4)."""
    T = check_pose(T)
    pts = _cloud("points", points)
    return pts @ T[:3, :3].T + T[:3, 3]


def crop(size, points) -> tuple[np.ndarray, np.ndarray]:
    """Alg B.2: the rows of ``points`` inside the box of full extents ``size`` centred at the origin.

    Bounds are inclusive (``-size/2 <= p <= size/2`` on every axis). Returns the
    kept points (M, 3), in their original order, and their indices (M,) into
    ``points``.
    """
    d = _size(size)
    pts = _cloud("points", points)
    half = 0.5 * d
    inside = np.all((pts >= -half) & (pts <= half), axis=1)
    idx = np.flatnonzero(inside)
    return pts[idx], idx


# (row axis, column axis, depth axis, first normal channel) of the three views of Alg B.3
_VIEWS = ((0, 1, 2, 3), (0, 2, 1, 6), (1, 2, 0, 9))


def _cell_winners(cell: np.ndarray, v: np.ndarray, n_cells: int) -> tuple[np.ndarray, np.ndarray]:
    """For each cell hit by a point with v > 0, the first point index holding the largest v.

    This is what the sequential loop of Alg B.3 leaves behind: a point replaces the
    stored value only when strictly larger, so among ties the earliest point wins.
    """
    keep = np.flatnonzero(v > 0.0)
    cell, v = cell[keep], v[keep]
    best = np.zeros(n_cells)
    np.maximum.at(best, cell, v)
    is_best = v == best[cell]
    first = np.full(n_cells, keep.size, dtype=np.int64)
    np.minimum.at(first, cell[is_best], np.flatnonzero(is_best))
    cells = np.flatnonzero(first < keep.size)
    return cells, keep[first[cells]]


@accepts(_COPIES_NORMALS, normals="unit")
def project(size, points, normals, shape=(60, 60)) -> np.ndarray:
    """Alg B.3: the (nx, ny, 12) descriptor image of a cropped cloud and its normals.

    ``points`` (N, 3) must lie inside the box ``size`` (crop first); ``normals``
    (N, 3) are the surface normals of those points in the same frame. Each of
    the three images looks along a box axis (+z, +y, +x in turn, seen from the
    box's -z, -y, -x face): a point falls in the cell ``floor((c + d/2) (n - 1) / d)``
    of the two image axes and has value ``v = 1 - (c + d/2) / d`` along the
    depth axis ``c``, so v is 1 on the face nearest that viewer (c = -d/2; for
    the first image the palm side of the hand) and 0 on the far face. A cell
    keeps the largest v seen (strictly larger replaces, so the earliest point
    wins ties; v = 0 never writes) and that point's normal.

    Channels: 0 top height map (rows x, columns y, depth z), 1 side height map
    (rows x, columns z, depth y), 2 side height map (rows y, columns z, depth
    x); 3:6, 6:9, 9:12 the normals (x, y, z components) of the points kept in
    channels 0, 1, 2. As in Alg B.3, the row index always uses ``nx`` and the
    column index ``ny``, whichever box axes they come from.
    """
    d = _size(size)
    pts = _cloud("points", points)
    nrm = _cloud("normals", normals)
    nx, ny = _shape(shape)
    if nrm.shape != pts.shape:
        raise ValueError(f"normals must have the shape of points {pts.shape}, got {nrm.shape}")
    half = 0.5 * d
    if np.any(pts < -half) or np.any(pts > half):
        raise ValueError("points must lie inside the box of extents size (call crop first)")
    image = np.zeros((nx, ny, N_CHANNELS))
    flat = image.reshape(nx * ny, N_CHANNELS)
    for channel, (a, b, c, start) in enumerate(_VIEWS):
        j = np.floor((pts[:, a] + half[a]) * (nx - 1) / d[a]).astype(np.int64)
        k = np.floor((pts[:, b] + half[b]) * (ny - 1) / d[b]).astype(np.int64)
        v = 1.0 - (pts[:, c] + half[c]) / d[c]
        cells, winners = _cell_winners(j * ny + k, v, nx * ny)
        flat[cells, channel] = v[winners]
        flat[cells, start:start + 3] = nrm[winners]
    return image


@accepts(_COPIES_NORMALS, normals="unit")
def pick_descriptor(cloud, normals, T, size, shape=(60, 60)) -> np.ndarray:
    """Def 4.1: ``Proj(Crop(size, Trans(T^-1, cloud)))`` with normals rotated into the gripper frame.

    ``cloud`` and ``normals`` are (N, 3) in the world frame, ``T`` (4, 4) the
    gripper pose in the world, ``size`` the box extents (m) in the gripper
    frame. Returns the (nx, ny, 12) image of :func:`project`; an empty crop
    gives an all-zero image.
    """
    pts = _cloud("cloud", cloud)
    nrm = _cloud("normals", normals)
    if nrm.shape != pts.shape:
        raise ValueError(f"normals must have the shape of cloud {pts.shape}, got {nrm.shape}")
    T_inv = invert_pose(T)
    local = transform(T_inv, pts)
    kept, idx = crop(size, local)
    local_normals = nrm[idx] @ T_inv[:3, :3].T
    return project(size, kept, local_normals, shape)


def pixel_size(size, shape=DISSERTATION_SHAPE) -> np.ndarray:
    """(3, 2) metres per pixel (rows, columns) of the three views of :func:`project`.

    Row i is image i (views along z, y, x). Cells are ``d / (n - 1)`` wide
    (the index of Alg B.3 maps the box's faces onto cells 0 and n - 1), so
    the pixels are square only when the box and the image have matching
    aspect ratios: draw descriptors with these sizes (equal aspect, metres on
    the axes) to see the true shape.
    """
    d = _size(size)
    nx, ny = _shape(shape)
    return np.array([[d[a] / (nx - 1), d[b] / (ny - 1)] for a, b, _, _ in _VIEWS])


@accepts(_COPIES_NORMALS, normals="unit")
def pick_descriptors(cloud, normals, poses, size=STANDARD_PICK_VOLUME, shape=DISSERTATION_SHAPE) -> np.ndarray:
    """(M, nx, ny, 12) :func:`pick_descriptor` of each gripper pose in ``poses`` (M, 4, 4).

    Defaults: the standard volume of Sec. 4.2.2 at the dissertation's 60 x 60
    resolution; pass :data:`LARGE_PICK_VOLUME` for the LV variant, or any
    ``size`` (m) and ``shape`` (pixels).
    """
    pts = _cloud("cloud", cloud)
    nrm = _cloud("normals", normals)
    if nrm.shape != pts.shape:
        raise ValueError(f"normals must have the shape of cloud {pts.shape}, got {nrm.shape}")
    T = check_poses(poses, "poses")
    if T.ndim != 3:
        raise ValueError(f"poses must have shape (M, 4, 4), got {T.shape}")
    d = _size(size)
    nx, ny = _shape(shape)
    out = np.zeros((len(T), nx, ny, N_CHANNELS))
    for m in range(len(T)):
        out[m] = pick_descriptor(pts, nrm, T[m], d, (nx, ny))
    return out
