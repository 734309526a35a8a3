"""6-DoF block on block as a fast move-effect domain (Gualtieri 2021, Sec. 5.3.4, Figs 5.14-5.16, Table 5.6).

Two procedural blocks (:mod:`pptutor.objects`, sides 3-7 cm, train or test
split) stand apart in a square of +-18 cm at random yaws; the robot must
put one on top of the other in one pick and one place (t_max = 2). The
hand may take any orientation: six HSA levels choose a coarse position, a
fine position, a roll about the approach, a pitch about the closing axis,
a second roll and a final position (Fig. 5.14), each seeing three
orthographic projections of its box (Fig. 5.16).

Rewards with required and partial-credit conditions (Sec. 5.3.4 describes
them for bottles; the block versions below follow the same pattern, and
"proportional to the conditions met" is read as ``(1 + k) / (1 + K)`` once
every required condition holds, ``k`` of ``K`` partial-credit conditions met):

* **grasp** -- required: the closing region holds points of exactly one
  block and the grasp is antipodal on its complete surface within the
  30-degree cone (the cone of Sec. 5.3.3 fn. 7 and of the chapter 05
  detector's labels, so that Table 5.6's comparison uses one cone);
  partial credit: the open hand touches neither another object nor the
  table (the "CF" of Table 5.6). Reward 1/2 or 1.
* **place** -- required: a face of the carried block within 30 deg of
  facing down, its centre of mass above the other block's top face, its
  bottom at most 4 cm above that face and at most 2 cm into it (free when
  lifted 2 cm); partial credit: within 15 deg, at most 2 cm above, not into
  it at all. Reward (1 + k) / 4; the block then rests on the other. A block
  released elsewhere leaves the scene.
"""
from __future__ import annotations

import numpy as np

from pptutor.checks import instance, integer, one_of, positive_int
from pptutor.checks import seed as check_seed
from pptutor.envs.sme_bottles import CENTRE, HALF_WIDTH, object_model
from pptutor.envs.sme_domain import MoveEffectDomain
from pptutor.geometry.antipodal import BOTTLE_CONE_HALF_ANGLE
from pptutor.geometry.transforms import check_pose, rotation_about_z
from pptutor.grasping.hand import HandGeometry, hand_collides, in_box
from pptutor.grasping.labels import required_half_angle
from pptutor.objects.categories import split_seeds

GRASP_HALF_ANGLE = BOTTLE_CONE_HALF_ANGLE   #: rad, the 30-degree cone (see the module docstring)
GAP = 0.02                                  #: m of table between block footprints at the start


def blocks_layout(seed: int, split: str = "train", pool: int = 50, blocks: int = 2) -> list[tuple[int, np.ndarray]]:
    """(object seed, pose) of each block of scene ``seed``: standing on its base at a random yaw, centres
    uniform in the +-18 cm square and footprints :data:`GAP` apart (at most 200 redraws)."""
    rng = np.random.default_rng([check_seed("seed", seed), 534])
    one_of("split", split, ("train", "test"))
    pool = integer("pool", pool, 2, 1000)
    blocks = integer("blocks", blocks, 1, min(4, pool))
    chosen = rng.choice(split_seeds(split, pool), size=blocks, replace=False)
    out, spots = [], []
    for s in chosen:
        obj, _, _ = object_model("block", int(s))
        r = 0.5 * float(np.hypot(*obj.extents[:2]))
        xy = CENTRE + rng.uniform(-HALF_WIDTH, HALF_WIDTH, 2)
        for _ in range(200):
            if all(np.linalg.norm(xy - q) >= r + rq + GAP for q, rq in spots):
                break
            xy = CENTRE + rng.uniform(-HALF_WIDTH, HALF_WIDTH, 2)
        spots.append((xy, r))
        T = rotation_about_z(float(rng.uniform(-np.pi, np.pi)))
        T[:2, 3] = xy
        out.append((int(s), T))
    return out


class BlocksDomain(MoveEffectDomain):
    """Sec. 5.3.4's block task with partial-credit rewards (see the module docstring)."""

    name = "6dof"
    t_max = 2

    def __init__(self, split: str = "train", blocks: int = 2, pool: int = 50, hand: HandGeometry | None = None) -> None:
        super().__init__()
        self.split = one_of("split", split, ("train", "test"))
        self.n_blocks = integer("blocks", blocks, 2, 4)
        self.hand = HandGeometry() if hand is None else instance("hand", hand, HandGeometry)
        self._closing = self.hand.boxes()["closing"]
        self.pool_seeds = split_seeds(self.split, integer("pool", pool, 2, 1000))
        self.last_grasp: dict = {}

    def _layout(self, seed: int) -> None:
        scene = blocks_layout(seed, self.split, len(self.pool_seeds), self.n_blocks)
        self.models = [object_model("block", s) for s, _ in scene]
        self.poses = [T for _, T in scene]
        self.present = [True] * self.n_blocks
        self.placed: dict[int, int] = {}

    def world_cloud(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        _, pts, nrm = self.models[integer("i", i, 0, len(self.models) - 1)]
        R, t = self.poses[i][:3, :3], self.poses[i][:3, 3]
        return pts @ R.T + t, nrm @ R.T

    def points(self) -> np.ndarray:
        parts = [self.world_cloud(i)[0] for i in range(self.n_blocks) if self.present[i] and i != self.held]
        return np.concatenate(parts) if parts else np.zeros((0, 3))

    def n_placed(self) -> int:
        return len(self.placed)

    def goal_reached(self) -> bool:
        return len(self.placed) >= 1

    # -- grasping ---------------------------------------------------------------------------------
    def grasp_check(self, T: np.ndarray) -> dict:
        """Table 5.6's conditions for a hand at ``T``: {"object", "antipodal" (A), "collision_free" (CF)}."""
        T = check_pose(T, "T")
        lo, hi = self._closing
        corners = self.hand.corners() @ T[:3, :3].T + T[:3, 3]
        free = bool(corners[:, 2].min() >= self.table_z)
        inside = []
        for i in range(self.n_blocks):
            if not self.present[i] or i == self.held:
                continue
            local = (self.world_cloud(i)[0] - T[:3, 3]) @ T[:3, :3]
            if in_box(local, lo, hi).any():
                inside.append(i)
            elif hand_collides(local[None], self.hand)[0]:
                free = False
        out = {"object": None, "antipodal": False, "collision_free": free}
        if len(inside) == 1:
            i = inside[0]
            pts, nrm = self.world_cloud(i)
            out["object"] = i
            out["antipodal"] = bool(required_half_angle(T[None], pts, nrm, self.hand)[0] <= GRASP_HALF_ANGLE)
        return out

    def _grasp(self, T: np.ndarray) -> float:
        g = self.grasp_check(T)
        self.last_grasp = g
        if g["object"] is None or not g["antipodal"]:
            return 0.0
        i = g["object"]
        pts, _ = self.world_cloud(i)
        local = (pts - T[:3, 3]) @ T[:3, :3]
        y = local[in_box(local, *self._closing), 1]
        self.poses[i] = self.poses[i].copy()
        self.poses[i][:3, 3] += -0.5 * (y.min() + y.max()) * T[:3, 1]
        self.obj_in_hand = np.linalg.inv(T) @ self.poses[i]
        self.held = i
        self.counts.grasp_successes += 1
        return 0.5 + 0.5 * g["collision_free"]

    # -- placing ----------------------------------------------------------------------------------
    def place_conditions(self, P: np.ndarray, target: int) -> tuple[bool, int]:
        """(required conditions hold, partial-credit conditions met) for the carried block at pose ``P``."""
        P = check_pose(P, "P")
        integer("target", target, 0, len(self.models) - 1)
        if self.held is None:
            raise RuntimeError("place_conditions needs a held block; grasp one first")
        obj, pts, _ = self.models[self.held]
        down = float(np.max(np.abs(P[2, :3])))                    # |cos| of the tilt of the nearest face axis
        bottom = float((pts @ P[2, :3]).min() + P[2, 3])
        T_t = self.poses[target]
        ext = np.asarray(self.models[target][0].params["extents"])
        top = float((self.models[target][1] @ T_t[2, :3]).max() + T_t[2, 3])
        com = P[:3, :3] @ obj.center_of_mass + P[:3, 3]
        local = T_t[:3, :3].T @ (com - T_t[:3, 3])
        up = int(np.argmax(np.abs(T_t[2, :3])))
        across = [k for k in range(3) if k != up]
        centre = np.array([0.0, 0.0, ext[2] / 2])
        over = all(abs(local[k] - centre[k]) <= ext[k] / 2 for k in across)
        gap = bottom - top
        required = down >= np.cos(np.radians(30)) and over and -0.02 <= gap <= 0.04
        partial = int(down >= np.cos(np.radians(15))) + int(gap <= 0.02) + int(gap >= 0.0)
        return bool(required), partial

    def _place(self, T: np.ndarray) -> float:
        i = self.held
        P = T @ self.obj_in_hand
        best, target = (False, 0), None
        for j in range(self.n_blocks):
            if j == i or not self.present[j] or j in self.placed:
                continue
            res = self.place_conditions(P, j)
            if res[0] and (target is None or res[1] > best[1]):
                best, target = res, j
        self.held = None
        if target is None:
            self.present[i] = False
            return 0.0
        # the block comes to rest on the face nearest to facing down, on top of the target
        obj, pts, _ = self.models[i]
        k = int(np.argmax(np.abs(P[2, :3])))
        R = P[:3, :3].copy()
        axis = np.zeros(3)
        axis[k] = np.sign(P[2, k])
        v = R @ axis                                                 # that face axis in the world, nearly vertical
        rot = np.cross(v, [0.0, 0.0, 1.0])
        s, c = np.linalg.norm(rot), float(v[2])
        if s > 1e-9:
            kx = rot / s
            K = np.array([[0, -kx[2], kx[1]], [kx[2], 0, -kx[0]], [-kx[1], kx[0], 0]])
            R = (np.eye(3) + s * K + (1 - c) * K @ K) @ R
        S = np.eye(4)
        S[:3, :3] = R
        S[:3, 3] = P[:3, 3]
        top = float((self.models[target][1] @ self.poses[target][2, :3]).max() + self.poses[target][2, 3])
        S[2, 3] += top - float((pts @ S[2, :3]).min() + S[2, 3])
        self.poses[i] = S
        self.placed[i] = target
        self.counts.place_successes += 1
        return (1.0 + best[1]) / 4.0


# -- the six levels of Fig. 5.14, sized for CPU --------------------------------------------------
WORKSPACE = np.array([0.36, 0.36, 0.16])
VIEW_DEPTH = 0.24
FINE_VIEW = 0.09
N_ANGLES = 8          #: samples per orientation level (22.5 deg over +-90 deg)


def blocks_hierarchy(n_px: int = 32, samples: int = 4, n_angles: int = N_ANGLES):
    """Coarse and fine position, roll, pitch, roll, final position (Fig. 5.14); three views per image (Fig. 5.16)."""
    from pptutor.hsa.levels import MAX_SAMPLES, Hierarchy, position_level, rotation_level  # noqa: PLC0415

    samples = positive_int("samples", samples, MAX_SAMPLES)
    n_angles = positive_int("n_angles", n_angles, MAX_SAMPLES)
    T1 = np.eye(4)
    T1[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T1[:3, 3] = [CENTRE[0], CENTRE[1], 0.5 * WORKSPACE[2]]
    s = (samples, samples, samples)
    view = [FINE_VIEW, FINE_VIEW, FINE_VIEW]
    levels = (position_level([WORKSPACE[0], WORKSPACE[1], VIEW_DEPTH], WORKSPACE, s),
              position_level(view, WORKSPACE / samples, s),
              rotation_level(view, "z", np.pi, n_angles),
              rotation_level(view, "y", np.pi, n_angles),
              rotation_level(view, "z", np.pi, n_angles),
              position_level(view, WORKSPACE / samples ** 2, s))
    return Hierarchy(levels, levels, T1, n_px=n_px, directions=("z", "y", "x"), table_z=0.0)
