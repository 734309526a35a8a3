"""Grasp and temporary-place samplers of the regrasp planner (Alg 6.1 lines 3-4, Defs 2.4-2.5)."""
import numpy as np
import pytest

from pptutor.geometry.antipodal import REGRASP_CONE_HALF_ANGLE
from pptutor.grasping.hand import HandGeometry, in_box
from pptutor.planning.regrasp_samplers import (antipodal_pairs, grasp_pose, place_on_face, sample_grasps,
                                               sample_temporary_places, support_faces)


def box_cloud(size=(0.04, 0.06, 0.08), n=6, centre=(0.0, 0.0, 0.0)):
    """Points on a grid on each face of an axis-aligned box, with outward normals."""
    h = np.asarray(size) / 2
    pts, nrm = [], []
    g = (np.arange(n) + 0.5) / n * 2 - 1          # interior grid, no edge points
    for axis in range(3):
        u, v = [a for a in range(3) if a != axis]
        for sign in (-1.0, 1.0):
            for a in g:
                for b in g:
                    p = np.zeros(3)
                    p[axis], p[u], p[v] = sign * h[axis], a * h[u], b * h[v]
                    pts.append(p + centre)
                    nrm.append(np.eye(3)[axis] * sign)
    return np.array(pts), np.array(nrm)


def test_box_pairs_join_opposite_faces_straight_across():
    pts, nrm = box_cloud()
    pairs = antipodal_pairs(pts, nrm)
    assert len(pairs) > 0
    for i, j in pairs:
        # opposite faces: normals are negatives of each other
        assert np.allclose(nrm[i], -nrm[j])
        d = pts[j] - pts[i]
        ang = np.degrees(np.arccos(abs(d @ nrm[i]) / np.linalg.norm(d)))
        assert ang <= 12.0 + 1e-9
    # the widest pairs (8 cm, across z) still fit the 8.5 cm opening
    widths = np.linalg.norm(pts[pairs[:, 1]] - pts[pairs[:, 0]], axis=1)
    assert widths.max() <= 0.085
    # every point straight across from another (same grid position on the opposite face) is paired
    straight = {(int(i), int(j)) for i, j in pairs if np.allclose(np.cross(pts[j] - pts[i], nrm[i]), 0)}
    assert len(straight) == 3 * 36


def test_pairs_wider_than_the_hand_are_dropped():
    pts, nrm = box_cloud(size=(0.04, 0.06, 0.10))
    pairs = antipodal_pairs(pts, nrm)
    assert not any(abs(nrm[i][2]) == 1 for i, _ in pairs)     # 10 cm across z > 8.5 cm opening


def test_sampled_grasps_close_across_antipodal_contacts_without_collision():
    pts, nrm = box_cloud()
    hand = HandGeometry()
    g = sample_grasps(pts, nrm, np.random.default_rng(3), 80)
    assert 0 < len(g) <= 80
    lo, hi = hand.boxes()["closing"]
    for T, (l, r) in zip(g.poses, g.contacts):
        R = T[:3, :3]
        assert np.allclose(R.T @ R, np.eye(3), atol=1e-9) and np.isclose(np.linalg.det(R), 1.0)
        local = (pts - T[:3, 3]) @ R
        for name in ("left", "right", "palm"):
            b_lo, b_hi = hand.boxes()[name]
            assert not np.any(in_box(local, b_lo + 1e-9, b_hi - 1e-9)), name
        assert in_box(local[l], lo, hi) and in_box(local[r], lo, hi)
        assert local[l, 1] < local[r, 1]                          # left pad at -y
        d = pts[r] - pts[l]
        for p, n, sign in ((l, nrm[l], 1.0), (r, nrm[r], -1.0)):   # Def 2.4 at the real contacts
            cos = -(sign * d) @ n / np.linalg.norm(d)
            assert cos >= np.cos(REGRASP_CONE_HALF_ANGLE) - 1e-9


def test_grasp_sampling_uses_only_its_rng():
    pts, nrm = box_cloud()
    a = sample_grasps(pts, nrm, np.random.default_rng(5), 30)
    np.random.seed(123)
    np.random.random(10)
    b = sample_grasps(pts, nrm, np.random.default_rng(5), 30)
    assert np.array_equal(a.poses, b.poses) and np.array_equal(a.contacts, b.contacts)


def test_grasp_pose_centres_between_contacts_and_closes_along_them():
    pl, pr = np.array([0.0, 0.0, 0.0]), np.array([0.05, 0.0, 0.0])
    T = grasp_pose(pl, pr, 1.0, 0.01)
    assert np.allclose(T[:3, 1], [1, 0, 0])
    assert np.isclose(T[:3, 2] @ [1, 0, 0], 0.0)
    assert np.allclose(T[:3, 3], [0.025, 0, 0] + 0.01 * T[:3, 2])


def test_centred_box_rests_on_all_six_faces_and_an_offset_com_loses_one():
    pts, nrm = box_cloud()
    faces = support_faces(pts)
    assert {tuple(np.round(f.normal).astype(int)) for f in faces} == {
        (1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)}
    # COM 1 mm inside the +x face border (x = 0.019 of half-width 0.02): faces +-y and +-z now have
    # the COM projection 1 mm from their edge (less than the 5 mm margin); +-x faces keep it central
    faces = support_faces(pts, com=np.array([0.019, 0.0, 0.0]))
    assert {tuple(np.round(f.normal).astype(int)) for f in faces} == {(1, 0, 0), (-1, 0, 0)}


def test_place_turns_the_face_down_onto_the_table_with_com_over_the_spot():
    pts, nrm = box_cloud(centre=(0.3, -0.1, 0.2))
    for normal in np.eye(3).tolist() + (-np.eye(3)).tolist():
        X = place_on_face(pts, normal, 0.7, (0.05, 0.35))
        R = X[:3, :3]
        assert np.allclose(R @ normal, [0, 0, -1], atol=1e-12)
        moved = pts @ R.T + X[:3, 3]
        assert abs(moved[:, 2].min()) < 1e-12
        assert np.allclose(moved.mean(axis=0)[:2], [0.05, 0.35], atol=1e-12)
        # the points of the face that was chosen are now all on the table
        on_face = np.isclose(nrm @ normal, 1.0)
        assert np.allclose(moved[on_face, 2], 0.0, atol=1e-12)


def test_temporary_places_are_stable_faces_down_with_random_yaw():
    pts, nrm = box_cloud()
    P = sample_temporary_places(pts, np.random.default_rng(0), 12, (0.0, 0.3))
    assert len(P) == 12 and len(P.support) == 12
    yaws = set()
    for X, idx in zip(P.transforms, P.support):
        moved = pts[list(idx)] @ X[:3, :3].T + X[:3, 3]
        assert np.allclose(moved[:, 2], 0.0, atol=1e-12)
        yaws.add(round(float(np.arctan2(X[1, 0], X[0, 0])), 6))
    assert len(yaws) > 6


def test_bad_inputs_name_the_argument():
    pts, nrm = box_cloud()
    with pytest.raises(ValueError, match="normals"):
        antipodal_pairs(pts, nrm * 2)
    with pytest.raises(TypeError, match="rng"):
        sample_grasps(pts, nrm, None, 5)
    with pytest.raises(ValueError, match="n_samples"):
        sample_temporary_places(pts, np.random.default_rng(0), -1, (0, 0))
