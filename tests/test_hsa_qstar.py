"""Theorem 5.2 checked exactly: ground Q* (with level and focus) is a function of the observation."""
from functools import lru_cache

import numpy as np
import pytest

from pptutor.envs.pegs_tabular import cell_index
from pptutor.hsa.abstraction import morton_code, observe
from pptutor.hsa.qstar import check_q_irrelevance, ground_q_tables, q_star


def _brute_q(m, n, pegs, disks, t, level, prefix):
    """Independent solver: plain recursion over sense choices and ground steps (pure Python)."""
    M, T, L = m ** 3, 2 * n, int(np.log2(m))
    disks = tuple(disks)

    def step(pegs, cell):
        pegs = list(pegs)
        if M in pegs:
            if cell not in pegs:
                pegs[pegs.index(M)] = cell
                return tuple(sorted(pegs)), (1 if cell in disks else 0)
        elif cell in pegs:
            pegs[pegs.index(cell)] = M
            return tuple(sorted(pegs)), (-1 if cell in disks else 0)
        return tuple(sorted(pegs)), 0

    def cell_of(path):
        xyz = [0, 0, 0]
        for lv, a in enumerate(path):
            side = m >> (lv + 1)
            xyz = [xyz[0] + side * (a >> 2), xyz[1] + side * ((a >> 1) & 1), xyz[2] + side * (a & 1)]
        return int(cell_index(xyz, m))

    @lru_cache(maxsize=None)
    def value(pegs, t, path):
        if t == T:
            return 0
        return max(q(pegs, t, path, a) for a in range(8))

    @lru_cache(maxsize=None)
    def q(pegs, t, path, a):
        path = path + (a,)
        if len(path) < L:
            return value(pegs, t, path)
        nxt, r = step(pegs, cell_of(path))
        return r + value(nxt, t + 1, ())

    path = tuple((prefix >> (3 * (level - 1 - i))) & 7 for i in range(level))
    return [q(tuple(sorted(pegs)), t, path, a) for a in range(8)]


def test_hand_worked_q_star_on_a_2_grid():
    # peg in cell 0, disk in cell 7, nothing held, t = 0: only grasping the peg keeps the +1 reachable
    assert q_star(2, 1, [0], [7], t=0, level=0).tolist() == [1, 0, 0, 0, 0, 0, 0, 0]
    # holding (peg at m^3 = 8) at the last step: only the disk pays
    assert q_star(2, 1, [8], [7], t=1, level=0).tolist() == [0, 0, 0, 0, 0, 0, 0, 1]
    # a placed peg at t=0 (not reachable) is still worth leaving alone
    assert q_star(2, 1, [7], [7], t=0, level=0).tolist() == [0] * 8


@pytest.mark.parametrize("m,n", [(2, 2), (4, 1), (4, 2)])
def test_backward_induction_matches_brute_force_recursion(m, n):
    rng = np.random.default_rng(m + n)
    L = int(np.log2(m))
    for _ in range(6):
        cells = rng.choice(m ** 3, 2 * n, replace=False)
        pegs, disks = cells[:n].copy(), cells[n:]
        if rng.random() < 0.5:
            pegs[0] = m ** 3                    # a held peg
        if n > 1 and rng.random() < 0.5:
            pegs[1] = disks[0]                  # a placed peg
        t, level = int(rng.integers(0, 2 * n)), int(rng.integers(0, L))
        prefix = int(rng.integers(0, 8 ** level))
        got = q_star(m, n, pegs, disks, t, level, prefix)
        assert got.tolist() == _brute_q(m, n, pegs.tolist(), disks.tolist(), t, level, prefix)


def test_reachable_sets_start_unplaced_and_grow():
    layouts, _, reach = ground_q_tables(4, 1, [5])
    assert reach[0].sum() == 63                  # the peg anywhere but the disk and the hand
    assert reach[1].sum() == 64                  # after one step it can also be in the hand


def test_standard_abstraction_is_q_star_irrelevant_for_m4_n1_all_layouts():
    rep = check_q_irrelevance(4, 1)
    assert rep.n_disk_layouts == 64 and rep.n_states > 70_000
    assert rep.n_observations < rep.n_states / 100   # many ground states share an observation
    assert rep.holds and rep.counterexample is None


def test_standard_abstraction_is_q_star_irrelevant_for_m4_n2_sampled_layouts():
    rep = check_q_irrelevance(4, 2, max_disk_layouts=10, seed=1)
    assert rep.n_states > 500_000 and rep.holds


def test_faulty_sensor_breaks_q_star_irrelevance_with_a_verified_counterexample():
    rep = check_q_irrelevance(4, 2, variant="faulty", max_disk_layouts=10, seed=1)
    assert not rep.holds and rep.n_conflicting > 0
    s1, s2 = rep.counterexample["states"]
    obs = []
    for s in (s1, s2):
        prefix = int(morton_code(np.array(s["focus"]), 4)) >> (3 * (2 - s["level"]))
        obs.append(observe(s["pegs"], s["disks"], s["t"], s["focus"], s["level"], 4, "faulty"))
        q = _brute_q(4, 2, s["pegs"], s["disks"], s["t"], s["level"], prefix)
        assert q == rep.counterexample["q_star"][len(obs) - 1]
    assert obs[0] == obs[1]
    assert rep.counterexample["q_star"][0] != rep.counterexample["q_star"][1]
    # the correct sensor tells the two states apart
    assert observe(s1["pegs"], s1["disks"], s1["t"], s1["focus"], s1["level"], 4) != \
        observe(s2["pegs"], s2["disks"], s2["t"], s2["focus"], s2["level"], 4)


def test_unreachable_states_break_the_theorem_so_the_proof_needs_unplaced_starts():
    rep = check_q_irrelevance(4, 2, reachable_only=False, max_disk_layouts=10, seed=1)
    assert not rep.holds


def test_bad_variant_raises():
    with pytest.raises(ValueError, match="variant"):
        check_q_irrelevance(4, 1, variant="lookahead")


def test_bad_arguments_raise_value_errors_naming_them():
    with pytest.raises(ValueError, match="t must"):
        q_star(4, 1, [0], [5], t=2, level=0)
    with pytest.raises(ValueError, match="level"):
        q_star(4, 1, [0], [5], t=0, level=2)
    with pytest.raises(ValueError, match="prefix"):
        q_star(4, 1, [0], [5], t=0, level=1, prefix=8)
    with pytest.raises(ValueError, match="disks"):
        q_star(4, 1, [0], [5, 6], t=0, level=0)
    with pytest.raises(ValueError, match="max_disk_layouts"):
        check_q_irrelevance(4, 2, max_disk_layouts=0)
    with pytest.raises(ValueError, match="m=8, n=2"):   # would need tens of GB: refused up front
        check_q_irrelevance(8, 2)
