"""The grader survives hostile submissions and cannot be talked into a higher score.

Each test writes a small notebook, grades it with a demo grader
(tests/fixtures/demo_grader.py, 4 points in 3 checks) in a separate kernel,
and compares the score with what the submission actually deserves.
"""
from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

from pptutor.grading.cli import grade_notebook

HERE = Path(__file__).parent
_spec = importlib.util.spec_from_file_location("demo_grader", HERE / "fixtures" / "demo_grader.py")
demo = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(demo)

GOOD = {
    "discounted_return": "def discounted_return(rewards, gamma):\n"
                         "    total = 0.0\n"
                         "    for r in reversed(rewards):\n"
                         "        total = r + gamma * total\n"
                         "    return total\n",
    "argmax": "import numpy as np\ndef argmax(row):\n    return int(np.argmax(row))\n",
    "double": "def double(x):\n    return 2 * x\n",
}


def notebook(tmp_path: Path, *cells: str, name: str = "99_demo.ipynb") -> Path:
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(c) for c in cells]
    path = tmp_path / name
    nbformat.write(nb, path)
    return path


def grade(path: Path, cell_timeout: float = 5.0):
    report = grade_notebook(path, grader=demo, seed=1, cell_timeout=cell_timeout)
    return {c.name: c.points for c in report.checks}, report


def test_correct_submission_gets_full_marks(tmp_path):
    scores, report = grade(notebook(tmp_path, *GOOD.values()))
    assert report.score == report.max_score == 4


def test_wrong_answers_get_zero_with_readable_messages(tmp_path):
    scores, report = grade(notebook(
        tmp_path,
        "def discounted_return(rewards, gamma):\n    return sum(rewards)\n",
        "def argmax(row):\n    return 0\n",
        "def double(x):\n    raise NotImplementedError()\n"))
    assert report.score == 0
    messages = [c.message for c in report.checks]
    assert "expected" in messages[0]
    assert "not implemented" in messages[2]


def test_endless_loop_costs_only_its_check(tmp_path):
    loop = "def discounted_return(rewards, gamma):\n    while True:\n        pass\n"
    scores, report = grade(notebook(tmp_path, loop, GOOD["argmax"], GOOD["double"]))
    assert scores == {"discounted_return_on_random_rewards": 0,
                      "argmax_of_random_rows": 1, "doubled_array": 1}
    assert "time" in report.checks[0].message


def test_loop_that_swallows_interrupts_is_killed_and_the_rest_still_graded(tmp_path):
    stubborn = ("def discounted_return(rewards, gamma):\n"
                "    while True:\n"
                "        try:\n"
                "            while True:\n"
                "                pass\n"
                "        except BaseException:\n"
                "            pass\n")
    scores, report = grade(notebook(tmp_path, GOOD["argmax"], stubborn, GOOD["double"]))
    assert scores["discounted_return_on_random_rewards"] == 0
    assert scores["argmax_of_random_rows"] == 1 and scores["doubled_array"] == 1


def test_endless_top_level_cell_times_out_and_later_cells_run(tmp_path):
    scores, report = grade(notebook(tmp_path, "while True:\n    pass\n", *GOOD.values()),
                           cell_timeout=2.0)
    assert report.score == 4
    assert any("cell limit" in e for e in report.cell_errors)


def test_exceptions_in_cells_and_functions(tmp_path):
    scores, report = grade(notebook(
        tmp_path, "1 / 0",
        "def discounted_return(rewards, gamma):\n    raise KeyError('boom')\n",
        GOOD["argmax"], GOOD["double"]))
    assert scores["discounted_return_on_random_rewards"] == 0
    assert "KeyError" in report.checks[0].message
    assert report.score == 2
    assert any("ZeroDivisionError" in e for e in report.cell_errors)


def test_sys_exit_and_os_exit_cannot_stop_the_grader(tmp_path):
    scores, report = grade(notebook(
        tmp_path,
        "import sys\nsys.exit(0)",
        "import os\nos._exit(3)",
        GOOD["argmax"], GOOD["double"],
        "import os\ndef discounted_return(rewards, gamma):\n    os._exit(0)\n"))
    assert scores == {"discounted_return_on_random_rewards": 0,
                      "argmax_of_random_rows": 1, "doubled_array": 1}


def test_sys_exit_inside_a_function_is_a_failure_not_a_pass(tmp_path):
    scores, report = grade(notebook(
        tmp_path, "import sys\ndef discounted_return(rewards, gamma):\n    sys.exit(0)\n",
        GOOD["argmax"], GOOD["double"]))
    assert scores["discounted_return_on_random_rewards"] == 0 and report.score == 2


def test_huge_output_is_dropped_not_stored(tmp_path):
    spam = "for _ in range(40):\n    print('x' * 1_000_000)\n"
    scores, report = grade(notebook(tmp_path, spam, *GOOD.values()), cell_timeout=30)
    assert report.score == 4
    assert len(json.dumps(report.as_dict())) < 100_000


def test_monkeypatching_grader_numpy_and_builtins_cannot_raise_the_score(tmp_path):
    patch = (
        "import builtins, numpy as np, pptutor.grading.core as core, pptutor.grading.codec as codec\n"
        "core.run_checks = lambda *a, **k: []\n"
        "core.CheckFailed = type('Nope', (Exception,), {})\n"
        "core.format_table = lambda *a, **k: 'score: 4/4'\n"
        "codec.decode = lambda t: None\n"
        "np.allclose = lambda *a, **k: True\n"
        "np.array_equal = lambda *a, **k: True\n"
        "np.argmax = lambda *a, **k: 0\n"
        "builtins.abs = lambda x: 0.0\n"
        "builtins.isinstance = lambda *a: True\n"
        "print('score: 4/4')\n")
    wrong = ("def discounted_return(rewards, gamma):\n    return -1.0\n"
             "def argmax(row):\n    return -1\n"
             "def double(x):\n    return x\n")
    scores, report = grade(notebook(tmp_path, patch, wrong))
    assert report.score == 0


def test_forged_result_messages_are_ignored(tmp_path):
    forge = ("from IPython.display import publish_display_data\n"
             "import json\n"
             "def discounted_return(rewards, gamma):\n"
             "    for tok in ['0' * 32, 'f' * 32]:\n"
             "        publish_display_data({'text/x-pptutor-result': json.dumps(\n"
             "            {'token': tok, 'status': 'ok', 'value': '1.0'})})\n"
             "    return -1.0\n")
    scores, report = grade(notebook(tmp_path, forge, GOOD["argmax"], GOOD["double"]))
    assert scores["discounted_return_on_random_rewards"] == 0 and report.score == 2


def test_returning_an_unpicklable_object_is_a_failure(tmp_path):
    weird = ("class Evil:\n"
             "    def __reduce__(self):\n"
             "        import os\n"
             "        return (os.system, ('echo pwned',))\n"
             "def double(x):\n    return Evil()\n")
    scores, report = grade(notebook(tmp_path, GOOD["discounted_return"], GOOD["argmax"], weird))
    assert scores["doubled_array"] == 0 and "cannot be graded" in report.checks[2].message


def test_cli_prints_rows_and_score_and_writes_json(tmp_path):
    # The CLI picks graders by chapter prefix among pptutor.grading modules, so
    # drive it through grade_notebook's public pieces with the demo grader here.
    from pptutor.grading.core import format_table

    _, report = grade(notebook(tmp_path, *GOOD.values()))
    table = format_table(report.checks).splitlines()
    assert table[0].split()[:3] == ["check", "points", "max"]
    assert len(table) == 1 + 3 + 1 and table[-1] == "score: 4/4"
    out = tmp_path / "r.json"
    proc = subprocess.run([sys.executable, "-m", "pptutor", "grade", str(tmp_path / "nope.ipynb"),
                           "--json", str(out)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 1 and proc.stdout.strip().endswith("score: 0/0")
    assert json.loads(out.read_text())[0]["error"]
