"""A results table that a code cell prints: rendered as markdown in the book, compared as text by nbval.

``display(Markdown(table))`` stores only ``<IPython.core.display.Markdown object>`` as the
cell's text, so the numbers of a "dissertation vs this book" table would escape the
notebook checks. A :class:`ResultsTable` stores the same table twice: ``text/markdown``
for the reader and a plain-text copy (``text/plain``) that nbval compares and
``tests/test_claims.py`` can read back::

    ResultsTable(["quantity", "dissertation", "this book"], rows)   # last line of a cell
"""
from __future__ import annotations

from typing import Sequence

from pptutor.checks import accepts, sequence, text


@accepts("a table may have no rows (the header alone)", rows="empty")
class ResultsTable:
    """A table of strings with a markdown and a plain-text rendering.

    ``header`` is one str per column; each row of ``rows`` a sequence of cells (any objects, shown with str).
    """

    def __init__(self, header: Sequence[str], rows: Sequence[Sequence[object]]) -> None:
        self.header = [text(f"header[{i}]", h) for i, h in enumerate(sequence("header", header))]
        self.rows = [[str(c) for c in sequence(f"rows[{i}]", row)] for i, row in enumerate(sequence("rows", rows))]
        if not self.header:
            raise ValueError("header must name at least one column")
        for i, row in enumerate(self.rows):
            if len(row) != len(self.header):
                raise ValueError(f"rows[{i}] has {len(row)} cells, the header {len(self.header)}")

    def markdown(self) -> str:
        """The table as a GitHub-style markdown table."""
        lines = ["| " + " | ".join(self.header) + " |", "|" + "---|" * len(self.header)]
        lines += ["| " + " | ".join(c.replace("|", "\\|") for c in row) + " |" for row in self.rows]
        return "\n".join(lines)

    def _repr_markdown_(self) -> str:
        return self.markdown()

    def __repr__(self) -> str:
        """One line per row, cells separated by `` | `` (what nbval compares)."""
        return "\n".join(" | ".join(row) for row in [self.header] + self.rows)
