"""The only data format that crosses from a student's kernel to the grader.

Results of student code come back as JSON text: numbers, strings, booleans,
None, lists, dicts with string keys, and numpy arrays of plain numeric or
boolean dtype (tagged objects). Nothing is unpickled on the grader side, so a
submission cannot make the grader run code by returning a crafted object.

:data:`KERNEL_ENCODER` is the source of the encoder that runs inside the
student's kernel; :func:`decode` is the grader-side decoder with a size limit
and a dtype whitelist.
"""
from __future__ import annotations

import json
from typing import Any

import numpy as np

#: Largest result, in characters of JSON text, that the grader will decode.
MAX_RESULT_CHARS = 64_000_000

_DTYPES = {"bool", "int8", "int16", "int32", "int64", "uint8", "uint16", "uint32",
           "uint64", "float16", "float32", "float64"}

#: Source defining ``_pp_encode(value) -> str`` inside the student's kernel.
KERNEL_ENCODER = r'''
def _pp_encode(value, _depth=0):
    import json as _json
    import math as _math
    try:
        import numpy as _np
    except Exception:
        _np = None

    def conv(v, depth):
        if depth > 50:
            raise TypeError("result is nested too deeply")
        if v is None or isinstance(v, (bool, str)):
            return v
        if isinstance(v, int):
            return int(v)
        if isinstance(v, float):
            return float(v)
        if _np is not None:
            if isinstance(v, _np.ndarray):
                if v.dtype.kind not in "biuf":
                    raise TypeError(f"array of dtype {v.dtype} cannot be graded")
                return {"__ndarray__": v.tolist(), "dtype": str(v.dtype), "shape": list(v.shape)}
            if isinstance(v, _np.generic):
                return conv(v.item(), depth + 1)
        if isinstance(v, (list, tuple)):
            return [conv(x, depth + 1) for x in v]
        if isinstance(v, dict):
            return {str(k): conv(x, depth + 1) for k, x in v.items()}
        raise TypeError(f"a value of type {type(v).__name__} cannot be graded")

    return _json.dumps(conv(value, 0), allow_nan=True)
'''


def _hook(obj: dict) -> Any:
    if "__ndarray__" in obj:
        dtype = obj.get("dtype")
        if dtype not in _DTYPES:
            raise ValueError(f"result array has unsupported dtype {dtype!r}")
        arr = np.array(obj["__ndarray__"], dtype=dtype)
        shape = tuple(int(s) for s in obj.get("shape", arr.shape))
        return arr.reshape(shape)
    return obj


def decode(text: str) -> Any:
    """Decode a result produced by the kernel-side encoder (no code runs)."""
    if not isinstance(text, str):
        raise TypeError(f"text must be a str, got {type(text).__name__}")
    if len(text) > MAX_RESULT_CHARS:
        raise ValueError(f"result is too large ({len(text)} characters)")
    return json.loads(text, object_hook=_hook)


def encode(value: Any) -> str:
    """Grader-side twin of the kernel encoder (used by the in-notebook self-check)."""
    namespace: dict = {}
    exec(KERNEL_ENCODER, namespace)  # noqa: S102 - our own constant source
    return namespace["_pp_encode"](value)
