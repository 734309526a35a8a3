"""What the regrasp planner knows about an object: its completed point cloud (Gualtieri 2021, Sec. 6.2).

Perception hands planning one *completed* cloud per object (Sec. 6.2.1): points
on the whole surface, seen or guessed, with outward unit normals, in the world
frame at the object's current (start) pose. With ground-truth shapes
(this chapter) the cloud is sampled from the true mesh; later in the course a
shape-completion network fills it in and also attaches, per point, the
probability that the point was segmented correctly (``segmentation``, U of
Def 6.2) and that it lies near the true surface (``completion``, U-bar).
Costs that model perceptual uncertainty read those arrays; the others ignore them.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pptutor.checks import finite_array, point_cloud, text, unit_rows
from pptutor.geometry.transforms import check_pose


@dataclass(frozen=True)
class ObjectCloud:
    """A completed cloud: ``points`` (N, 3) m, outward unit ``normals`` (N, 3), optional ``com`` (3,)
    (default: the cloud mean), optional per-point probabilities ``segmentation`` and ``completion`` (N,)."""

    points: np.ndarray
    normals: np.ndarray
    com: np.ndarray | None = None
    segmentation: np.ndarray | None = None
    completion: np.ndarray | None = None
    name: str = ""

    def __post_init__(self) -> None:
        text("name", self.name)
        pts = point_cloud("points", self.points, 4)
        nrm = unit_rows("normals", self.normals, shape=(len(pts), 3))
        object.__setattr__(self, "points", pts)
        object.__setattr__(self, "normals", nrm)
        if self.com is not None:
            object.__setattr__(self, "com", finite_array("com", self.com, (3,)))
        for name in ("segmentation", "completion"):
            v = getattr(self, name)
            if v is not None:
                v = finite_array(name, v, (len(pts),))
                if np.any((v < 0) | (v > 1)):
                    raise ValueError(f"{name} must hold probabilities in [0, 1]")
                object.__setattr__(self, name, v)

    @property
    def centre_of_mass(self) -> np.ndarray:
        """``com`` when given, else the mean of the points (uniform surface sampling)."""
        return self.points.mean(axis=0) if self.com is None else self.com

    def transformed(self, X) -> "ObjectCloud":
        """The same object moved by the 4x4 transform ``X`` (points, normals and COM)."""
        X = check_pose(X, "X")
        R, t = X[:3, :3], X[:3, 3]
        com = None if self.com is None else R @ self.com + t
        return ObjectCloud(self.points @ R.T + t, self.normals @ R.T, com, self.segmentation,
                           self.completion, self.name)
