"""Argument checks: the one home for validating what a caller passes in.

Every public function of the library rejects bad input at its boundary with a
``ValueError`` or ``TypeError`` that names the argument, says what was
expected and what came (design.md, "Conventions"). The checks live here so an
algorithm reads first in its own module::

    from pptutor.checks import finite_array, positive_int, unit_rows

    def is_antipodal(p1, n1, p2, n2, half_angle):
        p1 = finite_array("p1", p1, (..., 3))
        ...

Each check returns the value converted to the type the algorithm wants
(a Python ``int``/``float``, a float64 array, a ``numpy.random.Generator``),
so the call site is one line. ``bool`` is never accepted where a number is
meant (``True`` is an ``int`` to Python, not to a reader).
"""
from __future__ import annotations

from os import PathLike
from pathlib import Path
from typing import Any, Iterable, Sequence

import numpy as np

__all__ = [
    "accepts", "as_rng", "axes", "bool_array", "boolean", "check_fields", "finite_array", "finite_float",
    "float32_array", "function", "generator", "instance", "int_array", "integer", "mapping", "nonneg_int", "one_of",
    "path", "point_cloud", "positive_float", "positive_int", "power_of_two", "probability", "same_rows", "seed",
    "seed_list", "sequence", "tensor", "text", "unit_rows",
]

_INT_TYPES = (int, np.integer)
_REAL_TYPES = (int, float, np.integer, np.floating)


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _is_int(value: Any) -> bool:
    return isinstance(value, _INT_TYPES) and not isinstance(value, (bool, np.bool_))


def integer(name: str, value: Any, low: int | None = None, high: int | None = None) -> int:
    """``value`` as a Python int in ``[low, high]`` (either bound may be None); bools rejected."""
    if not _is_int(value):
        raise TypeError(f"{name} must be an int, got {type(value).__name__} {_show(value)}")
    v = int(value)
    if (low is not None and v < low) or (high is not None and v > high):
        lo = "-inf" if low is None else low
        hi = "inf" if high is None else high
        raise ValueError(f"{name} must be an int in [{lo}, {hi}], got {v}")
    return v


def positive_int(name: str, value: Any, maximum: int | None = None) -> int:
    """``value`` as an int >= 1 (and <= ``maximum`` when given, to bound the work it causes)."""
    return integer(name, value, 1, maximum)


def nonneg_int(name: str, value: Any, maximum: int | None = None) -> int:
    """``value`` as an int >= 0 (and <= ``maximum`` when given)."""
    return integer(name, value, 0, maximum)


def seed(name: str, value: Any) -> int:
    """A non-negative int seed."""
    return integer(name, value, 0, None)


def seed_list(name: str, value: Any, min_len: int = 1) -> list[int]:
    """``value`` (a sequence or range of non-negative ints) as a list of at least ``min_len`` seeds."""
    items = sequence(name, value, min_len)
    return [integer(f"{name}[{i}]", s, 0) for i, s in enumerate(items)]


def power_of_two(name: str, value: Any, maximum: int | None = None) -> int:
    """``value`` as an int that is a power of two (1, 2, 4, ...), at most ``maximum``."""
    v = positive_int(name, value, maximum)
    if v & (v - 1):
        raise ValueError(f"{name} must be a power of 2, got {v}")
    return v


def finite_float(name: str, value: Any, low: float | None = None, high: float | None = None,
                 *, open_low: bool = False, open_high: bool = False) -> float:
    """``value`` as a finite float in the interval given by ``low``/``high`` (closed unless ``open_*``)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, _REAL_TYPES):
        raise TypeError(f"{name} must be a real number, got {type(value).__name__} {_show(value)}")
    v = float(value)
    if not np.isfinite(v):
        raise ValueError(f"{name} must be finite, got {v}")
    bad_low = low is not None and (v <= low if open_low else v < low)
    bad_high = high is not None and (v >= high if open_high else v > high)
    if bad_low or bad_high:
        lb = "(" if open_low else "["
        rb = ")" if open_high else "]"
        lo = "-inf" if low is None else f"{low:g}"
        hi = "inf" if high is None else f"{high:g}"
        raise ValueError(f"{name} must lie in {lb}{lo}, {hi}{rb}, got {v:g}")
    return v


def positive_float(name: str, value: Any, maximum: float | None = None) -> float:
    """``value`` as a finite float > 0 (and <= ``maximum`` when given)."""
    return finite_float(name, value, 0.0, maximum, open_low=True)


def probability(name: str, value: Any) -> float:
    """``value`` as a float in [0, 1]."""
    return finite_float(name, value, 0.0, 1.0)


def boolean(name: str, value: Any) -> bool:
    """``value`` as a bool; only ``True``/``False`` (or numpy bools) are accepted."""
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be True or False, got {type(value).__name__} {_show(value)}")
    return bool(value)


def one_of(name: str, value: Any, options: Iterable[Any]) -> Any:
    """``value`` when it is one of ``options`` (compared with ==), else a ValueError listing them."""
    opts = list(options)
    try:
        ok = any(value == o and type(value) is type(o) for o in opts)
    except Exception:
        ok = False
    if not ok:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, opts))}; got {_show(value)}")
    return value


def _shape_matches(shape: tuple[int, ...], pattern: Sequence[Any]) -> bool:
    pat = list(pattern)
    if Ellipsis in pat:
        i = pat.index(Ellipsis)
        head, tail = pat[:i], pat[i + 1:]
        if len(shape) < len(head) + len(tail):
            return False
        shape = tuple(shape[:len(head)]) + (tuple(shape[len(shape) - len(tail):]) if tail else ())
        pat = head + tail
    if len(shape) != len(pat):
        return False
    return all(p is None or p == s for p, s in zip(pat, shape))


def _pattern_text(pattern: Sequence[Any]) -> str:
    parts = ["..." if p is Ellipsis else ("N" if p is None else str(p)) for p in pattern]
    return "(" + ", ".join(parts) + ("," if len(parts) == 1 else "") + ")"


def finite_array(name: str, value: Any, shape: Sequence[Any] | None = None, *,
                 min_rows: int = 0) -> np.ndarray:
    """``value`` as a finite float64 array.

    ``shape`` is a pattern: ints must match, ``None`` matches any length and
    one ``...`` matches any number of leading (or middle) dimensions, e.g.
    ``(None, 3)`` for an (N, 3) cloud, ``(..., 3)`` for a batch of points,
    ``(4, 4)`` for a pose. ``min_rows`` asks for at least that many rows
    (the first dimension).
    """
    if isinstance(value, (str, bytes, bool, np.bool_)) or value is None or \
            (isinstance(value, np.ndarray) and value.dtype.kind not in "iuf"):
        raise TypeError(f"{name} must be an array of numbers, got {type(value).__name__} {_show(value)}")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be an array of numbers, got {_show(value)}") from None
    if shape is not None and not _shape_matches(arr.shape, shape):
        raise ValueError(f"{name} must have shape {_pattern_text(shape)}, got {arr.shape}")
    if min_rows and (arr.ndim == 0 or arr.shape[0] < min_rows):
        raise ValueError(f"{name} needs at least {min_rows} rows, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite (no NaN or inf); {int(np.sum(~np.isfinite(arr)))} "
                         f"of {arr.size} entries are not")
    return arr


def point_cloud(name: str, value: Any, min_points: int = 1) -> np.ndarray:
    """``value`` as a finite (N, 3) float64 array with N >= ``min_points`` (metres)."""
    return finite_array(name, value, (None, 3), min_rows=min_points)


def unit_rows(name: str, value: Any, atol: float = 1e-6, shape: Sequence[Any] = (..., None)) -> np.ndarray:
    """``value`` as a finite array whose last-axis rows have unit length within ``atol``."""
    arr = finite_array(name, value, shape)
    if arr.ndim == 0:
        raise ValueError(f"{name} must be an array of unit vectors, got a scalar")
    norms = np.linalg.norm(arr, axis=-1)
    if not np.all(np.abs(norms - 1.0) <= atol):
        worst = float(norms.flat[np.argmax(np.abs(norms - 1.0))]) if norms.size else 1.0
        raise ValueError(f"{name} must hold unit vectors (length 1 within {atol:g}); one has length {worst:.6g}")
    return arr


def int_array(name: str, value: Any, shape: Sequence[Any] | None = None, low: int | None = None,
              high: int | None = None) -> np.ndarray:
    """``value`` as an int64 array (indices, labels, codes) with entries in ``[low, high]``.

    Floats are accepted only when they hold whole numbers; bools and strings are refused.
    ``shape`` is a pattern as in :func:`finite_array`.
    """
    if isinstance(value, (str, bytes)) or value is None:
        raise TypeError(f"{name} must be an array of ints, got {type(value).__name__} {_show(value)}")
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be an array of ints, got {_show(value)}") from None
    if arr.dtype.kind == "f" and arr.size and np.all(np.isfinite(arr)) and np.all(arr == np.round(arr)):
        arr = arr.astype(np.int64)
    elif arr.dtype.kind not in "iu" and not (arr.size == 0 and arr.dtype.kind == "f"):
        raise TypeError(f"{name} must be an array of ints, got dtype {arr.dtype} {_show(value)}")
    arr = arr.astype(np.int64, copy=False)
    if shape is not None and not _shape_matches(arr.shape, shape):
        raise ValueError(f"{name} must have shape {_pattern_text(shape)}, got {arr.shape}")
    if arr.size and ((low is not None and arr.min() < low) or (high is not None and arr.max() > high)):
        lo = "-inf" if low is None else low
        hi = "inf" if high is None else high
        raise ValueError(f"{name} must hold ints in [{lo}, {hi}], got values from {arr.min()} to {arr.max()}")
    return arr


def bool_array(name: str, value: Any, shape: Sequence[Any] | None = None) -> np.ndarray:
    """``value`` as a bool array (masks, labels); 0/1 ints are accepted, other numbers refused."""
    if isinstance(value, (str, bytes)) or value is None:
        raise TypeError(f"{name} must be an array of bools, got {type(value).__name__} {_show(value)}")
    arr = np.asarray(value)
    if arr.dtype.kind != "b":
        if arr.dtype.kind not in "iuf" or (arr.size and not np.all((arr == 0) | (arr == 1))):
            raise TypeError(f"{name} must be an array of bools (or 0/1), got {_show(value)}")
        arr = arr.astype(bool)
    if shape is not None and not _shape_matches(arr.shape, shape):
        raise ValueError(f"{name} must have shape {_pattern_text(shape)}, got {arr.shape}")
    return arr


def text(name: str, value: Any) -> str:
    """``value`` as a str (a label or a name, any text)."""
    if not isinstance(value, str):
        raise TypeError(f"{name} must be a str, got {type(value).__name__} {_show(value)}")
    return value


def instance(name: str, value: Any, types: type | tuple[type, ...], what: str | None = None) -> Any:
    """``value`` when it is an instance of ``types``, else a TypeError naming the argument."""
    if not isinstance(value, types):
        want = what or " or ".join(t.__name__ for t in (types if isinstance(types, tuple) else (types,)))
        raise TypeError(f"{name} must be a {want}, got {type(value).__name__} {_show(value)}")
    return value


def function(name: str, value: Any) -> Any:
    """``value`` when it is callable (a function, a class, an object with ``__call__``)."""
    if not callable(value):
        raise TypeError(f"{name} must be callable, got {type(value).__name__} {_show(value)}")
    return value


def sequence(name: str, value: Any, min_len: int = 0, of: type | tuple[type, ...] | None = None) -> list:
    """``value`` (a list, tuple or other iterable, not a str) as a list of at least ``min_len`` items,
    each an instance of ``of`` when given."""
    if isinstance(value, (str, bytes, dict)) or value is None or not hasattr(value, "__iter__"):
        raise TypeError(f"{name} must be a sequence, got {type(value).__name__} {_show(value)}")
    items = list(value)
    if len(items) < min_len:
        raise ValueError(f"{name} needs at least {min_len} items, got {len(items)}")
    if of is not None:
        for i, item in enumerate(items):
            instance(f"{name}[{i}]", item, of)
    return items


_FIELD_CHECKS: dict[type, list] = {}


def _field_checker(cls: type, field) -> Any:
    """A function (name, value) -> None for one dataclass field, from its annotation; None to skip."""
    import math
    import sys
    ann = field.type
    if not isinstance(ann, str):
        ann = "np.ndarray" if ann is np.ndarray else (ann.__name__ if isinstance(ann, type) else str(ann))
        ann = ann.replace("numpy.ndarray", "np.ndarray")
    alts = [a.strip() for a in ann.split("|")]
    optional = "None" in alts
    alts = [a for a in alts if a != "None"]
    if len(alts) != 1:
        return None
    a = alts[0]
    nan_ok = isinstance(field.default, float) and math.isnan(field.default)
    if a == "float":
        def base(name, value):
            if not (nan_ok and isinstance(value, (float, np.floating)) and np.isnan(value)):
                finite_float(name, value)
    elif a == "int":
        base = integer
    elif a == "bool":
        base = boolean
    elif a == "str":
        base = text
    elif a in ("np.ndarray", "numpy.ndarray"):
        base = finite_array
    elif a == "dict" or a.startswith("dict["):
        def base(name, value):
            instance(name, value, dict)
    elif a == "list" or a.startswith("list["):
        def base(name, value):
            instance(name, value, list)
    elif a == "tuple" or a.startswith("tuple["):
        inner = [k.strip() for k in a[6:-1].split(",")] if a.startswith("tuple[") else []
        item = {"float": finite_float, "int": integer, "str": text}.get(inner[0] if inner else "")
        size = None if not inner or inner[-1] == "..." else len(inner)

        def base(name, value):
            instance(name, value, tuple)
            if size is not None and len(value) != size:
                raise ValueError(f"{name} must be a tuple of {size} items, got {len(value)}")
            if item is not None:
                for i, v in enumerate(value):
                    item(f"{name}[{i}]", v)
    elif "[" not in a:
        parts = a.split(".")
        target = vars(sys.modules[cls.__module__]).get(parts[0]) if cls.__module__ in sys.modules else None
        for part in parts[1:]:
            target = getattr(target, part, None)
        if not isinstance(target, type) or getattr(target, "_is_protocol", False):
            return None

        def base(name, value):
            instance(name, value, target)
    else:
        return None
    if not optional:
        return base

    def maybe(name, value):
        if value is not None:
            base(name, value)
    return maybe


def check_fields(obj: Any, skip: Iterable[str] = (), **shapes: Sequence[Any]) -> None:
    """Check every field of the dataclass instance ``obj`` against its annotation (``__post_init__``).

    ``float`` fields must be finite (NaN is allowed when the field's default is
    NaN: "not measured"), ``int`` fields ints (bools refused), ``bool`` fields
    bools, ``str`` fields str, ``np.ndarray`` fields finite arrays (with the
    shape pattern in ``shapes``, e.g. ``points=(None, 3)``), ``tuple[...]``,
    ``list``, ``dict`` and class-typed fields instances of that type; ``X | None``
    also accepts None. Fields named in ``skip`` are left to the caller.
    Values are checked, not converted. Errors name the field.
    """
    import dataclasses
    cls = type(obj)
    if not dataclasses.is_dataclass(cls):
        raise TypeError(f"obj must be a dataclass instance, got {cls.__name__} {_show(obj)}")
    checks = _FIELD_CHECKS.get(cls)
    if checks is None:
        checks = [(f.name, _field_checker(cls, f)) for f in dataclasses.fields(cls) if f.init]
        checks = [(n, c) for n, c in checks if c is not None]
        _FIELD_CHECKS[cls] = checks
    for name, check in checks:
        if name in skip:
            continue
        value = getattr(obj, name)
        if name in shapes and value is not None:
            finite_array(name, value, shapes[name])
        else:
            check(name, value)


def accepts(reason: str, **classes: str):
    """Declare bad-value classes a callable accepts on purpose, with the reason (read by the API fuzz).

    ``@accepts("NaN marks a pixel without a depth reading", depth="nan")``: the
    fuzz in ``tests/test_api_fuzz.py`` then skips those mutations of that
    parameter. Class names (comma separated) are those of
    ``tests/fuzz_engine.CLASSES``: nan, inf, empty, shape, unit, pose, str,
    none, bool, float, int, negative, zero, huge, option, pow2, element, range.
    The function itself is returned unchanged (no wrapper, no cost per call).
    """
    def mark(obj):
        table = dict(obj.__dict__.get("__accepts__", {}))
        for param, kinds in classes.items():
            for kind in kinds.split(","):
                table[(param, kind.strip())] = reason
        obj.__accepts__ = table
        return obj
    return mark


def axes(name: str, value: Any) -> Any:
    """``value`` when it is a matplotlib ``Axes`` (2-D or 3-D) to draw on."""
    from matplotlib.axes import Axes
    return instance(name, value, Axes, "matplotlib Axes")


accepts("an isinstance check: what a float holds is the caller's next check", value="nan,inf")(instance)
for _check in (integer, nonneg_int, positive_int, seed):
    accepts("no upper bound unless the caller gives one (maximum=, high=)", value="huge")(_check)
accepts("a sequence of any items (the caller checks them, or passes of=)", value="float,shape")(sequence)
accepts("any text (a label or a name)", value="option")(text)


def generator(name: str, value: Any) -> np.random.Generator:
    """``value`` when it is a ``numpy.random.Generator``; a seed is refused (a fresh generator per
    call would repeat its draws), as is the legacy ``RandomState``."""
    if not isinstance(value, np.random.Generator):
        raise TypeError(f"{name} must be a numpy.random.Generator, got {type(value).__name__} {_show(value)}")
    return value


def as_rng(name: str, value: Any) -> np.random.Generator:
    """A ``numpy.random.Generator`` from a Generator or a non-negative int seed.

    Anything else (``None``, the legacy ``RandomState``, a float) is refused,
    so that no function falls back to hidden global random state.
    """
    if isinstance(value, np.random.Generator):
        return value
    if _is_int(value) and int(value) >= 0:
        return np.random.default_rng(int(value))
    raise TypeError(f"{name} must be a numpy.random.Generator or a non-negative int seed, "
                    f"got {type(value).__name__} {_show(value)}")


@accepts("any string names a path; whether it exists is the caller's question", value="option")
def path(name: str, value: Any) -> Path:
    """``value`` (a str or an os.PathLike) as a Path."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (str, PathLike)):
        raise TypeError(f"{name} must be a path (str or os.PathLike), got {type(value).__name__} {_show(value)}")
    return Path(value)


def mapping(name: str, value: Any) -> dict:
    """``value`` when it is a dict with str keys."""
    if not isinstance(value, dict):
        raise TypeError(f"{name} must be a dict, got {type(value).__name__} {_show(value)}")
    for k in value:
        if not isinstance(k, str):
            raise TypeError(f"{name} keys must be str, got {type(k).__name__} {_show(k)}")
    return value


@accepts("only the row count is checked here; values and the other dimensions are the caller's checks",
         value="nan,inf,shape")
def same_rows(name: str, value: np.ndarray, n: int, of: str) -> np.ndarray:
    """``value`` (an array) when its first dimension is ``n``: one row per row of the argument ``of``."""
    if not isinstance(value, np.ndarray):
        raise TypeError(f"{name} must be a numpy array, got {type(value).__name__} {_show(value)}")
    if value.ndim == 0 or value.shape[0] != n:
        raise ValueError(f"{name} must have one row per row of {of} ({n}), got shape {value.shape}")
    return value


def tensor(name: str, value: Any, shape: Sequence[int | None], finite: bool = True):
    """``value`` when it is a floating-point torch tensor of ``len(shape)`` dimensions whose sizes match
    ``shape`` (``None`` matches any size); with ``finite``, no NaN or inf entries. (torch is imported only
    here, so the checks cost nothing to modules that never use it.)"""
    import torch

    if not isinstance(value, torch.Tensor):
        raise TypeError(f"{name} must be a torch.Tensor, got {type(value).__name__} {_show(value)}")
    if not value.is_floating_point():
        raise TypeError(f"{name} must be a floating-point tensor, got dtype {value.dtype}")
    if value.dim() != len(shape) or any(p is not None and p != s for p, s in zip(shape, value.shape)):
        want = "(" + ", ".join("N" if p is None else str(p) for p in shape) + ")"
        raise ValueError(f"{name} must have shape {want}, got {tuple(value.shape)}")
    if finite and value.numel() and not bool(torch.isfinite(value).all()):
        raise ValueError(f"{name} must be finite (no NaN or inf)")
    return value


def float32_array(name: str, value: Any, shape: Sequence[Any]) -> np.ndarray:
    """``value`` as a finite float32 array of ``shape`` (None: any size), made without a float64 copy
    (descriptor stacks and training sets run to hundreds of MB)."""
    if isinstance(value, (str, bytes, bool, np.bool_)) or value is None:
        raise TypeError(f"{name} must be a float array, got {type(value).__name__} {_show(value)}")
    try:
        arr = np.asarray(value, dtype=np.float32)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a float array, got {type(value).__name__} {_show(value)}") from None
    if not _shape_matches(arr.shape, shape):
        raise ValueError(f"{name} must have shape {_pattern_text(shape)}, got {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} must be finite (no NaN or inf)")
    return arr
