"""Upright pegs on disks as a fast move-effect domain (Gualtieri 2021, Sec. 5.3.2, fn. 5).

Two pegs (vertical cylinders, height 3-10 cm, radius 1-2 cm) and two disks
(height 1-2 cm, radius 3-6 cm) stand apart in a square of +-18 cm. The
sizes, positions and random draws are those of the physics task
:class:`pptutor.tasks.pegs_on_disks.UprightPegsOnDisks`, so a seed gives the
same scene in both (a test checks it), and a policy trained here can be run
there on the UR5.

The hand (:class:`pptutor.grasping.hand.HandGeometry`: pads 2.2 cm wide,
8.5 cm opening, 5.5 cm fingers) points straight down. Footnote 5's
conditions, checked geometrically:

* **grasp** -- the open hand touches no cylinder and stays above the table,
  and the top centre of exactly one peg lies in its closing region; the peg
  is then carried at its offset in the hand, centred between the pads;
* **place** -- the carried peg's axis lies within ``r_disk - r_peg`` of the
  centre of a disk no other peg occupies (the whole peg above it) and its
  bottom between 1 cm below and 2 cm above the disk's top; the peg then
  rests on the disk. A peg released anywhere else is taken out of the scene,
  as in the original simulation, where its resting state was not modelled.

Rewards (Sec. 5.3.2): +1 for grasping an unplaced peg, -1 for grasping a
placed one (it is no longer placed), +1 for a place, 0 otherwise; t_max = 4.

The scene cloud is sampled on the cylinders' surfaces (caps on a 2 mm grid,
sides every 4 mm), complete as in the dissertation's simulations.
"""
from __future__ import annotations

import numpy as np

from pptutor.checks import finite_array, finite_float, instance, integer, positive_float
from pptutor.checks import seed as check_seed
from pptutor.envs.sme_domain import MoveEffectDomain
from pptutor.geometry.transforms import check_pose
from pptutor.grasping.hand import HandGeometry, in_box
from pptutor.tasks.pegs_on_disks import (ABOVE_TOL, BELOW_TOL, DISK_HEIGHT, DISK_RADIUS, GAP, HALF_WIDTH,
                                         PEG_HEIGHT, PEG_RADIUS, WORKSPACE_CENTRE)

CAP_SPACING = 0.002    # m between cloud points on a cap
SIDE_SPACING = 0.004   # m between cloud points on a side


def cylinder_cloud(radius: float, height: float) -> np.ndarray:
    """Points (N, 3) on a vertical cylinder's top cap and side, base centre at the origin (m, at most 1 m)."""
    radius, height = positive_float("radius", radius, 1.0), positive_float("height", height, 1.0)
    k = int(np.ceil(radius / CAP_SPACING))
    g = np.arange(-k, k + 1) * CAP_SPACING
    gx, gy = np.meshgrid(g, g, indexing="ij")
    inside = gx ** 2 + gy ** 2 <= radius ** 2
    cap = np.stack([gx[inside], gy[inside], np.full(inside.sum(), height)], axis=1)
    n_around = max(8, int(np.ceil(2 * np.pi * radius / SIDE_SPACING)))
    n_up = max(2, int(np.ceil(height / SIDE_SPACING)) + 1)
    a, h = np.meshgrid(np.linspace(0, 2 * np.pi, n_around, endpoint=False), np.linspace(0, height, n_up))
    side = np.stack([radius * np.cos(a).ravel(), radius * np.sin(a).ravel(), h.ravel()], axis=1)
    return np.concatenate([cap, side])


def pegs_layout(seed: int, n_pegs: int = 2, n_disks: int = 2) -> list[tuple[str, float, float, np.ndarray]]:
    """(category, radius, height, centre xy) per object, drawn exactly as the physics task's ``layout``."""
    rng = np.random.default_rng([check_seed("seed", seed), 532])
    n_pegs, n_disks = integer("n_pegs", n_pegs, 1, 3), integer("n_disks", n_disks, 1, 3)
    dims = [("disk", rng.uniform(*DISK_RADIUS), rng.uniform(*DISK_HEIGHT)) for _ in range(n_disks)]
    dims += [("peg", rng.uniform(*PEG_RADIUS), rng.uniform(*PEG_HEIGHT)) for _ in range(n_pegs)]
    centre = np.asarray(WORKSPACE_CENTRE)
    placed: list[tuple[np.ndarray, float]] = []
    out = []
    for cat, r, h in dims:
        xy = centre + rng.uniform(-HALF_WIDTH, HALF_WIDTH, 2)
        for _ in range(200):
            if all(np.linalg.norm(xy - q) >= r + rq + GAP for q, rq in placed):
                break
            xy = centre + rng.uniform(-HALF_WIDTH, HALF_WIDTH, 2)
        placed.append((xy, r))
        out.append((cat, float(r), float(h), xy))
    return out


def box_hits_cylinder(T_hand: np.ndarray, lo: np.ndarray, hi: np.ndarray, centre_xy, radius: float,
                      z0: float, z1: float) -> bool:
    """Whether hand box [lo, hi] (hand frame) of a hand pointing straight down overlaps a vertical cylinder."""
    T_hand = check_pose(T_hand, "T_hand")
    lo, hi = finite_array("lo", lo, (3,)), finite_array("hi", hi, (3,))
    if np.any(lo > hi):
        raise ValueError(f"lo must not exceed hi in any axis, got lo={lo}, hi={hi}")
    centre_xy = finite_array("centre_xy", centre_xy, (2,))
    radius = positive_float("radius", radius)
    z0, z1 = finite_float("z0", z0), finite_float("z1", z1)
    return _box_hits_cylinder(T_hand, lo, hi, centre_xy, radius, z0, z1)


def _box_hits_cylinder(T_hand, lo, hi, centre_xy, radius, z0, z1) -> bool:
    z_lo, z_hi = T_hand[2, 3] - hi[2], T_hand[2, 3] - lo[2]      # the hand's z axis points down
    if z_hi <= z0 or z_lo >= z1:
        return False
    q = T_hand[:3, :3].T @ (np.array([centre_xy[0], centre_xy[1], T_hand[2, 3]]) - T_hand[:3, 3])
    dx = max(lo[0] - q[0], 0.0, q[0] - hi[0])
    dy = max(lo[1] - q[1], 0.0, q[1] - hi[1])
    return dx * dx + dy * dy < radius * radius


class PegsDomain(MoveEffectDomain):
    """Sec. 5.3.2's domain with geometric grasp and place checks (see the module docstring)."""

    name = "pegs"

    def __init__(self, pegs: int = 2, disks: int = 2, hand: HandGeometry | None = None) -> None:
        super().__init__()
        self.n_pegs, self.n_disks = integer("pegs", pegs, 1, 3), integer("disks", disks, 1, 3)
        self.t_max = 2 * self.n_pegs
        self.hand = HandGeometry() if hand is None else instance("hand", hand, HandGeometry)
        boxes = self.hand.boxes()
        self._closing = boxes["closing"]
        self._solid = [boxes[k] for k in ("left", "right", "palm")]

    def _layout(self, seed: int) -> None:
        objs = pegs_layout(seed, self.n_pegs, self.n_disks)
        self.kind = [c for c, *_ in objs]
        self.radius = np.array([r for _, r, _, _ in objs])
        self.height = np.array([h for _, _, h, _ in objs])
        self.pos = np.array([[xy[0], xy[1], 0.0] for *_, xy in objs])      # base centres (m)
        self.present = np.ones(len(objs), dtype=bool)
        self.pegs = [i for i, c in enumerate(self.kind) if c == "peg"]
        self.disks = [i for i, c in enumerate(self.kind) if c == "disk"]
        self.placed: dict[int, int] = {}
        self._clouds = [cylinder_cloud(r, h) for r, h in zip(self.radius, self.height)]

    def points(self) -> np.ndarray:
        parts = [c + self.pos[i] for i, c in enumerate(self._clouds) if self.present[i] and i != self.held]
        return np.concatenate(parts) if parts else np.zeros((0, 3))

    def n_placed(self) -> int:
        return len(self.placed)

    def goal_reached(self) -> bool:
        return len(self.placed) >= min(self.n_pegs, self.n_disks)

    def hand_collides(self, T: np.ndarray) -> bool:
        """Fingers or palm inside a cylinder in the scene, or the fingertips below the table."""
        T = check_pose(T, "T")
        if T[2, 3] - self._closing[1][2] < self.table_z:
            return True
        for i in range(len(self.kind)):
            if not self.present[i] or i == self.held:
                continue
            z0, z1 = self.pos[i, 2], self.pos[i, 2] + self.height[i]
            for lo, hi in self._solid:
                if _box_hits_cylinder(T, lo, hi, self.pos[i, :2], self.radius[i], z0, z1):
                    return True
        return False

    def _grasp(self, T: np.ndarray) -> float:
        if abs(T[2, 2] + 1.0) > 1e-6:
            return self._fail("hand not pointing down")
        if self.hand_collides(T):
            return self._fail("hand collides")
        inside = []
        lo, hi = self._closing
        for i in self.pegs:
            if self.present[i]:
                top = self.pos[i] + [0.0, 0.0, self.height[i]]
                if in_box(T[:3, :3].T @ (top - T[:3, 3]), lo, hi):
                    inside.append(i)
        if len(inside) != 1:
            return self._fail("no peg top in the hand" if not inside else "two peg tops in the hand")
        i = inside[0]
        base_in_hand = T[:3, :3].T @ (self.pos[i] - T[:3, 3])
        base_in_hand[1] = 0.0                                   # the pads centre the peg
        self.base_in_hand = base_in_hand
        self.held = i
        self.counts.grasp_successes += 1
        if i in self.placed:
            del self.placed[i]
            return -1.0
        return 1.0

    def _place(self, T: np.ndarray) -> float:
        i = self.held
        self.held = None
        base = T[:3, :3] @ self.base_in_hand + T[:3, 3]
        why = "not above a free disk"
        for d in self.disks:
            if d in self.placed.values():
                continue
            off = np.linalg.norm(base[:2] - self.pos[d, :2])
            above = base[2] - (self.pos[d, 2] + self.height[d])
            if off <= self.radius[d] - self.radius[i]:
                if -BELOW_TOL <= above <= ABOVE_TOL:
                    self.pos[i] = [base[0], base[1], self.pos[d, 2] + self.height[d]]
                    self.placed[i] = d
                    self.counts.place_successes += 1
                    return 1.0
                why = "too low" if above < -BELOW_TOL else "too high"
        self.present[i] = False                                 # released elsewhere: out of the scene
        return self._fail(why)


# -- the HSA constraints of Sec. 5.3.2 / Table 5.3 ------------------------------------------------
#: workspace of the hand centre (m): the +-18 cm square and 16 cm of height above the table
WORKSPACE = np.array([0.36, 0.36, 0.16])
#: depth (m) of every sensor box: 2 x the tallest peg plus half the hand, as the original's 23.75 cm
VIEW_DEPTH = 0.2375
#: what must stay visible at the fine levels (m): a box a little wider than the 8.5 cm opening
MIN_VIEW = np.array([0.09, 0.09, VIEW_DEPTH])
#: Table 5.3: level-2 and level-3 box sizes z_xy and level-3 ranges d_xy (m) for each setting;
#: level 2's range equals its box size, level 1 is 36 cm in every setting
ZD_SETTINGS = {"small": (0.06, 0.015), "ideal": (0.09, 0.0225), "large": (0.12, 0.03)}


def first_sensor_pose() -> np.ndarray:
    """T_s^1: looking straight down (hand z = world -z, closing along world -y) at the workspace centre."""
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[:3, 3] = [WORKSPACE_CENTRE[0], WORKSPACE_CENTRE[1], 0.5 * WORKSPACE[2]]
    return T


MAX_AXIS_SAMPLES = 1024   #: position samples per axis of one level (pptutor.hsa.levels' bound)


def pegs_hierarchy(levels: int = 3, zd: str = "ideal", n_px: int | None = None, samples: int = 4):
    """HSA constraints for upright pegs at 5.625 mm precision (Sec. 5.3.2; Table 5.3 for ``zd``).

    ``levels`` = 3: three levels of 4 x 4 x 4 position samples (192 outputs),
    boxes and ranges from :func:`pptutor.hsa.parameters.hsa_parameters`
    (ideal) or Table 5.3 (small, large). ``levels`` = 2: 4^3 then 16^3
    outputs; ``levels`` = 1: flat DQN over 64^3 outputs. Images are
    ``n_px`` pixels (32 by default, 64 for the flat case, whose outputs are
    one per pixel).
    """
    from pptutor.checks import integer, one_of, positive_int  # noqa: PLC0415
    from pptutor.hsa.levels import Hierarchy, position_level  # noqa: PLC0415
    from pptutor.hsa.parameters import hsa_parameters  # noqa: PLC0415

    L = integer("levels", levels, 1, 3)
    samples = positive_int("samples", samples, MAX_AXIS_SAMPLES)
    if samples ** (4 - L) > MAX_AXIS_SAMPLES:
        raise ValueError(f"samples ** {4 - L} (the samples per axis of {L} level(s)) must be at most "
                         f"{MAX_AXIS_SAMPLES}, got samples = {samples}")
    zd = one_of("zd", zd, tuple(ZD_SETTINGS))
    if zd != "ideal" and L != 3:
        raise ValueError("the small and large settings of Table 5.3 are defined for 3 levels")
    per_level = {3: [samples] * 3, 2: [samples, samples ** 2], 1: [samples ** 3]}[L]
    n_px = n_px if n_px is not None else max(32, per_level[-1])
    # one level per factor of the 64 samples per axis (5.625 mm in 36 cm)
    precision = WORKSPACE / samples ** 3
    lv = []
    d_prev = WORKSPACE
    for i, n in enumerate(per_level):
        d = d_prev if i == 0 else d_prev / per_level[i - 1]
        z = np.maximum(d, MIN_VIEW)
        if i == 0:
            z = np.array([WORKSPACE[0], WORKSPACE[1], VIEW_DEPTH])
        lv.append((z, d.copy(), n))
        d_prev = d
    if L == 3:
        check = hsa_parameters(WORKSPACE, precision, samples, MIN_VIEW)
        assert check.L == 3 and np.allclose(check.d, [d for _, d, _ in lv])
        if zd != "ideal":
            z_xy, d3 = ZD_SETTINGS[zd]
            lv[1] = (np.array([z_xy, z_xy, VIEW_DEPTH]), np.array([z_xy, z_xy, lv[1][1][2]]), samples)
            lv[2] = (np.array([z_xy, z_xy, VIEW_DEPTH]), np.array([d3, d3, lv[2][1][2]]), samples)
    built = tuple(position_level(z, d, (n, n, n)) for z, d, n in lv)
    return Hierarchy(built, built, first_sensor_pose(), n_px=n_px, directions=("z",), table_z=0.0)
