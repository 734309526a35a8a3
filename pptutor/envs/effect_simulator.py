"""Simulate only the effects of picks and places (Gualtieri 2021, Sec. 4.1.4, 4.2.1, 4.3, Def 2.4-2.5).

Learning needs hundreds of thousands of trials, so instead of simulating the
contact dynamics of every motion the descriptor-based MDP asks only what a
pick or a place *does*, from the ground truth a :class:`SensedScene` keeps:

Pick (Def 2.4 on the complete surface). The hand closes at the grasp pose;
the grasp holds when

1. exactly one object has surface points in the closing region (none: the
   hand closes on air; two: it would pinch two objects);
2. no surface point of any object lies inside a finger or the palm, and the
   hand stays above the table;
3. the grasped object's complete surface is antipodal for the hand under the
   dissertation's 30-degree friction cone (:data:`GRASP_HALF_ANGLE`, the cone
   the detector's labels use).

The held object then keeps its pose relative to the hand (a rigid grasp,
Def 2.2), so a place at hand pose ``T_place`` puts it at
``T_place @ inv(T_grasp) @ T_object``.

Place (Sec. 4.2.1, fn. 5, Def 2.5). With ``gap`` the height of the object's
lowest point above the floor (table or box bottom) at the place pose:

* the object may not go into the floor (``gap < -PENETRATION``: collision),
  nor outside the box's walls for a box place;
* released, it drops onto the hull face nearest to pointing down. If the
  centre of mass lies over that face (Def 2.5) it rests there; otherwise it
  tips onto the stable face that needs the least rotation (a bottle landing
  on the rounded rim of its foot tips back onto its base);
* a *goal* place succeeds when the object's axis is within 20 degrees of
  vertical at release, ``gap <= 3 cm`` and it comes to rest upright (else
  "fell over"); the
  Sec. 4.3 variant ("tight") allows 2 cm and pays ``exp(-(gap - 2 cm) / 5 mm)``
  above that instead of 0 (the decay length is this course's choice; the
  dissertation says only "exponentially");
* a *temporary* place succeeds when ``gap <= 3 cm`` in any orientation; the
  object then lies where it came to rest (Sec. 4.2.4 fn. 5).

Failure causes follow Table 4.2: upside down (axis more than 135 degrees from
up), sideways (between 20 and 135), too high, collision, fell over.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import ConvexHull, QhullError, cKDTree

from pptutor.checks import accepts, boolean, check_fields, finite_array, finite_float, instance, integer, one_of
from pptutor.geometry.antipodal import BOTTLE_CONE_HALF_ANGLE
from pptutor.geometry.transforms import apply_pose, check_pose, invert_pose
from pptutor.grasping.hand import HandGeometry, hand_collides, in_box
from pptutor.grasping.labels import required_half_angle
from pptutor.objects.categories import NovelObject
from pptutor.tasks.descriptor_scenes import SensedScene, hull_vertices
from pptutor.tasks.mug_upright import BOX_INNER, BOX_WALL

__all__ = ["GRASP_HALF_ANGLE", "MAX_TILT_DEG", "MAX_GAP", "TIGHT_GAP", "TIGHT_DECAY", "PENETRATION",
           "BOX_INTERIOR", "GraspEffect", "PlaceEffect", "simulate_grasp", "simulate_place",
           "rest_on_floor", "tilt_deg", "placed_pose"]

GRASP_HALF_ANGLE = BOTTLE_CONE_HALF_ANGLE   # rad (15 deg: the 30-degree cone of Sec. 5.3.3 fn. 7)
MAX_TILT_DEG = 20.0                         # deg, Sec. 4.2.1
MAX_GAP = 0.03                              # m, Sec. 4.2.1 (and fn. 5 for temporary places)
TIGHT_GAP = 0.02                            # m, Sec. 4.3
TIGHT_DECAY = 0.005                         # m, this course's decay length of the Sec. 4.3 reward
PENETRATION = 0.001                         # m the object may sink into the floor before it counts as collision
BOX_INTERIOR = BOX_INNER                    # m, inner side of the multi-step goal box (the UR5 task's box)
BOX_FLOOR = BOX_WALL                        # m, height of the box's floor above the table
MIN_OBJECT_POINTS = 3                       # surface points that make an object "in the hand"
_UPSIDE_DOWN_DEG = 135.0
MAX_OBJECTS = 10_000                        # objects a scene may index (the course's scenes hold at most 7)


@dataclass(frozen=True)
class GraspEffect:
    """Outcome of a pick: success, grasped object index (-1 none), failure cause or None."""

    success: bool
    object_index: int
    cause: str | None

    def __post_init__(self) -> None:
        check_fields(self)
        integer("object_index", self.object_index, 0 if self.success else -1, MAX_OBJECTS)


@accepts("the gap of a place below the floor is negative (a collision)", gap="negative")
@dataclass(frozen=True)
class PlaceEffect:
    """Outcome of a place: goal success, reward, temporary-place success, cause, resting pose, tilt, gap."""

    success: bool
    reward: float
    temporary_ok: bool
    cause: str | None
    rest_pose: np.ndarray
    tilt_deg: float
    gap: float

    def __post_init__(self) -> None:
        check_fields(self, skip=("rest_pose",))
        check_pose(self.rest_pose, "rest_pose")
        finite_float("reward", self.reward, 0.0, 1.0)
        finite_float("tilt_deg", self.tilt_deg, 0.0, 180.0)


def tilt_deg(T) -> float:
    """Angle (deg) between the object's z axis at pose ``T`` and the world's up axis."""
    T = check_pose(T)
    return float(np.degrees(np.arccos(np.clip(T[2, 2], -1.0, 1.0))))


def placed_pose(T_object, T_grasp, T_place) -> np.ndarray:
    """Object pose after moving the hand from ``T_grasp`` to ``T_place`` with the object held rigidly."""
    T_grasp = check_pose(T_grasp, "T_grasp")
    return check_pose(T_place, "T_place") @ invert_pose(T_grasp) @ check_pose(T_object, "T_object")


def simulate_grasp(scene: SensedScene, T_grasp, hand: HandGeometry | None = None,
                   half_angle: float = GRASP_HALF_ANGLE) -> GraspEffect:
    """Effect of closing the hand at ``T_grasp`` (4, 4) in ``scene`` (see the module docstring)."""
    instance("scene", scene, SensedScene)
    T = check_pose(T_grasp, "T_grasp")
    hand = HandGeometry() if hand is None else instance("hand", hand, HandGeometry)
    half_angle = finite_float("half_angle", half_angle, 0.0, 0.5 * np.pi, open_low=True)
    if np.any(apply_pose(T, hand.corners())[:, 2] < 0.0):
        return GraspEffect(False, -1, "collision")
    lo, hi = hand.boxes()["closing"]
    holding = []
    for k, (pts, _) in enumerate(scene.surfaces):
        local = (pts - T[:3, 3]) @ T[:3, :3]
        if hand_collides(local[None], hand)[0]:
            return GraspEffect(False, -1, "collision")
        if np.count_nonzero(in_box(local, lo, hi)) >= MIN_OBJECT_POINTS:
            holding.append(k)
    if not holding:
        return GraspEffect(False, -1, "empty")
    if len(holding) > 1:
        return GraspEffect(False, -1, "two objects")
    k = holding[0]
    pts, nrm = scene.surfaces[k]
    need = required_half_angle(T[None], pts, nrm, hand)[0]
    if not need <= half_angle:
        return GraspEffect(False, k, "not antipodal")
    return GraspEffect(True, k, None)


class _HullFaces:
    """Faces of an object's convex hull (coplanar hull triangles merged), stability tested on demand (Def 2.5)."""

    def __init__(self, obj: NovelObject) -> None:
        v = hull_vertices(obj)
        hull = ConvexHull(v)
        eq = hull.equations / np.linalg.norm(hull.equations[:, :3], axis=1, keepdims=True)
        scale = float(np.ptp(v, axis=0).max())
        key = np.c_[eq[:, :3], eq[:, 3] / scale]
        pairs = cKDTree(key).query_pairs(1e-7, output_type="ndarray")
        graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(key), len(key)))
        n_faces, label = connected_components(graph, directed=False)
        self.normals = np.zeros((n_faces, 3))
        np.add.at(self.normals, label, eq[:, :3])
        self.normals /= np.linalg.norm(self.normals, axis=1, keepdims=True)
        self.vertices = [np.unique(hull.simplices[label == f]) for f in range(n_faces)]
        self._v, self._com, self._tol = v, obj.center_of_mass, 1e-9 * scale
        self._stable: dict[int, bool] = {}

    def stable(self, face: int) -> bool:
        """True when the centre of mass projects strictly inside face ``face`` (Def 2.5)."""
        if face not in self._stable:
            n = self.normals[face]
            helper = np.eye(3)[int(np.argmin(np.abs(n)))]
            u = np.cross(n, helper)
            u /= np.linalg.norm(u)
            basis = np.stack([u, np.cross(n, u)])
            flat = self._v[self.vertices[face]] @ basis.T
            q = basis @ self._com
            try:
                poly = ConvexHull(flat)
                margin = float(-(poly.equations[:, :2] @ q + poly.equations[:, 2]).max())
            except QhullError:                      # a sliver face: no area to stand on
                margin = -1.0
            self._stable[face] = margin > self._tol
        return self._stable[face]


_FACES: dict[str, _HullFaces] = {}


def _faces(obj: NovelObject) -> _HullFaces:
    if obj.name not in _FACES:
        if len(_FACES) > 1024:
            _FACES.clear()
        _FACES[obj.name] = _HullFaces(obj)
    return _FACES[obj.name]


def _rotation_between(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Smallest rotation (3, 3) taking unit vector ``u`` onto unit vector ``v``."""
    axis = np.cross(u, v)
    s, c = np.linalg.norm(axis), float(np.clip(u @ v, -1.0, 1.0))
    if s < 1e-12:
        if c > 0:
            return np.eye(3)
        perp = np.eye(3)[int(np.argmin(np.abs(u)))]
        axis = np.cross(u, perp)
        axis /= np.linalg.norm(axis)
        return 2.0 * np.outer(axis, axis) - np.eye(3)
    k = axis / s
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + s * K + (1 - c) * (K @ K)


def rest_on_floor(obj: NovelObject, T, floor: float = 0.0) -> tuple[np.ndarray, bool]:
    """Pose where ``obj`` released at ``T`` comes to rest on the plane z = ``floor``, and whether it tipped.

    Quasi-static (Def 2.5): it lands on the hull face whose outward normal
    points most nearly down; if its centre of mass is over that face it stays
    on it, else it turns onto the stable face closest to pointing down. The
    turn is about the centre of mass, which keeps its x and y.
    """
    instance("obj", obj, NovelObject)
    T = check_pose(T)
    floor = finite_float("floor", floor)
    faces = _faces(obj)
    down = -(faces.normals @ T[:3, :3].T)[:, 2]      # cosine between each world normal and -z
    order = np.argsort(-down, kind="stable")
    face = next((int(f) for f in order if faces.stable(int(f))), int(order[0]))
    tipped = face != int(order[0])
    R_fix = _rotation_between(T[:3, :3] @ faces.normals[face], np.array([0.0, 0.0, -1.0]))
    com = apply_pose(T, obj.center_of_mass[None])[0]
    out = np.eye(4)
    out[:3, :3] = R_fix @ T[:3, :3]
    out[:3, 3] = com + R_fix @ (T[:3, 3] - com)
    out[2, 3] += floor - apply_pose(out, hull_vertices(obj))[:, 2].min()
    return out, tipped


def simulate_place(obj: NovelObject, T_object, goal: bool, where: str = "table", rule: str = "standard",
                   box_xy=None) -> PlaceEffect:
    """Effect of opening the hand with ``obj`` at pose ``T_object`` (already moved by :func:`placed_pose`).

    ``goal`` says whether the place can complete the task (a goal place) or is a
    temporary one; ``where`` is ``"table"`` (floor z = 0) or ``"box"`` (floor
    :data:`BOX_FLOOR`; the hand's position across the box is chosen so the
    object's footprint is centred at ``box_xy``, as the horizontal place
    position is free to suit the robot (Sec. 4.3), and the footprint must fit
    inside the walls); ``rule`` is ``"standard"`` (Sec. 4.2.1) or ``"tight"`` (Sec. 4.3).
    """
    instance("obj", obj, NovelObject)
    T = check_pose(T_object, "T_object").copy()
    goal = boolean("goal", goal)
    one_of("where", where, ("table", "box"))
    one_of("rule", rule, ("standard", "tight"))
    if box_xy is not None or where == "box":
        c = finite_array("box_xy", box_xy, (2,))
    v = apply_pose(T, hull_vertices(obj))
    floor = 0.0
    if where == "box":
        shift = c - 0.5 * (v[:, :2].min(axis=0) + v[:, :2].max(axis=0))
        T[:2, 3] += shift
        v[:, :2] += shift
        floor = BOX_FLOOR
    gap = float(v[:, 2].min()) - floor
    tilt = tilt_deg(T)
    if gap < -PENETRATION:
        return PlaceEffect(False, 0.0, False, "collision", T, tilt, gap)
    if where == "box" and np.any(np.abs(v[:, :2] - c) > 0.5 * BOX_INTERIOR):
        return PlaceEffect(False, 0.0, False, "collision", T, tilt, gap)
    rest, _ = rest_on_floor(obj, T, floor)
    temp_ok = gap <= MAX_GAP
    if not goal:
        return PlaceEffect(False, 0.0, temp_ok, None if temp_ok else "too high", rest, tilt, gap)
    limit = TIGHT_GAP if rule == "tight" else MAX_GAP
    if tilt > MAX_TILT_DEG:
        cause = "upside down" if tilt > _UPSIDE_DOWN_DEG else "sideways"
        return PlaceEffect(False, 0.0, temp_ok, cause, rest, tilt, gap)
    if tilt_deg(rest) > MAX_TILT_DEG:
        return PlaceEffect(False, 0.0, temp_ok, "fell over", rest, tilt, gap)
    if gap <= limit:
        return PlaceEffect(True, 1.0, True, None, rest, tilt, gap)
    reward = float(np.exp(-(gap - TIGHT_GAP) / TIGHT_DECAY)) if rule == "tight" else 0.0
    return PlaceEffect(False, reward, temp_ok, "too high", rest, tilt, gap)
