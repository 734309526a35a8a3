"""Labelled grasp descriptors from simulated tabletop scenes (Gualtieri 2021, Sec. 4.1.1).

GPD's classifier is trained on pairs (descriptor, label): the descriptor is
computed from what a sensor sees, the label from the whole object. One
:func:`scene_examples` call builds a pybullet tabletop, drops objects on it,
takes the two-view registered cloud of Sec. 4.2.1 (cameras 90 degrees apart,
table points removed), estimates normals toward each point's camera, samples
candidates (:func:`pptutor.grasping.sampler.sample_grasps`), labels them on
the objects' full-view clouds (:func:`pptutor.grasping.labels.antipodal_labels`)
and computes each candidate's 12-channel descriptor of the closing region
(:func:`pptutor.grasping.detector.describe_candidates`).

Each example also keeps its :func:`~pptutor.grasping.labels.required_half_angle`,
so the labels under any other friction cone are one comparison away
(:meth:`GraspExamples.labels_at`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pptutor.checks import accepts, bool_array, finite_array, finite_float, instance, int_array, positive_int, \
    sequence, unit_rows
from pptutor.checks import seed as check_seed
from pptutor.geometry.pointcloud import estimate_normals
from pptutor.grasping.detector import DESCRIPTOR_SHAPE, _descriptor_shape, describe_candidates
from pptutor.grasping.hand import HandGeometry
from pptutor.grasping.labels import GPD_LABEL_HALF_ANGLE, required_half_angle
from pptutor.grasping.sampler import MAX_SAMPLES, GraspCandidates, sample_grasps
from pptutor.objects.categories import NovelObject
from pptutor.objects.sampling import full_view_cloud
from pptutor.sim.camera import capture, two_view_cameras
from pptutor.sim.tabletop import Tabletop


@accepts("object ids are pybullet body ids: -1 is the table or no object", object_ids="negative")
@dataclass
class GraspScene:
    """A sensed tabletop for grasp learning: registered cloud (N, 3), normals, ids, viewpoints, ground truth."""

    points: np.ndarray
    normals: np.ndarray
    object_ids: np.ndarray
    viewpoints: np.ndarray
    surface_points: np.ndarray     # full-view cloud of every object, world frame
    surface_normals: np.ndarray
    object_poses: dict

    def __post_init__(self) -> None:
        n = len(finite_array("points", self.points, (None, 3)))
        for name in ("normals", "viewpoints"):
            if finite_array(name, getattr(self, name), (None, 3)).shape[0] != n:
                raise ValueError(f"{name} must have one row per row of points ({n}), "
                                 f"got {np.shape(getattr(self, name))}")
        unit_rows("normals", self.normals)
        int_array("object_ids", self.object_ids, (n,))
        m = len(finite_array("surface_points", self.surface_points, (None, 3)))
        if finite_array("surface_normals", self.surface_normals, (None, 3)).shape[0] != m:
            raise ValueError(f"surface_normals must have one row per row of surface_points ({m}), "
                             f"got {np.shape(self.surface_normals)}")
        unit_rows("surface_normals", self.surface_normals)
        instance("object_poses", self.object_poses, dict)


@accepts("inf marks a candidate no cone makes antipodal (documented)", required_angles="inf")
@accepts("a frictionless cone labels only exact antipodal pairs", half_angle="zero")
@accepts("descriptors of any grid size (nx, ny)", descriptors="shape")
@dataclass
class GraspExamples:
    """Candidates of one or more scenes: descriptors (M, 12, nx, ny) float32, labels (M,), candidates.

    ``required_angles`` (M,) is each candidate's smallest antipodal half-angle
    (rad, inf when not graspable); ``half_angle`` the cone of ``labels``.
    """

    descriptors: np.ndarray
    labels: np.ndarray
    candidates: GraspCandidates
    required_angles: np.ndarray
    half_angle: float = GPD_LABEL_HALF_ANGLE

    def __post_init__(self) -> None:
        d = self.descriptors
        if not isinstance(d, np.ndarray) or d.dtype.kind != "f":
            raise TypeError(f"descriptors must be a float array (M, 12, nx, ny), got {type(d).__name__}")
        if d.ndim != 4 or d.shape[1] != 12:
            raise ValueError(f"descriptors must have shape (M, 12, nx, ny), got {d.shape}")
        if not np.isfinite(d).all():        # no float64 copy: training sets run to hundreds of MB
            raise ValueError("descriptors must be finite (no NaN or inf)")
        m = len(d)
        if bool_array("labels", self.labels).shape != (m,):
            raise ValueError(f"labels must have one entry per row of descriptors ({m}), got {np.shape(self.labels)}")
        instance("candidates", self.candidates, GraspCandidates)
        if len(self.candidates) != m:
            raise ValueError(f"candidates must hold one hand per row of descriptors ({m}), got {len(self.candidates)}")
        need = np.asarray(self.required_angles)
        if need.shape != (m,) or need.dtype.kind not in "iuf" or np.isnan(need).any() or (need < 0).any():
            raise ValueError(f"required_angles must be ({m},) angles >= 0 (rad; inf when not graspable), "
                             f"got shape {need.shape}, dtype {need.dtype}")
        finite_float("half_angle", self.half_angle, 0.0, np.pi)

    def __len__(self) -> int:
        return len(self.labels)

    def labels_at(self, half_angle: float) -> np.ndarray:
        """Labels (M,) of the same candidates under a cone of ``half_angle`` radians."""
        return self.required_angles <= finite_float("half_angle", half_angle, 0.0, np.pi)


#: most surface points per object of a scene's ground truth (the bound of full_view_cloud), most normal neighbours
MAX_SURFACE_POINTS = 10_000_000
MAX_K_NORMALS = 200


def _scene_arguments(objects, seed, clutter_region, surface_points_per_object, k_normals, sigma_at_1m):
    """The checked arguments of :func:`sense_scene` (before any pybullet work)."""
    objects = sequence("objects", objects, 1, of=NovelObject)
    seed = check_seed("seed", seed)
    region = finite_array("clutter_region", clutter_region, (2,))
    if np.any(region <= 0):
        raise ValueError(f"clutter_region must be two positive lengths (m), got {region.tolist()}")
    surface_points_per_object = positive_int("surface_points_per_object", surface_points_per_object,
                                             MAX_SURFACE_POINTS)
    k_normals = positive_int("k_normals", k_normals, MAX_K_NORMALS)
    sigma_at_1m = finite_float("sigma_at_1m", sigma_at_1m, 0.0)
    return objects, seed, clutter_region, surface_points_per_object, k_normals, sigma_at_1m


def sense_scene(objects: list[NovelObject], seed: int, clutter_region=(0.25, 0.25),
                surface_points_per_object: int = 8000, k_normals: int = 20,
                sigma_at_1m: float = 0.0) -> GraspScene:
    """Drop ``objects`` on a table (seeded), view them from two cameras 90 deg apart, return a :class:`GraspScene`.

    The camera pair looks at the table centre from 0.6 m at 45 deg elevation,
    with an azimuth drawn from ``seed``. ``sigma_at_1m`` > 0 adds depth noise
    (std ``sigma_at_1m * z**2`` m, :func:`pptutor.sim.camera.add_depth_noise`).
    """
    objects, seed, clutter_region, surface_points_per_object, k_normals, sigma_at_1m = _scene_arguments(
        objects, seed, clutter_region, surface_points_per_object, k_normals, sigma_at_1m)
    rng = np.random.default_rng(seed)
    with Tabletop() as world:
        ids = world.drop_clutter(objects, seed=seed, region=clutter_region)
        cams = two_view_cameras(target=(0.0, 0.0, 0.05), distance=0.6, azimuth=float(rng.uniform(0, 2 * np.pi)))
        cloud = capture(world.client, cams, table_id=world.table_id, rng=np.random.default_rng([seed, 17]),
                        sigma_at_1m=sigma_at_1m)
        poses = {bid: world.object_pose(bid) for bid in ids}
        surfaces = [full_view_cloud(world.objects[bid], poses[bid], n_points=surface_points_per_object,
                                    seed=seed * 31 + k) for k, bid in enumerate(ids)]
    if len(cloud) < k_normals:
        raise ValueError(f"scene seed {seed} left only {len(cloud)} visible points")
    normals = estimate_normals(cloud.points, k=k_normals, viewpoint=cloud.viewpoints)
    sp = np.concatenate([s[0] for s in surfaces]) if surfaces else np.zeros((0, 3))
    sn = np.concatenate([s[1] for s in surfaces]) if surfaces else np.zeros((0, 3))
    return GraspScene(cloud.points, normals, cloud.object_ids, cloud.viewpoints, sp, sn, poses)


@accepts("a frictionless cone labels only exact antipodal pairs", half_angle="zero")
def scene_examples(objects: list[NovelObject], seed: int, n_samples: int = 150,
                   hand: HandGeometry | None = None, shape=DESCRIPTOR_SHAPE,
                   half_angle: float = GPD_LABEL_HALF_ANGLE,
                   sigma_at_1m: float = 0.0) -> tuple[GraspScene, GraspExamples]:
    """Sense a seeded scene, sample up to ``n_samples`` candidates, label them (cone ``half_angle`` rad), describe them."""
    half_angle = finite_float("half_angle", half_angle, 0.0, np.pi)
    hand = HandGeometry() if hand is None else instance("hand", hand, HandGeometry)
    n_samples = positive_int("n_samples", n_samples, MAX_SAMPLES)
    shape = _descriptor_shape("shape", shape)
    _scene_arguments(objects, seed, (0.25, 0.25), 8000, 20, sigma_at_1m)
    scene = sense_scene(objects, seed, sigma_at_1m=sigma_at_1m)
    rng = np.random.default_rng(seed + 7919)
    cands = sample_grasps(scene.points, scene.normals, rng, n_samples=n_samples, hand=hand)
    need = required_half_angle(cands.poses, scene.surface_points, scene.surface_normals, hand=hand)
    desc = describe_candidates(scene.points, scene.normals, cands, hand, shape)
    return scene, GraspExamples(desc, need <= half_angle, cands, need, half_angle)


def concatenate(parts: list[GraspExamples]) -> GraspExamples:
    """One :class:`GraspExamples` from several labelled with the same cone."""
    parts = sequence("parts", parts, 1, of=GraspExamples)
    if len({p.half_angle for p in parts}) != 1:
        raise ValueError("parts must share one half_angle (relabel with labels_at first)")
    cands = GraspCandidates(np.concatenate([p.candidates.poses for p in parts]),
                            np.concatenate([p.candidates.point_index for p in parts]))
    return GraspExamples(np.concatenate([p.descriptors for p in parts]), np.concatenate([p.labels for p in parts]),
                         cands, np.concatenate([p.required_angles for p in parts]), parts[0].half_angle)
