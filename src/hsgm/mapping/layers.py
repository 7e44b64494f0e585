"""Snapshots the map levels hand to each other and to the BEV / planner (internal z-up frame, m).

Producers: `GeometricLayer` and `SemanticLayer` come from the geometric / semantic
maps; `DecisionLayer` from the decision map. Consumers (waypoint graph, BEV,
planners) read only these.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hsgm.types import FloatArray, Pose


def _empty3() -> FloatArray:
    return np.zeros((0, 3))


@dataclass(frozen=True)
class GeometricLayer:
    """The geometric map of one floor, as voxel centres (world frame, m)."""

    voxel_size: float
    floor_index: int
    floor_height: float  # z of the floor surface (m)
    nav_points: FloatArray = field(default_factory=_empty3)  # navigable surface, stairs included
    obstacle_points: FloatArray = field(default_factory=_empty3)
    stair_points: FloatArray = field(default_factory=_empty3)  # subset of nav_points' surface on stairs
    dirty_points: FloatArray = field(default_factory=_empty3)  # voxels whose class changed in the last update


@dataclass(frozen=True)
class SemanticInstance:
    """One 3D object instance of the semantic map."""

    id: int
    label: str
    center: FloatArray  # (3,)
    extent: FloatArray  # (3,) axis-aligned size (m)
    color: tuple[int, int, int]  # mean sRGB of its points
    n_points: int
    n_observations: int
    floor_index: int = 0


@dataclass(frozen=True)
class SemanticLayer:
    instances: tuple[SemanticInstance, ...] = ()


@dataclass(frozen=True)
class Waypoint:
    """A numbered local waypoint (candidate action) shown to the planner."""

    id: int  # 1..K
    position: FloatArray  # (3,) world, m
    node: int  # id of the nearest global-graph node
    visited: bool = False
    near_objects: tuple[int, ...] = ()  # semantic instance ids within reach


@dataclass(frozen=True)
class DecisionLayer:
    """Local waypoints plus the history the BEV draws."""

    waypoints: tuple[Waypoint, ...] = ()
    trajectory: FloatArray = field(default_factory=_empty3)  # past agent positions (N, 3)
    subtask_endpoints: tuple[FloatArray, ...] = ()  # P_1..P_k
    agent: Pose | None = None
