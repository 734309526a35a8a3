"""Where grades go: report files written as each notebook finishes, and a resumable results store.

* :class:`ReportWriter` keeps ``--json`` (the full reports, rewritten
  atomically after every notebook), ``--csv`` (one row per check plus a
  ``TOTAL`` row per notebook with its seed and grader version, appended and
  flushed as each notebook finishes) and ``--grades-csv`` (LMS style: one row
  per student, one column per assignment, a total) up to date, so a run that
  is killed keeps what it graded.
* :class:`ResultStore` (``--results FILE``, SQLite) remembers every graded
  notebook by path, content hash and grader version; a later run with the
  same store skips unchanged submissions and regrades changed ones.
"""
from __future__ import annotations

import csv
import json
import os
import sqlite3
import time
from pathlib import Path

from pptutor.grading.notebook import clean
from pptutor.grading.runner import NotebookReport

CSV_HEADER = ["student", "notebook", "grader", "grader_version", "seed", "check", "points", "max", "message"]


def _atomic_write(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def assignment(report: NotebookReport) -> str:
    """The LMS column a report belongs to: the grader's notebook stem, else the file's stem."""
    return clean(report.assignment or Path(report.notebook).stem)


class ReportWriter:
    """Report files kept current while a batch runs."""

    def __init__(self, json_path: str | None = None, csv_path: str | None = None,
                 grades_path: str | None = None) -> None:
        self.json_path = Path(json_path) if json_path else None
        self.csv_path = Path(csv_path) if csv_path else None
        self.grades_path = Path(grades_path) if grades_path else None
        self.reports: list[NotebookReport] = []
        self._csv = None
        if self.csv_path:
            self._csv = open(self.csv_path, "w", newline="")
            self._rows = csv.writer(self._csv)
            self._rows.writerow(CSV_HEADER)
            self._csv.flush()

    def add(self, report: NotebookReport) -> None:
        self.reports.append(report)
        if self.json_path:
            _atomic_write(self.json_path, json.dumps([r.as_dict() for r in self.reports], indent=1))
        if self._csv is not None:
            base = [clean(report.student), clean(report.notebook), report.grader, report.grader_version, report.seed]
            for c in report.checks:
                self._rows.writerow(base + [clean(c.name), c.points, c.max_points, clean(c.message)])
            self._rows.writerow(base + ["TOTAL", report.score, report.max_score, clean(report.error)])
            self._csv.flush()
        if self.grades_path:
            self.write_grades()

    def write_grades(self) -> None:
        """One row per student: points per assignment (best file if several), total, max."""
        table: dict[str, dict[str, tuple[float, float]]] = {}
        columns: dict[str, float] = {}
        for r in self.reports:
            col = assignment(r)
            columns[col] = max(columns.get(col, 0.0), r.max_score)
            who = r.student or Path(r.notebook).stem
            best = table.setdefault(who, {}).get(col)
            if best is None or r.score > best[0]:
                table[who][col] = (r.score, r.max_score)
        cols = sorted(columns)
        lines = [["student"] + [f"{c} ({columns[c]:g})" for c in cols] + ["total", "max"]]
        top = sum(columns.values())
        for who in sorted(table):
            pts = [table[who].get(c, (0.0, 0.0))[0] for c in cols]
            lines.append([clean(who)] + [f"{p:g}" for p in pts] + [f"{sum(pts):g}", f"{top:g}"])
        tmp = self.grades_path.with_name(f".{self.grades_path.name}.{os.getpid()}.tmp")
        with open(tmp, "w", newline="") as fh:
            csv.writer(fh).writerows(lines)
        os.replace(tmp, self.grades_path)

    def close(self) -> None:
        if self._csv is not None:
            self._csv.close()
            self._csv = None


class ResultStore:
    """SQLite file of graded notebooks: (notebook path, sha256, grader version) -> report."""

    def __init__(self, path: str | Path) -> None:
        self.db = sqlite3.connect(str(path))
        self.db.execute("CREATE TABLE IF NOT EXISTS results (notebook TEXT, sha256 TEXT, grader_version TEXT, "
                        "report TEXT, graded_at REAL, PRIMARY KEY (notebook, sha256, grader_version))")
        self.db.commit()

    def get(self, notebook: str, sha256: str, version: str) -> NotebookReport | None:
        row = self.db.execute("SELECT report FROM results WHERE notebook=? AND sha256=? AND grader_version=?",
                              (notebook, sha256, version)).fetchone()
        return NotebookReport.from_dict(json.loads(row[0])) if row else None

    def put(self, report: NotebookReport) -> None:
        if not report.graded:
            return
        self.db.execute("DELETE FROM results WHERE notebook=?", (report.notebook,))
        self.db.execute("INSERT OR REPLACE INTO results VALUES (?, ?, ?, ?, ?)",
                        (report.notebook, report.sha256, report.grader_version, json.dumps(report.as_dict()),
                         time.time()))
        self.db.commit()

    def close(self) -> None:
        self.db.close()
