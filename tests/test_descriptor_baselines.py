"""The Sec. 4.2.2 baselines of chapter 07 (pptutor.agents.descriptor_baselines) against answers built by hand.

* primitive_grasp: which grasp it prefers on a known cylinder (aligned and pointing up, then aligned either
  way, then any; nearest the centre within a group), on hand-made candidates and on sampled hands;
* primitive_place: composing grasp and place ourselves, the held cylinder ends upright with its lower end
  ``gap`` above the table (and the effect simulator agrees on a real bottle);
* UniformAgent: uniform over the legal picks / places, and only legal ones;
* ShapePrimitivesAgent end to end on sensed bottles with the effect simulator.
"""
import numpy as np
import pytest
from scipy.stats import chisquare

from pptutor.agents.descriptor_baselines import (MAX_AXIS_ANGLE_DEG, ShapePrimitivesAgent, UniformAgent,
                                                 primitive_grasp, primitive_place)
from pptutor.envs import descriptor_actions as da
from pptutor.envs.descriptor_mdp import Observation
from pptutor.envs.effect_simulator import MAX_GAP, MAX_TILT_DEG, placed_pose, simulate_place
from pptutor.grasping.hand import HandGeometry, hand_frame
from pptutor.grasping.sampler import sample_grasps
from pptutor.perception.cylinder_fit import Cylinder

COS_ALIGNED = np.cos(np.radians(MAX_AXIS_ANGLE_DEG))
SIN_ALIGNED = np.sin(np.radians(MAX_AXIS_ANGLE_DEG))
STEP = 0.01          # m, spacing of the place heights (da.PLACE_HEIGHTS)


def _unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def _cyl(centre, axis, radius, height):
    return Cylinder(np.asarray(centre, float), _unit(axis), radius, height, np.ones(10, bool))


def _perp(a):
    """A unit vector perpendicular to unit ``a``."""
    return _unit(np.cross(a, [1.0, 0, 0] if abs(a[0]) < 0.9 else [0, 1.0, 0]))


def _rotate(v, k, angle):
    """Rodrigues: ``v`` turned by ``angle`` about unit ``k``."""
    return v * np.cos(angle) + np.cross(k, v) * np.sin(angle) + k * (k @ v) * (1 - np.cos(angle))


def _dist_to_line(p, c, a):
    r = p - c
    return float(np.linalg.norm(r - (r @ a) * a))


def _candidates(cyl, up):
    """Named hand poses around ``cyl``; the approach is always across the axis.

    By construction: 'A' aligned with ``up`` 2 cm from the centre; 'B' aligned but pointing down, at the
    centre; 'C' across the axis (x perpendicular to it) at the centre; 'D' aligned with ``up`` 5 cm away;
    'E' 25 deg off ``up`` (inside the 30 deg cone) 3 cm away; 'F' 35 deg off (outside) 0.5 cm away.
    """
    a = cyl.axis
    approach = _perp(a)                         # any direction across the axis
    side = np.cross(a, approach)
    c = cyl.centre
    poses = {
        "A": hand_frame(c + 0.02 * a, approach, up),
        "B": hand_frame(c, approach, -up),
        "C": hand_frame(c, approach, side),
        "D": hand_frame(c - 0.05 * a, approach, up),
        "E": hand_frame(c + 0.03 * side, approach, _rotate(up, approach, np.radians(25))),
        "F": hand_frame(c + 0.005 * a, approach, _rotate(up, approach, np.radians(35))),
    }
    return poses


@pytest.mark.parametrize("axis", [[0, 0, 1.0], [np.cos(0.5), np.sin(0.5), 0.0], [0.3, -0.2, -0.9]],
                         ids=["upright", "lying", "tilted-down"])
def test_primitive_grasp_follows_its_documented_preference_order(axis):
    # Catches: using the wrong hand column as "up" (z or y instead of x), ignoring the sign of up,
    # a wrong angle test (degrees vs radians, cos vs |cos|), returning a within-group position instead
    # of the pose's own index, and "nearest" measured to the wrong point.
    cyl = _cyl([0.1, -0.05, 0.08], axis, 0.03, 0.14)
    up = cyl.axis if axis[2] >= 0 else -cyl.axis
    cand = _candidates(cyl, up)
    rng = np.random.default_rng(0)
    for drop, expect in [((), "A"), (("A",), "E"), (("A", "E"), "D"), (("A", "D", "E"), "B"),
                         (("A", "B", "D", "E"), "C"), (("A", "B", "C", "D", "E"), "F")]:
        names = [n for n in cand if n not in drop]
        for _ in range(3):                                       # the answer must not depend on the order
            order = list(rng.permutation(names))
            got = order[primitive_grasp(np.stack([cand[n] for n in order]), cyl, up)]
            assert got == expect, (drop, order)
    # geometry of the preferred grasp: closes across the axis, centred on it, up along the guessed up
    T = cand["A"]
    assert abs(T[:3, 1] @ cyl.axis) < 1e-9                      # closing direction perpendicular to the axis
    assert _dist_to_line(T[:3, 3], cyl.centre, cyl.axis) < 1e-9  # centre on the axis
    assert T[:3, 0] @ up > 0.999


def test_primitive_grasp_on_sampled_hands_around_a_lying_and_an_upright_cylinder():
    # Points on a known cylinder, hands from the chapter 05 sampler (both signs of up, as detect_picks
    # offers them). The chosen hand must be aligned with and point along the true up, close across the
    # true axis, sit on the axis, and be the nearest such hand to the centre (within the 5 mm the
    # fitted-vs-true centre could differ; here we pass the true cylinder, so exactly the nearest).
    # Catches the same wrong-axis / wrong-sign / wrong-distance errors on realistic, noisy poses.
    hand = HandGeometry()
    rng = np.random.default_rng(3)
    for centre, axis, r, h in [((0.0, 0.0, 0.03), (np.cos(1.1), np.sin(1.1), 0.0), 0.028, 0.16),
                               ((0.05, 0.02, 0.08), (0.0, 0.0, 1.0), 0.03, 0.16)]:
        a = _unit(axis)
        u, v = _perp(a), np.cross(a, _perp(a))
        n = 3000
        phi, s = rng.uniform(0, 2 * np.pi, n), rng.uniform(-h / 2, h / 2, n)
        nrm = np.outer(np.cos(phi), u) + np.outer(np.sin(phi), v)
        pts = np.asarray(centre) + np.outer(s, a) + r * nrm
        cand = sample_grasps(pts, nrm, 0, n_samples=60, table_z=None, rotations=(0.0, np.pi)).poses
        cyl = _cyl(centre, a, r, h)
        i = primitive_grasp(cand, cyl, a)
        T = cand[i]
        assert T[:3, 0] @ a >= COS_ALIGNED                       # up within the cone, pointing along +axis
        assert abs(T[:3, 1] @ a) <= SIN_ALIGNED + 1e-9          # so it closes (nearly) across the axis
        assert _dist_to_line(T[:3, 3], cyl.centre, a) <= r + 0.5 * hand.finger_length
        assert 2 * r <= 2 * hand.max_half_opening                # the cylinder fits between the open fingers
        ok = cand[:, :3, 0] @ a >= COS_ALIGNED
        d = np.linalg.norm(cand[:, :3, 3] - cyl.centre, axis=1)
        assert ok.sum() >= 2 and d[i] == pytest.approx(d[ok].min())


def _frame_with_z(origin, z):
    """Object pose (4, 4) with its z axis along ``z`` and its origin at ``origin``."""
    z = _unit(z)
    x = _perp(z)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, np.cross(z, x), z, origin
    return T


def _side_goal(places):
    return np.flatnonzero((np.array(places.orientation) == "side") & places.is_goal)


@pytest.mark.parametrize("case", ["lying", "upright", "lying-other-way"])
@pytest.mark.parametrize("gap", [0.0, 0.5 * MAX_GAP, 0.027])
def test_primitive_place_puts_the_held_cylinder_upright_with_its_bottom_gap_above_the_table(case, gap):
    # We compose place @ inv(grasp) @ object ourselves: the chosen place must be a side goal place, the
    # object's axis (along the guessed up) must end vertical and its lower end within half a height step
    # of ``gap``, and it must be the side place a brute-force search over all side places picks.
    # Catches: a top place, a wrong sign of the grasp offset along the axis, forgetting half the height,
    # ignoring ``gap``, searching non-goal or top places.
    places = da.place_set("table")
    r, h = 0.03, 0.16
    if case == "upright":
        up, c = np.array([0.0, 0, 1]), np.array([0.04, -0.03, h / 2])
        approach = np.array([1.0, 0, 0])
        g = c - 0.033 * up + 0.006 * approach                  # side grasp below the centre, a bit off the axis
    else:
        up = _unit([np.cos(0.4), np.sin(0.4), 0.0]) * (1 if case == "lying" else -1)
        c = np.array([0.02, 0.05, r])
        approach = np.array([0.0, 0, -1])
        g = c + 0.041 * up + 0.004 * approach                  # top grasp above the centre, toward the top
    G = hand_frame(g, approach, up)
    T_obj = _frame_with_z(c - 0.5 * h * up, up)                 # object frame: z = up, origin at the bottom
    cyl = _cyl(c, up, r, h)
    j = primitive_place(places, G, cyl, up, gap=gap)
    assert places.orientation[j] == "side" and places.is_goal[j]
    T_new = places.poses[j] @ np.linalg.inv(G) @ T_obj
    assert np.allclose(T_new[:3, 2], [0, 0, 1], atol=1e-9)      # upright
    bottom = T_new[2, 3]
    assert abs(bottom - gap) <= 0.5 * STEP + 1e-9
    side = _side_goal(places)
    bottoms = np.array([(places.poses[k] @ np.linalg.inv(G) @ T_obj)[2, 3] for k in side])
    assert j == side[np.argmin(np.abs(bottoms - gap))]


def test_primitive_place_needs_a_side_goal_place():
    # The box goal (multi-step) has only top goal places: the baseline cannot place there and must say so
    # instead of returning a non-goal place.  Catches a silent fallback to any place.
    cyl = _cyl([0, 0, 0.03], [1.0, 0, 0], 0.03, 0.1)
    G = hand_frame([0, 0, 0.03], [0, 0, -1.0], [1.0, 0, 0])
    with pytest.raises(ValueError, match="side goal"):
        primitive_place(da.place_set("box"), G, cyl, np.array([1.0, 0, 0]))


def test_ground_truth_cylinder_on_a_lying_bottle_gives_a_successful_simulated_place():
    # With the bottle's own axis, radius and height as the "fit", a top grasp on the body and the place
    # primitive_place chooses, the effect simulator (independent code) must report a goal success:
    # upright within 20 deg and the gap under 3 cm, near the 1.5 cm aimed at.
    from pptutor.objects.categories import make_object, split_seeds
    from pptutor.tasks.descriptor_scenes import hull_vertices
    obj = make_object("bottle", split_seeds("test", 1)[0])
    v = hull_vertices(obj)
    r, H = float(np.abs(v[:, :2]).max()), float(v[:, 2].max())
    up = _unit([np.cos(2.0), np.sin(2.0), 0.0])
    T_obj = _frame_with_z([0.01, -0.02, r], up)                 # lying on its side, base at the origin
    cyl = _cyl(T_obj[:3, 3] + 0.5 * H * up, up, r, H)
    G = hand_frame(T_obj[:3, 3] + 0.03 * up, [0, 0, -1.0], up)    # top grasp across the body, 3 cm up from the base
    places = da.place_set("table")
    j = primitive_place(places, G, cyl, up)
    eff = simulate_place(obj, placed_pose(T_obj, G, places.poses[j]), True)
    assert eff.success and eff.cause is None
    assert eff.tilt_deg < 1.0 and abs(eff.gap - 0.5 * MAX_GAP) <= 0.5 * STEP + 1e-6


def _observation(n_picks, holding, n_places=42):
    img, pl = da.initial_state(n_places)
    picks = da.PickActions(np.tile(np.eye(4), (n_picks, 1, 1)), np.ones(n_picks),
                           np.zeros((n_picks, *img.shape), np.float32))
    return Observation(img, pl, picks, holding, 1 if holding else 0)


def test_uniform_agent_is_uniform_over_the_legal_actions_only():
    # 6000 picks over 7 grasps and 8400 places over 42 places: every choice legal and of the right kind,
    # every action drawn, counts consistent with uniform (chi-square, p > 0.001; deterministic seed).
    # Catches: off-by-one ranges (never the last action, or one past it), picking while holding, a place
    # index drawn over the picks (or the reverse), a biased draw, an unseeded/ignored rng.
    agent = UniformAgent(42, rng=5)
    for n_actions, holding, n_draws, kind in [(7, False, 6000, "pick"), (42, True, 8400, "place")]:
        obs = _observation(7, holding)
        draws = [agent.choose(obs) for _ in range(n_draws)]
        assert {k for k, _ in draws} == {kind}
        idx = np.array([i for _, i in draws])
        assert idx.min() >= 0 and idx.max() < n_actions
        counts = np.bincount(idx, minlength=n_actions)
        assert (counts > 0).all()
        assert chisquare(counts).pvalue > 1e-3
    # a single legal pick is always taken; the seed fixes the sequence
    assert {UniformAgent(42, rng=1).choose(_observation(1, False)) for _ in range(20)} == {("pick", 0)}
    a, b = UniformAgent(42, rng=9), UniformAgent(42, rng=9)
    obs = _observation(7, True)
    assert [a.choose(obs) for _ in range(50)] == [b.choose(obs) for _ in range(50)]


@pytest.fixture(scope="module")
def bottle_mdp():
    from pptutor.envs.descriptor_mdp import DescriptorMDP
    return DescriptorMDP("bottles-isolation", split="test")


def _sensed_bottle(mdp, pose_name):
    from pptutor.geometry.transforms import apply_pose, rotation_about_x, rotation_about_z, translation
    from pptutor.objects.categories import make_object, split_seeds
    from pptutor.tasks.descriptor_scenes import hull_vertices, sense_objects
    obj = make_object("bottle", split_seeds("test", 1)[0])
    R = np.eye(4) if pose_name == "upright" else rotation_about_z(0.7) @ rotation_about_x(np.pi / 2)
    T = translation([0, 0, -apply_pose(R, hull_vertices(obj))[:, 2].min() + 1e-4]) @ R
    scene = sense_objects(mdp.spec, [obj], [T], 3, "test")
    picks = da.detect_picks(scene.points, scene.normals, mdp.detector, np.random.default_rng([3, 7]))
    mdp.use_scene(scene, picks)
    return scene


@pytest.mark.parametrize("pose_name", ["lying", "upright"])
def test_shape_primitives_agent_end_to_end_places_its_guessed_top_up(bottle_mdp, pose_name):
    # On a sensed test bottle, through the MDP and its effect simulator: the fitted axis matches the
    # bottle's, the pick is an aligned grasp along the guessed up and succeeds, and the place puts the
    # guessed up vertical with the guessed lower end about 1.5 cm above the table. The simulated place
    # then succeeds exactly when the up guess ("the half with fewer points is the top") was right.
    # Catches: a pick/place that ignores the fit, a place that turns the object sideways or drops it from
    # too high, and a reported success that disagrees with the geometry.
    # (Known limit of the rule, not asserted: on upright test bottles the guess is often wrong -- the top,
    # nearer the 45-degree cameras, gets more points -- so the bottle lands upside down; lying ones work.)
    mdp = bottle_mdp
    scene = _sensed_bottle(mdp, pose_name)
    true_z = scene.poses[0][:3, 2]
    agent = ShapePrimitivesAgent(mdp.places, k=1, rng=0)
    obs = mdp.start()
    kind, i = agent.choose(obs)
    assert kind == "pick" and 0 <= i < len(obs.picks)
    cyl, up = agent.cylinder, agent.up
    assert abs(cyl.axis @ true_z) > np.cos(np.radians(15))
    G = obs.picks.poses[i]
    assert G[:3, 0] @ up >= COS_ALIGNED
    assert _dist_to_line(G[:3, 3], cyl.centre, cyl.axis) <= cyl.radius + 0.03
    obs, _, done, info = mdp.step(kind, i)
    assert info.grasp_success and not done
    kind, j = agent.choose(obs)
    assert kind == "place" and mdp.places.orientation[j] == "side"
    P = mdp.places.poses[j]
    R = P[:3, :3] @ G[:3, :3].T
    assert (R @ up)[2] >= COS_ALIGNED                            # the guessed top points up after the place
    lower_end = P @ np.linalg.inv(G) @ np.r_[cyl.centre - 0.5 * cyl.height * up, 1.0]
    assert abs(lower_end[2] - 0.5 * MAX_GAP) <= 0.5 * STEP + 1e-9
    _, reward, done, info = mdp.step(kind, j)
    assert done
    guessed_right = up @ true_z > 0
    assert info.place_success == guessed_right and reward == float(guessed_right)
    if guessed_right:
        assert info.tilt_deg <= MAX_TILT_DEG
    else:
        assert info.cause == "upside down"
    if pose_name == "lying":                                     # the rule works on this lying bottle
        assert guessed_right and info.place_success
