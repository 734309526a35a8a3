"""Deep HSA: per-level Q-networks trained with Monte Carlo targets (Gualtieri 2021, Alg. 5.1, Sec. 5.2.3, 5.3.2 fn. 6).

One overt stage (Fig. 5.3, Alg. 5.1 lines 5-18): starting at ``T_s^1``, each
level senses, evaluates its network and picks an offset (epsilon-greedily);
the last offset is the effector pose ``T_e`` and the hand closes (empty) or
opens (holding) there. What a level sees:

* **standard** -- its own sensed image ``sense(T_s^l, z_l)``, the image seen
  from the effector pose with the last level's box just before the last
  grasp (place networks only: the robot remembers how it holds the object,
  Fig. 5.2; as in the original code, the image is taken at ``T_e`` so that
  it shows the object in the hand's frame, orientation included), and optionally a
  constant channel ``(t_max - t) / t_max`` for the overt step (Sec. 5.3.3);
  the network returns one value per offset (:mod:`pptutor.hsa.qnets`);
* **lookahead** -- for every offset ``a`` the image the sensor *would* see at
  ``T_s^l @ offset_a`` (with box :attr:`DeepHSA.lookahead_z`), plus the hand
  image; the network scores each candidate image.

Targets (fn. 6): every level's decision in overt stage ``t`` is regressed on
the Monte Carlo return from that stage, ``G_t = sum_{i>=t} gamma^(i-t) r_i``;
``gamma = 0`` keeps only the stage's own reward, which footnote 6 argues is
enough when no good grasp rules out a good place (the original code trains
with gamma = 0). The loss is the squared error of the chosen action's value,
averaged over a mini-batch; Adam (no L2 penalty unless asked for); one replay memory per
network, oldest entries dropped first (Alg. 5.1 line 22). Images are stored
as 8-bit values (1/255 of the box depth), about 1 mm for a 24 cm box.

The loop that plays episodes and calls :meth:`DeepHSA.update` is
:func:`pptutor.hsa.deep_training.train`.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import torch
from torch import nn

from pptutor.checks import (accepts, as_rng, boolean, finite_array, finite_float, instance, integer, nonneg_int,
                            one_of, point_cloud, positive_float, positive_int, probability, sequence)
from pptutor.geometry.transforms import check_pose
from pptutor.hsa.levels import Hierarchy
from pptutor.hsa.qnets import WIDTHS, _check_widths, level_network
from pptutor.hsa.sense import _box_size, _sense_fast, _sense_shifted

VARIANTS = ("standard", "lookahead")
#: most overt stages an episode may have (t_max) and so the largest stage index t
MAX_T = 10_000
#: most entries per replay memory, and most bytes all of one memory's images may take
MAX_CAPACITY = 10_000_000
MAX_MEMORY_BYTES = 1 << 32


@accepts("rewards are any finite numbers: a reward list twice as large is another valid episode", rewards="unit")
def monte_carlo_targets(rewards, gamma: float = 0.0) -> np.ndarray:
    """``G_t = sum_{i >= t} gamma**(i - t) r_i`` for every overt stage t (fn. 6: gamma = 0 gives ``r_t``)."""
    r = finite_array("rewards", rewards, (None,))
    g = probability("gamma", gamma)
    out = np.zeros_like(r)
    acc = 0.0
    for t in range(len(r) - 1, -1, -1):
        acc = r[t] + g * acc
        out[t] = acc
    return out


def _memory_capacity(capacity, shape: tuple[int, ...]) -> int:
    """``capacity`` checked: 1 .. MAX_CAPACITY entries whose 8-bit images of ``shape`` fit MAX_MEMORY_BYTES."""
    capacity = positive_int("capacity", capacity, MAX_CAPACITY)
    if capacity * int(np.prod(shape)) > MAX_MEMORY_BYTES:
        raise ValueError(f"capacity {capacity} x images of shape {shape} need more than {MAX_MEMORY_BYTES:,} bytes")
    return capacity


class ReplayMemory:
    """Fixed-capacity (image, action, target) store of one network; the oldest entry goes first when full."""

    def __init__(self, capacity: int, shape: tuple[int, ...]) -> None:
        dims = sequence("shape", shape, 1)
        shape = tuple(positive_int(f"shape[{i}]", s, 1 << 16) for i, s in enumerate(dims))
        self.capacity = _memory_capacity(capacity, shape)
        self.images = np.zeros((self.capacity, *shape), dtype=np.uint8)
        self.actions = np.zeros(self.capacity, dtype=np.int64)
        self.targets = np.zeros(self.capacity, dtype=np.float32)
        self.size, self._next = 0, 0

    def add(self, image: np.ndarray, action: int, target: float) -> None:
        i = self._next
        self.images[i] = np.round(np.clip(image, 0.0, 1.0) * 255.0)
        self.actions[i], self.targets[i] = int(action), float(target)
        self._next = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def batch(self, n: int, rng: np.random.Generator):
        idx = rng.integers(self.size, size=n)
        x = torch.from_numpy(self.images[idx].astype(np.float32) / 255.0)
        return x, torch.from_numpy(self.actions[idx]), torch.from_numpy(self.targets[idx])

    def __len__(self) -> int:
        return self.size

    def resize(self, capacity: int) -> None:
        """Hold ``capacity`` entries from now on, keeping the newest ``min(size, capacity)`` oldest first."""
        shape = self.images.shape[1:]
        capacity = _memory_capacity(capacity, shape)
        if capacity == self.capacity:
            return
        age = (self._next - self.size + np.arange(self.size)) % self.capacity    # oldest first
        keep = age[max(0, self.size - capacity):]
        images = np.zeros((capacity, *shape), dtype=np.uint8)
        actions, targets = np.zeros(capacity, dtype=np.int64), np.zeros(capacity, dtype=np.float32)
        n = len(keep)
        images[:n], actions[:n], targets[:n] = self.images[keep], self.actions[keep], self.targets[keep]
        self.images, self.actions, self.targets = images, actions, targets
        self.capacity, self.size, self._next = capacity, n, n % capacity

    def state(self) -> dict:
        return {"images": self.images[:self.size], "actions": self.actions[:self.size],
                "targets": self.targets[:self.size], "next": self._next}

    def load(self, state: dict) -> None:
        n = len(state["actions"])
        if n > self.capacity:
            raise ValueError(f"state holds {n} entries, more than this memory's capacity {self.capacity} "
                             f"(resize it first)")
        self.images[:n], self.actions[:n], self.targets[:n] = state["images"], state["actions"], state["targets"]
        self.size, self._next = n, int(state["next"])


@dataclass
class Decision:
    """One overt stage's choices: ``T_e``, per level the network input, action and its value (NaN if random)."""

    T_e: np.ndarray
    inputs: list = field(default_factory=list)
    actions: list = field(default_factory=list)
    values: list = field(default_factory=list)
    poses: list = field(default_factory=list)      # T_s^1 .. T_s^L, then T_e
    last_image: np.ndarray | None = None           # what the hand image becomes after a grasp

    def __post_init__(self) -> None:
        check_pose(self.T_e, "T_e")
        for name in ("inputs", "actions", "values", "poses"):
            instance(name, getattr(self, name), list)
        if self.last_image is not None:
            finite_array("last_image", self.last_image, (None, None, None))


def _new_decision(T_e: np.ndarray) -> Decision:
    """A :class:`Decision` started by :meth:`DeepHSA.decide` from the hierarchy's checked ``T1`` (no re-check)."""
    dec = object.__new__(Decision)
    dec.__dict__.update(T_e=T_e, inputs=[], actions=[], values=[], poses=[], last_image=None)
    return dec


def _stage_args(agent, points, holding, hand_image, t) -> tuple[np.ndarray, bool, np.ndarray | None, int]:
    """Check the arguments of one overt stage's decision (:meth:`DeepHSA.decide` and the samplers).

    ``agent`` a :class:`DeepHSA`; ``points`` the scene cloud (N, 3); ``holding`` a bool; ``hand_image``
    None or the (C, n, n) image of the last grasp (needed when holding); ``t`` the overt stage, 0 .. MAX_T.
    """
    instance("agent", agent, DeepHSA)
    pts = point_cloud("points", points, min_points=0)
    holding = boolean("holding", holding)
    if hand_image is not None:
        n = agent.h.n_px
        hand_image = finite_array("hand_image", hand_image, (len(agent.h.directions), n, n))
    elif holding:
        raise ValueError("hand_image: a place decision (holding=True) needs the hand image of the last grasp")
    t = integer("t", t, 0, MAX_T)
    return pts, holding, hand_image, t


@accepts("weight_decay=0 is plain Adam without weight decay", weight_decay="zero")
class DeepHSA:
    """Networks, replay memories and optimisers of standard or lookahead deep HSA over a :class:`Hierarchy`.

    ``include_time``: add the overt-step channel to the grasp networks
    (Sec. 5.3.3); ``t_max`` normalises it. ``lr`` and ``weight_decay``: Adam's
    (Sec. 5.3.2: 1e-4 and 1e-4); ``capacity``: entries per replay memory;
    ``widths``: convolution channels (:data:`pptutor.hsa.qnets.WIDTHS`).
    """

    def __init__(self, hierarchy: Hierarchy, variant: str = "standard", *, include_time: bool = False,
                 t_max: int = 4, seed: int = 0, lr: float = 1e-3, weight_decay: float = 0.0,
                 capacity: int = 5000, widths=WIDTHS, lookahead_z=None) -> None:
        if not isinstance(hierarchy, Hierarchy):
            raise TypeError(f"hierarchy must be a pptutor.hsa.levels.Hierarchy, got {type(hierarchy).__name__}")
        self.h = hierarchy
        self.variant = one_of("variant", variant, VARIANTS)
        self.include_time, self.t_max = boolean("include_time", include_time), positive_int("t_max", t_max, MAX_T)
        self.seed = nonneg_int("seed", seed)
        self.lr = positive_float("lr", lr)
        self._step_size = self.lr            # what the optimisers use now (set_lr; a schedule may lower it)
        self.weight_decay = finite_float("weight_decay", weight_decay, 0.0)
        self.widths = _check_widths(widths)
        self.capacity = capacity = positive_int("capacity", capacity, MAX_CAPACITY)
        n_dir = len(hierarchy.directions)
        self.lookahead_z = (np.asarray(hierarchy.grasp[-1].z, float) if lookahead_z is None
                            else _box_size("lookahead_z", lookahead_z).copy())
        self.networks: dict[tuple[int, int], nn.Module] = {}
        self.memories: dict[tuple[int, int], ReplayMemory] = {}
        self.optimisers: dict[tuple[int, int], torch.optim.Optimizer] = {}   # made on first use (importing
        # torch.optim costs seconds, which a policy that only acts should not pay)
        for h in (0, 1):
            for l, level in enumerate(hierarchy.levels(bool(h))):
                channels = n_dir * (1 + h) + int(self.include_time and h == 0)
                key = (h, l)
                net = level_network(level, channels, hierarchy.n_px, self.variant, seed=self.seed * 100 + 10 * h + l,
                                    widths=self.widths)
                self.networks[key] = net
                self.memories[key] = ReplayMemory(capacity, (channels, hierarchy.n_px, hierarchy.n_px))

    # -- one overt stage --------------------------------------------------------------------------
    def _extra(self, holding: bool, hand_image, t: int) -> list[np.ndarray]:
        n = self.h.n_px
        if holding:
            return [hand_image]
        if self.include_time:
            return [np.full((1, n, n), (self.t_max - t) / self.t_max, dtype=np.float32)]
        return []

    def _candidates(self, points: np.ndarray, T_s: np.ndarray, level) -> np.ndarray:
        """Lookahead images (n_actions, n_dir, n, n) of every offset of ``level`` from ``T_s``."""
        h, z = self.h, self.lookahead_z
        n = h.n_px
        out = np.empty((level.n_actions, len(h.directions), n, n), dtype=np.float32)
        if level.kind == "position":
            out[:] = _sense_shifted(points, T_s, level.offsets[:, :3, 3], z, n, h.directions, h.table_z)
        else:
            for a, off in enumerate(level.offsets):
                out[a] = _sense_fast(points, T_s @ off, z, n, h.directions, h.table_z)
        return out

    def q_values(self, key: tuple[int, int], x: np.ndarray) -> np.ndarray:
        """Network ``key`` = (holding, level) on inputs ``x`` (B, C, n, n): (B, n_actions) or, lookahead, (B,)."""
        with torch.no_grad():
            return self.networks[key](torch.from_numpy(np.ascontiguousarray(x, dtype=np.float32))).double().numpy()

    def level_values(self, points: np.ndarray, T_s: np.ndarray, holding: bool, l: int, hand_image=None,
                     t: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """(values of every action of level ``l`` at sensor pose ``T_s``, the inputs: (C, n, n) or (A, C, n, n))."""
        h = int(holding)
        level = self.h.levels(holding)[l]
        extra = self._extra(holding, hand_image, t)
        if self.variant == "standard":
            img = _sense_fast(points, T_s, level.z, self.h.n_px, self.h.directions, self.h.table_z)
            x = np.concatenate([img, *extra]) if extra else img
            return self.q_values((h, l), x[None])[0], x
        cand = self._candidates(points, T_s, level)
        if extra:
            cand = np.concatenate([cand, np.broadcast_to(extra[0], (len(cand),) + extra[0].shape)], axis=1)
        return self.q_values((h, l), cand), cand

    def decide(self, points, holding: bool, hand_image=None, t: int = 0, epsilon: float = 0.0,
               rng: np.random.Generator | int = 0) -> Decision:
        """Run the L levels of one overt stage from ``T_s^1`` (epsilon-greedy at every level)."""
        points, holding, hand_image, t = _stage_args(self, points, holding, hand_image, t)
        rng = as_rng("rng", rng)
        eps = probability("epsilon", epsilon)
        T = np.array(self.h.T1, dtype=float)
        dec = _new_decision(T)
        for l, level in enumerate(self.h.levels(holding)):
            dec.poses.append(T)
            if eps > 0 and rng.random() < eps:
                a, v = int(rng.integers(level.n_actions)), float("nan")
                x = self.level_input(points, T, holding, l, hand_image, t, a)
            else:
                values, x = self.level_values(points, T, holding, l, hand_image, t)
                best = np.flatnonzero(values == values.max())
                a = int(best[rng.integers(len(best))]) if len(best) > 1 else int(best[0])
                v = float(values[a])
                if self.variant == "lookahead":
                    x = x[a]
            dec.inputs.append(x)
            dec.actions.append(a)
            dec.values.append(v)
            T = level.pose(T, a)
        dec.T_e = T
        dec.poses.append(T)
        dec.last_image = self.hand_image(points, T)
        return dec

    def level_input(self, points, T_s: np.ndarray, holding: bool, l: int, hand_image, t: int, action: int):
        """The network input stored for choosing ``action`` at level ``l`` (no network evaluation)."""
        level = self.h.levels(holding)[l]
        extra = self._extra(holding, hand_image, t)
        z = level.z if self.variant == "standard" else self.lookahead_z
        T = T_s if self.variant == "standard" else level.pose(T_s, action)
        img = _sense_fast(points, T, z, self.h.n_px, self.h.directions, self.h.table_z)
        return np.concatenate([img, *extra]) if extra else img

    def hand_image(self, points, T_e: np.ndarray) -> np.ndarray:
        """What the place networks remember of a grasp: the scene seen from the effector pose ``T_e`` just
        before closing, with the last grasp level's box (the lookahead box for the lookahead variant)."""
        z = self.h.grasp[-1].z if self.variant == "standard" else self.lookahead_z
        return _sense_fast(np.asarray(points, dtype=float), T_e, z, self.h.n_px, self.h.directions, self.h.table_z)

    # -- learning ---------------------------------------------------------------------------------
    def remember(self, decisions: list[tuple[bool, Decision]], rewards, gamma: float = 0.0) -> None:
        """Store every level's (input, action, G_t) of an episode's overt stages (fn. 6 targets)."""
        G = monte_carlo_targets(rewards, gamma)
        for (holding, dec), g in zip(decisions, G):
            for l, (x, a) in enumerate(zip(dec.inputs, dec.actions)):
                self.memories[(int(holding), l)].add(x, 0 if self.variant == "lookahead" else a, g)

    def update(self, steps: int, batch: int, rng: np.random.Generator) -> float:
        """``steps`` Adam steps on every network with at least ``batch`` memories; mean loss (NaN if none)."""
        losses = []
        for key, net in self.networks.items():
            mem = self.memories[key]
            if len(mem) < batch:
                continue
            opt = self._optimiser(key)
            for _ in range(steps):
                x, a, y = mem.batch(batch, rng)
                out = net(x)
                q = out if out.ndim == 1 else out.gather(1, a[:, None])[:, 0]
                loss = torch.mean((q - y) ** 2)
                opt.zero_grad()
                loss.backward()
                opt.step()
                losses.append(float(loss.detach()))
        return float(np.mean(losses)) if losses else float("nan")

    def set_capacity(self, capacity: int) -> None:
        """Resize every replay memory to ``capacity`` entries (the newest kept; :meth:`ReplayMemory.resize`)."""
        self.capacity = capacity = positive_int("capacity", capacity, MAX_CAPACITY)
        for mem in self.memories.values():
            mem.resize(capacity)

    def set_lr(self, lr: float) -> None:
        """Use step size ``lr`` for every network's Adam from the next update on (``self.lr`` stays the base)."""
        lr = positive_float("lr", lr)
        self._step_size = lr
        for opt in self.optimisers.values():
            for group in opt.param_groups:
                group["lr"] = lr

    def _optimiser(self, key: tuple[int, int]) -> torch.optim.Optimizer:
        if key not in self.optimisers:
            self.optimisers[key] = torch.optim.Adam(self.networks[key].parameters(),
                                                    lr=self._step_size,
                                                    weight_decay=self.weight_decay)
        return self.optimisers[key]

    def state_dict(self, with_memories: bool = False) -> dict:
        """Weights (and optionally optimiser states and replay memories) for :meth:`load_state_dict`."""
        out = {"networks": {f"{h}-{l}": net.state_dict() for (h, l), net in self.networks.items()}}
        if with_memories:
            out["optimisers"] = {f"{h}-{l}": self._optimiser((h, l)).state_dict() for (h, l) in self.networks}
            out["memories"] = {f"{h}-{l}": m.state() for (h, l), m in self.memories.items()}
        return out

    def load_state_dict(self, state: dict) -> None:
        for key, net in self.networks.items():
            net.load_state_dict(state["networks"][f"{key[0]}-{key[1]}"])
        for key in self.networks:
            if "optimisers" in state:
                self._optimiser(key).load_state_dict(state["optimisers"][f"{key[0]}-{key[1]}"])
            if "memories" in state:
                self.memories[key].load(state["memories"][f"{key[0]}-{key[1]}"])
