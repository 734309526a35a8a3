"""A submitted notebook, run in a separate kernel process the grader controls.

:class:`KernelStudent` starts a fresh IPython kernel, executes the
notebook's code cells one at a time under a per-cell time limit, and then
serves :meth:`~KernelStudent.call` requests from the checks:

* arguments travel to the kernel pickled (grader to student only);
* results travel back as JSON text (:mod:`pptutor.grading.codec`), published
  under a private mimetype with a fresh random token, so nothing the student
  prints is mistaken for a result and nothing is unpickled by the grader;
* a call or cell that runs past its limit is interrupted; if the kernel does
  not come back, or dies (``os._exit``), it is restarted and the cells that
  ran cleanly before are replayed, so the remaining checks still run;
* output beyond a fixed budget is counted and dropped, never stored.
"""
from __future__ import annotations

import base64
import dataclasses
import pickle
import queue
import secrets
import subprocess
import time
from pathlib import Path
from typing import Any

import nbformat
from jupyter_client.manager import KernelManager

from pptutor.grading.codec import KERNEL_ENCODER, decode
from pptutor.grading.core import CheckFailed, Code

RESULT_MIME = "text/x-pptutor-result"
#: Characters of student output (streams, displays) kept per execution.
OUTPUT_BUDGET = 200_000
MAX_REPLAYS = 5

_GLUE = KERNEL_ENCODER + r'''
def _pp_run(_ns, _payload, _token):
    import base64 as _b64, pickle as _pk
    req = _pk.loads(_b64.b64decode(_payload))

    def resolve(v):
        if isinstance(v, tuple) and len(v) == 2 and v[0] == "__pptutor_code__":
            import numpy, pptutor
            return eval(v[1], dict(_ns, np=numpy, numpy=numpy, pptutor=pptutor))
        return v

    out = {"token": _token}
    fn = _ns.get(req["name"])
    if req["name"] == "__pptutor_has__":
        out["status"] = "ok"
        out["value"] = _pp_encode(callable(_ns.get(req["args"][0])))
    elif not callable(fn):
        out["status"] = "missing"
    else:
        try:
            args = [resolve(a) for a in req["args"]]
            kwargs = {k: resolve(v) for k, v in req["kwargs"].items()}
            value = fn(*args, **kwargs)
            if req["attrs"] is not None:
                value = {a: getattr(value, a) for a in req["attrs"]}
            out["value"] = _pp_encode(value)
            out["status"] = "ok"
        except NotImplementedError:
            out["status"] = "not_implemented"
        except BaseException as exc:  # SystemExit and KeyboardInterrupt included
            out["status"] = "error"
            out["etype"] = type(exc).__name__
            out["message"] = str(exc)[:500]
    import json as _json
    get_ipython().display_pub.publish(data={"%s": _json.dumps(out)}, metadata={})
''' % RESULT_MIME


@dataclasses.dataclass
class Execution:
    """What one execute request did."""

    status: str  # "ok", "error", "timeout", "dead"
    ename: str = ""
    evalue: str = ""
    results: list = dataclasses.field(default_factory=list)
    output_chars: int = 0


@dataclasses.dataclass
class CellReport:
    index: int
    status: str
    detail: str = ""


def _mark_code(v: Any) -> Any:
    return ("__pptutor_code__", v.expr) if isinstance(v, Code) else v


class KernelStudent:
    """Run a notebook in a sandboxed kernel and answer calls from checks."""

    def __init__(self, notebook: str | Path, cell_timeout: float = 120.0,
                 kernel_name: str = "python3") -> None:
        self.path = Path(notebook)
        if not self.path.is_file():
            raise ValueError(f"notebook must be an existing file, got {str(self.path)!r}")
        if not cell_timeout > 0:
            raise ValueError(f"cell_timeout must be positive, got {cell_timeout!r}")
        self.cell_timeout = float(cell_timeout)
        self.kernel_name = kernel_name
        self.km: KernelManager | None = None
        self.kc = None
        self.good_cells: list[str] = []
        self.replays = 0
        self._deadline = float("inf")

    # ----------------------------------------------------------- kernel life
    def start(self) -> None:
        self.km = KernelManager(kernel_name=self.kernel_name)
        # the kernel's own stderr (transport warnings, crash dumps) is not the student's output
        self.km.start_kernel(cwd=str(self.path.parent.resolve()), stderr=subprocess.DEVNULL)
        self.kc = self.km.client()
        self.kc.start_channels()
        self.kc.wait_for_ready(timeout=90)

    def close(self) -> None:
        try:
            if self.kc is not None:
                self.kc.stop_channels()
        finally:
            if self.km is not None and self.km.has_kernel:
                self.km.shutdown_kernel(now=True)
            self.km = self.kc = None

    def __enter__(self) -> "KernelStudent":
        self.start()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _restart(self) -> bool:
        """Restart a stuck or dead kernel and replay the clean cells. False if out of replays."""
        if self.replays >= MAX_REPLAYS:
            return False
        self.replays += 1
        self.close()
        self.start()
        for source in self.good_cells:
            ex = self._execute(source, self.cell_timeout)
            if ex.status in ("timeout", "dead"):
                return False
        return True

    # ------------------------------------------------------------ execution
    def _execute(self, code: str, timeout: float, token: str | None = None) -> Execution:
        assert self.kc is not None and self.km is not None
        msg_id = self.kc.execute(code, store_history=False, allow_stdin=False)
        deadline = time.monotonic() + max(timeout, 0.01)
        ex = Execution(status="ok")
        interrupted = False
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                if interrupted:
                    ex.status = "timeout"
                    self._restart()
                    return ex
                self.km.interrupt_kernel()
                interrupted = True
                deadline = time.monotonic() + 3.0
                continue
            try:
                msg = self.kc.get_iopub_msg(timeout=min(remaining, 0.5))
            except queue.Empty:
                if not self.km.is_alive():
                    ex.status = "dead"
                    return ex
                continue
            if msg.get("parent_header", {}).get("msg_id") != msg_id:
                continue
            kind, content = msg["msg_type"], msg["content"]
            if kind == "status" and content.get("execution_state") == "idle":
                break
            if kind == "stream":
                ex.output_chars += len(content.get("text", ""))
            elif kind in ("display_data", "execute_result", "update_display_data"):
                data = content.get("data", {})
                if token is not None and RESULT_MIME in data and len(ex.results) < 4:
                    ex.results.append(data[RESULT_MIME])
                ex.output_chars += sum(len(str(v)) for v in data.values())
            elif kind == "error":
                ex.status = "error"
                ex.ename, ex.evalue = content.get("ename", ""), content.get("evalue", "")[:500]
        if interrupted:
            ex.status = "timeout"
        return ex

    def run_notebook(self, skip_tags: tuple[str, ...] = ("grade",)) -> list[CellReport]:
        """Execute every code cell of the notebook (except tagged ones), in order."""
        nb = nbformat.read(self.path, as_version=4)
        reports = []
        for i, cell in enumerate(nb.cells):
            if cell.cell_type != "code" or set(cell.metadata.get("tags", [])) & set(skip_tags):
                continue
            if "grade_here(" in cell.source:
                continue
            ex = self._execute(cell.source, self.cell_timeout)
            if ex.status == "ok":
                self.good_cells.append(cell.source)
                reports.append(CellReport(i, "ok"))
            elif ex.status == "error":
                reports.append(CellReport(i, "error", f"{ex.ename}: {ex.evalue}"))
            else:
                reports.append(CellReport(i, ex.status))
                if ex.status == "dead" and not self._restart():
                    break
        return reports

    # ------------------------------------------------------------ checks API
    def set_budget(self, seconds: float) -> None:
        self._deadline = time.monotonic() + seconds

    def has(self, name: str) -> bool:
        try:
            return self.call("__pptutor_has__", name) is True
        except CheckFailed:
            return False

    def call(self, name: str, *args: Any, attrs: tuple[str, ...] | None = None, **kwargs: Any) -> Any:
        """Call ``name(*args, **kwargs)`` in the student's kernel and return the decoded result."""
        remaining = self._deadline - time.monotonic()
        if remaining <= 0:
            raise CheckFailed("ran out of time (the check's time limit was used up)")
        if self.km is None or not self.km.is_alive():
            if not self._restart():
                raise CheckFailed("the notebook's kernel kept dying; cannot call your code")
        payload = base64.b64encode(pickle.dumps({
            "name": name,
            "args": [_mark_code(a) for a in args],
            "kwargs": {k: _mark_code(v) for k, v in kwargs.items()},
            "attrs": None if attrs is None else list(attrs),
        })).decode()
        token = secrets.token_hex(16)
        code = (f"exec({_GLUE!r}, _pp_g := {{'get_ipython': get_ipython}})\n"
                f"_pp_g['_pp_run'](globals(), {payload!r}, {token!r}); del _pp_g")
        ex = self._execute(code, remaining, token=token)
        if ex.status == "timeout":
            raise CheckFailed(f"{name} did not return within the time limit")
        if ex.status == "dead":
            self._restart()
            raise CheckFailed(f"calling {name} crashed the notebook's kernel")
        return _interpret(name, ex.results, token)


def _interpret(name: str, results: list, token: str) -> Any:
    import json

    replies = []
    for text in results:
        try:
            msg = json.loads(text)
        except (TypeError, ValueError):
            continue
        if isinstance(msg, dict) and msg.get("token") == token:
            replies.append(msg)
    if len(replies) != 1:
        raise CheckFailed(f"calling {name} gave no usable result (did it exit the kernel?)")
    return interpret_reply(name, replies[0])


def interpret_reply(name: str, msg: dict) -> Any:
    """Turn a reply record from the student side into a value or a CheckFailed."""
    status = msg.get("status")
    if status == "ok":
        try:
            return decode(msg["value"])
        except (TypeError, ValueError) as exc:
            raise CheckFailed(f"{name} returned something that cannot be graded: {exc}") from None
    if status == "missing":
        raise CheckFailed(f"no function named {name} is defined (did you run its cell?)")
    if status == "not_implemented":
        raise CheckFailed(f"{name} is not implemented yet (it raises NotImplementedError)")
    if status == "error":
        raise CheckFailed(f"{name} raised {msg.get('etype')}: {msg.get('message')}")
    raise CheckFailed(f"{name} could not be called")
