"""Grading one submission end to end, and many at once (worker processes or a Ray cluster).

:func:`grade_submission` is the whole job for one notebook: pick the grader,
build (or reuse) the grading build of the library, start the sandboxed kernel,
run the cells, run the checks, and return a :class:`NotebookReport`. It never
raises: whatever goes wrong becomes the report's ``error`` and every check of
the grader is listed with 0 points, so a class's report has a row per
notebook whatever the notebooks do.

:class:`WorkerPool` runs :func:`grade_task` in ``jobs`` worker processes, each
grading one notebook at a time; a worker that overruns the hard limit
(notebook limit plus a margin) or dies is replaced and its notebook reported.
:func:`ray_results` does the same on a Ray cluster (``--ray auto|ADDRESS``):
each task runs on a worker node, in that node's sandbox.
"""
from __future__ import annotations

import dataclasses
import hashlib
import importlib
import importlib.util
import multiprocessing
import os
import pkgutil
import re
import secrets
import time
import traceback
from collections import deque
from multiprocessing.connection import wait
from pathlib import Path
from types import ModuleType
from typing import Iterator

import numpy as np

import pptutor.grading as grading_pkg
from pptutor.grading import build as build_mod
from pptutor.grading import sandbox as sbx
from pptutor.grading.core import CheckResult, checks_of, run_checks
from pptutor.grading.notebook import (Submission, SubmissionError, clean, name_warnings, parse_notebook,
                                      read_submission, review_flags)

_FRAMEWORK = {"core", "codec", "kernel", "local", "cli", "sandbox", "build", "notebook", "runner", "results",
              "standins"}
#: Seconds beyond the notebook limit after which a worker is killed.
HARD_MARGIN = 120.0


@dataclasses.dataclass(frozen=True)
class Options:
    """How submissions are run (all in seconds / MB)."""

    cell_timeout: float = 60.0
    notebook_timeout: float = 300.0
    sandbox: bool = True
    memory_mb: int = 4096
    processes: int = 256
    file_size_mb: int = 64

    def limits(self) -> sbx.Limits:
        return sbx.Limits(memory_mb=self.memory_mb, processes=self.processes, file_size_mb=self.file_size_mb,
                          cpu_seconds=int(self.notebook_timeout) + 60)


@dataclasses.dataclass
class NotebookReport:
    notebook: str
    grader: str
    seed: int
    checks: list[CheckResult]
    cell_errors: list[str]
    error: str = ""
    student: str = ""
    grader_version: str = ""
    sha256: str = ""
    warnings: list[str] = dataclasses.field(default_factory=list)
    seconds: float = 0.0
    sandboxed: bool = True
    kernel_cpu_seconds: float = 0.0   # CPU time the notebook's sandboxed kernels used
    assignment: str = ""          # the grader's NOTEBOOK stem (the LMS column), else the file's stem

    @property
    def score(self) -> float:
        return sum(c.points for c in self.checks)

    @property
    def max_score(self) -> float:
        return sum(c.max_points for c in self.checks)

    @property
    def graded(self) -> bool:
        return not self.error

    def as_dict(self) -> dict:
        return {"notebook": self.notebook, "student": self.student, "grader": self.grader,
                "grader_version": self.grader_version, "seed": self.seed, "sha256": self.sha256,
                "score": self.score, "max_score": self.max_score, "sandboxed": self.sandboxed,
                "checks": [c.as_dict() for c in self.checks], "cell_errors": self.cell_errors,
                "warnings": self.warnings, "error": self.error, "seconds": round(self.seconds, 3),
                "assignment": self.assignment or Path(self.notebook).stem,
                "kernel_cpu_seconds": round(self.kernel_cpu_seconds, 3)}

    @classmethod
    def from_dict(cls, d: dict) -> "NotebookReport":
        checks = [CheckResult(c["name"], c["points"], c["max"], c["message"]) for c in d.get("checks", [])]
        return cls(notebook=d["notebook"], grader=d.get("grader", ""), seed=int(d.get("seed", 0)), checks=checks,
                   cell_errors=list(d.get("cell_errors", [])), error=d.get("error", ""),
                   student=d.get("student", ""), grader_version=d.get("grader_version", ""),
                   sha256=d.get("sha256", ""), warnings=list(d.get("warnings", [])),
                   seconds=float(d.get("seconds", 0.0)), sandboxed=bool(d.get("sandboxed", True)),
                   kernel_cpu_seconds=float(d.get("kernel_cpu_seconds", 0.0)),
                   assignment=d.get("assignment", ""))


# --------------------------------------------------------------------------- graders
BROKEN_GRADERS: dict[str, str] = {}


def grader_modules() -> dict[str, ModuleType]:
    """Every chapter grader module, keyed by its ``NOTEBOOK`` stem.

    A grader module that fails to import is left out (and named in :data:`BROKEN_GRADERS`), so one
    chapter's broken grader cannot stop the others' notebooks from being graded.
    """
    found = {}
    for info in pkgutil.iter_modules(grading_pkg.__path__):
        if info.name in _FRAMEWORK or info.name.startswith("_"):
            continue
        try:
            module = importlib.import_module(f"pptutor.grading.{info.name}")
        except Exception as exc:
            BROKEN_GRADERS[info.name] = f"{type(exc).__name__}: {exc}"
            continue
        stem = getattr(module, "NOTEBOOK", None)
        if isinstance(stem, str):
            found[stem] = module
    return found


def load_grader(spec: str) -> ModuleType:
    """A grader from a module name under pptutor.grading, a dotted module path, or a ``.py`` file."""
    if spec.endswith(".py"):
        path = Path(spec).resolve()
        name = "pptutor_custom_grader_" + hashlib.sha256(str(path).encode()).hexdigest()[:8]
        loaded = importlib.util.spec_from_file_location(name, path)
        if loaded is None or loaded.loader is None:
            raise ValueError(f"cannot load a grader from {spec}")
        module = importlib.util.module_from_spec(loaded)
        loaded.loader.exec_module(module)
        return module
    if not re.fullmatch(r"[A-Za-z_][\w.]*", spec):
        raise ValueError(f"a grader is a module name or a .py file, got {spec!r}")
    return importlib.import_module(spec if "." in spec else f"pptutor.grading.{spec}")


def grader_spec(module: ModuleType) -> str:
    """What :func:`load_grader` needs to load ``module`` again in another process."""
    if module.__name__.startswith("pptutor.grading."):
        return module.__name__
    return str(Path(module.__file__).resolve())


def find_grader(name: str, hint: str = "") -> ModuleType:
    """The grader for a notebook file called ``name``: by its ``NN_`` prefix, else metadata ``hint``."""
    modules = grader_modules()
    match = re.match(r"([0-9][0-9])_", name)
    if match:
        for stem, module in modules.items():
            if stem.startswith(match.group(1) + "_"):
                return module
    for module in modules.values():
        if hint and module.__name__ == f"pptutor.grading.{hint}":
            return module
    broken = f" (graders that failed to load: {', '.join(sorted(BROKEN_GRADERS))})" if BROKEN_GRADERS else ""
    raise SubmissionError(f"no grader found for {clean(name)}: name it NN_slug.ipynb after its chapter{broken}")


_VERSIONED = ("core.py", "kernel.py", "codec.py", "_kernel_side.py", "standins.py", "build.py", "sandbox.py")


def grader_version(module: ModuleType) -> str:
    """Short hash of the grader module's source and of the framework files that decide a score."""
    h = hashlib.sha256(Path(module.__file__).read_bytes())
    here = Path(grading_pkg.__file__).parent
    for name in _VERSIONED:
        h.update(name.encode() + (here / name).read_bytes())
    return h.hexdigest()[:12]


_BUILDS: dict[tuple, tuple[Path, list[str]]] = {}


def build_for(module: ModuleType) -> tuple[Path, list[str]]:
    """The grading build for ``module``'s references (cached per process)."""
    refs = build_mod.references_of([module])
    key = tuple((k, tuple(v)) for k, v in sorted(refs.items()))
    if key not in _BUILDS:
        _BUILDS[key] = build_mod.grading_build(refs)
    return _BUILDS[key]


# --------------------------------------------------------------------------- one submission
def error_report(display: str, why: str, module: ModuleType | None = None, seed: int = 0,
                 student: str = "") -> NotebookReport:
    """A row for a notebook that was not graded: every check of ``module`` with 0 points and the reason."""
    rep = NotebookReport(clean(display), module.__name__ if module else "", seed, [], [], error=clean(why),
                         student=clean(student), assignment=str(getattr(module, "NOTEBOOK", "")) if module else "")
    rep.checks = _not_graded(module, rep.error)
    return rep


def _not_graded(module: ModuleType | None, why: str) -> list[CheckResult]:
    if module is None:
        return []
    why = why if why.startswith(("not graded", "refused")) else f"not graded: {why}"
    try:
        return [CheckResult(c.name, 0.0, c.points, why) for c in checks_of(module)]
    except Exception:
        return []


def grade_submission(sub: Submission, grader: ModuleType | None = None, seed: int | None = None,
                     options: Options = Options(), display: str | None = None, student: str = "",
                     raw_name: str | None = None) -> NotebookReport:
    """Grade one parsed submission; never raises (problems become the report's ``error``).

    ``raw_name`` is the file name as found on disk (for the look-alike and control-character warnings).
    """
    start = time.monotonic()
    seed = secrets.randbits(32) if seed is None else int(seed)
    report = NotebookReport(clean(display or sub.name), "", seed, [], [], student=clean(student), sha256=sub.sha256,
                            sandboxed=options.sandbox)
    report.warnings = name_warnings(raw_name or Path(display or sub.name).name) + [
        f"review: {f}" for f in review_flags(sub)]
    if not options.sandbox:
        report.warnings.insert(0, "graded WITHOUT the sandbox (--no-sandbox): only for trusted notebooks")
    module = None
    try:
        module = grader if grader is not None else find_grader(sub.name, sub.grader_hint)
        report.grader = module.__name__
        report.assignment = str(getattr(module, "NOTEBOOK", ""))
        report.grader_version = grader_version(module)
        checks = checks_of(module)
        if options.sandbox:
            problem = sbx.sandbox_problem()
            if problem:
                raise SubmissionError(f"refused: the sandbox cannot start here ({problem}); untrusted notebooks "
                                      "are not run without it (--no-sandbox runs trusted ones)")
        pkg, missing = build_for(module)
        report.warnings += [f"grader: reference not found ({clean(m)})" for m in missing]
        from pptutor.grading.kernel import KernelStudent

        student_kernel = KernelStudent(sub, cell_timeout=options.cell_timeout,
                                       notebook_timeout=options.notebook_timeout, sandbox=options.sandbox,
                                       limits=options.limits(), grader_id=build_mod.grader_id(module),
                                       build_pkg=pkg)
        try:
            student_kernel.start()
            cells = student_kernel.run_notebook()
            report.cell_errors = [c.describe(options.cell_timeout) for c in cells if c.status != "ok"]
            report.checks = run_checks(student_kernel, checks, np.random.default_rng(seed))
        finally:
            student_kernel.close()
            report.kernel_cpu_seconds = student_kernel.cpu_seconds
        if student_kernel.junk:
            report.warnings.append(f"the kernel sent {student_kernel.junk} malformed messages (ignored)")
    except SubmissionError as exc:
        report.error = clean(exc)
    except Exception as exc:  # the kernel did not start, a grader bug, ...
        report.error = f"not graded: {type(exc).__name__}: {clean(exc)[:300]}"
    if report.error:
        report.checks = _not_graded(module, report.error)
        report.cell_errors = []
    report.seconds = time.monotonic() - start
    return report


def grade_notebook(path: str | Path, grader: ModuleType | None = None, seed: int | None = None,
                   cell_timeout: float = 60.0, notebook_timeout: float = 300.0,
                   sandbox: bool = True) -> NotebookReport:
    """Read and grade the notebook at ``path`` in this process (see :func:`grade_submission`)."""
    options = Options(cell_timeout=cell_timeout, notebook_timeout=notebook_timeout, sandbox=sandbox)
    try:
        sub = read_submission(path)
    except SubmissionError as exc:
        return error_report(str(path), str(exc), grader, 0 if seed is None else int(seed))
    return grade_submission(sub, grader, seed, options, display=str(path))


def grade_task(task: dict) -> dict:
    """Worker entry: grade ``task`` (name, data, grader spec, seed, options, display, student) -> report dict."""
    try:
        options = Options(**task["options"])
        module = load_grader(task["grader"]) if task.get("grader") else None
        try:
            sub = parse_notebook(task["name"], task["data"])
        except SubmissionError as exc:
            return error_report(task["display"], str(exc), module, task["seed"], task.get("student", "")).as_dict()
        return grade_submission(sub, module, task["seed"], options, task["display"],
                                task.get("student", ""), raw_name=task["name"]).as_dict()
    except BaseException as exc:  # noqa: BLE001 - a worker must always answer
        if isinstance(exc, KeyboardInterrupt):
            raise
        return NotebookReport(task.get("display", "?"), "", int(task.get("seed", 0)), [], [],
                              error=f"grader failure: {type(exc).__name__}: {clean(exc)[:200]}",
                              student=task.get("student", ""),
                              warnings=[clean(traceback.format_exc(limit=3))[-300:]]).as_dict()


# --------------------------------------------------------------------------- many at once
def _die_with_parent() -> None:
    """Linux: this worker (and so its sandbox, which dies with its parent) ends when the grader does."""
    try:
        import ctypes
        import signal

        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)      # PR_SET_PDEATHSIG
    except (OSError, AttributeError):  # pragma: no cover - not Linux
        pass


def _worker_main(conn) -> None:
    import signal

    _die_with_parent()
    signal.signal(signal.SIGINT, signal.SIG_IGN)       # the parent decides when to stop
    while True:
        try:
            task = conn.recv()
        except EOFError:
            return
        if task is None:
            return
        conn.send(grade_task(task))


class _Worker:
    def __init__(self, ctx) -> None:
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(target=_worker_main, args=(child,), daemon=True)
        self.proc.start()
        child.close()
        self.task: dict | None = None
        self.deadline = float("inf")

    def stop(self, kill: bool = False) -> None:
        try:
            if kill:
                self.proc.kill()
            else:
                self.conn.send(None)
        except (OSError, ValueError):
            pass
        self.proc.join(timeout=5 if not kill else 10)
        if self.proc.is_alive():
            self.proc.kill()
            self.proc.join(timeout=5)
        self.conn.close()


def _failed(task: dict, why: str) -> dict:
    module = None
    try:
        module = load_grader(task["grader"]) if task.get("grader") else None
    except Exception:
        pass
    return error_report(task["display"], why, module, task["seed"], task.get("student", "")).as_dict()


#: Failures of the machinery, not of the notebook: a dead worker, no worker, or an exception raised in the grading
#: code itself (a kernel that did not start, ...). A batch grades such a notebook once more; a notebook over its
#: hard time limit, or one the reader refused, is not retried.
_MACHINE_FAILURE = re.compile(r"not graded: (the grading worker died|no grading worker could be started|"
                              r"[A-Z]\w*(Error|Exception|Exit|Interrupt): )")


def _retryable(task: dict, result: dict) -> bool:
    """True for a first try that ended "not graded" for a reason of the machine rather than of the notebook."""
    return not task.get("first_error") and bool(_MACHINE_FAILURE.match(str(result.get("error", ""))))


def pool_results(tasks: list[dict], jobs: int, hard_timeout: float) -> Iterator[tuple[dict, dict]]:
    """Grade ``tasks`` in ``jobs`` worker processes; yield (task, report dict) as each finishes."""
    ctx = multiprocessing.get_context("spawn")
    todo = deque(tasks)
    workers = [_Worker(ctx) for _ in range(max(1, min(jobs, len(tasks))))]
    try:
        while todo or any(w.task is not None for w in workers):
            for i, w in enumerate(workers):
                if w.task is None and todo:
                    if not w.proc.is_alive():
                        w.stop(kill=True)
                        workers[i] = w = _Worker(ctx)
                    task = todo.popleft()
                    try:
                        w.conn.send(task)
                    except (OSError, ValueError):            # the worker went away: a fresh one takes it
                        w.stop(kill=True)
                        workers[i] = w = _Worker(ctx)
                        try:
                            w.conn.send(task)
                        except (OSError, ValueError):
                            yield task, _failed(task, "not graded: no grading worker could be started")
                            continue
                    w.task, w.deadline = task, time.monotonic() + hard_timeout
            busy = [w for w in workers if w.task is not None]
            ready = wait([w.conn for w in busy], timeout=1.0)
            for i, w in enumerate(workers):
                if w.task is None:
                    continue
                result = None
                if w.conn in ready:
                    try:
                        result = w.conn.recv()
                    except (EOFError, OSError):
                        result = _failed(w.task, "not graded: the grading worker died")
                elif time.monotonic() > w.deadline:
                    result = _failed(w.task, f"not graded: grading took longer than {hard_timeout:g} s")
                elif not w.proc.is_alive():
                    result = _failed(w.task, "not graded: the grading worker died")
                if result is not None:
                    task, w.task = w.task, None
                    if result.get("error", "").startswith("not graded: grading took") or not w.proc.is_alive():
                        w.stop(kill=True)
                        workers[i] = _Worker(ctx) if todo or _retryable(task, result) else w
                    if _retryable(task, result):
                        todo.append({**task, "first_error": result["error"]})
                        continue
                    if task.get("first_error"):
                        result.setdefault("warnings", []).append(
                            f"graded on a second try; the first ended with: {task['first_error'][:200]}")
                    yield task, result
    finally:
        for w in workers:
            w.stop(kill=w.task is not None)


def ray_results(tasks: list[dict], address: str, hard_timeout: float) -> Iterator[tuple[dict, dict]]:
    """Grade ``tasks`` as Ray tasks (one CPU each) on the cluster at ``address`` ("auto" or host:port)."""
    try:
        import ray

        ray.init(address=None if address == "local" else address, ignore_reinit_error=True,
                 log_to_driver=False, include_dashboard=False)
    except Exception as exc:  # no ray, no cluster, no token: every row says so
        why = f"not graded: cannot use the Ray cluster at {address} ({type(exc).__name__}: {clean(exc)[:200]})"
        for task in tasks:
            yield task, _failed(task, why)
        return
    remote = ray.remote(num_cpus=1, max_retries=0)(grade_task)
    width = max(1, int(ray.cluster_resources().get("CPU", 1)) * 2)
    todo = deque(tasks)
    running: dict = {}
    try:
        while todo or running:
            while todo and len(running) < width:
                task = todo.popleft()
                running[remote.remote(task)] = (task, time.monotonic() + hard_timeout)
            done, _ = ray.wait(list(running), num_returns=1, timeout=1.0)
            for ref in done:
                task, _ = running.pop(ref)
                try:
                    result = ray.get(ref)
                except Exception as exc:
                    result = _failed(task, f"not graded: the Ray task failed ({type(exc).__name__})")
                yield task, result
            for ref, (task, deadline) in list(running.items()):
                if time.monotonic() > deadline:
                    ray.cancel(ref, force=True)
                    running.pop(ref)
                    yield task, _failed(task, f"not graded: grading took longer than {hard_timeout:g} s")
    finally:
        for ref in running:
            ray.cancel(ref, force=True)


def default_jobs() -> int:
    """Workers by default: the cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover
        return max(1, os.cpu_count() or 1)
