"""Course tools for grading exercises.

* :mod:`pptutor.grading.core` — checks and the score table;
* :mod:`pptutor.grading.kernel` — a submission run in a separate, controlled kernel;
* :mod:`pptutor.grading.cli` — ``python -m pptutor grade``;
* :func:`grade_here` — the self-check in an exercise notebook's last cell;
* one module per chapter (``problem``, ``tabular_rl``, ...) holding its checks.
"""
from __future__ import annotations


def grade_here(grader: str, namespace: dict, seed: int | None = None) -> None:
    """Run chapter ``grader``'s checks on this notebook's functions and print the table.

    Returns nothing, so the cell shows only the (deterministic) table; use
    :func:`pptutor.grading.local.grade_here` to get the results as objects.
    """
    from pptutor.grading.local import grade_here as _grade_here

    _grade_here(grader, namespace, seed=seed)
