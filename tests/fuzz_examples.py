"""Valid calls for the public-API fuzz (``tests/fuzz_engine.py``): strategies and declared examples.

A valid call is built per callable from, in this order:

1. :data:`EXAMPLES` -- a declared example for that callable (a function of the
   draw context returning keyword arguments), where names alone cannot say
   what a valid argument is;
2. :data:`BY_ANNOTATION` -- the parameter's annotation (``NovelObject``,
   ``HandGeometry``, ``PointCloud``, ...);
3. :data:`BY_MODULE` then :data:`BY_NAME` -- the parameter's name (``points``,
   ``normals``, ``T``, ``seed``, ``rng``, ...), module-specific first.

Values are drawn through Hypothesis (``ctx.draw``), mostly as seeds of small
numpy constructions, so a draw is always a well-formed argument (a cloud on a
cylinder with its outward normals, a rigid pose, a power-of-two grid size).
Optional parameters keep their defaults, except big counts, which
:data:`SMALL` shrinks so a valid call takes milliseconds.
"""
from __future__ import annotations

import functools
import inspect
import tempfile
from pathlib import Path
from typing import Any, Callable

import numpy as np
from hypothesis import strategies as st

from fuzz_engine import Call

VALID_TIMEOUT = 60.0     # s, a valid call slower than this needs a smaller example
MIN_TIMEOUT = 3.0        # s, the least time a mutated call gets
MAX_TIMEOUT = 30.0       # s, the most time a mutated call gets (then it is a hang)
SAMPLE_MUTATIONS = 2     # mutations per callable in the sampled run of ``make test``
SAMPLE_CALLABLES = 8     # callables per package in the sampled run (seeded; the full sweep takes all)

#: callables whose valid call takes about a second or more (training, physics, figures): left out of
#: the sample of ``make test`` (the full sweep covers them)
SLOW: frozenset[str] = frozenset({
    "pptutor.agents.deep_hsa.evaluate_on_task", "pptutor.agents.pipeline.grasp_candidates",
    "pptutor.agents.pipeline.run_bottle_to_coaster", "pptutor.envs.descriptor_actions.detect_picks",
    "pptutor.envs.effect_simulator.rest_on_floor", "pptutor.grasping.classifier.train_classifier",
    "pptutor.grasping.dataset.scene_examples", "pptutor.grasping.dataset.sense_scene",
    "pptutor.hsa.deep_training.train", "pptutor.hsa.tables.ValueTable",
    "pptutor.perception.pointnet.deterministic", "pptutor.perception.training.train_completion",
    "pptutor.perception.training.train_segmentation", "pptutor.perception.training.train_success",
    "pptutor.rl.dqn.set_deterministic", "pptutor.rl.dqn.train_dqn",
    "pptutor.tasks.descriptor_scenes.make_scene", "pptutor.tasks.descriptor_scenes.sense_objects",
    "pptutor.viz.antipodal2d.filmstrip", "pptutor.viz.antipodal2d.grasp_explorer",
    "pptutor.viz.epsilon_widget.epsilon_frame", "pptutor.viz.epsilon_widget.epsilon_widget",
    "pptutor.viz.meshcat_view.LiveViewer", "pptutor.viz.pegs_attention.plot_attention",
    "pptutor.viz.ur5_plots.plot_ik_solutions", "pptutor.viz.ur5_replay.episode_animation",
})

#: callables the fuzz does not call, with the reason
SKIP: dict[str, str] = {
    "pptutor.sim.ur5_urdf.write_urdfs": "writes the UR5 URDFs into assets/ (no arguments to check)",
    "pptutor.checks.accepts": "the declaration decorator the fuzz reads (its arguments are source text, not input)",
}


class NoExample(Exception):
    """No strategy or example gives this parameter a valid value."""


TMP = Path(tempfile.mkdtemp(prefix="pptutor-fuzz-"))


def after_callable() -> None:
    """Close the figures a callable's valid arguments opened in the worker."""
    import sys
    if "matplotlib.pyplot" in sys.modules:
        sys.modules["matplotlib.pyplot"].close("all")


def prepare_worker() -> None:
    import os
    os.environ.setdefault("MPLBACKEND", "Agg")
    os.environ["TQDM_DISABLE"] = "1"
    try:
        import torch
        torch.set_num_threads(1)
    except Exception:
        pass
    os.chdir(TMP)


# ----------------------------------------------------------------------------- the draw context
class Ctx:
    """What a strategy sees: the draw function, the attempt number and a per-call memo."""

    def __init__(self, qualname: str, draw: Callable, attempt: int):
        self.qualname, self.draw, self.attempt = qualname, draw, attempt
        self.module = qualname.rsplit(".", 1)[0]
        self.memo: dict[str, Any] = {}

    def once(self, key: str, make: Callable[[], Any]) -> Any:
        if key not in self.memo:
            self.memo[key] = make()
        return self.memo[key]

    def int(self, lo: int, hi: int) -> int:
        return self.draw(st.integers(lo, hi))

    def float(self, lo: float, hi: float) -> float:
        return self.draw(st.floats(lo, hi, allow_nan=False, allow_infinity=False))

    def rng(self) -> np.random.Generator:
        return np.random.default_rng(self.int(0, 2**16))

    # -- shared constructions (one per call, so points and normals agree) --------------------------
    def cylinder(self) -> tuple[np.ndarray, np.ndarray]:
        """Points (N, 3) on an upright cylinder's side and top (m) with outward normals."""
        def make():
            rng = np.random.default_rng(self.int(0, 2**16))
            r, h, n = 0.03, 0.12, 240
            k = n * 3 // 4
            a = rng.uniform(0, 2 * np.pi, k)
            side = np.c_[r * np.cos(a), r * np.sin(a), rng.uniform(0.0, h, k)]
            side_n = np.c_[np.cos(a), np.sin(a), np.zeros(k)]
            rr = r * np.sqrt(rng.uniform(0, 1, n - k))
            b = rng.uniform(0, 2 * np.pi, n - k)
            top = np.c_[rr * np.cos(b), rr * np.sin(b), np.full(n - k, h)]
            top_n = np.tile([0.0, 0.0, 1.0], (n - k, 1))
            return np.r_[side, top], np.r_[side_n, top_n]
        return self.once("cylinder", make)

    def pose(self, key: str = "pose") -> np.ndarray:
        def make():
            rng = np.random.default_rng(self.int(0, 2**16))
            q = rng.normal(size=4)
            q /= np.linalg.norm(q)
            from pptutor.geometry.transforms import quat_xyzw_to_matrix
            T = np.eye(4)
            T[:3, :3] = quat_xyzw_to_matrix(q)
            T[:3, 3] = rng.uniform(-0.1, 0.1, 3)
            return T
        return self.once(key, make)


# ----------------------------------------------------------------------------- shared resources
@functools.cache
def client() -> int:
    from pptutor.sim.bullet import connect_direct
    return connect_direct()


@functools.cache
def bottle():
    from pptutor.objects.categories import make_bottle
    return make_bottle(3)


@functools.cache
def polygon():
    from pptutor.objects.polygons2d import novel_polygon
    return novel_polygon(1)


def axes():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt.subplots()[1]


def axes_3d():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt.figure().add_subplot(projection="3d")


def hand():
    from pptutor.grasping.hand import HandGeometry
    return HandGeometry()


def square_2d() -> np.ndarray:
    return np.array([[0.0, 0.0], [0.04, 0.0], [0.04, 0.03], [0.0, 0.03]])


def cube_3d() -> np.ndarray:
    return np.array([[x, y, z] for x in (-0.02, 0.02) for y in (-0.03, 0.03) for z in (0.0, 0.05)])


# ----------------------------------------------------------------------------- strategies by name
V = Callable[[Ctx], Any]

BY_NAME: dict[str, V] = {
    "points": lambda c: c.cylinder()[0],
    "normals": lambda c: c.cylinder()[1],
    "cloud": lambda c: c.cylinder()[0],
    "seed": lambda c: c.int(0, 50),
    "rng": lambda c: c.rng(),
    "n": lambda c: 2,
    "m": lambda c: 4,
    "k": lambda c: 3,
    "T": lambda c: c.pose(),
    "pose": lambda c: c.pose(),
    "R": lambda c: c.pose()[:3, :3].copy(),
    "theta": lambda c: c.float(-3.0, 3.0),
    "angle": lambda c: c.float(-3.0, 3.0),
    "half_angle": lambda c: c.float(0.1, 0.5),
    "mu": lambda c: c.float(0.2, 1.0),
    "sigma": lambda c: c.float(0.05, 0.2),
    "radius": lambda c: 0.03,
    "height": lambda c: 0.1,
    "length": lambda c: 0.1,
    "size": lambda c: 0.1,
    "margin": lambda c: 0.005,
    "epsilon": lambda c: 0.1,
    "alpha": lambda c: 0.5,
    "gamma": lambda c: 0.9,
    "n_episodes": lambda c: 3,
    "n_samples": lambda c: 8,
    "n_points": lambda c: 64,
    "n_steps": lambda c: 2,
    "steps": lambda c: 2,
    "batch": lambda c: 4,
    "batch_size": lambda c: 4,
    "n_threads": lambda c: 1,
    "lr": lambda c: 0.01,
    "hand": lambda c: hand(),
    "ax": [lambda c: axes(), lambda c: axes_3d()],
    "split": lambda c: "train",
    "variant": lambda c: "standard",
    "client": lambda c: client(),
    "client_id": lambda c: client(),
    "obj": lambda c: bottle(),
    "com": lambda c: np.zeros(3),
    "xyz": lambda c: np.array([0.1, -0.2, 0.3]),
    "vertices": lambda c: cube_3d(),
    "level": lambda c: 1,
    "t": lambda c: 0,
    "path": lambda c: TMP / f"file-{c.int(0, 10**6)}.json",
    "seeds": lambda c: [0, 1],
    "name": lambda c: "value",
    "title": lambda c: "a title",
}

#: module prefix -> name -> strategy (checked before BY_NAME)
BY_MODULE: dict[str, dict[str, V]] = {
    "pptutor.geometry.polygon2d": {"vertices": lambda c: square_2d(), "com": lambda c: np.array([0.02, 0.015]),
                                   "normal": lambda c: np.array([0.0, -1.0])},
    "pptutor.grasping.grasp2d": {"obj": lambda c: polygon(), "vertices": lambda c: square_2d()},
    "pptutor.sim.world2d": {"obj": lambda c: polygon()},
}

#: annotation text -> strategy (checked first after EXAMPLES)
BY_ANNOTATION: dict[str, V] = {
    "NovelObject": lambda c: bottle(),
    "Polygon2D": lambda c: polygon(),
    "HandGeometry": lambda c: hand(),
    "np.random.Generator": lambda c: c.rng(),
    "np.random.Generator | int": lambda c: c.rng(),
}

#: declared examples: qualname -> ctx -> kwargs (required arguments and any overridden defaults)
EXAMPLES: dict[str, Callable[[Ctx], dict]] = {}

#: optional counts shrunk for a fast valid call (name -> value used when the default is bigger)
SMALL: dict[str, Any] = {
    "n_episodes": 3, "n_samples": 8, "n_steps": 2, "max_iters": 200, "n_hypotheses": 20,
    "epochs": 1, "max_steps": 50, "n_points": 64, "repeats": 2, "chunk": 5000,
}


def example(qualname: str):
    """Register a declared example: ``@example("pptutor.x.f")`` on ``def _(c): return {...}``."""
    def reg(fn):
        EXAMPLES[qualname] = fn
        return fn
    return reg


# ----------------------------------------------------------------------------- building the call
def target(qualname: str, obj: Any) -> Any:
    return obj


def signature(obj: Any) -> inspect.Signature:
    return inspect.signature(obj)


def _annotation_text(p: inspect.Parameter) -> str:
    a = p.annotation
    if a is inspect.Parameter.empty:
        return ""
    return a if isinstance(a, str) else getattr(a, "__name__", repr(a))


def _pick(ctx: Ctx, strategy) -> Any:
    """A strategy, or a list of alternatives tried one per attempt (a 2D axis, then a 3D one)."""
    if isinstance(strategy, (list, tuple)):
        return strategy[ctx.attempt % len(strategy)](ctx)
    return strategy(ctx)


def value_for(ctx: Ctx, name: str, p: inspect.Parameter) -> Any:
    ann = _annotation_text(p)
    if ann in BY_ANNOTATION:
        return _pick(ctx, BY_ANNOTATION[ann])
    for prefix in sorted(BY_MODULE, key=len, reverse=True):
        if ctx.module.startswith(prefix) and name in BY_MODULE[prefix]:
            return _pick(ctx, BY_MODULE[prefix][name])
    if name in BY_NAME:
        return _pick(ctx, BY_NAME[name])
    raise NoExample(f"parameter {name!r} ({ann or 'no annotation'}) has no strategy")


def valid_call(qualname: str, obj: Any, draw: Callable, attempt: int) -> tuple[Call, inspect.Signature]:
    ctx = Ctx(qualname, draw, attempt)
    sig = signature(obj)
    kwargs = dict(EXAMPLES[qualname](ctx)) if qualname in EXAMPLES else {}
    for name, p in sig.parameters.items():
        if p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD) or name in kwargs:
            continue
        if p.default is p.empty:
            kwargs[name] = value_for(ctx, name, p)
        elif name in SMALL and isinstance(p.default, (int, float)) and not isinstance(p.default, bool) \
                and p.default > SMALL[name]:
            kwargs[name] = SMALL[name]
        else:
            kwargs[name] = p.default
    positional = tuple(n for n, p in sig.parameters.items() if p.kind == p.POSITIONAL_ONLY)
    varargs = None
    for n, p in sig.parameters.items():
        if p.kind == p.VAR_POSITIONAL and f"*{n}" in kwargs:
            kwargs["*"] = list(kwargs.pop(f"*{n}"))
            varargs = n
    return Call(kwargs, positional, varargs), sig


#: the checks of ``pptutor.checks`` are fuzzed in the value they check only: their other arguments
#: (the name to blame, bounds, shape patterns, flags) are the library's own constants at each call site,
#: and checking those would cost every checked call in the library
CHECKED_VALUE = ("value", "obj")


def fuzzed_parameters(qualname: str, sig: inspect.Signature, call: Call) -> list[str]:
    """The parameters a mutation replaces: every named one of the signature (for the checks module,
    the checked value only: :data:`CHECKED_VALUE`)."""
    names = [n for n, p in sig.parameters.items()
             if (p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD) and n in call.kwargs) or n == call.varargs]
    if qualname.startswith("pptutor.checks."):
        names = [n for n in names if n in CHECKED_VALUE]
    return names


def fields_of(instance: Any) -> dict:
    """A dataclass (or NamedTuple) instance's fields as keyword arguments: the example of its class."""
    import dataclasses
    if dataclasses.is_dataclass(instance):
        return {f.name: getattr(instance, f.name) for f in dataclasses.fields(instance) if f.init}
    return dict(instance._asdict())


# ============================================================================= geometry
def _contact_pair(c: Ctx) -> dict:
    """Two contacts on opposite sides of a 6 cm wide object, normals outward (an antipodal grasp)."""
    return c.once("pair", lambda: {"p1": np.array([[0.03, 0.0, 0.05]]), "n1": np.array([[1.0, 0.0, 0.0]]),
                                   "p2": np.array([[-0.03, 0.001, 0.05]]), "n2": np.array([[-1.0, 0.0, 0.0]])})


example("pptutor.geometry.antipodal.is_antipodal")(lambda c: {**_contact_pair(c), "half_angle": 0.2})
example("pptutor.geometry.antipodal.contact_angles")(_contact_pair)
example("pptutor.geometry.antipodal.grasp_quality")(lambda c: {**_contact_pair(c), "half_angle": 0.2,
                                                               "sigma": 0.1})
example("pptutor.geometry.antipodal.truncated_normal_cdf")(lambda c: {"x": np.array([0.1, 0.5]), "loc": 0.2,
                                                                      "scale": 0.3})
for _f in ("pick_descriptor", "pixel_size"):
    example(f"pptutor.geometry.descriptors.{_f}")(lambda c: {"size": np.array([0.1, 0.1, 0.2]),
                                                             "shape": (12, 12)})
example("pptutor.geometry.descriptors.crop")(lambda c: {"size": np.array([0.1, 0.1, 0.2])})
example("pptutor.geometry.descriptors.project")(
    lambda c: {"size": np.array([0.1, 0.1, 0.2]), "points": c.cylinder()[0] * 0.5 - [0, 0, 0.03], "shape": (12, 12)})
example("pptutor.geometry.descriptors.pick_descriptors")(
    lambda c: {"poses": np.stack([c.pose("a"), c.pose("b")]), "shape": (12, 12)})


def _hull_face():
    from pptutor.geometry.placement import hull_faces
    return hull_faces(cube_3d())[0]


example("pptutor.geometry.placement.HullFace")(lambda c: fields_of(_hull_face()))
example("pptutor.geometry.placement.support_margin")(lambda c: {"face": _hull_face(), "com": np.array([0, 0, 0.025])})
example("pptutor.geometry.placement.face_is_stable")(lambda c: {"face": _hull_face(), "com": np.array([0, 0, 0.025])})
example("pptutor.geometry.placement.stable_placements")(lambda c: {"com": np.array([0, 0, 0.025])})


def _curvature_frame(c):
    from pptutor.geometry.pointcloud import curvature_axes
    pts, nrm = c.cylinder()
    return curvature_axes(pts, nrm, radius=0.02, query=np.arange(3))


example("pptutor.geometry.pointcloud.CurvatureFrame")(lambda c: fields_of(_curvature_frame(c)))
example("pptutor.geometry.pointcloud.orient_toward")(lambda c: {"viewpoint": np.array([0.5, 0.0, 0.5])})
example("pptutor.geometry.polygon2d.as_polygon")(lambda c: {"name": "vertices"})
example("pptutor.geometry.polygon2d.rotate_2d")(lambda c: {"vectors": square_2d(), "angle": 0.3})
example("pptutor.geometry.polygon2d.contact_on_edge")(lambda c: {"edge": 1, "t": 0.4})


def _resting_pose():
    from pptutor.geometry.polygon2d import resting_faces
    return resting_faces(square_2d(), np.array([0.02, 0.015]))[0]


example("pptutor.geometry.polygon2d.RestingPose")(lambda c: fields_of(_resting_pose()))
example("pptutor.geometry.transforms.pose_from_rotation_translation")(
    lambda c: {"R": c.pose()[:3, :3].copy(), "t": np.array([0.1, 0.2, 0.3])})
example("pptutor.geometry.transforms.quat_xyzw_to_matrix")(lambda c: {"q": np.array([0.0, 0.0, 0.38268343, 0.92387953])})
example("pptutor.geometry.transforms.pose_from_pybullet")(
    lambda c: {"position": [0.1, 0.2, 0.3], "quat_xyzw": [0.0, 0.0, 0.38268343, 0.92387953]})


# ============================================================================= objects
BY_NAME.update({
    "category": lambda c: "bottle",
    "profile": lambda c: np.array([[0.0, 0.0], [0.03, 0.0], [0.03, 0.1], [0.01, 0.12], [0.0, 0.12]]),
    "centerline": lambda c: np.array([[0.0, 0.0, 0.0], [0.02, 0.0, 0.03], [0.0, 0.0, 0.06]]),
    "extents": lambda c: np.array([0.04, 0.05, 0.06]),
    "index": lambda c: 7,
    "indices": lambda c: [3, 8],
})
BY_ANNOTATION["trimesh.Trimesh"] = lambda c: bottle().mesh.copy()
example("pptutor.objects.categories.NovelObject")(lambda c: fields_of(bottle()))
example("pptutor.objects.polygons2d.Polygon2D")(lambda c: {"vertices": square_2d() - [0.02, 0.015]})
example("pptutor.objects.profiles.ring_sectors")(lambda c: {"r_in": 0.02, "r_out": 0.03, "z0": 0.0, "z1": 0.01})
example("pptutor.objects.profiles.shrink_convex")(lambda c: {"mesh": bottle().collision_parts[0].copy(),
                                                             "margin": 0.001})

# ============================================================================= sim
@functools.cache
def ur5():
    from pptutor.sim.ur5 import UR5
    return UR5(client_id=client())


def intrinsics():
    from pptutor.sim.camera import CameraIntrinsics
    return CameraIntrinsics(width=32, height=24, fx=30.0, fy=30.0, cx=16.0, cy=12.0)


def camera():
    from pptutor.sim.camera import two_view_cameras
    return two_view_cameras(intrinsics=intrinsics())[0]


@functools.cache
def bottle_scene() -> int:
    """A pybullet client with one bottle on the floor (the table-less world of sim.camera)."""
    from pptutor.sim.bullet import connect_direct
    from pptutor.sim.tabletop import load_object
    cid = connect_direct()
    load_object(bottle(), cid)
    return cid


def depth_image():
    from pptutor.sim.camera import render
    return render(bottle_scene(), camera())


def point_cloud_object():
    from pptutor.sim.camera import PointCloud
    rng = np.random.default_rng(0)
    pts = np.r_[rng.uniform(-0.05, 0.05, (30, 3)) + [0, 0, 0.06], rng.uniform(-0.1, 0.1, (10, 3)) * [1, 1, 0]]
    return PointCloud(pts, np.r_[np.ones(30, int), np.zeros(10, int)], np.tile([0.5, 0.0, 0.5], (40, 1)))


def joints(c: Ctx) -> np.ndarray:
    return np.array([0.3, -1.2, 1.5, -1.8, -1.57, 0.2]) + c.float(-0.2, 0.2)


def reachable_pose(c: Ctx) -> np.ndarray:
    from pptutor.sim.ur5_kinematics import fk
    return fk(joints(c))


BY_ANNOTATION.update({
    "CameraIntrinsics": lambda c: intrinsics(),
    "DepthCamera": lambda c: camera(),
    "DepthImage": lambda c: depth_image(),
    "PointCloud": lambda c: point_cloud_object(),
})
BY_MODULE["pptutor.sim.ur5"] = {"q": joints, "q_ref": joints, "T": reachable_pose, "x": lambda c: joints(c),
                                "T_world": lambda c: reachable_pose(c)[None]}
example("pptutor.sim.camera.CameraIntrinsics")(lambda c: fields_of(intrinsics()))
example("pptutor.sim.camera.DepthCamera")(lambda c: fields_of(camera()))
example("pptutor.sim.camera.DepthImage")(lambda c: fields_of(depth_image()))
example("pptutor.sim.camera.PointCloud")(lambda c: fields_of(point_cloud_object()))
example("pptutor.sim.camera.render")(lambda c: {"client": bottle_scene()})
example("pptutor.sim.camera.capture")(lambda c: {"client": bottle_scene(), "cameras": [camera()]})
example("pptutor.sim.camera.depth_to_camera_points")(lambda c: {"depth": depth_image().depth.copy()})
example("pptutor.sim.camera.depth_array")(lambda c: {"depth": depth_image().depth.copy()})
example("pptutor.sim.bullet.check_body")(lambda c: {"client": bottle_scene(), "body": 0})
example("pptutor.sim.camera.add_depth_noise")(lambda c: {"depth": depth_image().depth.copy()})
example("pptutor.sim.camera.register")(lambda c: {"clouds": [point_cloud_object(), point_cloud_object()]})
example("pptutor.sim.camera.remove_table")(lambda c: {"cloud": point_cloud_object()})
example("pptutor.sim.gripper.Gripper")(lambda c: {"client_id": ur5().client, "body": ur5().body,
                                                  "finger_joints": tuple(ur5().gripper.joints)})
example("pptutor.sim.ur5_ik_batch.dh_batch")(lambda c: {"theta": joints(c)[:2].copy(), "i": 2})
example("pptutor.sim.ur5_ik_batch.ik_base")(lambda c: {"T": reachable_pose(c)[None]})
example("pptutor.sim.ur5_kinematics.dh_transform")(lambda c: {"theta": 0.3, "d": 0.1, "a": -0.4, "alpha": 1.57})
example("pptutor.sim.ur5_kinematics.ik_theta5")(lambda c: {"theta1": joints(c)[0]})


def _grasp_outcome():
    from pptutor.sim.world2d import GraspOutcome
    return GraspOutcome(rigid=True, max_shift=0.001, max_turn=0.01, contact_made=True)


def _line_grasp():
    from pptutor.grasping.grasp2d import grasp_from_line
    return grasp_from_line(polygon(), 0.0, 0.0)


example("pptutor.sim.world2d.GraspOutcome")(lambda c: fields_of(_grasp_outcome()))
BY_ANNOTATION["GripperSettings"] = lambda c: __import__("pptutor.sim.world2d", fromlist=["x"]).GripperSettings()
example("pptutor.sim.world2d.simulate_grasp")(lambda c: {"grasp": _line_grasp(), "mu": 0.5})
example("pptutor.sim.world2d.simulate_place")(
    lambda c: {"face": __import__("pptutor.geometry.polygon2d", fromlist=["x"]).hull_face_normals(polygon().vertices)[0],
               "settle_time": 0.5})


# ============================================================================= rl
def fig_a1():
    from pptutor.rl.finite_mdp import fig_a1_mdp
    return fig_a1_mdp()


def small_env():
    """A small episodic gymnasium env with Discrete spaces (Fig A.1's MDP, time in the observation)."""
    from pptutor.rl.mdp_env import FiniteMDPEnv
    return FiniteMDPEnv(fig_a1())


def small_db():
    from pptutor.rl.descriptor_qnet import ExperienceDatabase
    db = ExperienceDatabase(8, image_shape=(12, 24, 24))
    a = db.add_image(np.zeros((12, 24, 24)))
    b = db.add_image(np.ones((12, 24, 24)))
    db.add((-1, 0), (a, -1), 0.0, (b, -1), (-1, 1), False)
    db.add((b, -1), (-1, 1), 1.0, (-1, -1), (-1, -1), True)
    db.flush()
    return db


def small_qnet():
    from pptutor.rl.descriptor_qnet import DescriptorQNetwork
    return DescriptorQNetwork(n_places=2, shape=(24, 24), channels=12, conv=(4, 4))


BY_ANNOTATION.update({
    "gym.Env": lambda c: small_env(),
    "FiniteMDP": lambda c: fig_a1(),
    "DescriptorQNetwork": lambda c: small_qnet(),
    "ExperienceDatabase": lambda c: small_db(),
    "Callable[[], gym.Env]": lambda c: small_env,
})
BY_MODULE["pptutor.rl"] = {"q": lambda c: np.array([[0.0, 1.0], [2.0, 1.0], [0.5, 0.5]]),
                           "q_row": lambda c: np.array([0.0, 2.0, 1.0]),
                           "alpha": lambda c: 0.5, "epsilon": lambda c: 0.1,
                           "learners": lambda c: {"q": __import__("pptutor.rl.tabular", fromlist=["x"]).q_learning},
                           "x": lambda c: np.arange(10.0), "window": lambda c: 3}
example("pptutor.rl.descriptor_qnet.DescriptorQNetwork")(lambda c: {"n_places": 2, "conv": (4, 4)})
example("pptutor.rl.descriptor_qnet.q_values")(lambda c: {"state_image": np.zeros((12, 24, 24)), "state_place": np.zeros(2),
                                                          "action_places": np.array([0, 1])})
example("pptutor.rl.descriptor_qnet.ExperienceDatabase")(lambda c: {"max_experiences": 10})
example("pptutor.rl.descriptor_qnet.label_database")(lambda c: {"batch": 4})
example("pptutor.rl.descriptor_qnet.fit_labels")(lambda c: {"labels": np.array([0.5, 1.0]), "batch": 2,
                                                            "n_steps": 2})
example("pptutor.rl.dqn.ReplayMemory")(lambda c: {"capacity": 10, "obs_dim": 3})
example("pptutor.rl.dqn.mlp_q_network")(lambda c: {"obs_dim": 3, "n_actions": 2, "hidden": 8})
example("pptutor.rl.dqn.dqn_targets")(lambda c: {"rewards": np.array([1.0, 0.0]),
                                                 "next_q": np.array([[0.0, 1.0], [2.0, 0.5]]),
                                                 "terminal": np.array([False, True]), "gamma": 0.9})
example("pptutor.rl.dqn.linear_epsilon")(lambda c: {"start": 1.0, "end": 0.1, "over": 10})


def _dqn_result():
    from pptutor.rl.dqn import DQNResult, mlp_q_network
    return DQNResult(network=mlp_q_network(3, 2, hidden=4), returns=np.zeros(2), losses=np.zeros(2), steps=4)


example("pptutor.rl.dqn.DQNResult")(lambda c: fields_of(_dqn_result()))
example("pptutor.rl.dqn.train_dqn")(lambda c: {"n_episodes": 2, "batch": 4, "warmup": 4, "hidden": 8,
                                               "capacity": 50, "max_steps": 10})
example("pptutor.rl.finite_mdp.FiniteMDP")(lambda c: {"transitions": fig_a1().transitions.copy(),
                                                      "rewards": fig_a1().rewards.copy(), "horizon": 3})
example("pptutor.rl.finite_mdp.random_mdp")(lambda c: {"n_states": 4, "n_actions": 2, "horizon": 3})
example("pptutor.rl.history.PartialObservation")(
    lambda c: {"env": __import__("pptutor.rl.history", fromlist=["x"]).cue_memory_env(1).unwrapped
               if False else small_env(), "labels": np.zeros(small_env().observation_space.n, int)})
example("pptutor.rl.history.HistoryWrapper")(lambda c: {"k": 2})
example("pptutor.rl.studies.smooth")(lambda c: {})
example("pptutor.rl.studies.EpsilonOutcome")(lambda c: {"epsilon": 0.1, "train_return": 1.0, "greedy_return": 2.0,
                                                        "visits": np.ones(4), "curve": np.ones((2, 3)),
                                                        "greedy_returns": np.ones(2)})
example("pptutor.rl.studies.epsilon_study")(lambda c: {"epsilons": [0.1, 0.3], "n_episodes": 3, "seeds": [0]})
example("pptutor.rl.tabular.LearningResult")(lambda c: {"q": np.zeros((3, 2)), "returns": np.zeros(2),
                                                        "lengths": np.ones(2, int)})
example("pptutor.rl.tabular.greedy_return")(lambda c: {"q": np.zeros((small_env().observation_space.n, 2))})
example("pptutor.rl.tabular.n_step_sarsa")(lambda c: {"n": 2})


# ============================================================================= envs
@functools.cache
def grasp_cnn():
    from pptutor.grasping.classifier import load_checkpoint
    return load_checkpoint()[0]


@functools.cache
def sensed_scene():
    from pptutor.tasks.descriptor_scenes import make_scene
    return make_scene("bottles-isolation", 0)


def bottles_task():
    from pptutor.tasks.bottles_on_coasters import BottlesOnCoasters
    return BottlesOnCoasters()


def descriptor_image(c: Ctx) -> np.ndarray:
    return c.once("descriptor", lambda: np.random.default_rng(c.int(0, 99)).uniform(0, 1, (12, 24, 24)))


BY_ANNOTATION.update({
    "GraspCNN": lambda c: grasp_cnn(),
    "GraspCNN | None": lambda c: grasp_cnn(),
    "SensedScene": lambda c: sensed_scene(),
    "TabletopTask": lambda c: reset_task(),
})
BY_MODULE["pptutor.envs.pegs_tabular"] = {"pegs": lambda c: np.array([[3, 10]]), "disks": lambda c: np.array([[5, 20]]),
                                          "cells": lambda c: np.array([3]), "index": lambda c: np.array([3, 17])}
BY_MODULE["pptutor.envs.descriptor_actions"] = {"poses": lambda c: np.stack([c.pose("a"), c.pose("b")]),
                                                "n_places": lambda c: 3, "descriptor": descriptor_image,
                                                "state_image": descriptor_image, "place": lambda c: 1}
example("pptutor.envs.descriptor_actions.PlaceSet")(
    lambda c: fields_of(__import__("pptutor.envs.descriptor_actions", fromlist=["x"]).place_set()))


def _pick_actions(c):
    from pptutor.envs.descriptor_actions import PickActions
    return PickActions(poses=np.stack([c.pose("a")]), scores=np.array([0.7]),
                       descriptors=descriptor_image(c)[None].astype(np.float32))


example("pptutor.envs.descriptor_actions.PickActions")(lambda c: fields_of(_pick_actions(c)))
example("pptutor.envs.descriptor_actions.QInput")(
    lambda c: {"state_image": descriptor_image(c), "state_place": np.zeros(3), "action_image": np.zeros((12, 24, 24)),
               "action_place": np.eye(3)[1]})
example("pptutor.envs.descriptor_actions.descriptor_stack")(lambda c: {"poses": np.stack([c.pose("a")])})
example("pptutor.envs.descriptor_actions.detect_picks")(
    lambda c: {"points": sensed_scene().points, "normals": sensed_scene().normals, "n_samples": 20})
example("pptutor.envs.descriptor_mdp.Observation")(
    lambda c: {"state_image": descriptor_image(c), "state_place": np.zeros(3), "picks": _pick_actions(c),
               "holding": False, "t": 0})
example("pptutor.envs.descriptor_mdp.StepInfo")(lambda c: {"kind": "pick"})
example("pptutor.envs.descriptor_mdp.DescriptorMDP")(lambda c: {"name": "bottles-isolation", "n_samples": 20})
example("pptutor.envs.descriptor_mdp.DescriptorMDPEnv")(lambda c: {"n_samples": 20})
example("pptutor.envs.effect_simulator.GraspEffect")(lambda c: {"success": True, "object_index": 0, "cause": None})
example("pptutor.envs.effect_simulator.PlaceEffect")(
    lambda c: {"success": True, "reward": 1.0, "temporary_ok": True, "cause": None, "rest_pose": np.eye(4),
               "tilt_deg": 1.0, "gap": 0.001})
example("pptutor.envs.effect_simulator.placed_pose")(
    lambda c: {"T_object": c.pose("o"), "T_grasp": c.pose("g"), "T_place": c.pose("p")})
example("pptutor.envs.effect_simulator.simulate_grasp")(
    lambda c: {"T_grasp": __import__("pptutor.geometry.transforms", fromlist=["x"]).translation([0, 0, 0.3])})
example("pptutor.envs.effect_simulator.simulate_place")(
    lambda c: {"T_object": __import__("pptutor.geometry.transforms", fromlist=["x"]).translation([0, 0, 0.01]),
               "goal": True})
example("pptutor.envs.effect_simulator.rest_on_floor")(lambda c: {})
example("pptutor.envs.hsa_tasks.physics_env")(lambda c: {"cfg": {"domain": "pegs"}})
example("pptutor.hsa.pegs_grid.validate_layout")(lambda c: {"pegs": np.array([3, 10]), "disks": np.array([5, 20])})
example("pptutor.hsa.pegs_grid.as_action")(lambda c: {"action": 2, "n_actions": 8})
example("pptutor.hsa.pegs_grid.placed_mask")(lambda c: {"pegs": np.array([[3, 10]]), "disks": np.array([[3, 20]])})
example("pptutor.hsa.pegs_grid.step_batch")(lambda c: {"pegs": np.array([[3, 10]]), "disks": np.array([[5, 20]]),
                                                       "cells": np.array([5]), "m": 4})
example("pptutor.envs.sme_bottles.lying_pose")(lambda c: {"pts": c.cylinder()[0], "xy": np.array([0.1, 0.2]),
                                                          "yaw": 0.4})
example("pptutor.envs.sme_pegs.box_hits_cylinder")(
    lambda c: {"T_hand": __import__("pptutor.geometry.transforms", fromlist=["x"]).translation([0, 0, 0.1]),
               "lo": np.array([-0.01, -0.05, -0.02]), "hi": np.array([0.01, 0.05, 0.0]),
               "centre_xy": np.array([0.0, 0.02]), "radius": 0.02, "z0": 0.0, "z1": 0.1})
example("pptutor.envs.tabletop.rotation_from_vector")(lambda c: {"r": np.array([0.1, -0.2, 0.3])})
example("pptutor.envs.tabletop.move_effect_action")(lambda c: {"T_tcp": c.pose(), "close": True})
example("pptutor.envs.tabletop.action_pose")(
    lambda c: {"action": {"pose": np.array([0.1, 0.0, 0.2, 0.1, 0.2, 0.3]), "close": 1}})


# ============================================================================= hsa
def pegs_hierarchy():
    from pptutor.envs.sme_pegs import pegs_hierarchy as make
    return make(2, n_px=16)


def deep_agent():
    from pptutor.hsa.deep import DeepHSA
    return DeepHSA(pegs_hierarchy(), widths=(4, 4, 4), capacity=20, t_max=2)


def pegs_domain():
    from pptutor.envs.sme_pegs import PegsDomain
    return PegsDomain()


def grid_scene():
    from pptutor.hsa.abstraction import grid_contents
    return grid_contents(np.array([[3, 10]]), np.array([[5, 20]]), 4)


def value_table():
    from pptutor.hsa.tables import ValueTable
    return ValueTable(4, 1)


def train_settings():
    from pptutor.hsa.deep_training import TrainSettings
    return TrainSettings(episodes=2, explore=1, greedy=1, batch=2)


def trained_pegs():
    from pptutor.hsa.tabular import train_pegs_on_disks
    return train_pegs_on_disks(4, 1, n_episodes=8, batch=4) if "batch" in inspect.signature(
        train_pegs_on_disks).parameters else train_pegs_on_disks(4, 1, n_episodes=8)


BY_ANNOTATION.update({
    "Hierarchy": lambda c: pegs_hierarchy(),
    "DeepHSA": lambda c: deep_agent(),
    "GridContents": lambda c: grid_scene(),
    "ValueTable": lambda c: value_table(),
    "TrainSettings": lambda c: train_settings(),
    "PegsTrainResult": lambda c: trained_pegs(),
    "ObservationPolicy": lambda c: __import__("pptutor.hsa.exact_policy", fromlist=["x"]).two_peg_policy,
    "Level": lambda c: pegs_hierarchy().grasp[0],
})
BY_MODULE["pptutor.hsa"] = {
    "pegs": lambda c: np.array([3, 10]), "disks": lambda c: np.array([5, 20]), "focus": lambda c: np.array([0, 0, 0]),
    "domain": lambda c: pegs_domain(), "agent": lambda c: deep_agent(), "points": lambda c: c.cylinder()[0],
    "z": lambda c: np.array([0.2, 0.2, 0.2]), "d": lambda c: np.array([0.1, 0.1, 0.1]),
    "T_s": lambda c: np.eye(4), "local": lambda c: c.cylinder()[0] - [0, 0, 0.06], "n": lambda c: 2,
    "hand_image": lambda c: None, "holding": lambda c: False, "workspace": lambda c: np.array([0.4, 0.4, 0.2]),
    "precision": lambda c: 0.01,
}
example("pptutor.hsa.abstraction.morton_code")(lambda c: {"xyz": np.array([1, 2, 3]), "m": 4})
example("pptutor.hsa.pegs_grid.cell_index")(lambda c: {"xyz": np.array([1, 2, 3]), "m": 4})
example("pptutor.hsa.sense.sense_shifted")(lambda c: {"shifts": np.array([[0.0, 0.0, 0.0], [0.01, 0.0, 0.0]]), "n": 16})
example("pptutor.hsa.abstraction.refine_focus")(lambda c: {"focus": np.array([0, 0, 0]), "level": 0, "action": 3})
example("pptutor.hsa.abstraction.actions_to_cell")(lambda c: {"cell": 13})
example("pptutor.hsa.abstraction.cell_of_actions")(lambda c: {"actions": [3, 5]})
example("pptutor.hsa.abstraction.GridContents")(lambda c: fields_of(grid_scene()))
example("pptutor.hsa.abstraction.grid_contents")(lambda c: {"pegs": np.array([[3, 10]]), "disks": np.array([[5, 20]])})
example("pptutor.hsa.abstraction.observation_codes")(lambda c: {"prefix": np.array([0]), "level": 0})
example("pptutor.hsa.abstraction.octant_summaries")(lambda c: {"focus": np.array([[0, 0, 0]]), "level": 0})
_SUMMARIES = lambda c: np.random.default_rng(c.int(0, 99)).uniform(size=(2, 8, 3)) < 0.3  # noqa: E731
example("pptutor.hsa.abstraction.pack_grids")(lambda c: {"summaries": _SUMMARIES(c)})
example("pptutor.hsa.abstraction.octant_codes")(lambda c: {"summaries": _SUMMARIES(c)})
example("pptutor.hsa.abstraction.unpack_grids")(lambda c: {"code": 70000})
example("pptutor.hsa.abstraction.observe")(lambda c: {"t": 0, "level": 0})
example("pptutor.hsa.deep.monte_carlo_targets")(lambda c: {"rewards": np.array([0.0, 1.0, 0.0]), "gamma": 0.5})
example("pptutor.hsa.deep.ReplayMemory")(lambda c: {"capacity": 10, "shape": (1, 8, 8)})
example("pptutor.hsa.deep.Decision")(lambda c: {"T_e": c.pose()})
example("pptutor.hsa.deep.DeepHSA")(lambda c: {"widths": (4, 4, 4), "capacity": 20, "t_max": 2})
example("pptutor.hsa.deep_training.choose")(lambda c: {"t": 0, "epsilon": 0.1})
example("pptutor.hsa.deep_training.play_episode")(lambda c: {"epsilon": 0.1})
example("pptutor.hsa.deep_training.evaluate_policy")(lambda c: {"seeds": [0]})
example("pptutor.hsa.deep_training.repeated_failures")(lambda c: {
    "decisions": [(False, __import__("pptutor.hsa.deep", fromlist=["Decision"]).Decision(c.pose()))] * 2,
    "holding_at_end": False})
example("pptutor.hsa.deep_training.train")(lambda c: {"state_path": None, "show_progress": False})
example("pptutor.hsa.evaluation.bin_means")(lambda c: {"returns": np.arange(10.0), "edges": np.array([0, 3, 10])})
example("pptutor.hsa.evaluation.variant_curves")(lambda c: {"m": 4, "n": 1, "variant": "standard", "seeds": [0],
                                                            "n_episodes": 20, "segment": 10, "n_bins": 2})
example("pptutor.hsa.evaluation.Curves")(lambda c: fields_of(__import__(
    "pptutor.hsa.evaluation", fromlist=["x"]).variant_curves(4, 1, "standard", [0], 20, segment=10, n_bins=2)))
example("pptutor.hsa.exact_policy.policy_returns")(lambda c: {"pegs": np.array([[3, 10]]),
                                                              "disks": np.array([[5, 20]])})
example("pptutor.hsa.exact_policy.exact_policy_return")(lambda c: {"m": 2, "n": 2})
example("pptutor.hsa.exact_policy.sampled_policy_return")(lambda c: {"n_layouts": 20})
example("pptutor.hsa.exact_policy.PolicyReturn")(lambda c: {"m": 4, "n": 2, "variant": "standard", "n_layouts": 10,
                                                            "mean_return": 1.5, "n_below_optimum": 3})
example("pptutor.hsa.exact_policy.octant_flags")(lambda c: {"codes": np.array([70000, 3])})
example("pptutor.hsa.exact_policy.first_octant")(lambda c: {})
example("pptutor.hsa.exact_policy.two_peg_policy")(lambda c: {"codes": np.array([70000, 3]), "level": 0, "t": 0,
                                                              "holding": np.array([0, 0])})
example("pptutor.hsa.levels.Level")(lambda c: fields_of(pegs_hierarchy().grasp[0]))
example("pptutor.hsa.levels.rotation_level")(lambda c: {"axis": "z", "angle_range": 3.0, "n": 4})
example("pptutor.hsa.levels.choice_level")(lambda c: {"rotations": np.stack([np.eye(3), c.pose()[:3, :3]])})
example("pptutor.hsa.levels.Hierarchy")(lambda c: fields_of(pegs_hierarchy()))
example("pptutor.hsa.parameters.HSAParameters")(lambda c: fields_of(__import__(
    "pptutor.hsa.parameters", fromlist=["x"]).hsa_parameters(np.array([0.4, 0.4, 0.2]), 0.01, 2)))
example("pptutor.hsa.parameters.volume_samples")(lambda c: {"v0": 0.1, "alpha": 1e-4})
example("pptutor.hsa.parameters.rotation_samples")(lambda c: {"precision_deg": 5.0})
example("pptutor.hsa.plain_sarsa.PlainSarsaResult")(lambda c: {"returns": np.zeros(3), "q": {}})
example("pptutor.hsa.plain_sarsa.plain_sarsa")(lambda c: {"m": 4, "n": 1})
example("pptutor.hsa.qnets.PositionQNetwork")(lambda c: {"in_channels": 1, "n_px": 16, "output_shape": (2, 2, 2),
                                                         "widths": (4, 4, 4)})
example("pptutor.hsa.qnets.OrientationQNetwork")(lambda c: {"in_channels": 1, "n_px": 16, "n_outputs": 4,
                                                            "widths": (4, 4, 4)})
example("pptutor.hsa.qnets.LookaheadQNetwork")(lambda c: {"in_channels": 1, "n_px": 16, "widths": (4, 4, 4)})
example("pptutor.hsa.qnets.level_network")(lambda c: {"level": pegs_hierarchy().grasp[0], "in_channels": 1,
                                                      "n_px": 16, "widths": (4, 4, 4)})
example("pptutor.hsa.qnets.n_parameters")(lambda c: {"net": __import__("torch").nn.Linear(3, 2)})
example("pptutor.hsa.qstar.IrrelevanceReport")(lambda c: {"m": 4, "n": 1, "variant": "standard", "n_disk_layouts": 3,
                                                          "n_states": 10, "n_observations": 5, "n_conflicting": 0,
                                                          "counterexample": None})
example("pptutor.hsa.qstar.ground_q_tables")(lambda c: {"m": 4, "n": 1, "disks": np.array([5])})
example("pptutor.hsa.qstar.q_star")(lambda c: {"m": 4, "n": 1, "pegs": np.array([3]), "disks": np.array([5]),
                                               "t": 0, "level": 1})
example("pptutor.hsa.qstar.peg_layouts")(lambda c: {"m": 4, "n": 1})
example("pptutor.hsa.qstar.check_q_irrelevance")(lambda c: {"max_disk_layouts": 2})
example("pptutor.hsa.qstar.decode_key")(lambda c: {"key": 12345, "m": 4, "n": 1})
example("pptutor.hsa.sampling.Candidate")(lambda c: {"T_e": c.pose(), "p": 0.5, "actions": [1],
                                                     "inputs": [np.zeros((1, 8, 8))], "values": [0.5]})
example("pptutor.hsa.sampling.eq53_factor")(lambda c: {"q": np.array([0.2, 0.5, 1.2])})
example("pptutor.hsa.sampling.top_n")(lambda c: {"n": 2})
example("pptutor.hsa.sampling.n_trial")(lambda c: {"n": 2})
example("pptutor.hsa.sampling.shifted_level")(lambda c: {"level": pegs_hierarchy().grasp[0]})
example("pptutor.hsa.sense.project")(lambda c: {"n": 16})
example("pptutor.hsa.sense.sense_fast")(lambda c: {"n": 16})
example("pptutor.hsa.sense.sense")(lambda c: {"n": 16})
example("pptutor.hsa.sense.pixel_of")(lambda c: {"local_xy": np.array([[0.01, -0.02]]), "n": 16})
example("pptutor.hsa.tables.optimistic_values")(lambda c: {"t_max": 4})
example("pptutor.hsa.tables.ValueTable")(lambda c: {"m": 4, "n": 1})
example("pptutor.hsa.tabular.PegsTrainResult")(lambda c: fields_of(trained_pegs()))
example("pptutor.hsa.tabular.run_episodes")(lambda c: {"batch": 4, "learner": "sarsa", "alpha": 0.5})
example("pptutor.hsa.tabular.train_pegs_on_disks")(lambda c: {"m": 4, "n": 1, "n_episodes": 8})
example("pptutor.hsa.tabular.evaluate_greedy")(lambda c: {"n_episodes": 4})
example("pptutor.hsa.evaluation.action_selection_seconds")(lambda c: {"m": 4, "variant": "standard", "n": 1,
                                                                      "repeats": 2})
example("pptutor.hsa.exact_policy.n_initial_layouts")(lambda c: {"m": 4, "n": 2})
example("pptutor.hsa.exact_policy.initial_layouts")(lambda c: {"m": 2, "n": 2})


# ============================================================================= grasping
def cylinder_arrays(seed: int = 0):
    c = Ctx("fixed", lambda s: seed if "integers" in repr(s) else 0.0, 0)
    c.int = lambda lo, hi: seed  # type: ignore[method-assign]
    return c.cylinder()


@functools.cache
def candidates():
    from pptutor.grasping.sampler import sample_grasps
    pts, nrm = cylinder_arrays()
    return sample_grasps(pts, nrm, np.random.default_rng(0), n_samples=12, table_z=None)


def grasp_poses(c: Ctx) -> np.ndarray:
    return candidates().poses[:3].copy()


@functools.cache
def grasp_scene():
    from pptutor.grasping.dataset import sense_scene
    return sense_scene([bottle()], 0, surface_points_per_object=500)


@functools.cache
def grasp_examples():
    from pptutor.grasping.dataset import scene_examples
    return scene_examples([bottle()], 0, n_samples=6)[1]


def grasps_2d():
    from pptutor.grasping.grasp2d import sample_grasps_2d
    return sample_grasps_2d(polygon(), 3, np.random.default_rng(0))


BY_ANNOTATION.update({
    "GraspCandidates": lambda c: candidates(),
    "list[NovelObject]": lambda c: [bottle()],
    "list[Grasp2D]": lambda c: grasps_2d(),
    "list[GraspExamples]": lambda c: [grasp_examples(), grasp_examples()],
    "TrainConfig | None": lambda c: __import__("pptutor.grasping.classifier", fromlist=["x"]).TrainConfig(epochs=1),
})
BY_MODULE["pptutor.grasping"] = {"poses": grasp_poses, "surface_points": lambda c: c.cylinder()[0],
                                 "surface_normals": lambda c: c.cylinder()[1],
                                 "local_points": lambda c: c.cylinder()[0] - [0, 0, 0.06],
                                 "local": lambda c: c.cylinder()[0] - [0, 0, 0.2],
                                 "descriptors": lambda c: grasp_examples().descriptors[:4].copy(),
                                 "labels": lambda c: np.array([True, False, True, True]),
                                 "predictions": lambda c: np.array([True, True, False, True]),
                                 "model": lambda c: grasp_cnn(), "p1": lambda c: np.array([0.02, 0.0]),
                                 "p2": lambda c: np.array([-0.02, 0.0])}
example("pptutor.grasping.classifier.save_checkpoint")(lambda c: {"path": TMP / "cnn.pt", "meta": {"seed": 0}})
example("pptutor.grasping.dataset.GraspScene")(lambda c: fields_of(grasp_scene()))
example("pptutor.grasping.dataset.GraspExamples")(lambda c: fields_of(grasp_examples()))
example("pptutor.grasping.dataset.sense_scene")(lambda c: {"surface_points_per_object": 500})
example("pptutor.grasping.dataset.scene_examples")(lambda c: {"n_samples": 6})
example("pptutor.grasping.detector.describe_candidates")(lambda c: {})


def _detection():
    from pptutor.grasping.detector import detect_grasps
    pts, nrm = cylinder_arrays()
    return detect_grasps(pts, nrm, grasp_cnn(), 0, n_samples=8, table_z=None)


example("pptutor.grasping.detector.Detection")(lambda c: fields_of(_detection()))
example("pptutor.grasping.detector.detect_grasps")(lambda c: {"n_samples": 8})
example("pptutor.grasping.detector.detect_grasps_in_cloud")(
    lambda c: {"cloud": grasp_scene_cloud(), "model": grasp_cnn(), "n_samples": 8})


def grasp_scene_cloud():
    from pptutor.sim.camera import PointCloud
    s = grasp_scene()
    return PointCloud(s.points, s.object_ids, s.viewpoints)


example("pptutor.grasping.grasp2d.Grasp2D")(lambda c: fields_of(grasps_2d()[0]))
example("pptutor.grasping.grasp2d.grasp_on_edges")(lambda c: {"contact1": (0, 0.5), "contact2": (2, 0.5)})
example("pptutor.grasping.grasp2d.grasp_from_line")(lambda c: {"s": 0.01, "angle": 0.1})
example("pptutor.grasping.hand.in_box")(lambda c: {"lower": np.array([-0.01, -0.01, -0.01]),
                                                   "upper": np.array([0.01, 0.02, 0.03])})
example("pptutor.grasping.hand.hand_frame")(lambda c: {"position": np.array([0.1, 0.0, 0.1]),
                                                       "approach": np.array([0.0, 0.0, -1.0]),
                                                       "up": np.array([1.0, 0.0, 0.0])})
example("pptutor.grasping.sampler.GraspCandidates")(lambda c: fields_of(candidates()))
example("pptutor.grasping.sampler.sample_grasps")(lambda c: {"table_z": None})


# ============================================================================= planning
def object_cloud():
    from pptutor.planning.object_cloud import ObjectCloud
    pts, nrm = cylinder_arrays()
    return ObjectCloud(pts, nrm)


def block_cloud():
    """A 4 x 4 x 12 cm block standing on the table, as a full-view cloud (points, normals)."""
    from pptutor.objects.sampling import full_view_cloud
    from pptutor.objects.categories import make_object
    return full_view_cloud(make_object("block", 0), None, 300, 0)


def is_free(q) -> bool:
    """A toy collision check: free outside the unit ball around (2, 2)."""
    q = np.asarray(q, float)
    return bool(np.linalg.norm(q[:2] - 2.0) > 1.0)


@functools.cache
def planning_world():
    from pptutor.planning.arm_planner import PlanningWorld
    return PlanningWorld()


def regrasp_block():
    from pptutor.planning.regrasp_example import Block
    return Block()


def _search_graph():
    from pptutor.planning.regrasp_graph import GOAL, START, TEMPORARY
    F = np.array([[1, 0, 0], [1, 1, 0], [0, 1, 1]], bool)
    return {"feasible": F, "kinds": np.array([START, TEMPORARY, GOAL]), "grasp_costs": np.ones(3),
            "place_costs": np.array([0.0, 1.0, 1.0])}


def all_reachable(poses, kind=None, *args, **kwargs):
    return np.ones(len(poses), dtype=bool)


def regrasp_goal():
    from pptutor.planning.regrasp_planner import Goal
    from pptutor.geometry.transforms import translation
    return Goal(0, translation([0.0, 0.3, 0.0]))


BY_ANNOTATION.update({
    "ObjectCloud": lambda c: object_cloud(),
    "list[ObjectCloud]": lambda c: [object_cloud()],
    "IsFree": lambda c: is_free,
    "PlanningWorld": lambda c: planning_world(),
    "Block": lambda c: regrasp_block(),
    "list[Goal]": lambda c: [regrasp_goal()],
    "RegraspCost": lambda c: __import__("pptutor.planning.costs", fromlist=["x"]).StepCost(),
})
BY_MODULE["pptutor.planning.motion"] = {
    "q0": lambda c: np.zeros(2), "q1": lambda c: np.array([0.5, 0.3]), "q_near": lambda c: np.zeros(2),
    "q_target": lambda c: np.array([0.5, 0.3]), "q_start": lambda c: np.zeros(2),
    "q_goal": lambda c: np.array([3.5, 3.5]), "lower": lambda c: np.array([-1.0, -1.0]),
    "upper": lambda c: np.array([5.0, 5.0]), "path": lambda c: np.array([[0.0, 0.0], [0.5, 0.2], [1.0, 0.0]]),
    "step": lambda c: 0.3, "nodes": lambda c: [np.zeros(2)], "parents": lambda c: [-1],
    "v_max": lambda c: np.array([1.0, 1.0]), "a_max": lambda c: np.array([2.0, 2.0]), "dt": lambda c: 0.05}
BY_MODULE["pptutor.planning.regrasp_example"] = {
    "face": lambda c: "+x", "normal": lambda c: np.array([0.0, 0.0, -1.0]),
    "grasp": lambda c: __import__("pptutor.planning.regrasp_example", fromlist=["x"]).block_grasps()[0],
    "placement": lambda c: __import__("pptutor.planning.regrasp_example", fromlist=["x"]).fig22_placements()[0],
    "grasps": lambda c: __import__("pptutor.planning.regrasp_example", fromlist=["x"]).block_grasps(),
    "placements": lambda c: __import__("pptutor.planning.regrasp_example", fromlist=["x"]).fig22_placements(),
    "table": lambda c: _fig22_table(), "start": lambda c: 0, "goal": lambda c: 1,
    "plan": lambda c: [(0, 1)], "grasp_prob": lambda c: np.full(len(_fig22_table()), 0.9),
    "place_prob": lambda c: np.full(_fig22_table().shape[1], 0.8)}


def _fig22_table():
    from pptutor.planning import regrasp_example as rx
    return rx.feasibility_table(rx.Block(), rx.block_grasps(), rx.fig22_placements())


BY_MODULE["pptutor.planning.search"] = {k: (lambda c, k=k: _search_graph()[k]) for k in _search_graph()}
BY_MODULE["pptutor.planning.search"]["steps"] = lambda c: [(1, 1), (2, 2)]
BY_MODULE["pptutor.planning"] = {"poses": lambda c: grasp_poses(c), "points": lambda c: c.cylinder()[0],
                                 "normals": lambda c: c.cylinder()[1], "X": lambda c: np.eye(4),
                                 "checker": lambda c: all_reachable, "obj": lambda c: object_cloud(),
                                 "position_xy": lambda c: np.array([0.0, -0.3]),
                                 "normal": lambda c: np.array([0.0, 0.0, -1.0])}
example("pptutor.planning.arrangement.bottle_goals")(
    lambda c: {"bottle": object_cloud(), "index": 0, "coaster_tops": np.array([[0.0, 0.3, 0.01]])})
example("pptutor.planning.arrangement.HeightMapPacker")(lambda c: {"box_pose": np.eye(4), "inner_size": (0.3, 0.2)})
example("pptutor.planning.costs.make_cost")(lambda c: {"name": "step"})
example("pptutor.planning.uncertainty_costs.make_any_cost")(lambda c: {"name": "step"})
example("pptutor.planning.motion.BoxWorld")(lambda c: {"lower": np.array([[1.5, 1.5]]), "upper": np.array([[2.5, 2.5]])})
example("pptutor.planning.motion.rrt_extend")(lambda c: {"q_target": np.array([0.5, 0.3])})
example("pptutor.planning.motion.rrt_connect")(lambda c: {"max_iters": 300})
example("pptutor.planning.motion.plan")(lambda c: {"max_iters": 300, "shortcut_iters": 5})
example("pptutor.planning.motion.shortcut")(lambda c: {"iters": 5})


def _grasp_motion():
    from pptutor.planning.pick_place import GraspMotion
    return GraspMotion(tcp=reachable_pose(Ctx("x", lambda s: 0.0, 0)), to_pre=np.zeros((2, 6)))


example("pptutor.planning.pick_place.GraspMotion")(lambda c: {"tcp": reachable_pose(c), "to_pre": np.zeros((2, 6))})
example("pptutor.planning.pick_place.PlaceMotion")(lambda c: {"tcp": reachable_pose(c), "transfer": np.zeros((2, 6))})
example("pptutor.planning.pick_place.plan_grasp_motion")(
    lambda c: {"T_grasp": __import__("pptutor.geometry.transforms", fromlist=["x"]).translation([0.0, 0.0, 0.3])
               @ __import__("pptutor.geometry.transforms", fromlist=["x"]).rotation_about_x(np.pi),
               "q_start": planning_world().q_home.copy() if hasattr(planning_world(), "q_home") else
               np.array([np.pi, -1.9, 1.9, -1.5708, -1.5708, 0.0])})
example("pptutor.planning.reachability.hull_body")(lambda c: {"p": __import__("pptutor.sim.bullet", fromlist=["x"])
                                                              .import_pybullet(), "client": client()})
example("pptutor.planning.regrasp_example.Grasp")(lambda c: {"closing_axis": "x", "palm_face": "+z"})
example("pptutor.planning.regrasp_example.Placement")(lambda c: {"name": "upright", "down_face": "-z"})
example("pptutor.planning.regrasp_example.table_text")(lambda c: {"grasp_names": [f"G{i}" for i in range(
    len(_fig22_table()))], "place_names": [f"P{i}" for i in range(_fig22_table().shape[1])]})
example("pptutor.planning.regrasp_example.effector_actions")(lambda c: {"start": 0})
example("pptutor.planning.regrasp_planner.Goal")(lambda c: fields_of(regrasp_goal()))


def _small_planner_settings():
    from pptutor.planning.regrasp_planner import PlannerSettings
    return PlannerSettings(n_iterations=1, n_grasps=8, n_temporary=1, max_points=100)


example("pptutor.planning.regrasp_planner.plan_regrasp")(lambda c: {"settings": _small_planner_settings()})
example("pptutor.planning.regrasp_planner.plan_scene")(lambda c: {"settings": _small_planner_settings()})
example("pptutor.planning.regrasp_samplers.GraspSamples")(
    lambda c: {"poses": grasp_poses(c), "contacts": np.array([[0, 1], [2, 3], [4, 5]])})
example("pptutor.planning.regrasp_samplers.PlaceSamples")(
    lambda c: {"transforms": np.stack([np.eye(4)]), "support": ((0, 1, 2),)})
example("pptutor.planning.regrasp_samplers.grasp_pose")(
    lambda c: {"p_left": np.array([-0.03, 0.0, 0.05]), "p_right": np.array([0.03, 0.0, 0.05]), "angle": 0.3,
               "offset": 0.0})
example("pptutor.planning.regrasp_samplers.SupportFace")(
    lambda c: {"normal": np.array([0.0, 0.0, -1.0]), "vertices": (0, 1, 2), "margin": 0.01})
example("pptutor.planning.regrasp_samplers.place_on_face")(lambda c: {"yaw": 0.2})
example("pptutor.planning.regrasp_samplers.sample_temporary_places")(lambda c: {"n_samples": 2})
example("pptutor.planning.regrasp_samplers.sample_grasps")(lambda c: {"n_samples": 4})
example("pptutor.planning.regrasp_samplers.support_faces")(lambda c: {})


# ============================================================================= tasks and agents
@functools.cache
def reset_task():
    """A BottlesOnCoasters task after ``reset(0)`` (one bottle, one coaster, the UR5 at home)."""
    task = bottles_task()
    task.reset(0)
    return task


@functools.cache
def pipeline_state():
    """(task, cloud, segments, estimates, candidates) of chapter 06's pipeline on ``reset_task()``."""
    from pptutor.agents import pipeline as pl
    task = reset_task()
    cloud = pl.sense(task)
    segments = pl.segment(cloud, task)
    est = pl.estimate(segments)
    cands = pl.grasp_candidates(est)
    return task, cloud, segments, est, cands


def event():
    from pptutor.tasks.outcome import Event
    return Event(t=0, kind="grasp", success=True)


def outcome():
    from pptutor.tasks.outcome import judge_events
    return judge_events([event()], 0, False, 4)


def scenario():
    from pptutor.tasks.descriptor_scenes import scenario as make
    return make("bottles-isolation")


BY_ANNOTATION.update({
    "Scenario": lambda c: scenario(),
    "list[Event]": lambda c: [event()],
    "list[Outcome]": lambda c: [outcome(), outcome()],
    "Estimates": lambda c: pipeline_state()[3],
    "Candidates": lambda c: pipeline_state()[4],
    "dict[str, Segment]": lambda c: pipeline_state()[2],
    "BottleEstimate": lambda c: pipeline_state()[3].mover,
    "PlaceSet": lambda c: __import__("pptutor.envs.descriptor_actions", fromlist=["x"]).place_set(),
    "gym.Space": lambda c: __import__("gymnasium").spaces.Discrete(3),
    "DescriptorMDP": lambda c: __import__("pptutor.envs.descriptor_mdp", fromlist=["x"]).DescriptorMDP(
        "bottles-isolation", n_samples=20),
})
BY_NAME.update({"task": lambda c: reset_task(), "obs": lambda c: reset_task().observe(),
                "spec": lambda c: scenario()})
BY_MODULE["pptutor.tasks.descriptor_scenes"] = {"name": lambda c: "bottles-isolation"}
example("pptutor.tasks.base.sample_spots")(lambda c: {"separations": [0.1, 0.12]})
example("pptutor.tasks.base.resting_pose")(lambda c: {"xy": np.array([0.1, 0.0]), "R": c.pose()})
example("pptutor.tasks.base.SceneObject")(lambda c: {"name": "bottle_0", "role": "mover", "pose": np.eye(4)})
example("pptutor.tasks.base.object_seed")(lambda c: {"split": "train", "episode_seed": 3, "k": 0,
                                                                    "per_episode": 2})
example("pptutor.tasks.base.random_movers")(lambda c: {"rng": np.random.default_rng(0), "split": "train",
                                                      "episode_seed": 3, "spots": [[0.4, 0.1], [0.5, -0.1]],
                                                      "categories": ("block", "bottle")})
example("pptutor.tasks.controller.ArmController")(lambda c: {})
example("pptutor.tasks.descriptor_scenes.Scenario")(lambda c: fields_of(scenario()))
example("pptutor.tasks.descriptor_scenes.SensedScene")(lambda c: fields_of(sensed_scene()))
example("pptutor.tasks.descriptor_scenes.sense_objects")(
    lambda c: {"objects": [bottle()], "poses": np.stack([__import__("pptutor.geometry.transforms", fromlist=["x"])
                                                         .translation([0.0, 0.0, 0.0])])})
example("pptutor.tasks.descriptor_scenes.ground_truth_scene")(
    lambda c: {"name": "bottles-isolation", "objects": sensed_scene().objects, "poses": sensed_scene().poses,
               "points": sensed_scene().points, "viewpoints": sensed_scene().viewpoints,
               "object_index": sensed_scene().object_index})
example("pptutor.tasks.execution.Executor")(lambda c: {"world": reset_task().world, "robot": reset_task().robot})
example("pptutor.tasks.known_shapes.body_pose")(lambda c: {"body": reset_task().movers[0]})
example("pptutor.tasks.outcome.Event")(lambda c: fields_of(event()))
example("pptutor.tasks.outcome.judge_events")(lambda c: {"objects_placed": 0, "goal_reached": False, "t_max": 4})
example("pptutor.tasks.pegs_on_disks.cylinder_object")(lambda c: {"category": "peg", "radius": 0.02, "height": 0.1,
                                                                  "density": 500.0})

example("pptutor.agents.base.run_episode")(lambda c: {"agent": __import__("pptutor.agents.base", fromlist=["x"])
                                                      .RandomAgent(small_env().action_space)})
example("pptutor.agents.deep_hsa.reachable")(lambda c: {"poses": np.stack([
    __import__("pptutor.geometry.transforms", fromlist=["x"]).translation([0.0, 0.0, 0.2]) @
    __import__("pptutor.geometry.transforms", fromlist=["x"]).rotation_about_x(np.pi)])})
example("pptutor.agents.deep_hsa.DeepHSAAgent")(lambda c: {"policy": deep_agent()})
example("pptutor.agents.deep_hsa.evaluate_on_task")(lambda c: {"policy": deep_agent(), "cfg": {"domain": "pegs"},
                                                               "seeds": [0]})
example("pptutor.agents.descriptor_baselines.UniformAgent")(lambda c: {"n_places": 4})


def _cylinder():
    from pptutor.perception.cylinder_fit import fit_cylinder
    pts, nrm = cylinder_arrays()
    return fit_cylinder(pts, nrm, np.random.default_rng(0), n_hypotheses=20)


BY_ANNOTATION["Cylinder"] = lambda c: _cylinder()
example("pptutor.agents.descriptor_baselines.primitive_grasp")(lambda c: {"poses": grasp_poses(c),
                                                                          "up": np.array([0.0, 0.0, 1.0])})
example("pptutor.agents.descriptor_baselines.primitive_place")(lambda c: {"grasp_pose": grasp_poses(c)[0],
                                                                          "up": np.array([0.0, 0.0, 1.0])})
example("pptutor.agents.descriptor_sarsa.epsilon_schedule")(lambda c: {"round_index": 2, "n_rounds": 10})
example("pptutor.agents.descriptor_sarsa.DescriptorSarsaAgent")(lambda c: {"net": small_qnet()})
example("pptutor.agents.descriptor_sarsa.RoundRecord")(
    lambda c: {"round": 0, "epsilon": 1.0, "episodes": 3, "mean_reward": 0.5, "place_success": 0.5,
               "grasp_success": 0.5, "temporary_places": 0.0, "experiences": 6, "loss_first": 1.0,
               "loss_last": 0.5, "seconds": 1.0})
example("pptutor.agents.descriptor_sarsa.save_agent")(lambda c: {"path": TMP / "agent.pt", "net": small_qnet(),
                                                                 "meta": {"seed": 0}})


def _saved_agent():
    from pptutor.agents.descriptor_sarsa import save_agent
    path = TMP / "saved-agent.pt"
    if not path.exists():
        save_agent(path, small_qnet(), {"seed": 0})
    return path


example("pptutor.agents.descriptor_sarsa.load_agent")(lambda c: {"path": _saved_agent()})
example("pptutor.agents.pipeline.Candidates")(lambda c: {"poses": grasp_poses(c)})
example("pptutor.agents.pipeline.plan")(lambda c: {})
example("pptutor.agents.pipeline.EpisodeResult")(lambda c: {"seed": 0, "start": "upright"})
example("pptutor.agents.pipeline.timed")(lambda c: {"timings": {}, "stage": "sense"})
example("pptutor.agents.pipeline.execute")(lambda c: {"the_plan": __import__("pptutor.agents.pipeline", fromlist=["x"])
                                                      .plan(*pipeline_state()[::3][:1], pipeline_state()[3],
                                                            pipeline_state()[4], np.random.default_rng(0))})
example("pptutor.agents.primitive_grasps.antipodal_filter")(lambda c: {"poses": grasp_poses(c)})
example("pptutor.agents.primitive_grasps.task_filter")(lambda c: {"poses": pipeline_state()[4].poses[:4].copy()})
example("pptutor.agents.primitive_grasps.rank_bottle_grasps")(
    lambda c: {"poses": pipeline_state()[4].poses[:4].copy(), "robot_base_xy": np.array([-0.45, 0.0])})
example("pptutor.agents.primitive_grasps.place_poses")(
    lambda c: {"T_grasp": pipeline_state()[4].poses[0].copy(), "object_pose": pipeline_state()[3].mover.pose.copy(),
               "goal_point": np.array([0.1, 0.1, 0.01])})
example("pptutor.agents.primitive_grasps.gpd_grasps")(lambda c: {"n_samples": 10})
example("pptutor.agents.scripted.Recipe")(lambda c: {"movers": ("bottle",), "target": "coaster"})
example("pptutor.agents.regrasp_agent.RegraspAgent")(lambda c: {"cost": __import__(
    "pptutor.planning.costs", fromlist=["x"]).StepCost()})


# ============================================================================= perception
def seg_net():
    from pptutor.perception.instance_segmentation import SegmentationNet
    return SegmentationNet(k_slots=4, width=8, k_neighbours=4)


def comp_net():
    from pptutor.perception.completion import CompletionNet
    return CompletionNet(n_out=64, width=8, feature=16, hidden=16)


def success_net():
    from pptutor.perception.success_prediction import SuccessNet
    return SuccessNet(width=8)


def two_object_cloud():
    """A PointCloud of two boxes on a table plane (ids 1 and 2; table id 0)."""
    from pptutor.sim.camera import PointCloud
    rng = np.random.default_rng(0)
    a = rng.uniform([-0.05, -0.05, 0.01], [0.0, 0.0, 0.08], (60, 3))
    b = rng.uniform([0.05, 0.05, 0.01], [0.1, 0.1, 0.06], (60, 3))
    t = rng.uniform([-0.2, -0.2, 0.0], [0.2, 0.2, 0.0], (30, 3))
    ids = np.r_[np.full(60, 1), np.full(60, 2), np.zeros(30, int)]
    return PointCloud(np.r_[a, b, t], ids, np.tile([0.5, 0.0, 0.6], (150, 1)))


def seg_result():
    from pptutor.perception.instance_segmentation import segment_cloud
    return segment_cloud(seg_net(), two_object_cloud().points[:120], np.random.default_rng(0), n_points=64,
                         min_points=1, score_threshold=0.0)


def _torch(c, shape):
    import torch
    return torch.as_tensor(np.random.default_rng(c.int(0, 99)).uniform(-0.1, 0.1, shape), dtype=torch.float32)


BY_ANNOTATION.update({
    "SegmentationNet": lambda c: seg_net(),
    "CompletionNet": lambda c: comp_net(),
    "SuccessNet": lambda c: success_net(),
    "nn.Module": lambda c: success_net(),
})
BY_MODULE["pptutor.perception"] = {
    "u_bar": lambda c: np.linspace(0.1, 0.9, len(c.cylinder()[0])), "partial": lambda c: c.cylinder()[0],
    "offset": lambda c: np.array([0.01, -0.02, 0.0]), "surface": lambda c: c.cylinder()[0][::2].copy(),
    "poses": grasp_poses, "transforms": lambda c: np.stack([np.eye(4)]),
    "descriptors": lambda c: np.random.default_rng(0).uniform(-0.05, 0.05, (4, 16, 3)).astype(np.float32),
    "labels": lambda c: np.array([0, 1, 0, 1]), "centroids": lambda c: np.array([[0.0, 0, 0], [0.1, 0, 0], [0.5, 0, 0]]),
    "centre": lambda c: np.zeros(3), "axis": lambda c: np.array([0.0, 0.0, 1.0]), "x": lambda c: c.cylinder()[0][None],
    "obs": lambda c: reset_task().observe(), "cloud": lambda c: two_object_cloud(), "mode": lambda c: "no-completion",
}
example("pptutor.perception.completion.within_beta")(lambda c: {})
example("pptutor.perception.completion.complete")(lambda c: {"segments": [c.cylinder()[0]]})
example("pptutor.perception.completion.reliability")(lambda c: {"predicted": np.linspace(0, 1, 20),
                                                                "observed": np.arange(20) % 2 == 0, "n_bins": 4})
example("pptutor.perception.completion.CompletionNet")(lambda c: {"n_out": 64, "width": 8, "feature": 16,
                                                                  "hidden": 16})
example("pptutor.perception.cylinder_fit.Cylinder")(lambda c: fields_of(_cylinder()))
example("pptutor.perception.cylinder_fit.cylinder_residuals")(lambda c: {"radius": 0.03})
example("pptutor.perception.cylinder_fit.kmeans")(lambda c: {"k": 2})
example("pptutor.perception.cylinder_fit.fit_cylinder")(lambda c: {"n_hypotheses": 20})
example("pptutor.perception.instance_segmentation.SegmentationNet")(lambda c: {"k_slots": 4, "width": 8,
                                                                               "k_neighbours": 4})
example("pptutor.perception.instance_segmentation.instance_boxes")(
    lambda c: {"points_n": c.cylinder()[0][:4], "labels": np.array([0, 1, 0, 1]), "n_objects": 2})


def _seg_out(c):
    import torch
    net = seg_net()
    x = torch.as_tensor(two_object_cloud().points[None, :64], dtype=torch.float32)
    with torch.no_grad():
        return net(x)


example("pptutor.perception.instance_segmentation.match_slots")(
    lambda c: {"pmask": _seg_out(c)[0][0], "boxes": _seg_out(c)[1][0],
               "labels": np.r_[np.zeros(32, int), np.ones(32, int)],
               "gt_boxes": __import__("pptutor.perception.instance_segmentation", fromlist=["x"]).instance_boxes(
                   two_object_cloud().points[:64], np.r_[np.zeros(32, int), np.ones(32, int)], 2)})
example("pptutor.perception.instance_segmentation.segmentation_loss")(
    lambda c: {"out": _seg_out(c), "labels_batch": [np.r_[np.zeros(32, int), np.ones(32, int)]],
               "points_batch": two_object_cloud().points[None, :64].copy()})
example("pptutor.perception.instance_segmentation.SegmentationResult")(lambda c: fields_of(seg_result()))
example("pptutor.perception.instance_segmentation.segment_cloud")(
    lambda c: {"points": two_object_cloud().points[:120].copy(), "n_points": 64, "min_points": 1})
example("pptutor.perception.instance_segmentation.segmentation_accuracy")(
    lambda c: {"pred": np.array([0, 0, 1, 1, -1]), "truth": np.array([0, 0, 1, 1, 1])})
example("pptutor.perception.learned_models.model_path")(lambda c: {"kind": "segmentation"})
example("pptutor.perception.learned_models.load_model")(lambda c: {"kind": "grasp_success"})
example("pptutor.perception.pointnet.SharedMLP")(lambda c: {"sizes": (3, 8, 4)})
example("pptutor.perception.pointnet.max_pool")(lambda c: {"x": _torch(c, (2, 5, 3))})
example("pptutor.perception.pointnet.nearest_distances")(lambda c: {"a": _torch(c, (1, 5, 3)), "b": _torch(c, (1, 4, 3))})
example("pptutor.perception.pointnet.chamfer")(lambda c: {"a": _torch(c, (1, 5, 3)), "b": _torch(c, (1, 4, 3))})
example("pptutor.perception.pointnet.chamfer_np")(lambda c: {"a": c.cylinder()[0][:20], "b": c.cylinder()[0][20:40]})
example("pptutor.perception.pointnet.save_checkpoint")(lambda c: {"model": success_net(), "path": TMP / "succ.pt",
                                                                  "settings": {"width": 8}})


def _saved_success():
    from pptutor.perception.pointnet import save_checkpoint
    path = TMP / "saved-success.pt"
    if not path.exists():
        save_checkpoint(success_net(), path, {"width": 8})
    return path


example("pptutor.perception.pointnet.load_checkpoint")(
    lambda c: {"path": _saved_success(), "build": __import__("pptutor.perception.success_prediction",
                                                             fromlist=["x"]).SuccessNet})
example("pptutor.perception.primitives.BottleEstimate")(lambda c: fields_of(pipeline_state()[3].mover))
example("pptutor.perception.primitives.CoasterEstimate")(lambda c: fields_of(pipeline_state()[3].target))
example("pptutor.perception.primitives.concentric_circle_fit")(
    lambda c: {"uv": c.cylinder()[0][:, :2].copy(), "labels": (c.cylinder()[0][:, 2] > 0.06).astype(int)})
example("pptutor.perception.primitives.BoxEstimate")(lambda c: {"pose": np.eye(4), "extents": np.array([0.04, 0.04, 0.1])})


def _perception():
    from pptutor.perception.scene_perception import perceive_scene
    return perceive_scene(two_object_cloud(), "no-completion", np.random.default_rng(0))


example("pptutor.perception.scene_perception.PerceivedObject")(lambda c: fields_of(_perception().objects[0]))
example("pptutor.perception.scene_perception.ScenePerception")(lambda c: fields_of(_perception()))
example("pptutor.perception.segmentation.Segment")(
    lambda c: {"object_id": 1, "category": "bottle", "points": c.cylinder()[0], "viewpoints": c.cylinder()[0] + 1.0})
example("pptutor.perception.segmentation.ground_truth_segments")(lambda c: {"categories": {1: "bottle", 2: "block"}})
example("pptutor.perception.segmentation.segments_from_observation")(
    lambda c: {"cloud": __import__("pptutor.perception.sensing", fromlist=["x"]).cloud_from_observation(
        reset_task().observe()), "categories": ("bottle", "coaster")})
example("pptutor.perception.success_prediction.predict")(lambda c: {})
example("pptutor.perception.success_prediction.predict_places")(lambda c: {})
example("pptutor.perception.training.train_segmentation")(
    lambda c: {"scenes": [(two_object_cloud().points[:64].copy(), np.r_[np.zeros(32, int), np.ones(32, int)])],
               "n_steps": 1, "batch_size": 1, "model": seg_net()})
example("pptutor.perception.training.train_completion")(
    lambda c: {"examples": [(c.cylinder()[0][:100].copy(), c.cylinder()[0].copy())], "n_steps": 1,
               "n_uncertainty_steps": 1, "batch_size": 1, "n_surface": 64, "model": comp_net()})
example("pptutor.perception.training.train_success")(
    lambda c: {"descriptors": np.random.default_rng(0).uniform(-0.05, 0.05, (4, 16, 3)).astype(np.float32),
               "labels": np.array([0, 1, 0, 1]), "n_steps": 1, "batch_size": 2, "model": success_net()})
example("pptutor.perception.uncertainty.random_directions")(lambda c: {"n": 5})
example("pptutor.perception.uncertainty.sample_labels")(
    lambda c: {"distribution": np.array([[0.9, 0.05, 0.05], [0.4, 0.4, 0.2], [0.1, 0.8, 0.1]]),
               "labels": np.array([0, 0, 1])})
example("pptutor.perception.uncertainty.sample_shapes")(
    lambda c: {"model": comp_net(), "points": _perception().points, "distribution": _perception().distribution,
               "labels": _perception().labels, "nominal": _perception().nominal, "n_samples": 1})
example("pptutor.perception.workspace.Footprint")(lambda c: {"centre": (0.1, 0.0), "half": (0.05, 0.05)})
example("pptutor.perception.workspace.resample")(lambda c: {"n_have": 10, "n_want": 4})


# ============================================================================= viz
@functools.cache
def recorded_episode():
    from pptutor.agents.pipeline import run_bottle_to_coaster
    return run_bottle_to_coaster(0, record=True)


def grid_world():
    from pptutor.envs.gridworld import GridWorld
    return GridWorld()


def epsilon_outcome():
    from pptutor.rl.studies import EpsilonOutcome
    n = grid_world().n_states if hasattr(grid_world(), "n_states") else 28
    return EpsilonOutcome(0.1, 1.0, 2.0, np.ones(n), np.ones((2, 3)), np.ones(2))


def grasp_frames():
    from pptutor.sim.world2d import simulate_grasp
    return simulate_grasp(polygon(), _line_grasp(), 0.5, 0, record_every=50).frames


BY_ANNOTATION.update({
    "GridWorld": lambda c: grid_world(),
    "EpsilonOutcome": lambda c: epsilon_outcome(),
    "Sequence[EpsilonOutcome]": lambda c: [epsilon_outcome()],
    "Axes": lambda c: axes(),
    "Axes | None": lambda c: None,
    "Placement": lambda c: __import__("pptutor.planning.regrasp_example", fromlist=["x"]).fig22_placements()[0],
    "list[Placement]": lambda c: __import__("pptutor.planning.regrasp_example", fromlist=["x"]).fig22_placements(),
    "list[Grasp]": lambda c: __import__("pptutor.planning.regrasp_example", fromlist=["x"]).block_grasps(),
    "Level": lambda c: pegs_hierarchy().grasp[0],
})
BY_MODULE["pptutor.viz"] = {
    "ax_xy": lambda c: axes(), "ax_xz": lambda c: axes(), "ax_top": lambda c: axes(), "ax_profile": lambda c: axes(),
    "ax_pdf": lambda c: axes(), "ax_prob": lambda c: axes(), "q": joints, "robot": lambda c: ur5(),
    "path": lambda c: np.stack([joints(c), joints(c) + 0.1]), "result": lambda c: recorded_episode(),
    "frames": lambda c: grasp_frames(), "frame": lambda c: grasp_frames()[0], "vertices": lambda c: square_2d(),
    "com": lambda c: np.array([0.02, 0.015]), "normal": lambda c: np.array([0.0, -1.0]), "obj": lambda c: polygon(),
    "pegs": lambda c: np.array([3, 10]), "disks": lambda c: np.array([5, 20]), "target": lambda c: 13,
    "world": lambda c: reset_task().world, "ids": lambda c: np.array([0, 1, 1, 2]),
    "z": lambda c: np.array([0.2, 0.2, 0.2]), "labels": lambda c: np.arange(len(c.cylinder()[0])) % 2,
    "block": lambda c: regrasp_block(), "pose": lambda c: np.eye(4), "color": lambda c: "tab:blue",
    "table": lambda c: _fig22_table(), "grasp_names": lambda c: [f"G{i}" for i in range(len(_fig22_table()))],
    "place_names": lambda c: [f"P{i}" for i in range(_fig22_table().shape[1])],
    "plan": lambda c: [(0, 1)], "start": lambda c: 0, "p": lambda c: np.array([0.02, 0.0]),
    "n": lambda c: np.array([1.0, 0.0]), "grasp": lambda c: grasps_2d()[0], "shape": lambda c: square_2d(),
    "runs": lambda c: np.arange(12.0).reshape(3, 4), "x": lambda c: np.arange(4.0),
    "returns": lambda c: np.arange(12.0).reshape(3, 4), "values": lambda c: np.zeros(28),
    "curves": lambda c: {"q": np.arange(12.0).reshape(3, 4)}, "q_star": lambda c: np.array([1.0, 2.0]),
    "estimates": lambda c: {"q": np.array([0.5, 1.5])}, "header": lambda c: ["a", "b"],
    "rows": lambda c: [["1", "2"], ["3", "4"]], "est": lambda c: pipeline_state()[3].mover,
    "poses": grasp_poses, "xs": lambda c: np.array([0.0, 0.1]), "ys": lambda c: np.array([-0.1, 0.0]),
    "image": lambda c: np.zeros((16, 16)), "images": lambda c: np.zeros((3, 16, 16)),
    "counts": lambda c: {(True, True): 3, (True, False): 1, (False, True): 0, (False, False): 2},
    "graph": lambda c: _small_graph(), "packer": lambda c: __import__("pptutor.planning.arrangement",
                                                                      fromlist=["x"]).HeightMapPacker(np.eye(4), (0.3, 0.2)),
    "decision": lambda c: _decision(), "hierarchy": lambda c: pegs_hierarchy(), "opening": lambda c: 0.04,
    "base_pose": lambda c: np.eye(4), "axes": lambda c: [axes(), axes(), axes()],
}


def _small_graph():
    from pptutor.planning.regrasp_graph import RegraspGraph
    g = RegraspGraph()
    return g


def _decision():
    from pptutor.hsa.deep_training import choose
    return choose(deep_agent(), cylinder_arrays()[0], False, None, 0, 0.5, np.random.default_rng(0))


example("pptutor.viz.antipodal2d.Exploration")(lambda c: fields_of(_exploration()))


def _exploration():
    from pptutor.viz.antipodal2d import explore_grasp
    return explore_grasp(polygon(), 0.3, 0.1)


example("pptutor.viz.antipodal2d.explore_grasp")(lambda c: {"half_angle": 0.3, "grasp_angle": 0.1})
example("pptutor.viz.antipodal2d.draw_exploration")(lambda c: {"e": _exploration()})
example("pptutor.viz.antipodal2d.draw_confusion")(
    lambda c: {"title": "t", "counts": {"true_neg": 3, "false_neg": 1, "false_pos": 0, "true_pos": 2,
                                        "agreement": 0.83, "n": 6}})
example("pptutor.viz.regrasp_block.draw_box")(lambda c: {"ax": axes_3d(), "color": "tab:blue"})
example("pptutor.viz.regrasp_block.draw_block_scene")(lambda c: {"ax": axes_3d()})
example("pptutor.viz.rl_plots.plot_q_bars")(lambda c: {"labels": ["s0 a0", "s0 a1"]})
example("pptutor.viz.regrasp_plots.plan_animation")(lambda c: {"task": recorded_task_with_states()})
example("pptutor.viz.epsilon_widget.selected_caption")(
    lambda c: {"widget": __import__("pptutor.viz.epsilon_widget", fromlist=["x"]).epsilon_widget(
        grid_world(), [epsilon_outcome()])})
example("pptutor.viz.hsa_images.draw_level")(lambda c: {"ax": axes(), "level": pegs_hierarchy().grasp[0]})
example("pptutor.viz.meshcat_view.tabletop_scene")(lambda c: {})
example("pptutor.viz.pegs_attention.plot_attention_frame")(
    lambda c: {"frame": __import__("pptutor.viz.pegs_attention", fromlist=["x"]).attention_frames(
        np.array([3, 10]), np.array([5, 20]), 13, 4)[0], "m": 4, "ax": axes_3d()})
example("pptutor.viz.problem2d.draw_grasp")(lambda c: {"ax": axes(), "half_angle": 0.3})
example("pptutor.viz.problem2d.grasp_is_antipodal")(lambda c: {"half_angle": 0.3})
example("pptutor.viz.regrasp_block.plan_views")(lambda c: {})
example("pptutor.viz.regrasp_plots.draw_cloud_grasps")(lambda c: {"ax": axes_3d()})
example("pptutor.viz.ur5_plots.draw_base_3d")(lambda c: {"ax": axes_3d()})
example("pptutor.viz.ur5_plots.draw_arm")(lambda c: {"ax": axes_3d()})
example("pptutor.viz.ur5_plots.plot_plan")(lambda c: {"plan": pipeline_plan()})
example("pptutor.viz.ur5_plots.plot_filmstrip")(lambda c: {"frames": [("a", np.zeros((4, 4, 3)))]})
example("pptutor.viz.ur5_plots.plot_cloud_views")(lambda c: {"points": c.cylinder()[0]})


@functools.cache
def pipeline_plan():
    from pptutor.agents import pipeline as pl
    task, _, _, est, cands = pipeline_state()
    return pl.plan(task, est, cands, np.random.default_rng(0))


# ============================================================================= stats and checks
BY_MODULE["pptutor.stats"] = {"k": lambda c: 3, "n": lambda c: 10, "values": lambda c: [1.0, 2.0, 4.0]}
_CHECK_VALUES = {
    "integer": 3, "positive_int": 3, "nonneg_int": 3, "seed": 3, "power_of_two": 4, "finite_float": 0.5,
    "positive_float": 0.5, "probability": 0.5, "boolean": True, "one_of": "b", "finite_array": None,
    "point_cloud": None, "unit_rows": None, "as_rng": None,
}
for _name, _v in _CHECK_VALUES.items():
    if _v is not None:
        example(f"pptutor.checks.{_name}")(lambda c, v=_v: {"name": "value", "value": v})
example("pptutor.checks.one_of")(lambda c: {"name": "value", "value": "b", "options": ("a", "b")})
example("pptutor.checks.finite_array")(lambda c: {"name": "value", "value": c.cylinder()[0], "shape": (None, 3)})
example("pptutor.checks.point_cloud")(lambda c: {"name": "value", "value": c.cylinder()[0]})
example("pptutor.checks.unit_rows")(lambda c: {"name": "value", "value": c.cylinder()[1]})
example("pptutor.checks.as_rng")(lambda c: {"name": "value", "value": c.rng()})
example("pptutor.checks.generator")(lambda c: {"name": "value", "value": c.rng()})
example("pptutor.checks.int_array")(lambda c: {"name": "value", "value": np.arange(4), "shape": (None,), "low": 0})
example("pptutor.checks.bool_array")(lambda c: {"name": "value", "value": np.array([True, False]), "shape": (None,)})
example("pptutor.checks.seed_list")(lambda c: {"name": "value", "value": [0, 1, 2]})
example("pptutor.checks.sequence")(lambda c: {"name": "value", "value": [1, 2], "min_len": 1})
example("pptutor.checks.text")(lambda c: {"name": "value", "value": "abc"})
example("pptutor.checks.instance")(lambda c: {"name": "value", "value": 1.5, "types": float})
example("pptutor.checks.function")(lambda c: {"name": "value", "value": len})
example("pptutor.checks.float32_array")(lambda c: {"name": "value", "value": np.zeros((2, 3)), "shape": (None, 3)})
example("pptutor.checks.path")(lambda c: {"name": "value", "value": "assets/results"})
example("pptutor.checks.mapping")(lambda c: {"name": "value", "value": {"a": 1}})
example("pptutor.checks.same_rows")(lambda c: {"name": "value", "value": np.zeros((3, 2)), "n": 3, "of": "points"})
example("pptutor.checks.tensor")(lambda c: {"name": "value", "value": __import__("torch").zeros(2, 3), "shape": (None, 3)})


def _axes():
    import matplotlib.pyplot as plt
    return plt.figure().add_subplot()


example("pptutor.checks.axes")(lambda c: {"name": "value", "value": _axes()})


@functools.cache
def recorded_task():
    from pptutor.tasks.bottles_on_coasters import BottlesOnCoasters
    task = BottlesOnCoasters(record=True)
    task.reset(0)
    return task


@functools.cache
def recorded_task_with_states():
    """The recorded task after two recording intervals of its executor, so that it holds states to animate."""
    task = recorded_task()
    task.executor.wait(2 * task.executor.every)
    return task


def percept():
    from pptutor.tasks.known_shapes import known_shape_percept
    return known_shape_percept(reset_task(), n_points=100)


def box_estimate():
    from pptutor.perception.primitives import estimate_box
    return estimate_box(block_cloud()[0])


BY_ANNOTATION.update({"Percept": lambda c: percept(), "BoxEstimate": lambda c: box_estimate(),
                      "SarsaSettings": lambda c: __import__("pptutor.agents.descriptor_sarsa", fromlist=["x"])
                      .SarsaSettings(rounds=1, episodes_per_round=1, episodes_per_scene=1, sgd_steps=1, batch=2,
                                     max_experiences=10, greedy_rounds=0)})
example("pptutor.agents.descriptor_ur5.DescriptorPolicyOnUR5")(
    lambda c: {"task": descriptor_task(), "policy": __import__("pptutor.agents.descriptor_baselines",
                                                               fromlist=["x"]).UniformAgent(4), "n_samples": 20})


@functools.cache
def descriptor_task():
    from pptutor.tasks.descriptor_pick_place import DescriptorPickPlace
    return DescriptorPickPlace()


example("pptutor.objects.profiles.profile_radius_at")(lambda c: {"z": 0.05})
example("pptutor.objects.profiles.revolved_slabs")(lambda c: {"n_slabs": 3})
example("pptutor.objects.profiles.tube_segments")(lambda c: {"n_segments": 2, "radius": 0.005})
example("pptutor.planning.arrangement.canonical_goals")(
    lambda c: {"start_poses": np.stack([np.eye(4)]), "goal_xy": np.array([0.0, 0.3])})
example("pptutor.planning.pick_place.plan_pick_and_place")(lambda c: _pick_place_args())
example("pptutor.planning.pick_place.plan_place_motion")(lambda c: _place_motion_args())


def _pick_place_args():
    from pptutor.agents import pipeline as pl
    from pptutor.agents.primitive_grasps import place_poses
    task, _, _, est, cands = pipeline_state()
    pw, mover = pl.planning_world(task, est)
    return {"pw": pw, "candidates": cands.poses[:3].copy(), "obstacle": mover, "object_pose": est.mover.pose.copy(),
            "place_poses": lambda T: place_poses(T, est.mover.pose, est.target.centre), "max_rrt": 2}


def _place_motion_args():
    plan = pipeline_plan()
    args = _pick_place_args()
    return {"pw": args["pw"], "T_place": plan.place.tcp.copy(), "q_start": plan.grasp.lift[-1].copy(),
            "held": (args["obstacle"], np.eye(4))}


for _f in ("train_over_seeds", "learning_curves", "final_tables"):
    example(f"pptutor.rl.studies.{_f}")(lambda c: {"n_episodes": 3, "seeds": [0], "alpha": 0.5, "epsilon": 0.1})
example("pptutor.hsa.exact_policy.first_octant")(lambda c: {"*preferences": [np.array([0, 6]), np.array([3, 0])]})
