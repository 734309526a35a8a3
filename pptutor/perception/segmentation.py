"""Instance segmentation of a point cloud: which points belong to which object (Gualtieri 2021, Sec. 6.2.1).

A modular pick-and-place system first splits the scene cloud into objects.
Here the split is *ground truth*: the renderer reports which body each
pixel sees (:mod:`pptutor.sim.camera`), so :func:`ground_truth_segments`
only groups points by that id -- the stand-in the dissertation also used
when it ablated perception ("GT seg.", Table 6.1). A learned segmentation
with per-point uncertainty (the BoNet interface of Sec. 6.2.1) comes later
in the course and returns the same :class:`Segment` list.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pptutor.checks import accepts, check_fields, finite_array, instance, int_array, integer, sequence, text
from pptutor.checks import same_rows
from pptutor.sim.camera import PointCloud

MAX_ID = 2 ** 31 - 1      #: the largest object id (a C int)


@accepts("any category name (each task has its own vocabulary)", category="option")
@dataclass(frozen=True, eq=False)
class Segment:
    """One object's points (N, 3), the sensor positions they were seen from (N, 3), its id and category."""

    object_id: int
    category: str
    points: np.ndarray
    viewpoints: np.ndarray

    def __post_init__(self) -> None:
        check_fields(self, points=(None, 3), viewpoints=(None, 3))
        integer("object_id", self.object_id, 0, MAX_ID)
        same_rows("viewpoints", np.asarray(self.viewpoints), len(self.points), "points")

    def __len__(self) -> int:
        return len(self.points)


def ground_truth_segments(cloud: PointCloud, categories: dict[int, str]) -> list[Segment]:
    """One :class:`Segment` per id of ``categories`` ({object id in the cloud: category}), in its order.

    Points of other ids (the table, the robot) are left out; an object no
    camera saw yields an empty segment.
    """
    if not isinstance(cloud, PointCloud):
        raise TypeError(f"cloud must be a PointCloud, got {type(cloud).__name__}")
    instance("categories", categories, dict)
    for oid, cat in categories.items():
        integer(f"categories key {oid!r}", oid, 0, MAX_ID)
        text(f"categories[{oid!r}]", cat)
    out = []
    for oid, cat in categories.items():
        m = cloud.object_ids == int(oid)
        out.append(Segment(int(oid), str(cat), cloud.points[m], cloud.viewpoints[m]))
    return out


def segments_from_observation(cloud: PointCloud, obs: dict, categories: tuple[str, ...]) -> list[Segment]:
    """Ground-truth segments of an environment observation: one per used object slot.

    ``categories`` is the task's category vocabulary (``task.categories``),
    which ``obs["categories"]`` indexes.
    """
    instance("obs", obs, dict)
    if "categories" not in obs:
        raise ValueError(f"obs must hold 'categories' (an observation of a task), got keys {sorted(obs)}")
    categories = sequence("categories", categories, 1, of=str)
    codes = int_array("obs['categories']", obs["categories"], (None,), -1, len(categories) - 1)
    return ground_truth_segments(cloud, {k: categories[c] for k, c in enumerate(codes) if c >= 0})
