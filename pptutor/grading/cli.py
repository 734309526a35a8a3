"""``python -m pptutor grade PATH...``: grade a class of notebooks, print tables, write reports.

For every notebook the grader module is chosen by the file name's chapter
prefix (``02_...`` is graded by the module whose ``NOTEBOOK`` starts with
``02_``), falling back to the notebook's ``pptutor.grader`` metadata, unless
``--grader`` names one. Each notebook runs in its own sandboxed kernel
(:mod:`pptutor.grading.sandbox`); the checks, the expected answers and the
score stay in the grader's worker processes (:mod:`pptutor.grading.runner`).
Reports are written as each notebook finishes (:mod:`pptutor.grading.results`).
"""
from __future__ import annotations

import argparse
import csv
import dataclasses
import os
import secrets
import sys
from pathlib import Path
from types import ModuleType

from pptutor.grading.core import format_table
from pptutor.grading.notebook import SubmissionError, clean, name_warnings, parse_notebook, read_bytes
from pptutor.grading.results import ReportWriter, ResultStore
from pptutor.grading.runner import (HARD_MARGIN, NotebookReport, Options, default_jobs, error_report,
                                    find_grader, grade_notebook, grader_modules, grader_spec, grader_version,
                                    load_grader, pool_results, ray_results)
from pptutor.grading.sandbox import sandbox_problem

__all__ = ["add_arguments", "grade_command", "grade_notebook", "grader_modules", "find_grader", "NotebookReport"]

EXIT_CODES = """exit status:
  0  every submission was graded (whatever its score)
  1  some submissions could not be graded (malformed, refused, no grader); see their rows
  2  the command line was wrong
  3  the sandbox cannot start here, so nothing was graded (install bubblewrap, or
     pass --no-sandbox for trusted notebooks only)
"""


def add_arguments(gr: argparse.ArgumentParser) -> None:
    """The ``grade`` subcommand's options (every default shown by ``--help``)."""
    gr.epilog = EXIT_CODES
    gr.formatter_class = type("Formatter", (argparse.ArgumentDefaultsHelpFormatter,
                                            argparse.RawDescriptionHelpFormatter), {})
    gr.add_argument("paths", nargs="+", help="notebooks, or folders searched recursively for *.ipynb")
    gr.add_argument("--layout", choices=["files", "folders"], default="files",
                    help="folders: each PATH is a class folder whose subfolders are students")
    gr.add_argument("--roster", default=None, help="CSV with columns student,file (files relative to the CSV)")
    gr.add_argument("--grader", default=None, help="grade every notebook with this grader (module name under "
                    "pptutor.grading, dotted module, or .py file) instead of choosing by file name")
    gr.add_argument("--json", dest="json_path", default=None, help="write the full reports as JSON here")
    gr.add_argument("--csv", dest="csv_path", default=None,
                    help="write one row per check and a TOTAL row per notebook (seed, grader version) here")
    gr.add_argument("--grades-csv", dest="grades_path", default=None,
                    help="write an LMS-style table here: one row per student, one column per assignment, total")
    gr.add_argument("--results", dest="results_path", default=None,
                    help="SQLite file of graded notebooks: unchanged submissions are not graded again")
    gr.add_argument("--seed", type=int, default=None, help="seed for the random test cases; None draws a fresh "
                    "one per notebook (recorded in the reports)")
    gr.add_argument("--cell-timeout", type=float, default=60.0,
                    help="seconds per notebook cell; also caps every check's time limit")
    gr.add_argument("--notebook-timeout", type=float, default=300.0,
                    help="wall-clock seconds per notebook (cells and checks together)")
    gr.add_argument("--jobs", type=int, default=default_jobs(), help="notebooks graded at once (worker processes)")
    gr.add_argument("--ray", default=None, metavar="auto|ADDRESS",
                    help="grade on a Ray cluster instead of local workers (each task sandboxed on its node)")
    gr.add_argument("--memory-mb", type=int, default=4096, help="address-space limit per sandboxed process")
    gr.add_argument("--max-processes", type=int, default=256, help="processes and threads per sandbox")
    gr.add_argument("--max-file-mb", type=int, default=64, help="largest file a sandbox may write")
    gr.add_argument("--no-sandbox", action="store_true",
                    help="run kernels without the sandbox: ONLY for trusted notebooks (e.g. the solutions)")
    gr.add_argument("--quiet", action="store_true", help="print only the totals")


@dataclasses.dataclass
class Item:
    display: str
    path: Path
    student: str = ""


def _notebooks_in(folder: Path) -> list[Path]:
    """Every ``*.ipynb`` under ``folder``; symlinked folders are listed (and later refused), not entered."""
    found = []
    for here, dirs, files in os.walk(folder, followlinks=False):
        found += [Path(here) / d for d in sorted(dirs) if (Path(here) / d).is_symlink()]
        dirs[:] = sorted(d for d in dirs if d != ".ipynb_checkpoints" and not d.startswith("."))
        found += [Path(here) / f for f in sorted(files) if f.endswith(".ipynb")]
    return found


def discover(paths: list[str], layout: str = "files", roster: str | None = None) -> list[Item]:
    """The submissions to grade, with the student each belongs to (if the layout says)."""
    items: list[Item] = []
    if roster:
        base = Path(roster).parent
        with open(roster, newline="") as fh:
            rows = list(csv.DictReader(fh))
        for row in rows:
            who, f = (row.get("student") or "").strip(), (row.get("file") or row.get("notebook") or "").strip()
            if who and f:
                p = Path(f) if Path(f).is_absolute() else base / f
                items.append(Item(str(p), p, who))
        return items
    for raw in paths:
        p = Path(raw)
        if layout == "folders" and p.is_dir() and not p.is_symlink():
            for sub in sorted(q for q in p.iterdir() if not q.name.startswith(".")):
                if sub.is_symlink():
                    items.append(Item(str(sub), sub, sub.name))     # refused later, with a row
                elif sub.is_dir():
                    items += [Item(str(nb), nb, sub.name) for nb in _notebooks_in(sub)]
                elif sub.name.endswith(".ipynb"):
                    items.append(Item(str(sub), sub, ""))
        elif p.is_dir() and not p.is_symlink():
            items += [Item(str(nb), nb) for nb in _notebooks_in(p)]
        else:
            items.append(Item(str(p), p))
    for item in items:
        item.display, item.student = clean(item.display), clean(item.student)
    return items


def _error_report(item: Item, why: str, module: ModuleType | None = None, seed: int = 0) -> NotebookReport:
    rep = error_report(item.display, why, module, seed, item.student)
    rep.warnings = name_warnings(item.path.name)
    return rep


def _print_report(report: NotebookReport, quiet: bool) -> None:
    if quiet:
        return
    who = f"  (student: {clean(report.student)})" if report.student else ""
    print(f"== {clean(report.notebook)}{who}", flush=True)
    if report.error:
        print(f"error: {clean(report.error)}")
    if report.checks:
        print(format_table(report.checks))
    else:
        print("score: 0/0")
    if report.cell_errors:
        print("cell errors:")
        for e in report.cell_errors:
            print(f"  {clean(e)}")
    for w in report.warnings:
        print(f"warning: {clean(w)}")
    sys.stdout.flush()


def grade_command(paths: list[str], json_path: str | None = None, csv_path: str | None = None,
                  seed: int | None = None, cell_timeout: float = 60.0, notebook_timeout: float = 300.0,
                  jobs: int | None = None, ray: str | None = None, no_sandbox: bool = False,
                  layout: str = "files", roster: str | None = None, grader: str | None = None,
                  grades_path: str | None = None, results_path: str | None = None, memory_mb: int = 4096,
                  max_processes: int = 256, max_file_mb: int = 64, quiet: bool = False) -> int:
    """Grade every notebook under ``paths``; print tables; write reports; return the exit status."""
    options = Options(cell_timeout=cell_timeout, notebook_timeout=notebook_timeout, sandbox=not no_sandbox,
                      memory_mb=memory_mb, processes=max_processes, file_size_mb=max_file_mb)
    forced = load_grader(grader) if grader else None
    writer = ReportWriter(json_path, csv_path, grades_path)
    store = ResultStore(results_path) if results_path else None
    reports: list[NotebookReport] = []

    def finish(rep: NotebookReport, note: str = "") -> None:
        _print_report(rep, quiet)
        if note and not quiet:
            print(note)
        reports.append(rep)
        writer.add(rep)
        if store is not None:
            store.put(rep)

    problem = "" if no_sandbox else sandbox_problem()
    tasks = []
    try:
        for item in discover(paths, layout, roster):
            nb_seed = secrets.randbits(32) if seed is None else int(seed)
            module = forced
            try:
                data = read_bytes(item.path)
                sub = parse_notebook(item.path.name, data)
                module = forced or find_grader(sub.name, sub.grader_hint)
            except SubmissionError as exc:
                finish(_error_report(item, clean(exc), module, nb_seed))
                continue
            except Exception as exc:  # noqa: BLE001 - a row, never a crash of the batch
                finish(_error_report(item, f"not graded: {type(exc).__name__}: {clean(exc)[:200]}", module, nb_seed))
                continue
            if problem:
                finish(_error_report(item, f"refused: the sandbox cannot start here ({problem}); untrusted "
                                     "notebooks are not run without it (--no-sandbox runs trusted ones)",
                                     module, nb_seed))
                continue
            version = grader_version(module)
            if store is not None:
                old = store.get(item.display, sub.sha256, version)
                if old is not None:
                    old.student = item.student
                    finish(old, "(unchanged since it was last graded: kept, not regraded)")
                    continue
            tasks.append({"name": item.path.name, "data": data, "grader": grader_spec(module), "seed": nb_seed,
                          "options": dataclasses.asdict(options), "display": item.display,
                          "student": item.student})
        hard = notebook_timeout + HARD_MARGIN
        if tasks:
            stream = ray_results(tasks, ray, hard) if ray else pool_results(tasks, jobs or default_jobs(), hard)
            for _, result in stream:
                finish(NotebookReport.from_dict(result))
    except KeyboardInterrupt:
        print("interrupted: the reports hold the notebooks graded so far", file=sys.stderr)
        writer.close()
        return 130
    finally:
        writer.close()
        if store is not None:
            store.close()
    graded = [r for r in reports if r.graded]
    total, top = sum(r.score for r in reports), sum(r.max_score for r in reports)
    if len(reports) > 1:
        print(f"total over {len(reports)} notebooks: {total:g}/{top:g}"
              + (f" ({len(reports) - len(graded)} not graded)" if len(graded) < len(reports) else ""))
    students = sorted({r.student for r in reports if r.student})
    for who in students:
        mine = [r for r in reports if r.student == who]
        print(f"student {clean(who)}: {sum(r.score for r in mine):g}/{sum(r.max_score for r in mine):g} "
              f"over {len(mine)} notebooks")
    if problem and reports and not graded:
        print(f"nothing was graded: the sandbox cannot start here ({problem})", file=sys.stderr)
        return 3
    return 0 if len(graded) == len(reports) else 1


def main(args: argparse.Namespace) -> int:
    """Run ``grade_command`` from parsed arguments."""
    if args.jobs < 1:
        print("error: --jobs must be at least 1", file=sys.stderr)
        return 2
    return grade_command(args.paths, json_path=args.json_path, csv_path=args.csv_path, seed=args.seed,
                         cell_timeout=args.cell_timeout, notebook_timeout=args.notebook_timeout, jobs=args.jobs,
                         ray=args.ray, no_sandbox=args.no_sandbox, layout=args.layout, roster=args.roster,
                         grader=args.grader, grades_path=args.grades_path, results_path=args.results_path,
                         memory_mb=args.memory_mb, max_processes=args.max_processes,
                         max_file_mb=args.max_file_mb, quiet=args.quiet)
