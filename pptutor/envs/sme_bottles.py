"""Bottles on coasters as a fast move-effect domain (Gualtieri 2021, Sec. 5.3.3, fn. 7, Fig. 5.11).

Two procedural bottles (:mod:`pptutor.objects`, heights 10-20 cm; a pool of
training bottles, held-out test bottles for evaluation) and two coasters
stand apart in a square of +-18 cm; each bottle is upright with probability
1/3 and lies on its side otherwise; optionally three distractor blocks with
sides of 1-4 cm (Fig. 5.11). Objects are complete surface clouds with
outward normals, as in the dissertation's simulation.

Conditions, geometric (fn. 7):

* **grasp** -- the open hand (:class:`~pptutor.grasping.hand.HandGeometry`)
  stays above the table and touches nothing with its fingers or palm, its
  closing region holds points of exactly one object, that object is a
  bottle and the grasp is antipodal within the 30-degree cone
  (:data:`~pptutor.geometry.antipodal.BOTTLE_CONE_HALF_ANGLE`, via
  :func:`pptutor.grasping.labels.required_half_angle`). Closing centres the
  bottle between the pads; it is then carried at that offset.
* **place** -- the carried bottle's axis within :data:`PLACE_TILT_DEG` of
  vertical, its centre of mass at least 2 cm inside the rim of a coaster no
  other bottle occupies (seen from above), its bottom within 2 cm of the
  coaster's top; the bottle then stands on the coaster. Released anywhere
  else it leaves the scene (the original simulation did the same).

Rewards (Sec. 5.3.3): +1 for grasping an unplaced bottle more than 4 cm
above its bottom, -1 for grasping a placed bottle, +1 for a place, 0
otherwise; t_max = 4.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from pptutor.checks import finite_array, finite_float, instance, integer, one_of, positive_int, probability
from pptutor.checks import seed as check_seed
from pptutor.envs.sme_domain import MoveEffectDomain
from pptutor.geometry.antipodal import BOTTLE_CONE_HALF_ANGLE
from pptutor.geometry.transforms import check_pose, rotation_about_x, rotation_about_z
from pptutor.grasping.hand import HandGeometry, hand_collides, in_box
from pptutor.grasping.labels import required_half_angle
from pptutor.objects.categories import make_object, split_seeds
from pptutor.objects.sampling import full_view_cloud
from pptutor.tasks.bottles_on_coasters import BOTTOM_TOL, MIN_GRASP_HEIGHT, RIM_MARGIN

CENTRE = np.array([0.02, 0.0])   #: centre of the +-18 cm square (m), as the pegs domain
HALF_WIDTH = 0.18                #: m
GAP = 0.01                       #: m of free table between footprints at the start
PLACE_TILT_DEG = 10.0            #: a placed bottle's axis within this angle of vertical (the original: 3 deg with
                                 #: 3-deg grasp orientations; ours are 15 deg apart, so up to 7.5 deg off)
CLOUD_POINTS = {"bottle": 3000, "coaster": 1500, "distractor": 300, "block": 1500}


@lru_cache(maxsize=512)
def object_model(category: str, seed: int):
    """(object, cloud (N, 3), normals (N, 3), footprint radius lying or upright, m) in the object frame."""
    obj = make_object(category, seed)
    pts, nrm = full_view_cloud(obj, n_points=CLOUD_POINTS[category], seed=seed)
    return obj, pts, nrm


def lying_pose(pts: np.ndarray, xy, yaw: float) -> np.ndarray:
    """Pose laying a bottle (object z up) on its side at ``xy``, axis horizontal at heading ``yaw``, lowest point on the table."""
    pts = finite_array("pts", pts, (None, 3), min_rows=1)
    xy = finite_array("xy", xy, (2,))
    yaw = finite_float("yaw", yaw)
    R = rotation_about_z(yaw) @ rotation_about_x(np.pi / 2)
    z = -(pts @ R[:3, :3].T)[:, 2].min()
    R[:3, 3] = [xy[0], xy[1], z]
    return R


def bottles_layout(seed: int, split: str = "train", pool: int = 50, bottles: int = 2, coasters: int = 2,
                   distractors: int = 0, p_upright: float = 1 / 3) -> list[tuple[str, int, np.ndarray]]:
    """(category, object seed, pose) of every object of scene ``seed``: coasters, bottles, distractors.

    Objects come from the first ``pool`` seeds of ``split``; centres are
    uniform in the +-18 cm square, redrawn (at most 200 times) until the
    footprints (a lying bottle's half length, otherwise the largest radius)
    keep :data:`GAP` from each other. The physics task of
    :mod:`pptutor.envs.hsa_tasks` builds the same scene from these draws.
    """
    rng = np.random.default_rng([check_seed("seed", seed), 533])
    one_of("split", split, ("train", "test"))
    pool = integer("pool", pool, 2, 1000)
    bottles, coasters = integer("bottles", bottles, 1, 3), integer("coasters", coasters, 1, 3)
    distractors = integer("distractors", distractors, 0, 4)
    p_upright = probability("p_upright", p_upright)
    cats = ["coaster"] * coasters + ["bottle"] * bottles + ["distractor"] * distractors
    seeds = split_seeds(split, pool)
    chosen = {c: list(rng.choice(seeds, size=cats.count(c), replace=False)) for c in ("coaster", "bottle",
                                                                                       "distractor") if c in cats}
    out, spots = [], []
    for c in cats:
        s = int(chosen[c].pop())
        obj, pts, _ = object_model(c, s)
        upright = c != "bottle" or bool(rng.random() < p_upright)
        yaw = float(rng.uniform(-np.pi, np.pi))
        radius = float(np.linalg.norm(pts[:, :2], axis=1).max()) if upright else 0.5 * float(obj.extents[2]) + 0.01
        xy = CENTRE + rng.uniform(-HALF_WIDTH, HALF_WIDTH, 2)
        for _ in range(200):
            if all(np.linalg.norm(xy - q) >= radius + r + GAP for q, r in spots):
                break
            xy = CENTRE + rng.uniform(-HALF_WIDTH, HALF_WIDTH, 2)
        spots.append((xy, radius))
        if upright:
            T = rotation_about_z(yaw)
            T[:2, 3] = xy
        else:
            T = lying_pose(pts, xy, yaw)
        out.append((c, s, T))
    return out


class BottlesDomain(MoveEffectDomain):
    """Sec. 5.3.3's domain (see the module docstring). ``split``: bottles (and coasters) from the training pool
    of ``pool`` objects or from the test split; ``distractors``: 0-4 blocks of 1-4 cm."""

    name = "bottles"

    def __init__(self, split: str = "train", bottles: int = 2, coasters: int = 2, distractors: int = 0,
                 p_upright: float = 1 / 3, pool: int = 50, hand: HandGeometry | None = None) -> None:
        super().__init__()
        self.split = one_of("split", split, ("train", "test"))
        self.n_bottles, self.n_coasters = integer("bottles", bottles, 1, 3), integer("coasters", coasters, 1, 3)
        self.n_distractors = integer("distractors", distractors, 0, 4)
        self.p_upright = probability("p_upright", p_upright)
        self.pool = integer("pool", pool, 2, 1000)
        self.t_max = 2 * self.n_bottles
        self.hand = HandGeometry() if hand is None else instance("hand", hand, HandGeometry)
        self._closing = self.hand.boxes()["closing"]
        self._reach = float(np.linalg.norm(self.hand.corners(), axis=1).max())
        self.pool_seeds = {c: split_seeds(self.split, self.pool) for c in ("bottle", "coaster", "distractor")}

    # -- the scene --------------------------------------------------------------------------------
    def _layout(self, seed: int) -> None:
        scene = bottles_layout(seed, self.split, self.pool, self.n_bottles, self.n_coasters, self.n_distractors,
                               self.p_upright)
        self.kind = [c for c, _, _ in scene]
        self.models = [object_model(c, s) for c, s, _ in scene]
        self.poses = [T for _, _, T in scene]
        self.present = [True] * len(scene)
        self.bottles = [i for i, c in enumerate(self.kind) if c == "bottle"]
        self.coasters = [i for i, c in enumerate(self.kind) if c == "coaster"]
        self.placed: dict[int, int] = {}

    def world_cloud(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """Object ``i``'s points and normals at its current pose (world frame)."""
        _, pts, nrm = self.models[integer("i", i, 0, len(self.models) - 1)]
        R, t = self.poses[i][:3, :3], self.poses[i][:3, 3]
        return pts @ R.T + t, nrm @ R.T

    def points(self) -> np.ndarray:
        parts = [self.world_cloud(i)[0] for i in range(len(self.kind)) if self.present[i] and i != self.held]
        return np.concatenate(parts) if parts else np.zeros((0, 3))

    def n_placed(self) -> int:
        return len(self.placed)

    def goal_reached(self) -> bool:
        return len(self.placed) >= min(self.n_bottles, self.n_coasters)

    # -- grasping ---------------------------------------------------------------------------------
    def _below_table(self, T: np.ndarray) -> bool:
        corners = self.hand.corners() @ T[:3, :3].T + T[:3, 3]
        return bool(corners[:, 2].min() < self.table_z)

    def grasp_check(self, T: np.ndarray) -> tuple[int | None, str]:
        """(object grasped or None, why): fn. 7's grasp conditions for a hand at pose ``T``."""
        T = check_pose(T, "T")
        if self._below_table(T):
            return None, "hand below the table"
        lo, hi = self._closing
        inside = []
        for i in range(len(self.kind)):
            if not self.present[i] or i == self.held:
                continue
            if np.linalg.norm(self.poses[i][:3, 3] - T[:3, 3]) > self._reach + 0.5 * self.models[i][0].extents.max() + 0.1:
                continue
            local = (self.world_cloud(i)[0] - T[:3, 3]) @ T[:3, :3]
            if hand_collides(local[None], self.hand)[0]:
                return None, "hand collides"
            if in_box(local, lo, hi).any():
                inside.append(i)
        if len(inside) != 1:
            return None, "no object in the hand" if not inside else "several objects in the hand"
        i = inside[0]
        if self.kind[i] != "bottle":
            return None, "not a bottle"
        pts, nrm = self.world_cloud(i)
        if required_half_angle(T[None], pts, nrm, self.hand)[0] > BOTTLE_CONE_HALF_ANGLE:
            return None, "not antipodal"
        return i, "grasped"

    def _grasp(self, T: np.ndarray) -> float:
        i, why = self.grasp_check(T)
        if i is None:
            return self._fail(why)
        pts, _ = self.world_cloud(i)
        local = (pts - T[:3, 3]) @ T[:3, :3]
        y = local[in_box(local, *self._closing), 1]
        shift = -0.5 * (y.min() + y.max()) * T[:3, 1]            # the pads centre the bottle
        self.poses[i] = self.poses[i].copy()
        self.poses[i][:3, 3] += shift
        self.obj_in_hand = np.linalg.inv(T) @ self.poses[i]
        self.held = i
        self.counts.grasp_successes += 1
        if i in self.placed:
            del self.placed[i]
            return -1.0
        high_enough = self.obj_in_hand[:3, :3].T @ -self.obj_in_hand[:3, 3]   # hand centre in the object frame
        return 1.0 if high_enough[2] >= MIN_GRASP_HEIGHT else 0.0

    def hand_offset(self, T: np.ndarray, radius: float = 0.01) -> tuple[int | None, float, float]:
        """(nearest bottle, m from the hand centre to its nearest point in x-y, m of the hand centre above the
        bottle's highest point within ``radius`` of the hand in x-y; NaN if none) for a hand at pose ``T``.

        A diagnostic for failed grasps: a hand over a bottle but far above it closed on nothing.
        """
        T = check_pose(T, "T")
        radius = finite_float("radius", radius, 0.0, 1.0)
        best = (None, float("inf"), float("nan"))
        for i in self.bottles:
            if not self.present[i] or i == self.held:
                continue
            pts, _ = self.world_cloud(i)
            d = np.linalg.norm(pts[:, :2] - T[:2, 3], axis=1)
            if d.min() < best[1]:
                near = pts[d <= radius, 2]
                best = (i, float(d.min()), float(T[2, 3] - near.max()) if len(near) else float("nan"))
        return best

    # -- placing ----------------------------------------------------------------------------------
    def place_check(self, T: np.ndarray) -> tuple[int | None, np.ndarray]:
        """(coaster reached or None, the carried bottle's pose) for releasing at hand pose ``T``."""
        T = check_pose(T, "T")
        if self.held is None:
            raise RuntimeError("place_check needs a held bottle; grasp one first")
        i = self.held
        P = T @ self.obj_in_hand
        obj, pts, _ = self.models[i]
        if P[2, 2] < np.cos(np.radians(PLACE_TILT_DEG)):
            return None, P
        com = P[:3, :3] @ obj.center_of_mass + P[:3, 3]
        bottom = float((pts @ P[2, :3]).min() + P[2, 3])
        for c in self.coasters:
            if c in self.placed.values() or not self.present[c]:
                continue
            coaster = self.models[c][0]
            top = self.poses[c][2, 3] + coaster.params["height"]
            off = np.linalg.norm(com[:2] - self.poses[c][:2, 3])
            if off <= coaster.params["diameter"] / 2 - RIM_MARGIN and abs(bottom - top) <= BOTTOM_TOL:
                return c, P
        return None, P

    def _place(self, T: np.ndarray) -> float:
        c, P = self.place_check(T)
        i = self.held
        self.held = None
        if c is None:
            self.present[i] = False
            return self._fail("bottle tilted" if P[2, 2] < np.cos(np.radians(PLACE_TILT_DEG))
                              else "not upright on a free coaster")
        yaw = float(np.arctan2(P[1, 0], P[0, 0]))
        S = rotation_about_z(yaw)
        S[:3, 3] = [P[0, 3], P[1, 3], self.poses[c][2, 3] + self.models[c][0].params["height"]]
        self.poses[i] = S
        self.placed[i] = c
        self.counts.place_successes += 1
        return 1.0


# -- the HSA constraints of Sec. 5.3.3 (Fig. 5.4), sized for CPU --------------------------------
#: workspace of the hand centre (m): the +-18 cm square and 24 cm of height
WORKSPACE = np.array([0.36, 0.36, 0.24])
VIEW_DEPTH = 0.40                 #: m, depth of every sensor box (the dissertation: 23.75 cm, then 47.5 cm)
FINE_VIEW = 0.09                  #: m, box side of the fine levels (the dissertation: 10.5 cm, then 9 cm)
N_GRASP_ORIENTATIONS = 12         #: 15 degrees apart over +-90 deg about the approach (the dissertation: 60, 3 deg)


def place_rotations() -> np.ndarray:
    """The three place orientations of the original (world frame): approach along +x with the hand's x axis up
    or down (a bottle grasped lying becomes upright), or straight down (one grasped upright stays upright)."""
    R1 = np.array([[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]])     # columns: x up, y -y, z +x
    R2 = np.diag([1.0, -1.0, -1.0])                                         # straight down (T1's orientation)
    R3 = R1 @ rotation_about_z(np.pi)[:3, :3]                               # R1 turned half a turn about its approach
    return np.stack([R1, R2, R3])


def bottles_hierarchy(n_px: int = 32, samples: int = 4, n_orient: int = N_GRASP_ORIENTATIONS):
    """3 position levels (``samples``^3 each, ranges 36, 9, 2.25 cm) and 1 orientation level (Sec. 5.3.3)."""
    from pptutor.hsa.levels import MAX_SAMPLES, Hierarchy, choice_level, position_level, rotation_level  # noqa: PLC0415

    samples = positive_int("samples", samples, MAX_SAMPLES)
    n_orient = positive_int("n_orient", n_orient, MAX_SAMPLES)
    T1 = np.eye(4)
    T1[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T1[:3, 3] = [CENTRE[0], CENTRE[1], 0.5 * WORKSPACE[2]]
    s = (samples, samples, samples)
    coarse = position_level([WORKSPACE[0], WORKSPACE[1], VIEW_DEPTH], WORKSPACE, s)
    fine = [position_level([FINE_VIEW, FINE_VIEW, VIEW_DEPTH], WORKSPACE / samples ** k, s) for k in (1, 2)]
    view = [FINE_VIEW, FINE_VIEW, VIEW_DEPTH]
    grasp = (coarse, *fine, rotation_level(view, "z", np.pi, n_orient))
    R0 = T1[:3, :3]
    place = (coarse, *fine, choice_level(view, np.stack([R0.T @ R for R in place_rotations()])))
    return Hierarchy(grasp, place, T1, n_px=n_px, directions=("z",), table_z=0.0)
