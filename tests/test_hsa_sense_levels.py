"""The virtual sensor, HSA levels and the Sec. 5.2.5 parameter rule, against hand-worked answers."""
import numpy as np
import pytest

from pptutor.geometry.transforms import rotation_about_x, rotation_about_z, translation
from pptutor.hsa.levels import Hierarchy, cell_centres, choice_level, position_level, rotation_level
from pptutor.hsa.parameters import flat_samples, hierarchical_samples, hsa_parameters, rotation_samples, volume_samples
from pptutor.hsa.sense import pixel_of, sense

DOWN = rotation_about_x(np.pi)          # sensor looking straight down: z_s = -z_world, y_s = -y_world


def test_height_map_of_one_point_hand_worked():
    # box 0.1 m wide, 0.2 m deep, 10 px, sensor at 0.1 m looking down; a point at z = 0.05 m
    T = translation([0.0, 0.0, 0.1]) @ DOWN
    img = sense([[0.012, 0.003, 0.05]], T, [0.1, 0.1, 0.2], n=10)
    # local: x = 0.012 -> row floor((0.012/0.1 + 0.5) * 10) = 6; y = -0.003 -> column floor(4.7) = 4;
    # depth from the entry face (local z = -0.1): local z = 0.05, so s = 0.15, value 1 - 0.15/0.2 = 0.25
    assert img.shape == (1, 10, 10)
    assert np.count_nonzero(img) == 1
    assert img[0, 6, 4] == pytest.approx(0.25)


def test_nearest_point_wins_and_crop_drops_points_outside():
    T = translation([0.0, 0.0, 0.1]) @ DOWN
    pts = [[0.01, 0.01, 0.02], [0.01, 0.01, 0.09], [0.01, 0.01, 0.25], [0.3, 0.0, 0.05]]
    img = sense(pts, T, [0.1, 0.1, 0.2], n=4)
    # the box spans world z 0..0.2: the highest point inside (z = 0.09, 0.11 below the top face) wins;
    # z = 0.25 and x = 0.3 are cropped. Row floor((0.1 + 0.5) * 4) = 2, column floor((-0.1 + 0.5) * 4) = 1
    assert img[0, 2, 1] == pytest.approx(1 - 0.11 / 0.2)
    assert np.count_nonzero(img) == 1


def test_table_plane_fills_the_background_with_the_sensor_height():
    T = translation([0.0, 0.0, 0.05]) @ DOWN
    img = sense(np.zeros((0, 3)), T, [0.1, 0.1, 0.2], n=8, table_z=0.0)
    # the table is 0.05 m below the sensor: s = 0.1 + 0.05 = 0.15 -> 0.25 everywhere
    assert np.allclose(img, 0.25)
    high = sense(np.zeros((0, 3)), translation([0.0, 0.0, 0.5]) @ DOWN, [0.1, 0.1, 0.2], n=8, table_z=0.0)
    assert not high.any()                                            # table outside the box


def test_moving_sensor_and_scene_together_changes_nothing():
    rng = np.random.default_rng(3)
    pts = rng.uniform(-0.05, 0.05, (500, 3))
    T = translation([0.01, -0.02, 0.0]) @ DOWN
    M = translation([0.3, -0.1, 0.2]) @ rotation_about_z(0.7) @ rotation_about_x(0.4)
    a = sense(pts, T, 0.12, n=16, directions=("z", "y", "x"))
    b = sense(pts @ M[:3, :3].T + M[:3, 3], M @ T, 0.12, n=16, directions=("z", "y", "x"))
    assert np.max(np.abs(a - b)) < 1e-9


def test_three_views_see_a_point_from_three_sides():
    T = np.eye(4)
    img = sense([[0.01, 0.02, -0.03]], T, [0.1, 0.1, 0.1], n=10, directions=("z", "y", "x"))
    # z view: rows x, columns y, value 1 - (z + 0.05)/0.1; y view: rows x, cols z; x view: rows y, cols z
    assert img[0, 6, 7] == pytest.approx(1 - 0.02 / 0.1)
    assert img[1, 6, 2] == pytest.approx(1 - 0.07 / 0.1)
    assert img[2, 7, 2] == pytest.approx(1 - 0.06 / 0.1)


def test_sense_rejects_bad_input():
    with pytest.raises(ValueError, match="z"):
        sense([[0, 0, 0]], np.eye(4), [0.1, -0.1, 0.1])
    with pytest.raises(ValueError, match="points"):
        sense([[0, 0, np.nan]], np.eye(4), 0.1)
    with pytest.raises(ValueError, match="directions"):
        sense([[0, 0, 0]], np.eye(4), 0.1, directions=("w",))


def test_pixel_of_matches_sense():
    T = np.eye(4)
    img = sense([[-0.033, 0.041, 0.0]], T, 0.1, n=20)
    r, c = pixel_of([-0.033, 0.041], 0.1, 20)
    assert img[0, int(r), int(c)] > 0


def test_position_level_offsets_fill_the_range_in_output_order():
    lv = position_level([0.36, 0.36, 0.2], [0.36, 0.36, 0.16], (4, 4, 4))
    assert lv.output_shape == (4, 4, 4) and lv.n_actions == 64
    xs = sorted(set(np.round(lv.offsets[:, 0, 3], 9)))
    assert np.allclose(xs, [-0.135, -0.045, 0.045, 0.135])           # cell centres of 9 cm cells
    # output index (k_z, i_x, j_y) -> a = (k_z * 4 + i_x) * 4 + j_y
    a = (2 * 4 + 1) * 4 + 3
    assert np.allclose(lv.offsets[a, :3, 3], [-0.045, 0.135, 0.02])
    assert np.allclose(lv.spacing, [0.09, 0.09, 0.04])


def test_rotation_and_choice_levels():
    lv = rotation_level(0.1, "z", np.pi, 6)
    angles = np.arctan2(lv.offsets[:, 1, 0], lv.offsets[:, 0, 0])
    assert np.allclose(angles, cell_centres(np.pi, 6))              # +-75, +-45, +-15 degrees
    ch = choice_level(0.1, np.stack([np.eye(3), rotation_about_x(np.pi)[:3, :3]]))
    assert ch.n_actions == 2 and np.allclose(ch.offsets[1][:3, :3], rotation_about_x(np.pi)[:3, :3])


def test_effector_pose_composes_offsets_from_t1():
    lv1 = position_level(0.36, [0.36, 0.36, 0.16], (4, 4, 4))
    lv2 = position_level(0.09, [0.09, 0.09, 0.04], (4, 4, 4))
    T1 = translation([0.02, 0.0, 0.08]) @ DOWN
    h = Hierarchy((lv1, lv2), (lv1, lv2), T1)
    a1, a2 = (0 * 4 + 3) * 4 + 0, (3 * 4 + 0) * 4 + 1
    T = h.effector_pose([a1, a2])
    # sensor x = world x, sensor y = -world y, sensor z = -world z
    expect = [0.02 + 0.135 - 0.03375, 0.0 + 0.135 - (-0.01125), 0.08 - (-0.06) - 0.015]
    assert np.allclose(T[:3, 3], expect)
    assert np.allclose(T[:3, :3], DOWN[:3, :3])


def test_parameter_rule_reproduces_the_pegs_settings():
    p = hsa_parameters([0.36, 0.36, 0.36], 0.005625, n=4, min_view=[0.09, 0.09, 0.0])
    assert p.L == 3                                                  # log_4(64) = 3
    assert np.allclose(p.d[:, 0], [0.36, 0.09, 0.0225])              # Table 5.3 "ideal" ranges
    assert np.allclose(p.z[:, 0], [0.36, 0.09, 0.09])                # and box sizes
    assert p.outputs_per_stage == 192 and np.allclose(p.precision, 0.005625)
    assert flat_samples([0.36, 0.36, 0.36], 0.005625) == 262_144     # Sec. 5.3.2's 4^9


def test_parameter_rule_levels_follow_the_largest_ratio():
    assert hsa_parameters([1.0, 0.1, 0.1], 0.01, n=10).L == 2         # 100 along x needs two divisions
    assert hsa_parameters([1.0, 0.1, 0.1], 0.0099, n=10).L == 3
    assert hsa_parameters(0.1, 0.5, n=4).L == 1                       # already finer: one decision
    with pytest.raises(ValueError, match="n"):
        hsa_parameters(1.0, 0.1, n=1)


def test_sample_counts_of_sec_522():
    naive, L, hsa = volume_samples(1.0, 1e-9)                        # 1 m^3 at 1 mm^3
    assert (naive, L, hsa) == (10 ** 9, 10, 80)
    assert hierarchical_samples(1.0, 0.001, n=2) == (10, 80)
    assert rotation_samples(1.0) == 360 ** 3                          # Sec. 5.2.4: with 10^9 positions ~ 10^17


def test_shifted_senses_equal_one_sense_per_shift():
    from pptutor.hsa.sense import sense_shifted
    rng = np.random.default_rng(8)
    pts = rng.uniform(-0.1, 0.1, (400, 3)) + [0, 0, 0.1]
    T = translation([0.01, 0.0, 0.12]) @ DOWN
    shifts = rng.uniform(-0.05, 0.05, (20, 3))
    z = np.array([0.09, 0.09, 0.2])
    many = sense_shifted(pts, T, shifts, z, 16, ("z", "x"), table_z=0.0)
    for k, sh in enumerate(shifts):
        one = sense(pts, T @ translation(sh), z, 16, ("z", "x"), table_z=0.0)
        assert np.max(np.abs(many[k] - one)) < 1e-6
