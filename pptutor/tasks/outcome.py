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

#: placement error types of Table 4.2 and the other causes an event can report
FAILURE_CAUSES = (
    "no reachable grasp", "no reachable place", "no path",            # the planner found nothing
    "grasp failed", "grasped a placed object", "grasp too low",       # closing
    "dropped in transfer", "not released",                           # carrying, opening
    "upside down", "sideways", "fell over", "tilted", "missed target", "fell off the table",  # placing
    "hand empty", "already holding",                                  # no-ops
    "t > t_max",                                                      # ran out of steps (Table 4.2's t > 10)
)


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

    def as_dict(self) -> dict:
        return asdict(self)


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

    def as_dict(self) -> dict:
        return asdict(self)


def judge_events(events: list[Event], objects_placed: int, goal_reached: bool, t_max: int) -> Outcome:
    """Table 4.2-style counts of ``events``; an unfinished episode of ``t_max`` steps adds "t > t_max"."""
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
    if not outcomes:
        raise ValueError("outcomes must not be empty")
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
