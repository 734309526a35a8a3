"""Course command line: ``python -m pptutor {execute,exercises,grade,book,portable} ...``."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m pptutor", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    ex = sub.add_parser("execute", help="re-execute notebooks in place (fresh kernel, reproducible)")
    ex.add_argument("paths", nargs="+", help="notebooks or folders of notebooks")
    ex.add_argument("--timeout", type=int, default=600, help="per-cell limit in seconds")

    gen = sub.add_parser("exercises", help="write exercises/ from solutions/")
    gen.add_argument("--solutions", default="solutions", help="folder of solution notebooks")
    gen.add_argument("--out", default="exercises", help="folder to write exercise notebooks to")
    gen.add_argument("--check", action="store_true", help="only report whether out/ is stale (exit 1)")

    gr = sub.add_parser("grade", help="grade notebooks, each in its own sandboxed kernel",
                        description="Grade submitted notebooks: each runs in a fresh bubblewrap sandbox; the "
                                    "checks and the score stay in the grader.")
    from pptutor.grading.cli import add_arguments as add_grade_arguments

    add_grade_arguments(gr)

    bk = sub.add_parser("book", help="build the offline static book from stored chapter outputs")
    bk.add_argument("--verbose", action="store_true", help="show jupyter-book's output")

    pt = sub.add_parser("portable", help="strict nbval under other CPUs' math kernels (OpenBLAS/numpy/torch)")
    pt.add_argument("paths", nargs="*", default=["chapters", "solutions"], help="notebooks or folders")
    pt.add_argument("--ci", action="store_true", help="only the one combined non-default configuration")
    pt.add_argument("--list", action="store_true", help="print the configurations and exit")
    pt.add_argument("--jobs", type=int, default=2, help="pytest-xdist workers (default 2)")

    args = parser.parse_args(argv)
    if args.command == "portable":
        from pptutor.book.portable import main as portable_main

        return portable_main(args.paths, ci=args.ci, list_only=args.list, jobs=args.jobs)
    if args.command == "book":
        from pptutor.book.build import build_book

        print(f"built {build_book(quiet=not args.verbose)}/index.html")
        return 0
    if args.command == "execute":
        from pptutor.book.execute import execute_notebook, notebooks_under

        for nb in notebooks_under(args.paths):
            print(f"executing {nb}", flush=True)
            execute_notebook(nb, timeout=args.timeout)
        return 0
    if args.command == "exercises":
        from pptutor.book.exercises import write_exercises

        stale = write_exercises(Path(args.solutions), Path(args.out), check=args.check)
        for name in stale:
            print(("stale: " if args.check else "wrote: ") + str(name))
        return 1 if (args.check and stale) else 0
    if args.command == "grade":
        from pptutor.grading.cli import main as grade_main

        return grade_main(args)
    return 2  # pragma: no cover


if __name__ == "__main__":
    sys.exit(main())
