"""What a regrasp planner with known shapes perceives in a tabletop task (Gualtieri 2021, Table 6.1 "GT Seg. & Comp.").

The dissertation's ablation runs the planner with ground-truth segmentation
and completion: each object's completed cloud is sampled from its true
shape. :func:`known_shape_percept` does that for a
:class:`~pptutor.tasks.base.TabletopTask`: for every object, points sampled
uniformly by area on its true mesh at its current pose, with outward normals
and the true centre of mass (uniform density, Def. 2.1). It also reports
the objects' true poses, which only the oracle arrangement planner of the
canonical task reads. Perception from the depth images themselves comes
later in the course and returns the same :class:`Percept`.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pptutor.checks import check_fields, instance, integer, nonneg_int, positive_int
from pptutor.objects.sampling import full_view_cloud
from pptutor.planning.object_cloud import ObjectCloud


#: categories whose obstacle cloud is given per convex part (the planner collides with convex hulls)
CONCAVE = ("bin",)


@dataclass
class Percept:
    """The scene as the planner sees it: clouds of the objects still to place (``movers``) with
    their bodies and true poses, clouds of everything else (``obstacles``: targets, distractors,
    placed objects; a container as one cloud per convex part, so ``obstacle_bodies`` may repeat a
    body) and the ``targets`` (body, pose, category, parameters, free)."""

    movers: list[ObjectCloud] = field(default_factory=list)
    mover_bodies: list[int] = field(default_factory=list)
    mover_poses: list[np.ndarray] = field(default_factory=list)
    obstacles: list[np.ndarray] = field(default_factory=list)
    obstacle_bodies: list[int] = field(default_factory=list)
    targets: list[dict] = field(default_factory=list)

    def __post_init__(self) -> None:
        check_fields(self)


def known_shape_percept(task, n_points: int = 400, seed: int = 0) -> Percept:
    """Ground-truth completed clouds (``n_points`` each, world frame) of ``task``'s objects now."""
    _check_task(task)
    n_points = positive_int("n_points", n_points, 20_000)
    seed = nonneg_int("seed", seed)
    out = Percept()
    occupied = set(task.placed.values())
    for k, o in enumerate(task.objects):
        T = task.world.object_pose(o.body)
        pts, nrm = full_view_cloud(o.obj, T, n_points, seed + k)
        if o.role == "mover" and o.body not in task.placed:
            com = T[:3, :3] @ o.obj.center_of_mass + T[:3, 3]
            out.movers.append(ObjectCloud(pts, nrm, com, name=o.name))
            out.mover_bodies.append(o.body)
            out.mover_poses.append(T)
        elif o.obj.category in CONCAVE:
            # a container's convex hull would fill it: one cloud per convex collision part
            for j, part in enumerate(o.obj.collision_parts):
                p_pts, _ = full_view_cloud(part, T, max(n_points // len(o.obj.collision_parts), 50), seed + 97 * k + j)
                out.obstacles.append(p_pts)
                out.obstacle_bodies.append(o.body)
        else:
            out.obstacles.append(pts)
            out.obstacle_bodies.append(o.body)
        if o.role == "target":
            out.targets.append({"body": o.body, "pose": T, "category": o.obj.category,
                                "params": dict(o.obj.params), "free": o.body not in occupied})
    return out


def _check_task(task) -> None:
    from pptutor.tasks.base import TabletopTask
    instance("task", task, TabletopTask)
    if task.world is None:
        raise ValueError("task must be reset (it has no world yet)")


def body_pose(task, body: int) -> np.ndarray:
    """The true pose of ``body`` now (the oracle that re-locates an object before a regrasp)."""
    _check_task(task)
    body = integer("body", body, 0)
    if body not in task.world.objects:
        raise ValueError(f"body must be the id of an object of the task's world, got {body}")
    return task.world.object_pose(body)
