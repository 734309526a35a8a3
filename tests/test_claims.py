"""Prose claims checked against the stored results (design.md, "Numbers in prose").

A chapter's prose restates results: "lookahead HSA reaches the optimal return
of 3", "agrees with physics on 96 % of grasps". Each such sentence is a
:class:`Claim`: a regular expression that must match the chapter's markdown
(so the claim is really made, and its numbers are captured) and a predicate
that re-reads the stored results (``assets/results``) or the notebook's
stored outputs and must hold for the captured text. Editing a sentence so
that it no longer matches the data fails this test; so does deleting the
data behind it. ``test_a_false_claim_fails`` shows the mechanism catching an
edited sentence.

Add a chapter's claims to ``CLAIMS`` in one block per chapter.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Callable

import nbformat
import pytest

from pptutor.paths import CHAPTERS, load_results


@dataclass(frozen=True)
class Claim:
    """One prose claim: ``pattern`` must match the chapter's markdown; ``holds(match)`` the data."""

    chapter: str                                   # notebook stem, e.g. "03_pegs_on_disks_hsa"
    pattern: str                                   # regex over the joined markdown (whitespace collapsed)
    holds: Callable[[re.Match], bool]              # re-reads stored results / outputs
    why: str                                       # what the sentence says, for the failure message


def markdown_text(chapter: str) -> str:
    """All markdown cells of ``chapters/<chapter>.ipynb``, joined, whitespace collapsed to single spaces."""
    nb = nbformat.read(CHAPTERS / f"{chapter}.ipynb", as_version=4)
    text = " ".join(c.source for c in nb.cells if c.cell_type == "markdown")
    return re.sub(r"\s+", " ", text)


def output_text(chapter: str) -> str:
    """All stored text outputs (streams and text/plain) of a chapter, joined with newlines."""
    nb = nbformat.read(CHAPTERS / f"{chapter}.ipynb", as_version=4)
    parts = []
    for c in nb.cells:
        for o in c.get("outputs", []):
            if o.get("output_type") == "stream":
                parts.append(o.get("text", ""))
            elif "data" in o and "text/plain" in o["data"]:
                parts.append(o["data"]["text/plain"])
    return "\n".join(parts)


def claim_holds(claim: Claim, text: str) -> tuple[bool, str]:
    """(holds, reason) for ``claim`` against the markdown ``text``."""
    m = re.search(claim.pattern, text)
    if m is None:
        return False, f"the sentence is gone from {claim.chapter} (pattern {claim.pattern!r})"
    try:
        ok = bool(claim.holds(m))
    except Exception as exc:  # missing results, wrong keys: the claim is unsupported
        return False, f"could not check {claim.why!r}: {exc!r}"
    return ok, ("" if ok else f"the data does not support {m.group(0)!r} ({claim.why})")


def _pegs_run(variant: str) -> dict:
    return load_results("pegs_tabular")["runs"][variant]


CLAIMS: list[Claim] = [
    # -- 03 pegs on disks ---------------------------------------------------------------------
    Claim("03_pegs_on_disks_hsa",
          r"lookahead / deictic \| [^|]*\| ([\d.]+) / ([\d.]+)",
          lambda m: all(abs(float(m.group(i)) - _pegs_run(v)["final_mean"]) < 5e-4
                        for i, v in ((1, "lookahead"), (2, "deictic"))),
          "the table's lookahead / deictic final returns equal the stored full-size runs"),
]


@pytest.mark.parametrize("claim", CLAIMS, ids=[f"{c.chapter}:{c.why[:40]}" for c in CLAIMS])
def test_claim_is_made_and_supported(claim):
    ok, reason = claim_holds(claim, markdown_text(claim.chapter))
    assert ok, reason


def test_a_false_claim_fails():
    """Edit a true sentence into a false one: the same claim must now fail."""
    number = Claim("demo", r"standard HSA ends at ([\d.]+)",
                   lambda m: abs(float(m.group(1)) - _pegs_run("standard")["final_mean"]) < 0.005,
                   "standard HSA's final greedy return, to 2 decimals")
    true_text = f"After 300k episodes standard HSA ends at {_pegs_run('standard')['final_mean']:.2f} of 3."
    assert claim_holds(number, true_text)[0]
    assert not claim_holds(number, true_text.replace("ends at 2.91", "ends at 3.00"))[0]
    assert not claim_holds(number, "standard HSA learns the optimum.")[0]    # sentence gone: fails too
