"""Step 2 of grasp pose detection: a small CNN that scores candidates as antipodal (Gualtieri 2021, Alg 4.1).

GPD feeds each candidate's 12-channel descriptor (Sec. 4.1.1, Fig 4.1: three
height maps and three 3-channel normal images of the points in the closing
region, seen from the hand's three axes) to a convolutional network that
predicts the probability that the grasp is antipodal (Def 2.4). The network
here is deliberately small, so that it trains in minutes on one CPU thread:

    12 x nx x ny -> conv 3x3 (16) -> ReLU -> max-pool 2
                 -> conv 3x3 (32) -> ReLU -> max-pool 2 -> linear (64) -> ReLU -> linear (1)

Training is deterministic for a seed: one thread, torch's deterministic
algorithms, a seeded generator for initialisation and shuffling.
"""
from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch import nn

from pptutor.checks import accepts, bool_array, check_fields, finite_float, float32_array, instance, integer, \
    positive_float, positive_int, sequence
from pptutor.checks import seed as check_seed
from pptutor.paths import checkpoint_path


#: largest descriptor side (pixels) and channel count a network may be built for
MAX_IMAGE_SIDE = 1024
MAX_CHANNELS = 1024


def _image_shape(name: str, shape) -> tuple[int, int]:
    """``shape`` as (nx, ny): two ints, positive multiples of 4 up to :data:`MAX_IMAGE_SIDE`."""
    if isinstance(shape, np.ndarray) and shape.ndim != 1:
        raise ValueError(f"{name} must be two ints (nx, ny), got an array of shape {shape.shape}")
    items = sequence(name, shape)
    if len(items) != 2:
        raise ValueError(f"{name} must be two ints (nx, ny), got {len(items)} items")
    nx, ny = (integer(f"{name}[{i}]", v, 4, MAX_IMAGE_SIDE) for i, v in enumerate(items))
    if nx % 4 or ny % 4:
        raise ValueError(f"{name} must be two positive multiples of 4, got {(nx, ny)}")
    return nx, ny


class GraspCNN(nn.Module):
    """Logit of P(antipodal) for descriptors of shape (B, 12, nx, ny); nx, ny divisible by 4.

    ``shape`` (nx, ny): multiples of 4 in [4, MAX_IMAGE_SIDE]; ``channels`` in [1, MAX_CHANNELS].
    """

    def __init__(self, shape=(24, 24), channels: int = 12) -> None:
        super().__init__()
        nx, ny = _image_shape("shape", shape)
        channels = positive_int("channels", channels, MAX_CHANNELS)
        self.shape = (nx, ny)
        self.features = nn.Sequential(
            nn.Conv2d(channels, 16, 3, padding=1), nn.ReLU(), nn.MaxPool2d(2),
            nn.Conv2d(16, 32, 3, padding=1), nn.ReLU(), nn.MaxPool2d(2),
        )
        self.head = nn.Sequential(nn.Flatten(), nn.Linear(32 * (nx // 4) * (ny // 4), 64), nn.ReLU(),
                                  nn.Linear(64, 1))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.head(self.features(x)).squeeze(-1)


MAX_EPOCHS = 10_000     #: most passes one training run may make


@accepts("no weight decay is plain Adam", weight_decay="zero")
@dataclass
class TrainConfig:
    """Optimiser settings: Adam with learning rate ``lr``, ``epochs`` passes in batches of ``batch_size``."""

    epochs: int = 15
    batch_size: int = 64
    lr: float = 1e-3
    weight_decay: float = 1e-4
    seed: int = 0
    n_threads: int = 1

    def __post_init__(self) -> None:
        check_fields(self)
        positive_int("epochs", self.epochs, MAX_EPOCHS)
        positive_int("batch_size", self.batch_size, 1 << 20)
        positive_float("lr", self.lr, 10.0)
        finite_float("weight_decay", self.weight_decay, 0.0, 1.0)
        check_seed("seed", self.seed)
        positive_int("n_threads", self.n_threads, 256)


def _descriptors(name: str, x) -> np.ndarray:
    """float32 (B, 12, nx, ny) without a float64 copy (training sets run to hundreds of MB)."""
    return float32_array(name, x, (None, 12, None, None))


def _deterministic(n_threads: int, seed: int) -> torch.Generator:
    n_threads, seed = positive_int("config.n_threads", n_threads), check_seed("config.seed", seed)
    torch.set_num_threads(n_threads)
    torch.use_deterministic_algorithms(True)
    torch.manual_seed(seed)
    return torch.Generator().manual_seed(seed)


def train_classifier(descriptors, labels, config: TrainConfig | None = None) -> tuple[GraspCNN, list[float]]:
    """Fit a :class:`GraspCNN` by binary cross-entropy; return it and the mean loss of each epoch.

    ``descriptors`` (B, 12, nx, ny), ``labels`` (B,) booleans (True = antipodal).
    Positives are weighted by (#negatives / #positives) so that a lopsided data
    set does not teach the network to answer with the majority class.
    Process-wide side effects: torch's thread count becomes ``config.n_threads``
    and deterministic algorithms are switched on.
    """
    cfg = TrainConfig() if config is None else instance("config", config, TrainConfig)
    X = _descriptors("descriptors", descriptors)
    _image_shape("descriptors.shape[2:]", X.shape[2:])
    y = bool_array("labels", labels).astype(np.float32)
    if y.shape != (len(X),):
        raise ValueError(f"labels must have shape ({len(X)},), one per row of descriptors, got {y.shape}")
    if len(X) == 0:
        raise ValueError("descriptors must hold at least one example")
    gen = _deterministic(cfg.n_threads, cfg.seed)
    model = GraspCNN(X.shape[2:])
    n_pos = float(y.sum())
    pos_weight = torch.tensor((len(y) - n_pos) / max(n_pos, 1.0))
    loss_fn = nn.BCEWithLogitsLoss(pos_weight=pos_weight)
    opt = torch.optim.Adam(model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    Xt, yt = torch.from_numpy(X), torch.from_numpy(y)
    history = []
    for _ in range(cfg.epochs):
        order = torch.randperm(len(Xt), generator=gen)
        total = 0.0
        model.train()
        for start in range(0, len(Xt), cfg.batch_size):
            batch = order[start:start + cfg.batch_size]
            opt.zero_grad()
            loss = loss_fn(model(Xt[batch]), yt[batch])
            loss.backward()
            opt.step()
            total += loss.item() * len(batch)
        history.append(total / len(Xt))
    model.eval()
    return model, history


def predict_proba(model: GraspCNN, descriptors, batch_size: int = 512, n_threads: int = 1) -> np.ndarray:
    """P(antipodal) (B,) for descriptors (B, 12, nx, ny), float64, computed on ``n_threads`` CPU threads.

    Sets torch's process-wide thread count (as :func:`train_classifier` does).
    """
    instance("model", model, GraspCNN)
    n_threads = positive_int("n_threads", n_threads, 256)
    batch_size = positive_int("batch_size", batch_size, 1 << 20)
    torch.set_num_threads(n_threads)
    X = _descriptors("descriptors", descriptors)
    if X.shape[2:] != model.shape:
        raise ValueError(f"descriptors must be {model.shape} images for this model, got {X.shape[2:]}")
    out = []
    model.eval()
    with torch.no_grad():
        for start in range(0, len(X), batch_size):
            out.append(torch.sigmoid(model(torch.from_numpy(X[start:start + batch_size]))).double().numpy())
    return np.concatenate(out) if out else np.zeros(0)


def binary_metrics(labels, predictions) -> dict:
    """Accuracy, precision, recall and the confusion counts of boolean ``predictions`` against ``labels``.

    Precision is reported as 0 when nothing is predicted positive, recall as 0
    when there are no positives.
    """
    t = np.asarray(labels, dtype=bool)
    p = np.asarray(predictions, dtype=bool)
    if t.shape != p.shape or t.ndim != 1:
        raise ValueError(f"labels and predictions must be 1-D of equal length, got {t.shape}, {p.shape}")
    tp, fp = int(np.sum(t & p)), int(np.sum(~t & p))
    fn, tn = int(np.sum(t & ~p)), int(np.sum(~t & ~p))
    n = max(len(t), 1)
    return {"accuracy": (tp + tn) / n, "precision": tp / (tp + fp) if tp + fp else 0.0,
            "recall": tp / (tp + fn) if tp + fn else 0.0, "tp": tp, "fp": fp, "fn": fn, "tn": tn, "n": len(t)}


def save_checkpoint(path, model: GraspCNN, meta: dict) -> Path:
    """Write the model's weights and ``meta`` (JSON-serialisable: command, seeds, metrics) to ``path``."""
    path = Path(instance("path", path, (str, os.PathLike), "str or path"))
    instance("model", model, GraspCNN)
    instance("meta", meta, dict)
    try:
        json.dumps(meta)  # fail early on non-JSON metadata
    except (TypeError, ValueError) as e:
        raise TypeError(f"meta must be JSON-serialisable: {e}") from None
    path.parent.mkdir(parents=True, exist_ok=True)
    torch.save({"state_dict": model.state_dict(), "shape": list(model.shape), "meta": meta}, path)
    return path


#: name of the stored checkpoint (``assets/checkpoints/grasp_classifier.pt``), written by
#: ``python -m pptutor.experiments.train_grasp_classifier``
STORED_CHECKPOINT = "grasp_classifier"


def load_checkpoint(path=None) -> tuple[GraspCNN, dict]:
    """(model in eval mode, meta) from a file written by :func:`save_checkpoint`.

    Without ``path``: the course's stored detector, ``checkpoint_path(STORED_CHECKPOINT)``.
    """
    path = checkpoint_path(STORED_CHECKPOINT) if path is None else Path(path)
    if not path.is_file():
        raise ValueError(f"path must name a checkpoint file, got {str(path)!r} (no such file)")
    blob = torch.load(path, map_location="cpu", weights_only=True)
    model = GraspCNN(tuple(blob["shape"]))
    model.load_state_dict(blob["state_dict"])
    model.eval()
    return model, blob["meta"]
