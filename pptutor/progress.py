"""Progress bars that stay out of stored notebook outputs.

Long loops in the library call :func:`progress`. It shows a tqdm bar on an
interactive terminal and is silent elsewhere (inside a Jupyter kernel, in CI,
under nbval), so stored notebook outputs never contain timings.
Set ``PPTUTOR_PROGRESS=1`` to force bars on, ``0`` to force them off.
"""
from __future__ import annotations

import os
import sys
from typing import Iterable, TypeVar

from tqdm import tqdm

T = TypeVar("T")


def progress_enabled() -> bool:
    """True when a progress bar should be drawn (interactive stderr, or forced)."""
    flag = os.environ.get("PPTUTOR_PROGRESS")
    if flag is not None:
        return flag not in ("", "0", "false", "False")
    try:
        return sys.stderr.isatty()
    except Exception:  # pragma: no cover
        return False


def progress(iterable: Iterable[T], **kwargs) -> Iterable[T]:
    """Wrap ``iterable`` in a tqdm bar when :func:`progress_enabled`, else return a plain iterator."""
    kwargs.setdefault("disable", not progress_enabled())
    return tqdm(iterable, **kwargs)
