"""A submitted notebook, run in a sandboxed kernel process the grader controls.

:class:`KernelStudent` starts a fresh IPython kernel inside the sandbox of
:mod:`pptutor.grading.sandbox` (or, with ``sandbox=False``, as a plain
process -- only for trusted notebooks), talks to it over ZMQ ``ipc://``
sockets in a directory bind-mounted into the sandbox, executes the notebook's
code cells one at a time under a per-cell time limit and the notebook's
wall-clock limit, and then serves :meth:`~KernelStudent.call` requests from
the checks:

* requests travel as JSON text (:func:`pptutor.grading.codec.encode_args`);
* results travel back as JSON text published under a private mimetype with a
  fresh random token, so nothing the student prints is mistaken for a result
  and nothing is unpickled by the grader;
* every message from the kernel is treated as hostile: size-limited by ZMQ
  (``MAXMSGSIZE``), type-checked field by field, ignored when malformed;
* a call or cell that runs past its limit is interrupted; if the kernel does
  not come back, or dies, it is restarted and the cells that ran cleanly
  before are replayed, so the remaining checks still run; a function that ran
  out of time is not called again;
* output beyond a budget per execution stops that execution.
"""
from __future__ import annotations

import dataclasses
import json
import os
import queue
import re
import secrets
import shutil
import signal
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Any

import zmq
from jupyter_client.blocking import BlockingKernelClient
from jupyter_client.connect import write_connection_file

from pptutor.grading import _kernel_side
from pptutor.grading import sandbox as sbx
from pptutor.grading.codec import MAX_RESULT_CHARS, decode, encode_args
from pptutor.grading.core import CheckFailed
from pptutor.grading.notebook import Submission, clean, read_submission

RESULT_MIME = _kernel_side.RESULT_MIME
#: Characters of student output (streams, displays) allowed per execution; more stops it.
OUTPUT_BUDGET = 2_000_000
#: Largest single message accepted from the kernel, bytes (larger ones are dropped by ZMQ).
MAX_MESSAGE_BYTES = 8 * 1024 * 1024
#: Malformed or foreign messages tolerated per execution before the kernel is restarted.
MAX_JUNK = 2000
MAX_REPLAYS = 5
#: Seconds a kernel may take to start and answer its first request.
START_TIMEOUT = 60.0
#: Seconds an interrupted execution gets to stop before the kernel is restarted.
INTERRUPT_GRACE = 3.0

_GLUE_SOURCE = Path(_kernel_side.__file__).read_text()
_ANSI = re.compile(r"\x1b\[[0-9;]*[A-Za-z]")
_CELL_LINE = re.compile(r"Cell In\[(\d+)\], line (\d+)")


class KernelStartError(RuntimeError):
    """The kernel (or its sandbox) did not start."""


@dataclasses.dataclass
class Execution:
    """What one execute request did."""

    status: str  # "ok", "error", "timeout", "dead", "output"
    ename: str = ""
    evalue: str = ""
    line: int | None = None
    results: list = dataclasses.field(default_factory=list)
    output_chars: int = 0
    count: int | None = None


@dataclasses.dataclass
class CellReport:
    index: int
    status: str
    detail: str = ""
    line: int | None = None

    def describe(self, cell_timeout: float) -> str:
        where = f"cell {self.index}" + (f", line {self.line}" if self.line else "")
        what = {"error": self.detail,
                "timeout": f"did not finish within the cell limit of {cell_timeout:g} s (interrupted)",
                "dead": "the kernel died while it ran (restarted; later cells still ran)",
                "output": f"printed more than {OUTPUT_BUDGET} characters (stopped)",
                "skipped": self.detail or "not run"}.get(self.status, self.status)
        return f"{where}: {what}"


class KernelStudent:
    """Run a notebook in a (sandboxed) kernel and answer calls from checks."""

    def __init__(self, notebook: Submission | str | Path, cell_timeout: float = 60.0,
                 notebook_timeout: float = 300.0, sandbox: bool = True,
                 limits: sbx.Limits | None = None, grader_id: str = "",
                 build_pkg: Path | None = None) -> None:
        self.sub = notebook if isinstance(notebook, Submission) else read_submission(notebook)
        if not cell_timeout > 0:
            raise ValueError(f"cell_timeout must be positive, got {cell_timeout!r}")
        if not notebook_timeout > 0:
            raise ValueError(f"notebook_timeout must be positive, got {notebook_timeout!r}")
        self.cell_timeout = float(cell_timeout)
        self.notebook_timeout = float(notebook_timeout)
        self.use_sandbox = bool(sandbox)
        self.limits = limits or sandbox_module_limits(notebook_timeout)
        self.grader_id = grader_id
        self.build_pkg = build_pkg
        self.proc: subprocess.Popen | None = None
        self.kc: BlockingKernelClient | None = None
        self.ctx: zmq.Context | None = None
        self.box: Path | None = None
        self.good_cells: list[tuple[int, str]] = []
        self.cell_reports: list[CellReport] = []
        self.replays = 0
        self.starts = 0
        self.junk = 0
        self.cpu_seconds = 0.0            # CPU time of the sandboxes' processes, summed over restarts
        self._deadline = float("inf")
        self._nb_deadline = float("inf")
        self._timed_out: set[str] = set()
        self._count_to_cell: dict[int, int] = {}

    # ----------------------------------------------------------- kernel life
    def start(self) -> None:
        """Start the kernel; the notebook's wall-clock limit starts with the first start."""
        if self._nb_deadline == float("inf"):
            self._nb_deadline = time.monotonic() + self.notebook_timeout
        if self.box is None:
            self.box = Path(tempfile.mkdtemp(prefix="pptutor-grade-"))
            os.chmod(self.box, 0o755)
        self.starts += 1
        ipc = self.box / f"ipc{self.starts}"
        uid = sbx.new_sandbox_uid() if os.geteuid() == 0 and self.use_sandbox else None
        sbx.prepare_box(self.box, ipc, self.sub.data, uid)
        conn = ipc / "kernel.json"
        write_connection_file(str(conn), ip=str(ipc / "k"), transport="ipc", key=secrets.token_hex(32).encode())
        if uid is not None:
            os.chown(conn, uid, uid)
        name = self.sub.name if re.fullmatch(r"[\w.\- ]{1,100}", self.sub.name) else "submission.ipynb"
        cmd = sbx.kernel_command(self.box, ipc, self.build_pkg, name, self.limits,
                                     sandbox=self.use_sandbox, grader_id=self.grader_id, uid=uid)
        cmd = [str(conn) if a == "{connection_file}" else a for a in cmd]
        env = {"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "LANG": "C.UTF-8"}
        cwd = self.box
        if not self.use_sandbox:
            home = self.box / f"home{self.starts}"
            home.mkdir()
            (home / name).write_bytes(self.sub.data)
            env.update(sbx.plain_environment(str(home), self.grader_id))
            cwd = home
        log = open(self.box / f"kernel{self.starts}.log", "wb")
        try:
            self.proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=log,
                                         cwd=str(cwd), env=env, start_new_session=True)
        finally:
            log.close()
        self.ctx = zmq.Context()
        self.ctx.setsockopt(zmq.MAXMSGSIZE, MAX_MESSAGE_BYTES)
        self.ctx.setsockopt(zmq.RCVHWM, 256)
        self.ctx.setsockopt(zmq.LINGER, 0)
        self.kc = BlockingKernelClient(connection_file=str(conn), context=self.ctx)
        self.kc.load_connection_file()
        self.kc.start_channels(shell=True, iopub=True, stdin=False, hb=False, control=True)
        self._wait_ready()
        if os.geteuid() == 0 and self.use_sandbox:      # sockets exist: the sandbox may not add files here
            os.chown(ipc, 0, 0)
            os.chmod(ipc, 0o755)
        ex = self._execute(self._prelude(), START_TIMEOUT, silent=True)
        if ex.status != "ok":
            raise KernelStartError(f"the grading glue did not load in the kernel ({ex.status}: {ex.evalue})")

    def _prelude(self) -> str:
        lines = ["import sys as _pp_s, types as _pp_t"]
        if not self.use_sandbox and self.build_pkg is not None:
            lines.append(f"_pp_s.path.insert(0, {str(self.build_pkg.parent)!r})")
        lines += ["_pp_m = _pp_t.ModuleType('_pptutor_glue')",
                  f"exec(compile({_GLUE_SOURCE!r}, '<pptutor-glue>', 'exec'), _pp_m.__dict__)",
                  "_pp_s.modules['_pptutor_glue'] = _pp_m", "_pp_m.setup()", "del _pp_s, _pp_t, _pp_m"]
        return "\n".join(lines)

    def _log_tail(self) -> str:
        try:
            text = (self.box / f"kernel{self.starts}.log").read_bytes()[-2000:].decode("utf-8", "replace")
        except OSError:
            return ""
        lines = [ln for ln in text.strip().splitlines() if ln.strip()]
        return clean(lines[-1])[:200] if lines else ""

    def _wait_ready(self) -> None:
        assert self.kc is not None and self.proc is not None
        end = time.monotonic() + min(START_TIMEOUT, max(1.0, self._nb_deadline - time.monotonic()))
        while time.monotonic() < end:
            if self.proc.poll() is not None:
                raise KernelStartError(f"the kernel exited while starting (code {self.proc.returncode}) "
                                       f"{self._log_tail()}".strip())
            self.kc.kernel_info()
            try:
                self.kc.get_iopub_msg(timeout=0.5)
            except queue.Empty:
                continue
            except Exception:
                self.junk += 1
                continue
            self._drain_shell()
            return
        raise KernelStartError(f"the kernel did not answer within {START_TIMEOUT:g} s {self._log_tail()}".strip())

    def _drain_shell(self) -> None:
        for _ in range(1000):
            try:
                self.kc.shell_channel.get_msg(timeout=0)
            except queue.Empty:
                return
            except Exception:
                self.junk += 1

    def alive(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def _kill(self, account: bool = True) -> None:
        if self.kc is not None:
            try:
                self.kc.stop_channels()
            except Exception:
                pass
        if self.ctx is not None:
            try:
                self.ctx.destroy(linger=0)
            except Exception:
                pass
        if self.proc is not None:
            if account:
                self.cpu_seconds += _tree_cpu_seconds(self.proc.pid)
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass
            try:
                self.proc.kill()
            except ProcessLookupError:
                pass
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                pass
        self.kc = self.ctx = self.proc = None

    def close(self) -> None:
        """End the kernel and everything it started; remove the host-side files.

        Its processes' CPU time is added up first; then the kernel is asked to shut down, and
        whatever is left after a second is killed with the whole sandbox.
        """
        if self.proc is not None:
            self.cpu_seconds += _tree_cpu_seconds(self.proc.pid)
        if self.kc is not None and self.alive():
            try:
                self.kc.control_channel.send(self.kc.session.msg("shutdown_request", {"restart": False}))
                self.proc.wait(timeout=1.0)
            except Exception:
                pass
        self._kill(account=False)
        if self.box is not None:
            if not os.environ.get("PPTUTOR_KEEP_BOX"):        # debugging: keep the host-side files
                shutil.rmtree(self.box, ignore_errors=True)
            self.box = None

    def __enter__(self) -> "KernelStudent":
        self.start()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def time_left(self) -> float:
        return self._nb_deadline - time.monotonic()

    def _restart(self) -> bool:
        """Restart a stuck or dead kernel and replay the clean cells. False if that failed."""
        if self.replays >= MAX_REPLAYS or self.time_left() <= 1:
            return False
        self.replays += 1
        self._kill()
        try:
            self.start()
        except Exception:
            return False
        for index, source in self.good_cells:
            ex = self._execute(source, self.cell_timeout, cell_index=index)
            if ex.status in ("timeout", "dead", "output"):
                return False
        return True

    # ------------------------------------------------------------ execution
    def _execute(self, code: str, timeout: float, token: str | None = None, silent: bool = False,
                 cell_index: int | None = None, restart: bool = True) -> Execution:
        """Run ``code``; restart the kernel after a timeout that interrupting did not end."""
        ex = Execution(status="ok")
        if self.kc is None or not self.alive():
            ex.status = "dead"
            return ex
        timeout = min(timeout, self.time_left())
        msg_id = self.kc.execute(code, silent=silent, store_history=not silent, allow_stdin=False)
        deadline = time.monotonic() + max(timeout, 0.01)
        interrupted = False
        junk = 0
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                if interrupted:
                    ex.status = "timeout" if ex.status == "ok" else ex.status
                    if restart:
                        self._restart()
                    else:
                        self._kill()
                    return ex
                self._interrupt()
                interrupted = True
                deadline = time.monotonic() + INTERRUPT_GRACE
                continue
            try:
                msg = self.kc.get_iopub_msg(timeout=min(remaining, 0.25))
            except queue.Empty:
                if not self.alive():
                    ex.status = "dead"
                    return ex
                continue
            except Exception:                     # bad signature, bad JSON, ...
                junk += 1
                self.junk += 1
                if junk > MAX_JUNK:
                    ex.status = "dead"
                    self._kill()
                    return ex
                continue
            if not _from(msg, msg_id):
                continue
            kind, content = msg.get("msg_type"), msg.get("content")
            if not isinstance(content, dict):
                continue
            if kind == "status" and content.get("execution_state") == "idle":
                break
            if kind == "execute_input" and isinstance(content.get("execution_count"), int):
                ex.count = content["execution_count"]
                if cell_index is not None:
                    self._count_to_cell[ex.count] = cell_index
            elif kind == "stream":
                text = content.get("text")
                ex.output_chars += len(text) if isinstance(text, str) else 0
            elif kind in ("display_data", "execute_result", "update_display_data"):
                data = content.get("data")
                if isinstance(data, dict):
                    value = data.get(RESULT_MIME)
                    if token is not None and isinstance(value, str) and len(ex.results) < 4:
                        ex.results.append(value)
                    ex.output_chars += sum(len(v) if isinstance(v, str) else 100 for v in data.values())
            elif kind == "error":
                ex.status = "error"
                ex.ename = clean(content.get("ename", ""))[:100]
                ex.evalue = clean(content.get("evalue", ""))[:500]
                ex.line = _error_line(content.get("traceback"), ex.count)
            if ex.output_chars > OUTPUT_BUDGET and not interrupted:
                ex.status = "output"
                self._interrupt()
                interrupted = True
                deadline = time.monotonic() + INTERRUPT_GRACE
        self._drain_shell()
        if interrupted and ex.status in ("ok", "error"):
            ex.status = "timeout"
        return ex

    def _interrupt(self) -> None:
        try:
            self.kc.control_channel.send(self.kc.session.msg("interrupt_request", {}))
        except Exception:
            pass

    def run_notebook(self, skip_tags: tuple[str, ...] = ("grade",)) -> list[CellReport]:
        """Execute every code cell of the notebook (except tagged ones and the self-check), in order."""
        reports = []
        for cell in self.sub.cells:
            if set(cell.tags) & set(skip_tags) or "grade_here(" in cell.source:
                continue
            if self.time_left() <= 0 or self.kc is None:
                reports.append(CellReport(cell.index, "skipped", "not run: the notebook's time limit of "
                                          f"{self.notebook_timeout:g} s was used up" if self.kc else
                                          "not run: the kernel could not be restarted"))
                continue
            ex = self._execute(cell.source, self.cell_timeout, cell_index=cell.index)
            if ex.status == "ok":
                self.good_cells.append((cell.index, cell.source))
                reports.append(CellReport(cell.index, "ok"))
            elif ex.status == "error":
                what = f"{ex.ename}: {ex.evalue}" if ex.evalue else ex.ename
                reports.append(CellReport(cell.index, "error", what, ex.line))
            else:
                reports.append(CellReport(cell.index, ex.status))
                if ex.status in ("dead", "output") and not self._restart():
                    self._kill()
        self.cell_reports = reports
        return reports

    # ------------------------------------------------------------ checks API
    def set_budget(self, seconds: float) -> None:
        """A new time budget for the next calls: ``min(seconds, cell_timeout)`` from now."""
        self._deadline = time.monotonic() + min(float(seconds), self.cell_timeout)

    def has(self, name: str) -> bool:
        try:
            return self._request("__pptutor_has__", [((name,), {})], None)[0] is True
        except CheckFailed:
            return False

    def call(self, name: str, *args: Any, attrs: tuple[str, ...] | None = None, **kwargs: Any) -> Any:
        """Call ``name(*args, **kwargs)`` in the student's kernel and return the decoded result."""
        return self._request(name, [(args, kwargs)], attrs)[0]

    def call_many(self, name: str, arg_lists: list, attrs: tuple[str, ...] | None = None) -> list:
        """Call ``name(*args)`` for every tuple in ``arg_lists`` in one round trip; the results, in order."""
        calls = [(tuple(a), {}) for a in arg_lists]
        return self._request(name, calls, attrs) if calls else []

    def _request(self, name: str, calls: list, attrs) -> list:
        if name in self._timed_out:
            raise CheckFailed(f"{name} ran out of time in an earlier check, so it is not called again")
        remaining = min(self._deadline, self._nb_deadline) - time.monotonic()
        if remaining <= 0:
            if self.time_left() <= 0:
                raise CheckFailed(f"the notebook's time limit of {self.notebook_timeout:g} s was used up "
                                  "before this check")
            raise CheckFailed("ran out of time (the check's time limit was used up)")
        if self.kc is None or not self.alive():
            if not self._restart():
                raise CheckFailed("the notebook's kernel kept dying; cannot call your code")
        text = encode_args(name, calls, attrs)
        token = secrets.token_hex(16)
        code = f"__import__('_pptutor_glue').run(globals(), {text!r}, {token!r})"
        ex = self._execute(code, remaining, token=token, silent=True)
        if ex.status == "timeout":
            if name != "__pptutor_has__":
                self._timed_out.add(name)
            raise CheckFailed(f"{name} did not return within the time limit")
        if ex.status == "output":
            raise CheckFailed(f"{name} printed more than {OUTPUT_BUDGET} characters; it was stopped")
        if ex.status == "dead":
            self._restart()
            raise CheckFailed(f"calling {name} crashed the notebook's kernel")
        reply = _reply(name, ex.results, token)
        try:
            values = interpret_reply(name, reply, self._hint())
        except CheckFailed as exc:
            raise CheckFailed(self.cell_name(str(exc))) from None
        if len(values) != len(calls):
            raise CheckFailed(f"calling {name} gave {len(values)} results for {len(calls)} calls")
        return values

    def _hint(self) -> str:
        bad = [c for c in self.cell_reports if c.status not in ("ok",)]
        if not bad:
            return ""
        return "; " + "; ".join(c.describe(self.cell_timeout) for c in bad[:3])

    def cell_name(self, text: str) -> str:
        """``text`` with "In[k]" replaced by the notebook cell that ran as execution k."""
        return re.sub(r"of In\[(\d+)\]", lambda m: f"of cell {self._count_to_cell.get(int(m.group(1)), '?')}",
                      text)


def _tree_cpu_seconds(pid: int) -> float:
    """User + system CPU seconds of ``pid`` and every process below it (their reaped children included)."""
    tick = os.sysconf("SC_CLK_TCK")
    children: dict[int, list[int]] = {}
    times: dict[int, float] = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            fields = Path(f"/proc/{entry}/stat").read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        children.setdefault(int(fields[1]), []).append(int(entry))
        times[int(entry)] = sum(int(x) for x in fields[11:15]) / tick    # utime stime cutime cstime
    total, todo = 0.0, [pid]
    while todo:
        p = todo.pop()
        total += times.get(p, 0.0)
        todo += children.get(p, [])
    return total


def sandbox_module_limits(notebook_timeout: float) -> sbx.Limits:
    """Default limits, with the CPU-time limit set from the notebook's wall-clock limit."""
    return sbx.Limits(cpu_seconds=int(notebook_timeout) + 60)


def _from(msg: Any, msg_id: str) -> bool:
    if not isinstance(msg, dict):
        return False
    parent = msg.get("parent_header")
    return isinstance(parent, dict) and parent.get("msg_id") == msg_id


def _error_line(traceback: Any, count: int | None) -> int | None:
    """Line of the error in the cell that ran as execution ``count``, from IPython's traceback text."""
    if not isinstance(traceback, list):
        return None
    line = None
    for entry in traceback[:200]:
        if not isinstance(entry, str):
            continue
        for m in _CELL_LINE.finditer(_ANSI.sub("", entry[:20000])):
            if count is None or int(m.group(1)) == count:
                line = int(m.group(2))
    return line


def _reply(name: str, results: list, token: str) -> dict:
    replies = []
    for text in results:
        if not isinstance(text, str) or len(text) > MAX_RESULT_CHARS:
            continue
        try:
            msg = json.loads(text)
        except (ValueError, RecursionError):
            continue
        if isinstance(msg, dict) and msg.get("token") == token:
            replies.append(msg)
    if len(replies) != 1:
        raise CheckFailed(f"calling {name} gave no usable result (did it exit the kernel or print a forged one?)")
    return replies[0]


def interpret_reply(name: str, msg: dict, hint: str = "") -> list:
    """Turn a reply record from the student side into a list of values, or raise CheckFailed."""
    status = msg.get("status")
    if status == "ok":
        values = msg.get("values", [msg.get("value")] if "value" in msg else None)
        if not isinstance(values, list):
            raise CheckFailed(f"calling {name} gave a malformed reply")
        try:
            return [decode(v) for v in values]
        except (TypeError, ValueError) as exc:
            raise CheckFailed(f"{name} returned something that cannot be graded: {exc}") from None
    if status == "missing":
        raise CheckFailed(f"no function named {name} is defined (did its cell run?){hint}")
    if status == "not_implemented":
        raise CheckFailed(f"{name} is not implemented yet (it raises NotImplementedError)")
    if status == "library":
        raise CheckFailed(f"{name} calls the library's reference implementation: {clean(msg.get('message'))}")
    if status == "error":
        raise CheckFailed(f"{name} raised {clean(msg.get('etype'))[:100]}: {clean(msg.get('message'))[:600]}")
    raise CheckFailed(f"{name} could not be called")
