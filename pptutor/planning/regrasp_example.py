"""The block regrasp example of Gualtieri 2021, Sec. 2.3.1 (Fig. 2.2), as a toy.

A rectangular block must end up standing on its small end at the end of a
row of blocks. Where it starts (lying in the middle of a row) the only grasp
that avoids the table and the neighbours closes the fingers on the two small
ends; standing at the goal, that grasp would put a finger under the block.
No single grasp works at both poses, so the robot must place the block
somewhere else first and grasp it again: a *regrasp* (Def. 2.6). With one
pick and one place only, the problem is pick-and-place (Def. 2.7).

Def. 2.6 asks for the plan that succeeds with the highest probability, not
the shortest one. With independent grasp and place successes the plan's
probability is a product (Eq. 6.1); its negative log is a sum of
non-negative edge costs (Eq. 6.2), so the most probable plan is a shortest
path under those costs (:func:`most_probable_regrasp_sequence`, Dijkstra).

The block's sizes (4 x 4 x 12 cm) and the 14 cm gripper opening are ours: the
dissertation's Fig. 2.2 gives none.

Everything here is discrete and combinatorial on purpose: a grasp is named by
the pair of opposite block faces the fingers touch and the face the palm comes
through; a placement by the face resting on the table and the faces touching
neighbours. A grasp is feasible at a placement when no finger and not the palm
needs to be where the table or a neighbour is, and the block fits between the
open fingers. The real regrasp graph (continuous poses, collision checks, A*)
is built in the regrasp-planning chapter (Sec. 6.2.2, Alg. 6.1).

Object frame: the block's centre is the origin, its edges lie along x, y, z
with lengths ``size`` (m). Faces are named by their outward normal: "+x", ...
"""
from __future__ import annotations

import heapq
import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from pptutor.checks import accepts, bool_array, finite_array, instance, integer, one_of, positive_float, sequence, text
from pptutor.geometry.placement import stable_placements

FACES: tuple[str, ...] = ("+x", "-x", "+y", "-y", "+z", "-z")
AXES: tuple[str, ...] = ("x", "y", "z")
_FACE_NORMALS = {f: np.eye(3)[AXES.index(f[1])] * (1.0 if f[0] == "+" else -1.0) for f in FACES}
_ANY_PLACEMENTS = "any number of placements: an extra column is one more placement the search may use"
_EMPTY_PLAN = "an empty plan (start == goal) succeeds with probability 1"


def _block(block) -> "Block":
    return instance("block", block, Block)


def _grasp(grasp, name: str = "grasp") -> "Grasp":
    return instance(name, grasp, Grasp)


def _placement(placement, name: str = "placement") -> "Placement":
    return instance(name, placement, Placement)


def _plan(plan, name: str = "plan") -> list[tuple[int, int]]:
    """``plan`` as a list of (grasp, placement) int pairs (ranges are the caller's check)."""
    out = []
    for n, step in enumerate(sequence(name, plan)):
        if isinstance(step, (str, bytes)) or not hasattr(step, "__len__") or len(step) != 2:
            raise TypeError(f"{name}[{n}] must be a (grasp, placement) pair of ints, got {step!r}")
        out.append((integer(f"{name}[{n}][0]", step[0], 0), integer(f"{name}[{n}][1]", step[1], 0)))
    return out


def face_normal(face: str) -> np.ndarray:
    """Outward unit normal (object frame) of the block face named ``face``."""
    return _FACE_NORMALS[one_of("face", face, FACES)].copy()


def face_from_normal(normal) -> str:
    """Name of the block face whose outward normal is ``normal`` (an axis direction)."""
    n = finite_array("normal", normal, (3,))
    for f, m in _FACE_NORMALS.items():
        if np.allclose(n, m, atol=1e-6):
            return f
    raise ValueError(f"normal must be (close to) a coordinate axis direction, got {normal!r}")


@dataclass(frozen=True)
class Block:
    """A rectangular block; ``size`` is its (x, y, z) edge lengths in metres (default: ours, 4 x 4 x 12 cm)."""

    size: tuple[float, float, float] = (0.04, 0.04, 0.12)

    def __post_init__(self) -> None:
        s = finite_array("size", self.size, (3,))
        if np.any(s <= 0):
            raise ValueError(f"size must be three positive lengths in m, got {self.size!r}")

    def corners(self) -> np.ndarray:
        """The 8 corners, shape (8, 3), in the object frame (m)."""
        h = np.asarray(self.size, dtype=float) / 2
        return np.array([[x, y, z] for x in (-h[0], h[0]) for y in (-h[1], h[1])
                         for z in (-h[2], h[2])])


@dataclass(frozen=True)
class Grasp:
    """Parallel-jaw grasp on a block: fingers on the two faces normal to
    ``closing_axis``, palm on the ``palm_face`` side (the approach direction)."""

    closing_axis: str
    palm_face: str

    def __post_init__(self) -> None:
        one_of("closing_axis", self.closing_axis, AXES)
        if self.palm_face not in FACES or self.palm_face[1] == self.closing_axis:
            raise ValueError(f"palm_face must be a face not normal to the closing axis, "
                             f"got {self.palm_face!r} with closing_axis {self.closing_axis!r}")

    @property
    def finger_faces(self) -> tuple[str, str]:
        return ("+" + self.closing_axis, "-" + self.closing_axis)

    @property
    def name(self) -> str:
        return f"close {self.closing_axis}, palm {self.palm_face}"


@dataclass(frozen=True)
class Placement:
    """The block at rest on the table: ``down_face`` touches the table,
    ``blocked_faces`` touch neighbouring objects (nothing may go there)."""

    name: str
    down_face: str
    blocked_faces: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        text("name", self.name)
        instance("blocked_faces", self.blocked_faces, tuple, "tuple of face names")
        for arg, f in (("down_face", self.down_face), *((f"blocked_faces[{i}]", f)
                                                         for i, f in enumerate(self.blocked_faces))):
            if not (isinstance(f, str) and f in FACES):
                raise ValueError(f"{arg} must be one of the block faces {FACES}, got {f!r} in placement {self.name!r}")

    @property
    def occupied_faces(self) -> frozenset[str]:
        return frozenset((self.down_face, *self.blocked_faces))


def placement_pose(block: Block, placement: Placement) -> np.ndarray:
    """World pose (4 x 4; z up, table top z = 0) of ``block`` resting in ``placement``.

    The down face points along -z and the block's bottom touches z = 0, centred
    over the origin. With neighbours, the first blocked face points along +y,
    so a row of blocks runs along y; without, the block's longest horizontal
    edge runs along x.
    """
    _block(block), _placement(placement)
    down = face_normal(placement.down_face)
    size = np.asarray(block.size, dtype=float)
    if placement.blocked_faces:
        side = face_normal(placement.blocked_faces[0])
        frame, world = [np.cross(down, side), side, down], np.array([[1, 0, 0], [0, 1, 0], [0, 0, -1]], float)
    else:
        free = [a for a in range(3) if abs(down[a]) < 0.5]
        side = np.eye(3)[max(free, key=lambda a: size[a])]
        frame, world = [side, np.cross(down, side), down], np.array([[1, 0, 0], [0, -1, 0], [0, 0, -1]], float)
    T = np.eye(4)
    T[:3, :3] = world.T @ np.array(frame)           # R @ frame[i] = world[i]
    T[2, 3] = float(size @ np.abs(down)) / 2
    return T


def neighbour_poses(block: Block, placement: Placement) -> list[np.ndarray]:
    """World poses of same-sized blocks touching each of ``placement``'s blocked faces."""
    _block(block), _placement(placement)
    T = placement_pose(block, placement)
    size = np.asarray(block.size, dtype=float)
    out = []
    for f in placement.blocked_faces:
        n = face_normal(f)
        N = T.copy()
        N[:3, 3] += T[:3, :3] @ (n * float(size @ np.abs(n)))
        out.append(N)
    return out


def grasp_points(block: Block, grasp: Grasp, palm_offset: float = 0.03) -> np.ndarray:
    """Object-frame points (3, 3) of a grasp: the two finger contacts (centres of the
    finger faces) and a point ``palm_offset`` m outside the palm face's centre."""
    _block(block), _grasp(grasp)
    size = np.asarray(block.size, dtype=float) / 2
    f1, f2 = (face_normal(f) * size for f in grasp.finger_faces)
    n = face_normal(grasp.palm_face)
    return np.array([f1, f2, n * (size + positive_float("palm_offset", palm_offset))])


def block_grasps() -> list[Grasp]:
    """All 12 face grasps of a block: 3 closing axes x 4 palm sides."""
    return [Grasp(a, f) for a in AXES for f in FACES if f[1] != a]


def temporary_placements(block: Block, com=None) -> list[Placement]:
    """One free-standing placement per stable face of ``block`` (Def. 2.5).

    The stable faces come from :func:`pptutor.geometry.placement.stable_placements`
    on the block's corners with centre of mass ``com`` (default: the centre,
    uniform density as Def. 2.1 assumes); every face of a centred block is stable.
    """
    _block(block)
    c = np.zeros(3) if com is None else finite_array("com", com, (3,))
    normals = stable_placements(block.corners(), c)
    faces = sorted((face_from_normal(n) for n in normals), key=FACES.index)
    return [Placement(f"temporary, on {f}", f) for f in faces]


def fig22_placements(block: Block | None = None) -> list[Placement]:
    """Start, goal and temporary placements of the Fig. 2.2 scene.

    * start: lying on its ``-x`` side in the middle of a row; neighbours
      touch the long ``+y`` and ``-y`` sides.
    * goal: standing on its ``-z`` end at the end of a row; one neighbour
      touches ``+y``.
    * then one temporary placement per stable face, in free space.
    """
    if block is not None:
        _block(block)
    start = Placement("start (in a row)", "-x", ("+y", "-y"))
    goal = Placement("goal (end of row, upright)", "-z", ("+y",))
    return [start, goal, *temporary_placements(block or Block())]


def grasp_feasible(block: Block, grasp: Grasp, placement: Placement,
                   max_opening: float = 0.14) -> bool:
    """True iff ``grasp`` can be made on ``block`` resting in ``placement``.

    The block's width between the fingers must be at most ``max_opening`` (m),
    and neither finger nor the palm may be on a face touching the table or a
    neighbour. Fingers on opposite parallel faces of a box are antipodal for
    any friction coefficient (Def. 2.4), so width and access are all that matter.
    """
    _block(block), _grasp(grasp), _placement(placement)
    max_opening = positive_float("max_opening", max_opening)
    width = block.size[AXES.index(grasp.closing_axis)]
    if width > max_opening:
        return False
    used = {*grasp.finger_faces, grasp.palm_face}
    return not (used & placement.occupied_faces)


def feasibility_table(block: Block, grasps: list[Grasp], placements: list[Placement],
                      max_opening: float = 0.14) -> np.ndarray:
    """Boolean array (n_grasps, n_placements): which grasp works at which placement."""
    _block(block)
    grasps = sequence("grasps", grasps, of=Grasp)
    placements = sequence("placements", placements, of=Placement)
    if not grasps or not placements:
        raise ValueError("grasps and placements must be non-empty lists")
    positive_float("max_opening", max_opening)
    return np.array([[grasp_feasible(block, g, p, max_opening) for p in placements]
                     for g in grasps], dtype=bool)


def _check_table(table, start: int, goal: int) -> np.ndarray:
    t = np.asarray(table)
    if t.ndim != 2 or t.dtype != bool or t.size == 0:
        raise ValueError(f"table must be a non-empty 2D bool array (grasps x placements), "
                         f"got dtype {t.dtype} shape {t.shape}")
    for name, v in (("start", start), ("goal", goal)):
        integer(name, v, 0, t.shape[1] - 1)
    return t


@accepts(_ANY_PLACEMENTS, table="shape")
def regrasp_needed(table, start: int, goal: int) -> bool:
    """True iff no grasp is feasible at both ``start`` and ``goal`` placements,
    so a single pick-and-place (Def. 2.7) cannot solve the task."""
    t = _check_table(table, start, goal)
    return not bool(np.any(t[:, start] & t[:, goal]))


@accepts(_ANY_PLACEMENTS, table="shape")
def shortest_regrasp_sequence(table, start: int, goal: int) -> list[tuple[int, int]] | None:
    """Fewest pick-places taking the object from placement ``start`` to ``goal``.

    One pick-place step ``(g, q)`` grasps with ``g`` at the current placement
    and puts the object down at ``q``; ``g`` must be feasible at both. Breadth-
    first search over placements, lowest indices first, so the answer is
    deterministic. Returns ``[]`` when ``start == goal`` and ``None`` when the
    goal cannot be reached.
    """
    t = _check_table(table, start, goal)
    if start == goal:
        return []
    parent: dict[int, tuple[int, int]] = {}   # placement -> (previous placement, grasp)
    seen = {start}
    queue = deque([start])
    while queue:
        p = queue.popleft()
        for q in range(t.shape[1]):
            if q in seen:
                continue
            common = np.flatnonzero(t[:, p] & t[:, q])
            if common.size == 0:
                continue
            parent[q] = (p, int(common[0]))
            seen.add(q)
            if q == goal:
                return _unwind(parent, start, goal)
            queue.append(q)
    return None


def _unwind(parent: dict[int, tuple[int, int]], start: int, goal: int) -> list[tuple[int, int]]:
    """The (grasp, placement) steps from ``start`` to ``goal`` recorded in ``parent``
    (placement -> (previous placement, grasp))."""
    steps, q = [], goal
    while q != start:
        prev, g = parent[q]
        steps.append((g, q))
        q = prev
    return steps[::-1]


def _probabilities(name: str, value, n: int | None = None, what: str = "") -> np.ndarray:
    p = finite_array(name, value, (None,))
    if n is not None and p.shape != (n,):
        raise ValueError(f"{name} must hold one probability per {what} ({n},), got shape {p.shape}")
    if np.any((p < 0) | (p > 1)):
        raise ValueError(f"{name} must hold probabilities in [0, 1], got {np.round(p, 4).tolist()}")
    return p


@accepts(_EMPTY_PLAN, plan="empty")
def plan_probability(plan: list[tuple[int, int]], grasp_prob, place_prob) -> float:
    """Eq. 6.1: the product of the success probabilities of every grasp and every place in ``plan``.

    ``grasp_prob[g]`` is the probability that grasp ``g`` is rigid (Def 2.2) and
    ``place_prob[q]`` that placing at ``q`` is stable (Def 2.3), taken as
    independent events, as the dissertation does.
    """
    plan = _plan(plan)
    g = _probabilities("grasp_prob", grasp_prob)
    q = _probabilities("place_prob", place_prob)
    for n, (i, j) in enumerate(plan):
        if i >= len(g) or j >= len(q):
            raise ValueError(f"plan[{n}] = {(i, j)} indexes outside grasp_prob ({len(g)}) or place_prob ({len(q)})")
    return float(np.prod([g[i] * q[j] for i, j in plan])) if plan else 1.0


def most_probable_regrasp_sequence(table, start: int, goal: int, grasp_prob, place_prob
                                   ) -> tuple[list[tuple[int, int]] | None, float]:
    """The pick-place sequence of highest success probability (Def. 2.6), and that probability.

    Edge costs are Eq. 6.2's negative logs: the step ``(g, q)`` from the
    current placement costs ``-log grasp_prob[g] - log place_prob[q]``, so a
    plan's total cost is ``-log`` of :func:`plan_probability`. The costs are
    non-negative, so Dijkstra's algorithm over placements finds the cheapest
    plan; among equally probable plans it keeps the one found first (lowest
    indices). Returns ``([], 1.0)`` when ``start == goal`` and ``(None, 0.0)``
    when no plan has positive probability.
    """
    t = _check_table(table, start, goal)
    gp = _probabilities("grasp_prob", grasp_prob, t.shape[0], "row of table")
    pp = _probabilities("place_prob", place_prob, t.shape[1], "column of table")
    with np.errstate(divide="ignore"):
        g_cost, p_cost = -np.log(gp), -np.log(pp)
    best = {start: 0.0}
    parent: dict[int, tuple[int, int]] = {}
    heap = [(0.0, start)]
    done: set[int] = set()
    while heap:
        cost, p = heapq.heappop(heap)
        if p in done:
            continue
        done.add(p)
        if p == goal:
            break
        for q in range(t.shape[1]):
            common = np.flatnonzero(t[:, p] & t[:, q])
            if q == p or q in done or common.size == 0:
                continue
            g = int(common[np.argmin(g_cost[common])])
            c = cost + g_cost[g] + p_cost[q]
            if math.isfinite(c) and c < best.get(q, math.inf):
                best[q], parent[q] = c, (p, g)
                heapq.heappush(heap, (c, q))
    if goal not in done:
        return None, 0.0
    plan = _unwind(parent, start, goal)
    return plan, plan_probability(plan, gp, pp)


def table_text(table, grasp_names: list[str], place_names: list[str]) -> str:
    """The feasibility table as aligned text: one row per grasp, 'x' = feasible."""
    t = bool_array("table", table, (None, None))
    grasp_names = sequence("grasp_names", grasp_names, 1, of=str)
    place_names = sequence("place_names", place_names, 1, of=str)
    if t.shape != (len(grasp_names), len(place_names)):
        raise ValueError(f"table shape {t.shape} does not match len(grasp_names) {len(grasp_names)} "
                         f"and len(place_names) {len(place_names)}")
    w = max(len(g) for g in grasp_names)
    head = " " * w + " | " + " ".join(f"P{j}" for j in range(len(place_names)))
    rows = [head, "-" * len(head)]
    for g, row in zip(grasp_names, t):
        rows.append(g.ljust(w) + " | " + " ".join(" x" if v else " ." for v in row))
    rows.append("")
    rows += [f"P{j}: {n}" for j, n in enumerate(place_names)]
    return "\n".join(rows)


def effector_actions(plan: list[tuple[int, int]], grasps: list[Grasp], placements: list[Placement],
                     start: int) -> list[str]:
    """The plan as move-binary-effect actions (Def. 2.1): each pick-place step is
    *move to a grasp pose, close* then *move to a place pose, open*; the text also
    gives the effector status after each operation."""
    plan = _plan(plan)
    grasps = sequence("grasps", grasps, of=Grasp)
    placements = sequence("placements", placements, 1, of=Placement)
    out, here = [], integer("start", start, 0, len(placements) - 1)
    for g, q in plan:
        if not (0 <= g < len(grasps) and 0 <= q < len(placements)):
            raise ValueError(f"plan step {(g, q)} indexes outside grasps or placements")
        out.append(f"move to grasp [{grasps[g].name}] on the block at {placements[here].name}; "
                   f"close -> holding")
        out.append(f"move so the block is at {placements[q].name}; open -> empty")
        here = q
    return out
