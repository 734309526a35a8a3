"""Constructors behind the ``pptutor/NAME-v0`` ids that :mod:`pptutor.envs` registers with gymnasium.

Each function builds one environment from keyword arguments, so that
``gymnasium.make("pptutor/BottlesOnCoasters-v0", bottles=2, coasters=2)``
passes them through. Modules are imported inside the constructors on
purpose: registering must not load pybullet or torch.
"""
from __future__ import annotations

import gymnasium as gym

#: id -> (entry point, one-line description with the dissertation section)
ENVIRONMENTS: dict[str, tuple[str, str]] = {
    "pptutor/BottlesOnCoasters-v0": ("pptutor.envs.registry:bottles_on_coasters",
                                     "1-2 bottles upright onto 1-2 coasters, UR5 under physics (Sec. 5.3.3)"),
    "pptutor/UprightPegsOnDisks-v0": ("pptutor.envs.registry:upright_pegs_on_disks",
                                      "2 pegs onto 2 disks, vertical cylinders, UR5 under physics (Sec. 5.3.2)"),
    "pptutor/MugUpright-v0": ("pptutor.envs.registry:mug_upright",
                              "mugs from their side or upside down to upright, optionally into a box (Sec. 5.3.4, 4.2.4)"),
    "pptutor/BlockOnBlock-v0": ("pptutor.envs.registry:block_on_block",
                                "one block onto another, UR5 under physics (Sec. 5.3.4)"),
    "pptutor/CanonicalPlacement-v0": ("pptutor.envs.registry:canonical_placement",
                                      "one of five objects into its canonical pose on a pad (Sec. 6.4.1)"),
    "pptutor/BinPacking-v0": ("pptutor.envs.registry:bin_packing",
                              "six objects into an open box, keeping the pile low (Sec. 6.4.1)"),
    "pptutor/DescriptorPickPlace-v0": ("pptutor.envs.registry:descriptor_pick_place",
                                       "Ch. 4's scenarios (bottles or mugs, isolation or clutter, mugs into a box) "
                                       "on the UR5 under physics (Sec. 4.2.1, 4.3)"),
    "pptutor/DescriptorMDP-v0": ("pptutor.envs.descriptor_mdp:DescriptorMDPEnv",
                                 "the descriptor-based MDP of Def. 4.2 over detected grasps and fixed places (Ch. 4)"),
    "pptutor/TabularPegsOnDisks-v0": ("pptutor.envs.pegs_tabular:PegsOnDisksEnv",
                                      "pegs on disks on an m x m x m grid, the ground MDP (Sec. 5.3.1)"),
    "pptutor/TabularPegsOnDisksHSA-v0": ("pptutor.envs.pegs_hsa:SenseMoveEffectEnv",
                                         "tabular pegs on disks through sense-move-effect with HSA (Sec. 5.2, 5.3.1)"),
    "pptutor/GridWorld-v0": ("pptutor.envs.registry:gridworld",
                             "a text-drawn gridworld, by default a short cliff (App. A.3)"),
    "pptutor/FigA1MDP-v0": ("pptutor.envs.registry:fig_a1",
                            "the three-state MDP of Fig. A.1 (App. A.1)"),
}


def bottles_on_coasters(render_mode: str | None = None, **kwargs):
    """:class:`~pptutor.envs.tabletop.TabletopEnv` of :class:`~pptutor.tasks.bottles_on_coasters.BottlesOnCoasters`."""
    from pptutor.envs.tabletop import TabletopEnv  # noqa: PLC0415 - keep registration light
    from pptutor.tasks.bottles_on_coasters import BottlesOnCoasters  # noqa: PLC0415

    return TabletopEnv(BottlesOnCoasters(**kwargs), render_mode=render_mode)


def upright_pegs_on_disks(render_mode: str | None = None, **kwargs):
    """:class:`~pptutor.envs.tabletop.TabletopEnv` of :class:`~pptutor.tasks.pegs_on_disks.UprightPegsOnDisks`."""
    from pptutor.envs.tabletop import TabletopEnv  # noqa: PLC0415
    from pptutor.tasks.pegs_on_disks import UprightPegsOnDisks  # noqa: PLC0415

    return TabletopEnv(UprightPegsOnDisks(**kwargs), render_mode=render_mode)


def mug_upright(render_mode: str | None = None, **kwargs):
    """:class:`~pptutor.envs.tabletop.TabletopEnv` of :class:`~pptutor.tasks.mug_upright.MugUpright`."""
    from pptutor.envs.tabletop import TabletopEnv  # noqa: PLC0415
    from pptutor.tasks.mug_upright import MugUpright  # noqa: PLC0415

    return TabletopEnv(MugUpright(**kwargs), render_mode=render_mode)


def block_on_block(render_mode: str | None = None, **kwargs):
    """:class:`~pptutor.envs.tabletop.TabletopEnv` of :class:`~pptutor.tasks.block_on_block.BlockOnBlock`."""
    from pptutor.envs.tabletop import TabletopEnv  # noqa: PLC0415
    from pptutor.tasks.block_on_block import BlockOnBlock  # noqa: PLC0415

    return TabletopEnv(BlockOnBlock(**kwargs), render_mode=render_mode)


def canonical_placement(render_mode: str | None = None, **kwargs):
    """:class:`~pptutor.envs.tabletop.TabletopEnv` of :class:`~pptutor.tasks.canonical_placement.CanonicalPlacement`."""
    from pptutor.envs.tabletop import TabletopEnv  # noqa: PLC0415
    from pptutor.tasks.canonical_placement import CanonicalPlacement  # noqa: PLC0415

    return TabletopEnv(CanonicalPlacement(**kwargs), render_mode=render_mode)


def bin_packing(render_mode: str | None = None, **kwargs):
    """:class:`~pptutor.envs.tabletop.TabletopEnv` of :class:`~pptutor.tasks.bin_packing.BinPacking`."""
    from pptutor.envs.tabletop import TabletopEnv  # noqa: PLC0415
    from pptutor.tasks.bin_packing import BinPacking  # noqa: PLC0415

    return TabletopEnv(BinPacking(**kwargs), render_mode=render_mode)


def descriptor_pick_place(render_mode: str | None = None, **kwargs):
    """:class:`~pptutor.envs.tabletop.TabletopEnv` of :class:`~pptutor.tasks.descriptor_pick_place.DescriptorPickPlace`."""
    from pptutor.envs.tabletop import TabletopEnv  # noqa: PLC0415
    from pptutor.tasks.descriptor_pick_place import DescriptorPickPlace  # noqa: PLC0415

    return TabletopEnv(DescriptorPickPlace(**kwargs), render_mode=render_mode)


def gridworld(time_in_obs: bool = False, **kwargs):
    """:class:`~pptutor.rl.mdp_env.FiniteMDPEnv` of :class:`~pptutor.envs.gridworld.GridWorld` (``kwargs``)."""
    from pptutor.envs.gridworld import GridWorld  # noqa: PLC0415
    from pptutor.rl.mdp_env import FiniteMDPEnv  # noqa: PLC0415

    return FiniteMDPEnv(GridWorld(**kwargs).mdp, time_in_obs=time_in_obs)


def fig_a1(horizon: int = 3, time_in_obs: bool = True):
    """:class:`~pptutor.rl.mdp_env.FiniteMDPEnv` of the Fig. A.1 MDP with ``horizon`` steps."""
    from pptutor.rl.finite_mdp import fig_a1_mdp  # noqa: PLC0415
    from pptutor.rl.mdp_env import FiniteMDPEnv  # noqa: PLC0415

    return FiniteMDPEnv(fig_a1_mdp(horizon), time_in_obs=time_in_obs)


def register_all() -> list[str]:
    """Register every id of :data:`ENVIRONMENTS` not registered yet; returns the ids."""
    for env_id, (entry, _) in ENVIRONMENTS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=entry)
    return list(ENVIRONMENTS)
