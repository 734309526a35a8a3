"""Bad input, proved (issue 17): every public callable rejects a bad argument by name.

A property-based fuzz (Hypothesis) of the whole public API: the callables are
enumerated from the packages themselves (``tests/fuzz_engine.py``), so a new
function is covered without being listed; each gets one valid call from the
strategies and declared examples of ``tests/fuzz_examples.py``, then one
argument at a time is replaced by a bad value (NaN, inf, empty, wrong shape,
non-unit normal, reflection, string, None, bool for a number, float for an
int, negative, zero, huge, unknown option, non-power of two), each call in a
forked child with a time limit. A call passes only when it raises a
``ValueError``/``TypeError`` from pptutor that names the argument (or, for an
empty batch, returns an empty result). What a function accepts on purpose is
declared next to it with :func:`pptutor.checks.accepts`.

``make test`` runs a seeded sample (``SAMPLE_CALLABLES`` callables per package
outside the ``SLOW`` list of ``fuzz_examples``, ``SAMPLE_MUTATIONS`` mutations
each); ``make test-fuzz`` runs every mutation
(``PPTUTOR_FUZZ=full``), writes ``build/fuzz/*.json`` and prints the outcome
table. ``PPTUTOR_FUZZ_SEED`` changes the sample.

:data:`KNOWN_FAILURES` lists the callables that still fail, with the reason;
the list may only shrink: in the full run a listed callable that passes fails
the test until it is removed.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import fuzz_engine as fe  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
MODE = os.environ.get("PPTUTOR_FUZZ", "sample")
SEED = int(os.environ.get("PPTUTOR_FUZZ_SEED", "0"))
OUT = ROOT / "build" / "fuzz"
WORKER_TIMEOUT = {"sample": 900, "full": 3600}

#: callable -> why it still fails (bad input not yet rejected by name); emptied as modules are fixed
KNOWN_FAILURES: dict[str, str] = {}

#: callables without a valid call in the suite yet -> why
KNOWN_UNCOVERED: dict[str, str] = {}


def _packages() -> list[str]:
    return list(fe.PACKAGES)


def _describe(rows: list[dict]) -> str:
    lines = []
    for r in rows[:40]:
        what = f"{r.get('type', '')}: {r.get('message', '')}" if r.get("type") else r.get("message", "")
        lines.append(f"  {r['callable']}({r['param']}={r['mutation']}) -> {r['outcome']} {what[:140]}")
    if len(rows) > 40:
        lines.append(f"  ... and {len(rows) - 40} more")
    return "\n".join(lines)


@pytest.mark.parametrize("package", _packages())
def test_public_api_rejects_bad_input_by_name(package, tmp_path):
    modules = [m for m in fe.public_modules((package,))]
    folder = OUT if MODE == "full" else tmp_path
    folder.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONHASHSEED="0", TQDM_DISABLE="1")
    proc = subprocess.run(fe.worker_command(modules, MODE, SEED, folder), env=env, capture_output=True,
                          text=True, timeout=WORKER_TIMEOUT.get(MODE, 3600), cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-3000:]
    rows: list[dict] = []
    for m in modules:
        data = json.loads((folder / f"{m}.json").read_text())
        assert data["done"], f"worker for {m} did not finish"
        rows += data["records"]

    uncovered = [r for r in rows if r["outcome"] == "uncovered" and r["callable"] not in KNOWN_UNCOVERED]
    assert not uncovered, "public callables without a working valid call (add a strategy or an example " \
                          "to tests/fuzz_examples.py):\n" + _describe(uncovered)

    bad = [r for r in rows if r["outcome"] not in fe.PASSING | {"valid", "declared", "skipped", "uncovered"}]
    new = [r for r in bad if r["callable"] not in KNOWN_FAILURES]
    assert not new, "bad input not rejected by name:\n" + _describe(new)

    if MODE == "full":
        failing = {r["callable"] for r in bad}
        fixed = sorted(c for c in KNOWN_FAILURES if c.startswith(f"pptutor.{package}") and c not in failing
                       and any(r["callable"] == c for r in rows))
        assert not fixed, f"remove from KNOWN_FAILURES, these pass now: {fixed}"
        now_covered = sorted(c for c in KNOWN_UNCOVERED if c.startswith(f"pptutor.{package}")
                             and any(r["callable"] == c and r["outcome"] == "valid" for r in rows))
        assert not now_covered, f"remove from KNOWN_UNCOVERED, these have a valid call now: {now_covered}"


def test_declarations_name_real_parameters_and_classes():
    """Every ``@accepts`` declaration names a parameter of its callable and a known bad-value class."""
    import inspect
    problems = []
    for m in fe.public_modules():
        for qualname, obj in fe.public_callables(m):
            for (param, kind), reason in fe.declared(obj).items():
                params = inspect.signature(obj).parameters
                if param not in params or kind not in fe.CLASSES or not reason.strip():
                    problems.append(f"{qualname}: {param}={kind} ({reason!r})")
    assert not problems, problems


def test_known_lists_name_existing_callables():
    """The known-failure and uncovered lists and the examples name callables that exist."""
    sys.path.insert(0, str(ROOT / "tests"))
    import fuzz_examples as ex
    existing = {q for m in fe.public_modules() for q, _ in fe.public_callables(m)}
    stale = sorted((set(KNOWN_FAILURES) | set(KNOWN_UNCOVERED) | set(ex.EXAMPLES) | set(ex.SKIP)
                    | set(ex.SLOW)) - existing)
    assert not stale, f"entries for callables that no longer exist (renamed or moved?): {stale}"
