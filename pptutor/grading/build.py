"""The grading build of :mod:`pptutor`: the library as a sandboxed kernel sees it.

Many exercises ask for a function the library already has (``is_antipodal``,
``epsilon_greedy_probs``, ``fk``, ...). Each chapter's grader module lists
those in ``REFERENCES`` (``"module:qualname"`` strings, any import path). The
grading build is a copy of ``pptutor/`` in which

* ``pptutor/grading/`` is replaced by a package that refuses to import (the
  checks, and any answers they hold, are not visible);
* every reference's body starts with one guard call (for cached functions the
  guard wraps the cache): when the function is called from code that is not
  the library's own -- a notebook cell, a student's function, ``eval`` of
  text, a callback -- and the function belongs to the chapter being graded,
  it raises ``LibraryAnswerError`` ("this is the function you are asked to
  write"). Library code calling it keeps working, so environments,
  simulators and helpers a student may use behave as usual.

"The library's own code" is decided by the calling frame's code object: it
must be one compiled from a file of the build (the guard compiles the file and
compares), running in that module's namespace; frames of the standard library
and of installed packages in between (``numpy.vectorize``, ``map``) are looked
through. Determined tampering with the interpreter (patching
``sys._getframe``, rewriting code objects, walking the garbage collector)
is out of scope; :func:`pptutor.grading.notebook.review_flags` points such
submissions out to the instructor.

Builds are cached by content hash under the system temp directory.
"""
from __future__ import annotations

import ast
import compileall
import hashlib
import importlib
import inspect
import json
import os
import shutil
import tempfile
from pathlib import Path
from types import ModuleType

import pptutor

PKG = Path(pptutor.__file__).resolve().parent
GUARD_NAME = "_pptutor_check_"
WRAP_NAME = "_pptutor_wrap_"
_VERSION = "1"

GUARD_SOURCE = r'''"""Grading build only: the reference implementations of graded functions refuse student callers."""
import os
import sys

_BY_GRADER = %(by_grader)r
_ACTIVE = frozenset(_BY_GRADER.get(os.environ.get("PPTUTOR_GRADER", ""), ()))
_PKG = os.path.dirname(os.path.realpath(__file__))
_SYSTEM = tuple(sorted({os.path.realpath(p) + os.sep for p in (sys.prefix, sys.base_prefix, sys.exec_prefix)}))
_OK = {}
_CODES = {}


class LibraryAnswerError(RuntimeError):
    """A graded function's reference implementation was called from student code."""


def _codes_of(filename):
    codes = _CODES.get(filename)
    if codes is None:
        with open(filename, "rb") as fh:
            top = compile(fh.read(), filename, "exec", dont_inherit=True)
        codes, todo = set(), [top]
        while todo:
            code = todo.pop()
            codes.add(code)
            todo.extend(c for c in code.co_consts if hasattr(c, "co_code"))
        _CODES[filename] = codes
    return codes


def _library(frame):
    code = frame.f_code
    if id(code) in _OK:
        return True
    filename = code.co_filename
    if not filename.startswith(_PKG + os.sep) or filename == __file__:
        return False
    module = sys.modules.get(frame.f_globals.get("__name__", ""))
    if module is None or getattr(module, "__dict__", None) is not frame.f_globals:
        return False
    if getattr(module, "__file__", None) != filename:
        return False
    try:
        if code not in _codes_of(filename):
            return False
    except (OSError, SyntaxError, ValueError):
        return False
    _OK[id(code)] = code
    return True


def _system(frame):
    name = frame.f_code.co_filename
    return name.startswith(_SYSTEM) and not name.startswith(_PKG + os.sep) or name.startswith("<frozen ")


def check(key):
    """Raise LibraryAnswerError when ``key`` is graded now and its caller is not library code."""
    if key not in _ACTIVE:
        return
    frame = sys._getframe(2)
    while frame is not None and _system(frame):
        frame = frame.f_back
    if frame is not None and _library(frame):
        return
    short = key.split(":")[-1]
    raise LibraryAnswerError(
        f"{short} ({key.split(':')[0]}) is the library's answer to an exercise in this notebook; "
        f"write that part yourself (numpy and other pptutor helpers are fine)")


def wrap(fn, key):
    """``fn`` behind the guard, for functions whose body does not always run (caches)."""
    def guarded(*args, **kwargs):
        check(key)
        return fn(*args, **kwargs)
    for attr in ("__name__", "__qualname__", "__doc__", "__module__"):
        setattr(guarded, attr, getattr(fn, attr, None))
    return guarded
'''

STUB_GRADING = '''"""Not available inside the grading sandbox."""
raise ImportError("pptutor.grading is not available while a notebook is being graded")
'''


def resolve_reference(ref: str) -> tuple[str, str]:
    """``(defining module, qualname)`` of a ``"module:qualname"`` reference (ValueError if absent)."""
    if not isinstance(ref, str) or ref.count(":") != 1:
        raise ValueError(f"a reference must be 'module:qualname', got {ref!r}")
    mod_name, qual = ref.split(":")
    obj = importlib.import_module(mod_name)
    owner = None
    for part in qual.split("."):
        owner, obj = obj, getattr(obj, part, None)
        if obj is None:
            raise ValueError(f"{ref}: {mod_name} has no attribute {qual}")
    if isinstance(owner, type):
        raw = inspect.getattr_static(owner, qual.split(".")[-1])
        obj = raw.fget if isinstance(raw, property) else getattr(raw, "__func__", raw)
    inner = inspect.unwrap(obj)
    module, qualname = getattr(inner, "__module__", None), getattr(inner, "__qualname__", None)
    if not (isinstance(module, str) and module.startswith("pptutor.") and isinstance(qualname, str)):
        raise ValueError(f"{ref} is not a function or method defined in pptutor")
    if module.startswith("pptutor.grading"):
        raise ValueError(f"{ref} lives in pptutor.grading, which the sandbox never sees")
    return module, qualname


def _find_def(tree: ast.Module, qualname: str) -> ast.FunctionDef | ast.AsyncFunctionDef | None:
    scope: list[ast.stmt] = tree.body
    node = None
    for part in qualname.split("."):
        node = next((n for n in scope if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef))
                     and n.name == part), None)
        if node is None:
            return None
        scope = node.body
    return node if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) else None


_PLAIN_DECORATORS = {"property", "staticmethod", "classmethod"}


def _decorator_name(d: ast.expr) -> str:
    d = d.func if isinstance(d, ast.Call) else d
    return d.attr if isinstance(d, ast.Attribute) else getattr(d, "id", "?")


def guard_source(source: str, guards: dict[str, str]) -> str:
    """``source`` of one module with a guard call added to each function in ``guards`` (qualname -> key)."""
    tree = ast.parse(source)
    lines = source.encode().split(b"\n")
    edits: list[tuple[int, int, bytes, bool]] = []    # (line index, byte column, text, new line before)
    tail: list[str] = []
    for qualname, key in guards.items():
        node = _find_def(tree, qualname)
        if node is None:
            raise ValueError(f"cannot find the definition of {qualname}")
        call = f"{GUARD_NAME}({key!r})".encode()
        if any(_decorator_name(d) not in _PLAIN_DECORATORS for d in node.decorator_list):
            if "." in qualname:
                raise ValueError(f"{qualname}: only module-level functions may carry other decorators")
            tail.append(f"{qualname} = {WRAP_NAME}({qualname}, {key!r})")
            continue
        first = node.body[0]
        is_doc = isinstance(first, ast.Expr) and isinstance(getattr(first, "value", None), ast.Constant) \
            and isinstance(first.value.value, str)
        if is_doc:
            edits.append((first.end_lineno - 1, first.end_col_offset, b"; " + call, False))
        elif first.lineno == node.lineno or not isinstance(first, (ast.If, ast.For, ast.While, ast.With,
                                                                    ast.Try, ast.FunctionDef, ast.ClassDef,
                                                                    ast.AsyncFunctionDef, ast.AsyncFor,
                                                                    ast.AsyncWith, ast.Match)):
            edits.append((first.lineno - 1, first.col_offset, call + b"; ", False))
        else:
            edits.append((first.lineno - 1, first.col_offset, call, True))
    head = f"from pptutor._graded import check as {GUARD_NAME}, wrap as {WRAP_NAME}".encode()
    futures = [n for n in tree.body if isinstance(n, ast.ImportFrom) and n.module == "__future__"]
    if futures:
        edits.append((futures[-1].end_lineno - 1, futures[-1].end_col_offset, b"; " + head, False))
    elif tree.body and isinstance(tree.body[0], ast.Expr) and isinstance(getattr(tree.body[0], "value", None),
                                                                         ast.Constant):
        doc = tree.body[0]
        edits.append((doc.end_lineno - 1, doc.end_col_offset, b"; " + head, False))
    else:
        edits.append((0, 0, head + b"; ", False))
    for line, col, text, new_line in sorted(edits, reverse=True):
        old = lines[line]
        if new_line:
            lines[line:line + 1] = [b" " * col + text, old]
        else:
            lines[line] = old[:col] + text + old[col:]
    out = b"\n".join(lines).decode()
    if tail:
        out += "\n" + "\n".join(tail) + "\n"
    ast.parse(out)                                     # the build must stay valid Python
    return out


def _sources_hash(references: dict[str, list[str]]) -> str:
    h = hashlib.sha256(_VERSION.encode() + GUARD_SOURCE.encode() + STUB_GRADING.encode())
    h.update(json.dumps(references, sort_keys=True).encode())
    h.update(Path(__file__).read_bytes())
    for path in sorted(PKG.rglob("*.py")):
        rel = path.relative_to(PKG).as_posix()
        if rel.startswith("grading/"):
            continue
        h.update(rel.encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()[:20]


def _cache_root() -> Path:
    base = Path(os.environ.get("PPTUTOR_BUILD_CACHE", Path(tempfile.gettempdir()) / f"pptutor-build-{os.getuid()}"))
    base.mkdir(mode=0o700, parents=True, exist_ok=True)
    st = base.lstat()
    if base.is_symlink() or st.st_uid != os.getuid():
        raise RuntimeError(f"{base} is not a directory owned by this user; set PPTUTOR_BUILD_CACHE")
    os.chmod(base, 0o711)
    return base


def grading_build(references: dict[str, list[str]]) -> tuple[Path, list[str]]:
    """Path of the built package directory, and the references that could not be resolved.

    ``references`` maps a grader id (what ``PPTUTOR_GRADER`` is set to) to its ``REFERENCES``.
    """
    resolved: dict[str, dict[str, str]] = {}               # module -> qualname -> key
    by_grader: dict[str, list[str]] = {}
    missing: list[str] = []
    for grader, refs in sorted(references.items()):
        keys = []
        for ref in refs:
            try:
                module, qualname = resolve_reference(ref)
            except Exception as exc:
                missing.append(f"{grader}: {exc}")
                continue
            key = f"{module}:{qualname}"
            resolved.setdefault(module, {})[qualname] = key
            keys.append(key)
        by_grader[grader] = sorted(set(keys))
    root = _cache_root()
    final = root / _sources_hash(by_grader) / "pptutor"
    if final.is_dir():
        return final, missing
    tmp = Path(tempfile.mkdtemp(prefix="build-", dir=root))
    try:
        pkg = tmp / "pptutor"
        shutil.copytree(PKG, pkg, ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "grading"))
        (pkg / "grading").mkdir()
        (pkg / "grading" / "__init__.py").write_text(STUB_GRADING)
        (pkg / "_graded.py").write_text(GUARD_SOURCE % {"by_grader": {g: tuple(k) for g, k in by_grader.items()}})
        for module, guards in resolved.items():
            rel = Path(*module.split(".")[1:])
            path = pkg / rel.with_suffix(".py")
            if not path.is_file():
                path = pkg / rel / "__init__.py"
            path.write_text(guard_source(path.read_text(), guards))
        compileall.compile_dir(str(pkg), quiet=1, workers=1)
        for p in [tmp, *tmp.rglob("*")]:
            os.chmod(p, 0o755 if p.is_dir() else 0o644)
        final.parent.mkdir(mode=0o755, exist_ok=True)
        try:
            os.rename(pkg, final)
        except OSError:
            if not final.is_dir():
                raise
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return final, missing


def references_of(modules: list[ModuleType]) -> dict[str, list[str]]:
    """``{grader id: REFERENCES}`` of grader modules (id = module name without the package)."""
    return {grader_id(m): list(getattr(m, "REFERENCES", ())) for m in modules}


def grader_id(module: ModuleType) -> str:
    """The short name a grader goes by in the sandbox (``PPTUTOR_GRADER``)."""
    return module.__name__.rsplit(".", 1)[-1]
