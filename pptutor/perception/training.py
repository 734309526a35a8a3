"""Trainers for the chapter-10 perception networks: resumable, deterministic, one CPU thread.

Every trainer draws mini-batch ``s`` from a generator seeded with ``[seed, s]``,
so a run stopped after any step and resumed from its state file (written
every ``save_every`` steps) follows the same batches as an uninterrupted one.
Optimiser: Adam (the dissertation's choice for its SP networks, Sec. 6.3.2).

* :func:`train_segmentation` -- :class:`~pptutor.perception.instance_segmentation.SegmentationNet`
  on scene clouds with per-point object labels (Sec. 6.2.1, App. C.1.1);
* :func:`train_completion` -- :class:`~pptutor.perception.completion.CompletionNet`:
  phase 1 the encoder and point decoder with the Chamfer distance, phase 2 the
  uncertainty decoder alone (everything else frozen) with binary
  cross-entropy on the within-beta labels (App. C.1.2).

Inputs are plain arrays so that any data source can feed them: segmentation
takes (points (n, 3) m, labels (n,) int with -1 for "no object") pairs,
completion takes (partial (n, 3), surface (m, 3)) pairs in the world frame.
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import torch

from pptutor.checks import (accepts, bool_array, finite_array, instance, int_array, nonneg_int, point_cloud, positive_float,
                            positive_int, seed as seed_arg, sequence)
from pptutor.checks import path as path_arg, same_rows
from pptutor.perception import completion as pc
from pptutor.perception import instance_segmentation as seg
from pptutor.perception.pointnet import chamfer, deterministic, nearest_distances
from pptutor.perception.workspace import resample
from pptutor.progress import progress


def _state(path: Path | None):
    if path is not None and Path(path).exists():
        return torch.load(path, map_location="cpu", weights_only=False)
    return None


#: most gradient steps one training call may take (the stored networks used a few thousand)
MAX_STEPS = 10_000_000


#: most surface points a completion batch draws per example
MAX_SURFACE = 65536


def _common(seed, state_path, save_every) -> tuple[int, Path | None, int]:
    """The arguments every trainer shares: ``seed`` (int >= 0), ``state_path`` (None or a path),
    ``save_every`` (1..MAX_STEPS)."""
    return (seed_arg("seed", seed), None if state_path is None else path_arg("state_path", state_path),
            positive_int("save_every", save_every, MAX_STEPS))


def _pairs(name: str, value, what: str, check) -> list:
    """A non-empty sequence of 2-item pairs, each checked by ``check(name_i, a, b)`` -> (a, b); pairs
    whose first item is empty are dropped, and at least one must be left."""
    items = sequence(name, value, 1)
    out = []
    for i, item in enumerate(items):
        if isinstance(item, (str, bytes)) or not hasattr(item, "__len__") or len(item) != 2:
            raise TypeError(f"{name}[{i}] must be a pair {what}, got {type(item).__name__}")
        a, b = check(f"{name}[{i}]", item[0], item[1])
        if len(a):
            out.append((a, b))
    if not out:
        raise ValueError(f"{name} must hold at least one pair with points, got none")
    return out


def _scene(name: str, p, l):
    p = finite_array(f"{name}[0]", p, (None, 3))
    return p, same_rows(f"{name}[1]", int_array(f"{name}[1]", l, (None,), -1), len(p), f"{name}[0]")


def _example(name: str, a, b):
    return finite_array(f"{name}[0]", a, (None, 3)), point_cloud(f"{name}[1]", b, 1)


def _check_model(model, cls) -> None:
    """``model`` must be ``None`` (a fresh network is built after seeding) or an instance of ``cls``."""
    if model is not None:
        instance("model", model, cls, cls.__name__)


def _save_state(path: Path | None, model, opt, step: int, log: list) -> None:
    if path is None:
        return
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    torch.save({"model": model.state_dict(), "opt": opt.state_dict(), "step": step, "log": log}, tmp)
    tmp.replace(path)


def _loop(model, opt, n_steps, batch_fn, loss_fn, seed, state_path, save_every, desc, log_every=50):
    st = _state(state_path)
    start, log = 0, []
    if st is not None:
        model.load_state_dict(st["model"])
        opt.load_state_dict(st["opt"])
        start, log = int(st["step"]), list(st["log"])
    t0 = time.perf_counter()
    for s in progress(range(start, n_steps), desc=desc, initial=start, total=n_steps):
        rng = np.random.default_rng([int(seed), s])
        loss, parts = loss_fn(*batch_fn(rng))
        opt.zero_grad()
        loss.backward()
        opt.step()
        if s % log_every == 0 or s == n_steps - 1:
            log.append({"step": s, "loss": float(loss.detach()), **parts,
                        "wall_s": time.perf_counter() - t0})
        if (s + 1) % save_every == 0:
            _save_state(state_path, model, opt, s + 1, log)
    _save_state(state_path, model, opt, n_steps, log)
    return log


def train_segmentation(scenes, n_steps: int = 2000, batch_size: int = 8, lr: float = 1e-3, seed: int = 0,
                       state_path: Path | None = None, save_every: int = 100, model=None):
    """Train (or resume) a SegmentationNet on ``scenes`` = [(points (n, 3), labels (n,))]; returns (model, log)."""
    n_steps, batch_size = positive_int("n_steps", n_steps, MAX_STEPS), positive_int("batch_size", batch_size, 1024)
    seed, state_path, save_every = _common(seed, state_path, save_every)
    lr = positive_float("lr", lr)
    _check_model(model, seg.SegmentationNet)
    scenes = _pairs("scenes", scenes, "(points (n, 3), labels (n,))", _scene)
    deterministic(seed)                      # before the network's initial weights are drawn
    model = model if model is not None else seg.SegmentationNet()
    top = max(int(lab.max(initial=-1)) for _, lab in scenes)
    if top >= model.k_slots:
        raise ValueError(f"scenes hold object label {top}; the network has {model.k_slots} slots (labels "
                         f"-1..{model.k_slots - 1})")
    model.train()
    opt = torch.optim.Adam(model.parameters(), lr=lr)

    def batch(rng):
        P, L = [], []
        for i in rng.integers(0, len(scenes), batch_size):
            p, l = scenes[i]
            idx = resample(len(p), seg.N_POINTS, rng)
            P.append(seg._normalise(p[idx]))
            L.append(l[idx])
        P = np.stack(P)
        return P, L

    def loss(P, L):
        out = model(torch.as_tensor(P), torch.as_tensor(seg._knn(P, model.k_neighbours)))
        return seg.segmentation_loss(out, L, P)

    log = _loop(model, opt, n_steps, batch, loss, seed, state_path, save_every, "segmentation")
    model.eval()
    return model, log


def _completion_batch(examples, batch_size, n_surface, rng):
    X, Y, S = [], [], []
    for i in rng.integers(0, len(examples), batch_size):
        partial, surface = examples[i]
        off = pc._frame_offset(partial)         # examples were checked once, by the trainer
        X.append(pc._to_network(partial[resample(len(partial), pc.N_IN, rng)], off))
        Y.append(pc._to_network(surface[resample(len(surface), n_surface, rng)], off))
        S.append(pc._to_network(surface, off))
    return np.stack(X), np.stack(Y), S


@accepts("0 uncertainty steps skips the second phase (the uncertainty decoder stays untrained)",
         n_uncertainty_steps="zero")
def train_completion(examples, n_steps: int = 3000, n_uncertainty_steps: int = 1000, batch_size: int = 16,
                     lr: float = 5e-4, lr_uncertainty: float = 1e-3, n_surface: int = 1024, beta: float = pc.BETA,
                     seed: int = 0, state_path: Path | None = None, save_every: int = 100, model=None):
    """Train (or resume) a CompletionNet on ``examples`` = [(partial (n, 3), surface (m, 3))] (m, world frame):
    ``n_steps`` of Chamfer on the points, then ``n_uncertainty_steps`` of BCE on the uncertainty
    decoder alone with labels "within ``beta`` m of the surface". Returns (model, log)."""
    n_steps = positive_int("n_steps", n_steps, MAX_STEPS)
    n_unc = nonneg_int("n_uncertainty_steps", n_uncertainty_steps, MAX_STEPS)
    batch_size = positive_int("batch_size", batch_size, 1024)
    n_surface = positive_int("n_surface", n_surface, MAX_SURFACE)
    lr, lr_uncertainty = positive_float("lr", lr), positive_float("lr_uncertainty", lr_uncertainty)
    beta = positive_float("beta", beta)
    seed, state_path, save_every = _common(seed, state_path, save_every)
    _check_model(model, pc.CompletionNet)
    examples = _pairs("examples", examples, "(partial (n, 3), surface (m, 3))", _example)
    deterministic(seed)                      # before the network's initial weights are drawn
    model = model if model is not None else pc.CompletionNet()
    point_params = [p for n, p in model.named_parameters() if not n.startswith("uncertainty.")]
    model.train()
    opt = torch.optim.Adam(point_params, lr=lr)

    def loss_points(X, Y, S):
        out, _ = model(torch.as_tensor(X))
        cd = chamfer(out, torch.as_tensor(Y)).mean()
        return cd, {"chamfer_mm": float(cd.detach()) * pc.SCALE * 1000}

    path1 = None if state_path is None else Path(state_path).with_name(Path(state_path).stem + "_points.pt")
    log = _loop(model, opt, n_steps, lambda rng: _completion_batch(examples, batch_size, n_surface, rng),
                loss_points, seed, path1, save_every, "completion")
    if n_unc:
        for p in point_params:
            p.requires_grad_(False)
        opt2 = torch.optim.Adam(model.uncertainty.parameters(), lr=lr_uncertainty)
        b = beta / pc.SCALE

        def loss_unc(X, Y, S):
            with torch.no_grad():
                z = model.encode(torch.as_tensor(X))
                pts = model.points(z).view(len(X), model.n_out, 3)
                label = torch.stack([nearest_distances(pts[k:k + 1], torch.as_tensor(s)[None])[0] <= b
                                     for k, s in enumerate(S)]).float()
            u = torch.sigmoid(model.uncertainty(z)).clamp(1e-6, 1 - 1e-6)
            bce = torch.nn.functional.binary_cross_entropy(u, label)
            return bce, {"bce": float(bce.detach()), "within_beta": float(label.mean())}

        path2 = None if state_path is None else Path(state_path).with_name(Path(state_path).stem + "_uncertainty.pt")
        log += _loop(model, opt2, n_unc, lambda rng: _completion_batch(examples, batch_size, n_surface,
                                                                       np.random.default_rng([seed, 7, int(rng.integers(1 << 30))])),
                     loss_unc, seed + 1, path2, save_every, "uncertainty")
        for p in point_params:
            p.requires_grad_(True)
    model.eval()
    return model, log


def train_success(descriptors, labels, n_steps: int = 2000, batch_size: int = 32, lr: float = 5e-4, seed: int = 0,
                  state_path: Path | None = None, save_every: int = 200, model=None):
    """Train (or resume) a SuccessNet with binary cross-entropy on ``descriptors`` (B, P, 3) and
    0/1 ``labels`` (B,) (Sec. 6.3.2: Adam, batches of 32, base rate 5e-4). Returns (model, log)."""
    from pptutor.perception.success_prediction import SuccessNet
    n_steps, batch_size = positive_int("n_steps", n_steps, MAX_STEPS), positive_int("batch_size", batch_size, 4096)
    seed, state_path, save_every = _common(seed, state_path, save_every)
    lr = positive_float("lr", lr)
    _check_model(model, SuccessNet)
    d = finite_array("descriptors", descriptors, (None, None, 3), min_rows=1)
    if d.shape[1] == 0:
        raise ValueError(f"descriptors need at least one point each, got shape {d.shape}")
    lab = same_rows("labels", bool_array("labels", labels, (None,)), len(d), "descriptors")
    deterministic(seed)                      # before the network's initial weights are drawn
    model = model if model is not None else SuccessNet()
    model.train()
    X = torch.as_tensor(np.asarray(descriptors, np.float32))
    y = torch.as_tensor(lab.astype(np.float32))
    opt = torch.optim.Adam(model.parameters(), lr=lr)

    def batch(rng):
        i = torch.as_tensor(rng.integers(0, len(X), batch_size))
        return X[i], y[i]

    def loss(xb, yb):
        bce = torch.nn.functional.binary_cross_entropy_with_logits(model.logit(xb), yb)
        return bce, {"bce": float(bce.detach())}

    log = _loop(model, opt, n_steps, batch, loss, seed, state_path, save_every, "success")
    model.eval()
    return model, log
