"""pptutor.experiments.deep_hsa in its quick setting: train, store, resume, evaluate, summarise, CLI."""
import json

import numpy as np
import pytest
import torch

from pptutor.experiments import deep_hsa as exp

torch.set_num_threads(1)


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("deep_hsa")
    rec = exp.run(quick=True, out=d, seeds=[0], checkpoints=d, work=d / "work")
    return d, rec


def test_quick_run_writes_checkpoint_curve_and_summary(quick_run):
    d, rec = quick_run
    stem = "deep_hsa_pegs_L3_standard_ideal_quick_s0"
    assert (d / f"{stem}.pt").stat().st_size < 5 * 2 ** 20
    curve = json.loads((d / f"{stem}.json").read_text())
    assert curve["seed"] == 0 and curve["command"].startswith("python -m pptutor.experiments.deep_hsa")
    assert len(curve["return_segments"]) >= 1 and curve["outputs_per_stage"] == 192
    assert {"pptutor", "git_commit"} <= set(curve["version"])
    res = rec["results"]["pegs_L3_standard_ideal"]
    for key in ("mean_return", "grasp_success", "place_success", "n", "return_mean_std"):
        assert key in res
    assert res["n"] == rec["eval_episodes"] and (d / "deep_hsa_quick.json").exists()
    assert (d / "work" / f"{stem}.state.pt").exists()                 # resumable state


def test_evaluate_is_greedy_and_repeatable(quick_run):
    d, _ = quick_run
    a = exp.evaluate("pegs", seeds=range(3), quick=True, checkpoints=d)
    b = exp.evaluate("pegs", seeds=range(3), quick=True, checkpoints=d)
    assert a["n"] == 3 and a["mean_return"] == b["mean_return"]
    assert 0.0 <= a["grasp_success"] <= 1.0 and a["grasp_n"] >= 3 * 2
    assert -4.0 <= a["mean_return"] <= 4.0
    assert a["repeated_failures"] == sum(r["repeated_failures"] for r in a["per_policy"])
    assert 0 <= a["repeated_failures"] <= a["grasp_n"] - a["grasp_k"]      # only failed grasps can repeat


def test_missing_policy_names_the_command(tmp_path):
    with pytest.raises(FileNotFoundError, match="python -m pptutor.experiments.deep_hsa"):
        exp.evaluate("pegs", seeds=range(2), levels=2, checkpoints=tmp_path)


def test_config_checks():
    assert exp.config("pegs", levels=1)["name"] == "pegs_L1_standard_ideal"
    assert exp.config("bottles", clutter=True)["name"] == "bottles_clutter"
    with pytest.raises(ValueError):
        exp.config("bottles", variant="lookahead")
    with pytest.raises(ValueError):
        exp.config("pegs", levels=4)


def test_cli_trains_one_seed_and_resumes(tmp_path):
    args = ["--domain", "pegs", "--levels", "3", "--seed", "1", "--quick", "--out", str(tmp_path),
            "--checkpoints", str(tmp_path), "--work", str(tmp_path)]
    assert exp.main(args) == 0
    first = json.loads((tmp_path / "deep_hsa_pegs_L3_standard_ideal_quick_s1.json").read_text())
    assert exp.main(args) == 0                                          # finished state: nothing left to train
    again = json.loads((tmp_path / "deep_hsa_pegs_L3_standard_ideal_quick_s1.json").read_text())
    assert again["return_segments"] == first["return_segments"]
    assert np.isfinite(first["wall_seconds"])


def test_stop_at_snapshot_is_the_full_run_cut_at_that_episode(quick_run, tmp_path):
    """--stop-at replays the full schedule's first episodes: cut at the last one, the weights are the final ones."""
    d, _ = quick_run
    episodes = exp.QUICK["episodes"]
    rec = exp.train_one(exp.config("pegs"), 0, quick=True, out=tmp_path, checkpoints=tmp_path, work=tmp_path,
                        show_progress=False, stop_at=episodes)
    full = torch.load(d / "deep_hsa_pegs_L3_standard_ideal_quick_s0.pt", weights_only=False)["agent"]["networks"]
    cut = torch.load(tmp_path / rec["snapshot"], weights_only=False)
    assert cut["episode"] == episodes
    for key, net in full.items():
        for name, w in net.items():
            assert torch.equal(w, cut["agent"]["networks"][key][name]), (key, name)
    curve = json.loads((tmp_path / f"deep_hsa_pegs_L3_standard_ideal_quick_s0_e{episodes}.json").read_text())
    assert curve["stop_at"] == episodes and curve["command"].endswith(f"--stop-at {episodes}")
    with pytest.raises(ValueError):
        exp.train_one(exp.config("pegs"), 0, quick=True, out=tmp_path, checkpoints=tmp_path, work=tmp_path,
                      show_progress=False, stop_at=episodes + 1)


def test_summary_only_merges_one_entry(quick_run):
    d, rec = quick_run
    before = json.loads((d / "deep_hsa_quick.json").read_text())
    exp.main(["--summary", "--quick", "--only", "pegs_L3_standard_ideal@top10", "--out", str(d),
              "--checkpoints", str(d), "--work", str(d / "work")])
    after = json.loads((d / "deep_hsa_quick.json").read_text())
    assert after["results"]["pegs_L3_standard_ideal"] == before["results"]["pegs_L3_standard_ideal"]
    assert "pegs_L3_standard_ideal@top10" in after["results"]
    assert after["updates"][-1]["entries"] == ["pegs_L3_standard_ideal@top10"]
    with pytest.raises(ValueError, match="only"):
        exp.run(quick=True, out=d, checkpoints=d, work=d / "work", only=["pegs_L2_standard_ideal"])
