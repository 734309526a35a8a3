"""The two baselines of Table 4.1 on the descriptor-based MDP (Gualtieri 2021, Sec. 4.2.2).

* :class:`UniformAgent` -- the random baseline: a pick chosen uniformly among
  the detected grasps, then a place uniformly among the M places.
* :class:`ShapePrimitivesAgent` -- no learning: k-means on the cloud
  (``k = 1`` in isolation, 7 in clutter), an MLESAC cylinder on the most
  isolated cluster (:mod:`pptutor.perception.cylinder_fit`), the grasp whose
  up axis is best aligned with the cylinder's axis (within
  :data:`MAX_AXIS_ANGLE_DEG`) and nearest to its centre, turned so that its
  up axis points at the half with fewer points; then the side place whose
  height puts the cylinder's lower end half the allowed gap above the table.

Both act on :class:`~pptutor.envs.descriptor_mdp.Observation` (which carries
the cloud the detector ran on) through ``choose(obs)``, like
:class:`~pptutor.agents.descriptor_sarsa.DescriptorSarsaAgent`.
"""
from __future__ import annotations

import numpy as np

from pptutor.checks import as_rng, finite_array, finite_float, instance, positive_int, unit_rows
from pptutor.envs._args import MAX_PLACES
from pptutor.geometry.transforms import check_pose, check_poses
from pptutor.envs.descriptor_actions import PlaceSet
from pptutor.envs.descriptor_mdp import Observation
from pptutor.envs.effect_simulator import MAX_GAP
from pptutor.perception.cylinder_fit import Cylinder, fit_cylinder, kmeans, most_isolated_cluster, up_axis

__all__ = ["UniformAgent", "ShapePrimitivesAgent", "MAX_AXIS_ANGLE_DEG", "primitive_grasp", "primitive_place"]

MAX_AXIS_ANGLE_DEG = 30.0   # grasps whose up axis is within this angle of the cylinder axis count as aligned
MAX_CLUSTERS = 1000         # k of the k-means step (the dissertation used 1 and 7)


class UniformAgent:
    """Random baseline: uniform over the available picks, then uniform over the places."""

    def __init__(self, n_places: int, rng=0) -> None:
        self.n_places = positive_int("n_places", n_places, MAX_PLACES)
        self.rng = as_rng("rng", rng)

    def reset(self) -> None:
        """Nothing to forget."""

    def choose(self, obs: Observation, epsilon: float | None = None) -> tuple[str, int]:
        instance("obs", obs, Observation)
        if obs.holding:
            return "place", int(self.rng.integers(self.n_places))
        return "pick", int(self.rng.integers(max(len(obs.picks), 1)))


def primitive_grasp(poses, cyl: Cylinder, up, max_angle_deg: float = MAX_AXIS_ANGLE_DEG) -> int:
    """Index of the grasp (poses (K, 4, 4)) aligned with the cylinder, up axis along ``up``, nearest its centre.

    Preference order: aligned and pointing up, then aligned either way, then
    any grasp; within a group the one nearest to the cylinder's centre.
    """
    T = check_poses(poses, "poses")
    if T.ndim != 3 or len(T) == 0:
        raise ValueError(f"poses must have shape (K, 4, 4) with K >= 1, got {T.shape}")
    instance("cyl", cyl, Cylinder)
    up = unit_rows("up", up, shape=(3,))
    max_angle_deg = finite_float("max_angle_deg", max_angle_deg, 0.0, 180.0)
    x = T[:, :3, 0]
    cos = x @ up
    dist = np.linalg.norm(T[:, :3, 3] - cyl.centre, axis=1)
    aligned = np.abs(cos) >= np.cos(np.radians(max_angle_deg))
    for group in (aligned & (cos > 0), aligned, np.ones(len(T), bool)):
        if group.any():
            idx = np.flatnonzero(group)
            return int(idx[np.argmin(dist[idx])])
    raise ValueError("poses must hold at least one grasp")


def primitive_place(places: PlaceSet, grasp_pose, cyl: Cylinder, up, gap: float = 0.5 * MAX_GAP) -> int:
    """The side place whose hand height puts the cylinder's lower end ``gap`` above the table (m)."""
    instance("places", places, PlaceSet)
    g = check_pose(grasp_pose, "grasp_pose")[:3, 3]
    instance("cyl", cyl, Cylinder)
    u = unit_rows("up", up, shape=(3,))
    gap = finite_float("gap", gap, 0.0, 1.0)
    above_bottom = (g - cyl.centre) @ u + 0.5 * cyl.height
    target = above_bottom + gap
    side = np.flatnonzero((np.array(places.orientation) == "side") & places.is_goal)
    if len(side) == 0:
        raise ValueError("places must hold at least one side goal place")
    return int(side[np.argmin(np.abs(places.height[side] - target))])


class ShapePrimitivesAgent:
    """Sec. 4.2.2's cylinder-fitting baseline; ``k`` clusters for k-means (1 isolation, 7 clutter)."""

    def __init__(self, places: PlaceSet, k: int = 1, rng=0) -> None:
        self.places = instance("places", places, PlaceSet)
        self.k = positive_int("k", k, MAX_CLUSTERS)
        self.rng = as_rng("rng", rng)
        self.cylinder: Cylinder | None = None
        self.up = None
        self._grasp = None

    def reset(self) -> None:
        """Forget the last fit."""
        self.cylinder, self.up, self._grasp = None, None, None

    def fit(self, points, normals) -> tuple[Cylinder, np.ndarray]:
        """Cluster, keep the most isolated cluster, fit the cylinder and guess its up direction."""
        pts = finite_array("points", points, (None, 3), min_rows=1)
        nrm = unit_rows("normals", normals, atol=1e-3, shape=(None, 3))
        if nrm.shape != pts.shape:
            raise ValueError(f"normals must have the shape of points {pts.shape}, got {nrm.shape}")
        k = min(self.k, len(pts))
        labels, centres = kmeans(pts, k, self.rng)
        mine = labels == most_isolated_cluster(centres)
        cyl = fit_cylinder(pts[mine], nrm[mine], self.rng)
        return cyl, up_axis(cyl, pts[mine])

    def choose(self, obs: Observation, epsilon: float | None = None) -> tuple[str, int]:
        instance("obs", obs, Observation)
        if not obs.holding:
            if len(obs.picks) == 0:
                return "pick", 0
            self.cylinder, self.up = self.fit(obs.points, obs.normals)
            i = primitive_grasp(obs.picks.poses, self.cylinder, self.up)
            self._grasp = obs.picks.poses[i]
            return "pick", i
        return "place", primitive_place(self.places, self._grasp, self.cylinder, self.up)
