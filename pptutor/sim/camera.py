"""Depth cameras in pybullet: intrinsics, poses, depth images and world-frame point clouds.

Gualtieri 2021 (Sec. 4.1.1, 4.2.1) perceives the scene as a point cloud from
one or two depth sensors; in the simulated experiments two views 90 degrees
apart are registered into one cloud. This module renders such views with
pybullet's software renderer (works in DIRECT mode) and back-projects them.

Conventions
-----------
* Camera frame as in OpenCV: x right, y down, z along the optical axis.
  A :class:`DepthCamera` ``pose`` is the 4x4 camera-to-world transform.
* Pinhole intrinsics ``fx, fy, cx, cy`` in pixels; pixel (row v, column u)
  has its centre at image coordinates (u + 0.5, v + 0.5), so a pixel sees the
  ray through ``((u + 0.5 - cx) / fx, (v + 0.5 - cy) / fy, 1)``.
* Depth values are distances along the optical axis (m); pixels that hit
  nothing (beyond ``far``) are NaN.
* Segmentation: each pixel holds the pybullet body id it sees, -1 for none.

Typical use::

    cams = two_view_cameras(target=(0, 0, 0.05), distance=0.6, elevation=np.radians(45))
    cloud = register([point_cloud(render(world.client, cam), cam) for cam in cams])
    cloud = remove_table(cloud, table_id=world.table_id)   # points, ids, viewpoints
    # or in one call, with simulated sensor noise:
    cloud = capture(world.client, cams, world.table_id, rng, sigma_at_1m=0.001)

Measured pitfall handled in :func:`render`: pybullet's TinyRenderer samples
each pixel half a pixel off its centre; without the correction a tilted view
of the table plane comes back tilted by up to a few mm.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from pptutor.checks import accepts, boolean, check_fields, finite_array, finite_float, generator, instance, \
    int_array, nonneg_int, positive_float, positive_int, probability, sequence, text
from pptutor.geometry.transforms import check_pose, pose_from_rotation_translation
from pptutor.sim.bullet import check_client, import_pybullet

_NAN_DEPTH = "NaN marks a pixel without a depth return"
#: largest image side (pixels) a camera may have; 4096 x 4096 is 16 M pixels per render
MAX_IMAGE_SIDE = 4096


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics (pixels) and clipping planes ``near`` < ``far`` (m)."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    near: float = 0.05
    far: float = 3.0

    def __post_init__(self) -> None:
        for name in ("width", "height"):
            object.__setattr__(self, name, positive_int(name, getattr(self, name), MAX_IMAGE_SIDE))
        for name in ("fx", "fy", "near", "far"):
            object.__setattr__(self, name, positive_float(name, getattr(self, name)))
        for name, side in (("cx", self.width), ("cy", self.height)):
            object.__setattr__(self, name, finite_float(name, getattr(self, name), 0.0, float(side)))
        if not self.near < self.far:
            raise ValueError(f"need 0 < near < far, got near={self.near}, far={self.far}")

    @classmethod
    def from_fov(cls, width: int = 320, height: int = 240, fov_y_deg: float = 45.0,
                 near: float = 0.05, far: float = 3.0) -> "CameraIntrinsics":
        """Square-pixel intrinsics with vertical field of view ``fov_y_deg`` and centred principal point."""
        fov_y_deg = finite_float("fov_y_deg", fov_y_deg, 0.0, 180.0, open_low=True, open_high=True)
        f = height / (2 * np.tan(np.radians(fov_y_deg) / 2))
        return cls(int(width), int(height), f, f, width / 2, height / 2, near, far)

    def opengl_projection(self) -> np.ndarray:
        """4x4 OpenGL projection matrix matching these intrinsics (image row 0 at the top)."""
        W, H, n, f = self.width, self.height, self.near, self.far
        return np.array([
            [2 * self.fx / W, 0, 1 - 2 * self.cx / W, 0],
            [0, 2 * self.fy / H, 2 * self.cy / H - 1, 0],
            [0, 0, -(f + n) / (f - n), -2 * f * n / (f - n)],
            [0, 0, -1, 0],
        ])


@dataclass(frozen=True, eq=False)
class DepthCamera:
    """A depth camera: ``intrinsics`` and 4x4 camera-to-world ``pose`` (OpenCV axes)."""

    intrinsics: CameraIntrinsics
    pose: np.ndarray

    def __post_init__(self) -> None:
        instance("intrinsics", self.intrinsics, CameraIntrinsics)
        object.__setattr__(self, "pose", check_pose(self.pose, "pose").copy())

    @property
    def position(self) -> np.ndarray:
        """(3,) optical centre in the world frame (m)."""
        return self.pose[:3, 3].copy()

    @classmethod
    def look_at(cls, eye, target, up=(0.0, 0.0, 1.0),
                intrinsics: CameraIntrinsics | None = None) -> "DepthCamera":
        """Camera at ``eye`` looking at ``target`` (m), image "up" as close to ``up`` as possible."""
        eye, target, up = (finite_array(n, v, (3,)) for n, v in (("eye", eye), ("target", target), ("up", up)))
        z = target - eye
        if np.linalg.norm(z) < 1e-9:
            raise ValueError("eye and target must differ")
        z /= np.linalg.norm(z)
        x = np.cross(z, up)
        if np.linalg.norm(x) < 1e-9:
            raise ValueError("up must not be parallel to the viewing direction")
        x /= np.linalg.norm(x)
        y = np.cross(z, x)
        pose = pose_from_rotation_translation(np.stack([x, y, z], axis=1), eye)
        return cls(intrinsics or CameraIntrinsics.from_fov(), pose)


@accepts(_NAN_DEPTH, depth="nan")
@dataclass(frozen=True, eq=False)
class DepthImage:
    """A rendered view: ``depth`` (H, W) m (NaN = no hit), ``segmentation`` (H, W) ids, ``rgb``.

    ``segmentation`` holds pybullet body ids (-1 = no body) as rendered, or the object slots of a task
    observation (-1 table or nothing, -2 the robot).
    """

    depth: np.ndarray
    segmentation: np.ndarray
    rgb: np.ndarray | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "depth", depth_array(self.depth))
        seg = int_array("segmentation", self.segmentation, None, -2)
        if seg.shape != self.depth.shape:
            raise ValueError(f"segmentation must have the shape of depth {self.depth.shape}, got {seg.shape}")
        if self.rgb is not None:
            int_array("rgb", self.rgb, self.depth.shape + (3,), 0, 255)


@accepts("ids below 0 mark points on no object (-1) or the robot (-2)", object_ids="negative")
@dataclass(frozen=True, eq=False)
class PointCloud:
    """Points (N, 3) in the world frame, their body ids (N,), and the sensor position each came from (N, 3)."""

    points: np.ndarray
    object_ids: np.ndarray
    viewpoints: np.ndarray

    def __post_init__(self) -> None:
        n = len(finite_array("points", self.points, (None, 3)))
        if np.shape(self.viewpoints) != (n, 3) or np.shape(self.object_ids) != (n,):
            raise ValueError(f"object_ids (N,) and viewpoints (N, 3) must match points (N = {n}), got "
                             f"{np.shape(self.object_ids)} and {np.shape(self.viewpoints)}")
        check_fields(self, skip=("points", "object_ids"))
        int_array("object_ids", self.object_ids)

    def __len__(self) -> int:
        return len(self.points)

    def select(self, mask) -> "PointCloud":
        """Sub-cloud of the rows where boolean ``mask`` (or an index array) selects."""
        return PointCloud(self.points[mask], self.object_ids[mask], self.viewpoints[mask])


@accepts(_NAN_DEPTH, depth="nan")
@accepts("any image size", depth="shape")
def depth_array(depth, name: str = "depth") -> np.ndarray:
    """``depth`` as a float (H, W) image of distances >= 0 (m); NaN marks a pixel without a return."""
    name = text("name", name)
    if isinstance(depth, (str, bytes, bool)) or depth is None:
        raise TypeError(f"{name} must be an (H, W) array of depths, got {type(depth).__name__}")
    try:
        d = np.asarray(depth, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be an (H, W) array of depths, got {depth!r:.60}") from None
    if d.ndim != 2 or d.size == 0:
        raise ValueError(f"{name} must have shape (H, W) with H, W >= 1, got {d.shape}")
    if np.any(np.isinf(d)) or np.any(d < 0):
        raise ValueError(f"{name} must hold depths >= 0 m or NaN (no return), not inf or negative values")
    return d


def render(client: int, camera: DepthCamera, with_rgb: bool = False) -> DepthImage:
    """Render ``camera``'s view of pybullet ``client`` (software renderer, no GUI needed)."""
    p = import_pybullet()
    client = check_client(client)
    instance("camera", camera, DepthCamera)
    with_rgb = boolean("with_rgb", with_rgb)
    K = camera.intrinsics
    gl_from_cv = np.diag([1.0, -1.0, -1.0, 1.0])
    view = np.linalg.inv(camera.pose @ gl_from_cv)
    # TinyRenderer samples pixel (v, u) at (u, v + 1) instead of the centre (u + 0.5, v + 0.5)
    # (measured: a tilted view of the table plane comes out tilted otherwise); shift the
    # principal point it is given by half a pixel so the image follows this module's convention.
    shifted = replace(K, cx=K.cx - 0.5, cy=K.cy + 0.5)
    flags = p.ER_SEGMENTATION_MASK_OBJECT_AND_LINKINDEX  # low 24 bits: body id
    _, _, rgb, zbuf, seg = p.getCameraImage(
        K.width, K.height, viewMatrix=view.flatten(order="F").tolist(),
        projectionMatrix=shifted.opengl_projection().flatten(order="F").tolist(),
        renderer=p.ER_TINY_RENDERER, flags=flags, physicsClientId=client)
    zbuf = np.asarray(zbuf, dtype=float).reshape(K.height, K.width)
    n, f = K.near, K.far
    depth = f * n / (f - (f - n) * zbuf)
    depth[zbuf >= 1.0 - 1e-7] = np.nan
    seg = np.asarray(seg, dtype=np.int64).reshape(K.height, K.width)
    seg = np.where(seg < 0, -1, seg & ((1 << 24) - 1))
    color = np.asarray(rgb, dtype=np.uint8).reshape(K.height, K.width, 4)[..., :3] if with_rgb else None
    return DepthImage(depth, seg, color)


@accepts(_NAN_DEPTH, depth="nan")
def depth_to_camera_points(depth, intrinsics: CameraIntrinsics) -> tuple[np.ndarray, np.ndarray]:
    """Back-project a (H, W) depth image: (points (N, 3) in the camera frame, flat pixel indices (N,)).

    Pixels with NaN or non-positive depth are skipped.
    """
    d = depth_array(depth)          # NaN marks "no return"; finite_array would refuse it
    K = instance("intrinsics", intrinsics, CameraIntrinsics)
    if d.shape != (K.height, K.width):
        raise ValueError(f"depth must have shape {(K.height, K.width)}, got {d.shape}")
    v, u = np.indices(d.shape)
    valid = np.isfinite(d) & (d > 0)
    z = d[valid]
    x = (u[valid] + 0.5 - K.cx) / K.fx * z
    y = (v[valid] + 0.5 - K.cy) / K.fy * z
    return np.stack([x, y, z], axis=1), np.flatnonzero(valid.ravel())


def point_cloud(image: DepthImage, camera: DepthCamera) -> PointCloud:
    """World-frame cloud of one view, with per-point body ids from the segmentation buffer."""
    instance("image", image, DepthImage)
    instance("camera", camera, DepthCamera)
    pts_c, idx = depth_to_camera_points(image.depth, camera.intrinsics)
    R, t = camera.pose[:3, :3], camera.pose[:3, 3]
    pts = pts_c @ R.T + t
    ids = image.segmentation.ravel()[idx].astype(np.int64)
    return PointCloud(pts, ids, np.broadcast_to(t, pts.shape).copy())


def register(clouds) -> PointCloud:
    """One cloud from several world-frame clouds (their sensor poses are known exactly)."""
    clouds = sequence("clouds", clouds, 1, PointCloud)
    return PointCloud(np.concatenate([c.points for c in clouds]),
                      np.concatenate([c.object_ids for c in clouds]),
                      np.concatenate([c.viewpoints for c in clouds]))


@accepts("z_tol is the table-top height cut (m), any sign", z_tol="negative,zero")
def remove_table(cloud: PointCloud, table_id: int | None = None, z_tol: float = 0.002) -> PointCloud:
    """Drop table points: those with body id ``table_id`` (if given) or z < ``z_tol`` (m)."""
    instance("cloud", cloud, PointCloud)
    z_tol = finite_float("z_tol", z_tol)
    if table_id is not None:
        table_id = nonneg_int("table_id", table_id)
    keep = cloud.points[:, 2] >= z_tol
    if table_id is not None:
        keep &= cloud.object_ids != table_id
    return cloud.select(keep)


@accepts(_NAN_DEPTH, depth="nan")
@accepts("any image size", depth="shape")
@accepts("sigma_at_1m = 0 is a noise-free sensor (dropout only)", sigma_at_1m="zero")
def add_depth_noise(depth, rng: np.random.Generator, sigma_at_1m: float = 0.002,
                    dropout: float = 0.0) -> np.ndarray:
    """Noisy copy of ``depth``: Gaussian noise with std ``sigma_at_1m * z**2`` (m), and dropout.

    The quadratic growth of the error with distance follows structured-light
    sensors; ``dropout`` is the probability that a pixel returns no depth (NaN).
    """
    d = depth_array(depth)
    generator("rng", rng)
    sigma_at_1m = finite_float("sigma_at_1m", sigma_at_1m, 0.0)
    dropout = probability("dropout", dropout)
    noisy = d + rng.normal(size=d.shape) * sigma_at_1m * np.nan_to_num(d) ** 2
    if dropout > 0:
        noisy[rng.random(d.shape) < dropout] = np.nan
    return noisy


def two_view_cameras(target=(0.0, 0.0, 0.0), distance: float = 0.6, elevation: float = np.radians(45),
                     azimuth: float = 0.0, intrinsics: CameraIntrinsics | None = None) -> list[DepthCamera]:
    """Two cameras aimed at ``target``, ``distance`` m away, azimuths ``azimuth`` and ``azimuth + 90 deg``.

    ``elevation`` (rad) is the angle above the table plane, as in the
    two-sensor setup of Sec. 4.2.1.
    """
    target = finite_array("target", target, (3,))
    distance = positive_float("distance", distance)
    if intrinsics is not None:
        instance("intrinsics", intrinsics, CameraIntrinsics)
    elevation = finite_float("elevation", elevation, 0.0, np.pi / 2, open_low=True)
    azimuth = finite_float("azimuth", azimuth)
    cams = []
    for az in (azimuth, azimuth + np.pi / 2):
        d = np.array([np.cos(elevation) * np.cos(az), np.cos(elevation) * np.sin(az), np.sin(elevation)])
        up = (0.0, 0.0, 1.0) if elevation < np.pi / 2 - 1e-6 else (-np.cos(az), -np.sin(az), 0.0)
        cams.append(DepthCamera.look_at(target + distance * d, target, up, intrinsics))
    return cams


def capture(client: int, cameras, table_id: int | None = None, rng: np.random.Generator | None = None,
            sigma_at_1m: float = 0.0, dropout: float = 0.0) -> PointCloud:
    """Render every camera, optionally add depth noise, register, and drop the table if ``table_id``.

    The one-call version of the Sec. 4.2.1 pipeline: with two
    :func:`two_view_cameras` it yields the registered two-view cloud.
    Noise needs ``rng`` (see :func:`add_depth_noise`).
    """
    client = check_client(client)
    cameras = sequence("cameras", cameras, 1, DepthCamera)
    sigma_at_1m = finite_float("sigma_at_1m", sigma_at_1m, 0.0)
    dropout = probability("dropout", dropout)
    if (sigma_at_1m > 0 or dropout > 0) and rng is None:
        raise ValueError("rng must be a numpy Generator when sigma_at_1m or dropout is set")
    if rng is not None:
        generator("rng", rng)
    if table_id is not None:
        table_id = nonneg_int("table_id", table_id)
    clouds = []
    for cam in cameras:
        img = render(client, cam)
        if sigma_at_1m > 0 or dropout > 0:
            img = DepthImage(add_depth_noise(img.depth, rng, sigma_at_1m, dropout), img.segmentation, img.rgb)
        clouds.append(point_cloud(img, cam))
    cloud = register(clouds)
    return remove_table(cloud, table_id) if table_id is not None else cloud
