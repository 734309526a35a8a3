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


def _grasp() -> dict:
    return load_results("train_grasp_classifier")


def _accuracy(c: dict) -> float:
    return (c["tp"] + c["tn"]) / c["n"]


def _cone(name_start: str) -> dict:
    return next(c for name, c in _grasp()["cones"].items() if name.startswith(name_start))


def _threshold_trade() -> bool:
    """Precision rises and recall falls from threshold 0.5 to 0.95 on the stored test scores."""
    import numpy as np

    from pptutor.paths import results_path
    t = np.load(results_path("train_grasp_classifier_test", ".npz"))
    y, s = t["labels"], t["scores"]
    prec = [float((y & (s > th)).sum() / (s > th).sum()) for th in (0.5, 0.95)]
    rec = [float((y & (s > th)).sum() / y.sum()) for th in (0.5, 0.95)]
    return prec[1] > prec[0] and rec[1] < rec[0]


CLAIMS: list[Claim] = [
    # -- 03 pegs on disks ---------------------------------------------------------------------
    Claim("03_pegs_on_disks_hsa",
          r"lookahead / deictic \| [^|]*\| ([\d.]+) / ([\d.]+)",
          lambda m: all(abs(float(m.group(i)) - _pegs_run(v)["final_mean"]) < 5e-4
                        for i, v in ((1, "lookahead"), (2, "deictic"))),
          "the table's lookahead / deictic final returns equal the stored full-size runs"),
    # -- 05 seeing in 3D ----------------------------------------------------------------------
    Claim("05_seeing_in_3d",
          r"at least a quarter of every object's surface stays unseen",
          lambda m: int(re.search(r"unseen with both views: (\d+)% to (\d+)%",
                                  output_text("05_seeing_in_3d")).group(1)) >= 25,
          "the smallest unseen share printed by the coverage cell is at least 25 %"),
    Claim("05_seeing_in_3d",
          r"Widening the cone makes more candidates antipodal",
          lambda m: (lambda pos: all(a < b for a, b in zip(pos, pos[1:])))(
              [c["test_accept_all"]["tp"] for c in sorted(_grasp()["cones"].values(),
                                                          key=lambda c: c["half_angle_deg"])]),
          "antipodal test candidates strictly increase with the cone's half-angle"),
    Claim("05_seeing_in_3d",
          r"a network trained for any of these cones is right on about nine test candidates in ten, "
          r"far above accepting everything",
          lambda m: all(0.85 <= _accuracy(c["test_cnn"]) <= 0.95
                        and _accuracy(c["test_cnn"]) >= _accuracy(c["test_accept_all"]) + 0.3
                        for c in _grasp()["cones"].values()),
          "every per-cone network has test accuracy in [0.85, 0.95], at least 0.3 above accept-all"),
    Claim("05_seeing_in_3d",
          r"agrees about as well with the \$24\^\\circ\$ and \$40\^\\circ\$ labels as with its own, "
          r"and less with the narrowest and the widest cones",
          lambda m: (lambda own: all(abs(_accuracy(_cone(k)["detector_network"]) - own) <= 0.01 for k in ("24", "40"))
                     and all(_accuracy(_cone(k)["detector_network"]) < own - 0.01 for k in ("10", "53")))(
              _accuracy(_cone("30")["detector_network"])),
          "the 30-degree network is within 0.01 of its own-cone accuracy at 24/40 deg, > 0.01 below at 10/53 deg"),
    Claim("05_seeing_in_3d",
          r"between \$(\d+)\^\\circ\$ and \$([\d.]+)\^\\circ\$ off a contact normal",
          lambda m: abs(float(m.group(1)) - _grasp()["settings"]["label_half_angle_deg"]) < 0.05
          and abs(float(m.group(2)) - _cone("53")["half_angle_deg"]) < 0.05,
          "the band dropped by the 30-degree cone runs from its half-angle to arctan(0.5)"),
    Claim("05_seeing_in_3d",
          r"on every category a learned score picks an antipodal grasp more often than a random geometric "
          r"candidate does",
          lambda m: all(v["k"] / v["n"] > _grasp()["test_top1_random"][cat]["k"] / _grasp()["test_top1_random"][cat]["n"]
                        for cat, v in _grasp()["runs"][str(_grasp()["checkpoint_seed"])]["test_top1_cnn"].items()),
          "the stored detector's top-1 antipodal rate beats a random candidate's for bottles, mugs and blocks"),
    Claim("05_seeing_in_3d",
          r"a higher threshold buys precision with recall",
          lambda m: _threshold_trade(),
          "precision rises and recall falls from threshold 0.5 to 0.95 on the stored test scores"),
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
