"""The in-notebook self-check: the same checks, run on the live namespace.

The last cell of an exercise notebook calls :func:`grade_here`, which runs
the chapter's checks directly against the functions defined in the
notebook and prints the same table as ``python -m pptutor grade``. It is a
convenience for students: it runs inside their own kernel, so it is only as
trustworthy as that kernel. The command-line grader, which runs the notebook
in a separate process, is the authority.
"""
from __future__ import annotations

import importlib
import signal
import threading
import time
from typing import Any

import numpy as np

from pptutor.grading._kernel_side import decode_args
from pptutor.grading.codec import decode, encode, encode_args
from pptutor.grading.core import CheckFailed, checks_of, format_table, run_checks


class _Timeout(BaseException):
    pass


class LocalStudent:
    """A :class:`~pptutor.grading.core.Student` backed by an in-process namespace.

    Arguments go through the same encoding as to a kernel (copies of arrays,
    ``Code`` evaluated in the namespace, stand-ins built), so checks behave alike.
    """

    def __init__(self, namespace: dict) -> None:
        if not isinstance(namespace, dict):
            raise TypeError(f"namespace must be a dict such as globals(), got {type(namespace).__name__}")
        self.ns = namespace
        self._deadline = float("inf")

    def set_budget(self, seconds: float) -> None:
        self._deadline = time.monotonic() + seconds

    def has(self, name: str) -> bool:
        return callable(self.ns.get(name))

    def call(self, name: str, *args: Any, attrs: tuple[str, ...] | None = None, **kwargs: Any) -> Any:
        return self._run(name, [(args, kwargs)], attrs)[0]

    def call_many(self, name: str, arg_lists: list, attrs: tuple[str, ...] | None = None) -> list:
        return self._run(name, [(tuple(a), {}) for a in arg_lists], attrs)

    def _run(self, name: str, calls: list, attrs) -> list:
        fn = self.ns.get(name)
        if not callable(fn):
            raise CheckFailed(f"no function named {name} is defined (did you run its cell?)")
        remaining = self._deadline - time.monotonic()
        if remaining <= 0:
            raise CheckFailed("ran out of time (the check's time limit was used up)")
        req, resolve = decode_args(encode_args(name, calls, attrs), self.ns)
        use_alarm = threading.current_thread() is threading.main_thread() and remaining < 1e6

        def on_alarm(signum, frame):
            raise _Timeout()

        old = signal.signal(signal.SIGALRM, on_alarm) if use_alarm else None
        if use_alarm:
            signal.setitimer(signal.ITIMER_REAL, remaining)
        values = []
        try:
            for args, kwargs in req["calls"]:
                value = fn(*resolve(args), **resolve(kwargs))
                if attrs is not None:
                    value = {a: getattr(value, a) for a in attrs}
                values.append(encode(value))
        except _Timeout:
            raise CheckFailed(f"{name} did not return within the time limit") from None
        except NotImplementedError:
            raise CheckFailed(f"{name} is not implemented yet (it raises NotImplementedError)") from None
        except CheckFailed:
            raise
        except Exception as exc:
            raise CheckFailed(f"{name} raised {type(exc).__name__}: {exc}") from None
        finally:
            if use_alarm:
                signal.setitimer(signal.ITIMER_REAL, 0)
                signal.signal(signal.SIGALRM, old)
        try:
            return [decode(v) for v in values]
        except (TypeError, ValueError) as exc:
            raise CheckFailed(f"{name} returned something that cannot be graded: {exc}") from None


def load_grader(name: str):
    """Import ``pptutor.grading.<name>`` (only modules of this package are accepted)."""
    if not isinstance(name, str) or not name.isidentifier():
        raise ValueError(f"grader must be a module name under pptutor.grading, got {name!r}")
    return importlib.import_module(f"pptutor.grading.{name}")


def grade_namespace(module, namespace: dict, seed: int | None = None) -> list:
    """Run grader ``module``'s checks on the functions in ``namespace`` (in this process).

    The quick way to try a grader against reference or deliberately wrong
    answers: ``{r.name: r.points for r in grade_namespace(module, {...}, seed=0)}``.
    """
    return run_checks(LocalStudent(namespace), checks_of(module), np.random.default_rng(seed))


def grade_here(grader: str, namespace: dict, seed: int | None = None) -> list:
    """Run the checks of ``pptutor.grading.<grader>`` on ``namespace`` and print the score table."""
    results = grade_namespace(load_grader(grader), namespace, seed=seed)
    print(format_table(results))
    return results
