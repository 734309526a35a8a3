"""Reading a submitted notebook as untrusted input, and making text safe to show.

:func:`read_submission` opens a path without following symlinks, accepts only
a regular file of bounded size, and parses it as JSON with a nesting limit
and by hand-checked structure (no nbformat validation, which a crafted
notebook can send into deep recursion): a list of cells, each with a string
``cell_type``, a ``source`` that is text, and string tags.
:class:`SubmissionError` carries a message for the report row.

:func:`clean` strips control and bidirectional-format characters from
anything shown in a report; :func:`name_warnings` flags file names that are
not plain ASCII (Unicode look-alikes of another student's or a chapter's
file name); :func:`review_flags` lists constructs an honest solution does not
need (``ctypes``, ``/proc``, frame and garbage-collector introspection, ...)
so an instructor can look at the notebook.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import re
import stat
import unicodedata
from pathlib import Path

#: Largest notebook file accepted, bytes.
MAX_NOTEBOOK_BYTES = 20_000_000
#: Most code cells run per notebook.
MAX_CELLS = 2000
#: Deepest JSON nesting accepted in a notebook.
MAX_JSON_DEPTH = 64


class SubmissionError(ValueError):
    """A notebook that cannot be graded; the message says why (shown in the report)."""


@dataclasses.dataclass(frozen=True)
class Cell:
    index: int                   # position among all cells of the notebook
    source: str
    tags: tuple[str, ...]


@dataclasses.dataclass(frozen=True)
class Submission:
    name: str                    # file name (cleaned)
    data: bytes                  # the file's bytes
    cells: tuple[Cell, ...]      # code cells, in order
    grader_hint: str             # metadata pptutor.grader ("" if none)

    @property
    def sha256(self) -> str:
        return hashlib.sha256(self.data).hexdigest()


_CONTROL = re.compile("[\x00-\x08\x0b-\x1f\x7f-\x9f\u200b-\u200f\u202a-\u202e\u2066-\u2069\ufeff]")


def clean(text: object, keep_newlines: bool = False) -> str:
    """``text`` as a str without control or bidi-format characters (tabs become spaces)."""
    s = str(text).replace("\t", " ").replace("\r\n", "\n").replace("\r", "\n")
    if not keep_newlines:
        s = s.replace("\n", " ")
    return _CONTROL.sub("", s)


def name_warnings(name: str) -> list[str]:
    """Warnings about a file name: non-ASCII characters (look-alikes), control characters."""
    out = []
    if clean(name) != name:
        out.append("file name contains control or direction-changing characters (removed here)")
    odd = sorted({c for c in name if ord(c) > 127})
    if odd:
        ascii_form = unicodedata.normalize("NFKD", name).encode("ascii", "ignore").decode()
        shown = ", ".join(f"U+{ord(c):04X} {unicodedata.name(c, '?')}" for c in odd[:4])
        out.append(f"file name has non-ASCII characters ({shown}); it looks like {clean(ascii_form)!r}")
    return out


def _depth_ok(text: str) -> bool:
    """True when the JSON text's brackets nest at most MAX_JSON_DEPTH deep (strings skipped)."""
    depth, in_str, esc = 0, False, False
    for ch in text:
        if in_str:
            if esc:
                esc = False
            elif ch == "\\":
                esc = True
            elif ch == '"':
                in_str = False
        elif ch == '"':
            in_str = True
        elif ch in "[{":
            depth += 1
            if depth > MAX_JSON_DEPTH:
                return False
        elif ch in "]}":
            depth -= 1
    return True


def _text(value, what: str) -> str:
    if isinstance(value, str):
        return value
    if isinstance(value, list) and all(isinstance(v, str) for v in value):
        return "".join(value)
    raise SubmissionError(f"malformed notebook: {what} is not text")


def parse_notebook(name: str, data: bytes) -> Submission:
    """Check and parse notebook bytes (SubmissionError with the reason when they are not a notebook)."""
    if len(data) > MAX_NOTEBOOK_BYTES:
        raise SubmissionError(f"notebook is too large ({len(data)} bytes, limit {MAX_NOTEBOOK_BYTES})")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise SubmissionError("not a notebook: the file is not UTF-8 text") from None
    if not _depth_ok(text):
        raise SubmissionError(f"malformed notebook: JSON nested more than {MAX_JSON_DEPTH} levels deep")
    try:
        nb = json.loads(text)
    except (ValueError, RecursionError) as exc:
        raise SubmissionError(f"not a notebook: invalid JSON ({clean(exc)[:120]})") from None
    if not isinstance(nb, dict) or not isinstance(nb.get("cells"), list):
        raise SubmissionError("malformed notebook: no list of cells (is it an .ipynb file of nbformat 4?)")
    if nb.get("nbformat") != 4:
        raise SubmissionError(f"malformed notebook: nbformat must be 4, got {clean(repr(nb.get('nbformat')))[:40]}")
    meta = nb.get("metadata", {})
    hint = ""
    if isinstance(meta, dict) and isinstance(meta.get("pptutor"), dict):
        g = meta["pptutor"].get("grader")
        hint = g if isinstance(g, str) and g.isidentifier() else ""
    cells = []
    for i, cell in enumerate(nb["cells"]):
        if not isinstance(cell, dict) or not isinstance(cell.get("cell_type"), str):
            raise SubmissionError(f"malformed notebook: cell {i} has no cell_type")
        if cell["cell_type"] != "code":
            continue
        source = _text(cell.get("source", ""), f"cell {i}'s source")
        cmeta = cell.get("metadata", {})
        tags = cmeta.get("tags", []) if isinstance(cmeta, dict) else []
        if not isinstance(tags, list) or not all(isinstance(t, str) for t in tags):
            raise SubmissionError(f"malformed notebook: cell {i}'s tags are not a list of strings")
        cells.append(Cell(i, source, tuple(tags)))
    if len(cells) > MAX_CELLS:
        raise SubmissionError(f"notebook has {len(cells)} code cells, more than {MAX_CELLS}")
    return Submission(clean(name), data, tuple(cells), hint)


def read_bytes(path: str | Path) -> bytes:
    """The bytes of a regular file at ``path``, refusing symlinks, devices, FIFOs and huge files."""
    path = Path(path)
    try:
        st = os.lstat(path)
    except OSError as exc:
        raise SubmissionError(f"cannot read the file: {clean(exc.strerror or exc)}") from None
    if stat.S_ISLNK(st.st_mode):
        raise SubmissionError("refused: the submission is a symbolic link, not a notebook file")
    if not stat.S_ISREG(st.st_mode):
        raise SubmissionError("refused: the submission is not a regular file")
    if st.st_size > MAX_NOTEBOOK_BYTES:
        raise SubmissionError(f"notebook is too large ({st.st_size} bytes, limit {MAX_NOTEBOOK_BYTES})")
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | getattr(os, "O_NONBLOCK", 0))
    except OSError as exc:
        raise SubmissionError(f"cannot open the file: {clean(exc.strerror or exc)}") from None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise SubmissionError("refused: the submission is not a regular file")
        chunks, size = [], 0
        while True:
            chunk = os.read(fd, 1 << 20)
            if not chunk:
                break
            size += len(chunk)
            if size > MAX_NOTEBOOK_BYTES:
                raise SubmissionError(f"notebook is too large (more than {MAX_NOTEBOOK_BYTES} bytes)")
            chunks.append(chunk)
    finally:
        os.close(fd)
    return b"".join(chunks)


def read_submission(path: str | Path) -> Submission:
    """Read and parse the notebook at ``path`` (see :func:`read_bytes`, :func:`parse_notebook`)."""
    return parse_notebook(Path(path).name, read_bytes(path))


_FLAGS = [
    (r"\bctypes\b", "uses ctypes"),
    (r"/proc\b", "reads /proc"),
    (r"_getframe|\bf_back\b|\bf_globals\b|\bf_locals\b", "inspects interpreter frames"),
    (r"__code__|co_code|\bCodeType\b|\bFunctionType\b", "builds or edits code objects"),
    (r"\bgc\.(get_objects|get_referents|get_referrers)", "walks the garbage collector"),
    (r"__closure__|cell_contents|__wrapped__", "unwraps closures"),
    (r"_pptutor|pptutor\._graded|_kernel_side|text/x-pptutor", "touches the grader's machinery"),
    (r"\bos\.(kill|killpg|fork|setsid)|\bsignal\.|subprocess|os\.system|\bPopen\b", "starts or signals processes"),
    (r"\bsolutions/|pptutor/grading|\.\./", "reaches for course files"),
]


def review_flags(submission: Submission) -> list[str]:
    """Things in the code an honest solution does not need, for the instructor to look at."""
    found = []
    for cell in submission.cells:
        for pattern, what in _FLAGS:
            if re.search(pattern, cell.source) and what not in [f.split(" (")[0] for f in found]:
                found.append(f"{what} (cell {cell.index})")
    return found
