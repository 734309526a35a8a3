"""Generate student exercise notebooks from solution notebooks.

A solution notebook ``solutions/NN_slug.ipynb`` marks reference code with
nbgrader's convention::

    def discounted_return(rewards, gamma):
        ### BEGIN SOLUTION
        ...
        ### END SOLUTION

:func:`strip_solutions` replaces every marked block with
``raise NotImplementedError()`` at the marker's indentation (markdown blocks
become ``_Your answer here._``), clears outputs and execution counts and drops
stored widget state. :func:`write_exercises` writes ``exercises/NN_slug.ipynb``
for every solution notebook; with ``check=True`` it only reports which
exercise files differ from what it would write (a test uses this).
"""
from __future__ import annotations

import copy
import re
from pathlib import Path

import nbformat

BEGIN = "### BEGIN SOLUTION"
END = "### END SOLUTION"
_MARK = re.compile(r"^(\s*)(### (BEGIN|END) SOLUTION)\s*$")


def strip_source(source: str, code: bool = True) -> str:
    """Replace each BEGIN/END SOLUTION block of ``source`` (markers included)."""
    out: list[str] = []
    inside = False
    for lineno, line in enumerate(source.split("\n"), start=1):
        m = _MARK.match(line)
        if m and m.group(3) == "BEGIN":
            if inside:
                raise ValueError(f"nested {BEGIN} at line {lineno}")
            inside = True
            out.append(m.group(1) + ("raise NotImplementedError()" if code else "_Your answer here._"))
        elif m and m.group(3) == "END":
            if not inside:
                raise ValueError(f"{END} without {BEGIN} at line {lineno}")
            inside = False
        elif not inside:
            out.append(line)
    if inside:
        raise ValueError(f"{BEGIN} without {END}")
    return "\n".join(out)


def strip_solutions(nb: nbformat.NotebookNode) -> nbformat.NotebookNode:
    """The exercise version of solution notebook ``nb`` (a new object; ``nb`` is untouched)."""
    ex = copy.deepcopy(nb)
    for cell in ex.cells:
        if cell.cell_type == "code":
            cell.source = strip_source(cell.source, code=True)
            cell.outputs = []
            cell.execution_count = None
        elif cell.cell_type == "markdown":
            cell.source = strip_source(cell.source, code=False)
        cell.metadata.pop("execution", None)
    ex.metadata.pop("widgets", None)
    return ex


def count_solution_blocks(nb: nbformat.NotebookNode) -> int:
    """How many BEGIN SOLUTION markers the notebook holds."""
    return sum(1 for c in nb.cells for line in c.source.split("\n") if _MARK.match(line)
               and "BEGIN" in line)


def write_exercises(solutions: Path, out: Path, check: bool = False) -> list[Path]:
    """Write (or with ``check``, compare) ``out/NN_slug.ipynb`` for each solution notebook.

    Returns the exercise paths that were written (or that are stale, with ``check``),
    including stale exercise files that no solution produces any more.
    """
    solutions, out = Path(solutions), Path(out)
    if not solutions.is_dir():
        raise ValueError(f"solutions must be a folder, got {str(solutions)!r}")
    out.mkdir(parents=True, exist_ok=True)
    changed: list[Path] = []
    expected = set()
    for src in sorted(solutions.glob("*.ipynb")):
        nb = nbformat.read(src, as_version=4)
        text = nbformat.writes(strip_solutions(nb)) + "\n"
        dest = out / src.name
        expected.add(dest.name)
        current = dest.read_text() if dest.exists() else None
        if current != text:
            changed.append(dest)
            if not check:
                dest.write_text(text)
    for extra in sorted(out.glob("*.ipynb")):
        if extra.name not in expected:
            changed.append(extra)
            if not check:
                extra.unlink()
    return changed
