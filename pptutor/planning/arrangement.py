"""Arrangement planners: where should each object go? (Gualtieri 2021, Sec. 6.2.2, 6.4.1)

The top level of the three-level planner turns completed clouds into goals:
triples (T, c, i) -- move object i by transform T (applied to its cloud at
its current pose), at task cost c (:class:`~pptutor.planning.regrasp_planner.Goal`).
Offering several goals, for several objects, can only lower the best
regrasp cost the next level finds. One planner per task of Sec. 6.4.1:

* :func:`canonical_goals` -- an oracle that always asks for the same pose of
  an object: its model frame upright at a fixed spot (it is told the
  object's true pose, so that regrasping is studied without arrangement errors);
* :func:`bottle_goals` -- a bottle upright on a free coaster: its longest
  axis along gravity, the wider end down and centred over the coaster,
  several yaws about gravity (Sec. 6.2.2's example);
* :class:`HeightMapPacker` -- bin packing, the 3D irregular open-dimension
  problem: a *greedy bottom-left-fill heuristic on a height map* (a stated
  heuristic, not an optimal packer). The box floor is a grid; for each
  candidate orientation (the object's stable faces down, its footprint's
  principal axis along the box's x axis, then turned in steps of 90 degrees)
  and each grid position, the object is lowered until its underside
  touches the height map; candidates are ranked by the resulting pile height,
  then by y, then by x (bottom-left). Each goal's cost c is that pile height
  in cm, as in the ablation of Table 6.1.

All goals leave ``clearance`` m of air under the object: the hand lets go
just above the support.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pptutor.checks import (accepts, finite_array, finite_float, instance, integer, nonneg_int,
                            positive_int, sequence)
from pptutor.geometry.transforms import check_pose, check_poses, invert_pose, rotation_about_z, translation
from pptutor.planning.object_cloud import ObjectCloud
from pptutor.planning.regrasp_planner import Goal
from pptutor.planning.regrasp_samplers import place_on_face, support_faces

#: air (m) left under an object at its goal: the released object drops a few mm rather than scrapes,
#: and the planning world's 5 mm collision margin around the carried object stays clear of the support
PLACE_CLEARANCE = 0.008
#: most goals :class:`HeightMapPacker` keeps per object, and most cells of finger room between objects
MAX_GOALS, MAX_SPACING = 1000, 100
#: most cells of the packer's height map (a 2 m x 2 m floor at 1 mm), and the finest grid step (m): each
#: orientation slides every footprint cell over the whole grid, so the work grows as cell**-4
MAX_GRID_CELLS, MIN_CELL = 4_000_000, 0.001


@accepts("no air under the object: it is set down on the support", clearance="zero")
def canonical_goals(start_poses, goal_xy, support_z: float = 0.0, yaw: float = 0.0,
                    clearance: float = PLACE_CLEARANCE) -> list[Goal]:
    """One goal per object: its model frame (z up, base on z = 0) at ``goal_xy``, turned by ``yaw``,
    resting on a support whose top is at ``support_z``. ``start_poses`` (n, 4, 4) are the objects'
    true model-frame poses (the oracle's knowledge)."""
    poses = check_poses(finite_array("start_poses", start_poses, (None, 4, 4)), "start_poses")
    xy = finite_array("goal_xy", goal_xy, (2,))
    z = finite_float("support_z", support_z) + finite_float("clearance", clearance, 0.0)
    T_goal = translation([xy[0], xy[1], z]) @ rotation_about_z(finite_float("yaw", yaw))
    return [Goal(i, T_goal @ invert_pose(T0), 0.0) for i, T0 in enumerate(poses)]


def bottle_axis(points, normals=None) -> tuple[np.ndarray, np.ndarray, float]:
    """(base centre (3,), unit axis from base to top (3,), length m) of a bottle-like cloud.

    The axis is the cloud's principal direction of largest spread, refined
    with the ``normals`` when given (the side's normals are perpendicular to
    the axis of a solid of revolution); the base
    is the end whose points lie farther from the axis (the body is wider
    than the neck), measured over the last 15 % of the length at each end.
    """
    pts = finite_array("points", points, (None, 3), min_rows=10)
    c = pts.mean(axis=0)
    _, _, vt = np.linalg.svd(pts - c, full_matrices=False)
    u = vt[0]
    if normals is not None:
        # a surface of revolution: the side's normals are all perpendicular to the axis, so the
        # axis is the direction the side normals spread least along
        n = finite_array("normals", normals, (len(pts), 3))
        for limit in (0.5, 0.2):           # first the rough side, then the straight body only
            side = n[np.abs(n @ u) < limit]
            if len(side) >= 10:
                _, v = np.linalg.eigh(side.T @ side)
                u = v[:, 0] * np.sign(v[:, 0] @ u)
    s = (pts - c) @ u
    radial = np.linalg.norm((pts - c) - np.outer(s, u), axis=1)
    lo, hi = s.min(), s.max()
    L = hi - lo
    r_lo = radial[s <= lo + 0.15 * L].mean()
    r_hi = radial[s >= hi - 0.15 * L].mean()
    if r_hi > r_lo:
        u, lo, hi = -u, -hi, -lo
    base = c + lo * u
    # centre the base on the axis: the mean of the bottom slice
    bottom = pts[(pts - c) @ u <= lo + 0.05 * L]
    base = bottom.mean(axis=0) - ((bottom.mean(axis=0) - base) @ u) * u
    return base, u, float(L)


@accepts("no air under the object: it is set down on the support", clearance="zero")
@accepts("an object's index is a label; no work grows with it", index="huge")
def bottle_goals(bottle: ObjectCloud, index: int, coaster_tops, n_yaw: int = 6,
                 clearance: float = PLACE_CLEARANCE) -> list[Goal]:
    """Goals standing ``bottle`` (object ``index``) upright on each coaster of ``coaster_tops``
    ((k, 3) centres of the coasters' top faces, m), at ``n_yaw`` yaws each; cost 0."""
    instance("bottle", bottle, ObjectCloud)
    index = nonneg_int("index", index)
    tops = finite_array("coaster_tops", coaster_tops, (None, 3))
    n_yaw = integer("n_yaw", n_yaw, 1, 72)
    clearance = finite_float("clearance", clearance, 0.0)
    base, u, _ = bottle_axis(bottle.points, bottle.normals)
    # rotation taking u to +z
    v, cos = np.cross(u, [0.0, 0.0, 1.0]), float(u[2])
    if np.linalg.norm(v) < 1e-12:
        R = np.eye(3) if cos > 0 else np.diag([1.0, -1.0, -1.0])
    else:
        K = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
        R = np.eye(3) + K + K @ K / (1.0 + cos)
    up = np.eye(4)
    up[:3, :3], up[:3, 3] = R, -R @ base          # base to the origin, axis along +z
    lowest = float((bottle.points @ R.T + up[:3, 3])[:, 2].min())
    out = []
    for top in tops:
        for yaw in np.arange(n_yaw) * 2 * np.pi / n_yaw:
            X = translation([top[0], top[1], top[2] + clearance - lowest]) @ rotation_about_z(yaw) @ up
            out.append(Goal(index, X, 0.0))
    return out


@accepts("no gap along the walls, no cells between objects, no air under an object: each a tighter packing",
         wall_gap="zero", spacing="zero", clearance="zero")
@dataclass
class HeightMapPacker:
    """Greedy bottom-left-fill packing into an open box (see the module docstring).

    ``box_pose`` (4x4) puts the box frame at the centre of its inner floor (z up);
    ``inner_size`` (x, y) m; ``cell`` the grid step (m); ``n_goals`` candidates kept per object;
    ``wall_gap`` (m) kept free along the walls and ``spacing`` (cells) between objects, room for
    the fingers.
    """

    box_pose: np.ndarray
    inner_size: tuple[float, float]
    cell: float = 0.01
    n_goals: int = 6
    wall_gap: float = 0.015
    spacing: int = 1
    clearance: float = PLACE_CLEARANCE

    def __post_init__(self) -> None:
        self.box_pose = check_pose(self.box_pose, "box_pose")
        size = finite_array("inner_size", self.inner_size, (2,))
        if np.any(size <= 0):
            raise ValueError(f"inner_size must be two lengths > 0 (m), got {self.inner_size!r}")
        self.cell = finite_float("cell", self.cell, MIN_CELL, 0.05)
        self.n_goals = positive_int("n_goals", self.n_goals, MAX_GOALS)
        self.wall_gap = finite_float("wall_gap", self.wall_gap, 0.0)
        self.spacing = nonneg_int("spacing", self.spacing, MAX_SPACING)
        self.clearance = finite_float("clearance", self.clearance, 0.0)
        cells = np.floor((size - 2 * self.wall_gap) / self.cell)
        if not np.prod(np.maximum(cells, 1)) <= MAX_GRID_CELLS:
            raise ValueError(f"inner_size {tuple(size)} m at cell {self.cell:g} m makes more than "
                             f"{MAX_GRID_CELLS} height-map cells")
        self.n = np.maximum(cells.astype(int), 1)
        self.origin = -0.5 * self.n * self.cell          # box-frame (x, y) of grid corner (0, 0)
        self.heights = np.zeros(tuple(self.n))            # top of the pile per cell (m above the floor)

    def _to_box(self, points: np.ndarray) -> np.ndarray:
        inv = invert_pose(self.box_pose)
        return points @ inv[:3, :3].T + inv[:3, 3]

    def add_pile(self, points) -> None:
        """Raise the height map under ``points`` (N, 3) world frame (objects already in the box)."""
        p = self._to_box(finite_array("points", points, (None, 3)))
        ij = np.floor((p[:, :2] - self.origin) / self.cell).astype(int)
        ok = np.all((ij >= 0) & (ij < self.n), axis=1)
        np.maximum.at(self.heights, (ij[ok, 0], ij[ok, 1]), np.maximum(p[ok, 2], 0.0))

    def pile_height(self) -> float:
        return float(self.heights.max())

    def _profiles(self, q: np.ndarray):
        """Bottom and top height per footprint cell of points ``q`` (N, 3), box frame, min corner at 0."""
        ij = np.floor((q[:, :2] - q[:, :2].min(axis=0)) / self.cell).astype(int)
        shape = tuple(ij.max(axis=0) + 1)
        bottom = np.full(shape, np.inf)
        top = np.full(shape, -np.inf)
        np.minimum.at(bottom, (ij[:, 0], ij[:, 1]), q[:, 2])
        np.maximum.at(top, (ij[:, 0], ij[:, 1]), q[:, 2])
        return bottom, top

    def candidates(self, obj: ObjectCloud, index: int) -> list[tuple[float, int, int, int]]:
        """All (pile height, y cell, x cell, key) placements of ``obj``, best first; ``key`` makes
        the goal with :meth:`_goal` (until the next call).

        For each orientation the object's underside profile is slid over the
        grid; at each position it rests on the highest cell under its
        footprint grown by ``spacing`` cells (so that neighbours keep room for
        the fingers), and the pile's new height is recorded.
        """
        instance("obj", obj, ObjectCloud)
        integer("index", index, 0)
        out = []
        inv_box = invert_pose(self.box_pose)
        nx, ny = self.n
        for face in support_faces(obj.points, obj.centre_of_mass):
            # square the footprint with the box: its principal axis along the box's x, then turns of 90 deg
            flat = (inv_box @ place_on_face(obj.points, face.normal, 0.0, (0.0, 0.0), obj.centre_of_mass))
            xy = (obj.points @ flat[:3, :3].T)[:, :2]
            _, _, vt = np.linalg.svd(xy - xy.mean(axis=0), full_matrices=False)
            phi = float(np.arctan2(vt[0, 1], vt[0, 0]))
            for yaw in -phi + np.array([0.0, np.pi / 2, np.pi, 1.5 * np.pi]):
                X0 = inv_box @ place_on_face(obj.points, face.normal, yaw, (0.0, 0.0), obj.centre_of_mass)
                q = obj.points @ X0[:3, :3].T + X0[:3, 3]          # resting at z = 0, box frame
                bottom, top = self._profiles(q)
                g = self.spacing
                bottom = np.pad(bottom, g, constant_values=np.inf)
                for _ in range(g):                                   # grow the footprint by g cells
                    grown = bottom.copy()
                    grown[1:] = np.minimum(grown[1:], bottom[:-1])
                    grown[:-1] = np.minimum(grown[:-1], bottom[1:])
                    grown[:, 1:] = np.minimum(grown[:, 1:], bottom[:, :-1])
                    grown[:, :-1] = np.minimum(grown[:, :-1], bottom[:, 1:])
                    bottom = grown
                fx, fy = bottom.shape
                if fx > nx + 2 * g or fy > ny + 2 * g:
                    continue
                H = np.pad(self.heights, g, constant_values=0.0)   # the walls' gap is kept by the grid itself
                px, py = H.shape[0] - fx + 1, H.shape[1] - fy + 1
                lift = np.zeros((px, py))
                for a, b in zip(*np.nonzero(np.isfinite(bottom))):
                    lift = np.maximum(lift, H[a:a + px, b:b + py] - bottom[a, b])
                new_top = np.maximum(self.pile_height(), lift + float(np.max(top)))
                ii, jj = np.meshgrid(np.arange(px), np.arange(py), indexing="ij")
                out.append((new_top.ravel(), jj.ravel(), ii.ravel(), lift.ravel(), X0, q[:, :2].min(axis=0)))
        if not out:
            return []
        h, j, i, lift = (np.concatenate([o[k] for o in out]) for k in range(4))
        which = np.concatenate([np.full(len(o[0]), n) for n, o in enumerate(out)])
        order = np.lexsort((i, j, h))            # pile height, then y, then x: bottom-left first
        self._last = (out, h, j, i, lift, which)
        return [(float(h[k]), int(j[k]), int(i[k]), k) for k in order]

    def _goal(self, index: int, k: int) -> Goal:
        out, h, j, i, lift, which = self._last
        X0, corner = out[which[k]][4], out[which[k]][5]
        g = self.spacing
        shift = self.origin + np.array([i[k] - g, j[k] - g]) * self.cell + g * self.cell - corner
        Xb = translation([shift[0], shift[1], lift[k] + self.clearance]) @ X0
        return Goal(index, self.box_pose @ Xb, 100.0 * float(h[k]))

    def goals(self, objects: list[ObjectCloud], indices=None) -> list[Goal]:
        """The ``n_goals`` best placements of each object (costs: resulting pile height in cm)."""
        objects = sequence("objects", objects, of=ObjectCloud)
        if indices is None:
            idx = range(len(objects))
        else:
            idx = [integer(f"indices[{k}]", i, 0) for k, i in enumerate(sequence("indices", indices))]
            if len(idx) != len(objects):
                raise ValueError(f"indices must hold one index per object ({len(objects)}), got {len(idx)}")
        goals = []
        for obj, i in zip(objects, idx):
            cands = self.candidates(obj, int(i))
            seen, kept = set(), []
            for h, j, i_, k in cands:
                key = (i_ // 3, j // 3)          # spread the goals over the box floor
                if key in seen:
                    continue
                seen.add(key)
                kept.append(self._goal(int(i), k))
                if len(kept) >= self.n_goals:
                    break
            goals.extend(kept)
        return goals
