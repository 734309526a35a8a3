"""Fast move-effect domains for training deep HSA (Gualtieri 2021, Def. 5.1, Sec. 5.3.2-5.3.4).

The dissertation trains every HSA policy in a simulator that *checks*
grasps and places with simple geometric conditions (fn. 5, fn. 7, the
partial-credit rules of Sec. 5.3.4) instead of simulating contact dynamics,
and only the test runs on the real arm. The domains here do the same: a
scene is a set of rigid objects with complete point clouds; ``move-effect``
closes or opens a free-floating hand at a pose and the domain decides,
geometrically, whether something was grasped or placed. Thousands of
episodes a minute fit on one CPU core this way; the trained policy is then
run on the UR5 under pybullet physics (:mod:`pptutor.agents.deep_hsa`).

Every domain provides, for :mod:`pptutor.hsa.deep`:

* ``reset(seed)`` -- a fresh scene (the same seed, the same scene);
* ``points()`` -- the current scene cloud (N, 3), world frame, held object excluded;
* ``holding`` -- the effector status h of Def. 5.1;
* ``move_effect(T_e)`` -- close (hand empty) or open (holding) the hand at 4x4
  pose ``T_e`` (the :mod:`pptutor.grasping.hand` frame); returns the reward;
* ``t``, ``t_max``, ``table_z`` and ``counts`` (grasp and place attempts and successes).

:class:`Counts` keeps the tallies the experiments report (Table 5.5's rows).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from pptutor.checks import accepts, check_fields, nonneg_int
from pptutor.checks import seed as check_seed
from pptutor.geometry.transforms import check_pose


@accepts("tallies of what happened; no work grows with them",
         **{name: "huge" for name in ("grasp_attempts", "grasp_successes", "place_attempts", "place_successes",
                                      "objects_placed", "task_successes", "episodes")})
@dataclass
class Counts:
    """Tallies over episodes: grasp/place attempts and successes, objects placed at episode ends, episodes."""

    grasp_attempts: int = 0
    grasp_successes: int = 0
    place_attempts: int = 0
    place_successes: int = 0
    objects_placed: int = 0
    task_successes: int = 0
    episodes: int = 0

    def __post_init__(self) -> None:
        check_fields(self)
        for kind in ("grasp", "place"):
            n = nonneg_int(f"{kind}_attempts", getattr(self, f"{kind}_attempts"))
            nonneg_int(f"{kind}_successes", getattr(self, f"{kind}_successes"), n)
        nonneg_int("objects_placed", self.objects_placed)
        nonneg_int("episodes", self.episodes)
        nonneg_int("task_successes", self.task_successes, self.episodes)

    def add(self, other: "Counts") -> None:
        for k, v in asdict(other).items():
            setattr(self, k, getattr(self, k) + v)

    def as_dict(self) -> dict:
        return asdict(self)


class MoveEffectDomain:
    """Base of the geometric training domains (see the module docstring); subclasses implement the scene."""

    t_max = 4
    table_z = 0.0

    def __init__(self) -> None:
        self.counts = Counts()
        self.failures: dict[str, int] = {}      # why move-effects earned nothing, tallied over episodes
        self.t = 0
        self.held: int | None = None

    def _fail(self, why: str) -> float:
        """Tally a failed grasp or place under ``why``; its reward, 0."""
        self.failures[why] = self.failures.get(why, 0) + 1
        return 0.0

    # -- what a subclass provides -----------------------------------------------------------------
    def _layout(self, seed: int) -> None:
        raise NotImplementedError

    def _grasp(self, T_e: np.ndarray) -> float:
        raise NotImplementedError

    def _place(self, T_e: np.ndarray) -> float:
        raise NotImplementedError

    def points(self) -> np.ndarray:
        raise NotImplementedError

    def n_placed(self) -> int:
        raise NotImplementedError

    def goal_reached(self) -> bool:
        raise NotImplementedError

    # -- the episode ------------------------------------------------------------------------------
    @property
    def holding(self) -> bool:
        return self.held is not None

    def reset(self, seed: int) -> None:
        """A new scene for ``seed``: same seed, same scene."""
        self.seed = check_seed("seed", seed)
        self.t = 0
        self.held = None
        self._layout(self.seed)

    def move_effect(self, T_e) -> float:
        """Close (hand empty) or open (holding) the hand at pose ``T_e``; the reward of the overt stage."""
        if self.t >= self.t_max:
            raise RuntimeError("the episode is over; call reset()")
        T_e = check_pose(T_e, "T_e")
        if self.holding:
            self.counts.place_attempts += 1
            r = self._place(T_e)
        else:
            self.counts.grasp_attempts += 1
            r = self._grasp(T_e)
        self.t += 1
        if self.t == self.t_max:
            self.counts.episodes += 1
            self.counts.objects_placed += self.n_placed()
            self.counts.task_successes += int(self.goal_reached())
        return float(r)
