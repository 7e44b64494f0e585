"""Settings of the decision map: global waypoint graph G, local waypoints A_curr, history.

Lengths in metres, angles in degrees, internal z-up world frame. Defaults are the
paper's values where it gives one (agent 0.2 m x 1.2 m, edges <= 1.0 m with
|dz| <= 0.3 m, local waypoints at 1.0 m, 0.3-3.0 m from the agent and 0.3-2.0 m
from obstacles) and the authors' code elsewhere (visited = within 0.8 m of the path).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from hsgm.errors import ConfigError


def _check_positive(owner: str, **values: float) -> None:
    for name, value in values.items():
        if not value > 0.0:
            raise ConfigError(f"{owner}.{name} must be > 0, got {value!r}: set a positive length.")


@dataclass(frozen=True)
class GraphConfig:
    """The global waypoint graph G (paper Sec. 3.2, "Decision Map").

    Node spacing 0.3 m: a 1 m door leaves a 0.6 m wide strip of valid centres for a
    0.2 m agent, and 0.3 m cells always put a node inside it; the authors' 0.5 m
    cells can miss it. Edges <= 1.0 m still let A* cut corners.
    """

    node_voxel_m: float = 0.3  # cell size of the voxel downsampling that makes nodes
    min_cell_fill: float = 0.15  # denoise: a cell needs this fraction of its xy area in nav voxels
    agent_radius_m: float = 0.2  # cylinder radius of the node check (paper r)
    agent_height_m: float = 1.2  # cylinder height above the node (paper h)
    cylinder_below_m: float = 0.05  # the cylinder starts this far below the node (surface voxel)
    stair_exempt: bool = True  # paper isValid: a cylinder touching stair voxels ignores low obstacles ...
    stair_step_m: float = 0.4  # ... those less than this above its centre (steps; walls still block)
    max_edge_m: float = 1.0  # longest edge (paper)
    max_edge_dz_m: float = 0.3  # largest height change of an edge (paper)
    edge_sample_m: float = 0.1  # spacing of the samples interpolated along an edge
    edge_clearance_m: float = 0.2  # obstacle-free radius around each edge sample (swept agent)
    support_radius_m: float = 0.1  # a sample needs a nav voxel within this xy distance ...
    support_dz_m: float = 0.3  # ... and within this height of the sample

    def __post_init__(self) -> None:
        _check_positive(
            "GraphConfig",
            node_voxel_m=self.node_voxel_m,
            agent_radius_m=self.agent_radius_m,
            stair_step_m=self.stair_step_m,
            agent_height_m=self.agent_height_m,
            max_edge_m=self.max_edge_m,
            edge_sample_m=self.edge_sample_m,
            support_radius_m=self.support_radius_m,
        )
        if not 0.0 <= self.min_cell_fill <= 1.0:
            raise ConfigError(f"GraphConfig.min_cell_fill must be in [0, 1], got {self.min_cell_fill!r}.")
        if self.edge_clearance_m < 0.0 or self.support_dz_m < 0.0 or self.max_edge_dz_m < 0.0:
            raise ConfigError("GraphConfig.edge_clearance_m, support_dz_m and max_edge_dz_m must be >= 0.")

    @classmethod
    def authors(cls) -> GraphConfig:
        """The authors' code: 0.5 m node cells, edges checked every 0.2 m."""
        return cls(node_voxel_m=0.5, edge_sample_m=0.2)


SemanticMode = Literal["off", "prefer", "require"]


@dataclass(frozen=True)
class LocalWaypointConfig:
    """Local waypoints A_curr (paper Algorithm 1); the authors' variant is 0.4-3.0 m, 75 deg."""

    voxel_m: float = 1.0  # downsampling resolution of the view's navigable points (paper)
    min_cell_fill: float = 0.05  # denoise: a cell needs this fraction of its xy area in nav voxels
    min_agent_m: float = 0.3  # distance filter: nearest to the agent (xy)
    max_agent_m: float = 3.0  # distance filter: farthest from the agent (xy)
    min_obstacle_m: float | None = 0.3  # distance filter: nearest obstacle (xy), None = off
    max_obstacle_m: float | None = 2.0  # distance filter: farthest obstacle (xy), None = off
    max_bearing_deg: float | None = None  # keep points within this angle of the heading; None = off
    semantic: SemanticMode = "prefer"  # prefer / require points near objects, or ignore objects
    object_radius_m: float = 1.5  # an object is "near" when its box is within this xy distance
    max_waypoints: int | None = 12  # cap on K; near-object points are kept first when "prefer"
    node_snap_m: float = 0.75  # a waypoint maps to the nearest graph node within this distance
    require_reachable: bool = True  # reachability filter: same connected component as the agent

    def __post_init__(self) -> None:
        _check_positive("LocalWaypointConfig", voxel_m=self.voxel_m, node_snap_m=self.node_snap_m)
        if not 0.0 <= self.min_agent_m < self.max_agent_m:
            raise ConfigError(
                "LocalWaypointConfig needs 0 <= min_agent_m < max_agent_m, got "
                f"{self.min_agent_m!r} and {self.max_agent_m!r}."
            )
        if self.semantic not in ("off", "prefer", "require"):
            raise ConfigError(
                f"LocalWaypointConfig.semantic must be 'off', 'prefer' or 'require', got {self.semantic!r}."
            )
        if self.max_waypoints is not None and self.max_waypoints < 1:
            raise ConfigError(f"LocalWaypointConfig.max_waypoints must be >= 1 or None, got {self.max_waypoints!r}.")

    @classmethod
    def authors(cls) -> LocalWaypointConfig:
        """The authors' code: 0.4-3.0 m from the agent, within 75 deg of the heading, no
        obstacle-distance filter (their occlusion test is not reproduced)."""
        return cls(min_agent_m=0.4, max_bearing_deg=75.0, min_obstacle_m=None, max_obstacle_m=None)


@dataclass(frozen=True)
class HistoryConfig:
    """The decision map's history: trajectory, visited waypoints, subtask end points."""

    visited_radius_m: float = 0.8  # a waypoint within this distance of the past path is visited
    max_trajectory_points: int | None = None  # keep only the latest N positions (None = all)
    min_record_step_m: float = 0.0  # skip a position closer than this to the previous one

    def __post_init__(self) -> None:
        _check_positive("HistoryConfig", visited_radius_m=self.visited_radius_m)
        if self.max_trajectory_points is not None and self.max_trajectory_points < 2:
            raise ConfigError(
                f"HistoryConfig.max_trajectory_points must be >= 2 or None, got {self.max_trajectory_points!r}."
            )


@dataclass(frozen=True)
class DecisionConfig:
    """All decision-map settings together."""

    graph: GraphConfig = GraphConfig()
    local: LocalWaypointConfig = LocalWaypointConfig()
    history: HistoryConfig = HistoryConfig()
