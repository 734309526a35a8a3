"""What happened in an episode: one :class:`Event` per move-effect action, and the judge's :class:`Outcome`.

The dissertation reports pick-and-place on the real UR5 as success rates
of grasp, temporary place, final place and the entire task, and counts
placement errors by type (Table 4.2: upside down, sideways, fell over,
t > 10; Sec. 5.3.3 lists grasped-a-placed-object, fell off a coaster edge,
slipped in the hand, dropped). Every task here records an :class:`Event`
for each close and open it executes, and :func:`judge_events` turns the
list into those rows.

Kinds of events: ``"grasp"`` (a close), ``"place"`` (an open over a goal
target: a final-placement attempt), ``"temporary place"`` (an open
elsewhere: a non-goal placement, Sec. 4.2.4 fn. 5), ``"no-op"`` (an open
with an empty hand or a close while holding: nothing moves).
"""
from __future__ import annotations

from collections import Counter
from dataclasses import asdict, dataclass, field

from pptutor.checks import accepts, boolean, check_fields, nonneg_int, one_of, positive_int, sequence

#: placement error types of Table 4.2 and the other causes an event can report
FAILURE_CAUSES = (
    "no reachable grasp", "no reachable place", "no path",            # the planner found nothing
    "grasp failed", "grasped a placed object", "grasp too low",       # closing
    "dropped in transfer", "not released",                           # carrying, opening
    "upside down", "sideways", "fell over", "tilted", "missed target", "fell off the table",  # placing
    "hand empty", "already holding",                                  # no-ops
    "t > t_max",                                                      # ran out of steps (Table 4.2's t > 10)
)
#: kinds of :class:`Event`
EVENT_KINDS = ("grasp", "place", "temporary place", "no-op")


@accepts("rewards may be negative", reward="negative")
@accepts("a step index; no work grows with it", t="huge")
@dataclass
class Event:
    """One executed move-effect action (Def. 2.1) and its judged effect.

    ``kind``: "grasp", "place", "temporary place" or "no-op"; ``success`` of
    that kind; ``cause``: None or one of :data:`FAILURE_CAUSES`; ``body``:
    the object grasped or released (None when there was none); ``reward``
    per the task's rule; ``details``: measurements (tilt in degrees, offsets in m).
    """

    t: int
    kind: str
    success: bool
    reward: float = 0.0
    cause: str | None = None
    body: int | None = None
    details: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        check_fields(self)
        nonneg_int("t", self.t)
        one_of("kind", self.kind, EVENT_KINDS)

    def as_dict(self) -> dict:
        return asdict(self)


@accepts("counts of what happened; no work grows with them",
         **{name: "huge" for name in ("grasp_attempts", "grasp_successes", "place_attempts", "place_successes",
                                      "temporary_attempts", "temporary_successes", "objects_placed", "steps")})
@accepts("rewards may be negative", total_reward="negative")
@dataclass
class Outcome:
    """The judge's report of one episode: counts per kind (Table 4.2's rows) and failure causes."""

    grasp_attempts: int = 0
    grasp_successes: int = 0
    place_attempts: int = 0
    place_successes: int = 0
    temporary_attempts: int = 0
    temporary_successes: int = 0
    objects_placed: int = 0
    task_success: bool = False
    steps: int = 0
    total_reward: float = 0.0
    failures: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        check_fields(self)
        for kind in ("grasp", "place", "temporary"):
            n = nonneg_int(f"{kind}_attempts", getattr(self, f"{kind}_attempts"))
            nonneg_int(f"{kind}_successes", getattr(self, f"{kind}_successes"), n)
        nonneg_int("objects_placed", self.objects_placed)
        nonneg_int("steps", self.steps)
        for cause, count in self.failures.items():
            nonneg_int(f"failures[{cause!r}]", count)

    def as_dict(self) -> dict:
        return asdict(self)


@accepts("an episode with no actions yet has all counts zero", events="empty")
@accepts("counts of what happened; no work grows with them", objects_placed="huge", t_max="huge")
def judge_events(events: list[Event], objects_placed: int, goal_reached: bool, t_max: int) -> Outcome:
    """Table 4.2-style counts of ``events``; an unfinished episode of ``t_max`` steps adds "t > t_max"."""
    events = sequence("events", events, of=Event)
    objects_placed = nonneg_int("objects_placed", objects_placed)
    goal_reached = boolean("goal_reached", goal_reached)
    t_max = positive_int("t_max", t_max)
    out = Outcome(objects_placed=int(objects_placed), task_success=bool(goal_reached), steps=len(events))
    causes: Counter = Counter()
    for e in events:
        out.total_reward += float(e.reward)
        if e.kind == "grasp":
            out.grasp_attempts += 1
            out.grasp_successes += int(e.success)
        elif e.kind == "place":
            out.place_attempts += 1
            out.place_successes += int(e.success)
        elif e.kind == "temporary place":
            out.temporary_attempts += 1
            out.temporary_successes += int(e.success)
        if e.cause is not None:
            causes[e.cause] += 1
    if not goal_reached and len(events) >= t_max:
        causes["t > t_max"] += 1
    out.failures = dict(sorted(causes.items()))
    return out


def summarize_outcomes(outcomes: list[Outcome]) -> dict:
    """Rates over episodes as Table 4.2 reports them: successes / attempts per row, task rate per episode.

    Each rate comes with its counts (``k``, ``n``) so that a table can add a
    Wilson interval (:func:`pptutor.stats.wilson_interval`).
    """
    outcomes = sequence("outcomes", outcomes, 1, of=Outcome)
    rows = {}
    for row, k_key, n_key in (("grasp", "grasp_successes", "grasp_attempts"),
                              ("final placement", "place_successes", "place_attempts"),
                              ("temporary placement", "temporary_successes", "temporary_attempts")):
        k = sum(getattr(o, k_key) for o in outcomes)
        n = sum(getattr(o, n_key) for o in outcomes)
        rows[row] = {"k": k, "n": n, "rate": k / n if n else None}
    k = sum(o.task_success for o in outcomes)
    rows["entire task"] = {"k": k, "n": len(outcomes), "rate": k / len(outcomes)}
    failures: Counter = Counter()
    for o in outcomes:
        failures.update(o.failures)
    return {"rows": rows, "failures": dict(sorted(failures.items())),
            "objects_placed_mean": sum(o.objects_placed for o in outcomes) / len(outcomes)}
