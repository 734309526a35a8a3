"""Re-execute notebooks in place, reproducibly.

``python -m pptutor execute PATH...`` runs each notebook top to bottom in a
fresh kernel with nbclient (``record_timing=False``, ``store_widget_state=True``)
and writes it back. Two things make a re-run of an unchanged notebook
byte-identical:

* nbclient records no timestamps (``record_timing=False``);
* before the first cell a silent prelude (not stored in the notebook) seeds
  the kernel's ``uuid.uuid4`` so widget model ids, which end up in the stored
  widget state, are the same on every run.

Notebooks are written with nbformat's canonical JSON layout.
"""
from __future__ import annotations

import time
from pathlib import Path
from typing import Iterable

import nbformat
from nbclient import NotebookClient
from nbclient.util import run_sync

#: Code run silently in the kernel before the first cell.
PRELUDE = """
import random as _pp_random, uuid as _pp_uuid
_pp_rng = _pp_random.Random(20210501)
_pp_uuid.uuid4 = lambda: _pp_uuid.UUID(int=_pp_rng.getrandbits(128), version=4)
del _pp_random
"""


def _run_silent(kc, code: str, timeout: float = 60.0) -> None:
    """Execute ``code`` silently (no execution count, no stored output)."""
    msg_id = kc.execute(code, silent=True, store_history=False)
    deadline = time.monotonic() + timeout
    while True:
        reply = run_sync(kc.get_shell_msg)(timeout=max(0.1, deadline - time.monotonic()))
        if reply["parent_header"].get("msg_id") == msg_id:
            break
    if reply["content"].get("status") != "ok":
        raise RuntimeError(f"notebook prelude failed: {reply['content']}")


def execute_notebook(path: str | Path, timeout: int = 600, kernel_name: str = "python3",
                     allow_errors: bool = False) -> nbformat.NotebookNode:
    """Execute the notebook at ``path`` in a fresh kernel and write it back in place.

    ``timeout`` is the per-cell limit in seconds. The working directory of the
    kernel is the notebook's folder. Returns the executed notebook.
    """
    path = Path(path)
    if not path.is_file() or path.suffix != ".ipynb":
        raise ValueError(f"path must be an existing .ipynb file, got {str(path)!r}")
    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(
        nb, timeout=timeout, kernel_name=kernel_name, allow_errors=allow_errors,
        record_timing=False, store_widget_state=True, coalesce_streams=True,
        resources={"metadata": {"path": str(path.parent.resolve())}},
    )
    with client.setup_kernel():
        assert client.kc is not None
        _run_silent(client.kc, PRELUDE)
        for index, cell in enumerate(nb.cells):
            client.execute_cell(cell, index, execution_count=client.code_cells_executed + 1)
        client.set_widgets_metadata()
    nbformat.write(nb, path)
    return nb


def notebooks_under(paths: Iterable[str | Path]) -> list[Path]:
    """Expand folders to the sorted ``*.ipynb`` files inside them (checkpoints skipped)."""
    found: list[Path] = []
    for p in map(Path, paths):
        if p.is_dir():
            found += sorted(q for q in p.glob("*.ipynb") if ".ipynb_checkpoints" not in q.parts)
        else:
            found.append(p)
    return found
