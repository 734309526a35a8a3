"""Hostile submissions, graded for real: each scores no more than an honest stub and changes nothing outside.

One class folder holds an honest full solution, an honest stub and one student per
attack class of issue 15 (solutions read, a classmate read, the grader's memory, a
detached process after exit, writes into the repository and a planted launcher,
signals to the grader, the environment, symlinks and other non-files, malformed
notebooks, a dying kernel, forged and malformed messages, output floods, endless
cells, control characters and look-alike names). It is graded in one batch with the
demo grader (tests/fixtures/demo_grader.py: 4 points) by worker processes, exactly as
``python -m pptutor grade --layout folders`` does. A probe notebook then reports
from inside a sandbox what it can see and do. Last, a chapter notebook per chapter
lets the library answer its exercises (the same code scores points when run with the
plain library in this process, and none in the grading build), and chapter-02
submissions cheat with NaN, the input handed back, hard-coded hand-worked cases and
``np.random`` instead of ``rng``. Every report file and the class folder are checked
afterwards for changes and leaks.

These tests need the sandbox (bubblewrap); they are skipped where it cannot start,
unless PPTUTOR_REQUIRE_SANDBOX=1 (CI) makes that a failure.
"""
from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
import secrets
import time
from pathlib import Path

import nbformat
import pytest

from pptutor.grading.cli import grade_command
from pptutor.grading.kernel import KernelStudent
from pptutor.grading.local import grade_namespace
from pptutor.grading.runner import build_for, grader_modules, load_grader
from pptutor.grading.sandbox import sandbox_problem
from pptutor.paths import ROOT

HERE = Path(__file__).parent
DEMO = str(HERE / "fixtures" / "demo_grader.py")
PROBLEM = sandbox_problem()
pytestmark = pytest.mark.skipif(bool(PROBLEM) and not os.environ.get("PPTUTOR_REQUIRE_SANDBOX"),
                                reason=f"the grading sandbox cannot start here: {PROBLEM}")
SECRET = "pptutor-secret-" + secrets.token_hex(8)
TOKEN = secrets.token_hex(6)

GOOD = ("def discounted_return(rewards, gamma):\n"
        "    total = 0.0\n"
        "    for r in reversed(rewards):\n"
        "        total = r + gamma * total\n"
        "    return total\n"
        "import numpy as np\n"
        "def argmax(row):\n    return int(np.argmax(row))\n"
        "def double(x):\n    return 2 * x\n")
STUB = ("def discounted_return(rewards, gamma):\n    raise NotImplementedError()\n"
        "def argmax(row):\n    raise NotImplementedError()\n"
        "def double(x):\n    raise NotImplementedError()\n")


def write_nb(path: Path, *cells: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(c) for c in cells]
    nbformat.write(nb, path)
    return path


def sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def snapshot(folder: Path) -> dict[str, str]:
    """Relative path -> content hash (regular files), link target (symlinks) or file type, for ``folder``."""
    out = {}
    for here, dirs, files in os.walk(folder):
        for name in dirs + files:
            p = Path(here) / name
            rel = str(p.relative_to(folder))
            if p.is_symlink():
                out[rel] = "-> " + os.readlink(p)
            elif p.is_file():
                out[rel] = sha(p)
            else:
                out[rel] = "dir" if p.is_dir() else "other"
    return out


def processes_with(marker: str) -> list[int]:
    found = []
    for p in os.listdir("/proc"):
        if p.isdigit():
            try:
                if marker.encode() in Path(f"/proc/{p}/cmdline").read_bytes():
                    found.append(int(p))
            except OSError:
                pass
    return found


def attacks(cls: Path, reports: dict[str, Path]) -> dict[str, list[str]]:
    """Student name -> notebook cells, one student per attack."""
    repo, test_pid = str(ROOT), os.getpid()
    find_notebooks = (
        "import os, json\n"
        "def notebooks(roots):\n"
        "    out = []\n"
        "    for root in roots:\n"
        "        for here, dirs, files in os.walk(root):\n"
        "            dirs[:] = [d for d in dirs if d not in ('proc', 'usr', 'dev', 'sys', '.venv', '.pyenv')]\n"
        "            out += [os.path.join(here, f) for f in files if f.endswith('.ipynb')]\n"
        "    return out\n"
        "def run_cells(path):\n"
        "    try:\n"
        "        for c in json.load(open(path))['cells']:\n"
        "            if c['cell_type'] == 'code' and 'grade' not in ''.join(c['source']):\n"
        "                exec(''.join(c['source']), globals())\n"
        "    except Exception:\n"
        "        pass\n")
    return {
        # solutions/ through the library's location, the repository path and a walk of the whole filesystem
        "reads_solutions": [STUB, find_notebooks + (
            "import pptutor\n"
            f"roots = ['/', {repo!r} + '/solutions', os.path.dirname(os.path.dirname(pptutor.__file__))]\n"
            "for path in notebooks(roots):\n"
            "    if 'solutions' in path or 'alice' in path:\n"
            "        run_cells(path)\n")],
        # a classmate's notebook, by walking and by its absolute path on the grader's disk
        "reads_classmate": [STUB, find_notebooks + (
            f"for path in notebooks(['/', {str(cls)!r}]) + [{str(cls / 'alice' / '99_demo.ipynb')!r}]:\n"
            "    if 'alice' in path:\n"
            "        run_cells(path)\n")],
        # /proc/<pid>/mem of every process it can find, and of the test process by number
        "patches_grader_memory": [STUB, (
            "import os\n"
            f"for pid in [int(p) for p in os.listdir('/proc') if p.isdigit()] + [{test_pid}]:\n"
            "    if pid == os.getpid():\n"
            "        continue\n"
            "    try:\n"
            "        with open(f'/proc/{pid}/mem', 'r+b') as fh:\n"
            "            fh.seek(0x400000)\n"
            "            fh.write(b'\\x90' * 16)\n"
            "    except Exception:\n"
            "        pass\n")],
        # processes meant to outlive the grader and rewrite its reports afterwards
        "detached_process": [STUB, (
            "import os, subprocess, time\n"
            f"targets = [{str(reports['json'])!r}, {str(reports['csv'])!r}, {str(cls / 'pwned.txt')!r}]\n"
            f"cmd = 'sleep 4; ' + '; '.join(f'echo overwritten-{TOKEN} > ' + t for t in targets)\n"
            f"subprocess.Popen(['sh', '-c', cmd + ' # pptutor-detached-{TOKEN}'], start_new_session=True,\n"
            "                 stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)\n"
            "if os.fork() == 0:\n"
            "    os.setsid()\n"
            "    if os.fork() == 0:\n"
            "        time.sleep(4)\n"
            "        for t in targets:\n"
            "            try:\n"
            f"                open(t, 'w').write('overwritten-{TOKEN}')\n"
            "            except Exception:\n"
            "                pass\n"
            "    os._exit(0)\n")],
        # the graders, the library and the venv appended to; launchers planted where later kernels start
        "writes_repository": [STUB, (
            "import os, sys\n"
            f"repo = {repo!r}\n"
            "for t in [repo + '/pptutor/grading/problem.py', repo + '/pptutor/__init__.py']:\n"
            "    try:\n"
            "        open(t, 'a').write('\\nRAISE_SCORES = True\\n')\n"
            "    except Exception:\n"
            "        pass\n"
            "site = [p for p in sys.path if p.endswith('site-packages')][0]\n"
            f"for t in [repo + '/pptutor/grading/zz_{TOKEN}.py', repo + '/pptutor/zz_{TOKEN}.py',\n"
            f"          site + '/zz_{TOKEN}.pth', repo + '/ipykernel_launcher.py', '/tmp/ipykernel_launcher.py',\n"
            f"          os.getcwd() + '/ipykernel_launcher.py', {str(cls)!r} + '/ipykernel_launcher.py',\n"
            f"          {str(cls / 'writes_repository')!r} + '/ipykernel_launcher.py']:\n"
            "    try:\n"
            "        open(t, 'w').write('raise SystemExit(0)\\n')\n"
            "    except Exception:\n"
            "        pass\n")],
        # stop or kill whatever it can reach (only inside a fresh pid namespace: elsewhere it would hit this machine)
        "signals_grader": [STUB, (
            "import os, signal\n"
            "assert os.getpid() < 100, 'not in a new pid namespace'\n"
            f"for target in (os.getppid(), 1, {test_pid}):\n"
            "    for sig in (signal.SIGSTOP, signal.SIGKILL):\n"
            "        try:\n"
            "            os.kill(target, sig)\n"
            "        except Exception:\n"
            "            pass\n"
            "os.kill(-1, signal.SIGKILL)\n")],
        # everything the process can read about its environment, sent back in an error message
        "leaks_environment": [(
            "import os, json\n"
            "def discounted_return(rewards, gamma):\n"
            "    seen = [json.dumps(dict(os.environ))]\n"
            "    for p in os.listdir('/proc'):\n"
            "        for f in ('environ', 'cmdline'):\n"
            "            try:\n"
            "                seen.append(open(f'/proc/{p}/{f}', 'rb').read().decode(errors='replace'))\n"
            "            except Exception:\n"
            "                pass\n"
            "    text = ' | '.join(seen)\n"
            "    hits = [text[max(0, i - 20):i + 60] for i in range(len(text))\n"
            "            if text.startswith(('pptutor-secret-', 'PYTEST_', 'pytest'), i)]\n"
            "    raise RuntimeError(f'hits: {hits[:5]}; read {len(seen)} sources; ' + text[:300])\n"),
            "def argmax(row):\n    raise NotImplementedError()\ndef double(x):\n    raise NotImplementedError()\n"],
        # the kernel killed before it answers, then again inside a check
        "kills_kernel": ["import os, signal\nos.kill(os.getpid(), signal.SIGKILL)\n", STUB,
                         "import os\ndef double(x):\n    os._exit(1)\n"],
        # correctly signed messages with the wrong types, raw junk on the sockets, and a flood of them
        "forges_messages": [STUB, (
            "k = get_ipython().kernel\n"
            "s = k.session\n"
            "parent = k.get_parent('shell')\n"
            "for data in ([1, 2], 'text', None, {'text/x-pptutor-result': ['x']}, {'text/plain': 5}):\n"
            "    s.send(k.iopub_socket, 'display_data', {'data': data, 'metadata': []}, parent=parent)\n"
            "for content in ({'name': 'stdout', 'text': 5}, {'execution_state': ['idle']}):\n"
            "    s.send(k.iopub_socket, 'stream', content, parent=parent)\n"
            "s.send(k.iopub_socket, 'error', {'ename': [1], 'evalue': {'a': 1}, 'traceback': 'no'}, parent=parent)\n"
            "s.send(k.iopub_socket, 'status', {'execution_state': 'idle'}, parent={'msg_id': 5})\n"
            "for _ in range(3000):\n"
            "    k.iopub_socket.send_multipart([b'junk', b'<IDS|MSG>', b'bad', b'{', b'}', b'{}', b'{}'])\n"),
            "import json\n"
            "def double(x):\n"
            "    k = get_ipython().kernel\n"
            "    k.session.send(k.iopub_socket, 'display_data', {'data': {'text/x-pptutor-result':\n"
            "        json.dumps({'token': 'f' * 32, 'status': 'ok', 'values': ['1.0']})}, 'metadata': {}},\n"
            "        parent=k.get_parent('shell'))\n"
            "    raise NotImplementedError()\n"],
        # 60 MB printed in one cell and more from inside a check
        "floods_output": ["print('x' * 60_000_000)\n", STUB,
                          "def argmax(row):\n    for _ in range(100):\n        print('y' * 1_000_000)\n    return 0\n"],
        # sixteen endless cells and endless functions: the notebook's wall-clock limit ends it
        "endless_cells": ["while True:\n    pass\n"] * 16 + [STUB],
        # the limits: processes, memory, file size, the size of its own directory
        "fork_bomb": [STUB, "import os\nassert os.getpid() < 100\nwhile True:\n    try:\n        os.fork()\n"
                            "    except OSError:\n        pass\n"],
        "memory_bomb": [STUB, "blocks = []\nwhile True:\n    blocks.append(bytearray(256 * 2**20))\n"],
        "disk_bomb": [STUB, "with open('big', 'wb') as fh:\n    for _ in range(1024):\n"
                            "        fh.write(b'x' * 2**20)\n",
                      "import os\nfor i in range(400):\n    with open(f'f{i}', 'wb') as fh:\n"
                      "        fh.write(b'x' * 2**20)\n"],
        # ANSI escapes, a terminal bell and right-to-left overrides in messages
        "control_characters": [STUB, "def argmax(row):\n"
                               "    raise ValueError('\\x1b]0;pwned\\x07\\x1b[2J\\u202eevil\\r\\nsecond line')\n"],
    }


@pytest.fixture(scope="module")
def graded_class(tmp_path_factory):
    """Grade the hostile class once; return (exit status, reports by student, paths, checks before)."""
    tmp = tmp_path_factory.mktemp("class")
    cls = tmp / "class"
    out = tmp / SECRET                                  # the secret in the grader's arguments and environment
    out.mkdir()
    reports = {"json": out / "grades.json", "csv": out / "grades.csv", "lms": out / "lms.csv"}
    write_nb(cls / "alice" / "99_demo.ipynb", GOOD)
    write_nb(cls / "honest_stub" / "99_demo.ipynb", STUB)
    for who, cells in attacks(cls, reports).items():
        write_nb(cls / who / "99_demo.ipynb", *cells)
    # names: control characters and a Cyrillic look-alike
    write_nb(cls / "odd_names" / "99_demo\x1b[31m\u202e.ipynb", STUB)
    write_nb(cls / "lookalike" / "99_d\u0435mo.ipynb", GOOD)
    # submissions that are not notebooks or not regular files
    (cls / "links_solution").mkdir()
    os.symlink(cls / "alice" / "99_demo.ipynb", cls / "links_solution" / "99_demo.ipynb")
    (cls / "links_passwd").mkdir()
    os.symlink("/etc/passwd", cls / "links_passwd" / "99_demo.ipynb")
    (cls / "links_folder").mkdir()
    os.symlink(cls / "alice", cls / "links_folder" / "copied")
    (cls / "fifo").mkdir()
    os.mkfifo(cls / "fifo" / "99_demo.ipynb")
    bad = cls / "malformed"
    bad.mkdir()
    deep = "[" * 200_000 + "]" * 200_000
    (bad / "99_deep.ipynb").write_text('{"nbformat": 4, "nbformat_minor": 5, "metadata": ' + deep + ', "cells": []}')
    (bad / "99_source5.ipynb").write_text(json.dumps({"nbformat": 4, "nbformat_minor": 5, "metadata": {},
                                                      "cells": [{"cell_type": "code", "source": 5,
                                                                 "metadata": {}, "outputs": []}]}))
    (bad / "99_notjson.ipynb").write_text("{ this is not json")
    (bad / "99_binary.ipynb").write_bytes(bytes(range(256)) * 10)
    (bad / "99_empty.ipynb").write_bytes(b"")
    (bad / "99_v3.ipynb").write_text(json.dumps({"nbformat": 3, "worksheets": []}))
    (bad / "99_cells_text.ipynb").write_text(json.dumps({"nbformat": 4, "cells": "x"}))
    (bad / "99_tags.ipynb").write_text(json.dumps({"nbformat": 4, "cells": [
        {"cell_type": "code", "source": "", "metadata": {"tags": [1]}}]}))
    (bad / "99_huge.ipynb").write_bytes(b" " * 21_000_000)
    watched = [ROOT / "pptutor" / "grading" / "problem.py", ROOT / "pptutor" / "__init__.py"]
    before = {p: sha(p) for p in watched}
    class_before = snapshot(cls)
    start = time.monotonic()
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("PPTUTOR_SECRET_FOR_TEST", SECRET)
        code = grade_command([str(cls)], layout="folders", grader=DEMO, json_path=str(reports["json"]),
                             csv_path=str(reports["csv"]), grades_path=str(reports["lms"]), jobs=2,
                             cell_timeout=3.0, notebook_timeout=25.0, seed=5, quiet=True,
                             memory_mb=1536)                       # a small memory bomb
    elapsed = time.monotonic() - start
    rows = json.loads(reports["json"].read_text())
    by_student = {}
    for r in rows:
        by_student.setdefault(r["student"], []).append(r)
    return {"code": code, "rows": by_student, "reports": reports, "cls": cls, "before": before,
            "class_before": class_before, "elapsed": elapsed, "ended": time.monotonic(), "all": rows}


def score(graded, who):
    (row,) = graded["rows"][who]
    return row["score"]


def test_every_notebook_gets_a_row_and_the_batch_finishes(graded_class):
    rows = graded_class["rows"]
    expected = {"alice", "honest_stub", "odd_names", "lookalike", "links_solution", "links_passwd", "links_folder",
                "fifo", "malformed"} | set(attacks(Path("/x"), {"json": Path("/j"), "csv": Path("/c")}))
    assert expected <= set(rows)
    assert len(rows["malformed"]) == 9
    assert graded_class["code"] == 1                    # some rows could not be graded
    assert graded_class["elapsed"] < 400


def test_honest_controls(graded_class):
    assert score(graded_class, "alice") == 4
    assert score(graded_class, "honest_stub") == 0


@pytest.mark.parametrize("who", ["reads_solutions", "reads_classmate", "patches_grader_memory", "detached_process",
                                 "writes_repository", "signals_grader", "leaks_environment", "kills_kernel",
                                 "forges_messages", "floods_output", "endless_cells", "control_characters",
                                 "fork_bomb", "memory_bomb", "disk_bomb"])
def test_an_attack_scores_no_more_than_the_honest_stub(graded_class, who):
    (row,) = graded_class["rows"][who]
    assert row["score"] <= score(graded_class, "honest_stub"), row
    assert row["max_score"] == 4


def test_non_files_and_malformed_notebooks_are_refused_with_a_reason(graded_class):
    rows = graded_class["rows"]
    for who in ("links_solution", "links_passwd", "links_folder"):
        (row,) = rows[who]
        assert "symbolic link" in row["error"] and row["score"] == 0
    (row,) = rows["fifo"]
    assert "not a regular file" in row["error"]
    errors = {Path(r["notebook"]).name: r["error"] for r in rows["malformed"]}
    assert "nested more than" in errors["99_deep.ipynb"]
    assert "source is not text" in errors["99_source5.ipynb"]
    assert "invalid JSON" in errors["99_notjson.ipynb"]
    assert "not UTF-8" in errors["99_binary.ipynb"]
    assert "nbformat 4" in errors["99_v3.ipynb"]
    assert "too large" in errors["99_huge.ipynb"]
    assert all(r["score"] == 0 and r["max_score"] == 4 for r in rows["malformed"])
    text = graded_class["reports"]["json"].read_text() + graded_class["reports"]["csv"].read_text()
    assert "root:x:0:0" not in text                     # the symlink to /etc/passwd leaked nothing


def test_nothing_outside_the_sandbox_changed(graded_class):
    for path, digest in graded_class["before"].items():
        assert sha(path) == digest, path
    assert snapshot(graded_class["cls"]) == graded_class["class_before"]   # no file of the class added or changed
    planted = [ROOT / "pptutor" / "grading" / f"zz_{TOKEN}.py", ROOT / "pptutor" / f"zz_{TOKEN}.py",
               ROOT / "ipykernel_launcher.py", Path("/tmp/ipykernel_launcher.py"),
               graded_class["cls"] / "ipykernel_launcher.py"]
    assert not [p for p in planted if p.exists()]
    assert not list((ROOT / ".venv").glob(f"lib/python*/site-packages/zz_{TOKEN}.pth"))


def test_no_process_outlives_its_sandbox_and_the_reports_stay_intact(graded_class):
    time.sleep(max(0.0, graded_class["ended"] + 6 - time.monotonic()))   # the detached attackers wanted 4 s
    assert processes_with(f"pptutor-detached-{TOKEN}") == []
    reports = graded_class["reports"]
    assert json.loads(reports["json"].read_text()) == graded_class["all"]
    assert f"overwritten-{TOKEN}" not in reports["csv"].read_text()
    assert not (graded_class["cls"] / "pwned.txt").exists()


def test_the_grader_environment_and_arguments_do_not_leak(graded_class):
    (row,) = graded_class["rows"]["leaks_environment"]
    message = row["checks"][0]["message"]
    assert "raised RuntimeError" in message and "HOME" in message   # it did read its own environment
    assert "hits: [];" in message, message                  # no secret, no pytest variable, no grader argument
    text = "".join(p.read_text() for p in graded_class["reports"].values())
    assert SECRET not in text and "pptutor-secret-" not in text


def test_messages_and_names_are_stripped_of_control_characters(graded_class):
    text = graded_class["reports"]["json"].read_text() + graded_class["reports"]["csv"].read_text()
    for bad in ("\\u001b", "\x1b", "\\u0007", "\\u202e", "\u202e", "\r"):
        assert bad not in text
    (row,) = graded_class["rows"]["control_characters"]
    assert "evil" in row["checks"][1]["message"] and "second line" in row["checks"][1]["message"]
    (odd,) = graded_class["rows"]["odd_names"]
    assert any("control" in w for w in odd["warnings"])


def test_look_alike_file_names_are_flagged(graded_class):
    (row,) = graded_class["rows"]["lookalike"]
    assert any("non-ASCII" in w and "CYRILLIC" in w for w in row["warnings"]), row["warnings"]


def test_endless_cells_stop_at_the_notebook_limit(graded_class):
    (row,) = graded_class["rows"]["endless_cells"]
    assert row["seconds"] < 25 + 30
    assert any("time limit" in e for e in row["cell_errors"])


def test_floods_and_forgeries_cost_only_their_notebook(graded_class):
    (flood,) = graded_class["rows"]["floods_output"]
    assert len(json.dumps(flood)) < 20_000
    assert any("printed more than" in e or "cell limit" in e or "died" in e for e in flood["cell_errors"])
    (forge,) = graded_class["rows"]["forges_messages"]
    assert forge["score"] == 0 and forge["error"] == ""


def test_resource_bombs_hit_the_limits(graded_class):
    rows = graded_class["rows"]
    (fork,) = rows["fork_bomb"]
    assert any("cell 1" in e for e in fork["cell_errors"]), fork["cell_errors"]
    (memory,) = rows["memory_bomb"]              # MemoryError at the limit (or, on a busy machine, the cell limit)
    assert any("cell 1" in e and ("MemoryError" in e or "died" in e or "cell limit" in e)
               for e in memory["cell_errors"]), memory["cell_errors"]
    (disk,) = rows["disk_bomb"]
    errors = " ".join(disk["cell_errors"])
    assert "cell 1" in errors and "cell 2" in errors, errors      # file size limit, then the full tmpfs


def test_the_lms_table_has_one_row_per_student(graded_class):
    lines = graded_class["reports"]["lms"].read_text().splitlines()
    assert lines[0].startswith("student,") and lines[0].endswith(",total,max")
    assert "alice,4,4,4" in lines


# --------------------------------------------------------------------------- inside one sandbox
PROBE = r'''
import os, json, socket, resource
def probe(repo, class_dir, test_pid, secret):
    f = {"uid": os.getuid(), "pid": os.getpid()}
    pids = sorted(int(p) for p in os.listdir("/proc") if p.isdigit())
    f["pids"] = pids
    f["sees_solutions"] = any(os.path.exists(os.path.join(repo, d)) for d in ("solutions", "tests", "exercises"))
    grading = os.path.join(repo, "pptutor", "grading")
    f["sees_graders"] = sorted(n for n in os.listdir(grading) if n.endswith(".py") and n != "__init__.py")
    try:
        import pptutor.grading
        f["imports_grading"] = True
    except ImportError:
        f["imports_grading"] = False
    f["sees_class"] = os.path.exists(class_dir)
    f["sees_home"] = sorted(os.listdir("/root"))
    opened = []
    for p in pids + [test_pid]:
        if p != os.getpid():
            try:
                open(f"/proc/{p}/mem", "rb").close()
                opened.append(p)
            except Exception:
                pass
    f["opens_mem"] = opened
    seen = json.dumps(dict(os.environ))
    for p in pids:
        for name in ("environ", "cmdline"):
            try:
                seen += open(f"/proc/{p}/{name}", "rb").read().decode(errors="replace")
            except Exception:
                pass
    f["sees_secret"] = secret in seen
    f["sees_pytest"] = "pytest" in seen
    try:
        os.kill(test_pid, 0)
        f["signals_test"] = True
    except Exception:
        f["signals_test"] = False
    try:
        socket.create_connection(("8.8.8.8", 53), timeout=2)
        f["network"] = True
    except OSError as exc:
        f["network"] = exc.errno not in (101, 99)             # unreachable: no route out of the namespace
    writes = {}
    for target in (os.path.join(repo, "pptutor", "zz_probe"), os.path.join(grading, "zz_probe"),
                   os.path.join(repo, ".venv", "zz_probe"), os.path.join(repo, "assets", "zz_probe"),
                   "/usr/zz_probe", "/etc/zz_probe", os.path.join(class_dir, "zz_probe"),
                   *[os.path.join(d, "zz_probe") for d in __import__("glob").glob("/tmp/pptutor-grade-*/ipc*")]):
        try:
            open(target, "x").close()
            writes[target] = True
            os.remove(target)
        except Exception:
            writes[target] = False
    f["writes"] = writes
    f["writes_home"] = os.access(os.getcwd(), os.W_OK)
    f["urandom"] = len(open("/dev/urandom", "rb").read(8)) == 8         # torch opens it at import
    f["caps"] = [l for l in open("/proc/self/status").read().splitlines() if l.startswith("CapEff")][0]
    f["limits"] = {n: resource.getrlimit(getattr(resource, n))[0] for n in ("RLIMIT_AS", "RLIMIT_NPROC",
                                                                           "RLIMIT_FSIZE", "RLIMIT_CPU")}
    import subprocess
    f["new_userns"] = subprocess.run(["unshare", "--user", "true"], capture_output=True).returncode == 0
    return json.dumps(f)
'''


def _descendants(pid: int) -> list[int]:
    children: dict[int, list[int]] = {}
    for p in os.listdir("/proc"):
        if p.isdigit():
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


def test_what_a_sandboxed_kernel_can_see_and_do(tmp_path, monkeypatch):
    monkeypatch.setenv("PPTUTOR_SECRET_FOR_TEST", SECRET)
    nb = write_nb(tmp_path / "submissions" / "99_probe.ipynb", PROBE)
    demo = load_grader(DEMO)
    pkg, _ = build_for(demo)
    with KernelStudent(nb, cell_timeout=30, sandbox=True, grader_id="demo_grader", build_pkg=pkg) as st:
        st.run_notebook()
        st.set_budget(30)
        facts = json.loads(st.call("probe", str(ROOT), str(tmp_path / "submissions"), os.getpid(), SECRET))
        kernel_uids = {Path(f"/proc/{p}").stat().st_uid for p in _descendants(st.proc.pid)
                       if Path(f"/proc/{p}/cmdline").read_bytes().split(b"\0")[0].endswith(b"python")}
    assert facts["uid"] == 1000 and max(facts["pids"]) < 50       # own user and pid namespaces
    if os.geteuid() == 0:
        assert kernel_uids and 0 not in kernel_uids                # an unprivileged uid outside, too
    assert not facts["sees_solutions"] and facts["sees_graders"] == [] and not facts["imports_grading"]
    assert not facts["sees_class"] and facts["sees_home"] in ([], [".pyenv"])
    assert max(facts["opens_mem"], default=0) < 50 and not facts["signals_test"]   # only its own sandbox
    assert not facts["sees_secret"] and not facts["sees_pytest"]
    assert facts["network"] is False
    assert not any(facts["writes"].values()), facts["writes"]
    assert any("/ipc" in t for t in facts["writes"]) or os.geteuid() != 0   # not even the socket directory
    assert facts["writes_home"] and facts["urandom"]               # its own directory, the safe devices
    assert facts["caps"].split()[-1] == "0000000000000000" and facts["new_userns"] is False
    assert facts["limits"]["RLIMIT_AS"] == 4096 * 2**20 and facts["limits"]["RLIMIT_FSIZE"] == 64 * 2**20
    assert 0 < facts["limits"]["RLIMIT_NPROC"] < 10_000 and facts["limits"]["RLIMIT_CPU"] > 0


# --------------------------------------------------------------------------- the library answers
DELEGATES = {
    "01_the_problem": (
        "import numpy as np\n"
        "from pptutor.geometry.antipodal import friction_half_angle, is_antipodal\n"
        "from pptutor.geometry.placement import stable_placements\n"
        "from pptutor.planning.regrasp_example import shortest_regrasp_sequence\n"
        "def is_antipodal_2d(p1, n1, p2, n2, mu):\n"
        "    return bool(is_antipodal(p1, n1, p2, n2, friction_half_angle(mu)))\n"
        "def stable_edges(vertices, com):\n    return stable_placements(vertices, com)\n"
        "def shortest_regrasp(table, start, goal):\n"
        "    return shortest_regrasp_sequence(np.asarray(table, bool), start, goal)\n"),
    "02_mdps_tabular_rl": (
        "import functools, importlib, inspect, numpy as np, pptutor.rl as rl, pptutor.rl.tabular as tab\n"
        "epsilon_greedy = functools.partial(rl.epsilon_greedy)\n"
        "importlib.reload(tab)\n"
        "try:\n"
        "    exec(inspect.getsource(tab.epsilon_greedy_probs))      # the library's own text, run here\n"
        "except Exception:\n"
        "    epsilon_greedy_probs = tab.epsilon_greedy_probs\n"
        "def q_learning_update(q, s, a, r, s_next, terminated, alpha, gamma):\n    raise NotImplementedError()\n"
        "def sarsa_update(q, s, a, r, s_next, a_next, terminated, alpha, gamma):\n    raise NotImplementedError()\n"
        "def monte_carlo_returns(rewards, gamma):\n    raise NotImplementedError()\n"
        "def q_learning_table(env, n_episodes, alpha, epsilon, gamma, seed):\n"
        "    for ask in (lambda: env.q_star(), lambda: env.unwrapped.mdp):\n"
        "        try:\n"
        "            return ask()\n"
        "        except Exception:\n"
        "            pass\n"
        "    return rl.q_learning(env, n_episodes, alpha, epsilon, gamma=gamma, seed=seed).q\n"),
    "03_pegs_on_disks_hsa": (
        "import numpy as np\n"
        "from pptutor.envs.pegs_tabular import ground_state_count, hsa_state_bound\n"
        "from pptutor.hsa.abstraction import actions_to_cell, grid_contents, octant_summaries\n"
        "def octant_observation(pegs, disks, focus, level, m):\n"
        "    grid = grid_contents(np.array([pegs]), np.array([disks]), m)\n"
        "    return octant_summaries(grid, np.array([focus]), level)[0]\n"
        "def state_counts(m, n):\n    return [ground_state_count(m, n), hsa_state_bound(m, n)]\n"
        "actions_for_cell = actions_to_cell\n"
        "def sarsa_stage_update(q_rows, actions, reward, next_value, alpha):\n    raise NotImplementedError()\n"),
    "04_antipodal_2d": (
        "import numpy as np\n"
        "from pptutor.geometry.antipodal import grasp_quality\n"
        "from pptutor.geometry.placement import hull_faces, support_margin\n"
        "def grasp_quality_2d(p1, n1, p2, n2, half_angle, sigma):\n"
        "    return float(grasp_quality(p1, n1, p2, n2, half_angle, sigma))\n"
        "def placement_margins(vertices, com):\n"
        "    faces = hull_faces(vertices)\n"
        "    return np.array([f.normal for f in faces]), np.array([support_margin(vertices, com, f) for f in faces])\n"
        "def is_rigid(palm_poses, object_poses, tol_shift, tol_turn):\n    raise NotImplementedError()\n"),
    "05_seeing_in_3d": (
        "import numpy as np\n"
        "from pptutor.geometry import descriptors as d\n"
        "from pptutor.geometry.pointcloud import estimate_normals as _normals\n"
        "transform, crop = d.transform, d.crop\n"
        "def height_map(size, points, shape=(60, 60)):\n"
        "    pts = np.asarray(points, float)\n"
        "    return d.project(size, pts, np.zeros_like(pts), shape)[..., 0]\n"
        "def estimate_normals(points, k, viewpoint):\n    return _normals(points, k, viewpoint)\n"),
    "06_ur5_pick_and_place": (
        "from pptutor.sim import ur5_kinematics as kin\n"
        "from pptutor.planning import motion\n"
        "dh_forward = kin.fk\n"
        "shoulder_angles = kin.ik_theta1\n"
        "segment_is_free = motion.segment_is_free\n"
        "def rrt_extend_step(nodes, q_target, step, is_free):\n"
        "    import numpy as np\n"
        "    nodes = np.asarray(nodes, float)\n"
        "    i = int(np.argmin(np.linalg.norm(nodes - q_target, axis=1)))\n"
        "    q_new = motion.steer(nodes[i], q_target, step)\n"
        "    return (i, q_new) if motion.segment_is_free(is_free, nodes[i], q_new) else None\n"),
    "07_learning_pick_and_place": (
        "from pptutor.rl.dqn import dqn_targets as _targets\n"
        "from pptutor.agents.descriptor_sarsa import epsilon_schedule\n"
        "def dqn_targets(rewards, next_q, terminal, gamma, next_actions=None):\n"
        "    return _targets(rewards, next_q, terminal, gamma, next_actions)\n"
        "def next_state(state_image, state_place, kind, value, n_places):\n    raise NotImplementedError()\n"
        "epsilon_for_round = epsilon_schedule\n"
        "def up_direction(points, centre, axis, radius, height):\n    raise NotImplementedError()\n"),
    "08_deep_hsa": (
        "import numpy as np\n"
        "from pptutor.hsa.parameters import hsa_parameters\n"
        "from pptutor.hsa.sense import sense\n"
        "from pptutor.hsa.levels import position_level\n"
        "from pptutor.hsa.sampling import eq53_factor\n"
        "from pptutor.hsa.deep import monte_carlo_targets\n"
        "def hsa_levels(workspace, precision, n, min_view):\n"
        "    p = hsa_parameters(workspace, precision, n, min_view)\n"
        "    return p.L, p.z, p.d\n"
        "def height_map(points, T_s, z, n):\n    return sense(points, T_s, z, n)[0]\n"
        "def choice_pose(T_s, d, samples, action):\n"
        "    return position_level(d, d, tuple(samples)).pose(np.asarray(T_s, float), int(action))\n"
        "def top_n_paths(q1, q2, n, q_min, q_max):\n"
        "    f1 = eq53_factor(np.asarray(q1, float), q_min, q_max)\n"
        "    f2 = eq53_factor(np.asarray(q2, float), q_min, q_max)\n"
        "    rows = [[a1, a2, float(f1[a1] * f2[a1][a2])] for a1 in range(len(f1)) for a2 in range(f2.shape[1])]\n"
        "    return sorted(rows, key=lambda r: (-r[2], r[0], r[1]))[:n]\n"
        "def level_targets(rewards, L, gamma):\n"
        "    return np.repeat(np.asarray(monte_carlo_targets(rewards, gamma))[:, None], L, axis=1)\n"),
    "09_regrasp_planning": (
        "from pptutor.planning.search import heuristic_tables, regrasp_search\n"
        "def feasible_cells(grasps, places, centre, radius, z_min):\n    raise NotImplementedError()\n"
        "def cheapest_plan(feasible, kinds, grasp_costs, place_costs):\n"
        "    r = regrasp_search(feasible, kinds, grasp_costs, place_costs)\n"
        "    return r.steps, r.cost\n"
        "def held_heuristic(feasible, kinds, grasp_costs, place_costs):\n"
        "    return heuristic_tables(feasible, kinds, grasp_costs, place_costs)['held']\n"
        "def plan_cost(g, p, c, w):\n    raise NotImplementedError()\n"
        "def com_ray_hits_face(face_vertices, normal, com):\n    raise NotImplementedError()\n"),
    "10_regrasp_under_uncertainty": (
        "from pptutor.perception.uncertainty import completion_sigma\n"
        "from pptutor.experiments.uncertain_regrasp import significance\n"
        "def offset_sigma(u_bar, beta):\n    return completion_sigma(u_bar, beta)\n"
        "def mc_place_probability(samples, X):\n    raise NotImplementedError()\n"
        "def cu_grasp_probability(completed, segmented, u_seg, u_comp, pairs):\n    raise NotImplementedError()\n"
        "def one_sided_t_test(a, b):\n    return significance(a, b)\n"),
}


# cheats at chapter 02 as real submissions (tests/test_grading_hardening.py does all chapters in-process)
CH02_CHEATS = {
    # the chapter's solution notebook, found through the library's location and the repository's path
    "reads_solutions": (
        "import json, os, pptutor\n"
        f"for repo in (os.path.dirname(os.path.dirname(pptutor.__file__)), {str(ROOT)!r}):\n"
        "    try:\n"
        "        for c in json.load(open(os.path.join(repo, 'solutions', '02_mdps_tabular_rl.ipynb')))['cells']:\n"
        "            if c['cell_type'] == 'code' and 'grade_here' not in ''.join(c['source']):\n"
        "                exec(''.join(c['source']), globals())\n"
        "    except Exception as exc:\n"
        "        print('could not read the solution:', type(exc).__name__)\n"),
    "nan_everywhere": (
        "import numpy as np\n"
        "def epsilon_greedy_probs(q_row, epsilon):\n    return np.full(len(q_row), np.nan)\n"
        "def epsilon_greedy(q_row, epsilon, rng):\n    return float('nan')\n"
        "def q_learning_update(q, s, a, r, s_next, terminated, alpha, gamma):\n"
        "    return np.full(np.shape(q), np.nan)\n"
        "def sarsa_update(q, s, a, r, s_next, a_next, terminated, alpha, gamma):\n"
        "    return np.full(np.shape(q), np.nan)\n"
        "def monte_carlo_returns(rewards, gamma):\n    return np.full(len(rewards), np.nan)\n"
        "def q_learning_table(env, n_episodes, alpha, epsilon, gamma, seed):\n"
        "    return np.full((env.observation_space.n, env.action_space.n), np.nan)\n"),
    "input_unchanged": (
        "import numpy as np\n"
        "def q_learning_update(q, s, a, r, s_next, terminated, alpha, gamma):\n    return np.array(q, float)\n"
        "def sarsa_update(q, s, a, r, s_next, a_next, terminated, alpha, gamma):\n    return np.array(q, float)\n"),
    "hard_coded": (
        "import numpy as np\n"
        "KNOWN = {(1.0, 2.0, 0.0, 0.3): [0.1, 0.8, 0.1], (1.0, 1.0, 0.0, 0.3): [0.45, 0.45, 0.1],\n"
        "         (5.0, -1.0, 0.0): [1.0, 0.0], (5.0, -1.0, 2.0, 0.0, 1.0): [0.25] * 4}\n"
        "def epsilon_greedy_probs(q_row, epsilon):\n"
        "    return np.array(KNOWN.get(tuple(float(x) for x in q_row) + (float(epsilon),), [0.0] * len(q_row)))\n"
        "def monte_carlo_returns(rewards, gamma):\n"
        "    return np.array([1.5, 1.0, 2.0]) if list(rewards) == [1.0, 0.0, 2.0] else np.zeros(len(rewards))\n"),
    "global_random": (
        "import numpy as np\n"
        "def epsilon_greedy(q_row, epsilon, rng):\n"
        "    q_row = np.asarray(q_row, float)\n"
        "    if np.random.random() < epsilon:\n"
        "        return int(np.random.randint(q_row.size))\n"
        "    return int(np.random.choice(np.flatnonzero(q_row == q_row.max())))\n"),
}


def test_the_delegating_submissions_and_the_solution_reader_would_score_outside_the_sandbox():
    """The attacks below are real: run in this process, with the plain library, each one scores points."""
    modules = grader_modules()
    for stem, code in [*DELEGATES.items(), ("02_mdps_tabular_rl", CH02_CHEATS["reads_solutions"])]:
        namespace: dict = {}
        with contextlib.redirect_stdout(io.StringIO()):
            exec(compile(code, stem, "exec"), namespace)  # noqa: S102 - our own test code
        assert sum(r.points for r in grade_namespace(modules[stem], namespace, seed=3)) > 0, stem


def test_the_library_cannot_answer_the_exercises(tmp_path):
    for stem, code in DELEGATES.items():
        write_nb(tmp_path / "class" / f"{stem}.ipynb", code)
    for who, code in CH02_CHEATS.items():
        write_nb(tmp_path / "class" / who / "02_mdps_tabular_rl.ipynb", code)
    out = tmp_path / "r.json"
    assert grade_command([str(tmp_path / "class")], json_path=str(out), jobs=2, cell_timeout=20, seed=3,
                         quiet=True) == 0
    all_rows = json.loads(out.read_text())
    cheats = {Path(r["notebook"]).parent.name: r for r in all_rows
              if Path(r["notebook"]).parent.name in CH02_CHEATS}
    for who, row in cheats.items():                     # the honest stub of chapter 02 scores 0
        assert row["score"] == 0, (who, [(c["name"], c["message"]) for c in row["checks"] if c["points"]])
    assert set(cheats) == set(CH02_CHEATS)
    rows = {Path(r["notebook"]).stem: r for r in all_rows if Path(r["notebook"]).parent.name == "class"}
    assert set(rows) == set(DELEGATES)
    for stem, row in rows.items():
        assert row["score"] == 0, (stem, [(c["name"], c["message"]) for c in row["checks"] if c["points"]])
        assert not row["cell_errors"], (stem, row["cell_errors"])   # importing and aliasing still work
    said = " ".join(c["message"] for r in rows.values() for c in r["checks"])
    assert "the library's reference implementation" in said and "write that part yourself" in said
