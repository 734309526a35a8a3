"""A 2D pick-and-place world in pymunk 7: table, polygon objects, parallel-jaw gripper.

The physics check of Defs 2.2 and 2.3 (Gualtieri 2021, Ch. 2). The world is a
vertical plane: x to the right, y up, gravity -y, table top at y = 0, SI units
(metres, kilograms, seconds; 2D masses come from an areal density in kg/m^2).

Grasp trial (:func:`simulate_grasp`): the object floats at rest above the
table with gravity off (standing in for a support we do not model) while the
two round fingertips close along the line through the two requested contacts.
Each finger rides a prismatic joint on the kinematic palm and is driven by a
velocity servo whose force saturates at ``grip_force`` (force control), or by a
position servo towards a target width (position control). Then gravity comes
on, the palm lifts and shakes (translation and rotation). The grasp is rigid
(Def 2.2) when the object's pose relative to the palm never drifts by more
than ``tol_shift`` metres or ``tol_turn`` radians from the start of the close.

Place trial (:func:`simulate_place`): the object is turned so that the chosen
face's outward normal points down, released just above the table, and counted
as stably placed (Def 2.3) if it comes to rest on that face.

pymunk 7 notes: a dynamic body needs a positive mass before ``step`` (we use
shape densities); the friction of a contact is the product of both shapes'
``friction``, so fingers and table use 1.0 and the object carries ``mu``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pymunk

from pymunk.autogeometry import convex_decomposition

from pptutor.checks import accepts, check_fields, finite_array, finite_float, instance, nonneg_int, one_of, \
    positive_float, positive_int, unit_rows

#: longest simulated shaking or settling a trial may ask for (s); pymunk steps at 1/600 s
MAX_SIM_TIME = 60.0
from pptutor.geometry.placement import hull_faces
from pptutor.geometry.polygon2d import face_down_angle, polygon_area_centroid, rotation_2d, triangulate
from pptutor.objects.polygons2d import Polygon2D

GRAVITY = 9.81
DENSITY = 100.0          # kg/m^2: a 5 cm square weighs 0.25 kg, the test shapes 0.05-0.36 kg
FINGER_RADIUS = 0.002    # m, round fingertips
FINGER_MASS = 0.5        # kg (motor inertia included)
MAX_OPENING = 0.10       # m between fingertip surfaces
DT = 1.0 / 500.0         # s
COUPLING_STIFFNESS = 4000.0   # N/m, jaw-symmetry servo (stands in for the linkage)
COUPLING_DAMPING = 120.0      # N s/m
T_CLOSE, T_HOLD, T_LIFT, T_SETTLE = 0.15, 0.1, 0.4, 0.1   # s, phases of a grasp trial


@accepts("zero shaking (amplitude, turn, rate or time) is a lift-only trial; zero tolerances and noise are "
         "exact settings", shake_amplitude="zero", shake_turn="zero", shake_hz="zero", shake_time="zero",
         pose_noise="zero", tol_shift="zero", tol_turn="zero", approach_gap="zero")
@dataclass(frozen=True)
class GripperSettings:
    """Parallel-jaw gripper and trial parameters (SI units)."""

    grip_force: float = 15.0       # N, squeezing force limit per finger
    control: str = "force"         # "force" (velocity servo, force-limited) or "position"
    close_speed: float = 0.1       # m/s finger speed before contact
    approach_gap: float = 0.005    # m between fingertip surface and contact at the start
    lift_height: float = 0.08      # m
    shake_amplitude: float = 0.02  # m, horizontal
    shake_turn: float = 0.3        # rad, palm rotation amplitude
    shake_hz: float = 2.0
    shake_time: float = 0.5        # s (one period at 2 Hz)
    pose_noise: float = 2e-4       # m, seeded palm position noise (its angle gets 10x this in rad)
    tol_shift: float = 0.005       # m
    tol_turn: float = np.radians(5.0)

    def __post_init__(self) -> None:
        one_of("control", self.control, ("force", "position"))
        for name in ("grip_force", "close_speed", "lift_height"):
            positive_float(name, getattr(self, name))
        for name in ("approach_gap", "shake_amplitude", "shake_turn", "shake_hz",
                     "pose_noise", "tol_shift", "tol_turn"):
            finite_float(name, getattr(self, name), 0.0)
        finite_float("shake_time", self.shake_time, 0.0, MAX_SIM_TIME)


@dataclass
class GraspOutcome:
    """Result of a grasp trial; truthy iff the grasp stayed rigid (Def 2.2)."""

    rigid: bool
    max_shift: float           # m, largest drift of the object in the palm frame
    max_turn: float            # rad
    contact_made: bool         # both fingers touched the object during the close
    frames: list = field(default_factory=list)   # recorded snapshots (see _snapshot)

    def __post_init__(self) -> None:
        check_fields(self)
        finite_float("max_shift", self.max_shift, 0.0)
        finite_float("max_turn", self.max_turn, 0.0)

    def __bool__(self) -> bool:
        return self.rigid


def _space() -> pymunk.Space:
    space = pymunk.Space()
    space.iterations = 30
    space.collision_slop = 1e-4
    space.gravity = (0.0, 0.0)
    return space


def _add_table(space: pymunk.Space) -> pymunk.Segment:
    table = pymunk.Segment(space.static_body, (-1.0, -0.01), (1.0, -0.01), 0.01)
    table.friction = 1.0
    space.add(table)
    return table


def _add_object(space: pymunk.Space, obj: Polygon2D, mu: float, position, angle: float) -> pymunk.Body:
    body = pymunk.Body()
    body.position = tuple(position)
    body.angle = float(angle)
    shapes = []
    for tri in convex_pieces(obj):
        s = pymunk.Poly(body, [tuple(p) for p in tri])
        s.density = DENSITY
        s.friction = float(mu)
        shapes.append(s)
    space.add(body, *shapes)
    return body


def convex_pieces(obj: Polygon2D) -> list[np.ndarray]:
    """Convex pieces whose union is ``obj`` (pymunk's ``Poly`` is always convex).

    pymunk's approximate convex decomposition gives few, fat pieces; thin
    sliver triangles from ear clipping make the contact solver push fingers
    along interior edges. Falls back to ear clipping if the pieces' total area
    misses the polygon's by more than 0.1 %.
    """
    _check_obj(obj)
    if obj.convex:
        return [obj.vertices]
    line = [tuple(p) for p in obj.vertices] + [tuple(obj.vertices[0])]
    pieces = [np.array(part[:-1] if tuple(part[0]) == tuple(part[-1]) else part, dtype=float)
              for part in convex_decomposition(line, 1e-6)]
    total = sum(abs(polygon_area_centroid(p)[0]) for p in pieces if len(p) >= 3)
    if abs(total - obj.area) > 1e-3 * obj.area:
        return triangulate(obj.vertices)
    return [p for p in pieces if len(p) >= 3]


def _check_obj(obj) -> None:
    if not isinstance(obj, Polygon2D):
        raise TypeError(f"obj must be a Polygon2D, got {type(obj).__name__}")


def _check_mu(mu) -> float:
    return finite_float("mu", mu, 0.0)


def _contacts(grasp) -> tuple[np.ndarray, np.ndarray]:
    if hasattr(grasp, "p1") and hasattr(grasp, "p2"):
        p1, p2 = grasp.p1, grasp.p2
    else:
        try:
            p1, p2 = grasp
        except (TypeError, ValueError):
            raise TypeError("grasp must have p1, p2 attributes or be a pair (p1, p2)") from None
    p1, p2 = finite_array("grasp p1", p1, (2,)), finite_array("grasp p2", p2, (2,))
    if np.linalg.norm(p2 - p1) < 1e-6:
        raise ValueError("grasp contacts coincide")
    return p1, p2


def _snapshot(t: float, palm, fingers, body) -> dict:
    return {"t": round(t, 4), "palm": (*palm.position, palm.angle),
            "fingers": [tuple(f.position) for f in fingers],
            "object": (*body.position, body.angle)}


def palm_schedule(s: GripperSettings) -> tuple[np.ndarray, np.ndarray]:
    """Times (s) and palm velocities (vx, vy, omega) per step of a grasp trial.

    Phases: close with gravity off (``T_CLOSE``), hold with gravity on
    (``T_HOLD``), lift by ``lift_height`` (``T_LIFT``), shake for
    ``shake_time``, settle (``T_SETTLE``). Velocity profiles start and end at
    zero, so the palm never jerks; the shake returns the palm to where it began.
    """
    instance("s", s, GripperSettings)
    total = T_CLOSE + T_HOLD + T_LIFT + s.shake_time + T_SETTLE
    t = np.arange(int(round(total / DT))) * DT
    vel = np.zeros((t.size, 3))
    tl = t - (T_CLOSE + T_HOLD)
    lift = (tl >= 0) & (tl < T_LIFT)
    vel[lift, 1] = s.lift_height / T_LIFT * (1 - np.cos(2 * np.pi * tl[lift] / T_LIFT))
    ts = tl - T_LIFT
    shake = (ts >= 0) & (ts < s.shake_time)
    w = 2 * np.pi * s.shake_hz
    vel[shake, 0] = s.shake_amplitude * w * np.sin(w * ts[shake])
    vel[shake, 2] = s.shake_turn * w * np.sin(w * ts[shake])
    return t, vel


@accepts("a frictionless finger (mu = 0) is a valid trial", mu="zero")
def simulate_grasp(obj: Polygon2D, grasp, mu: float, seed: int,
                   settings: GripperSettings | None = None,
                   record_every: int | None = None) -> GraspOutcome:
    """Close the gripper on contacts ``grasp`` (object frame), lift and shake; rigid?

    ``grasp``: anything with ``p1`` and ``p2`` (metres, object frame), or a pair
    of points. ``mu``: object-finger friction coefficient. ``seed`` draws the
    small palm pose perturbation. ``record_every``: keep a snapshot every that
    many steps (for drawing a filmstrip). See the module docstring for phases.
    """
    _check_obj(obj)
    s = settings or GripperSettings()
    if not isinstance(s, GripperSettings):
        raise TypeError(f"settings must be a GripperSettings, got {type(s).__name__}")
    if record_every is not None:
        record_every = positive_int("record_every", record_every)
    mu = _check_mu(mu)
    p1, p2 = _contacts(grasp)
    rng = np.random.default_rng(nonneg_int("seed", seed))
    space = _space()
    _add_table(space)
    home = np.array([0.0, 0.25])
    body = _add_object(space, obj, mu, home, 0.0)

    half = 0.5 * np.linalg.norm(p2 - p1)
    start = half + FINGER_RADIUS + s.approach_gap
    if 2 * (start - FINGER_RADIUS) > MAX_OPENING:
        raise ValueError(f"grasp needs an opening of {2 * half:.3f} m, more than {MAX_OPENING} m")
    u = (p2 - p1) / (2 * half)
    palm = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    palm.position = tuple(home + 0.5 * (p1 + p2) + rng.normal(0, s.pose_noise, 2))
    palm.angle = float(np.arctan2(u[1], u[0]) + rng.normal(0, s.pose_noise * 10))
    space.add(palm)
    fingers, sides = [], (-1.0, 1.0)     # finger 1 at -x of the palm, finger 2 at +x
    group = pymunk.ShapeFilter(group=1)
    for side in sides:
        f = pymunk.Body(FINGER_MASS, pymunk.moment_for_circle(FINGER_MASS, 0, FINGER_RADIUS))
        f.position = palm.local_to_world((side * start, 0.0))
        f.angle = palm.angle
        tip = pymunk.Circle(f, FINGER_RADIUS)
        tip.friction, tip.filter = 1.0, group
        groove = pymunk.GrooveJoint(palm, f, (side * (MAX_OPENING / 2 + FINGER_RADIUS), 0.0),
                                    (0.0, 0.0), (0.0, 0.0))
        gear = pymunk.GearJoint(palm, f, 0.0, 1.0)
        space.add(f, tip, groove, gear)
        fingers.append(f)

    times, schedule = palm_schedule(s)
    d0, a0 = (body.position - palm.position).rotated(-palm.angle), body.angle - palm.angle
    touched = [False, False]
    max_shift = max_turn = 0.0
    frames = []
    k_c, c_c, grip_max = COUPLING_STIFFNESS, COUPLING_DAMPING, s.grip_force
    f1, f2 = fingers
    k_gravity = int(round(T_CLOSE / DT))
    closing = s.control == "force"
    for k, (t, (vx, vy, om)) in enumerate(zip(times.tolist(), schedule.tolist())):
        if k == k_gravity:
            space.gravity = (0.0, -GRAVITY)
        palm.velocity = (vx, vy)
        palm.angular_velocity = om
        ang = palm.angle
        ax, ay = math.cos(ang), math.sin(ang)
        px, py = palm.position
        (x1, y1), (x2, y2) = f1.position, f2.position
        x1, x2 = (x1 - px) * ax + (y1 - py) * ay, (x2 - px) * ax + (y2 - py) * ay
        # fingers sit on the palm's axis, so the palm's rotation adds nothing along it
        vp = vx * ax + vy * ay
        v1, v2 = f1.velocity.dot((ax, ay)) - vp, f2.velocity.dot((ax, ay)) - vp
        # the jaws are mechanically coupled in a real gripper: servo their midpoint to the palm
        centring = -k_c * 0.5 * (x1 + x2) - c_c * 0.5 * (v1 + v2)
        if closing:     # velocity servo whose force saturates at grip_force
            g1 = grip_max * min(1.0, max(-1.0, (s.close_speed - v1) / (0.2 * s.close_speed)))
            g2 = grip_max * min(1.0, max(-1.0, (s.close_speed + v2) / (0.2 * s.close_speed)))
        else:           # stiff, damped position servo to a closed width
            g1 = min(grip_max, max(-grip_max, -2000.0 * x1 - 60.0 * v1))
            g2 = min(grip_max, max(-grip_max, 2000.0 * x2 + 60.0 * v2))
        f1.force = ((g1 + centring) * ax, (g1 + centring) * ay)
        f2.force = ((centring - g2) * ax, (centring - g2) * ay)
        space.step(DT)
        if not (touched[0] and touched[1]):
            for i, f in enumerate(fingers):
                hits: list = []
                f.each_arbiter(hits.append)
                touched[i] = touched[i] or bool(hits)
        bx, by = body.position
        px, py = palm.position
        ang = palm.angle
        c, sn = math.cos(ang), math.sin(ang)
        dx, dy = bx - px, by - py
        shift = math.hypot(c * dx + sn * dy - d0[0], -sn * dx + c * dy - d0[1])
        max_shift = max(max_shift, shift)
        turn = (body.angle - ang - a0 + math.pi) % (2 * math.pi) - math.pi
        max_turn = max(max_turn, abs(turn))
        if record_every and k % record_every == 0:
            frames.append(_snapshot(t, palm, fingers, body))
    rigid = all(touched) and max_shift <= s.tol_shift and max_turn <= s.tol_turn
    return GraspOutcome(bool(rigid), max_shift, max_turn, all(touched), frames)


@accepts("a frictionless table (mu = 0) and a release at table height (drop_height = 0) are valid settings",
         mu="zero", drop_height="zero")
def simulate_place(obj: Polygon2D, face, seed: int, mu: float = 0.5,
                   angle_noise: float = np.radians(1.0), drop_height: float = 5e-4,
                   settle_time: float = 2.0) -> bool:
    """Release ``obj`` just above the table with ``face`` (outward unit normal, object
    frame, a hull face) pointing down; True iff it comes to rest on that face (Def 2.3).

    ``seed`` draws a uniform tilt in [-angle_noise, angle_noise] radians, the
    imprecision of a real release, which starts ``drop_height`` metres above the
    table. After ``settle_time`` seconds the object rests on the face when that
    face is, of all hull faces, the one pointing most nearly straight down and
    the object has stopped turning.
    """
    _check_obj(obj)
    mu = _check_mu(mu)
    angle_noise = finite_float("angle_noise", angle_noise, 0.0)
    drop_height = finite_float("drop_height", drop_height, 0.0)
    settle_time = positive_float("settle_time", settle_time, MAX_SIM_TIME)
    face = unit_rows("face", face, shape=(2,))
    target = face_down_angle(face)
    faces = hull_faces(obj.vertices)
    chosen = int(np.argmax([f.normal @ np.asarray(face, float) for f in faces]))
    if faces[chosen].normal @ np.asarray(face, float) < 1 - 1e-6:
        raise ValueError(f"face must be the normal of a convex-hull face of obj, got {face!r}")
    rng = np.random.default_rng(nonneg_int("seed", seed))
    angle = target + rng.uniform(-angle_noise, angle_noise)
    space = _space()
    space.gravity = (0.0, -GRAVITY)
    _add_table(space)
    lowest = float((obj.vertices @ rotation_2d(angle).T)[:, 1].min())
    body = _add_object(space, obj, mu, (0.0, -lowest + drop_height), angle)
    for _ in range(int(round(settle_time / DT))):
        space.step(DT)
    down = [float((rotation_2d(body.angle) @ f.normal)[1]) for f in faces]
    return bool(int(np.argmin(down)) == chosen and abs(body.angular_velocity) < 0.05)
