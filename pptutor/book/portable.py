"""Check that stored notebook outputs reproduce under other CPUs' math kernels.

OpenBLAS (numpy's BLAS/LAPACK), numpy's own SIMD loops and torch's kernels
(ATen, MKL, oneDNN) all pick code paths by CPU at run time; different paths
round differently in the last bits. A stored output that prints such bits
passes here and fails on a reader's machine. This module runs strict nbval
under a *matrix* of kernel choices that this machine can execute, so the
difference shows up here first (design.md, "Portable outputs").

Each configuration is a set of environment variables:

* ``OPENBLAS_CORETYPE`` = an older core (Prescott, Nehalem, Sandybridge,
  Haswell, SkylakeX), only those whose instructions ``/proc/cpuinfo`` lists;
* ``NPY_DISABLE_CPU_FEATURES`` = the dispatch groups numpy would otherwise use
  (``numpy._core._multiarray_umath.__cpu_dispatch__`` that this CPU has);
* torch: ``ATEN_CPU_CAPABILITY=default``, ``MKL_ENABLE_INSTRUCTIONS`` and
  ``ONEDNN_MAX_CPU_ISA`` narrowed to SSE4.

``python -m pptutor portable [--ci] PATHS`` runs nbval once per configuration
(``--ci``: one combined non-default configuration, the pass ``make test``
runs); ``--list`` prints the matrix.
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from pptutor.paths import ROOT

#: OpenBLAS core types from oldest to newest with the cpuinfo flags each one needs.
OPENBLAS_CORES: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("Prescott", ("pni",)),          # cpuinfo calls SSE3 "pni"
    ("Nehalem", ("sse4_2",)),
    ("Sandybridge", ("avx",)),
    ("Haswell", ("avx2", "fma")),
    ("SkylakeX", ("avx512f", "avx512cd", "avx512bw", "avx512dq", "avx512vl")),
    ("Cooperlake", ("avx512_bf16",)),
)

#: torch narrowed to its generic kernels (ATen), SSE4.2 (MKL) and SSE4.1 (oneDNN).
TORCH_NARROW = {"ATEN_CPU_CAPABILITY": "default", "MKL_ENABLE_INSTRUCTIONS": "SSE4_2",
                "ONEDNN_MAX_CPU_ISA": "SSE41"}

NBVAL_ARGS = ["--nbval", "--nbval-sanitize-with", "tests/nbval_sanitize.cfg", "-p", "no:cacheprovider"]


def cpu_flags(cpuinfo: str | None = None) -> set[str]:
    """The instruction-set flags of the first CPU in ``/proc/cpuinfo`` (or of the text given)."""
    if cpuinfo is None:
        try:
            cpuinfo = Path("/proc/cpuinfo").read_text()
        except OSError:
            return set()
    for line in cpuinfo.splitlines():
        if line.startswith("flags"):
            return set(line.split(":", 1)[1].split())
    return set()


def supported_cores(flags: set[str]) -> list[str]:
    """OpenBLAS core types whose flags (and every older core's) are all in ``flags``."""
    out = []
    for name, need in OPENBLAS_CORES:
        if not all(f in flags for f in need):
            break
        out.append(name)
    return out


def numpy_dispatch_groups() -> list[str]:
    """numpy's run-time dispatch targets that this CPU enables (disabling them narrows numpy)."""
    from numpy._core import _multiarray_umath as mu

    return [g for g in mu.__cpu_dispatch__ if mu.__cpu_features__.get(g)]


def portability_matrix(flags: set[str] | None = None) -> list[tuple[str, dict[str, str]]]:
    """(label, environment) for every configuration ``make test-portable`` runs.

    The default kernels, each supported OpenBLAS core, and one configuration
    with numpy and torch narrowed to their baselines (on the oldest core).
    """
    cores = supported_cores(cpu_flags() if flags is None else flags)
    if len(cores) < 2:
        raise RuntimeError(f"this CPU supports too few OpenBLAS core types for a matrix: {cores}")
    matrix: list[tuple[str, dict[str, str]]] = [("default", {})]
    matrix += [(f"openblas={c}", {"OPENBLAS_CORETYPE": c}) for c in cores]
    narrow = {"OPENBLAS_CORETYPE": cores[0], **TORCH_NARROW}
    groups = numpy_dispatch_groups()
    if groups:
        narrow["NPY_DISABLE_CPU_FEATURES"] = " ".join(groups)
    matrix.append(("numpy+torch baseline", narrow))
    return matrix


def ci_configuration(flags: set[str] | None = None) -> dict[str, str]:
    """The one non-default configuration ``make test`` runs: an older core, numpy and torch narrowed."""
    cores = supported_cores(cpu_flags() if flags is None else flags)
    env = {"OPENBLAS_CORETYPE": cores[-2] if len(cores) >= 2 else cores[0], **TORCH_NARROW}
    groups = numpy_dispatch_groups()
    if groups:
        env["NPY_DISABLE_CPU_FEATURES"] = " ".join(groups)
    return env


def run_nbval(paths: list[str], env: dict[str, str], jobs: int = 2, extra: list[str] | None = None) -> int:
    """Strict nbval over ``paths`` with ``env`` added to this process's environment; pytest's exit code."""
    cmd = [sys.executable, "-m", "pytest", "-q", *NBVAL_ARGS, *(extra or []), *paths]
    if jobs > 1:
        cmd[3:3] = ["-n", str(jobs), "--dist", "loadscope"]
    return subprocess.call(cmd, cwd=ROOT, env={**os.environ, **env})


def main(paths: list[str], ci: bool = False, list_only: bool = False, jobs: int = 2) -> int:
    """Run the matrix (or the CI configuration) and print one line per configuration."""
    configs = [("ci", ci_configuration())] if ci else portability_matrix()
    if list_only:
        for label, env in configs:
            print(f"{label}: " + (" ".join(f"{k}={v!r}" for k, v in env.items()) or "(machine defaults)"))
        return 0
    failed = []
    for label, env in configs:
        print(f"== nbval under {label}: {env or 'machine defaults'}", flush=True)
        if run_nbval(paths, env, jobs=jobs) != 0:
            failed.append(label)
    print("portable: all configurations passed" if not failed else f"portable: FAILED under {', '.join(failed)}")
    return 1 if failed else 0
