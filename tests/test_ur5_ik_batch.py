"""Vectorised closed-form UR5 IK against the configurations that generated the poses."""
import numpy as np

from pptutor.geometry.transforms import rotation_about_z, translation
from pptutor.sim import ur5_kinematics as kin
from pptutor.sim.ur5_ik_batch import fk_batch, ik_batch


def test_fk_batch_matches_the_dh_product():
    q = np.random.default_rng(0).uniform(-np.pi, np.pi, (20, 6))
    assert np.allclose(fk_batch(q), np.array([kin.fk(x) for x in q]), atol=1e-12)


def test_every_generating_configuration_is_among_the_solutions():
    rng = np.random.default_rng(1)
    q = rng.uniform(-np.pi, np.pi, (300, 6))
    q[:, 2] = rng.uniform(-2.8, 2.8, 300)          # keep away from the elbow-straight singularity
    q[:, 4] = np.sign(q[:, 4]) * rng.uniform(0.2, 2.9, 300)   # and from the wrist singularity
    base = translation([-0.45, 0.1, 0.0]) @ rotation_about_z(0.4)
    T = base @ fk_batch(q)
    sols = ik_batch(T, base)
    assert sols.shape == (300, 8, 6)
    for k in range(300):
        rows = sols[k][~np.isnan(sols[k, :, 0])]
        assert len(rows) >= 1
        assert np.allclose(base @ fk_batch(rows), T[k], atol=1e-6)     # every row reaches the pose
        d = np.abs(kin.wrap_angle(rows - q[k])).max(axis=1)
        assert d.min() < 1e-6                                          # the generator is found


def test_the_batch_finds_what_the_scalar_solver_finds():
    rng = np.random.default_rng(2)
    T = fk_batch(rng.uniform(-np.pi, np.pi, (100, 6)))
    T[:30, :3, 3] *= 2.5                                               # some out of reach
    sols = ik_batch(T)
    for k in range(100):
        rows = sols[k][~np.isnan(sols[k, :, 0])]
        ref = kin.ik(T[k])
        assert len(rows) == len(ref)
        if len(ref):
            d = np.abs(kin.wrap_angle(rows[:, None] - ref[None])).max(axis=2)
            assert np.all(d.min(axis=1) < 1e-6)


def test_far_poses_have_no_solution():
    T = translation([2.0, 0.0, 0.3])[None]
    assert np.all(np.isnan(ik_batch(T)))
