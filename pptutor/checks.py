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

from typing import Any, Iterable, Sequence

import numpy as np

__all__ = [
    "as_rng", "boolean", "finite_array", "finite_float", "integer", "nonneg_int", "one_of",
    "point_cloud", "positive_float", "positive_int", "power_of_two", "probability", "seed",
    "unit_rows",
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
    if isinstance(value, (str, bytes)) or value is None:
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
