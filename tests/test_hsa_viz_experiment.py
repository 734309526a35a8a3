"""Attention pictures (Fig 5.6 idea) and the reduced run of the pegs-on-disks experiment script."""
import json

import matplotlib
import numpy as np

matplotlib.use("Agg")

from pptutor.envs.pegs_tabular import cell_index  # noqa: E402
from pptutor.experiments.pegs_tabular import main, run  # noqa: E402
from pptutor.viz.pegs_attention import attention_frames, attention_widget, plot_attention  # noqa: E402


def test_frames_zoom_onto_the_target_cell():
    m = 8
    peg, disk = int(cell_index([6, 1, 5], m)), int(cell_index([1, 6, 2], m))
    frames = attention_frames([peg], [disk], peg, m)
    assert [f["side"] for f in frames] == [8, 4, 2]
    assert frames[-1]["chosen_corner"].tolist() == [6, 1, 5] and frames[-1]["chosen_side"] == 1
    for f in frames:  # the peg is always inside the chosen octant, so G_p lights it
        assert f["summaries"][f["action"], 0]
    assert not frames[0]["summaries"][frames[0]["action"], 1]   # the disk is elsewhere


def test_plot_and_widget_build_without_a_browser():
    fig = plot_attention([3], [60], 3, 4)
    assert len(fig.axes) == 2
    w = attention_widget([3], [60], 60, 4)
    slider = w.children[0]
    slider.value = 2
    assert slider.max == 2


def test_quick_experiment_writes_small_results(tmp_path):
    assert main(["--quick", "--out", str(tmp_path)]) == 0
    meta = json.loads((tmp_path / "pegs_tabular_quick.json").read_text())
    data = np.load(tmp_path / "pegs_tabular_quick.npz")
    assert set(meta["runs"]) == {"standard", "faulty", "lookahead", "deictic"}
    assert set(meta["small_runs"]) == {"standard", "faulty"}
    assert data["standard_segments"].shape[0] == len(meta["seeds"]) == 2
    assert data["small_faulty_segments"].shape == (2, 2)                   # 2 seeds x 2 segments of 1000
    assert all(q["holds"] for q in meta["q_star"] if q["variant"] == "standard")
    assert all(p["reaches_optimum"] for p in meta["two_peg_policy"])
    assert meta["command"].endswith("--quick") and meta["version"]["pptutor"] and meta["wall_seconds"] > 0
    assert (tmp_path / "pegs_tabular_quick.npz").stat().st_size < 100_000


def test_run_records_the_seeds_it_was_given(tmp_path):
    meta = run(quick=True, out=tmp_path, seeds=[3])
    assert meta["seeds"] == [3] and meta["command"].endswith("--quick --seeds 3")
    assert len(meta["runs"]["standard"]["final_per_seed"]) == 1
