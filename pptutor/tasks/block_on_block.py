"""A block onto another block (Gualtieri 2021, Sec. 5.3.4 / Fig. 5.15a).

A scene holds 2-4 novel blocks (procedural boxes with sides of 3-7 cm, train
or test split) standing apart at random yaws. The goal is met when any
block rests on top of another: its lowest point within :data:`STACK_TOL` =
2 cm above the lower block's highest point, its centre of mass above the
lower block's top face (at least :data:`FACE_MARGIN` inside it, the
horizontal-plane condition of Def. 2.5 on a block's top), and the scene
settled. Any face may end up down: boxes have three planes of symmetry, so
the orientation is free (Sec. 5.3.4). Rewards: +1 for the first stack, 0
otherwise; ``t_max`` = 2.
"""
from __future__ import annotations

import numpy as np

from pptutor.checks import integer
from pptutor.geometry.transforms import rotation_about_z, translation
from pptutor.objects.categories import make_object
from pptutor.tasks.base import object_seed, sample_spots, SceneObject, TabletopTask

STACK_TOL = 0.02     # m between the upper block's bottom and the lower block's top
FACE_MARGIN = 0.005  # m: the upper block's centre of mass this far inside the lower block's top face


class BlockOnBlock(TabletopTask):
    """Sec. 5.3.4's block task under physics (see the module docstring)."""

    name = "BlockOnBlock"
    categories = ("block",)
    grasp_reward = 0.0

    def __init__(self, blocks: int = 2, **kwargs) -> None:
        self.n_blocks = integer("blocks", blocks, 2, 4)
        super().__init__(**kwargs)

    def layout(self, seed: int) -> tuple[list[SceneObject], int]:
        """Blocks at separated spots (14 cm apart), each standing on its base face at a random yaw."""
        rng = np.random.default_rng([int(seed), 5341])
        spots = sample_spots(rng, [0.14] * self.n_blocks)
        objects = []
        for k in range(self.n_blocks):
            obj = make_object("block", object_seed(self.split, seed, k, self.n_blocks))
            pose = translation([*spots[k], 0.0]) @ rotation_about_z(float(rng.uniform(-np.pi, np.pi)))
            objects.append(SceneObject(f"block_{k}", "mover", obj, pose))
        return objects, int(rng.integers(2 ** 31))

    def reset(self, seed: int) -> None:
        super().reset(seed)
        self.targets = list(self.movers)     # every block may carry another

    def goal_reached(self) -> bool:
        """One block stacked on another."""
        return len(self.placed) >= 1

    def upright(self, body: int, T: np.ndarray) -> float:
        """Angle (deg) between vertical and the nearest of the block's face normals (any face down is fine)."""
        return float(np.degrees(np.arccos(np.clip(np.max(np.abs(T[2, :3])), -1.0, 1.0))))

    def on_target(self, body: int, target: int, T: np.ndarray) -> tuple[bool, dict]:
        """Block ``body`` at pose ``T`` rests on block ``target``'s top face."""
        T_t = self.world.object_pose(target)
        low, _ = self.z_range(body, T)
        _, top = self.z_range(target, T_t)
        com = T[:3, :3] @ self.by_body[body].obj.center_of_mass + T[:3, 3]
        ext = np.asarray(self.by_body[target].obj.params["extents"])
        local = T_t[:3, :3].T @ (com - T_t[:3, 3])            # COM in the lower block's frame
        # the lower block's top face, wherever it points: the half-extents across the vertical axis
        up = int(np.argmax(np.abs(T_t[2, :3])))
        across = [i for i in range(3) if i != up]
        centre_local = np.array([0.0, 0.0, ext[2] / 2])        # block frames sit at the base centre
        inside = all(abs(local[i] - centre_local[i]) <= ext[i] / 2 - FACE_MARGIN for i in across)
        ok = inside and 0.0 - 0.005 <= low - top <= STACK_TOL
        return bool(ok), {"gap": float(low - top)}
