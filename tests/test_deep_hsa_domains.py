"""The geometric training domains of deep HSA: scenes and fn. 5 / fn. 7 / Sec. 5.3.4 conditions, hand-worked."""
import numpy as np
import pytest

from pptutor.envs.sme_blocks import BlocksDomain, blocks_hierarchy
from pptutor.envs.sme_bottles import BottlesDomain, bottles_hierarchy, place_rotations
from pptutor.envs.sme_pegs import PegsDomain, first_sensor_pose, pegs_hierarchy, pegs_layout
from pptutor.geometry.transforms import rotation_about_z
from pptutor.tasks.pegs_on_disks import UprightPegsOnDisks

DOWN = first_sensor_pose()[:3, :3]


def hand_at(xyz, R=DOWN) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, xyz
    return T


def one_peg_scene(dom: PegsDomain, peg_xy=(0.0, 0.0), peg_r=0.015, peg_h=0.06, disk_xy=(0.15, 0.0),
                  disk_r=0.05, disk_h=0.015) -> None:
    """A hand-made scene: one disk (index 0) and one peg (index 1)."""
    from pptutor.envs.sme_pegs import cylinder_cloud
    dom.reset(0)
    dom.kind = ["disk", "peg"]
    dom.radius = np.array([disk_r, peg_r])
    dom.height = np.array([disk_h, peg_h])
    dom.pos = np.array([[*disk_xy, 0.0], [*peg_xy, 0.0]])
    dom.present = np.ones(2, dtype=bool)
    dom.pegs, dom.disks, dom.placed = [1], [0], {}
    dom._clouds = [cylinder_cloud(r, h) for r, h in zip(dom.radius, dom.height)]
    dom.t_max = 4


@pytest.mark.parametrize("seed", [0, 7, 123])
def test_pegs_scenes_are_the_physics_task_scenes(seed):
    objs = pegs_layout(seed)
    task_objs, _ = UprightPegsOnDisks().layout(seed)
    assert [c for c, *_ in objs] == [o.obj.category for o in task_objs]
    for (cat, r, h, xy), o in zip(objs, task_objs):
        assert r == pytest.approx(o.obj.params["radius"]) and h == pytest.approx(o.obj.params["height"])
        assert np.allclose(xy, o.pose[:2, 3])


def test_peg_grasp_conditions_fn5():
    dom = PegsDomain()
    one_peg_scene(dom)
    # closing region: |x| <= 1.1 cm, |y| <= 4.25 cm, |z| <= 2.75 cm about the hand centre; the peg top is at 6 cm
    assert dom._grasp(hand_at([0.015, 0.0, 0.06])) == 0.0            # top centre 1.5 cm off across the pads
    assert dom.held is None
    assert dom._grasp(hand_at([0.0, 0.0, 0.02])) == 0.0              # fingertips 0.75 cm below the table
    assert dom._grasp(hand_at([0.0, 0.04, 0.05])) == 0.0             # a finger inside the peg (1.5 cm radius)
    assert dom._grasp(hand_at([0.008, 0.02, 0.05])) == 1.0           # top centre inside the closing region
    assert dom.held == 1 and dom.base_in_hand[1] == 0.0               # centred between the pads


def test_peg_place_conditions_fn5():
    dom = PegsDomain()
    one_peg_scene(dom)
    assert dom._grasp(hand_at([0.0, 0.0, 0.05])) == 1.0              # peg base 5 cm below the hand centre
    # disk top at 1.5 cm: the hand centre 6.5 cm up puts the base on it; +2 cm above is the limit
    assert dom._place(hand_at([0.16, 0.0, 0.065 + 0.025])) == 0.0     # 2.5 cm above the top: fails, peg removed
    assert not dom.present[1]
    one_peg_scene(dom)
    dom._grasp(hand_at([0.0, 0.0, 0.05]))
    assert dom._place(hand_at([0.188, 0.0, 0.065])) == 0.0            # axis 3.8 cm out; allowed 5 - 1.5 = 3.5 cm
    one_peg_scene(dom)
    dom._grasp(hand_at([0.0, 0.0, 0.05]))
    assert dom._place(hand_at([0.17, 0.0, 0.065 - 0.008])) == 1.0     # 2 cm out, 0.8 cm into the disk: placed
    assert dom.placed == {1: 0} and dom.pos[1, 2] == pytest.approx(0.015)
    # grasping the placed peg again costs -1 (Sec. 5.3.2) and it is no longer placed
    assert dom._grasp(hand_at([0.17, 0.0, 0.015 + 0.05])) == -1.0
    assert dom.placed == {}


def test_pegs_episode_counts_and_t_max():
    dom = PegsDomain()
    dom.reset(3)
    assert dom.t_max == 4 and not dom.holding
    for _ in range(4):
        dom.move_effect(hand_at([0.3, 0.3, 0.3]))                    # nothing there: four empty grasps
    assert dom.counts.grasp_attempts == 4 and dom.counts.episodes == 1
    with pytest.raises(RuntimeError):
        dom.move_effect(hand_at([0.0, 0.0, 0.1]))


def test_pegs_hierarchy_sizes_as_sec_532():
    h3, h1 = pegs_hierarchy(3), pegs_hierarchy(1)
    assert h3.n_outputs() == 3 * 64 and h1.n_outputs() == 64 ** 3
    assert np.allclose([lv.spacing[0] for lv in h3.grasp][-1], 0.005625)
    assert np.allclose(h1.grasp[0].spacing[0], 0.005625)
    small, large = pegs_hierarchy(3, "small"), pegs_hierarchy(3, "large")
    assert np.allclose([small.grasp[1].z[0], small.grasp[2].d[0]], [0.06, 0.015])    # Table 5.3
    assert np.allclose([large.grasp[1].z[0], large.grasp[2].d[0]], [0.12, 0.03])


def lying_bottle_scene(dom: BottlesDomain, yaw: float = 0.3):
    """Scene 0 with its first bottle turned lying along heading ``yaw`` at the origin and the others away."""
    from pptutor.envs.sme_bottles import lying_pose
    dom.reset(0)
    b = dom.bottles[0]
    dom.poses[b] = lying_pose(dom.models[b][1], (0.0, 0.0), yaw)
    for i in range(len(dom.kind)):
        if i != b:
            dom.poses[i] = dom.poses[i].copy()
            dom.poses[i][:2, 3] = [0.3 * np.cos(i), 0.3 * np.sin(i)] if dom.kind[i] != "coaster" else dom.poses[i][:2, 3]
    return b


def lying_bottle_frame(dom: BottlesDomain, yaw: float = 0.3):
    """(bottle, its model, pose, centre of mass in the world, heading of its horizontal axis) of lying_bottle_scene."""
    b = lying_bottle_scene(dom, yaw)
    obj = dom.models[b][0]
    P = dom.poses[b]
    return b, obj, P, P[:3, :3] @ obj.center_of_mass + P[:3, 3], float(np.arctan2(P[1, 2], P[0, 2]))


def test_lying_bottle_grasp_needs_the_fingers_across_its_axis():
    dom = BottlesDomain()
    b, obj, P, centre, ang = lying_bottle_frame(dom, yaw=0.3)         # ang: heading of the bottle's axis
    grasped = []
    for z in np.linspace(0.03, 0.045, 4):
        # hand x along the axis: the pads close across the bottle (antipodal) ...
        T_ok = hand_at([centre[0], centre[1], z], rotation_about_z(ang)[:3, :3] @ DOWN)
        grasped.append(dom.grasp_check(T_ok)[0])
        # ... turned 90 degrees they close along it: never a grasp
        T_bad = hand_at([centre[0], centre[1], z], rotation_about_z(ang + np.pi / 2)[:3, :3] @ DOWN)
        assert dom.grasp_check(T_bad)[0] is None
    assert b in grasped


def test_bottle_place_orientations_make_a_lying_grasp_upright():
    R1, R2, R3 = place_rotations()
    for R in (R1, R2, R3):
        assert np.allclose(R @ R.T, np.eye(3)) and np.linalg.det(R) == pytest.approx(1.0)
    assert np.allclose(R1[:, 2], [1, 0, 0]) and np.allclose(R1[:, 0], [0, 0, 1])   # approach +x, hand x up
    assert np.allclose(R3[:, 2], [1, 0, 0]) and np.allclose(R3[:, 0], [0, 0, -1])  # same approach, hand x down
    assert np.allclose(R2[:, 2], [0, 0, -1])
    h = bottles_hierarchy()
    assert h.grasp[-1].n_actions == 12 and h.place[-1].n_actions == 3
    # the choice level's offsets, applied to T1, give exactly these world orientations
    for k, R in enumerate((R1, R2, R3)):
        assert np.allclose((h.T1 @ h.place[-1].offsets[k])[:3, :3], R)


def test_bottle_grasp_reward_needs_4cm_above_the_bottom():
    dom = BottlesDomain()
    yaw = -0.7
    b = lying_bottle_scene(dom, yaw)
    obj, pts, _ = dom.models[b]
    P = dom.poses[b]
    axis = P[:3, 2]
    ang = np.arctan2(axis[1], axis[0])
    rewards = {}
    for s in (0.02, 0.5 * obj.params["shoulder_z"]):                 # along the axis from the bottom
        for z in np.linspace(0.028, 0.045, 6):
            c = P[:3, 3] + s * axis
            T = hand_at([c[0], c[1], z], rotation_about_z(ang)[:3, :3] @ DOWN)
            if dom.grasp_check(T)[0] == b:
                saved = [p.copy() for p in dom.poses]
                rewards[round(s, 3)] = dom._grasp(T)
                dom.held, dom.poses = None, saved
                break
    assert rewards.get(0.02) in (None, 0.0)                           # too low: no credit if it holds at all
    assert rewards[round(0.5 * obj.params["shoulder_z"], 3)] == 1.0


def test_block_domain_grasp_from_above_and_side():
    dom = BlocksDomain()
    dom.reset(0)
    T = dom.poses[0]
    obj = dom.models[0][0]
    ext = np.asarray(obj.params["extents"])
    top = T[:3, 3] + [0, 0, ext[2]]
    yaw = np.arctan2(T[1, 0], T[0, 0])
    # pads across the block's y faces, hand centre 1 cm below the top
    Tg = hand_at(top - [0, 0, 0.01], rotation_about_z(yaw)[:3, :3] @ DOWN)
    g = dom.grasp_check(Tg)
    assert g["object"] == 0 and g["antipodal"] == (ext[1] < 0.085)
    assert blocks_hierarchy().L == 6 and blocks_hierarchy().directions == ("z", "y", "x")


def test_bottle_failures_name_why_a_move_effect_earned_nothing():
    dom = BottlesDomain()
    b, obj, P, centre, ang = lying_bottle_frame(dom, yaw=0.3)
    # far from every object: nothing between the fingers
    assert dom.move_effect(hand_at([0.17, -0.17, 0.2], DOWN)) == 0.0
    assert dom.failures == {"no object in the hand": 1} and not dom.holding
    # across the lying bottle: held; released with the hand still pointing down, its axis stays horizontal
    for z in np.linspace(0.03, 0.045, 4):
        T = hand_at([centre[0], centre[1], z], rotation_about_z(ang)[:3, :3] @ DOWN)
        if dom.grasp_check(T)[0] == b:
            break
    dom.move_effect(T)
    assert dom.held == b
    assert dom.move_effect(T) == 0.0
    assert dom.failures == {"no object in the hand": 1, "bottle tilted": 1}
    assert dom.counts.grasp_attempts == 2 and dom.counts.place_attempts == 1


def test_evaluate_policy_reports_one_failure_per_unsuccessful_move_effect():
    from pptutor.hsa.deep import DeepHSA
    from pptutor.hsa.deep_training import evaluate_policy
    dom = PegsDomain()
    dom.failures["from an earlier episode"] = 5                       # only this evaluation's are reported
    agent = DeepHSA(pegs_hierarchy(3), widths=(4, 4, 4), capacity=1)
    r = evaluate_policy(agent, dom, range(6), epsilon=1.0, rng=3)      # random offsets: mostly failures
    missed = (r["grasp_attempts"] - r["grasp_successes"]) + (r["place_attempts"] - r["place_successes"])
    assert sum(r["failures"].values()) == missed > 0
    assert "from an earlier episode" not in r["failures"]


def test_hand_offset_measures_the_hand_above_a_lying_bottle():
    dom = BottlesDomain()
    b, obj, P, centre, _ = lying_bottle_frame(dom, yaw=0.3)
    pts = dom.models[b][1]
    top = float((P[:3, :3] @ pts.T).T[:, 2].max() + P[2, 3])       # the lying bottle's highest point
    i, dxy, dz = dom.hand_offset(hand_at([centre[0], centre[1], top + 0.05], DOWN))
    assert i == b and dxy < 0.005 and dz == pytest.approx(0.05, abs=0.005)
    i, dxy, dz = dom.hand_offset(hand_at([centre[0] + 0.3, centre[1], 0.1], DOWN), radius=0.01)
    assert dxy > 0.2 and np.isnan(dz)                                  # no bottle point under the hand
    with pytest.raises(ValueError, match="radius"):
        dom.hand_offset(np.eye(4), radius=-1.0)
