"""Settings of the low-level controller (lengths m, angles deg, internal z-up frame).

Defaults: VLN-CE's action space (15 deg turns, 0.25 m forwards), the authors' path
following (reached at 0.3 m, moves <= 1 m in the polar space) and stuck rule
(< 0.2 m moved over 8 steps).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from hsgm.errors import ConfigError

ActionSpace = Literal["vlnce", "polar"]
ControllerKind = Literal["astar", "straight"]


def _positive(owner: str, **values: float) -> None:
    for name, value in values.items():
        if not value > 0.0:
            raise ConfigError(f"{owner}.{name} must be > 0, got {value!r}.")


@dataclass(frozen=True)
class AStarConfig:
    """A* over the waypoint graph (exact; the authors' 100-pop cap is deliberately absent)."""

    max_start_snap_m: float = 1.5  # the start needs a graph node this close (3D)
    start_radius_m: float = 1.0  # the path may begin at any node this close whose straight leg is free ...
    start_clearance_m: float = 0.1  # ... of obstacles this close (the agent may stand near a wall)
    max_goal_snap_m: float | None = None  # ... and the goal a reachable one (None: any distance)

    def __post_init__(self) -> None:
        _positive("AStarConfig", max_start_snap_m=self.max_start_snap_m, start_radius_m=self.start_radius_m,
                  start_clearance_m=self.start_clearance_m)
        if self.max_goal_snap_m is not None:
            _positive("AStarConfig", max_goal_snap_m=self.max_goal_snap_m)


@dataclass(frozen=True)
class MotionConfig:
    """The primitive actions of the environment."""

    action_space: ActionSpace = "vlnce"  # "vlnce": TURN_LEFT/RIGHT + MOVE_FORWARD; "polar"
    turn_step_deg: float = 15.0  # one VLN-CE turn
    forward_step_m: float = 0.25  # one VLN-CE forward step
    max_forward_m: float = 1.0  # longest polar forward move (authors)

    def __post_init__(self) -> None:
        if self.action_space not in ("vlnce", "polar"):
            raise ConfigError(f"MotionConfig.action_space must be 'vlnce' or 'polar', got {self.action_space!r}.")
        _positive(
            "MotionConfig",
            turn_step_deg=self.turn_step_deg,
            forward_step_m=self.forward_step_m,
            max_forward_m=self.max_forward_m,
        )


@dataclass(frozen=True)
class FollowerConfig:
    """Following an A* path with primitive actions."""

    motion: MotionConfig = MotionConfig()
    waypoint_tolerance_m: float = 0.3  # an intermediate path point is reached this close (xy)
    goal_tolerance_m: float = 0.25  # the last path point is reached this close (xy)
    final_leg_m: float = 0.75  # a goal this close to its nearest node ends the path itself (else the node does)
    drift_replan_m: float = 0.5  # replan when this far (xy) from the segment being followed
    replan_on_collision: bool = True  # replan when the environment reports a collision
    block_edge_on_collision: bool = True  # ... avoiding the edge that was being followed
    max_replans: int = 10  # replans per goal before giving up (status FAILED)

    def __post_init__(self) -> None:
        _positive(
            "FollowerConfig",
            waypoint_tolerance_m=self.waypoint_tolerance_m,
            goal_tolerance_m=self.goal_tolerance_m,
            drift_replan_m=self.drift_replan_m,
        )
        if self.max_replans < 0:
            raise ConfigError(f"FollowerConfig.max_replans must be >= 0, got {self.max_replans}.")


@dataclass(frozen=True)
class StuckConfig:
    """Stuck detection: net displacement over the last forward-moving steps."""

    window_steps: int = 8  # steps looked back over (authors: 8; their stop rule uses 20)
    min_displacement_m: float = 0.2  # stuck when the agent moved less than this (authors: 0.2)

    def __post_init__(self) -> None:
        if self.window_steps < 2:
            raise ConfigError(f"StuckConfig.window_steps must be >= 2, got {self.window_steps}.")
        _positive("StuckConfig", min_displacement_m=self.min_displacement_m)


@dataclass(frozen=True)
class ControlConfig:
    """All controller settings; `controller="straight"` is the paper's no-A* ablation."""

    controller: ControllerKind = "astar"
    astar: AStarConfig = AStarConfig()
    follower: FollowerConfig = FollowerConfig()
    stuck: StuckConfig = StuckConfig()

    def __post_init__(self) -> None:
        if self.controller not in ("astar", "straight"):
            raise ConfigError(f"ControlConfig.controller must be 'astar' or 'straight', got {self.controller!r}.")
