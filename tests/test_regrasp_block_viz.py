"""Chapter 01's 3D block views (pptutor.viz.regrasp_block): the data drawn, not pixels."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from pptutor.planning import regrasp_example as rx  # noqa: E402
from pptutor.viz.regrasp_block import GRASP_COLORS, plan_views  # noqa: E402


def test_one_panel_per_visited_placement_with_the_grasps_used_there():
    block, grasps = rx.Block(), rx.block_grasps()
    places = rx.fig22_placements(block)
    plan = rx.shortest_regrasp_sequence(rx.feasibility_table(block, grasps, places), 0, 1)
    fig = plan_views(block, places, grasps, plan, start=0)
    axes = fig.axes
    assert len(axes) == len(plan) + 1
    for ax in axes:
        assert ax.get_xlabel() == "x (cm)" and ax.get_zlabel() == "z (cm)"
        lo, hi = zip(ax.get_xlim(), ax.get_ylim(), ax.get_zlim())
        np.testing.assert_allclose(ax.get_box_aspect() / max(ax.get_box_aspect()),
                                   (np.array(hi) - lo) / max(np.array(hi) - lo))   # equal scale
    # middle panel: the grasp that placed the block and the one that picks it again (a regrasp)
    mid = axes[1]
    labels = [t.get_text() for t in mid.get_legend().get_texts()]
    assert f"placed with: {grasps[plan[0][0]].name}" in labels
    assert f"picked with: {grasps[plan[1][0]].name}" in labels
    # the finger contacts of the placing grasp, in cm, at the block's pose there
    T = rx.placement_pose(block, places[plan[0][1]])
    want = 100 * (rx.grasp_points(block, grasps[plan[0][0]])[:2] @ T[:3, :3].T + T[:3, 3])
    line = [ln for ln in mid.get_lines() if ln.get_color() == GRASP_COLORS[0]][0]
    got = np.array(line.get_data_3d()).T
    np.testing.assert_allclose(got, want, atol=1e-9)
    plt.close(fig)
