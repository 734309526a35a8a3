"""Shape primitives of Sec. 4.2.2: k-means, the most isolated cluster, the MLESAC cylinder, the up rule."""
import numpy as np
import pytest

from pptutor.perception.cylinder_fit import (Cylinder, cylinder_residuals, fit_cylinder, kmeans,
                                             most_isolated_cluster, up_axis)


def _cylinder_cloud(rng, centre, axis, radius, height, n=1500, noise=0.0005, arc=np.pi):
    """Points on the visible part (``arc`` radians) of a cylinder's side, with outward normals."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    u = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(a, u)
    phi = rng.uniform(0, arc, n)
    s = rng.uniform(-height / 2, height / 2, n)
    nrm = np.outer(np.cos(phi), u) + np.outer(np.sin(phi), v)
    pts = np.asarray(centre) + np.outer(s, a) + radius * nrm + rng.normal(0, noise, (n, 3))
    return pts, nrm


def test_kmeans_separates_far_blobs_and_finds_the_isolated_one():
    rng = np.random.default_rng(0)
    centres = np.array([[0.0, 0, 0], [0.1, 0, 0], [0.0, 0.1, 0], [1.0, 1.0, 0]])
    pts = np.concatenate([c + rng.normal(0, 0.01, (100, 3)) for c in centres])
    truth = np.repeat(np.arange(4), 100)
    labels, found = kmeans(pts, 4, np.random.default_rng(1))
    # every true blob maps onto exactly one cluster
    assert all(len(set(labels[truth == k])) == 1 for k in range(4))
    assert len(set(labels)) == 4
    iso = most_isolated_cluster(found)
    assert np.linalg.norm(found[iso] - centres[3]) < 0.02


def test_most_isolated_cluster_by_hand():
    c = np.array([[0.0, 0, 0], [1.0, 0, 0], [1.2, 0, 0], [5.0, 0, 0]])
    assert most_isolated_cluster(c) == 3          # nearest neighbour 3.8 m away
    assert most_isolated_cluster(c[:1]) == 0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_mlesac_recovers_a_cylinder_among_outliers(seed):
    rng = np.random.default_rng(seed)
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    centre, radius, height = rng.uniform(-0.2, 0.2, 3), rng.uniform(0.02, 0.04), rng.uniform(0.1, 0.2)
    pts, nrm = _cylinder_cloud(rng, centre, axis, radius, height)
    junk = centre + rng.uniform(-0.15, 0.15, (300, 3))     # 17 % outliers with random normals
    jn = rng.normal(size=(300, 3))
    jn /= np.linalg.norm(jn, axis=1, keepdims=True)
    cyl = fit_cylinder(np.vstack([pts, junk]), np.vstack([nrm, jn]), np.random.default_rng(seed))
    assert np.degrees(np.arccos(min(1.0, abs(cyl.axis @ axis)))) < 3.0
    assert abs(cyl.radius - radius) < 0.002
    assert abs(cyl.height - height) < 0.02
    # the centre lies on the true axis, near the middle of the side
    off = cyl.centre - centre
    assert np.linalg.norm(off - (off @ axis) * axis) < 0.003 and abs(off @ axis) < 0.01
    assert cylinder_residuals(pts, cyl.centre, cyl.axis, cyl.radius).mean() < 0.002


def test_up_axis_points_at_the_half_with_fewer_points():
    rng = np.random.default_rng(3)
    pts, _ = _cylinder_cloud(rng, [0, 0, 0.1], [0, 0, 1], 0.03, 0.2, n=2000)
    keep = (pts[:, 2] < 0.1) | (rng.random(len(pts)) < 0.3)   # the top half is sparse, like a bottle's neck
    cyl = Cylinder(np.array([0, 0, 0.1]), np.array([0.0, 0.0, -1.0]), 0.03, 0.2, np.ones(keep.sum(), bool))
    assert up_axis(cyl, pts[keep]) @ [0, 0, 1] == pytest.approx(1.0)
    flipped = pts[keep] * [1, 1, -1] + [0, 0, 0.2]              # now the sparse half is at the bottom
    assert up_axis(cyl, flipped) @ [0, 0, 1] == pytest.approx(-1.0)


def test_bad_input_names_the_argument():
    with pytest.raises(ValueError, match="k"):
        kmeans(np.zeros((3, 3)), 4, 0)
    with pytest.raises(ValueError, match="max_distance"):
        fit_cylinder(np.random.default_rng(0).random((10, 3)), np.tile([0, 0, 1.0], (10, 1)), 0, max_distance=0)
