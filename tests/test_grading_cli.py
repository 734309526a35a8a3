"""``python -m pptutor grade``: feedback a student can act on, a class at a time, resumable runs, Ray.

Notebooks are graded with the demo grader (tests/fixtures/demo_grader.py, 4 points)
through ``grade_command`` (worker processes, sandboxed kernels) as the command line does.
"""
from __future__ import annotations

import csv
import json
import os
import secrets
import shutil
import subprocess
import sys
import time
import tempfile
from pathlib import Path

import nbformat
import pytest

import pptutor.grading.cli as cli
from pptutor.__main__ import main as pptutor_main
from pptutor.grading.cli import grade_command
from pptutor.grading.sandbox import sandbox_problem

HERE = Path(__file__).parent
DEMO = str(HERE / "fixtures" / "demo_grader.py")
PROBLEM = sandbox_problem()
needs_sandbox = pytest.mark.skipif(bool(PROBLEM) and not os.environ.get("PPTUTOR_REQUIRE_SANDBOX"),
                                   reason=f"the grading sandbox cannot start here: {PROBLEM}")
GOOD = ("def discounted_return(rewards, gamma):\n"
        "    total = 0.0\n"
        "    for r in reversed(rewards):\n"
        "        total = r + gamma * total\n"
        "    return total\n"
        "import numpy as np\n"
        "def argmax(row):\n    return int(np.argmax(row))\n"
        "def double(x):\n    return 2 * x\n")


def write_nb(path: Path, *cells: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(c) for c in cells]
    nbformat.write(nb, path)
    return path


def test_help_shows_every_default_and_the_exit_codes(capsys):
    with pytest.raises(SystemExit):
        pptutor_main(["grade", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    for flag, default in [("--cell-timeout", "60.0"), ("--notebook-timeout", "300.0"), ("--memory-mb", "4096"),
                          ("--max-processes", "256"), ("--max-file-mb", "64"), ("--layout", "files")]:
        assert flag in text and f"(default: {default})" in text, flag
    assert "exit status:" in text and "3 the sandbox cannot start here" in text


def test_without_a_sandbox_untrusted_notebooks_are_refused(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(cli, "sandbox_problem", lambda: "bwrap is not installed")
    write_nb(tmp_path / "99_demo.ipynb", GOOD)
    out = tmp_path / "r.json"
    assert grade_command([str(tmp_path)], json_path=str(out), grader=DEMO, jobs=1) == 3
    (row,) = json.loads(out.read_text())
    assert row["error"].startswith("refused: the sandbox cannot start here (bwrap is not installed)")
    assert row["score"] == 0 and row["max_score"] == 4
    assert "nothing was graded" in capsys.readouterr().err


@needs_sandbox
def test_feedback_full_messages_cell_errors_totals_and_csv(tmp_path, capsys):
    write_nb(tmp_path / "a" / "99_demo.ipynb",
             "def discounted_return(rewards, gamma):\n    return sum(rewards)\n",
             "def argmax(row):\n    return 0\n",
             "def double(x)\n    return 2 * x\n")                        # a SyntaxError on line 1
    write_nb(tmp_path / "b" / "99_demo.ipynb", GOOD)
    table, csv_path = tmp_path / "r.json", tmp_path / "r.csv"
    assert grade_command([str(tmp_path)], json_path=str(table), csv_path=str(csv_path), grader=DEMO, jobs=2,
                         seed=4, cell_timeout=10) == 0
    out = capsys.readouterr().out
    joined = " ".join(out.split())
    rows = {Path(r["notebook"]).parent.name: r for r in json.loads(table.read_text())}
    long_message = rows["a"]["checks"][0]["message"]
    assert len(long_message) > 60 and " ".join(long_message.split()) in joined     # shown in full, wrapped
    assert max(len(line) for line in out.splitlines()) <= 100
    assert "cell 2, line 1: SyntaxError" in joined
    missing = rows["a"]["checks"][2]["message"]
    assert "no function named double" in missing and "cell 2, line 1: SyntaxError" in missing
    assert "total over 2 notebooks: 4/8" in out
    with open(csv_path, newline="") as fh:
        lines = list(csv.DictReader(fh))
    totals = [r for r in lines if r["check"] == "TOTAL"]
    assert sorted(float(r["points"]) for r in totals) == [0.0, 4.0]
    assert all(r["seed"] == "4" and len(r["grader_version"]) == 12 for r in totals)


@needs_sandbox
def test_a_class_by_folders_and_by_roster_with_lms_table_and_resume(tmp_path, capsys):
    cls = tmp_path / "class"
    write_nb(cls / "ann" / "99_demo.ipynb", GOOD)
    write_nb(cls / "bob" / "99_demo.ipynb", "def double(x):\n    return 2 * x\n")
    store, lms = tmp_path / "results.sqlite", tmp_path / "lms.csv"
    args = dict(layout="folders", grader=DEMO, jobs=2, results_path=str(store), grades_path=str(lms), quiet=False)
    assert grade_command([str(cls)], **args) == 0
    first = capsys.readouterr().out
    assert "student ann: 4/4" in first and "student bob: 1/4" in first
    assert lms.read_text().splitlines() == ["student,99_demo (4),total,max", "ann,4,4,4", "bob,1,1,4"]
    # unchanged: nothing is graded again
    assert grade_command([str(cls)], **args) == 0
    assert capsys.readouterr().out.count("unchanged since it was last graded") == 2
    # bob resubmits: only bob is graded again
    write_nb(cls / "bob" / "99_demo.ipynb", GOOD)
    assert grade_command([str(cls)], **args) == 0
    third = capsys.readouterr().out
    assert third.count("unchanged since it was last graded") == 1 and "student bob: 4/4" in third
    # the same class from a roster file
    roster = tmp_path / "roster.csv"
    roster.write_text("student,file\nAnn Lee,class/ann/99_demo.ipynb\nBob Roe,class/bob/99_demo.ipynb\n")
    assert grade_command([], roster=str(roster), grader=DEMO, jobs=2, grades_path=str(lms), quiet=True) == 0
    assert "Ann Lee,4,4,4" in lms.read_text().splitlines()


@needs_sandbox
def test_a_killed_run_keeps_what_it_graded_and_leaves_no_sandbox_behind(tmp_path):
    import signal
    import time

    write_nb(tmp_path / "c" / "a" / "99_demo.ipynb", GOOD)
    write_nb(tmp_path / "c" / "b" / "99_demo.ipynb", "import time\nwhile True:\n    time.sleep(0.1)\n")
    out = tmp_path / "r.json"
    proc = subprocess.Popen([sys.executable, "-m", "pptutor", "grade", str(tmp_path / "c"), "--layout", "folders",
                             "--grader", DEMO, "--jobs", "1", "--json", str(out), "--cell-timeout", "120"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + 240
        while time.monotonic() < deadline and not (out.exists() and json.loads(out.read_text() or "[]")):
            time.sleep(0.5)
        time.sleep(3)                                   # the second notebook is running now
        below = descendants(proc.pid)                   # worker, bubblewraps, kernel
    finally:
        os.kill(proc.pid, signal.SIGKILL)               # only the grader's main process
        proc.wait(timeout=30)
    rows = json.loads(out.read_text())
    assert [(r["student"], r["score"]) for r in rows] == [("a", 4.0)]
    assert len(below) >= 3
    time.sleep(5)
    alive = [p for p in below if Path(f"/proc/{p}").exists()
             and Path(f"/proc/{p}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"]
    assert alive == []


def descendants(pid: int) -> list[int]:
    """Every process below ``pid`` now (from /proc's parent links)."""
    children: dict[int, list[int]] = {}
    for p in filter(str.isdigit, os.listdir("/proc")):
        try:
            ppid = int(Path(f"/proc/{p}/stat").read_text().rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            continue
        children.setdefault(ppid, []).append(int(p))
    out, todo = [], [pid]
    while todo:
        for c in children.get(todo.pop(), []):
            out.append(c)
            todo.append(c)
    return out


@needs_sandbox
def test_no_sandbox_is_said_in_the_report(tmp_path):
    write_nb(tmp_path / "99_demo.ipynb", GOOD)
    out = tmp_path / "r.json"
    assert grade_command([str(tmp_path)], json_path=str(out), grader=DEMO, jobs=1, no_sandbox=True) == 0
    (row,) = json.loads(out.read_text())
    assert row["score"] == 4 and row["sandboxed"] is False and "WITHOUT the sandbox" in row["warnings"][0]


@needs_sandbox
@pytest.mark.skipif(shutil.which("ray", path=str(Path(sys.executable).parent)) is None, reason="ray not installed")
def test_grading_on_a_local_ray_cluster_with_two_workers(tmp_path, monkeypatch):
    ray_bin = str(Path(sys.executable).parent / "ray")
    temp = Path(tempfile.mkdtemp(prefix="rt", dir="/tmp"))           # Ray's socket paths must stay short
    token = temp / "token"
    token.write_text(secrets.token_hex(32))
    env = dict(os.environ, RAY_AUTH_TOKEN_PATH=str(token), RAY_USAGE_STATS_ENABLED="0")
    for k, v in env.items():
        monkeypatch.setenv(k, v)
    port = str(20000 + secrets.randbelow(20000))
    start = subprocess.run([ray_bin, "start", "--head", "--num-cpus", "2", "--port", port, "--temp-dir", str(temp),
                            "--include-dashboard=false", "--disable-usage-stats"], env=env, capture_output=True,
                           text=True, timeout=180)
    try:
        assert start.returncode == 0, start.stderr[-2000:]
        write_nb(tmp_path / "c" / "a" / "99_demo.ipynb", GOOD)
        write_nb(tmp_path / "c" / "b" / "99_demo.ipynb", "def double(x):\n    return 2 * x\n")
        out = tmp_path / "r.json"
        assert grade_command([str(tmp_path / "c")], layout="folders", json_path=str(out), grader=DEMO,
                             ray=f"127.0.0.1:{port}", quiet=True) == 0
        rows = {r["student"]: r for r in json.loads(out.read_text())}
        assert rows["a"]["score"] == 4 and rows["b"]["score"] == 1 and rows["a"]["sandboxed"]
    finally:
        import ray

        ray.shutdown()
        subprocess.run([ray_bin, "stop", "--force"], env=env, capture_output=True, timeout=120)
        shutil.rmtree(temp, ignore_errors=True)


def _alive(pid: int) -> bool:
    """True while ``pid`` runs (a zombie waiting for a reaper counts as gone)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except (FileNotFoundError, IndexError):
        return False


def test_a_worker_that_dies_is_replaced_and_its_notebook_graded_once_more(tmp_path, capsys):
    """A grading worker that dies (here: killed by a trusted notebook's first run) costs a second try, not a
    row of zeros; a notebook that kills it every time ends as "not graded" after exactly two tries."""
    marker = tmp_path / "first_try_done"
    pids = tmp_path / "kernel_pids"
    kill_once = (f"import os, signal\nif not os.path.exists({str(marker)!r}):\n"
                 f"    open({str(marker)!r}, 'w').close()\n    open({str(pids)!r}, 'a').write(f'{{os.getpid()}}\\n')\n"
                 f"    os.kill(os.getppid(), signal.SIGKILL)\n")
    count = tmp_path / "tries"
    kill_always = (f"import os, signal\nopen({str(count)!r}, 'a').write('x')\n"
                   "os.kill(os.getppid(), signal.SIGKILL)\n")
    write_nb(tmp_path / "class" / "a" / "99_demo.ipynb", kill_once, GOOD)
    write_nb(tmp_path / "class" / "b" / "99_demo.ipynb", kill_always, GOOD)
    write_nb(tmp_path / "class" / "c" / "99_demo.ipynb", GOOD)
    out = tmp_path / "r.json"
    code = grade_command([str(tmp_path / "class")], layout="folders", grader=DEMO, json_path=str(out), jobs=2,
                         seed=3, no_sandbox=True, quiet=True)
    rows = {r["student"]: r for r in json.loads(out.read_text())}
    assert code == 1 and set(rows) == {"a", "b", "c"}
    assert rows["a"]["error"] == "" and sum(c["points"] for c in rows["a"]["checks"]) == 4
    assert any("second try" in w and "worker died" in w for w in rows["a"]["warnings"])
    assert rows["b"]["error"].startswith("not graded: the grading worker died") and count.read_text() == "xx"
    assert rows["c"]["error"] == "" and sum(c["points"] for c in rows["c"]["checks"]) == 4
    # the kernel whose worker was killed does not live on (it gets SIGKILL with its worker)
    if shutil.which("setpriv"):
        (pid,) = [int(x) for x in pids.read_text().split()]
        deadline = time.monotonic() + 10
        while _alive(pid) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not _alive(pid), f"kernel {pid} outlived its grading worker"
