"""Stored notebooks are complete, clean and consistent with the exercise generator.

nbval compares stored outputs with fresh ones, but a notebook stored without
outputs would pass it trivially; these tests close that gap and keep
exercises/ exactly what the generator writes from solutions/.
"""
from __future__ import annotations

import re
from pathlib import Path

import nbformat
import pytest

from pptutor.book.exercises import count_solution_blocks, strip_source, write_exercises
from pptutor.grading.cli import grader_modules

ROOT = Path(__file__).resolve().parents[1]
CHAPTERS = sorted((ROOT / "chapters").glob("[0-9][0-9]_*.ipynb"))
SOLUTIONS = sorted((ROOT / "solutions").glob("[0-9][0-9]_*.ipynb"))
STORED = CHAPTERS + SOLUTIONS


def ids(paths):
    return [f"{p.parent.name}/{p.name}" for p in paths]


def test_there_are_chapters_and_solutions():
    assert len(CHAPTERS) >= 2 and len(SOLUTIONS) >= 2


@pytest.mark.parametrize("path", STORED, ids=ids(STORED))
def test_stored_notebook_is_fully_executed_without_errors(path):
    nb = nbformat.read(path, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code" and c.source.strip()]
    assert code, "no code cells"
    unexecuted = [i for i, c in enumerate(nb.cells) if c in code and c.execution_count is None]
    assert not unexecuted, f"unexecuted code cells: {unexecuted}"
    counts = [c.execution_count for c in code]
    assert counts == list(range(1, len(code) + 1)), "not executed top to bottom in one fresh kernel"
    errors = [i for i, c in enumerate(nb.cells) if c.cell_type == "code"
              for o in c.outputs if o.output_type == "error"]
    assert not errors, f"stored error outputs in cells {errors}"
    assert any(c.outputs for c in code), "no stored outputs at all"
    for c in code:
        for o in c.outputs:
            if o.output_type == "stream" and o.name == "stderr":
                assert "pybullet build time" not in o.text, "pybullet banner leaked into an output"
                assert "Traceback" not in o.text


@pytest.mark.parametrize("path", STORED, ids=ids(STORED))
def test_notebook_starts_with_one_numbered_title(path):
    nb = nbformat.read(path, as_version=4)
    first = nb.cells[0]
    assert first.cell_type == "markdown"
    titles = [ln for c in nb.cells if c.cell_type == "markdown" for ln in c.source.splitlines()
              if ln.startswith("# ")]
    assert len(titles) == 1 and re.match(r"# \d\d\b", titles[0]), titles


@pytest.mark.parametrize("path", SOLUTIONS, ids=ids(SOLUTIONS))
def test_solution_notebook_is_wired_to_its_grader(path):
    nb = nbformat.read(path, as_version=4)
    assert (ROOT / "chapters" / path.name).exists(), "a solution notebook needs a chapter of the same name"
    grader = nb.metadata.get("pptutor", {}).get("grader")
    modules = grader_modules()
    assert path.stem in modules, f"no pptutor.grading module has NOTEBOOK = {path.stem!r}"
    assert modules[path.stem].__name__ == f"pptutor.grading.{grader}"
    last = nb.cells[-1]
    assert "grade" in last.metadata.get("tags", []) and f'grade_here("{grader}", globals())' in last.source
    minimum = 2 if path.stem.startswith("01_") else 3
    assert count_solution_blocks(nb) >= minimum
    out = "".join(o.get("text", "") for o in last.outputs)
    got, total = re.search(r"score: ([\d.]+)/([\d.]+)\s*$", out).groups()
    assert got == total, f"the stored self-check shows {got}/{total}"


def test_exercises_are_what_the_generator_writes():
    stale = write_exercises(ROOT / "solutions", ROOT / "exercises", check=True)
    assert not stale, f"stale exercises (run `make exercises`): {[str(p) for p in stale]}"


def test_generator_replaces_blocks_at_their_indentation():
    src = "def f(x):\n    y = 1\n    ### BEGIN SOLUTION\n    return x + y\n    ### END SOLUTION\n"
    assert strip_source(src) == "def f(x):\n    y = 1\n    raise NotImplementedError()\n"
    assert strip_source("a\n### BEGIN SOLUTION\nb\n### END SOLUTION", code=False) == "a\n_Your answer here._"
    with pytest.raises(ValueError):
        strip_source("### BEGIN SOLUTION\nx\n")
    with pytest.raises(ValueError):
        strip_source("x\n### END SOLUTION\n")


def test_generated_exercises_hold_no_solution_code():
    for path in sorted((ROOT / "exercises").glob("*.ipynb")):
        nb = nbformat.read(path, as_version=4)
        for c in nb.cells:
            assert "BEGIN SOLUTION" not in c.source and "END SOLUTION" not in c.source
            if c.cell_type == "code":
                assert c.outputs == [] and c.execution_count is None
