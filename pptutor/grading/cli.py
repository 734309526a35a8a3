"""``python -m pptutor grade PATH...``: grade notebooks, print tables, write reports.

For every notebook the grader module is chosen by the file name's chapter
prefix (``02_...`` is graded by the module whose ``NOTEBOOK`` starts with
``02_``), falling back to the notebook's ``pptutor.grader`` metadata. The
notebook runs in a separate kernel (:class:`~pptutor.grading.kernel.KernelStudent`);
the checks, the expected answers and the score stay in this process.
"""
from __future__ import annotations

import csv
import dataclasses
import importlib
import json
import pkgutil
import re
import secrets
from pathlib import Path
from types import ModuleType

import nbformat
import numpy as np

import pptutor.grading as grading_pkg
from pptutor.book.execute import notebooks_under
from pptutor.grading.core import CheckResult, checks_of, format_table, run_checks
from pptutor.grading.kernel import KernelStudent

_FRAMEWORK = {"core", "codec", "kernel", "local", "cli"}


def grader_modules() -> dict[str, ModuleType]:
    """Every chapter grader module, keyed by its ``NOTEBOOK`` stem."""
    found = {}
    for info in pkgutil.iter_modules(grading_pkg.__path__):
        if info.name in _FRAMEWORK or info.name.startswith("_"):
            continue
        module = importlib.import_module(f"pptutor.grading.{info.name}")
        stem = getattr(module, "NOTEBOOK", None)
        if isinstance(stem, str):
            found[stem] = module
    return found


def find_grader(path: Path) -> ModuleType:
    """The grader module for the notebook at ``path`` (ValueError when there is none)."""
    modules = grader_modules()
    match = re.match(r"(\d\d)_", path.name)
    if match:
        for stem, module in modules.items():
            if stem.startswith(match.group(1) + "_"):
                return module
    try:
        name = nbformat.read(path, as_version=4).metadata.get("pptutor", {}).get("grader")
    except Exception:
        name = None
    for module in modules.values():
        if name and module.__name__ == f"pptutor.grading.{name}":
            return module
    raise ValueError(f"no grader found for {path}: name it NN_slug.ipynb after its chapter")


@dataclasses.dataclass
class NotebookReport:
    notebook: str
    grader: str
    seed: int
    checks: list[CheckResult]
    cell_errors: list[str]
    error: str = ""

    @property
    def score(self) -> float:
        return sum(c.points for c in self.checks)

    @property
    def max_score(self) -> float:
        return sum(c.max_points for c in self.checks)

    def as_dict(self) -> dict:
        return {"notebook": self.notebook, "grader": self.grader, "seed": self.seed,
                "score": self.score, "max_score": self.max_score,
                "checks": [c.as_dict() for c in self.checks],
                "cell_errors": self.cell_errors, "error": self.error}


def grade_notebook(path: str | Path, grader: ModuleType | None = None, seed: int | None = None,
                   cell_timeout: float = 120.0) -> NotebookReport:
    """Run the notebook at ``path`` in a separate kernel and grade it with ``grader``'s checks."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"path must be an existing notebook file, got {str(path)!r}")
    module = grader if grader is not None else find_grader(path)
    checks = checks_of(module)
    seed = secrets.randbits(32) if seed is None else int(seed)
    with KernelStudent(path, cell_timeout=cell_timeout) as student:
        cells = student.run_notebook()
        results = run_checks(student, checks, np.random.default_rng(seed))
    errors = [f"cell {c.index}: {c.status} {c.detail}".strip() for c in cells if c.status != "ok"]
    return NotebookReport(str(path), module.__name__, seed, results, errors)


def grade_command(paths: list[str], json_path: str | None = None, csv_path: str | None = None,
                  seed: int | None = None, cell_timeout: float = 120.0) -> int:
    """Grade every notebook under ``paths``; print tables; return a process exit code."""
    reports = []
    failed = False
    for nb in notebooks_under(paths):
        print(f"== {nb}", flush=True)
        try:
            report = grade_notebook(nb, seed=seed, cell_timeout=cell_timeout)
        except ValueError as exc:
            failed = True
            report = NotebookReport(str(nb), "", 0, [], [], error=str(exc))
            print(f"error: {exc}")
            print("score: 0/0")
        else:
            print(format_table(report.checks), flush=True)
        reports.append(report)
    if len(reports) > 1:
        total = sum(r.score for r in reports)
        top = sum(r.max_score for r in reports)
        print(f"score: {total:g}/{top:g}")
    if json_path:
        Path(json_path).write_text(json.dumps([r.as_dict() for r in reports], indent=1))
    if csv_path:
        with open(csv_path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["notebook", "check", "points", "max", "message"])
            for r in reports:
                for c in r.checks:
                    w.writerow([r.notebook, c.name, c.points, c.max_points, c.message])
    return 2 if failed else 0
