"""The chapter 05 checks pass correct answers and catch typical wrong ones (in-process)."""
import numpy as np
from scipy.spatial import cKDTree

from pptutor.grading import seeing_3d
from pptutor.grading.local import grade_namespace


def good_transform(T, points):
    T, points = np.asarray(T, float), np.asarray(points, float)
    return points @ T[:3, :3].T + T[:3, 3]


def good_crop(size, points, strict=False):
    half, points = 0.5 * np.asarray(size, float), np.asarray(points, float)
    inside = np.all((points > -half) & (points < half) if strict else (points >= -half) & (points <= half), axis=1)
    idx = np.flatnonzero(inside)
    return points[idx], idx


def good_height_map(size, points, shape=(60, 60), cells=None, flip_v=False):
    """A loop written from Alg B.3 lines 4-9; ``cells`` replaces n - 1 by n, ``flip_v`` drops the 1 -."""
    d = np.asarray(size, float)
    nx, ny = shape
    mx, my = (nx - 1, ny - 1) if cells is None else cells(nx, ny)
    image = np.zeros((nx, ny))
    for x, y, z in np.asarray(points, float):
        j = min(int(np.floor((x + 0.5 * d[0]) * mx / d[0])), nx - 1)
        k = min(int(np.floor((y + 0.5 * d[1]) * my / d[1])), ny - 1)
        v = (z + 0.5 * d[2]) / d[2] if flip_v else 1 - (z + 0.5 * d[2]) / d[2]
        if v > image[j, k]:
            image[j, k] = v
    return image


def good_normals(points, k, viewpoint, which=0, orient=True):
    points = np.asarray(points, float)
    _, nbr = cKDTree(points).query(points, k=k)
    q = points[nbr] - points[nbr].mean(axis=1, keepdims=True)
    normals = np.linalg.eigh(np.einsum("nki,nkj->nij", q, q))[1][:, :, which]
    if orient:
        flip = np.einsum("ij,ij->i", normals, np.asarray(viewpoint, float) - points) < 0
        normals[flip] *= -1
    return normals / np.linalg.norm(normals, axis=1, keepdims=True)


GOOD = {"transform": good_transform, "crop": good_crop, "height_map": good_height_map,
        "estimate_normals": good_normals}


def scores(**overrides):
    ns = dict(GOOD)
    ns.update(overrides)
    results = grade_namespace(seeing_3d, ns, seed=0)
    return {r.name: r.points for r in results}


def test_correct_answers_score_full_marks():
    got = scores()
    assert sum(got.values()) == 9, got
    assert seeing_3d.NOTEBOOK == "05_seeing_in_3d"


def test_transposed_rotation_fails():
    def transposed(T, points):
        T = np.asarray(T, float)
        return np.asarray(points, float) @ T[:3, :3] + T[:3, 3]

    assert scores(transform=transposed)["transform_random"] == 0


def test_exclusive_crop_bounds_fail():
    assert scores(crop=lambda size, points: good_crop(size, points, strict=True))["crop_random"] == 0


def test_height_map_with_n_cells_or_without_one_minus_fails():
    with_n = scores(height_map=lambda s, p, shape=(60, 60): good_height_map(s, p, shape, cells=lambda a, b: (a, b)))
    assert with_n["height_map_random"] == 0          # the hand-worked point lands in the same cell either way
    flipped = scores(height_map=lambda s, p, shape=(60, 60): good_height_map(s, p, shape, flip_v=True))
    assert flipped["height_map_hand_worked"] == 0 and flipped["height_map_random"] == 0


def test_normals_from_the_wrong_eigenvector_or_unoriented_fail():
    assert scores(estimate_normals=lambda p, k, v: good_normals(p, k, v, which=2))["normals_on_cylinder"] == 0
    assert scores(estimate_normals=lambda p, k, v: good_normals(p, k, v, orient=False))["normals_on_cylinder"] == 0
