"""The regrasp graph (Fig. 6.3): growing it checks only new cells and equals a rebuild."""
import numpy as np

from pptutor.planning.regrasp_graph import FEASIBLE, GOAL, INFEASIBLE, START, TEMPORARY, UNKNOWN, RegraspGraph
from pptutor.planning.regrasp_samplers import GraspSamples, PlaceSamples
from pptutor.geometry.transforms import rotation_about_z, translation


class CountingChecker:
    """Feasible iff the TCP is above z = 0.02 and within 0.5 m of the origin; counts poses asked."""

    def __init__(self):
        self.asked = []

    def __call__(self, poses, kinds, rows=None, places=None):
        self.asked.extend(map(tuple, np.round(poses[:, :3, 3], 12)))
        return (poses[:, 2, 3] > 0.02) & (np.linalg.norm(poses[:, :3, 3], axis=1) < 0.5)


def samples(rng, n_g, n_t):
    G = np.array([translation(rng.uniform(-0.05, 0.05, 3)) @ rotation_about_z(rng.uniform(0, 6)) for _ in range(n_g)])
    T = np.array([translation([rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), 0.0]) for _ in range(n_t)])
    return (GraspSamples(G.reshape(-1, 4, 4), np.zeros((n_g, 2), np.int64)),
            PlaceSamples(T.reshape(-1, 4, 4), tuple(() for _ in range(n_t))))


def test_incremental_growth_equals_a_rebuild_and_checks_each_cell_once():
    rng = np.random.default_rng(0)
    parts = [samples(rng, 4, 2), samples(rng, 3, 0), samples(rng, 0, 3), samples(rng, 5, 1)]
    goals = np.array([translation([0.1, 0.3, 0.0]), translation([0.7, 0.0, 0.0])])
    inc, c_inc = RegraspGraph(), CountingChecker()
    for k, (g, t) in enumerate(parts):
        inc.add(c_inc, g, np.arange(len(g)) + 1.0, t, np.full(len(t), 2.0),
                goals if k == 1 else None, [5.0, 6.0] if k == 1 else None)
    G = parts[0][0]
    for g, _ in parts[1:]:
        G = G.concat(g)
    temps = np.concatenate([t.transforms for _, t in parts])
    gcost = np.concatenate([np.arange(len(g)) + 1.0 for g, _ in parts])
    full, c_full = RegraspGraph(), CountingChecker()
    full.add(c_full, G, gcost, PlaceSamples(temps, tuple(() for _ in temps)), np.full(len(temps), 2.0), goals, [5.0, 6.0])
    # same matrix, same order [start | temporary | goal], same costs
    assert np.array_equal(inc.kinds, full.kinds)
    assert list(inc.kinds) == [START] + [TEMPORARY] * 6 + [GOAL] * 2
    assert np.array_equal(inc.table, full.table)
    assert np.array_equal(inc.places, full.places)
    assert np.array_equal(inc.place_costs, full.place_costs) and np.array_equal(inc.grasp_costs, full.grasp_costs)
    assert not np.any(inc.table == UNKNOWN)
    assert inc.checks == full.checks == 12 * 9 == len(c_inc.asked) == len(c_full.asked)


def test_cells_follow_the_hand_pose_at_each_place():
    g = GraspSamples(np.array([translation([0.0, 0.0, 0.05])]), np.zeros((1, 2), np.int64))
    low = PlaceSamples(np.array([translation([0.0, 0.0, -0.04])]), ((),))
    far = PlaceSamples(np.array([translation([0.6, 0.0, 0.0])]), ((),))
    G = RegraspGraph()
    G.add(CountingChecker(), g, [1.0], low, [1.0])
    G.add(CountingChecker(), None, None, far, [1.0], np.array([np.eye(4)]), [0.0])
    # start: TCP at z 0.05 (ok); low temp: z 0.01 (too low); far temp: 0.6 m away; goal = start pose
    assert list(G.table[0]) == [FEASIBLE, INFEASIBLE, INFEASIBLE, FEASIBLE]
    assert np.allclose(G.hand_pose(0, 2)[:3, 3], [0.6, 0.0, 0.05])
    assert G.summary()["feasible_at_goal"] == 1
