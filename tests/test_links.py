"""Every link a reader can follow resolves inside the repository (no ../shared, no dead paths)."""
from __future__ import annotations

import re
from pathlib import Path

import nbformat
import pytest

from pptutor.paths import CHAPTERS, ROOT

LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
DOCS = [ROOT / "README.md", ROOT / "CONTRIBUTING.md"]


def _markdown_sources() -> list[tuple[Path, str]]:
    out = [(p, p.read_text()) for p in DOCS]
    for nb_path in sorted(CHAPTERS.glob("[0-9][0-9]_*.ipynb")):
        nb = nbformat.read(nb_path, as_version=4)
        out.append((nb_path, "\n".join(c.source for c in nb.cells if c.cell_type == "markdown")))
    return out


@pytest.mark.parametrize("path,text", _markdown_sources(), ids=lambda v: v.name if isinstance(v, Path) else "")
def test_relative_links_resolve_inside_the_repository(path, text):
    for target in LINK.findall(text):
        if re.match(r"[a-z]+:", target) or target.startswith("#"):
            continue                                    # web links and in-page anchors
        file_part = target.split("#", 1)[0]
        resolved = (path.parent / file_part).resolve()
        assert resolved.is_relative_to(ROOT), f"{path.name} links outside the repository: {target}"
        assert resolved.exists(), f"{path.name} links to a missing file: {target}"
    assert "../shared" not in text, f"{path.name} points readers at ../shared, outside the repository"
