"""The argument-check module and the path module: hand-worked accept/reject cases."""
from __future__ import annotations

import numpy as np
import pytest

from pptutor import checks as c
from pptutor import paths


@pytest.mark.parametrize("value", [True, np.bool_(False), 1.0, "3", None])
def test_integer_checks_reject_non_ints_by_name(value):
    with pytest.raises(TypeError, match="^count must be an int"):
        c.positive_int("count", value)


def test_integer_ranges_and_powers_of_two():
    assert c.positive_int("n", np.int64(3)) == 3 and type(c.positive_int("n", np.int64(3))) is int
    assert c.nonneg_int("n", 0) == 0
    with pytest.raises(ValueError, match=r"n must be an int in \[1, 10\], got 11"):
        c.positive_int("n", 11, maximum=10)
    with pytest.raises(ValueError, match="n must be an int in"):
        c.nonneg_int("n", -1)
    assert [c.power_of_two("m", v) for v in (1, 2, 4, 1024)] == [1, 2, 4, 1024]
    for v in (3, 6, 12):
        with pytest.raises(ValueError, match="m must be a power of 2"):
            c.power_of_two("m", v)


def test_float_checks():
    assert c.finite_float("x", np.float32(0.5)) == 0.5
    assert c.probability("p", 1) == 1.0
    for bad in (float("nan"), float("inf"), -float("inf")):
        with pytest.raises(ValueError, match="x must be finite"):
            c.finite_float("x", bad)
    with pytest.raises(TypeError, match="x must be a real number"):
        c.finite_float("x", True)
    with pytest.raises(ValueError, match=r"alpha must lie in \(0, inf\]"):
        c.positive_float("alpha", 0.0)
    with pytest.raises(ValueError, match=r"eps must lie in \[0, 1\]"):
        c.probability("eps", 1.5)


def test_array_shape_patterns():
    assert c.finite_array("p", [[0, 0, 0], [1, 2, 3]], (None, 3)).dtype == np.float64
    assert c.finite_array("p", np.zeros((2, 4, 3)), (..., 3)).shape == (2, 4, 3)
    assert c.finite_array("T", np.eye(4), (4, 4)).shape == (4, 4)
    with pytest.raises(ValueError, match=r"p must have shape \(N, 3\), got \(3,\)"):
        c.finite_array("p", [0, 0, 0], (None, 3))
    with pytest.raises(ValueError, match="2 of 6 entries are not"):
        c.finite_array("p", [[np.nan, 0, 0], [0, np.inf, 0]], (None, 3))
    with pytest.raises(TypeError, match="p must be an array of numbers"):
        c.finite_array("p", "abc")
    with pytest.raises(ValueError, match="cloud needs at least 3 rows"):
        c.point_cloud("cloud", np.zeros((2, 3)), min_points=3)


def test_unit_rows():
    n = np.array([[1.0, 0, 0], [0, 0.6, 0.8]])
    assert np.array_equal(c.unit_rows("n", n), n)
    with pytest.raises(ValueError, match="one has length 0.5"):
        c.unit_rows("n", [[0.5, 0, 0]])


def test_rng_seed_boolean_and_choices():
    g = np.random.default_rng(3)
    assert c.as_rng("rng", g) is g
    assert c.as_rng("rng", 3).integers(1000) == np.random.default_rng(3).integers(1000)
    for bad in (None, -1, 2.0, np.random.RandomState(0)):
        with pytest.raises(TypeError, match="rng must be a numpy.random.Generator"):
            c.as_rng("rng", bad)
    assert c.boolean("flag", np.bool_(True)) is True
    with pytest.raises(TypeError, match="flag must be True or False"):
        c.boolean("flag", 1)
    assert c.one_of("start", "lying", ("upright", "lying")) == "lying"
    with pytest.raises(ValueError, match="start must be one of 'upright', 'lying'"):
        c.one_of("start", "sideways", ("upright", "lying"))
    with pytest.raises(ValueError, match="level must be one of 1, 2"):
        c.one_of("level", True, (1, 2))      # True == 1, but it is not the int 1


def test_paths_point_into_the_repository(tmp_path):
    assert (paths.ROOT / "pyproject.toml").exists()
    assert paths.RESULTS == paths.ROOT / "assets" / "results" and paths.CHECKPOINTS.is_dir()
    assert paths.results_path("x") == paths.RESULTS / "x.json"
    data = {"b": 1, "a": [1, 2]}
    written = paths.save_results("demo", data, folder=tmp_path)
    assert written == tmp_path / "demo.json" and paths.load_results("demo", folder=tmp_path) == data
    with pytest.raises(FileNotFoundError, match="run the experiment"):
        paths.load_results("missing", folder=tmp_path)
    with pytest.raises(ValueError, match="name must be a plain file name"):
        paths.results_path("../etc/passwd")


def test_wilson_interval_hand_worked():
    from pptutor.stats import format_rate, mean_std, proportion_standard_error, wilson_interval

    # k = n = 10: the upper end is 1 and the lower end n / (n + z^2) = 10 / 13.8415 = 0.7225
    lo, hi = wilson_interval(10, 10)
    assert abs(hi - 1.0) < 1e-12 and abs(lo - 10 / (10 + 1.959964 ** 2)) < 1e-6
    lo, hi = wilson_interval(0, 10)
    assert lo == 0.0 and abs(hi - (1 - 10 / (10 + 1.959964 ** 2))) < 1e-6
    lo, hi = wilson_interval(50, 100)
    assert abs((lo + hi) / 2 - 0.5) < 1e-12 and 0.40 < lo < 0.41 and 0.59 < hi < 0.60
    assert abs(proportion_standard_error(25, 100) - (0.25 * 0.75 / 100) ** 0.5) < 1e-15
    assert mean_std([1.0, 3.0]) == (2.0, 2 ** 0.5) and mean_std([4.0]) == (4.0, 0.0)
    assert format_rate(47, 50) == "0.94 [0.84, 0.98], n=50"
    with pytest.raises(ValueError, match="k must not exceed n"):
        wilson_interval(3, 2)


def test_mean_interval_hand_worked_and_covers_the_true_mean():
    import numpy as np

    from pptutor.stats import format_mean, mean_interval

    # [1, 2, 3, 4]: mean 2.5, s = sqrt(5/3), t_{0.975, 3} = 3.182446; half-width 3.182446 * 1.290994 / 2 = 2.054
    m, lo, hi = mean_interval([1.0, 2.0, 3.0, 4.0])
    assert m == 2.5 and abs((hi - lo) / 2 - 3.182446 * (5 / 3) ** 0.5 / 2) < 1e-5
    assert mean_interval([4.0]) == (4.0, 4.0, 4.0) and mean_interval([2.0, 2.0, 2.0]) == (2.0, 2.0, 2.0)
    assert format_mean([0, 4, 4, 4]) == "3.00 [-0.18, 6.18], n=4"
    # coverage: over 2,000 samples of 10 normal draws, the 95 % interval holds the true mean about 95 % of the time
    rng = np.random.default_rng(0)
    hits = sum(lo <= 1.0 <= hi for _, lo, hi in (mean_interval(rng.normal(1.0, 2.0, 10)) for _ in range(2000)))
    assert 0.93 < hits / 2000 < 0.97
    with pytest.raises(ValueError, match="values"):
        mean_interval([1.0, float("nan")])
