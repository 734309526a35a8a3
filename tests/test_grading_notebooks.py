"""Every solution notebook earns full marks and every generated exercise zero.

Both are graded exactly as a submission would be: the notebook runs in a
separate kernel and the chapter's checks, drawn on fresh random cases, run
in this process.
"""
from __future__ import annotations

from pathlib import Path

import pytest

from pptutor.grading.cli import grade_notebook

ROOT = Path(__file__).resolve().parents[1]
SOLUTIONS = sorted((ROOT / "solutions").glob("[0-9][0-9]_*.ipynb"))
EXERCISES = sorted((ROOT / "exercises").glob("[0-9][0-9]_*.ipynb"))


@pytest.mark.parametrize("path", SOLUTIONS, ids=[p.name for p in SOLUTIONS])
def test_solution_scores_full_marks(path):
    report = grade_notebook(path)
    assert report.max_score > 0
    failed = [f"{c.name}: {c.message}" for c in report.checks if c.points < c.max_points]
    assert not failed and report.score == report.max_score, (report.seed, failed)
    assert not report.cell_errors, report.cell_errors


@pytest.mark.parametrize("path", EXERCISES, ids=[p.name for p in EXERCISES])
def test_blank_exercise_runs_to_the_end_and_scores_zero(path):
    report = grade_notebook(path)
    assert report.max_score > 0 and report.score == 0, [c.as_dict() for c in report.checks]
    assert all(c.message for c in report.checks)
    assert not any("cell limit" in e or "died" in e for e in report.cell_errors), report.cell_errors
