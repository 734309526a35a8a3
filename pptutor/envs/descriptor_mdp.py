"""The descriptor-based MDP (Gualtieri 2021, Def 4.2) over simulated effects, and its gymnasium view.

:class:`DescriptorMDP` is the process of Def 4.2 on one scenario of
:mod:`pptutor.tasks.descriptor_scenes`:

* actions: the pick descriptors of the grasps the detector accepts on the
  current cloud (when the hand is empty), or the M fixed places (when it
  holds an object) -- picks and places alternate, as in Alg 4.2;
* state: the last pick's descriptor and the last place (Sec. 4.1.5,
  :mod:`pptutor.envs.descriptor_actions`);
* transitions: :mod:`pptutor.envs.effect_simulator`; after a temporary place
  the scene is sensed again and the detector runs on the new cloud;
* reward 1 for a goal place (or the Sec. 4.3 fall-off with ``rule="tight"``),
  else 0; the episode ends after ``t_max`` actions, after a goal place, or
  after a failed pick or place.

A scene is built once (:meth:`DescriptorMDP.new_scene`) and can start many
episodes (:meth:`DescriptorMDP.start`), as the original code reused each
sensed scene for several episodes. :class:`DescriptorMDPEnv` wraps it as a
gymnasium environment with a fixed-size observation (at most
:data:`~pptutor.envs.descriptor_actions.MAX_PICKS` pick descriptors and a
mask) and ``Discrete(MAX_PICKS + M)`` actions: index ``i < MAX_PICKS`` picks
with grasp ``i``, index ``MAX_PICKS + j`` places at pose ``j``. An action
that is not available (a masked pick, a place with an empty hand, a pick
with a full one) ends the episode with reward 0.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from pptutor.checks import accepts, check_fields, finite_array, instance, integer, nonneg_int, one_of
from pptutor.checks import seed as check_seed
from pptutor.envs._args import box_volume, descriptor_image, image_shape, place_vector, reset_args
from pptutor.envs import descriptor_actions as da
from pptutor.envs.effect_simulator import placed_pose, simulate_grasp, simulate_place
from pptutor.grasping.classifier import GraspCNN, load_checkpoint
from pptutor.tasks.descriptor_scenes import SCENARIOS, Scenario, SensedScene, make_scene, scenario, sense_objects

__all__ = ["Observation", "StepInfo", "DescriptorMDP", "DescriptorMDPEnv"]

_DETECTOR: list[GraspCNN] = []
MAX_T = 10_000     # actions of one episode (the scenarios' t_max is at most 10)


def stored_detector() -> GraspCNN:
    """The course's trained grasp classifier (chapter 05), loaded once."""
    if not _DETECTOR:
        _DETECTOR.append(load_checkpoint()[0])
    return _DETECTOR[0]


@dataclass(eq=False)
class Observation:
    """What the agent sees: the state (image, place vector), the pick actions, whether it holds an object.

    ``points``/``normals`` are the cloud the detector ran on (the shape-primitives baseline uses it).
    """

    state_image: np.ndarray
    state_place: np.ndarray
    picks: da.PickActions
    holding: bool
    t: int
    points: np.ndarray | None = None
    normals: np.ndarray | None = None

    def __post_init__(self) -> None:
        check_fields(self, skip=("state_image", "state_place", "picks", "t", "points", "normals"))
        img = descriptor_image("state_image", self.state_image)
        place_vector("state_place", self.state_place)
        picks = instance("picks", self.picks, da.PickActions)
        if picks.descriptors.shape[1:] != img.shape:
            raise ValueError(f"state_image must have the shape of the pick descriptors {picks.descriptors.shape[1:]}, "
                             f"got {img.shape}")
        nonneg_int("t", self.t, MAX_T)
        if self.points is not None:
            finite_array("points", self.points, (None, 3))
        if self.normals is not None:
            nrm = finite_array("normals", self.normals, (None, 3))
            if self.points is None or nrm.shape != np.shape(self.points):
                raise ValueError(f"normals must have the shape of points {np.shape(self.points)}, got {nrm.shape}")


@accepts("NaN: no place yet (the default, 'not measured')", tilt_deg="nan")
@dataclass
class StepInfo:
    """Bookkeeping of one action: its kind, the effect's cause, and counters of the episode so far."""

    kind: str
    cause: str | None = None
    grasp_success: bool = False
    place_success: bool = False
    temporary_places: int = 0
    tilt_deg: float = float("nan")
    extra: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        check_fields(self)
        one_of("kind", self.kind, ("pick", "place"))
        nonneg_int("temporary_places", self.temporary_places, MAX_T)
        if not np.isnan(self.tilt_deg) and not 0.0 <= self.tilt_deg <= 180.0:
            raise ValueError(f"tilt_deg must lie in [0, 180] (or be NaN: no place yet), got {self.tilt_deg:g}")


class DescriptorMDP:
    """Def 4.2 on scenario ``name`` with objects from ``split``; see the module docstring.

    ``volume`` is the pick-descriptor box (standard or LV), ``rule`` the place
    rule of :func:`~pptutor.envs.effect_simulator.simulate_place`, ``n_samples``
    the detector's candidates per cloud.
    """

    def __init__(self, name: str, split: str = "train", volume=da.PICK_VOLUME, shape=da.PICK_SHAPE,
                 rule: str = "standard", n_samples: int = 100, detector: GraspCNN | None = None) -> None:
        self.spec = scenario(name)
        self.split = one_of("split", split, ("train", "test"))
        self.volume = box_volume("volume", volume)
        self.shape = image_shape("shape", shape)
        self.rule = one_of("rule", rule, ("standard", "tight"))
        self.n_samples = integer("n_samples", n_samples, 1, 10_000)
        self.detector = stored_detector() if detector is None else instance("detector", detector, GraspCNN)
        self.places = da.place_set(self.spec.goal)
        self.n_places = len(self.places)
        self.scene: SensedScene | None = None
        self._initial = None

    # -- scenes ---------------------------------------------------------------------------------
    def _picks(self, scene: SensedScene, seed) -> da.PickActions:
        return da.detect_picks(scene.points, scene.normals, self.detector, np.random.default_rng(seed),
                               n_samples=self.n_samples, volume=self.volume, shape=self.shape)

    def new_scene(self, seed: int) -> SensedScene:
        """Build and sense scene ``seed``, detect its grasps; later :meth:`start` calls replay it."""
        s = check_seed("seed", seed)
        self._initial = make_scene(self.spec, s, self.split)
        self._initial_picks = self._picks(self._initial, [s, 7])
        self._episode = 0
        return self._initial

    def use_scene(self, scene: SensedScene, picks: da.PickActions) -> None:
        """Start future episodes from an already sensed ``scene`` and its ``picks``."""
        instance("scene", scene, SensedScene)
        instance("picks", picks, da.PickActions)
        self._initial, self._initial_picks, self._episode = scene, picks, 0

    def start(self) -> Observation:
        """Begin an episode on the current scene (objects back at their sensed poses)."""
        if self._initial is None:
            raise RuntimeError("call new_scene(seed) before start()")
        self.scene = self._initial
        self.picks = self._initial_picks
        self.poses = self.scene.poses.copy()
        self.t, self.held, self.grasp_pose = 0, -1, None
        self.state_image, self.state_place = da.initial_state(self.n_places, self.shape)
        self.temporary_places = 0
        self._episode += 1
        return self.observe()

    def observe(self) -> Observation:
        """The current :class:`Observation`."""
        return Observation(self.state_image, self.state_place, self.picks, self.held >= 0, self.t,
                           self.scene.points, self.scene.normals)

    # -- transitions ----------------------------------------------------------------------------
    def step(self, kind: str, index: int) -> tuple[Observation, float, bool, StepInfo]:
        """Take pick ``index`` (``kind="pick"``) or place ``index`` (``kind="place"``).

        Returns (observation, reward, episode over, info).
        """
        one_of("kind", kind, ("pick", "place"))
        index = integer("index", index)
        info = StepInfo(kind, temporary_places=self.temporary_places)
        self.t += 1
        if kind == "pick":
            if self.held >= 0 or not 0 <= index < len(self.picks):
                info.cause = "invalid action"
                return self.observe(), 0.0, True, info
            T = self.picks.poses[index]
            effect = simulate_grasp(self.scene, T)
            info.cause, info.grasp_success = effect.cause, effect.success
            self.state_image, self.state_place = da.state_after_pick(self.picks.descriptors[index], self.n_places)
            if not effect.success:
                return self.observe(), 0.0, True, info
            self.held, self.grasp_pose = effect.object_index, T
            return self.observe(), 0.0, self.t >= self.spec.t_max, info
        if self.held < 0 or not 0 <= index < self.n_places:
            info.cause = "invalid action"
            return self.observe(), 0.0, True, info
        k = self.held
        obj = self.scene.objects[k]
        T_obj = placed_pose(self.poses[k], self.grasp_pose, self.places.poses[index])
        goal = bool(self.places.is_goal[index])
        where = self.places.where[index]
        effect = simulate_place(obj, T_obj, goal, where, self.rule, da.BOX_SPOT)
        info.tilt_deg, info.extra["gap"] = effect.tilt_deg, effect.gap
        self.state_image, self.state_place = da.state_after_place(self.state_image, index, self.n_places)
        self.held = -1
        if goal:
            info.cause, info.place_success = effect.cause, effect.success
            return self.observe(), effect.reward, True, info
        if not effect.temporary_ok:
            info.cause = "temporary place failed"
            return self.observe(), 0.0, True, info
        # a temporary place: the object rests where it landed; look again and detect grasps anew
        self.temporary_places += 1
        info.temporary_places = self.temporary_places
        seed = [self.scene.seed, self._episode, self.t]
        rest = effect.rest_pose
        self.scene = sense_objects(self.spec, [obj], [rest], int(np.random.default_rng(seed).integers(2**31)),
                                   self.split)
        self.poses = self.scene.poses.copy()
        self.picks = self._picks(self.scene, seed)
        if len(self.picks) == 0:
            info.cause = "no grasps detected"
            return self.observe(), 0.0, True, info
        return self.observe(), 0.0, self.t >= self.spec.t_max, info


class DescriptorMDPEnv(gym.Env):
    """gymnasium view of :class:`DescriptorMDP` (fixed-size observation, Discrete actions; see module docstring).

    ``reset(seed=s)`` builds and senses scene ``s`` (seconds); pass
    ``options={"replay": True}`` to start another episode on the current scene.
    """

    metadata = {"render_modes": []}

    def __init__(self, scenario: str = "bottles-isolation", split: str = "train", volume=da.PICK_VOLUME,
                 rule: str = "standard", n_samples: int = 100, detector: GraspCNN | None = None) -> None:
        if not isinstance(scenario, Scenario):
            one_of("scenario", scenario, tuple(SCENARIOS))
        self.mdp = DescriptorMDP(scenario, split, volume, da.PICK_SHAPE, rule, n_samples, detector)
        M, N, shp = self.mdp.n_places, da.MAX_PICKS, (12, *da.PICK_SHAPE)
        self.max_picks = N
        self.observation_space = spaces.Dict({
            "state_image": spaces.Box(-1.0, 1.0, shp, np.float32),
            "state_place": spaces.Box(0.0, 1.0, (M,), np.float32),
            "pick_images": spaces.Box(-1.0, 1.0, (N, *shp), np.float32),
            "pick_mask": spaces.MultiBinary(N),
            "holding": spaces.Discrete(2),
        })
        self.action_space = spaces.Discrete(N + M)
        self._started = False

    def _obs(self, o: Observation) -> dict:
        n = min(len(o.picks), self.max_picks)
        images = np.zeros((self.max_picks, 12, *da.PICK_SHAPE), np.float32)
        images[:n] = o.picks.descriptors[:n]
        mask = np.zeros(self.max_picks, np.int8)
        mask[:n] = 0 if o.holding else 1
        return {"state_image": o.state_image.astype(np.float32), "state_place": o.state_place.astype(np.float32),
                "pick_images": images, "pick_mask": mask, "holding": int(o.holding)}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        reset_args(seed, options)
        super().reset(seed=seed)
        replay = bool((options or {}).get("replay", False)) and self._started
        if not replay:
            s = int(seed) if seed is not None else int(self.np_random.integers(2**31))
            self.mdp.new_scene(s)
            self._started = True
        o = self.mdp.start()
        return self._obs(o), {"n_picks": len(o.picks), "scene_seed": self.mdp._initial.seed}

    def step(self, action):
        if isinstance(action, np.ndarray) and action.ndim == 0:
            action = action[()]
        a = integer("action", action, 0, int(self.action_space.n) - 1)
        kind, index = ("pick", a) if a < self.max_picks else ("place", a - self.max_picks)
        o, r, done, info = self.mdp.step(kind, index)
        out = {"cause": info.cause, "kind": info.kind, "grasp_success": info.grasp_success,
               "place_success": info.place_success, "temporary_places": info.temporary_places}
        return self._obs(o), float(r), bool(done), False, out
