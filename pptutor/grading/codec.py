"""The data formats that cross between the grader and a student's kernel.

Grader to kernel (:func:`encode_args`): JSON text of plain data -- numbers,
strings, booleans, None, lists, tuples, dicts with string keys, numpy arrays
of numeric or boolean dtype -- plus :class:`~pptutor.grading.core.Code`
expressions and stand-ins (:mod:`pptutor.grading.standins`). Nothing else can
be sent, so a check cannot hand the student an object that computes the answer.

Kernel to grader (:func:`decode`): JSON text made by
:func:`pptutor.grading._kernel_side.encode_result`, decoded as data with a
size limit and a dtype whitelist. Nothing is unpickled and no code runs on the
grader's side, so a submission cannot make the grader run code by returning a
crafted object.
"""
from __future__ import annotations

import json
from typing import Any

import numpy as np

from pptutor.grading._kernel_side import encode_result

#: Largest result, in characters of JSON text, that the grader will decode.
MAX_RESULT_CHARS = 4_000_000
#: Deepest nesting of lists and dicts accepted in either direction.
MAX_DEPTH = 50

_DTYPES = {"bool", "int8", "int16", "int32", "int64", "uint8", "uint16", "uint32",
           "uint64", "float16", "float32", "float64"}


def _hook(obj: dict) -> Any:
    if "__ndarray__" in obj:
        dtype = obj.get("dtype")
        if dtype not in _DTYPES:
            raise ValueError(f"result array has unsupported dtype {dtype!r}")
        arr = np.array(obj["__ndarray__"], dtype=dtype)
        shape = obj.get("shape", list(arr.shape))
        if not isinstance(shape, list) or not all(isinstance(s, int) and s >= 0 for s in shape):
            raise ValueError("result array has a malformed shape")
        return arr.reshape(tuple(shape))
    return obj


def decode(text: str) -> Any:
    """Decode a result produced by the kernel-side encoder (no code runs)."""
    if not isinstance(text, str):
        raise TypeError(f"text must be a str, got {type(text).__name__}")
    if len(text) > MAX_RESULT_CHARS:
        raise ValueError(f"result is too large ({len(text)} characters)")
    try:
        return json.loads(text, object_hook=_hook)
    except RecursionError:
        raise ValueError("result is nested too deeply") from None


def encode(value: Any) -> str:
    """The kernel-side encoding of ``value`` (used by the in-notebook self-check)."""
    return encode_result(value)


def _plain(v: Any, depth: int) -> Any:
    from pptutor.grading.core import Code
    from pptutor.grading.standins import StandIn

    if depth > MAX_DEPTH:
        raise TypeError("argument is nested too deeply")
    if v is None or isinstance(v, (bool, str)):
        return v
    if isinstance(v, (int, np.integer)) and not isinstance(v, np.bool_):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v)
    if isinstance(v, np.bool_):
        return bool(v)
    if isinstance(v, np.ndarray):
        if v.dtype.kind not in "biuf":
            raise TypeError(f"array arguments must be numeric or boolean, got dtype {v.dtype}")
        return {"__ndarray__": v.tolist(), "dtype": str(v.dtype), "shape": list(v.shape)}
    if isinstance(v, Code):
        return {"__code__": v.expr}
    if isinstance(v, StandIn):
        return {"__standin__": v.kind, "data": _plain(v.data, depth + 1)}
    if isinstance(v, tuple):
        return {"__tuple__": [_plain(x, depth + 1) for x in v]}
    if isinstance(v, list):
        return [_plain(x, depth + 1) for x in v]
    if isinstance(v, dict):
        if not all(isinstance(k, str) for k in v):
            raise TypeError("dict arguments must have str keys")
        if any(k.startswith("__") and k.endswith("__") for k in v):
            raise TypeError("dict argument keys may not look like __tags__")
        return {k: _plain(x, depth + 1) for k, x in v.items()}
    raise TypeError(f"checks pass plain data, Code or stand-ins to student code, not "
                    f"{type(v).__module__}.{type(v).__name__} (see CONTRIBUTING.md, Graders)")


def encode_args(name: str, calls: list[tuple[tuple, dict]], attrs: tuple[str, ...] | None = None) -> str:
    """JSON text of a request: call ``name`` once per (args, kwargs) in ``calls``."""
    body = {"name": name, "attrs": None if attrs is None else [str(a) for a in attrs],
            "calls": [[[_plain(a, 0) for a in args], {str(k): _plain(v, 0) for k, v in kwargs.items()}]
                      for args, kwargs in calls]}
    return json.dumps(body, allow_nan=True)
