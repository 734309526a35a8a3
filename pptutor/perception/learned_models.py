"""The stored chapter-10 networks: names, loading, and the command that trains them.

``python -m pptutor.experiments.uncertain_regrasp --train`` writes four
checkpoints (float16, each well under 5 MB) into ``assets/checkpoints/``:

====================================  ==============================================
``uncertain_segmentation.pt``         :class:`~pptutor.perception.instance_segmentation.SegmentationNet`
``uncertain_completion.pt``           :class:`~pptutor.perception.completion.CompletionNet`
``uncertain_grasp_success.pt``        :class:`~pptutor.perception.success_prediction.SuccessNet` (grasps)
``uncertain_place_success.pt``        :class:`~pptutor.perception.success_prediction.SuccessNet` (places)
====================================  ==============================================

Loaded models are cached per process (they are read-only at inference).
"""
from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from pptutor.paths import CHECKPOINTS, checkpoint_path
from pptutor.checks import path as path_arg
from pptutor.perception.completion import CompletionNet
from pptutor.perception.instance_segmentation import SegmentationNet
from pptutor.perception.pointnet import load_checkpoint
from pptutor.perception.success_prediction import SuccessNet

NAMES = {"segmentation": "uncertain_segmentation", "completion": "uncertain_completion",
         "grasp_success": "uncertain_grasp_success", "place_success": "uncertain_place_success"}
BUILDERS = {"segmentation": SegmentationNet, "completion": CompletionNet,
            "grasp_success": SuccessNet, "place_success": SuccessNet}


def model_path(kind: str, folder: Path | None = None) -> Path:
    """Checkpoint path of ``kind`` (a key of :data:`NAMES`)."""
    if not isinstance(kind, str) or kind not in NAMES:
        raise ValueError(f"kind must be one of {tuple(NAMES)}, got {kind!r}")
    return checkpoint_path(NAMES[kind], ".pt", path_arg("folder", folder) if folder is not None else CHECKPOINTS)


@lru_cache(maxsize=16)
def _load(kind: str, folder: str):
    path = model_path(kind, Path(folder))
    if not path.exists():
        raise FileNotFoundError(f"no checkpoint {path}; train it with "
                                f"python -m pptutor.experiments.uncertain_regrasp --train")
    return load_checkpoint(path, BUILDERS[kind])


def load_model(kind: str, folder: Path | None = None):
    """``(model, meta)`` of the stored network ``kind``."""
    model_path(kind, folder)                 # checks kind and folder before the cache sees them
    return _load(kind, str(folder if folder is not None else CHECKPOINTS))


def load_success_nets(folder: Path | None = None):
    """The grasp and place success networks (SP cost)."""
    if folder is not None:
        path_arg("folder", folder)
    return load_model("grasp_success", folder)[0], load_model("place_success", folder)[0]
