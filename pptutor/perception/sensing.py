"""From depth images to one registered point cloud (Gualtieri 2021, Sec. 4.1.1, 4.2.1; Def. 2.1).

The tabletop tasks see the scene through two depth cameras 90 degrees apart
(Sec. 4.2.1). In the physics world :func:`pptutor.sim.camera.capture`
renders, adds noise and registers in one call; an agent that only has the
environment's observation (:class:`pptutor.envs.tabletop.TabletopEnv`) gets
the same cloud back from the depth images with :func:`cloud_from_observation`:
every valid pixel back-projected through its camera's intrinsics and pose,
tagged with its ground-truth object slot and the position of the camera
that saw it (for orienting normals).
"""
from __future__ import annotations

import numpy as np

from pptutor.checks import boolean, finite_array, instance
from pptutor.sim.camera import CameraIntrinsics, DepthCamera, DepthImage, PointCloud, point_cloud, register


def _check_obs(obs, keys: tuple[str, ...]) -> None:
    instance("obs", obs, dict, "dict (an environment observation)")
    missing = [k for k in keys if k not in obs]
    if missing:
        raise ValueError(f"obs must hold {', '.join(map(repr, keys))} (an environment observation); "
                         f"{', '.join(map(repr, missing))} missing")


def cameras_from_observation(obs: dict) -> list[DepthCamera]:
    """The depth cameras (intrinsics and poses) an observation was taken with."""
    _check_obs(obs, ("depth", "camera_poses", "intrinsics"))
    depth = np.asarray(obs["depth"])
    if depth.ndim != 3:
        raise ValueError(f"obs['depth'] must be a stack of depth images (n, H, W), got shape {depth.shape}")
    poses = finite_array("obs['camera_poses']", obs["camera_poses"], (depth.shape[0], 4, 4))
    K = finite_array("obs['intrinsics']", obs["intrinsics"], (depth.shape[0], 4))
    h, w = depth.shape[1:]
    return [DepthCamera(CameraIntrinsics(int(w), int(h), *map(float, k)), T) for k, T in zip(K, poses)]


def cloud_from_observation(obs: dict, keep_robot: bool = False) -> PointCloud:
    """The registered cloud of an observation; ``object_ids`` are object slots (-1 table, -2 robot).

    Robot points are dropped unless ``keep_robot`` (a real system masks the
    arm out with its own model).
    """
    _check_obs(obs, ("depth", "segmentation", "camera_poses", "intrinsics"))
    keep_robot = boolean("keep_robot", keep_robot)
    depth = finite_array("obs['depth']", obs["depth"], (None, None, None))
    seg = np.asarray(obs["segmentation"])
    if seg.shape != depth.shape:
        raise ValueError(f"obs['segmentation'] must have the depth images' shape {depth.shape}, got {seg.shape}")
    clouds = [point_cloud(DepthImage(d, s), cam) for d, s, cam in zip(depth, seg, cameras_from_observation(obs))]
    cloud = register(clouds)
    return cloud if keep_robot else cloud.select(cloud.object_ids != -2)
