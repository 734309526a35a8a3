"""Checks for chapter 10 exercises: Eq 6.6's offset spread, the MC estimate of a place's stability,
CU's grasp probability with the nearest-point assignment (Eq 6.7) and the one-sided t-test of Sec. 6.4.2.

Expected answers are computed here, in the grader's process: sigma from the
inverse error function (and checked the other way round with erf), the MC
place estimate with :func:`pptutor.planning.shape_checks.stable_on_table`,
the CU probability from a k-d tree assignment, and the t-test with scipy's
pooled-variance test. Random cases come from the check's ``rng``; shapes for
the MC check are boxes whose centre of mass is kept clear of the support
border (no case sits on the decision boundary); hand-worked cases come with a
scaled or shuffled twin, so a looked-up answer fails; NaN fails.
"""
from __future__ import annotations

import warnings

import numpy as np
from scipy import stats
from scipy.spatial import cKDTree
from scipy.special import erf, erfinv

from pptutor.grading.core import CheckFailed, Student, check, finite_result, within
from pptutor.planning.shape_checks import stable_on_table

NOTEBOOK = "10_regrasp_under_uncertainty"

#: The library's own answers to these exercises; student code may not call them while graded.
REFERENCES = (
    "pptutor.perception.uncertainty:completion_sigma", "pptutor.perception.uncertainty:within_probability",
    "pptutor.perception.uncertainty:perturb_completion",
    "pptutor.planning.shape_checks:stable_on_table", "pptutor.planning.shape_checks:stable_at",
    "pptutor.planning.shape_checks:place_contacts",
    "pptutor.planning.uncertainty_costs:MonteCarloCost.place_probabilities",
    "pptutor.planning.uncertainty_costs:MonteCarloCost.grasp_probabilities",
    "pptutor.planning.uncertainty_costs:ContactUncertaintyCost.grasp_probabilities",
    "pptutor.planning.uncertainty_costs:ContactUncertaintyCost.pair_probabilities",
    "pptutor.planning.uncertainty_costs:ContactUncertaintyCost.point_probabilities",
    "pptutor.experiments.uncertain_regrasp:significance",
)


# --------------------------------------------------------------------------- Exercise 1
def _sigma(u, beta):
    u = np.clip(np.asarray(u, float), 1e-3, 1.0)
    with np.errstate(divide="ignore"):
        return np.where(u >= 1.0, 0.0, beta / (np.sqrt(2.0) * erfinv(u)))


@check(points=1, timeout=20)
def sigma_hand_worked(student: Student, rng: np.random.Generator) -> None:
    """offset_sigma at U-bar = 0.5 and 1 with beta = 6 mm, and the clamp at 1e-3."""
    k = float(2.0 ** rng.integers(-3, 4))
    for beta in (0.006, 0.006 * k):
        got = finite_result("offset_sigma", student.call("offset_sigma", np.array([0.5, 1.0, 0.0, 1e-4]), beta), (4,))
        want = np.array([beta / (np.sqrt(2) * 0.4769362762044699), 0.0, _sigma(1e-3, beta), _sigma(1e-3, beta)])
        if not within(np.abs(got - want) / np.maximum(want, 1e-12), 1e-9):
            raise CheckFailed(f"with beta = {beta:g} m, U-bar = [0.5, 1, 0, 1e-4] should give sigma = "
                              f"{np.round(want, 6).tolist()} m (U-bar clamped below at 1e-3, sigma 0 at U-bar 1), "
                              f"got {np.round(got, 6).tolist()}")


@check(points=1, timeout=20)
def sigma_random(student: Student, rng: np.random.Generator) -> None:
    """offset_sigma on random U-bar: P(|x| <= beta) = U-bar for x ~ N(0, sigma^2)."""
    for _ in range(4):
        beta = float(rng.uniform(0.002, 0.02))
        u = rng.uniform(0.01, 0.999, int(rng.integers(1, 30)))
        got = finite_result("offset_sigma", student.call("offset_sigma", u, beta), u.shape)
        if not within(np.abs(erf(beta / (np.sqrt(2) * got)) - u), 1e-9):
            i = int(np.argmax(np.abs(erf(beta / (np.sqrt(2) * got)) - u)))
            raise CheckFailed(f"for U-bar = {u[i]:.4f} and beta = {beta:.4f} m, sigma must make "
                              f"P(|x| <= beta) = U-bar (sigma = {_sigma(u[i], beta):.6f} m), got {got[i]:.6f}")


# --------------------------------------------------------------------------- Exercise 2
def _box(rng, extents, n=8):
    g = np.linspace(-0.5, 0.5, n)
    A, B = [m.ravel() for m in np.meshgrid(g, g)]
    faces = []
    for axis in range(3):
        o = [k for k in range(3) if k != axis]
        for sign in (-0.5, 0.5):
            p = np.zeros((len(A), 3))
            p[:, axis], p[:, o[0]], p[:, o[1]] = sign, A, B
            faces.append(p)
    return np.concatenate(faces) * extents


def _mc_case(rng):
    """Sample clouds of a box (some turned onto an edge), a place X, and the stable count by Def 2.5."""
    ext = rng.uniform(0.03, 0.08, 3)
    base = _box(rng, ext)
    X = np.eye(4)
    a = rng.uniform(-np.pi, np.pi)
    X[:3, :3] = [[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]]
    X[:3, 3] = rng.uniform(-0.2, 0.2, 3)
    samples, stable = [], 0
    for _ in range(int(rng.integers(2, 9))):
        if rng.random() < 0.5:           # upright: stable with the COM well inside
            s = base + rng.normal(scale=2e-4, size=base.shape)
        else:                            # tipped 30-60 deg about x: resting on an edge, not a face
            t = rng.uniform(np.radians(30), np.radians(60))
            R = np.array([[1, 0, 0], [0, np.cos(t), -np.sin(t)], [0, np.sin(t), np.cos(t)]])
            s = base @ R.T
        moved = s @ X[:3, :3].T + X[:3, 3]
        stable += int(stable_on_table(moved, moved.mean(0)))
        samples.append(s)
    return samples, X, stable


@check(points=1, timeout=30)
def mc_place_hand_worked(student: Student, rng: np.random.Generator) -> None:
    """Two upright samples of a box and one on its edge: (1 + 2) / (1 + 3)."""
    ext = np.array([0.04, 0.03, 0.06]) * float(rng.uniform(0.8, 1.5))
    b = _box(rng, ext)
    t = np.radians(45)
    R = np.array([[1, 0, 0], [0, np.cos(t), -np.sin(t)], [0, np.sin(t), np.cos(t)]])
    order = rng.permutation(3)
    sets = [[b, b.copy(), b @ R.T], [b, b @ R.T, b @ R.T]]
    results = student.call_many("mc_place_probability", [([s[i] for i in order], np.eye(4)) for s in sets])
    for got, want, text in zip(results, (0.75, 0.5), ("two upright box samples and one standing on an edge give "
                                                     "(1 + 2) / (1 + 3) = 0.75", "one upright box sample and two "
                                                     "standing on an edge give (1 + 1) / (1 + 3) = 0.5")):
        got = finite_result("mc_place_probability", got, ())
        if not within(abs(float(got) - want), 1e-12):
            raise CheckFailed(f"{text}, got {float(got):.4f}")


@check(points=2, timeout=40)
def mc_place_random(student: Student, rng: np.random.Generator) -> None:
    """mc_place_probability on random box samples and places."""
    for _ in range(4):
        samples, X, stable = _mc_case(rng)
        want = (1 + stable) / (1 + len(samples))
        got = finite_result("mc_place_probability", student.call("mc_place_probability", samples, X), ())
        if not within(abs(float(got) - want), 1e-12):
            raise CheckFailed(f"{len(samples)} samples of which {stable} rest stably at X should give "
                              f"{want:.4f}, got {float(got):.4f}")


# --------------------------------------------------------------------------- Exercise 3
def _cu(completed, segmented, u_seg, u_comp, pairs):
    near = cKDTree(segmented).query(completed)[1]
    q = np.asarray(u_seg)[near] * np.asarray(u_comp)
    pairs = np.asarray(pairs, int)
    return q[pairs[:, 0]] * q[pairs[:, 1]]


@check(points=1, timeout=20)
def cu_hand_worked(student: Student, rng: np.random.Generator) -> None:
    """Two completed contacts next to segmented points with U = 0.9 and 0.5, U-bar 0.8 and 0.6."""
    s = float(rng.uniform(0.5, 2.0))
    seg = np.array([[0.0, 0, 0], [0.1, 0, 0], [0.05, 0.2, 0]]) * s
    comp = np.array([[0.001, 0, 0], [0.099, 0, 0]]) * s
    cases = [([0.9, 0.5, 0.1], [0.8, 0.6]), ([0.7, 0.4, 0.1], [0.9, 0.5])]
    results = student.call_many("cu_grasp_probability", [(comp, seg, np.array(u), np.array(ub), np.array([[0, 1]]))
                                                         for u, ub in cases])
    for (u, ub), got in zip(cases, results):
        got = finite_result("cu_grasp_probability", got, (1,))
        want = u[0] * ub[0] * u[1] * ub[1]
        if not within(abs(got[0] - want), 1e-12):
            raise CheckFailed(f"contacts nearest to segmented points with U {u[0]} and {u[1]}, U-bar {ub[0]} and "
                              f"{ub[1]}: g = {u[0]} * {ub[0]} * {u[1]} * {ub[1]} = {want:.4g}, got {got[0]:.4f}")


@check(points=2, timeout=30)
def cu_random(student: Student, rng: np.random.Generator) -> None:
    """cu_grasp_probability on random clouds and contact pairs."""
    for _ in range(4):
        seg = rng.normal(size=(int(rng.integers(5, 200)), 3)) * 0.03
        comp = rng.normal(size=(int(rng.integers(5, 300)), 3)) * 0.03
        u_seg, u_comp = rng.uniform(0.3, 1.0, len(seg)), rng.uniform(0.3, 1.0, len(comp))
        pairs = rng.integers(0, len(comp), size=(int(rng.integers(1, 20)), 2))
        want = _cu(comp, seg, u_seg, u_comp, pairs)
        got = finite_result("cu_grasp_probability",
                            student.call("cu_grasp_probability", comp, seg, u_seg, u_comp, pairs), want.shape)
        if not within(np.abs(got - want), 1e-12):
            i = int(np.argmax(np.abs(got - want)))
            raise CheckFailed(f"for contact pair {pairs[i].tolist()} expected g = {want[i]:.5f}, got {got[i]:.5f} "
                              "(U of each contact from its nearest segmented point, times its U-bar, both contacts)")


# --------------------------------------------------------------------------- Exercise 4
@check(points=1, timeout=20)
def t_test_hand_worked(student: Student, rng: np.random.Generator) -> None:
    """[1, 1, 1, 0] against [0, 0, 1, 0]: t = 1.414..., one-sided p from 6 degrees of freedom."""
    a, b = np.array([1.0, 1, 1, 0]), np.array([0.0, 0, 1, 0])
    pa, pb = rng.permutation(4), rng.permutation(4)
    got = finite_result("one_sided_t_test", student.call("one_sided_t_test", a[pa], b[pb]), (2,))
    t = (0.75 - 0.25) / np.sqrt(0.25 * (1 / 4 + 1 / 4))      # pooled variance 0.25
    p = float(stats.t.sf(t, 6))
    if not within(np.abs(got - [t, p]), 1e-9):
        raise CheckFailed(f"means 0.75 and 0.25, pooled variance 0.25, 6 degrees of freedom: (t, p) = "
                          f"({t:.4f}, {p:.4f}), got ({got[0]:.4f}, {got[1]:.4f})")
    got = finite_result("one_sided_t_test", student.call("one_sided_t_test", b, a), (2,))
    if not within(np.abs(got - [-t, 1 - p]), 1e-9):
        raise CheckFailed(f"the other way round the test is one-sided: (t, p) = ({-t:.4f}, {1 - p:.4f}), "
                          f"got ({got[0]:.4f}, {got[1]:.4f})")


@check(points=2, timeout=30)
def t_test_random(student: Student, rng: np.random.Generator) -> None:
    """one_sided_t_test on random success lists of different lengths."""
    for _ in range(5):
        a = (rng.random(int(rng.integers(5, 300))) < rng.uniform(0.2, 0.9)).astype(float)
        b = (rng.random(int(rng.integers(5, 300))) < rng.uniform(0.2, 0.9)).astype(float)
        if a.std() == 0 and b.std() == 0:
            continue
        with warnings.catch_warnings():          # scipy warns when one sample is constant; the answer is still exact
            warnings.simplefilter("ignore", RuntimeWarning)
            res = stats.ttest_ind(a, b, equal_var=True, alternative="greater")
        got = finite_result("one_sided_t_test", student.call("one_sided_t_test", a, b), (2,))
        if not within(np.abs(got - [res.statistic, res.pvalue]), 1e-9):
            raise CheckFailed(f"rates {a.mean():.3f} (n={len(a)}) vs {b.mean():.3f} (n={len(b)}): expected (t, p) = "
                              f"({res.statistic:.4f}, {res.pvalue:.4g}), got ({got[0]:.4f}, {got[1]:.4g})")
