"""The course's own tools: quiet pybullet import, reproducible execution, the CLI."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

from pptutor.book.execute import execute_notebook

ROOT = Path(__file__).resolve().parents[1]


def test_pybullet_banner_never_reaches_stdout_or_stderr():
    code = "from pptutor.sim.bullet import import_pybullet, connect_direct\np = import_pybullet()\nconnect_direct()\nprint('ok')"
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "ok"
    assert "build time" not in proc.stderr and "build time" not in proc.stdout
    # and the banner does exist when pybullet is imported plainly (so the test means something)
    plain = subprocess.run([sys.executable, "-c", "import pybullet"], capture_output=True, text=True, timeout=60)
    assert "build time" in plain.stdout + plain.stderr


def _demo_notebook(path: Path) -> Path:
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nb.cells = [
        nbformat.v4.new_markdown_cell("# 99 · Demo"),
        nbformat.v4.new_code_cell("import numpy as np\nrng = np.random.default_rng(0)\nprint(rng.integers(0, 100, 5))"),
        nbformat.v4.new_code_cell("import matplotlib.pyplot as plt\nplt.plot([0, 1], [1, 0]); plt.show()"),
        nbformat.v4.new_code_cell("import ipywidgets as w\nw.IntSlider(value=3, description='k')"),
    ]
    nbformat.write(nb, path)
    return path


def test_re_executing_an_unchanged_notebook_is_byte_identical(tmp_path):
    path = _demo_notebook(tmp_path / "99_demo.ipynb")
    execute_notebook(path)
    first = path.read_bytes()
    execute_notebook(path)
    assert path.read_bytes() == first
    nb = nbformat.read(path, as_version=4)
    assert [c.execution_count for c in nb.cells if c.cell_type == "code"] == [1, 2, 3]
    assert "widgets" in nb.metadata, "widget state must be stored for the static book"
    assert not any("execution" in c.metadata for c in nb.cells), "no timing metadata"
    assert nb.cells[1].outputs[0]["text"].strip() == str(__import__("numpy").random.default_rng(0).integers(0, 100, 5))


def test_execute_rejects_a_missing_notebook(tmp_path):
    with pytest.raises(ValueError, match="path"):
        execute_notebook(tmp_path / "nope.ipynb")


def test_exercises_cli_check_mode_reports_stale_files(tmp_path):
    sol, ex = tmp_path / "solutions", tmp_path / "exercises"
    sol.mkdir()
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell("def f():\n    ### BEGIN SOLUTION\n    return 1\n    ### END SOLUTION\n")]
    nbformat.write(nb, sol / "01_x.ipynb")
    run = lambda *a: subprocess.run([sys.executable, "-m", "pptutor", "exercises", "--solutions", str(sol),
                                     "--out", str(ex), *a], capture_output=True, text=True, timeout=60)
    assert run("--check").returncode == 1
    assert run().returncode == 0
    assert run("--check").returncode == 0
    text = json.loads((ex / "01_x.ipynb").read_text())["cells"][0]["source"]
    assert "raise NotImplementedError()" in "".join(text) and "return 1" not in "".join(text)
