"""The Q-network of the descriptor-based MDP and its labelled experience database (Gualtieri 2021, Sec. 4.1.5-4.1.6).

Network (Fig. 4.3). The action is an *input*, because the number of pick
actions changes from cloud to cloud. The input is four parts: the state's
pick descriptor and place vector, the action's pick descriptor and place
vector. Each descriptor (12 images) goes through its own small LeNet-like
branch ending in :data:`FEATURES` = 100 outputs; both feature vectors and
both place vectors are concatenated and passed through two 60-unit ReLU
layers to one scalar, ``Q(s, a)``.

The branches here are the LeNet pattern scaled to 24 x 24 images and two
CPU cores: conv 3x3 (16) -> max-pool 2 -> ReLU -> conv 3x3 (32) -> max-pool 2
-> ReLU -> linear (100). An all-zero descriptor (the state before any pick,
or the action part of a place) is pushed through each branch once per batch
and reused.

Database (Alg 4.2). Experiences ``(s, a, r, s', a')`` are stored as indices
into an image store plus place indices (-1 = zero place vector, image -1 =
zero image), so a descriptor shared by several experiences is stored once.
Each round, every entry is labelled with ``r + gamma * Q(s', a')`` using the
latest weights (0 bootstrap at a terminal ``s'``), and the network is fit to
the labels by mini-batch gradient descent on the squared error (Eq A.8 with
``theta_hat`` = the weights at labelling time). Oldest entries are pruned
first.
"""
from __future__ import annotations

import numpy as np
import torch
from torch import nn

from pptutor.checks import accepts, as_rng, boolean, finite_array, finite_float, float32_array, instance, int_array, \
    integer, nonneg_int, positive_float, positive_int, probability, sequence

__all__ = ["FEATURES", "HIDDEN", "DescriptorQNetwork", "ExperienceDatabase", "label_database", "fit_labels",
           "q_values"]

FEATURES = 100   # outputs of each image branch (Sec. 4.1.5)
HIDDEN = 60      # units of each of the two inner-product layers (Sec. 4.1.5)


#: most Adam steps one :func:`fit_labels` call may take (Alg 4.2 uses thousands per round)
MAX_FIT_STEPS = 10_000_000
#: bounds on sizes (memory): place count, image side (pixels), channels and conv widths, batch, experiences
MAX_PLACES = 100_000
MAX_SIDE = 1024
MAX_CHANNELS = 1024
MAX_BATCH = 65_536
MAX_EXPERIENCES = 100_000_000
MAX_THREADS = 256
#: smallest image side the two conv 3x3 + max-pool 2 stages of a branch leave at least one pixel of
MIN_SIDE = 10


def _ints(name: str, value, n: int, low: int, high: int) -> tuple[int, ...]:
    """``value`` (a tuple, list or 1-D int array) as ``n`` ints in [low, high]."""
    if isinstance(value, np.ndarray) and value.ndim != 1:
        raise ValueError(f"{name} must be {n} ints, got an array of shape {value.shape}")
    items = sequence(name, value)
    if len(items) != n:
        raise ValueError(f"{name} must be {n} ints, got {len(items)} items")
    return tuple(integer(f"{name}[{i}]", v, low, high) for i, v in enumerate(items))


def _id_pair(name: str, pair) -> tuple[int, int]:
    """``pair`` as (image id, place index), each an int >= -1 (-1: the zero image / no place)."""
    if isinstance(pair, (str, bytes)) or not hasattr(pair, "__len__") or len(pair) != 2:
        raise TypeError(f"{name} must be an (image id, place index) pair, got {type(pair).__name__} {pair!r:.40}")
    return integer(f"{name}[0]", pair[0], -1), integer(f"{name}[1]", pair[1], -1)


def _images(name: str, value, shape: tuple[int, ...]) -> np.ndarray:
    """``value`` as a finite float32 array of ``shape`` (None: any length), no float64 copy."""
    return float32_array(name, value, shape)


def _branch(channels: int, shape: tuple[int, int], c1: int, c2: int) -> tuple[nn.Module, int]:
    net = nn.Sequential(nn.Conv2d(channels, c1, 3), nn.MaxPool2d(2), nn.ReLU(),
                        nn.Conv2d(c1, c2, 3), nn.MaxPool2d(2), nn.ReLU(), nn.Flatten())
    with torch.no_grad():
        n = int(net(torch.zeros(1, channels, *shape)).shape[1])
    return nn.Sequential(net, nn.Linear(n, FEATURES)), n


class DescriptorQNetwork(nn.Module):
    """``Q(state image, state place, action image, action place)`` -> (B,) values (Sec. 4.1.5, Fig. 4.3).

    ``n_places`` <= MAX_PLACES; ``shape`` two sides in [MIN_SIDE, MAX_SIDE]; ``channels`` and the two
    ``conv`` widths in [1, MAX_CHANNELS].
    """

    def __init__(self, n_places: int, shape=(24, 24), channels: int = 12, conv=(16, 32), seed: int = 0) -> None:
        super().__init__()
        seed = nonneg_int("seed", seed)
        self.n_places = positive_int("n_places", n_places, MAX_PLACES)
        self.shape = _ints("shape", shape, 2, MIN_SIDE, MAX_SIDE)
        self.channels = positive_int("channels", channels, MAX_CHANNELS)
        self.conv = _ints("conv", conv, 2, 1, MAX_CHANNELS)
        torch.manual_seed(seed)
        self.state_branch, _ = _branch(self.channels, self.shape, *self.conv)
        self.action_branch, _ = _branch(self.channels, self.shape, *self.conv)
        self.head = nn.Sequential(nn.Linear(2 * FEATURES + 2 * self.n_places, HIDDEN), nn.ReLU(),
                                  nn.Linear(HIDDEN, HIDDEN), nn.ReLU(), nn.Linear(HIDDEN, 1))

    def config(self) -> dict:
        """Constructor arguments, for checkpoints."""
        return {"n_places": self.n_places, "shape": list(self.shape), "channels": self.channels,
                "conv": list(self.conv)}

    def features(self, images: torch.Tensor, branch: str) -> torch.Tensor:
        """(B, FEATURES) outputs of the ``"state"`` or ``"action"`` branch for images (B, 12, nx, ny)."""
        if branch not in ("state", "action"):
            raise ValueError(f"branch must be 'state' or 'action', got {branch!r}")
        net = self.state_branch if branch == "state" else self.action_branch
        return net(images)

    def head_values(self, state_feat, state_place, action_feat, action_place) -> torch.Tensor:
        """(B,) values from branch features (B, FEATURES) and place vectors (B, M)."""
        return self.head(torch.cat([state_feat, state_place, action_feat, action_place], dim=1))[:, 0]

    def forward(self, state_image, state_place, action_image, action_place) -> torch.Tensor:
        return self.head_values(self.features(state_image, "state"), state_place,
                                self.features(action_image, "action"), action_place)


def q_values(net: DescriptorQNetwork, state_image, state_place, action_images=None, action_places=None) -> np.ndarray:
    """Values of many actions in one state: pick descriptors ``action_images`` (K, 12, nx, ny) or places (K,) ints.

    The state branch runs once; give exactly one of ``action_images`` and ``action_places``.
    ``state_image`` is (12, nx, ny) and ``state_place`` the (M,) place vector of the network's shapes.
    """
    instance("net", net, DescriptorQNetwork)
    if (action_images is None) == (action_places is None):
        raise ValueError("give exactly one of action_images and action_places")
    s_img = _images("state_image", state_image, (net.channels, *net.shape))
    s_pl = _images("state_place", state_place, (net.n_places,))
    if action_images is not None:
        action_images = _images("action_images", action_images, (None, net.channels, *net.shape))
    else:
        action_places = int_array("action_places", action_places, (None,), 0, net.n_places - 1)
    with torch.no_grad():
        s_feat = net.features(torch.from_numpy(s_img)[None], "state")
        s_pl = torch.from_numpy(s_pl)[None]
        if action_images is not None:
            a_img = torch.from_numpy(action_images)
            k = a_img.shape[0]
            if k == 0:
                return np.zeros(0)
            a_feat = net.features(a_img, "action")
            a_pl = torch.zeros(k, net.n_places)
        else:
            idx = np.asarray(action_places, dtype=np.int64)
            k = len(idx)
            if k == 0:
                return np.zeros(0)
            a_feat = net.features(torch.zeros(1, net.channels, *net.shape), "action").expand(k, -1)
            a_pl = torch.zeros(k, net.n_places)
            a_pl[torch.arange(k), torch.as_tensor(idx)] = 1.0
        return net.head_values(s_feat.expand(k, -1), s_pl.expand(k, -1), a_feat, a_pl).double().numpy()


class ExperienceDatabase:
    """Experiences ``(s, a, r, s', a')`` of Alg 4.2 over a store of float16 descriptors.

    A state or action is ``(image id, place index)``; -1 means the zero image /
    zero place vector. ``next`` parts of terminal experiences are ignored.
    ``max_experiences`` <= MAX_EXPERIENCES; ``image_shape`` (channels, nx, ny), each in [1, MAX_SIDE].
    """

    FIELDS = ("s_img", "s_pl", "a_img", "a_pl", "n_img", "n_pl", "na_img", "na_pl")

    def __init__(self, max_experiences: int, image_shape=(12, 24, 24)) -> None:
        self.max_experiences = positive_int("max_experiences", max_experiences, MAX_EXPERIENCES)
        self.image_shape = _ints("image_shape", image_shape, 3, 1, MAX_SIDE)
        self._images: list[np.ndarray] = []
        self._first_image = 0          # id of self._images[0]
        self.cols = {f: np.zeros(0, np.int64) for f in self.FIELDS}
        self.reward = np.zeros(0, np.float32)
        self.terminal = np.zeros(0, bool)
        self._pending: list[tuple] = []

    def add_image(self, image) -> int:
        """Store a descriptor (12, nx, ny), finite also as float16 (|values| < 65504); returns its id."""
        if isinstance(image, (str, bytes)) or image is None:
            raise TypeError(f"image must be a float array {self.image_shape}, got {type(image).__name__}")
        try:
            with np.errstate(over="ignore"):          # an overflow becomes inf, refused below
                img = np.asarray(image, dtype=np.float16)
        except (TypeError, ValueError):
            raise TypeError(f"image must be a float array {self.image_shape}") from None
        if img.shape != self.image_shape:
            raise ValueError(f"image must have shape {self.image_shape}, got {img.shape}")
        if not np.isfinite(img).all():
            raise ValueError("image must be finite as float16 (no NaN or inf, |values| < 65504)")
        self._images.append(img)
        return self._first_image + len(self._images) - 1

    def add(self, s, a, r: float, s_next, a_next, terminal: bool) -> None:
        """Append one experience; ``s``, ``a``, ``s_next``, ``a_next`` are ``(image id, place index)`` pairs
        (-1: none), ``r`` a finite reward."""
        parts = [_id_pair(name, p) for name, p in (("s", s), ("a", a), ("s_next", s_next), ("a_next", a_next))]
        r, terminal = finite_float("r", r), boolean("terminal", terminal)
        self._pending.append((*parts[0], *parts[1], *parts[2], *parts[3], r, terminal))

    def flush(self) -> None:
        """Move experiences added since the last flush into the column arrays."""
        if not self._pending:
            return
        rows = np.array([p[:8] for p in self._pending], dtype=np.int64).reshape(-1, 8)
        for k, f in enumerate(self.FIELDS):
            self.cols[f] = np.concatenate([self.cols[f], rows[:, k]])
        self.reward = np.concatenate([self.reward, np.array([p[8] for p in self._pending], np.float32)])
        self.terminal = np.concatenate([self.terminal, np.array([p[9] for p in self._pending], bool)])
        self._pending = []

    def __len__(self) -> int:
        return len(self.reward) + len(self._pending)

    def prune(self) -> None:
        """Drop the oldest experiences beyond ``max_experiences`` and the images no one refers to (line 20)."""
        self.flush()
        extra = len(self.reward) - self.max_experiences
        if extra > 0:
            for f in self.FIELDS:
                self.cols[f] = self.cols[f][extra:]
            self.reward, self.terminal = self.reward[extra:], self.terminal[extra:]
        ids = np.concatenate([self.cols[f] for f in ("s_img", "a_img", "n_img", "na_img")])
        ids = ids[ids >= 0]
        oldest = int(ids.min()) if ids.size else self._first_image + len(self._images)
        drop = oldest - self._first_image
        if drop > 0:
            self._images = self._images[drop:]
            self._first_image = oldest

    def images(self, ids: np.ndarray) -> torch.Tensor:
        """float32 tensor (B, 12, nx, ny) of stored images; id -1 gives zeros."""
        out = np.zeros((len(ids), *self.image_shape), np.float32)
        for k, i in enumerate(ids):
            if i >= 0:
                out[k] = self._images[int(i) - self._first_image]
        return torch.from_numpy(out)

    def n_images(self) -> int:
        """Descriptors currently held."""
        return len(self._images)


def _places(idx: np.ndarray, n_places: int) -> torch.Tensor:
    out = torch.zeros(len(idx), n_places)
    rows = np.flatnonzero(idx >= 0)
    out[torch.as_tensor(rows), torch.as_tensor(idx[rows])] = 1.0
    return out


def _batch_values(net: DescriptorQNetwork, db: ExperienceDatabase, rows: np.ndarray, prefix: tuple[str, str]):
    """Values of (state, action) columns ``prefix`` for database rows, zero images through each branch once."""
    (s_img_f, s_pl_f), (a_img_f, a_pl_f) = prefix
    feats = []
    for col, branch in ((s_img_f, "state"), (a_img_f, "action")):
        ids = db.cols[col][rows]
        nz = np.flatnonzero(ids >= 0)
        zero = net.features(torch.zeros(1, net.channels, *net.shape), branch)
        f = zero.expand(len(rows), -1)
        if nz.size:
            f = f.clone()
            f[torch.as_tensor(nz)] = net.features(db.images(ids[nz]), branch)
        feats.append(f)
    return net.head_values(feats[0], _places(db.cols[s_pl_f][rows], net.n_places),
                           feats[1], _places(db.cols[a_pl_f][rows], net.n_places))


def label_database(net: DescriptorQNetwork, db: ExperienceDatabase, gamma: float = 1.0,
                   batch: int = 256, n_threads: int = 1) -> np.ndarray:
    """Alg 4.2 line 21: ``r + gamma * Q(s', a')`` for every entry (``r`` alone where ``s'`` is terminal).

    Runs on ``n_threads`` torch threads (a process-wide setting).
    """
    instance("net", net, DescriptorQNetwork)
    instance("db", db, ExperienceDatabase)
    g = probability("gamma", gamma)
    batch = positive_int("batch", batch, MAX_BATCH)
    torch.set_num_threads(positive_int("n_threads", n_threads, MAX_THREADS))
    db.prune()
    n = len(db.reward)
    boot = np.zeros(n)
    live = np.flatnonzero(~db.terminal)
    net.eval()
    with torch.no_grad():
        for start in range(0, len(live), batch):
            rows = live[start:start + batch]
            boot[rows] = _batch_values(net, db, rows, (("n_img", "n_pl"), ("na_img", "na_pl"))).double().numpy()
    return db.reward.astype(float) + g * boot


@accepts("no SGD step: a round may only relabel (SarsaSettings.sgd_steps may be 0)", n_steps="zero")
def fit_labels(net: DescriptorQNetwork, db: ExperienceDatabase, labels, n_steps: int, rng, batch: int = 32,
               lr: float = 1e-3, optimizer: torch.optim.Optimizer | None = None,
               n_threads: int = 1) -> tuple[list[float], torch.optim.Optimizer]:
    """Alg 4.2 line 22: ``n_steps`` Adam steps on mean squared error to ``labels`` over random mini-batches.

    Returns the loss of every step and the optimiser (pass it back next round to
    keep its moments). Runs on ``n_threads`` torch threads (a process-wide setting).
    """
    instance("net", net, DescriptorQNetwork)
    instance("db", db, ExperienceDatabase)
    if optimizer is not None:
        instance("optimizer", optimizer, torch.optim.Optimizer)
    steps, b = nonneg_int("n_steps", n_steps, MAX_FIT_STEPS), positive_int("batch", batch, MAX_BATCH)
    lr = positive_float("lr", lr)
    torch.set_num_threads(positive_int("n_threads", n_threads, MAX_THREADS))
    db.flush()
    y_all = finite_array("labels", labels, (len(db.reward),))
    gen = as_rng("rng", rng)
    opt = optimizer or torch.optim.Adam(net.parameters(), lr=lr)
    net.train()
    losses = []
    if len(y_all) == 0:
        return losses, opt
    for _ in range(steps):
        rows = gen.integers(len(y_all), size=b)
        q = _batch_values(net, db, rows, (("s_img", "s_pl"), ("a_img", "a_pl")))
        loss = torch.mean((q - torch.from_numpy(y_all[rows].astype(np.float32))) ** 2)
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses.append(float(loss.detach()))
    net.eval()
    return losses, opt
