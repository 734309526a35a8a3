"""Procedural novel objects: bottles, mugs, blocks, coasters and distractors from a seed.

The dissertation trains and tests on object *instances* never seen during
training (Gualtieri 2021, Sec. 4.2 bottles/mugs, Sec. 5.3.3 bottles placed on
coasters, Sec. 6.4.2 Test-1/Test-2 sets). Here each category is a random
generator: ``make_object(category, seed)`` always gives the same object for the
same seed, and seeds are split into disjoint ranges (:data:`SPLITS`) so that a
"test" object is novel to anything trained on "train" seeds.

Object frame: z up, the resting base centred on the origin, so a pose with
zero translation stands the object upright on a table whose top is z = 0.
Bottles, mugs and coasters are solids of revolution about z; the mug's handle
points along +x. Sizes (m), chosen to fit the 8.5 cm Robotiq-85 opening:

=========== ============================== =========================================
category    height                         width
=========== ============================== =========================================
bottle      0.10 - 0.20                    body diameter 0.044 - 0.074
mug         0.06 - 0.12                    cup diameter 0.060 - 0.085, plus handle
block       0.03 - 0.07 (each side)        0.03 - 0.07
coaster     0.005 - 0.010                  diameter 0.08 - 0.12
distractor  0.01 - 0.04 (each side)        0.01 - 0.04
=========== ============================== =========================================

Masses come from the watertight visual mesh and a per-category density
(:data:`DENSITY`, kg/m^3; bottles count as part-filled plastic, so they are
light). A mug's handle is a separate closed tube whose flat ends sit 0.5 mm
inside the outer wall; the mesh is the two closed shells together (every edge
still has exactly two faces), and the doubly counted overlap is < 0.5 % of
the mug's volume.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import trimesh

from pptutor.checks import accepts, check_fields, instance, integer, nonneg_int, positive_float, sequence
from pptutor.objects import profiles

CATEGORIES: tuple[str, ...] = ("bottle", "mug", "block", "coaster", "distractor")
DENSITY: dict[str, float] = {"bottle": 300.0, "mug": 1800.0, "block": 600.0,
                             "coaster": 800.0, "distractor": 600.0, "random_urdf": 600.0}
SPLITS: dict[str, range] = {"train": range(0, 100_000), "test": range(100_000, 200_000)}
GRIPPER_OPENING = 0.085  # m, Robotiq 2F-85 maximum opening
MIN_COLLISION_WALL = 0.012  # m, thickness of a mug's collision wall (its visual wall is 4-6 mm)
_SALT = {name: k + 1 for k, name in enumerate(CATEGORIES)}


@accepts("category names any kind of object (pegs, boxes, bins and blobs as well)", category="option")
@dataclass(eq=False)
class NovelObject:
    """One generated object: its mesh, convex collision parts, mass and parameters.

    ``mesh`` is watertight, in the object frame described in the module
    docstring; ``collision_parts`` are convex meshes in the same frame whose
    union approximates ``mesh`` for physics; ``params`` records the generating
    dimensions (m) so tests and notebooks can compare against them.
    """

    category: str
    seed: int
    mesh: trimesh.Trimesh
    collision_parts: list[trimesh.Trimesh]
    density: float
    params: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        check_fields(self)
        if not self.category:
            raise ValueError("category must be a non-empty name")
        nonneg_int("seed", self.seed)
        sequence("collision_parts", self.collision_parts, 1, trimesh.Trimesh)
        positive_float("density", self.density)

    @property
    def name(self) -> str:
        """Stable identifier, e.g. ``bottle_000007``."""
        return f"{self.category}_{self.seed:06d}"

    @property
    def split(self) -> str:
        """``"train"``, ``"test"`` or ``"novel"`` (objects from other sources)."""
        for name, seeds in SPLITS.items():
            if self.seed in seeds and self.category in CATEGORIES:
                return name
        return "novel"

    @property
    def mass(self) -> float:
        """Mass in kg (volume of ``mesh`` times ``density``)."""
        return float(self.mesh.volume * self.density)

    @property
    def center_of_mass(self) -> np.ndarray:
        """(3,) centre of mass in the object frame (m)."""
        return np.asarray(self.mesh.center_mass, dtype=float)

    @property
    def inertia(self) -> np.ndarray:
        """(3, 3) inertia tensor about the centre of mass, object axes (kg m^2)."""
        return np.asarray(self.mesh.moment_inertia, dtype=float) * self.density

    @property
    def extents(self) -> np.ndarray:
        """(3,) axis-aligned size of the mesh (m)."""
        return np.asarray(self.mesh.extents, dtype=float)


def _rng(category: str, seed: int) -> np.random.Generator:
    return np.random.default_rng([int(seed), _SALT[category]])


def _check(category: str, seed) -> int:
    if category not in CATEGORIES:
        raise ValueError(f"category must be one of {CATEGORIES}, got {category!r}")
    return integer("seed", seed, 0, SPLITS["test"].stop - 1)


def _generator(rng) -> np.random.Generator:
    """``rng`` itself (a seed would give every call the same draws: refused)."""
    return instance("rng", rng, np.random.Generator, "numpy.random.Generator")


def bottle_profile(rng: np.random.Generator) -> tuple[np.ndarray, dict]:
    """Random (r, z) outline of a bottle and its parameters (m).

    Body (straight, tapered, waisted or bulged) up to the shoulder, a smooth
    cosine shoulder into a straight neck, and a slightly wider cap.
    """
    rng = _generator(rng)
    H = rng.uniform(0.10, 0.20)
    R = rng.uniform(0.022, 0.037)
    bulge = rng.choice([0.0, rng.uniform(-0.12, -0.05), rng.uniform(0.03, 0.08)])
    taper = rng.uniform(0.0, 0.12) * rng.integers(0, 2)
    z_sh = H * rng.uniform(0.5, 0.7)
    cap_h = rng.uniform(0.010, 0.018)
    z_neck = z_sh + (H - cap_h - z_sh) * rng.uniform(0.45, 0.8)
    r_neck = min(rng.uniform(0.009, 0.014), 0.6 * R)
    fillet = 0.003
    zb = np.linspace(fillet, z_sh, 24)
    rb = R * (1 + bulge * np.sin(np.pi * zb / z_sh)) * (1 - taper * (1 - zb / z_sh))
    t = np.linspace(0, 1, 16)[1:]
    zs = z_sh + t * (z_neck - z_sh)
    rs = r_neck + (rb[-1] - r_neck) * 0.5 * (1 + np.cos(np.pi * t))
    r0 = rb[0]
    ang = np.linspace(-np.pi / 2, 0, 6)
    foot = np.stack([r0 - fillet + fillet * np.cos(ang), fillet + fillet * np.sin(ang)], axis=1)
    r_cap = r_neck + 0.0015
    pts = [(0.0, 0.0), *map(tuple, foot[:-1]), *zip(rb, zb), *zip(rs, zs),
           (r_neck, H - cap_h), (r_cap, H - cap_h), (r_cap, H), (0.0, H)]
    prof = np.array(pts)
    return prof, {"height": H, "body_radius": R, "neck_radius": r_neck, "shoulder_z": z_sh,
                  "max_diameter": 2 * prof[:, 0].max()}


def make_bottle(seed: int) -> NovelObject:
    """Bottle number ``seed``: a solid of revolution, collision = 8 convex slabs."""
    seed = _check("bottle", seed)
    prof, params = bottle_profile(_rng("bottle", seed))
    mesh = profiles.revolve_profile(prof, sections=48)
    parts = profiles.revolved_slabs(prof, n_slabs=8, sections=16)
    return NovelObject("bottle", seed, mesh, parts, DENSITY["bottle"], params)


def make_coaster(seed: int) -> NovelObject:
    """Coaster number ``seed``: a flat cylinder (its own convex collision shape)."""
    seed = _check("coaster", seed)
    rng = _rng("coaster", seed)
    D, h = rng.uniform(0.08, 0.12), rng.uniform(0.005, 0.010)
    prof = np.array([(0, 0), (D / 2, 0), (D / 2, h), (0, h)])
    mesh = profiles.revolve_profile(prof, sections=48)
    return NovelObject("coaster", seed, mesh, [mesh.convex_hull], DENSITY["coaster"],
                       {"diameter": D, "height": h})


def make_mug(seed: int) -> NovelObject:
    """Mug number ``seed``: hollow cup plus a D-shaped handle along +x.

    Collision parts: the floor as one cylinder, the wall as 12 convex
    sectors and the handle as 4 convex tube segments. The collision wall is
    thickened inwards to :data:`MIN_COLLISION_WALL`: at 240 Hz an object
    falling at 1.5 m/s moves 6 mm per step and would tunnel into a 5 mm wall.
    """
    seed = _check("mug", seed)
    rng = _rng("mug", seed)
    H, D = rng.uniform(0.06, 0.12), rng.uniform(0.060, 0.085)
    R, wall, floor = D / 2, rng.uniform(0.004, 0.006), rng.uniform(0.006, 0.010)
    prof = np.array([(0, 0), (R, 0), (R, H), (R - wall, H), (R - wall, floor), (0, floor)])
    cup = profiles.revolve_profile(prof, sections=48)
    r_h = rng.uniform(0.004, 0.006)
    z1, z2 = H * rng.uniform(0.15, 0.3), H * rng.uniform(0.7, 0.85)
    reach = rng.uniform(0.02, 0.03)
    th = np.linspace(-np.pi / 2, np.pi / 2, 25)
    x0 = R * np.cos(np.arcsin(r_h / R)) - 0.0005  # caps sit just inside the curved wall
    centre = np.stack([x0 + reach * np.cos(th), np.zeros_like(th),
                       (z1 + z2) / 2 + (z2 - z1) / 2 * np.sin(th)], axis=1)
    handle = profiles.tube_mesh(centre, r_h, sides=16)
    mesh = trimesh.util.concatenate([cup, handle])
    parts = [profiles.revolve_profile(np.array([(0, 0), (R, 0), (R, floor), (0, floor)]), 16).convex_hull]
    # collision walls at least 12 mm thick (inwards): thin walls let falling objects tunnel in
    parts += profiles.ring_sectors(R - max(wall, MIN_COLLISION_WALL), R, 0.0, H, n_sectors=12, arc_points=3)
    parts += profiles.tube_segments(centre, r_h, n_segments=4, sides=8)
    return NovelObject("mug", seed, mesh, parts, DENSITY["mug"],
                       {"height": H, "diameter": D, "wall": wall, "floor": floor,
                        "handle_radius": r_h, "handle_reach": reach})


def make_block(seed: int) -> NovelObject:
    """Block number ``seed``: a box with sides 3-7 cm."""
    seed = _check("block", seed)
    e = _rng("block", seed).uniform(0.03, 0.07, size=3)
    mesh = profiles.box_at_base(e)
    return NovelObject("block", seed, mesh, [mesh.copy()], DENSITY["block"], {"extents": e.tolist()})


def make_distractor(seed: int) -> NovelObject:
    """Distractor block number ``seed``: a small box with sides 1-4 cm."""
    seed = _check("distractor", seed)
    e = _rng("distractor", seed).uniform(0.01, 0.04, size=3)
    mesh = profiles.box_at_base(e)
    return NovelObject("distractor", seed, mesh, [mesh.copy()], DENSITY["distractor"],
                       {"extents": e.tolist()})


_MAKERS = {"bottle": make_bottle, "mug": make_mug, "block": make_block,
           "coaster": make_coaster, "distractor": make_distractor}


def make_object(category: str, seed: int) -> NovelObject:
    """Object ``seed`` of ``category`` (one of :data:`CATEGORIES`); same seed, same object."""
    _check(category, seed)
    return _MAKERS[category](seed)


@accepts("zero seeds is an empty list", n="zero")
def split_seeds(split: str, n: int, start: int = 0) -> list[int]:
    """``n`` consecutive seeds of ``split`` ("train" or "test"), from offset ``start``."""
    if split not in SPLITS:
        raise ValueError(f"split must be one of {tuple(SPLITS)}, got {split!r}")
    seeds = SPLITS[split]
    n, start = nonneg_int("n", n), nonneg_int("start", start)
    if start + n > len(seeds):
        raise ValueError(f"need 0 <= start and start + n <= {len(seeds)}, got start={start}, n={n}")
    return list(seeds[start:start + n])


@accepts("zero objects is an empty list", n="zero")
def make_objects(category: str, split: str, n: int, start: int = 0) -> list[NovelObject]:
    """The first ``n`` objects of ``category`` in ``split`` (after skipping ``start``)."""
    return [make_object(category, s) for s in split_seeds(split, n, start)]
