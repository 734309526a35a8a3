"""Actions and states of the descriptor-based MDP (Gualtieri 2021, Def 4.1-4.2, Sec. 4.1.5).

*Pick actions* are the grasps the chapter 05 detector accepts on the current
cloud (Alg 4.1), each shown to the learner as a pick descriptor (Def 4.1): the
12 projection images of the points in a box around the hand, in the hand's
own frame. The box is larger than the closing region so that it shows how the
object sits in the hand. Its extents are given along the hand axes
(x "up" across the pads, y closing, z approach):

* standard volume :data:`PICK_VOLUME` = 20 cm along the hand's up axis x by
  10 cm across (closing) by 10 cm deep (approach): Sec. 4.2.2's 10 x 10 x 20 cm,
  with the long side read as GPD's "image height", the extent along the hand
  axis -- for a side grasp that is along the object's axis, so the descriptor
  shows up to 10 cm of the object on either side of the fingers. (The
  dissertation does not say which hand axis the long side follows;
  :data:`pptutor.geometry.descriptors.STANDARD_PICK_VOLUME` lays the same
  sizes on the axes in the order x, y, z instead, with the long side along the
  approach. This chapter's policies were trained with the layout here.);
* large volume :data:`LV_PICK_VOLUME` = 40 x 20 x 20 cm (the "LV" variant);
* both at :data:`PICK_SHAPE` = 24 x 24 pixels per image (the dissertation
  used 60 x 60; 24 x 24 keeps the network small enough for two CPU cores).

*Place actions* are M fixed hand poses, numbered 0..M-1 and shown as one-hot
vectors: two hand orientations (``side``: approach horizontal, the hand's up
axis x pointing up; ``top``: approach straight down) times 21 heights of the
hand centre from 5 to 25 cm in 1 cm steps, as the original code did, at a
table spot and, for the multi-step scenario, inside a box (top orientation
only: a side approach into the box would drive the arm into its wall).

The *state* is the last two actions (Sec. 4.1.5): after a pick, the pick's
descriptor and a zero place vector; after a place, the descriptor of the pick
that preceded it and the one-hot place vector. The network sees
``(state image, state place, action image, action place)``; a pick action
fills the action image and leaves the action place at zero, a place action
the reverse.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from pptutor.checks import accepts, bool_array, finite_array, instance, nonneg_int, one_of, positive_int, probability, unit_rows
from pptutor.envs._args import MAX_PLACES, box_volume, descriptor_image, image_shape, place_vector
from pptutor.geometry.transforms import check_poses
from pptutor.geometry.descriptors import N_CHANNELS, project
from pptutor.grasping.classifier import GraspCNN, predict_proba
from pptutor.grasping.hand import HandGeometry, hand_collides, in_box
from pptutor.grasping.sampler import sample_grasps
from pptutor.tasks.mug_upright import BOX_XY

__all__ = ["PICK_VOLUME", "LV_PICK_VOLUME", "PICK_SHAPE", "PLACE_HEIGHTS", "TABLE_SPOT", "BOX_SPOT",
           "PlaceSet", "place_set", "PickActions", "descriptor_stack", "detect_picks", "QInput",
           "initial_state", "state_after_pick", "state_after_place", "pick_action", "place_action"]

PICK_VOLUME = np.array([0.20, 0.10, 0.10])      # m, hand x (up), y (closing), z (approach)
LV_PICK_VOLUME = np.array([0.40, 0.20, 0.20])
PICK_SHAPE = (24, 24)
PLACE_HEIGHTS = np.round(np.linspace(0.05, 0.25, 21), 6)   # m, height of the hand centre above the floor
TABLE_SPOT = np.array([0.0, 0.0])               # m, xy of temporary / goal places on the table
BOX_SPOT = np.array(BOX_XY, dtype=float)        # m, xy of the box's centre (multi-step goal, the UR5 task's box)
MAX_PICKS = 64                                  # accepted grasps kept per cloud (best scores first)
_ANY_SIZE = "a descriptor may have any image size (nx, ny); the network checks its own shape"


def _side_rotation() -> np.ndarray:
    # hand x = world up, y (closing) = world x, z (approach) = world y
    return np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])


def _top_rotation() -> np.ndarray:
    # hand x = -world x, y = world y, z (approach) = world down
    return np.array([[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]])


@dataclass(frozen=True, eq=False)
class PlaceSet:
    """The M fixed place poses: hand poses (M, 4, 4), orientation names, heights (m), goal flags."""

    poses: np.ndarray
    orientation: tuple[str, ...]
    height: np.ndarray
    where: tuple[str, ...]          # "table" or "box"
    is_goal: np.ndarray             # bool (M,): a place that can end the task

    def __post_init__(self) -> None:
        poses = check_poses(self.poses, "poses")
        if poses.ndim != 3 or not 1 <= len(poses) <= MAX_PLACES:
            raise ValueError(f"poses must have shape (M, 4, 4) with 1 <= M <= {MAX_PLACES}, got {poses.shape}")
        m = len(poses)
        for name, options in (("orientation", ("side", "top")), ("where", ("table", "box"))):
            value = instance(name, getattr(self, name), tuple)
            if len(value) != m:
                raise ValueError(f"{name} must hold one entry per pose ({m}), got {len(value)}")
            for i, v in enumerate(value):
                one_of(f"{name}[{i}]", v, options)
        finite_array("height", self.height, (m,))
        bool_array("is_goal", self.is_goal, (m,))

    def __len__(self) -> int:
        return len(self.poses)


def place_set(goal: str = "table") -> PlaceSet:
    """Place poses for a ``goal`` of ``"table"`` (42 places, all goal places) or ``"box"`` (21 + 21).

    The table goal has both hand orientations at the 21 heights of :data:`PLACE_HEIGHTS`; the box goal
    (multi-step, Sec. 4.2.4) has 21 temporary side places on the table and 21 goal top places into the
    box, the split of the dissertation's code (side = temporary, top = final).
    """
    one_of("goal", goal, ("table", "box"))
    poses, orient, height, where = [], [], [], []
    if goal == "table":
        spots = [("table", TABLE_SPOT, ("side", "top"))]
    else:   # as the original code: side places are temporary places on the table, top places go into the box
        spots = [("table", TABLE_SPOT, ("side",)), ("box", BOX_SPOT, ("top",))]
    for name, xy, kinds in spots:
        for kind in kinds:
            R = _side_rotation() if kind == "side" else _top_rotation()
            for h in PLACE_HEIGHTS:
                T = np.eye(4)
                T[:3, :3], T[:3, 3] = R, [xy[0], xy[1], h]
                poses.append(T)
                orient.append(kind)
                height.append(h)
                where.append(name)
    where_t = tuple(where)
    is_goal = np.array([w == goal for w in where_t])
    return PlaceSet(np.array(poses), tuple(orient), np.array(height), where_t, is_goal)


def _normals_like(normals, pts: np.ndarray) -> np.ndarray:
    nrm = unit_rows("normals", normals, atol=1e-3, shape=(None, 3))
    if nrm.shape != pts.shape:
        raise ValueError(f"normals must have the shape of points {pts.shape}, got {nrm.shape}")
    return nrm


def descriptor_stack(points, normals, poses, volume=PICK_VOLUME, shape=PICK_SHAPE) -> np.ndarray:
    """(K, 12, nx, ny) float32 pick descriptors (Def 4.1), channels first as the networks take them.

    The images of :func:`pptutor.geometry.descriptors.pick_descriptor` for each
    hand pose in ``poses`` (K, 4, 4) (``geometry.descriptors.pick_descriptors``
    is the channels-last float64 stack); a KD-tree first keeps only the points
    within the box's half-diagonal of each hand, which makes cluttered clouds affordable.
    """
    pts = finite_array("points", points, (None, 3))
    nrm = _normals_like(normals, pts)
    T = check_poses(poses, "poses")
    if T.ndim != 3:
        raise ValueError(f"poses must have shape (K, 4, 4), got {T.shape}")
    vol = box_volume("volume", volume)
    shape = image_shape("shape", shape)
    out = np.zeros((len(T), N_CHANNELS, *shape), dtype=np.float32)
    if len(pts) == 0:
        return out
    tree = cKDTree(pts)
    half = 0.5 * vol
    radius = float(np.linalg.norm(half)) + 1e-9
    for k, pose in enumerate(T):
        idx = np.asarray(tree.query_ball_point(pose[:3, 3], r=radius), dtype=np.int64)
        if idx.size == 0:
            continue
        R = pose[:3, :3]
        local = (pts[idx] - pose[:3, 3]) @ R
        inside = np.all(np.abs(local) <= half, axis=1)
        img = project(vol, local[inside], nrm[idx[inside]] @ R, shape)
        out[k] = np.moveaxis(img, -1, 0)
    return out


MIN_CLOSING_POINTS = 10   # points the closing region must still hold after a hand is backed off the table


def _lift_off_table(poses: np.ndarray, points: np.ndarray, hand: HandGeometry, table_z: float = 0.0) -> np.ndarray:
    """Back hands that reach into the table off along their approach, in place; True where one stays usable.

    The sampler pushes a hand as deep as it goes without touching the cloud,
    so a grasp from above on a low object (a lying bottle) would put the
    fingertips into the table. Such a hand is slid back along its approach
    until every corner is above ``table_z``, and kept when its closing region
    still holds :data:`MIN_CLOSING_POINTS` points and nothing of the cloud is
    in a finger or the palm. Hands approaching upward or nearly sideways cannot
    be lifted this way and are dropped if they reach into the table.
    """
    corners = hand.corners()
    lo, hi = hand.boxes()["closing"]
    keep = np.ones(len(poses), dtype=bool)
    tree = cKDTree(points) if len(points) else None
    reach = float(np.linalg.norm(corners, axis=1).max())
    for k, T in enumerate(poses):
        low = float((corners @ T[:3, :3].T + T[:3, 3])[:, 2].min())
        if low >= table_z:
            continue
        down = -T[2, 2]                              # how much the approach points down
        if down < 0.3 or tree is None:
            keep[k] = False
            continue
        T[:3, 3] -= (table_z - low + 1e-4) / down * T[:3, 2]
        local = (points[tree.query_ball_point(T[:3, 3], r=reach)] - T[:3, 3]) @ T[:3, :3]
        keep[k] = (np.count_nonzero(in_box(local, lo, hi)) >= MIN_CLOSING_POINTS
                   and not hand_collides(local[None], hand)[0])
    return keep


@accepts(_ANY_SIZE, descriptors="shape")
@dataclass(eq=False)
class PickActions:
    """Accepted grasps of one cloud: hand poses (N, 4, 4), detector scores (N,), descriptors (N, 12, nx, ny)."""

    poses: np.ndarray
    scores: np.ndarray
    descriptors: np.ndarray

    def __post_init__(self) -> None:
        poses = check_poses(self.poses, "poses")
        if poses.ndim != 3:
            raise ValueError(f"poses must have shape (N, 4, 4), got {poses.shape}")
        n = len(poses)
        for name, pattern in (("scores", (None,)), ("descriptors", (None, N_CHANNELS, None, None))):
            arr = finite_array(name, getattr(self, name), pattern)
            if len(arr) != n:
                raise ValueError(f"{name} must hold one entry per pose (poses: {n}), got {len(arr)}")
        d = self.descriptors
        if min(d.shape[2:]) < 1:
            raise ValueError(f"descriptors must have at least one pixel per side, got shape {d.shape}")

    def __len__(self) -> int:
        return len(self.poses)


def detect_picks(points, normals, model: GraspCNN, rng: np.random.Generator, n_samples: int = 100,
                 threshold: float = 0.5, volume=PICK_VOLUME, shape=PICK_SHAPE,
                 max_picks: int = MAX_PICKS, hand: HandGeometry | None = None) -> PickActions:
    """Alg 4.1 on the cloud, then the pick descriptor of each accepted grasp (at most ``max_picks``, best first).

    The same two steps as :func:`pptutor.grasping.detector.detect_grasps`
    (sample, then score each candidate's closing-region descriptor with the
    classifier and keep scores above ``threshold``), with the KD-tree crop of
    :func:`descriptor_stack`, which is what makes cluttered clouds affordable,
    and with hands that would reach into the table backed off it
    (:func:`_lift_off_table`) instead of dropped.
    Candidates are sampled with both signs of the hand's up axis (the sampler's
    ``rotations=(0, pi)``), so a grasp and its flip about the approach are both offered.
    """
    pts = finite_array("points", points, (None, 3))
    _normals_like(normals, pts)
    instance("model", model, GraspCNN)
    positive_int("max_picks", max_picks, 10_000)
    threshold = probability("threshold", threshold)
    volume, shape = box_volume("volume", volume), image_shape("shape", shape)
    hand = HandGeometry() if hand is None else instance("hand", hand, HandGeometry)
    if len(pts) < 10:
        return PickActions(np.zeros((0, 4, 4)), np.zeros(0), np.zeros((0, N_CHANNELS, *shape), np.float32))
    hand = HandGeometry() if hand is None else hand
    cands = sample_grasps(pts, normals, rng, n_samples=n_samples, hand=hand, rotations=(0.0, np.pi), table_z=None)
    cands = cands.select(np.flatnonzero(_lift_off_table(cands.poses, pts, hand)))
    if len(cands) == 0:
        return PickActions(np.zeros((0, 4, 4)), np.zeros(0), np.zeros((0, N_CHANNELS, *shape), np.float32))
    # step 2 of Alg 4.1: the classifier's closing-region descriptors (as detect_grasps computes them)
    scores = predict_proba(model, descriptor_stack(pts, normals, cands.poses, hand.closing_size, model.shape))
    idx = np.flatnonzero(scores > threshold)
    idx = idx[np.argsort(-scores[idx], kind="stable")][:max_picks]
    poses = cands.poses[idx]
    return PickActions(poses, scores[idx], descriptor_stack(pts, normals, poses, volume, shape))


@dataclass(eq=False)
class QInput:
    """One network input (Sec. 4.1.5): state image and place vector, action image and place vector."""

    state_image: np.ndarray      # (12, nx, ny) float32
    state_place: np.ndarray      # (M,) float32
    action_image: np.ndarray
    action_place: np.ndarray

    def __post_init__(self) -> None:
        img = descriptor_image("state_image", self.state_image)
        if descriptor_image("action_image", self.action_image).shape != img.shape:
            raise ValueError(f"action_image must have the shape of state_image {img.shape}, "
                             f"got {np.shape(self.action_image)}")
        n = len(place_vector("state_place", self.state_place))
        if len(place_vector("action_place", self.action_place)) != n:
            raise ValueError(f"action_place must have the length of state_place ({n}), "
                             f"got {len(self.action_place)}")


def _blank(shape, n_places: int) -> tuple[np.ndarray, np.ndarray]:
    shape, n = image_shape("shape", shape), positive_int("n_places", n_places, MAX_PLACES)
    return np.zeros((N_CHANNELS, *shape), np.float32), np.zeros(n, np.float32)


def initial_state(n_places: int, shape=PICK_SHAPE) -> tuple[np.ndarray, np.ndarray]:
    """The state before any action: zero image, zero place vector."""
    return _blank(shape, n_places)


@accepts(_ANY_SIZE, descriptor="shape")
def state_after_pick(descriptor, n_places: int) -> tuple[np.ndarray, np.ndarray]:
    """State after picking with ``descriptor`` (12, nx, ny): that descriptor and a zero place vector."""
    n = positive_int("n_places", n_places, MAX_PLACES)
    descriptor_image("descriptor", descriptor)
    return np.asarray(descriptor, dtype=np.float32).copy(), np.zeros(n, np.float32)


@accepts(_ANY_SIZE, state_image="shape")
def state_after_place(state_image, place: int, n_places: int) -> tuple[np.ndarray, np.ndarray]:
    """State after place ``place``: the held pick's descriptor is kept and the place vector is one-hot."""
    n = positive_int("n_places", n_places, MAX_PLACES)
    j = nonneg_int("place", place, n - 1)
    descriptor_image("state_image", state_image)
    v = np.zeros(n, np.float32)
    v[j] = 1.0
    return np.asarray(state_image, dtype=np.float32).copy(), v


@accepts(_ANY_SIZE, descriptor="shape")
def pick_action(descriptor, n_places: int) -> tuple[np.ndarray, np.ndarray]:
    """Action part of the input for a pick: its descriptor, zero place vector."""
    return state_after_pick(descriptor, n_places)


def place_action(place: int, n_places: int, shape=PICK_SHAPE) -> tuple[np.ndarray, np.ndarray]:
    """Action part of the input for place ``place``: zero image, one-hot place vector."""
    img, _ = _blank(shape, n_places)
    return state_after_place(img, place, n_places)
