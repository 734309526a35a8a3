"""Training and test scenes for the perception networks of chapter 10 (Gualtieri 2021, Sec. 6.2.1, 6.4.2).

The dissertation trains BoNet on rendered clutter and PCN on partial views of
single objects, both from its simulator. Here both come from the course's own
task scenes, so the networks see exactly what the planner will later see:

1. a canonical-placement or bin-packing scene (:mod:`pptutor.tasks`) is reset
   with a seed and settles under physics;
2. the two depth cameras render it (with sensor noise); the registered cloud
   is cropped to the workspace (:mod:`pptutor.perception.workspace`: table
   and fixtures out);
3. the record keeps that cloud with each point's ground-truth object (the
   renderer's ids), and per object its category, seed, true pose, centre of
   mass and a dense sample of its true surface (for Chamfer distances and
   the within-beta labels of the completion uncertainty).

Object sets (Sec. 6.4.2): ``train`` and ``test`` are disjoint seeds of the
procedural blocks, bottles and mugs; ``test2`` swaps every object for one of
pybullet's random_urdfs blobs, a category no network was trained on
(:func:`make_scene_task`; a blob is redrawn until its smallest side is
between 1 and 7 cm, so that it fits the hand in some direction, and when
its mesh does not load).

Scenes are written in shards of :data:`SHARD` scenes to the cache folder
(:func:`data_dir`, outside the repository); :func:`generate` skips shards
that exist, so an interrupted run resumes.
"""
from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np

from pptutor.checks import one_of
from pptutor.objects import cache_dir, full_view_cloud, random_urdf_object
from pptutor.perception.sensing import cloud_from_observation
from pptutor.perception.workspace import Footprint, crop_to_workspace
from pptutor.progress import progress
from pptutor.tasks.base import resting_pose
from pptutor.tasks.bin_packing import BinPacking
from pptutor.tasks.canonical_placement import CanonicalPlacement

TASK_NAMES = ("canonical", "packing")
OBJECT_SETS = ("train", "test", "test2")
SHARD = 50                  #: scenes per file
SCENE_POINTS = 4096         #: stored points per scene (a random subset of the cropped cloud)
SURFACE_POINTS = 2048       #: ground-truth surface samples per object
#: a Test-2 blob is used only if its smallest bounding-box side fits the open hand with room and
#: it is not a sliver (m)
TEST2_MAX_WIDTH = 0.07
TEST2_MIN_WIDTH = 0.01
N_BLOBS = 1000


def data_dir() -> Path:
    """Where the scenes live: ``<cache>/uncertain`` (``$PPTUTOR_CACHE`` or ``~/.cache/pptutor``)."""
    return cache_dir() / "uncertain"


def _blob_for(rng: np.random.Generator):
    obj = None
    for _ in range(50):
        try:
            obj = random_urdf_object(int(rng.integers(0, N_BLOBS)))
            ok = TEST2_MIN_WIDTH <= float(np.min(obj.extents)) <= TEST2_MAX_WIDTH
        except (ValueError, IndexError):      # a few shipped blobs are empty or broken meshes
            obj, ok = None, False
        if ok:
            return obj
    if obj is None:
        raise ValueError("no usable random_urdfs blob in 50 draws")
    return obj


def _test2(base):
    class Test2(base):
        """``base`` with each mover swapped for a random_urdfs blob (Test-2: novel categories)."""

        name = base.name
        categories = tuple(base.categories) + ("random_urdf",)

        def layout(self, seed: int):
            objects, noise = super().layout(seed)
            rng = np.random.default_rng([int(seed), 2])
            j = 0
            for o in objects:
                if o.role == "mover":
                    blob = _blob_for(rng)
                    R = o.pose.copy()
                    R[:3, 3] = 0.0
                    o.obj, o.name = blob, f"blob_{j}"
                    o.pose = resting_pose(blob, o.pose[:2, 3], R, lift=0.004)
                    j += 1
            return objects, noise

    Test2.__name__ = f"{base.__name__}Test2"
    return Test2


CanonicalPlacementTest2 = _test2(CanonicalPlacement)
BinPackingTest2 = _test2(BinPacking)


def make_scene_task(task: str, objects: str = "test", **kwargs):
    """The tabletop task ``task`` ("canonical" or "packing") with object set ``objects``."""
    one_of("task", task, TASK_NAMES)
    one_of("objects", objects, OBJECT_SETS)
    split = "test" if objects == "test2" else objects
    if task == "canonical":
        cls = CanonicalPlacementTest2 if objects == "test2" else CanonicalPlacement
    else:
        cls = BinPackingTest2 if objects == "test2" else BinPacking
    return cls(split=split, **kwargs)


def observed_cloud(task):
    """The registered cloud of the task's current observation, without the robot's own pixels
    (their depth is set to "no return" before back-projection, as a robot masks its arm)."""
    obs = dict(task.observe())
    seg = np.asarray(obs["segmentation"])
    robot = seg == -2
    obs["depth"] = np.where(robot, 0.0, obs["depth"])
    obs["segmentation"] = np.where(robot, -1, seg)
    return cloud_from_observation(obs)


def fixture_footprints(task) -> list[Footprint]:
    """The footprints of the task's fixed targets (goal pad, box) at their current poses."""
    out = []
    for o in task.objects:
        if o.role == "target":
            T = task.world.object_pose(o.body)
            ext = np.abs(T[:3, :3] @ np.asarray(o.obj.extents, float))
            out.append(Footprint(tuple(T[:2, 3]), tuple(0.5 * ext[:2])))
    return out


def scene_record(task, seed: int, rng: np.random.Generator) -> dict:
    """Reset ``task`` with ``seed`` and return the record described in the module docstring."""
    task.reset(int(seed))
    cloud = crop_to_workspace(observed_cloud(task), fixture_footprints(task))
    movers = [k for k, o in enumerate(task.objects) if o.role == "mover"]
    slot_to_mover = {k: j for j, k in enumerate(movers)}
    labels = np.array([slot_to_mover.get(int(s), -1) for s in cloud.object_ids], dtype=np.int8)
    keep = np.sort(rng.choice(len(cloud), min(SCENE_POINTS, len(cloud)), replace=False)) if len(cloud) else np.zeros(0, int)
    objs = []
    for j, k in enumerate(movers):
        o = task.objects[k]
        T = task.world.object_pose(o.body)
        surface, normals = full_view_cloud(o.obj, T, SURFACE_POINTS, seed=int(seed) * 16 + j)
        objs.append({"name": o.name, "category": o.obj.category, "seed": int(o.obj.seed), "pose": T,
                     "com": T[:3, :3] @ o.obj.center_of_mass + T[:3, 3],
                     "surface": surface.astype(np.float32), "normals": normals.astype(np.float32),
                     "seen": int(np.sum(labels == j))})
    return {"task": task.name, "seed": int(seed), "points": cloud.points[keep].astype(np.float32),
            "labels": labels[keep], "objects": objs, "fixtures": [(f.centre, f.half) for f in fixture_footprints(task)]}


def shard_path(task: str, objects: str, shard: int, folder: Path | None = None) -> Path:
    return Path(folder or data_dir()) / f"{task}_{objects}_{shard:03d}.pkl"


def generate(task: str, objects: str, n_shards: int, first_shard: int = 0, folder: Path | None = None,
             desc: str | None = None) -> list[Path]:
    """Write shards ``first_shard`` .. ``first_shard + n_shards - 1`` of (task, objects); existing ones are kept.

    Shard s holds the scenes of seeds ``s * SHARD`` .. ``(s + 1) * SHARD - 1``
    of the task's layout for that object set.
    """
    paths = []
    sim = make_scene_task(task, objects)
    try:
        for s in range(first_shard, first_shard + n_shards):
            path = shard_path(task, objects, s, folder)
            paths.append(path)
            if path.exists():
                continue
            rng = np.random.default_rng([s, OBJECT_SETS.index(objects), TASK_NAMES.index(task)])
            recs = [scene_record(sim, seed, rng)
                    for seed in progress(range(s * SHARD, (s + 1) * SHARD), desc=desc or f"{task}/{objects}/{s}")]
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_suffix(".tmp")
            with open(tmp, "wb") as fh:
                pickle.dump(recs, fh, protocol=pickle.HIGHEST_PROTOCOL)
            tmp.replace(path)
    finally:
        sim.close()
    return paths


def load_scenes(task: str, objects: str, n_shards: int, first_shard: int = 0, folder: Path | None = None) -> list[dict]:
    """The records of the existing shards among the ones named (missing shards are skipped)."""
    out = []
    for s in range(first_shard, first_shard + n_shards):
        path = shard_path(task, objects, s, folder)
        if path.exists():
            with open(path, "rb") as fh:
                out += pickle.load(fh)
    return out


def main(argv: list[str] | None = None) -> int:
    """``python -m pptutor.experiments.uncertain_data [--train-shards N] [--sets train test test2]``."""
    import argparse
    ap = argparse.ArgumentParser(description="scenes for the chapter-10 perception networks")
    ap.add_argument("--train-shards", type=int, default=8, help=f"shards of {SHARD} training scenes per task")
    ap.add_argument("--test-shards", type=int, default=3, help="shards per task of test and Test-2 scenes")
    ap.add_argument("--sets", nargs="+", choices=OBJECT_SETS, default=list(OBJECT_SETS))
    args = ap.parse_args(argv)
    for objects in args.sets:
        for t in TASK_NAMES:
            generate(t, objects, args.train_shards if objects == "train" else args.test_shards)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
