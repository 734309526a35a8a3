"""The descriptor-MDP experiment script in its quick setting: training, stored policies, evaluate()."""
import json
from pathlib import Path

from pptutor.experiments.descriptor_mdp import checkpoint_name, evaluate, run
from pptutor.paths import checkpoint_path


def test_quick_run_trains_stores_and_evaluates(tmp_path: Path):
    rep = run(quick=True, out=tmp_path, checkpoints=tmp_path, work=tmp_path / "work", scenarios=["bottles-isolation"])
    stored = json.loads((tmp_path / "descriptor_mdp_quick.json").read_text())
    assert stored["command"].endswith("--quick") and stored["library_version"]
    rec = stored["training"][checkpoint_name("bottles-isolation")]
    assert len(rec["history"]) == 2 and rec["wall_seconds"] > 0
    for lv in (False, True):
        ckpt = checkpoint_path(checkpoint_name("bottles-isolation", lv, 0, quick=True), folder=tmp_path)
        assert ckpt.exists() and ckpt.stat().st_size < 5_000_000
    methods = [(c["method"], c["trained_with"]) for c in rep["table_4_1"]["bottles-isolation"]]
    assert ("learned", "bottles-isolation") in methods and ("shape-primitives", None) in methods
    phys = json.loads((tmp_path / "descriptor_mdp_ur5_quick.json").read_text())
    assert phys["probe"]["bottles-isolation"]["method"] == "probe"
    ur5 = phys["scenarios"]["bottles-isolation"]
    assert ur5["n"] == 1 and set(ur5["summary"]["rows"]) >= {"grasp", "final placement", "entire task"}
    assert ur5["command"] == phys["command"] and ur5["command"].endswith("--quick")   # each column names its run
    # a second training seed, evaluated beside the first: both learned cells are kept, the baselines untouched
    common = dict(quick=True, out=tmp_path, checkpoints=tmp_path, work=tmp_path / "work", scenarios=["bottles-isolation"])
    run(stage="train", train_seeds=[1], variants=["std"], **common)
    run(stage="evaluate", methods=["learned"], policy_seed=1, **common)
    cells = json.loads((tmp_path / "descriptor_mdp_quick.json").read_text())["table_4_1"]["bottles-isolation"]
    learned = sorted(c["policy_seed"] for c in cells if c["method"] == "learned" and c["trained_with"] == "bottles-isolation")
    assert learned == [0, 1]
    assert [c["policy_seed"] for c in cells if c["method"] == "random"] == [None]
    assert checkpoint_path(checkpoint_name("bottles-isolation", False, 1, quick=True), folder=tmp_path).exists()
    cell = evaluate(scenario="bottles-isolation", method="random", seeds=[5], folder=tmp_path, quick=True)
    assert cell["n"] == 1 and 0 <= cell["place_success"] <= 1 and set(cell) >= {"place_success", "grasp_success", "n"}


def test_default_sizes_are_those_of_the_stored_runs():
    """A plain CLI call repeats the stored runs: same UR5 episode counts, same Alg 4.2 sizes as recorded."""
    from pptutor.experiments.descriptor_mdp import FULL
    from pptutor.paths import load_results
    from pptutor.tasks.descriptor_scenes import scenario

    ur5 = load_results("descriptor_mdp_ur5")
    for name, col in ur5["scenarios"].items():
        assert col["n"] == FULL["physics_episodes"]["multi_step" if scenario(name).multistep else "two_step"], name
    assert all(p["n"] == FULL["probe_episodes"] for p in ur5["probe"].values())
    stored = load_results("descriptor_mdp")
    for key, rec in stored["training"].items():
        part = FULL["multi_step"] if scenario(rec["scenario"]).multistep else FULL["two_step"]
        assert {k: rec["settings"][k] for k in part} == part, key
