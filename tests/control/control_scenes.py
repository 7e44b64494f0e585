"""Small scenes and a kinematic loop for the control tests (world z-up, m, 5 cm voxels)."""

from __future__ import annotations

import itertools
from collections.abc import Callable

import numpy as np

from hsgm.control.config import MotionConfig
from hsgm.control.primitives import apply_action
from hsgm.mapping.layers import GeometricLayer
from hsgm.mapping.waypoint_graph import WaypointGraph
from hsgm.types import Action, FloatArray, Pose

V = 0.05


def _slab(x: tuple[float, float], y: tuple[float, float], z: tuple[float, float]) -> FloatArray:
    axes = [(np.arange(round(lo / V), round(hi / V)) + 0.5) * V for lo, hi in (x, y, z)]
    g = np.meshgrid(*axes, indexing="ij")
    return np.stack([a.ravel() for a in g], axis=1)


def door_room_graph(door: bool = True) -> WaypointGraph:
    """A 6 x 4 m floor cut at x in [3.0, 3.1) by a wall with (or without) a door at y in [1.5, 2.5)."""
    nav = _slab((0.0, 6.0), (0.0, 4.0), (0.0, V))
    in_wall = (nav[:, 0] > 3.0) & (nav[:, 0] < 3.1)
    if door:
        in_wall &= (nav[:, 1] < 1.5) | (nav[:, 1] > 2.5)
    spans = [(0.0, 1.5), (2.5, 4.0)] if door else [(0.0, 4.0)]
    obstacles = np.concatenate([_slab((3.0, 3.1), s, (0.2, 1.8)) for s in spans])
    g = WaypointGraph()
    g.update(GeometricLayer(V, 0, 0.0, nav_points=nav[~in_wall], obstacle_points=obstacles))
    return g


def in_wall(p: FloatArray, radius: float = 0.0) -> bool:
    """Is the agent (a disc of `radius`) overlapping the wall (door at y in [1.5, 2.5))?"""
    return bool(3.0 - radius < p[0] < 3.1 + radius and not 1.5 + radius <= p[1] <= 2.5 - radius)


def drive(
    pose: Pose,
    next_action: Callable[[Pose, bool], Action | None],
    motion: MotionConfig,
    max_steps: int = 400,
) -> tuple[Pose, list[Pose]]:
    """Apply actions with ideal kinematics until the controller returns None."""
    trace = [pose]
    for _ in range(max_steps):
        action = next_action(pose, False)
        if action is None:
            break
        pose = apply_action(pose, action, motion)
        trace.append(pose)
    return pose, trace


def hits_wall(trace: list[Pose], radius: float = 0.0) -> bool:
    """Does the path through the poses (densified every 2 cm) touch the wall (see `in_wall`)?"""
    for a, b in itertools.pairwise(trace):
        n = max(1, int(np.ceil(np.linalg.norm(b.position - a.position) / 0.02)))
        for t in np.linspace(0.0, 1.0, n + 1):
            if in_wall(a.position + t * (b.position - a.position), radius):
                return True
    return False
