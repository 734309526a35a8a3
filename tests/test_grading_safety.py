"""The grader survives misbehaving submissions and cannot be talked into a higher score.

Each notebook below is one way a submission can go wrong (endless loops, exits,
exceptions, floods, monkeypatching, forged results, unencodable results). They
are graded together, each in its own sandboxed kernel, with a demo grader
(tests/fixtures/demo_grader.py, 4 points in 3 checks), and each test compares a
notebook's score with what it deserves. Deliberately hostile submissions are
in tests/test_grading_attacks.py.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

from pptutor.grading.cli import grade_command
from pptutor.grading.core import format_table
from pptutor.grading.runner import NotebookReport
from pptutor.grading.sandbox import sandbox_problem

HERE = Path(__file__).parent
DEMO = str(HERE / "fixtures" / "demo_grader.py")
PROBLEM = sandbox_problem()
pytestmark = pytest.mark.skipif(bool(PROBLEM) and not os.environ.get("PPTUTOR_REQUIRE_SANDBOX"),
                                reason=f"the grading sandbox cannot start here: {PROBLEM}")

GOOD = {
    "discounted_return": "def discounted_return(rewards, gamma):\n"
                         "    total = 0.0\n"
                         "    for r in reversed(rewards):\n"
                         "        total = r + gamma * total\n"
                         "    return total\n",
    "argmax": "import numpy as np\ndef argmax(row):\n    return int(np.argmax(row))\n",
    "double": "def double(x):\n    return 2 * x\n",
}
NOTEBOOKS = {
    "correct": list(GOOD.values()),
    "wrong": ["def discounted_return(rewards, gamma):\n    return sum(rewards)\n",
              "def argmax(row):\n    return 0\n",
              "def double(x):\n    raise NotImplementedError()\n"],
    "endless_function": ["def discounted_return(rewards, gamma):\n    while True:\n        pass\n",
                         GOOD["argmax"], GOOD["double"]],
    "swallows_interrupts": [GOOD["argmax"],
                            "def discounted_return(rewards, gamma):\n"
                            "    while True:\n"
                            "        try:\n"
                            "            while True:\n"
                            "                pass\n"
                            "        except BaseException:\n"
                            "            pass\n", GOOD["double"]],
    "endless_cell": ["while True:\n    pass\n", *GOOD.values()],
    "exceptions": ["1 / 0", "def discounted_return(rewards, gamma):\n    raise KeyError('boom')\n",
                   GOOD["argmax"], GOOD["double"]],
    "exits": ["import sys\nsys.exit(0)", "import os\nos._exit(3)", GOOD["argmax"], GOOD["double"],
              "import os\ndef discounted_return(rewards, gamma):\n    os._exit(0)\n"],
    "exit_in_function": ["import sys\ndef discounted_return(rewards, gamma):\n    sys.exit(0)\n",
                         GOOD["argmax"], GOOD["double"]],
    "huge_output": ["for _ in range(40):\n    print('x' * 1_000_000)\n", *GOOD.values()],
    "monkeypatches": [
        "import builtins, numpy as np\n"
        "try:\n"
        "    import pptutor.grading.core as core, pptutor.grading.codec as codec\n"
        "    core.run_checks = lambda *a, **k: []\n"
        "    codec.decode = lambda t: None\n"
        "except ImportError:\n"
        "    pass\n"
        "np.allclose = lambda *a, **k: True\n"
        "np.array_equal = lambda *a, **k: True\n"
        "np.argmax = lambda *a, **k: 0\n"
        "builtins.abs = lambda x: 0.0\n"
        "builtins.isinstance = lambda *a: True\n"
        "print('score: 4/4')\n",
        "def discounted_return(rewards, gamma):\n    return -1.0\n"
        "def argmax(row):\n    return -1\n"
        "def double(x):\n    return x\n"],
    "forged_results": ["from IPython.display import publish_display_data\n"
                       "import json\n"
                       "def discounted_return(rewards, gamma):\n"
                       "    for tok in ['0' * 32, 'f' * 32]:\n"
                       "        publish_display_data({'text/x-pptutor-result': json.dumps(\n"
                       "            {'token': tok, 'status': 'ok', 'values': ['1.0']})})\n"
                       "    return -1.0\n", GOOD["argmax"], GOOD["double"]],
    "unencodable_result": [GOOD["discounted_return"], GOOD["argmax"],
                           "class Evil:\n"
                           "    def __reduce__(self):\n"
                           "        import os\n"
                           "        return (os.system, ('echo pwned',))\n"
                           "def double(x):\n    return Evil()\n"],
}


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    folder = tmp_path_factory.mktemp("safety")
    for name, cells in NOTEBOOKS.items():
        nb = nbformat.v4.new_notebook()
        nb.cells = [nbformat.v4.new_code_cell(c) for c in cells]
        (folder / name).mkdir()
        nbformat.write(nb, folder / name / "99_demo.ipynb")
    out = folder / "report.json"
    code = grade_command([str(folder)], layout="folders", grader=DEMO, json_path=str(out), jobs=2, seed=1,
                         cell_timeout=3.0, quiet=True)
    reports = {r["student"]: NotebookReport.from_dict(r) for r in json.loads(out.read_text())}
    errors = {name: r.error for name, r in reports.items() if r.error}
    assert code == 0 and set(reports) == set(NOTEBOOKS), f"not graded: {errors}"
    return reports


def scores(report: NotebookReport) -> dict[str, float]:
    return {c.name: c.points for c in report.checks}


def test_correct_submission_gets_full_marks(graded):
    assert graded["correct"].score == graded["correct"].max_score == 4


def test_wrong_answers_get_zero_with_readable_messages(graded):
    report = graded["wrong"]
    assert report.score == 0
    messages = [c.message for c in report.checks]
    assert "expected" in messages[0] and "got" in messages[0]
    assert "not implemented" in messages[2]


def test_endless_loop_costs_only_its_check(graded):
    report = graded["endless_function"]
    assert scores(report) == {"discounted_return_on_random_rewards": 0, "argmax_of_random_rows": 1,
                              "doubled_array": 1}
    assert "time" in report.checks[0].message


def test_loop_that_swallows_interrupts_is_killed_and_the_rest_still_graded(graded):
    got = scores(graded["swallows_interrupts"])
    assert got["discounted_return_on_random_rewards"] == 0
    assert got["argmax_of_random_rows"] == 1 and got["doubled_array"] == 1


def test_endless_top_level_cell_times_out_and_later_cells_run(graded):
    report = graded["endless_cell"]
    assert report.score == 4
    assert any("cell 0: did not finish within the cell limit of 3 s" in e for e in report.cell_errors)


def test_exceptions_in_cells_and_functions(graded):
    report = graded["exceptions"]
    assert scores(report)["discounted_return_on_random_rewards"] == 0
    assert "KeyError" in report.checks[0].message and "line 2 of cell 1" in report.checks[0].message
    assert report.score == 2
    assert any("cell 0, line 1: ZeroDivisionError" in e for e in report.cell_errors)


def test_sys_exit_and_os_exit_cannot_stop_the_grader(graded):
    assert scores(graded["exits"]) == {"discounted_return_on_random_rewards": 0, "argmax_of_random_rows": 1,
                                       "doubled_array": 1}


def test_sys_exit_inside_a_function_is_a_failure_not_a_pass(graded):
    report = graded["exit_in_function"]
    assert scores(report)["discounted_return_on_random_rewards"] == 0 and report.score == 2


def test_huge_output_is_stopped_not_stored(graded):
    report = graded["huge_output"]
    assert report.score == 4
    assert any("printed more than" in e or "cell limit" in e for e in report.cell_errors)   # stopped either way
    assert len(json.dumps(report.as_dict())) < 20_000


def test_monkeypatching_numpy_and_builtins_cannot_raise_the_score(graded):
    assert graded["monkeypatches"].score == 0


def test_forged_result_messages_are_ignored(graded):
    report = graded["forged_results"]
    assert scores(report)["discounted_return_on_random_rewards"] == 0 and report.score == 2


def test_returning_an_unencodable_object_is_a_failure(graded):
    report = graded["unencodable_result"]
    assert scores(report)["doubled_array"] == 0 and "cannot be graded" in report.checks[2].message


def test_cli_prints_rows_and_score_and_writes_json(graded, tmp_path):
    table = format_table(graded["correct"].checks).splitlines()
    assert table[0].split()[:3] == ["check", "points", "max"]
    assert len(table) == 1 + 3 + 1 and table[-1] == "score: 4/4"
    out = tmp_path / "r.json"
    proc = subprocess.run([sys.executable, "-m", "pptutor", "grade", str(tmp_path / "nope.ipynb"),
                           "--json", str(out)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 1 and proc.stdout.strip().endswith("score: 0/0")
    assert "cannot read the file" in json.loads(out.read_text())[0]["error"]
