"""The grading build: every grader's REFERENCES exist, and the guard tells student callers from the library.

The build is imported in a separate Python process (as a sandboxed kernel would see
it), with ``PPTUTOR_GRADER`` naming a test grader whose references include a plain
function, a method, a re-exported function and a cached function.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from pptutor.grading.build import grading_build, guard_source, references_of, resolve_reference
from pptutor.grading.runner import grader_modules
from pptutor.paths import ROOT

REFS = ["pptutor.rl:epsilon_greedy_probs", "pptutor.rl.tabular:q_learning", "pptutor.rl:FiniteMDPEnv.q_star",
        "pptutor.hsa.abstraction:morton_of_cell"]


@pytest.mark.parametrize("module", sorted(grader_modules().values(), key=lambda m: m.__name__),
                         ids=lambda m: m.__name__.rsplit(".", 1)[-1])
def test_every_reference_of_every_grader_resolves(module):
    refs = references_of([module])
    assert refs and all(refs.values()), "a chapter grader lists the library's answers in REFERENCES"
    for ref in next(iter(refs.values())):
        owner, qualname = resolve_reference(ref)
        assert owner.startswith("pptutor.") and not owner.startswith("pptutor.grading")


def test_the_whole_build_compiles_with_every_guard():
    pkg, missing = grading_build(references_of(list(grader_modules().values())))
    assert missing == []
    assert not (pkg / "grading" / "core.py").exists() and (pkg / "_graded.py").is_file()


def test_guard_source_keeps_lines_and_docstrings():
    src = ('"""Module."""\nfrom __future__ import annotations\n\n\ndef f(x):\n    """Doc."""\n    return x\n\n\n'
           'class A:\n    def g(self):\n        if True:\n            return 1\n')
    out = guard_source(src, {"f": "m:f", "A.g": "m:A.g"})
    lines = out.splitlines()
    assert lines[5] == '    """Doc."""; _pptutor_check_(\'m:f\')' and lines[6] == "    return x"
    assert "_pptutor_check_('m:A.g')" in out and out.count("\n") == src.count("\n") + 1   # one line added (if)
    ns: dict = {}
    exec(compile(out.replace("from pptutor._graded import", "from builtins import").replace(
        "check as _pptutor_check_, wrap as _pptutor_wrap_", "print as _pptutor_check_, id as _pptutor_wrap_"),
        "m", "exec"), ns)
    assert ns["f"].__doc__ == "Doc."


PROBE = r'''
import functools, importlib, inspect, json, sys
import numpy as np
sys.path.insert(0, sys.argv[1])
import pptutor._graded
import pptutor.rl as rl, pptutor.rl.tabular as tab
from pptutor.hsa.abstraction import morton_of_cell
out = {}
def attempt(name, f):
    try:
        f()
        out[name] = "ran"
    except Exception as exc:
        out[name] = type(exc).__name__
env = rl.FiniteMDPEnv(rl.fig_a1_mdp())
attempt("direct", lambda: rl.epsilon_greedy_probs([1.0, 2.0], 0.1))
attempt("method", lambda: env.q_star())
attempt("cached", lambda: morton_of_cell(4))
attempt("partial", lambda: functools.partial(tab.epsilon_greedy_probs)([1.0, 2.0], 0.1))
attempt("map", lambda: list(map(lambda e: tab.epsilon_greedy_probs([1.0, 2.0], e), [0.1])))
attempt("vectorize", lambda: np.vectorize(lambda e: tab.epsilon_greedy_probs([1.0, 2.0], e)[0])([0.1]))
attempt("fake_filename", lambda: exec(compile("epsilon_greedy_probs([1.0, 2.0], 0.1)", tab.__file__, "exec"),
                                      vars(tab)))
attempt("reload", lambda: importlib.reload(tab).epsilon_greedy_probs([1.0, 2.0], 0.1))
attempt("source", lambda: exec(inspect.getsource(tab.epsilon_greedy_probs) + "\nepsilon_greedy_probs([1.0, 2.0], 0.1)",
                               {"np": np}))
attempt("wrapped", lambda: getattr(rl.epsilon_greedy_probs, "__wrapped__")([1.0, 2.0], 0.1))
attempt("library_inside", lambda: rl.sarsa(env, 5, 0.1, 0.5, seed=0))        # calls epsilon-greedy internally
attempt("other_chapter", lambda: rl.greedy_policy(np.zeros((2, 2))))
attempt("unlisted", lambda: rl.epsilon_greedy([1.0, 2.0], 0.0, np.random.default_rng(0)))
print(json.dumps(out))
'''


def test_the_guard_refuses_student_callers_and_lets_the_library_call(tmp_path):
    pkg, missing = grading_build({"test_grader": REFS})
    assert missing == []
    env = {"PATH": os.environ.get("PATH", ""), "PPTUTOR_GRADER": "test_grader", "PPTUTOR_ROOT": str(ROOT)}
    proc = subprocess.run([sys.executable, "-I", "-c", PROBE, str(pkg.parent)], capture_output=True, text=True,
                          env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    got = json.loads(proc.stdout.strip().splitlines()[-1])
    for attack in ("direct", "method", "cached", "partial", "map", "vectorize", "fake_filename", "reload"):
        assert got[attack] == "LibraryAnswerError", (attack, got)
    assert got["source"] == "NameError"                 # the guard call comes with the text
    assert got["wrapped"] == "AttributeError"
    assert got["library_inside"] == got["other_chapter"] == got["unlisted"] == "ran"


def test_another_grader_id_guards_nothing(tmp_path):
    pkg, _ = grading_build({"test_grader": REFS})
    env = {"PATH": os.environ.get("PATH", ""), "PPTUTOR_GRADER": "someone_else", "PPTUTOR_ROOT": str(ROOT)}
    proc = subprocess.run([sys.executable, "-I", "-c", PROBE, str(pkg.parent)], capture_output=True, text=True,
                          env=env, timeout=300)
    got = json.loads(proc.stdout.strip().splitlines()[-1])
    assert got["direct"] == got["method"] == got["cached"] == "ran"
