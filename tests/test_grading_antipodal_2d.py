"""The chapter 04 checks pass correct answers and catch typical wrong ones (in-process)."""
import numpy as np
from scipy.special import ndtr

from pptutor.geometry.antipodal import grasp_quality
from pptutor.geometry.placement import hull_faces, support_margin
from pptutor.grading import antipodal_2d
from pptutor.grading.local import grade_namespace


def good_gq(p1, n1, p2, n2, half_angle, sigma):
    return float(grasp_quality(p1, n1, p2, n2, half_angle, sigma))


def good_margins(vertices, com):
    faces = hull_faces(np.asarray(vertices, float))
    return (np.array([f.normal for f in faces]),
            np.array([support_margin(vertices, com, f) for f in faces]))


def good_rigid(palm, obj, tol_shift, tol_turn):
    palm, obj = np.asarray(palm, float), np.asarray(obj, float)
    c, s = np.cos(palm[:, 2]), np.sin(palm[:, 2])
    d = obj[:, :2] - palm[:, :2]
    local = np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], axis=1)
    turn = np.angle(np.exp(1j * (obj[:, 2] - palm[:, 2] - obj[0, 2] + palm[0, 2])))
    return bool(np.all(np.linalg.norm(local - local[0], axis=1) <= tol_shift) and np.all(np.abs(turn) <= tol_turn))


GOOD = {"grasp_quality_2d": good_gq, "placement_margins": good_margins, "is_rigid": good_rigid}


def scores(**overrides):
    ns = dict(GOOD)
    ns.update(overrides)
    results = grade_namespace(antipodal_2d, ns, seed=0)
    return {r.name: r.points for r in results}


def test_correct_answers_score_full_marks():
    got = scores()
    assert sum(got.values()) == 9, got
    assert antipodal_2d.NOTEBOOK == "04_antipodal_2d"


def test_gq_without_truncation_or_with_outward_normals_fails():
    def untruncated(p1, n1, p2, n2, half_angle, sigma):
        d = (np.asarray(p2) - p1) / np.linalg.norm(np.asarray(p2) - p1)
        t1, t2 = np.arccos(np.clip(-d @ n1, -1, 1)), np.arccos(np.clip(d @ n2, -1, 1))
        return float(ndtr((half_angle - t1) / sigma) * ndtr((half_angle - t2) / sigma))

    def outward(p1, n1, p2, n2, half_angle, sigma):
        return good_gq(p1, -np.asarray(n1, float), p2, -np.asarray(n2, float), half_angle, sigma)

    assert scores(grasp_quality_2d=untruncated)["gq_random"] == 0
    assert scores(grasp_quality_2d=outward)["gq_hand_worked"] == 0


def test_margins_wrong_variants_fail():
    def only_stable(vertices, com):
        n, m = good_margins(vertices, com)
        return n[m > 0], m[m > 0]

    def absolute(vertices, com):
        n, m = good_margins(vertices, com)
        return n, np.abs(m)

    def inward_normals(vertices, com):
        n, m = good_margins(vertices, com)
        return -n, m

    for wrong in (only_stable, absolute, inward_normals):
        got = scores(placement_margins=wrong)
        assert got["margins_hand_worked"] == 0, wrong.__name__


def test_rigid_wrong_variants_fail():
    def world_frame(palm, obj, tol_shift, tol_turn):   # ignores the palm entirely
        obj = np.asarray(obj, float)
        return bool(np.all(np.linalg.norm(obj[:, :2] - obj[0, :2], axis=1) <= tol_shift))

    def no_wrap(palm, obj, tol_shift, tol_turn):
        palm, obj = np.asarray(palm, float), np.asarray(obj, float)
        rel = obj[:, 2] - palm[:, 2]
        return good_rigid(palm, obj, tol_shift, tol_turn) and bool(np.all(np.abs(rel - rel[0]) <= tol_turn))

    assert scores(is_rigid=world_frame)["rigid_hand_worked"] == 0
    assert scores(is_rigid=no_wrap)["rigid_hand_worked"] == 0


def test_hull_order_does_not_matter():
    def reversed_order(vertices, com):
        n, m = good_margins(vertices, com)
        return n[::-1], m[::-1]

    assert sum(scores(placement_margins=reversed_order).values()) == 9
