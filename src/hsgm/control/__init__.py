"""hsgm.control: A* on the waypoint graph, path -> primitive actions, stuck detection."""

from hsgm.control.astar import AStarResult, astar, astar_nodes, edge_key
from hsgm.control.config import (
    AStarConfig,
    ControlConfig,
    FollowerConfig,
    MotionConfig,
    StuckConfig,
)
from hsgm.control.follower import FollowStatus, PathFollower
from hsgm.control.primitives import apply_action, bearing_error, step_toward, wrap_angle
from hsgm.control.straight import StraightLineController
from hsgm.control.stuck import StuckDetector

__all__ = [
    "AStarConfig",
    "AStarResult",
    "ControlConfig",
    "FollowStatus",
    "FollowerConfig",
    "MotionConfig",
    "PathFollower",
    "StraightLineController",
    "StuckConfig",
    "StuckDetector",
    "apply_action",
    "astar",
    "astar_nodes",
    "bearing_error",
    "edge_key",
    "step_toward",
    "wrap_angle",
]
