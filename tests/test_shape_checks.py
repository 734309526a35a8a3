"""Antipodal grasps and stable places on arbitrary shapes (Defs 2.4-2.5, Sec. 6.4.2), hand-worked on a box."""
import numpy as np
import pytest

from pptutor.geometry.transforms import rotation_about_x, rotation_about_z, translation
from pptutor.planning.shape_checks import antipodal_on_shape, place_contacts, stable_at, stable_on_table


def box_cloud(ex=0.04, ey=0.03, ez=0.06, n=12):
    """Points and outward normals on the six faces of an axis-aligned box resting on z = 0."""
    pts, nrm = [], []
    g = np.linspace(-0.5, 0.5, n)
    A, B = np.meshgrid(g, g)
    A, B = A.ravel(), B.ravel()
    e = np.array([ex, ey, ez])
    for axis in range(3):
        for sign in (-1, 1):
            o = [k for k in range(3) if k != axis]
            p = np.zeros((len(A), 3))
            p[:, axis] = sign * 0.5
            p[:, o[0]], p[:, o[1]] = A, B
            pts.append(p * e)
            nn = np.zeros((len(A), 3))
            nn[:, axis] = sign
            nrm.append(nn)
    pts = np.concatenate(pts) + [0, 0, ez / 2]
    return pts, np.concatenate(nrm)


def hand_closing_along_x(angle_deg=0.0, z=0.03):
    """TCP at the box centre, closing (y axis of the hand) along world x turned by angle about z."""
    T = np.eye(4)
    T[:3, :3] = np.column_stack([[0, 0, 1], [1, 0, 0], [0, 1, 0]])   # x_h up, y_h along +x, z_h along +y
    assert np.linalg.det(T[:3, :3]) == pytest.approx(1.0)
    return translation([0, 0, z]) @ rotation_about_z(np.radians(angle_deg)) @ T


def test_closing_across_parallel_faces_is_antipodal():
    pts, nrm = box_cloud()
    assert antipodal_on_shape(hand_closing_along_x()[None], pts, nrm)[0]


def test_turning_the_hand_past_the_cone_breaks_it():
    pts, nrm = box_cloud(0.04, 0.04, 0.06)
    # closing along the box diagonal: the pads touch two edges/faces at 45 deg > 12 deg
    assert not antipodal_on_shape(hand_closing_along_x(45.0)[None], pts, nrm)[0]
    # a small turn (5 deg) keeps the line inside the 12 deg cones
    assert antipodal_on_shape(hand_closing_along_x(5.0)[None], pts, nrm)[0]


def test_hand_away_from_the_object_holds_nothing():
    pts, nrm = box_cloud()
    assert not antipodal_on_shape((translation([0.3, 0, 0]) @ hand_closing_along_x())[None], pts, nrm)[0]


def test_box_on_its_face_is_stable_and_shifted_com_is_not():
    pts, _ = box_cloud()
    assert stable_on_table(pts, np.array([0.0, 0.0, 0.03]))
    assert stable_on_table(pts, np.array([0.019, 0.0, 0.03]))          # 1 mm inside the 2 cm half-width
    assert not stable_on_table(pts, np.array([0.021, 0.0, 0.03]))      # 1 mm outside
    assert not stable_on_table(pts, np.array([0.019, 0.0, 0.03]), margin=0.002)


def test_stable_at_turns_the_cloud_first():
    pts, _ = box_cloud(0.04, 0.03, 0.06)
    # lying on a side face (turned 90 deg about x): still a box face down, stable
    assert stable_at(rotation_about_x(np.pi / 2), pts)
    # standing on an edge (turned 45 deg about x): support is a line, not a face
    assert not stable_at(rotation_about_x(np.pi / 4), pts)


def test_place_contacts_span_the_support_face():
    pts, _ = box_cloud(0.04, 0.03, 0.06)
    idx = place_contacts(np.eye(4), pts)
    assert len(idx) == 3 and np.all(pts[idx, 2] == pytest.approx(0.0))
    q = pts[idx, :2]
    area = 0.5 * abs((q[1, 0] - q[0, 0]) * (q[2, 1] - q[0, 1]) - (q[1, 1] - q[0, 1]) * (q[2, 0] - q[0, 0]))
    assert area == pytest.approx(0.5 * 0.04 * 0.03, rel=1e-9)           # half the rectangle: three corners


def test_a_noisy_box_keeps_its_faces_with_a_flatness_tolerance():
    from pptutor.planning.regrasp_samplers import support_faces
    pts, _ = box_cloud(0.05, 0.04, 0.06, n=10)
    noisy = pts + np.random.default_rng(0).normal(scale=0.0007, size=pts.shape)
    com = pts.mean(0)
    assert len(support_faces(pts, com)) == 6                        # exact faces
    assert len(support_faces(noisy, com)) < 6                       # noise breaks coplanarity
    faces = support_faces(noisy, com, flat_tol=0.003)
    assert len(faces) == 6
    assert {tuple(np.round(f.normal).astype(int)) for f in faces} == {
        (1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)}
