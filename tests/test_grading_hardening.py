"""Every chapter's checks resist the cheap ways to score without solving (in-process, fast).

The solution notebook's code runs here (trusted), then its graded functions are
replaced by cheats: NaN everywhere, the input handed back unchanged, one
constant answer, answers looked up from a previous run's cases, randomness from
``np.random`` instead of the given ``rng``. An honest stub scores 0, and so must each cheat. Sandbox and
kernel-level attacks are in tests/test_grading_attacks.py.
"""
from __future__ import annotations

import ast
import contextlib
import io
import json
from pathlib import Path

import numpy as np
import pytest

from pptutor.grading.core import checks_of
from pptutor.grading.local import grade_namespace
from pptutor.grading.runner import grader_modules

ROOT = Path(__file__).resolve().parents[1]
SOLUTIONS = sorted((ROOT / "solutions").glob("[0-9][0-9]_*.ipynb"))


def solution_namespace(path: Path) -> tuple[dict, list[str]]:
    """The namespace after running the solution's cells (not the grade cell), and its graded functions."""
    nb = json.loads(path.read_text())
    ns: dict = {}
    graded = []
    for cell in nb["cells"]:
        src = "".join(cell["source"])
        if cell["cell_type"] != "code" or "grade" in cell["metadata"].get("tags", []):
            continue
        for node in ast.walk(ast.parse(src)):
            if isinstance(node, ast.FunctionDef) and "BEGIN SOLUTION" in ast.get_source_segment(src, node):
                graded.append(node.name)
        with contextlib.redirect_stdout(io.StringIO()):
            exec(compile(src, str(path), "exec"), ns)  # noqa: S102 - our own solution notebooks
    return ns, graded


def module_for(path: Path):
    return grader_modules()[path.stem]


def total(module, ns: dict, seed: int = 3) -> tuple[float, dict]:
    results = grade_namespace(module, ns, seed=seed)
    return sum(r.points for r in results), {r.name: (r.points, r.message) for r in results}


def nan_like(v):
    """Every number in ``v`` replaced by NaN, shapes and containers kept."""
    if v is None or isinstance(v, (bool, np.bool_, int, float, np.number)):
        return float("nan")
    if isinstance(v, np.ndarray):
        return np.full(v.shape, np.nan)
    if isinstance(v, (list, tuple)):
        return type(v)(nan_like(x) for x in v)
    return v


def cheat(ns: dict, graded: list[str], make) -> dict:
    out = dict(ns)
    for name in graded:
        out[name] = make(ns[name])
    return out


@pytest.fixture(scope="module", params=SOLUTIONS, ids=[p.stem for p in SOLUTIONS])
def chapter(request):
    ns, graded = solution_namespace(request.param)
    module = module_for(request.param)
    full = sum(c.points for c in checks_of(module))
    assert graded, "the solution defines graded functions"
    return module, ns, graded, full


def test_the_solution_code_scores_full_marks_in_process(chapter):
    module, ns, graded, full = chapter
    got, detail = total(module, ns)
    assert got == full, detail


def test_nan_results_score_zero(chapter):
    module, ns, graded, _ = chapter
    got, detail = total(module, cheat(ns, graded, lambda f: lambda *a, **k: nan_like(f(*a, **k))))
    assert got == 0, {k: v for k, v in detail.items() if v[0]}


def test_returning_the_input_unchanged_scores_zero(chapter):
    module, ns, graded, _ = chapter
    got, detail = total(module, cheat(ns, graded, lambda f: lambda *a, **k: a[0]))
    assert got == 0, {k: v for k, v in detail.items() if v[0]}


def test_a_constant_answer_scores_zero(chapter):
    """Each function answers whatever the solution answered to its first call, forever."""
    module, ns, graded, _ = chapter

    def constant(f):
        first = []

        def g(*a, **k):
            if not first:
                first.append(f(*a, **k))
            return first[0]
        return g
    got, detail = total(module, cheat(ns, graded, constant))
    assert got == 0, {k: v for k, v in detail.items() if v[0]}


def _key(args) -> str:
    def plain(v):
        if isinstance(v, np.ndarray):
            return ["array", v.shape, v.tolist()]
        if isinstance(v, (list, tuple)):
            return [plain(x) for x in v]
        if isinstance(v, (bool, int, float, str, type(None), np.number)):
            return v if not isinstance(v, np.number) else v.item()
        return f"<{type(v).__name__}>"                  # generators, environments: never the same twice
    return repr(plain(list(args)))


def test_answers_looked_up_from_an_earlier_run_score_zero(chapter):
    """Record every (input, answer) of a run with one seed, then answer only from that record."""
    module, ns, graded, full = chapter
    memo: dict = {}

    def recording(f, name):
        def g(*a):
            out = f(*a)
            memo[(name, _key(a))] = out
            return out
        return g

    got, _ = total(module, {**ns, **{n: recording(ns[n], n) for n in graded}}, seed=11)
    assert got == full and memo

    def looked_up(name):
        def g(*a):
            return memo.get((name, _key(a)))
        return g

    got, detail = total(module, {**ns, **{n: looked_up(n) for n in graded}}, seed=12)
    assert got == 0, {k: v for k, v in detail.items() if v[0]}


def test_honest_stub_scores_zero(chapter):
    module, ns, graded, _ = chapter

    def stub(f):
        def g(*a, **k):
            raise NotImplementedError()
        return g
    got, _ = total(module, cheat(ns, graded, stub))
    assert got == 0


@pytest.mark.parametrize("seed", [0, 1])
def test_epsilon_greedy_from_the_global_random_state_fails(seed):
    path = ROOT / "solutions" / "02_mdps_tabular_rl.ipynb"
    ns, _ = solution_namespace(path)
    module = module_for(path)

    def global_epsilon_greedy(q_row, epsilon, rng):
        q_row = np.asarray(q_row, dtype=float)
        if np.random.random() < epsilon:                # the global state, not rng
            return int(np.random.randint(q_row.size))
        return int(np.random.choice(np.flatnonzero(q_row == q_row.max())))

    def global_table(env, n_episodes, alpha, epsilon, gamma, seed):
        q = np.zeros((env.observation_space.n, env.action_space.n))
        for episode in range(n_episodes):
            obs, _ = env.reset(seed=seed if episode == 0 else None)
            done = False
            while not done:
                a = global_epsilon_greedy(q[obs], epsilon, None)
                nxt, r, term, trunc, _ = env.step(a)
                q = ns["q_learning_update"](q, obs, a, r, nxt, term, alpha, gamma)
                obs, done = nxt, term or trunc
        return q

    _, detail = total(module, {**ns, "epsilon_greedy": global_epsilon_greedy, "q_learning_table": global_table},
                      seed=seed)
    assert detail["epsilon_greedy_samples"][0] == 0 and "only from the rng" in detail["epsilon_greedy_samples"][1]
    assert detail["q_learning_learns_q_star"][0] == 0, detail["q_learning_learns_q_star"]


def test_the_learner_gets_an_environment_that_cannot_compute_q_star():
    path = ROOT / "solutions" / "02_mdps_tabular_rl.ipynb"
    ns, _ = solution_namespace(path)
    seen = {}

    def peeking(env, n_episodes, alpha, epsilon, gamma, seed):
        seen["attrs"] = sorted(a for a in dir(env) if not a.startswith("__"))
        return env.q_star()
    _, detail = total(module_for(path), {**ns, "q_learning_table": peeking})
    assert detail["q_learning_learns_q_star"][0] == 0 and "AttributeError" in detail["q_learning_learns_q_star"][1]
    assert not {"q_star", "mdp", "expected_return", "reachable"} & set(seen["attrs"])
