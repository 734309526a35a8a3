"""Execution time of every chapter against its 90 s budget (design.md).

Runs each chapter notebook top to bottom in a fresh kernel on a temporary
copy (the stored notebook is untouched) and prints seconds and the fraction
of the budget used. Run on an otherwise idle 2-core machine: ``make bench``.
"""
from __future__ import annotations

import shutil
import sys
import time
from pathlib import Path

from pptutor.book.execute import execute_notebook

ROOT = Path(__file__).resolve().parents[1]
BUDGET_S = 90.0


def main(paths: list[str]) -> int:
    chapters = [Path(p) for p in paths] or sorted((ROOT / "chapters").glob("[0-9][0-9]_*.ipynb"))
    worst = 0.0
    total = 0.0
    for nb in chapters:
        # a hidden copy beside the original, so relative paths resolve as in the book
        copy = nb.parent / f".bench_{nb.name}"
        shutil.copy2(nb, copy)
        try:
            start = time.perf_counter()
            execute_notebook(copy)
            seconds = time.perf_counter() - start
        finally:
            copy.unlink(missing_ok=True)
        total += seconds
        worst = max(worst, seconds / BUDGET_S)
        print(f"{nb.name:40s} {seconds:7.1f} s  {seconds / BUDGET_S:5.2f} of budget", flush=True)
    print(f"total_seconds={total:.1f} worst_fraction_of_budget={worst:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
