"""Grading throughput: seconds per chapter-02 submission with ``--jobs 2`` beside ``--jobs 1``.

Makes ``--n`` submissions of chapter 02 (a third full solutions, a third partial --
some graded functions replaced by ``raise NotImplementedError()`` -- and a third blank
exercises), grades the folder with ``python -m pptutor grade --jobs J`` for each J
(every notebook in its own sandboxed kernel, as in a real class), checks the scores
against what each submission deserves, and prints wall time and seconds per
submission. The last line is the headline: seconds per submission with 2 workers,
and whether the issue's target (300 submissions in at most 10 minutes on 2 cores)
was met.

    .venv/bin/python benchmarks/bench_grading.py            # 300 submissions, jobs 2 then 1
    .venv/bin/python benchmarks/bench_grading.py --n 30 --jobs 2
"""
from __future__ import annotations

import argparse
import json
import os
import re
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parents[1]
SOLUTION = ROOT / "solutions" / "02_mdps_tabular_rl.ipynb"
FUNCTIONS = ["epsilon_greedy_probs", "epsilon_greedy", "q_learning_update", "sarsa_update", "monte_carlo_returns",
             "q_learning_table"]
BLOCK = re.compile(r"( *)### BEGIN SOLUTION\n.*?### END SOLUTION\n?", re.S)


def _strip(source: str, names: set[str]) -> str:
    """``source`` with the solution blocks of the functions in ``names`` replaced by a stub."""
    out, pos = [], 0
    for m in BLOCK.finditer(source):
        head = source[:m.start()]
        name = re.findall(r"def (\w+)\(", head)[-1] if re.findall(r"def (\w+)\(", head) else ""
        out.append(source[pos:m.start()])
        out.append(f"{m.group(1)}raise NotImplementedError()\n" if name in names else m.group(0))
        pos = m.end()
    return "".join(out) + source[pos:]


def make_class(folder: Path, n: int) -> dict[str, set[str]]:
    """Write ``n`` submissions; return each file's set of blanked functions."""
    nb = nbformat.read(SOLUTION, as_version=4)
    kinds = {}
    for i in range(n):
        kind = i % 3
        blank = set() if kind == 0 else set(FUNCTIONS) if kind == 2 else set(FUNCTIONS[i % 6:i % 6 + 3])
        copy = nbformat.from_dict(json.loads(json.dumps(nb)))
        for cell in copy.cells:
            if cell.cell_type == "code":
                cell.source = _strip(cell.source, blank)
                cell.outputs = []
        name = f"student{i:03d}"
        (folder / name).mkdir(parents=True)
        nbformat.write(copy, folder / name / "02_mdps_tabular_rl.ipynb")
        kinds[name] = blank
    return kinds


def grade(folder: Path, jobs: int, out: Path) -> tuple[float, float]:
    """(wall seconds, CPU seconds of the grader, its workers and every sandboxed kernel) for ``folder``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "pptutor", "grade", str(folder), "--layout", "folders",
                           "--jobs", str(jobs), "--json", str(out), "--quiet", "--seed", "0"],
                          capture_output=True, text=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        errors = [f"{r['student']}: {r['error']}" for r in json.loads(out.read_text()) if r["error"]] \
            if out.exists() else []
        raise SystemExit(f"grading failed ({proc.returncode}): {proc.stderr[-2000:]}\n" + "\n".join(errors[:20]))
    kernels = sum(r.get("kernel_cpu_seconds", 0.0) for r in json.loads(out.read_text()))
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime) + kernels


def check_scores(out: Path, kinds: dict[str, set[str]]) -> None:
    rows = json.loads(out.read_text())
    assert len(rows) == len(kinds), (len(rows), len(kinds))
    for r in rows:
        blank = kinds[r["student"]]
        if not blank:
            assert r["score"] == r["max_score"] == 12, r
        elif blank == set(FUNCTIONS):
            assert r["score"] == 0, r
        else:
            assert 0 <= r["score"] < 12, r


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=300, help="submissions to grade")
    ap.add_argument("--jobs", type=int, nargs="+", default=[2, 1], help="worker counts to time (first is headline)")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="bench-grading-") as tmp:
        folder = Path(tmp) / "class"
        kinds = make_class(folder, args.n)
        print(f"{args.n} submissions of chapter 02: {sum(1 for b in kinds.values() if not b)} full, "
              f"{sum(1 for b in kinds.values() if b and len(b) < 6)} partial, "
              f"{sum(1 for b in kinds.values() if len(b) == 6)} blank")
        load = os.getloadavg()[0]
        print(f"machine: {os.cpu_count()} cores, 1-minute load average {load:.1f} before the runs "
              "(wall times grow with other work on the machine; CPU seconds do not)")
        per, cpu = {}, {}
        for jobs in args.jobs:
            out = Path(tmp) / f"jobs{jobs}.json"
            wall, used = grade(folder, jobs, out)
            check_scores(out, kinds)
            per[jobs], cpu[jobs] = wall / args.n, used / args.n
            print(f"--jobs {jobs}: {wall:.1f} s wall, {per[jobs]:.2f} s per submission, {cpu[jobs]:.2f} CPU s "
                  f"per submission, load average now {os.getloadavg()[0]:.1f}")
    head = args.jobs[0]
    extra = "".join(f", --jobs {j}: {per[j]:.2f} s ({per[j] / per[head]:.2f}x)" for j in args.jobs[1:])
    projected = per[head] * 300 / 60
    idle = cpu[head] * 300 / 60 / min(head, os.cpu_count() or 1)
    print(f"headline: {per[head]:.2f} s per submission with --jobs {head}{extra}; 300 submissions took/would take "
          f"{projected:.1f} min here (target <= 10 min: {projected <= 10}); their CPU time over {head} idle cores: "
          f"{idle:.1f} min")
    return 0


if __name__ == "__main__":
    sys.exit(main())
