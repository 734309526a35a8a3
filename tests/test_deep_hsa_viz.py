"""pptutor.viz.hsa_images: the drawn numbers (extents in cm, the offset range, the chosen sample) from the data."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

from pptutor.envs.sme_pegs import pegs_hierarchy  # noqa: E402
from pptutor.viz.hsa_images import draw_level, draw_views, image_extent  # noqa: E402


def test_extent_is_the_box_in_cm_for_each_view():
    z = [0.36, 0.12, 0.30]
    assert image_extent(z, "z") == [-6.0, 6.0, 18.0, -18.0]            # columns y, rows x
    assert np.allclose(image_extent(z, "y"), [-15.0, 15.0, 18.0, -18.0])    # columns z, rows x
    assert np.allclose(image_extent(z, "x"), [-15.0, 15.0, 6.0, -6.0])      # columns z, rows y


def test_level_drawing_marks_its_range_and_choice():
    h = pegs_hierarchy(3)
    level = h.grasp[1]                                     # 9 cm range, 4 x 4 x 4 samples
    chosen = 37
    fig, ax = plt.subplots()
    draw_level(ax, np.zeros((h.n_px, h.n_px)), level, chosen=chosen)
    rect = next(p for p in ax.patches if isinstance(p, Rectangle))
    assert np.isclose(rect.get_width(), 100 * level.d[1]) and np.isclose(rect.get_height(), 100 * level.d[0])
    cross = ax.lines[0]
    off = 100 * level.offsets[chosen, :3, 3]
    assert np.isclose(cross.get_xdata()[0], off[1]) and np.isclose(cross.get_ydata()[0], off[0])
    assert abs(off[0]) <= 50 * level.d[0] and abs(off[1]) <= 50 * level.d[1]     # inside the drawn range
    assert ax.get_xlabel() == "sensor y (cm)" and ax.get_ylabel() == "sensor x (cm)"
    plt.close(fig)


def test_three_views_are_labelled_by_their_axes():
    fig, axes = plt.subplots(1, 3)
    draw_views(axes, np.zeros((3, 8, 8)), [0.2, 0.2, 0.2])
    assert [a.get_xlabel() for a in axes] == ["sensor y (cm)", "sensor z (cm)", "sensor z (cm)"]
    assert [a.get_ylabel() for a in axes] == ["sensor x (cm)", "sensor x (cm)", "sensor y (cm)"]
    plt.close(fig)
