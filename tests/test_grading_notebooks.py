"""Every solution notebook earns full marks and every generated exercise zero.

Both are graded exactly as a class would be, in one batch: ``grade_command`` over
the two folders, two worker processes, each notebook in its own sandboxed kernel,
the chapter's checks drawn on fresh random cases in the worker. Where the sandbox
cannot start (a machine without bubblewrap) the course's own notebooks are graded
without it, as ``--no-sandbox`` would, unless PPTUTOR_REQUIRE_SANDBOX=1 (CI).
"""
from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from pptutor.grading.cli import grade_command
from pptutor.grading.sandbox import sandbox_problem

ROOT = Path(__file__).resolve().parents[1]
SOLUTIONS = sorted((ROOT / "solutions").glob("[0-9][0-9]_*.ipynb"))
EXERCISES = sorted((ROOT / "exercises").glob("[0-9][0-9]_*.ipynb"))


@pytest.fixture(scope="module")
def graded(tmp_path_factory) -> dict[str, dict]:
    """'solutions/NAME' or 'exercises/NAME' -> report row, all graded in one batch."""
    out = tmp_path_factory.mktemp("course") / "grades.json"
    trusted_without_sandbox = bool(sandbox_problem()) and not os.environ.get("PPTUTOR_REQUIRE_SANDBOX")
    grade_command([str(ROOT / "solutions"), str(ROOT / "exercises")], json_path=str(out), jobs=2, quiet=True,
                  no_sandbox=trusted_without_sandbox)
    rows = {}
    for row in json.loads(out.read_text()):
        path = Path(row["notebook"])
        rows[f"{path.parent.name}/{path.name}"] = row
    return rows


def _row(graded: dict, folder: str, path: Path) -> dict:
    key = f"{folder}/{path.name}"
    assert key in graded, sorted(graded)
    row = graded[key]
    assert not row["error"], row["error"]
    return row


@pytest.mark.parametrize("path", SOLUTIONS, ids=[p.name for p in SOLUTIONS])
def test_solution_scores_full_marks(graded, path):
    row = _row(graded, "solutions", path)
    assert row["max_score"] > 0
    failed = [f"{c['name']}: {c['message']}" for c in row["checks"] if c["points"] < c["max"]]
    assert not failed and row["score"] == row["max_score"], (row["seed"], failed)
    assert not row["cell_errors"], row["cell_errors"]


@pytest.mark.parametrize("path", EXERCISES, ids=[p.name for p in EXERCISES])
def test_blank_exercise_runs_to_the_end_and_scores_zero(graded, path):
    row = _row(graded, "exercises", path)
    assert row["max_score"] > 0 and row["score"] == 0, row["checks"]
    assert all(c["message"] for c in row["checks"])
    assert not any("cell limit" in e or "died" in e for e in row["cell_errors"]), row["cell_errors"]
