"""Checks, and how they are run against a student (the grading model).

A chapter's grader module (``pptutor/grading/<name>.py``) defines
``NOTEBOOK = "NN_slug"`` and a few functions decorated with :func:`check`.
A check receives a :class:`Student` — a handle on the student's notebook —
and a seeded ``numpy.random.Generator`` for fresh random cases. It calls the
student's functions through :meth:`Student.call`, computes the expected
answers itself (in the grader's process), and raises :class:`CheckFailed`
with a message for the student when something is wrong. The score is summed
here, in the grader's process, from those outcomes alone.
"""
from __future__ import annotations

import dataclasses
import inspect
import textwrap
import time
from types import ModuleType
from typing import Any, Callable, Protocol

import numpy as np


class CheckFailed(Exception):
    """Raised by a check (or by a Student call) with a message for the student."""


@dataclasses.dataclass(frozen=True)
class Code:
    """A Python expression evaluated in the student's namespace, e.g. ``Code("np.random.default_rng(0)")``."""

    expr: str


class Student(Protocol):
    """What a check may do with a submission."""

    def call(self, name: str, *args: Any, attrs: tuple[str, ...] | None = None, **kwargs: Any) -> Any:
        """Call the student's function ``name`` and return its decoded result."""

    def call_many(self, name: str, arg_lists: list, attrs: tuple[str, ...] | None = None) -> list:
        """Call ``name(*args)`` for each tuple of positional ``args`` in one round trip; results in order.

        Fails (CheckFailed) as a whole when any of the calls fails.
        """

    def has(self, name: str) -> bool:
        """True when the student's namespace defines a callable ``name``."""

    def set_budget(self, seconds: float) -> None:
        """Start a new time budget shared by the following calls."""


@dataclasses.dataclass(frozen=True)
class Check:
    """One graded check: ``func(student, rng)`` returns on success, raises on failure."""

    name: str
    points: float
    timeout: float
    func: Callable[[Student, np.random.Generator], Any]
    description: str = ""

    def __post_init__(self) -> None:
        if not self.points > 0:
            raise ValueError(f"points must be positive, got {self.points!r}")
        if not self.timeout > 0:
            raise ValueError(f"timeout must be positive, got {self.timeout!r}")


def check(points: float, timeout: float = 30.0, name: str | None = None) -> Callable[[Callable], Check]:
    """Decorator turning ``func(student, rng)`` into a :class:`Check` worth ``points``.

    ``timeout`` (seconds) bounds all of the check's calls into student code together.
    """

    def wrap(func: Callable) -> Check:
        doc = inspect.getdoc(func) or ""
        return Check(name or func.__name__, float(points), float(timeout), func, doc.split("\n")[0])

    return wrap


def checks_of(module: ModuleType) -> list[Check]:
    """The checks a grader module defines, in source order."""
    found = [v for v in vars(module).values() if isinstance(v, Check)]
    if not found:
        raise ValueError(f"grader module {module.__name__} defines no checks")
    return found


def numeric_result(name: str, got: Any, shape: tuple[int, ...] | None = None) -> np.ndarray:
    """``got`` (a student's result) as a float array, or :class:`CheckFailed` naming ``name``.

    With ``shape``, the array must have exactly that shape.
    """
    try:
        arr = np.asarray(got, dtype=float)
    except (TypeError, ValueError):
        raise CheckFailed(f"{name} must return a numeric array, got {type(got).__name__}") from None
    if shape is not None and arr.shape != tuple(shape):
        raise CheckFailed(f"{name} must return an array of shape {tuple(shape)}, got shape {arr.shape}")
    return arr


def finite_result(name: str, got: Any, shape: tuple[int, ...] | None = None) -> np.ndarray:
    """Like :func:`numeric_result`, and every entry must be finite (NaN and inf fail, naming where)."""
    arr = numeric_result(name, got, shape)
    bad = ~np.isfinite(arr)
    if np.any(bad):
        where = np.argwhere(bad)[0].tolist() if arr.ndim else []
        raise CheckFailed(f"{name} returned a non-finite value ({arr[tuple(where)]!r} at index {where})")
    return arr


def within(err: Any, tol: float) -> bool:
    """``err <= tol`` everywhere, written so that NaN never passes (``not (err <= tol)`` is a failure)."""
    return bool(np.all(np.asarray(err, dtype=float) <= tol))


@dataclasses.dataclass
class CheckResult:
    """Outcome of one check, as reported to the student."""

    name: str
    points: float
    max_points: float
    message: str
    seconds: float = 0.0

    def as_dict(self) -> dict:
        return {"name": self.name, "points": self.points, "max": self.max_points,
                "message": self.message}


PASS_MESSAGE = "ok"


def run_checks(student: Student, checks: list[Check], rng: np.random.Generator) -> list[CheckResult]:
    """Run every check against ``student``; one failing check never stops the others.

    Each check gets its own generator spawned from ``rng`` so adding a check
    does not change the cases drawn for the next one.
    """
    results = []
    children = rng.spawn(len(checks))
    for chk, child in zip(checks, children):
        student.set_budget(chk.timeout)
        start = time.monotonic()
        try:
            chk.func(student, child)
        except CheckFailed as exc:
            results.append(CheckResult(chk.name, 0.0, chk.points, str(exc) or "failed"))
        except Exception as exc:  # a surprising result broke the check's own logic
            results.append(CheckResult(chk.name, 0.0, chk.points,
                                       f"unexpected result ({type(exc).__name__}: {exc})"))
        else:
            results.append(CheckResult(chk.name, chk.points, chk.points, PASS_MESSAGE))
        results[-1].seconds = time.monotonic() - start
    return results


def _fmt(x: float) -> str:
    return f"{x:g}"


def format_table(results: list[CheckResult], width: int = 100) -> str:
    """The score table: one row per check (name, points, max, message), then ``score: X/Y``.

    Messages are shown in full, wrapped onto indented continuation lines.
    """
    from pptutor.grading.notebook import clean

    name_w = max([len("check")] + [len(clean(r.name)) for r in results])
    lead = name_w + 2 + 6 + 2 + 4 + 2
    room = max(30, width - lead)
    lines = [f"{'check':<{name_w}}  {'points':>6}  {'max':>4}  message"]
    for r in results:
        msg = clean(r.message) or "-"
        wrapped = textwrap.wrap(msg, room, break_long_words=True, break_on_hyphens=False) or ["-"]
        lines.append(f"{clean(r.name):<{name_w}}  {_fmt(r.points):>6}  {_fmt(r.max_points):>4}  {wrapped[0]}")
        lines += [" " * lead + w for w in wrapped[1:]]
    got = sum(r.points for r in results)
    total = sum(r.max_points for r in results)
    lines.append(f"score: {_fmt(got)}/{_fmt(total)}")
    return "\n".join(lines)
