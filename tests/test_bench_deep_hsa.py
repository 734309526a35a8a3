"""The side-by-side race of benchmarks/bench_deep_hsa.py runs with the stored training schedule (a smoke test:
the chapter shows this benchmark's stored output, so the script must keep working as the schedule changes)."""
import importlib.util

from pptutor.paths import ROOT


def _bench():
    spec = importlib.util.spec_from_file_location("bench_deep_hsa", ROOT / "benchmarks" / "bench_deep_hsa.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_side_by_side_honours_an_unreachable_target_and_the_budget():
    race = _bench().side_by_side(budget=1.0, target=5.0, flat_factor=3.0)   # a return of 5 of 4 is impossible
    assert set(race) == {"HSA L=3", "flat DQN L=1"}
    for r in race.values():
        assert r["reached"] is None and r["episodes"] >= 1
        assert r["wall"] >= 1.0 and 0.0 <= r["final_window_mean"] <= 4.0     # each stopped at the budget, not before
