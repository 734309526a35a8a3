"""Engine of the public-API fuzz (issue 17): every public callable must reject bad input by name.

The suite (``tests/test_api_fuzz.py``) runs one *worker* process per library
module (``python tests/fuzz_engine.py worker MODULE``). A worker imports only
that module, lists its public callables (functions and classes whose name has
no leading underscore and that are defined in the module itself) and, for each
one, runs a Hypothesis property:

1. draw one valid call: every required parameter from the name-keyed
   strategies or the declared example in ``tests/fuzz_examples.py``, every
   optional one at its default (or a small stand-in for a big count);
2. run it in a forked child with a time limit; a valid call that fails is
   drawn again (``assume``), and a callable with no working valid call is an
   ``uncovered`` record;
3. replace one argument at a time by a value of a bad class (:data:`CLASSES`:
   NaN, inf, an empty array, a wrong shape, a non-unit normal, a reflection,
   a string, ``None``, a bool for a number, a float for an int, a negative,
   zero, a huge count, an unknown option, a non-power of two), each call in its
   own forked child (own process group, memory limit, time limit), and
   classify what happened (:data:`OUTCOMES`).

A bad class the function accepts on purpose is declared next to it with
``pptutor.checks.accepts(reason, param="class,...")``; those mutations are
skipped and counted as ``declared``. Which classes apply to a parameter
follows from the valid value (a float, an int, an array, ...) and, for signs
and ranges, from the parameter's name (:func:`mutations_for`).

``python tests/fuzz_engine.py report DIR`` prints the outcome table of the
JSON files that the test writes to ``build/fuzz/``.
"""
from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import importlib
import inspect
import json
import math
import os
import pkgutil
import re
import resource
import select
import signal
import sys
import time
import traceback
import zlib
from pathlib import Path
from typing import Any, Callable

ROOT = Path(__file__).resolve().parents[1]
TESTS = ROOT / "tests"

#: packages whose public callables the suite enumerates
PACKAGES = ("geometry", "objects", "sim", "rl", "envs", "hsa", "grasping", "planning", "tasks",
            "viz", "agents", "perception", "stats", "checks")

#: outcome of one mutated call; only ``named`` (and the accepted-by-design ``empty``) pass
OUTCOMES = {
    "named": "ValueError/TypeError naming the argument, raised by pptutor",
    "unnamed": "ValueError/TypeError not naming it (or raised inside numpy/scipy/torch/...)",
    "other": "another exception type",
    "nonfinite": "returned a result containing NaN/inf",
    "ignored": "returned the valid call's result (the bad value ignored)",
    "silent": "returned another finite result",
    "empty": "empty input, empty result (a batch of none)",
    "hang": "ran past the time limit",
    "crash": "the child died (signal, exit) without a report",
}
PASSING = {"named", "empty"}

#: the bad-value classes (the name a declaration uses -> what the mutation is)
CLASSES = {
    "nan": "one entry NaN", "inf": "one entry +inf", "empty": "an empty array or list",
    "shape": "last axis one longer ((N,) becomes (N, 2))", "unit": "unit vectors scaled by 2",
    "pose": "a reflection (det -1) in place of a rotation", "str": "a string",
    "none": "None", "bool": "True for a number", "float": "2.5 for an int",
    "int": "an int for a bool/str/object", "negative": "a negative number",
    "zero": "zero", "huge": "10**12 for a count, 1.5 for a probability, 1e9 s for a duration",
    "option": "an unknown option string", "pow2": "6 where a power of two is meant",
    "element": "a list whose first element is None", "range": "an entry out of the valid range",
}

# ----------------------------------------------------------------------------- names and domains
#: numbers that may take any sign (angles, coordinates, offsets, signed bounds)
SIGNED = re.compile(
    r"^(theta\d*|angle\w*|yaw|pitch|roll|azimuth|elevation|x|y|z|[xyz]\d|loc|low|high|lower|upper|"
    r"offset\w*|shift|s|d|a|q\w*|lo|hi|step_reward|pit_reward|wrong_reward|reward\w*|"
    r"min_view|floor|table_z|support_z|z_min|z_max|table_height|value|target|centre\w*|center\w*|"
    r"position\w*|xy|goal_xy|base_xy|w\d|cost|.*_z|.*_x|.*_y|.*_xy|.*_angle|.*_yaw|.*_offset|"
    r"prefix|focus|level_offset|spread|lift|drop_height|palm_offset)$")
#: counts and sizes that must be at least one (zero is a bad value)
POSITIVE_INT = re.compile(
    r"^(n|m|k|n_\w+|num_\w+|max_\w+|batch\w*|size|epochs|steps|capacity|horizon|sections|sides|"
    r"arc_points|repeats|chunk|hidden|channels|in_channels|width|height|resolution|obs_dim|over|"
    r"\w+_every|window|samples|levels|pool|t_max|iters|tries|k_\w+|n|bottles|coasters|blocks|pegs|"
    r"disks|objects|per_episode|episodes|explore|greedy|top_n|n_px|feature|sizes|record_every|"
    r"\w+_size|\w+_samples|\w+_points|\w+_steps|\w+_episodes|\w+_iter\w*)$")
#: non-negative ints that are not counts (seeds, indices, time steps) get no "huge"
SEED_LIKE = re.compile(r"^(seed|\w+_seed|seed_\w+|start|rng|max_\w+|tries)$")
#: floats that are probabilities or rates in [0, 1]
PROBABILITY = re.compile(
    r"^(p|prob\w*|p_\w+|epsilon\w*|eps_\w+|gamma|dropout|sparsity|slip|threshold|\w+_threshold|"
    r"certain|confidence|alpha|eps|q_min|q_max|start|end)$")
#: floats that are positive physical sizes or scales (zero is bad)
POSITIVE_FLOAT = re.compile(
    r"^(scale|\w+_scale|sigma\w*|radius|\w+_radius|r_in|r_out|size|length|width|height|lr|\w+_lr|lr_\w+|"
    r"dt|time_step|mass|density|resolution|step|distance|fov\w*|f[xy]|near|far|cell|pad_\w+|"
    r"finger_\w+|palm_\w+|max_half_opening|max_opening|grip_force|force|close_speed|beta|"
    r"v_max|a_max|\w+_width|\w+_height|\w+_length|slab|max_distance|tol|atol|rtol|z_tol|contact_tol|"
    r"precision\w*|v0|settle_time|duration|\w+_time|margin|\w+_margin|clearance|wall_gap|"
    r"half_angle|mu|weight_decay|spacing)$")
#: floats that are durations (a huge one would run for hours)
DURATION = re.compile(r"^(settle_time|duration|\w+_time|t_max|seconds)$")
#: strings that are free text, not options
FREE_TEXT = re.compile(r"^(name|title|label|\w+_label|desc|text|caption|prefix|suffix|key|xlabel|"
                       r"ylabel|legend|note|message|command|tag|\w+_name|names?)$")
#: ints meant as powers of two
POWER_OF_TWO = re.compile(r"^(m)$")


# ----------------------------------------------------------------------------- enumeration
def public_modules(packages: tuple[str, ...] = PACKAGES) -> list[str]:
    """Module names of the packages (each package's ``__init__`` included), sorted."""
    names: list[str] = []
    for p in packages:
        pkg = importlib.import_module(f"pptutor.{p}")
        names.append(pkg.__name__)
        if hasattr(pkg, "__path__"):
            for info in pkgutil.walk_packages(pkg.__path__, pkg.__name__ + "."):
                if not any(part.startswith("_") for part in info.name.split(".")):
                    names.append(info.name)
    return sorted(set(names))


def is_public_callable(module, name: str, obj: Any) -> bool:
    if name.startswith("_") or getattr(obj, "__module__", None) != module.__name__:
        return False
    if inspect.isclass(obj):
        if issubclass(obj, BaseException):
            return False
        if getattr(obj, "_is_protocol", False):
            return False
        import enum
        return not issubclass(obj, enum.Enum)
    return inspect.isfunction(obj)


def public_callables(module_name: str) -> list[tuple[str, Any]]:
    module = importlib.import_module(module_name)
    return [(f"{module_name}.{n}", o) for n, o in vars(module).items() if is_public_callable(module, n, o)]


def declared(obj: Any) -> dict[tuple[str, str], str]:
    """The ``pptutor.checks.accepts`` declarations of a callable: (param, class) -> reason."""
    table = getattr(obj, "__accepts__", None)
    return dict(table) if isinstance(table, dict) else {}


# ----------------------------------------------------------------------------- mutations
def _is_number(v: Any) -> bool:
    import numpy as np
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))


def _numeric_array(v: Any):
    """``v`` as a numeric numpy array when it is one (or a list/tuple of numbers), else None."""
    import numpy as np
    if isinstance(v, np.ndarray):
        return v if v.dtype.kind in "biuf" else None
    if isinstance(v, (list, tuple)) and v and not isinstance(v, str):
        try:
            arr = np.asarray(v)
        except Exception:
            return None
        if arr.dtype.kind in "iuf" and arr.ndim >= 1:
            return arr
    return None


def _is_rotation_stack(arr) -> str | None:
    """'pose' for (..., 4, 4) rigid poses, 'rot' for (..., 3, 3) rotations, else None."""
    import numpy as np
    if arr.dtype.kind != "f" or arr.ndim < 2 or arr.size == 0:
        return None
    if arr.shape[-2:] == (4, 4):
        R = arr[..., :3, :3]
        if not np.allclose(arr[..., 3, :], [0, 0, 0, 1]):
            return None
        kind = "pose"
    elif arr.shape[-2:] == (3, 3):
        R, kind = arr, "rot"
    else:
        return None
    eye = np.swapaxes(R, -1, -2) @ R
    if np.allclose(eye, np.eye(3), atol=1e-9) and np.all(np.linalg.det(R) > 0):
        return kind
    return None


def _is_unit_rows(arr) -> bool:
    import numpy as np
    if arr.dtype.kind != "f" or arr.ndim < 1 or arr.shape[-1] not in (2, 3) or arr.size == 0:
        return False
    return bool(np.allclose(np.linalg.norm(arr, axis=-1), 1.0, atol=1e-9))


def _none_allowed(param: inspect.Parameter) -> bool:
    ann = param.annotation
    text = ann if isinstance(ann, str) else repr(ann)
    return param.default is None or "None" in text or "Optional" in text


def mutations_for(name: str, value: Any, param: inspect.Parameter | None, draw: Callable) -> list[tuple[str, Any]]:
    """The (class, bad value) pairs that apply to parameter ``name`` whose valid value is ``value``.

    ``draw(strategy)`` draws a detail (which entry turns NaN, how negative).
    """
    import numpy as np
    from hypothesis import strategies as st

    out: list[tuple[str, Any]] = []
    none_ok = param is not None and _none_allowed(param)

    def add(kind, bad):
        out.append((kind, bad))

    if value is None:                       # an optional argument left at None: a string is still bad
        if param is not None and "str" not in str(param.annotation) and "Path" not in str(param.annotation):
            add("str", "not-a-valid-value")
        return out
    if isinstance(value, Path):             # a str is a path too
        add("int", 3)
        if not none_ok:
            add("none", None)
        return out
    if isinstance(value, (bool, np.bool_)):
        add("int", 1)
        add("str", "yes")
        if not none_ok:
            add("none", None)
        return out
    if isinstance(value, (int, np.integer)):
        v = int(value)
        add("bool", True)
        add("float", v + 0.5)
        add("str", str(v))
        if not none_ok:
            add("none", None)
        if v >= 0 and (not SIGNED.match(name) or POSITIVE_INT.match(name)):
            add("negative", -draw(st.integers(1, 5)))
        if v > 0 and POSITIVE_INT.match(name):
            add("zero", 0)
        if not SEED_LIKE.match(name):
            add("huge", 10**12)
        if POWER_OF_TWO.match(name) and v > 2 and not v & (v - 1):
            add("pow2", 6)
        return out
    if isinstance(value, (float, np.floating)):
        v = float(value)
        add("nan", float("nan"))
        add("inf", float("inf"))
        add("str", repr(v))
        add("bool", True)
        if not none_ok:
            add("none", None)
        if v >= 0 and (not SIGNED.match(name) or PROBABILITY.match(name) or POSITIVE_FLOAT.match(name)):
            add("negative", -draw(st.floats(0.01, 10.0)))
        if v > 0 and POSITIVE_FLOAT.match(name):
            add("zero", 0.0)
        if PROBABILITY.match(name) and 0.0 <= v <= 1.0:
            add("huge", 1.5)
        elif DURATION.match(name):
            add("huge", 1e9)
        return out
    if isinstance(value, str):
        if not FREE_TEXT.match(name):
            add("option", "no-such-option")
        add("int", 3)
        if not none_ok:
            add("none", None)
        return out
    if isinstance(value, np.random.Generator):
        add("str", "rng")
        add("float", 0.5)
        add("negative", -1)
        if not none_ok:
            add("none", None)
        return out
    arr = _numeric_array(value)
    if arr is not None:
        arr = np.array(arr)
        if arr.dtype.kind == "f" and arr.size:
            i = draw(st.integers(0, arr.size - 1))
            for kind, x in (("nan", np.nan), ("inf", np.inf)):
                bad = arr.copy()
                bad.flat[i] = x
                add(kind, bad)
        elif arr.dtype.kind in "iu" and arr.size:
            bad = arr.astype(float)
            bad.flat[draw(st.integers(0, arr.size - 1))] += 0.5
            add("float", bad)
            if arr.min() >= 0 and not SIGNED.match(name):
                bad = arr.copy()
                bad.flat[draw(st.integers(0, arr.size - 1))] = -1
                add("negative", bad)
        add("str", "abc")
        if not none_ok:
            add("none", None)
        if arr.ndim >= 1 and arr.shape[0] > 0:
            add("empty", np.zeros((0,) + arr.shape[1:], dtype=arr.dtype))
        if arr.ndim == 1:                     # a vector becomes a column pair: (N,) -> (N, 2)
            add("shape", np.stack([arr, arr], axis=-1))
        elif arr.ndim >= 2:                   # the last axis one longer: (N, 3) -> (N, 4)
            shape = arr.shape[:-1] + (arr.shape[-1] + 1,)
            bad = np.ones(shape, dtype=arr.dtype)
            bad[..., :arr.shape[-1]] = arr
            add("shape", bad)
        if _is_unit_rows(arr):
            add("unit", arr * 2.0)
        rot = _is_rotation_stack(arr)
        if rot:
            bad = arr.copy()
            bad[..., :3, 0] *= -1.0
            add("pose", bad)
        return out
    if isinstance(value, (list, tuple)):
        if len(value):
            add("empty", type(value)())
            add("element", type(value)([None, *value[1:]]))
        add("str", "abc")
        if not none_ok:
            add("none", None)
        return out
    if isinstance(value, dict):
        add("str", "abc")
        add("int", 3)
        if not none_ok:
            add("none", None)
        return out
    # any other object (a dataclass, a model, an env, a callable, a Path)
    add("str", "abc")
    add("int", 3)
    if not none_ok:
        add("none", None)
    return out


# ----------------------------------------------------------------------------- results
class _Digest:
    """A fingerprint of a result (to tell 'ignored' from 'silent') and a scan for NaN/inf."""

    def __init__(self):
        self.h = hashlib.sha1()
        self.nonfinite = False
        self.seen: set[int] = set()
        self.budget = 20000

    def add(self, x: Any, depth: int = 0) -> None:
        import numpy as np
        self.budget -= 1
        if self.budget < 0 or depth > 8:
            self.h.update(b"~")
            return
        u = self.h.update
        if x is None or isinstance(x, (bool, np.bool_, int, np.integer, str, bytes)):
            u(repr(x).encode()[:4096])
            return
        if isinstance(x, (float, np.floating, complex)):
            if not np.all(np.isfinite(x)):
                self.nonfinite = True
            u(repr(float(x) if not isinstance(x, complex) else x).encode())
            return
        if id(x) in self.seen:
            u(b"@")
            return
        self.seen.add(id(x))
        mod = type(x).__module__ or ""
        if mod.startswith("torch"):
            try:
                import torch
                if isinstance(x, torch.Tensor):
                    x = x.detach().cpu().numpy()
                elif isinstance(x, torch.nn.Module):
                    self.add(type(x).__name__, depth + 1)
                    self.add({k: v for k, v in x.state_dict().items()}, depth + 1)
                    return
            except Exception:
                u(type(x).__name__.encode())
                return
        if isinstance(x, np.ndarray):
            u(f"{x.dtype}{x.shape}".encode())
            if x.dtype.kind in "fc":
                if not np.all(np.isfinite(x)):
                    self.nonfinite = True
                u(np.ascontiguousarray(x).tobytes())
            elif x.dtype.kind == "O":
                for e in x.flat[:2000]:
                    self.add(e, depth + 1)
            else:
                u(np.ascontiguousarray(x).tobytes())
            return
        if isinstance(x, dict):
            u(b"{")
            for k, v in list(x.items())[:2000]:
                self.add(k, depth + 1)
                self.add(v, depth + 1)
            return
        if isinstance(x, (list, tuple)):
            u(b"[" + type(x).__name__.encode())
            for e in x[:5000]:
                self.add(e, depth + 1)
            return
        if isinstance(x, (set, frozenset)):
            u(repr(sorted(map(repr, x))).encode()[:4096])
            return
        if isinstance(x, np.random.Generator):
            self.add(x.bit_generator.state, depth + 1)
            return
        if isinstance(x, Path):
            u(str(x).encode())
            return
        u(type(x).__qualname__.encode())
        if dataclasses.is_dataclass(x):
            for f in dataclasses.fields(x):
                self.add(getattr(x, f.name, None), depth + 1)
            return
        state = getattr(x, "__dict__", None)
        if isinstance(state, dict):
            for k, v in list(state.items())[:200]:
                if not k.startswith("__"):
                    self.add(k, depth + 1)
                    self.add(v, depth + 1)


def digest(x: Any) -> tuple[str, bool, bool]:
    """(fingerprint, contains NaN/inf, is an empty batch) of a result."""
    import numpy as np
    d = _Digest()
    try:
        d.add(x)
    except Exception as e:  # a result we cannot walk: its type is its fingerprint
        d.h.update(repr(type(e)).encode())
    empty = (isinstance(x, np.ndarray) and x.size == 0) or (isinstance(x, (list, tuple)) and len(x) == 0) \
        or (isinstance(x, tuple) and len(x) > 0 and all(isinstance(e, np.ndarray) and e.size == 0 for e in x))
    return d.h.hexdigest(), d.nonfinite, bool(empty)


def names_argument(message: str, name: str) -> bool:
    return re.search(rf"(?<![A-Za-z0-9_]){re.escape(name)}(?![A-Za-z0-9_])", message) is not None


def _raised_in_pptutor(tb) -> str:
    """The module path of the frame that raised (the innermost frame)."""
    frames = traceback.extract_tb(tb)
    if not frames:
        return "?"
    f = frames[-1].filename
    pkg = str(ROOT / "pptutor")
    if f.startswith(pkg):
        return "pptutor" + f[len(pkg):].replace(os.sep, ".").removesuffix(".py")
    for lib in ("numpy", "scipy", "torch", "pybullet", "matplotlib", "trimesh", "gymnasium", "pymunk"):
        if f"{os.sep}{lib}{os.sep}" in f:
            return lib
    return Path(f).name


def _finish(result: Any) -> Any:
    """Run lazy results: a generator context manager is entered, a generator read (up to 100 items)."""
    import itertools
    if isinstance(result, contextlib._GeneratorContextManager):
        with result:
            pass
        return None
    if inspect.isgenerator(result):
        return list(itertools.islice(result, 100))
    return result


# ----------------------------------------------------------------------------- forked calls
MEMORY_HEADROOM = 3 << 30      # a child may grow its address space by 3 GiB


def run_forked(fn: Callable[[], Any], timeout: float) -> dict:
    """Call ``fn()`` in a forked child (own process group, memory cap, stdout/stderr silenced).

    Returns {"status": "ok"|"raised"|"hang"|"crash", ...} with the exception's
    type, message and raising module, or the result's digest, and the seconds.
    """
    r, w = os.pipe()
    t0 = time.perf_counter()
    pid = os.fork()
    if pid == 0:  # child
        code = 0
        try:
            os.close(r)
            os.setpgid(0, 0)
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, 1)
            os.dup2(devnull, 2)
            try:
                vm = int(next(line.split()[1] for line in open("/proc/self/status") if line.startswith("VmSize")))
                limit = vm * 1024 + MEMORY_HEADROOM
                resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
            except Exception:
                pass
            signal.signal(signal.SIGINT, signal.SIG_DFL)
            try:
                res = _finish(fn())
                fp, nonfinite, empty = digest(res)
                rec = {"status": "ok", "digest": fp, "nonfinite": nonfinite, "empty": empty}
            except BaseException as e:  # noqa: BLE001 - everything a call can raise is data here
                rec = {"status": "raised", "type": type(e).__name__,
                       "base": [c.__name__ for c in type(e).__mro__],
                       "message": str(e)[:500], "where": _raised_in_pptutor(e.__traceback__)}
            rec["seconds"] = time.perf_counter() - t0
            data = json.dumps(rec).encode()
            os.write(w, data)
        except BaseException:
            code = 3
        finally:
            os._exit(code)
    os.close(w)
    chunks: list[bytes] = []
    deadline = t0 + timeout
    status = None
    while True:
        left = deadline - time.perf_counter()
        if left <= 0:
            status = "hang"
            break
        ready, _, _ = select.select([r], [], [], min(left, 1.0))
        if ready:
            chunk = os.read(r, 1 << 16)
            if not chunk:
                break
            chunks.append(chunk)
    if status == "hang":
        with contextlib.suppress(ProcessLookupError):
            os.killpg(pid, signal.SIGKILL)
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGKILL)
    _, wstatus = os.waitpid(pid, 0)
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(pid, signal.SIGKILL)   # whatever the child started (a server, a pool) goes too
    os.close(r)
    seconds = time.perf_counter() - t0
    if status == "hang":
        return {"status": "hang", "seconds": seconds}
    try:
        rec = json.loads(b"".join(chunks).decode())
    except Exception:
        sig = os.WTERMSIG(wstatus) if os.WIFSIGNALED(wstatus) else None
        return {"status": "crash", "seconds": seconds, "signal": sig,
                "exit": os.WEXITSTATUS(wstatus) if os.WIFEXITED(wstatus) else None}
    return rec


def classify(rec: dict, param: str, kind: str, valid: dict) -> str:
    s = rec["status"]
    if s in ("hang", "crash"):
        return s
    if s == "raised":
        if rec["type"] in ("ValueError", "TypeError") or \
                ("ValueError" in rec["base"] or "TypeError" in rec["base"]):
            named = names_argument(rec["message"], param) and rec["where"].startswith("pptutor")
            return "named" if named else "unnamed"
        return "other"
    if rec["nonfinite"] and not valid.get("nonfinite"):
        return "nonfinite"
    if kind == "empty" and rec["empty"]:
        return "empty"
    if rec["digest"] == valid["digest"]:
        return "ignored"
    return "silent"


# ----------------------------------------------------------------------------- one callable
@dataclasses.dataclass
class Call:
    """A valid call: keyword arguments (``positional`` names go first, in order; ``varargs`` the
    ``*args`` list, whose first element is mutated under the ``*`` parameter's name)."""
    kwargs: dict
    positional: tuple = ()
    varargs: str | None = None

    def invoke(self, fn, replace: tuple[str, Any] | None = None):
        kw = dict(self.kwargs)
        if replace is not None:
            if replace[0] == self.varargs:
                kw["*"] = [replace[1], *kw["*"][1:]]
            else:
                kw[replace[0]] = replace[1]
        args = [kw.pop(p) for p in self.positional] + list(kw.pop("*", []))
        return fn(*args, **kw)

    def value(self, name: str) -> Any:
        if name == self.varargs:
            return self.kwargs["*"][0] if self.kwargs.get("*") else None
        return self.kwargs.get(name)


def _copyable(call: Call) -> Call:
    return call


def check_callable(qualname: str, obj: Any, mode: str, run_seed: int, examples) -> list[dict]:
    """All records of one callable (see the module docstring)."""
    from hypothesis import HealthCheck, Phase, given, seed, settings
    from hypothesis import strategies as st

    records: list[dict] = []
    decl = declared(obj)
    n_mut = examples.SAMPLE_MUTATIONS if mode == "sample" else None
    attempts = {"n": 0, "valid": None, "last_error": None}
    max_attempts = 4

    @seed(zlib.crc32(qualname.encode()) ^ run_seed)
    @settings(max_examples=1, database=None, deadline=None, phases=[Phase.generate],
              suppress_health_check=list(HealthCheck), derandomize=False, print_blob=False)
    @given(data=st.data())
    def prop(data):
        if attempts["valid"] is not None or attempts["n"] >= max_attempts:
            return
        attempts["n"] += 1
        try:
            call, sig = examples.valid_call(qualname, obj, data.draw, attempts["n"] - 1)
        except examples.NoExample as e:
            attempts["last_error"] = f"no valid call: {e}"
            attempts["n"] = max_attempts
            return
        fn = examples.target(qualname, obj)
        valid = run_forked(lambda: call.invoke(fn), examples.VALID_TIMEOUT)
        if valid["status"] != "ok":
            attempts["last_error"] = (f"valid call {valid['status']}: {valid.get('type', '')} "
                                      f"{valid.get('message', '')}"[:300])
            from hypothesis import assume
            assume(False)
            return
        attempts["valid"] = valid
        limit = min(examples.MAX_TIMEOUT, max(examples.MIN_TIMEOUT, 4.0 * valid["seconds"] + 1.0))
        muts: list[tuple[str, str, Any]] = []
        params = sig.parameters if sig is not None else {}
        for pname in examples.fuzzed_parameters(qualname, sig, call):
            for kind, bad in mutations_for(pname, call.value(pname), params.get(pname), data.draw):
                muts.append((pname, kind, bad))
        skipped = [(p, k) for p, k, _ in muts if (p, k) in decl]
        for p, k in skipped:
            records.append({"callable": qualname, "param": p, "mutation": k, "outcome": "declared",
                            "reason": decl[(p, k)]})
        muts = [m for m in muts if (m[0], m[1]) not in decl]
        if mode == "valid":
            muts = []
        if n_mut is not None and len(muts) > n_mut:
            order = data.draw(st.permutations(range(len(muts))))
            muts = [muts[i] for i in sorted(order[:n_mut])]
        for pname, kind, bad in muts:
            rec = run_forked(lambda: call.invoke(fn, (pname, bad)), limit)
            out = classify(rec, pname, kind, valid)
            row = {"callable": qualname, "param": pname, "mutation": kind, "outcome": out,
                   "seconds": round(rec["seconds"], 3)}
            if rec["status"] == "raised":
                row.update(type=rec["type"], message=rec["message"][:200], where=rec["where"])
            records.append(row)

    try:
        prop()
    except Exception as e:  # Unsatisfiable and friends: reported below
        attempts["last_error"] = attempts["last_error"] or f"{type(e).__name__}: {e}"[:300]
    if attempts["valid"] is None:
        records.append({"callable": qualname, "param": "", "mutation": "", "outcome": "uncovered",
                        "message": attempts["last_error"] or "no valid call"})
    else:
        records.append({"callable": qualname, "param": "", "mutation": "valid", "outcome": "valid",
                        "seconds": round(attempts["valid"]["seconds"], 3)})
    return records


def run_worker(modules: list[str], mode: str, run_seed: int, folder: Path, only: str | None = None) -> None:
    """Check every public callable of ``modules`` (in this one process); one JSON file per module."""
    os.environ.setdefault("MPLBACKEND", "Agg")
    sys.path.insert(0, str(TESTS))
    import fuzz_examples as examples
    examples.prepare_worker()
    chosen = None
    if mode == "sample":
        everything = []
        for module_name in modules:
            with contextlib.suppress(Exception):
                everything += [q for q, _ in public_callables(module_name)]
        chosen = sample_callables(everything, run_seed, examples.SAMPLE_CALLABLES, examples.SLOW)
    for module_name in modules:
        out = folder / f"{module_name}.json"
        records: list[dict] = []
        t0 = time.time()

        def save(done: bool) -> None:
            out.write_text(json.dumps({"module": module_name, "mode": mode, "seed": run_seed,
                                       "seconds": time.time() - t0, "records": records, "done": done}))
        try:
            members = public_callables(module_name)
        except Exception as e:
            members = []
            records.append({"callable": module_name, "param": "", "mutation": "", "outcome": "uncovered",
                            "message": f"import failed: {type(e).__name__}: {e}"[:300]})
        for qualname, obj in members:
            if only and qualname.rsplit(".", 1)[1] != only:
                continue
            if chosen is not None and qualname not in chosen:
                continue
            if qualname in examples.SKIP:
                records.append({"callable": qualname, "param": "", "mutation": "", "outcome": "skipped",
                                "message": examples.SKIP[qualname]})
                continue
            records.extend(check_callable(qualname, obj, mode, run_seed, examples))
            examples.after_callable()
            save(False)
        save(True)


def sample_callables(qualnames: list[str], run_seed: int, k: int, slow: Any = ()) -> set[str]:
    """The ``k`` callables of a seeded sample (``make test``): ranked by a hash of the seed and the
    name, callables in ``slow`` (a valid call of seconds) left to the full sweep."""
    ranked = sorted((q for q in qualnames if q not in slow),
                    key=lambda q: hashlib.sha256(f"{run_seed}:{q}".encode()).hexdigest())
    return set(ranked[:k])


def package_of(module: str) -> str:
    return module.split(".")[1]


# ----------------------------------------------------------------------------- report
def load_records(folder: Path) -> list[dict]:
    rows: list[dict] = []
    for f in sorted(Path(folder).glob("*.json")):
        rows.extend(json.loads(f.read_text())["records"])
    return rows


def report(rows: list[dict]) -> str:
    calls = [r for r in rows if r["outcome"] in OUTCOMES]
    n = len(calls)
    callables = sorted({r["callable"] for r in rows})
    covered = sorted({r["callable"] for r in rows if r["outcome"] == "valid"})
    uncovered = sorted({r["callable"] for r in rows if r["outcome"] == "uncovered"})
    skipped = sorted({r["callable"] for r in rows if r["outcome"] == "skipped"})
    lines = [f"public callables: {len(callables)}, with a valid call: {len(covered)}, "
             f"without one: {len(uncovered)}, skipped: {len(skipped)}",
             f"mutated calls: {n}; declared acceptances skipped: "
             f"{sum(r['outcome'] == 'declared' for r in rows)}", "",
             "| outcome | calls | share |", "|---|---:|---:|"]
    for k, text in OUTCOMES.items():
        c = sum(r["outcome"] == k for r in calls)
        lines.append(f"| {text} | {c} | {100.0 * c / max(n, 1):.1f} % |")
    bad = {r["callable"] for r in calls if r["outcome"] not in PASSING}
    clean = [c for c in covered if c not in bad]
    lines += ["", f"callables that reject every mutation by name: {len(clean)} of {len(covered)}"]
    return "\n".join(lines)


def failures_by_callable(rows: list[dict]) -> dict[str, list[dict]]:
    out: dict[str, list[dict]] = {}
    for r in rows:
        if r["outcome"] not in PASSING and r["outcome"] not in ("valid", "declared", "skipped"):
            out.setdefault(r["callable"], []).append(r)
    return out


def worker_command(modules: list[str], mode: str, run_seed: int, folder: Path,
                   only: str | None = None) -> list[str]:
    cmd = [sys.executable, str(Path(__file__).resolve()), "worker", ",".join(modules), mode, str(run_seed),
           str(Path(folder).resolve())]
    return cmd + ([only] if only else [])


def sweep(folder: Path, mode: str, run_seed: int, jobs: int, pattern: str = "", timeout: float = 3600) -> None:
    """Run the workers of every module matching ``pattern`` (``jobs`` at a time) into ``folder``."""
    import subprocess
    folder.mkdir(parents=True, exist_ok=True)
    mods = [m for m in public_modules() if pattern in m]
    todo = [[m for m in mods if package_of(m) == p] for p in dict.fromkeys(package_of(m) for m in mods)]
    running: list[tuple[str, subprocess.Popen, float]] = []
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONHASHSEED="0")
    while todo or running:
        while todo and len(running) < jobs:
            group = todo.pop(0)
            m = package_of(group[0])
            running.append((m, subprocess.Popen(worker_command(group, mode, run_seed, folder), env=env,
                                                stdout=subprocess.DEVNULL), time.time()))
        time.sleep(0.2)
        for item in list(running):
            m, proc, t0 = item
            if proc.poll() is not None or time.time() - t0 > timeout:
                if proc.poll() is None:
                    proc.kill()
                    proc.wait()
                running.remove(item)
                print(f"{m}: {time.time() - t0:.1f} s (rc {proc.returncode})", flush=True)


def main(argv: list[str]) -> int:
    if argv[:1] == ["sweep"]:
        import argparse
        ap = argparse.ArgumentParser()
        ap.add_argument("folder", type=Path)
        ap.add_argument("--mode", default="full")
        ap.add_argument("--seed", type=int, default=0)
        ap.add_argument("--jobs", type=int, default=1)
        ap.add_argument("--modules", default="")
        a = ap.parse_args(argv[1:])
        sweep(a.folder, a.mode, a.seed, a.jobs, a.modules)
        return 0
    if argv[:1] == ["worker"]:
        modules, mode, run_seed, folder = argv[1].split(","), argv[2], int(argv[3]), Path(argv[4]).resolve()
        run_worker(modules, mode, run_seed, folder, argv[5] if len(argv) > 5 else None)
        return 0
    if argv[:1] == ["known"]:          # KNOWN_FAILURES entries for the failing callables of DIR...
        rows = [r for d in argv[1:] for r in load_records(Path(d)) if r["outcome"] != "uncovered"]
        for c, rs in sorted(failures_by_callable(rows).items()):
            params = ", ".join(dict.fromkeys(f"{r['param']}" for r in rs))
            print(f'    "{c}": "{len(rs)} bad values of {params} not rejected by name",')
        return 0
    if argv[:1] == ["report"]:
        rows = load_records(Path(argv[1]))
        print(report(rows))
        if "--failures" in argv:
            for c, rs in sorted(failures_by_callable(rows).items()):
                print(f"\n{c}")
                for r in rs:
                    print(f"   {r['param']:>14} {r['mutation']:>8} -> {r['outcome']}: "
                          f"{r.get('type', '')} {r.get('message', '')[:110]!r}")
        return 0
    print(__doc__)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
