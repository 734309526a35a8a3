"""The UR5 task environments the deep HSA policies are tested on (Gualtieri 2021, Sec. 5.3.2-5.3.3, Table 5.5).

A policy trained in a geometric domain of :mod:`pptutor.envs` is run under
pybullet physics on the matching :class:`~pptutor.tasks.base.TabletopTask`
(the dissertation's "real robot" step):

* pegs -- :class:`~pptutor.tasks.pegs_on_disks.UprightPegsOnDisks`, whose
  layout the pegs domain already draws identically;
* 6-DoF blocks -- :class:`SquareBlockOnBlock`, the block task with the scenes of
  :func:`pptutor.envs.sme_blocks.blocks_layout` (used to render the sensed
  clouds of Table 5.6's grasp comparison);
* bottles -- :class:`SquareBottlesOnCoasters`, the bottles task with the
  scenes of :func:`pptutor.envs.sme_bottles.bottles_layout` (two bottles, two
  coasters, upright with probability 1/3, optional distractors, all in the
  +-18 cm square of Sec. 5.3.3) instead of the chapter-06 layout, so that a
  seed gives the same scene in training domain and physics.

:func:`physics_env` returns the gymnasium environment for a configuration of
:mod:`pptutor.experiments.deep_hsa`.
"""
from __future__ import annotations

import numpy as np

from pptutor.checks import boolean, instance, integer, one_of
from pptutor.envs.sme_blocks import blocks_layout
from pptutor.envs.sme_bottles import bottles_layout
from pptutor.envs.tabletop import TabletopEnv
from pptutor.objects.categories import make_object
from pptutor.tasks.base import SceneObject, resting_pose
from pptutor.tasks.block_on_block import BlockOnBlock
from pptutor.tasks.bottles_on_coasters import BottlesOnCoasters
from pptutor.tasks.pegs_on_disks import UprightPegsOnDisks

MAX_POOL = 1000      #: objects of a split the layouts draw from (the course's pools hold 50; the layouts' bound)
ROLES = {"coaster": "target", "bottle": "mover", "distractor": "distractor"}


class SquareBottlesOnCoasters(BottlesOnCoasters):
    """:class:`~pptutor.tasks.bottles_on_coasters.BottlesOnCoasters` with the scenes of Sec. 5.3.3's square."""

    name = "BottlesOnCoasters"

    def __init__(self, bottles: int = 2, coasters: int = 2, distractors: int = 0, pool: int = 50, **kwargs) -> None:
        self.pool = integer("pool", pool, 2, MAX_POOL)
        super().__init__(bottles=bottles, coasters=coasters, start="mixed", distractors=distractors, **kwargs)

    def layout(self, seed: int) -> tuple[list[SceneObject], int]:
        scene = bottles_layout(seed, self.split, self.pool, self.n_bottles, self.n_coasters, self.n_distractors)
        objects, count = [], {}
        for cat, s, T in scene:
            obj = make_object(cat, s)
            k = count.setdefault(cat, 0)
            count[cat] += 1
            if cat == "bottle" and T[2, 2] < 0.5:              # lying: rest it on the table as the task does
                T = resting_pose(obj, T[:2, 3], _rotation(T))
            objects.append(SceneObject(f"{cat}_{k}", ROLES[cat], obj, T))
        return objects, int(np.random.default_rng([int(seed), 5330]).integers(2 ** 31))


class SquareBlockOnBlock(BlockOnBlock):
    """:class:`~pptutor.tasks.block_on_block.BlockOnBlock` with the scenes of :func:`pptutor.envs.sme_blocks.blocks_layout`."""

    def __init__(self, blocks: int = 2, pool: int = 50, **kwargs) -> None:
        self.pool = integer("pool", pool, 2, MAX_POOL)
        super().__init__(blocks=blocks, **kwargs)

    def layout(self, seed: int) -> tuple[list[SceneObject], int]:
        scene = blocks_layout(seed, self.split, self.pool, self.n_blocks)
        objects = [SceneObject(f"block_{k}", "mover", make_object("block", s), T) for k, (s, T) in enumerate(scene)]
        return objects, int(np.random.default_rng([int(seed), 5340]).integers(2 ** 31))


def _rotation(T: np.ndarray) -> np.ndarray:
    R = np.eye(4)
    R[:3, :3] = T[:3, :3]
    return R


def physics_env(cfg: dict, test_clutter: bool | None = None) -> TabletopEnv:
    """The UR5 environment for configuration ``cfg`` (held-out test objects; distractors as trained
    unless ``test_clutter`` says otherwise)."""
    instance("cfg", cfg, dict)
    if "domain" not in cfg:
        raise ValueError(f"cfg must have a 'domain' key, got keys {sorted(map(str, cfg))}")
    one_of("cfg['domain']", cfg["domain"], ("pegs", "bottles", "6dof"))
    if test_clutter is not None:
        boolean("test_clutter", test_clutter)
    if cfg["domain"] == "bottles" and test_clutter is None:
        boolean("cfg['clutter']", cfg.get("clutter"))
    if cfg["domain"] == "pegs":
        return TabletopEnv(UprightPegsOnDisks())
    if cfg["domain"] == "bottles":
        clutter = cfg["clutter"] if test_clutter is None else bool(test_clutter)
        return TabletopEnv(SquareBottlesOnCoasters(distractors=3 if clutter else 0, split="test"))
    return TabletopEnv(SquareBlockOnBlock(split="test"))
