"""Ground-truth follower: a greedy geodesic follower in VLN-CE's action space (internal frame).

Like habitat's ShortestPathFollower: at every step it asks the navmesh for the
shortest path to the goal, turns (15 deg steps) toward the path's next corner until
within half a turn of it, then moves forward (0.25 m, sliding), and calls STOP once
the geodesic distance to the goal is below `stop_distance_m`. The `_gt` record it
returns has the actions (ending in 0), the number of forward steps, and the
locations: the start plus the position after every forward step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from hsgm.datasets.dataset import GroundTruth
from hsgm.geometry.frames import wrap_angle
from hsgm.sim.env import EnvConfig
from hsgm.types import FloatArray, Pose, VlnceAction


class FollowSurface(Protocol):
    """What the follower needs from a navmesh (internal frame, metres)."""

    def geodesic_distance(self, a: FloatArray, b: FloatArray) -> float: ...

    def shortest_path(self, a: FloatArray, b: FloatArray) -> FloatArray: ...

    def try_step(self, a: FloatArray, b: FloatArray) -> tuple[FloatArray, bool]: ...


@dataclass(frozen=True)
class GtFollowerConfig:
    """The follower's stopping rule; its motion (VLN-CE's discrete steps) and step cap are the env's."""

    env: EnvConfig = field(default_factory=EnvConfig)  # forward step, turn angle and step cap come from here
    stop_distance_m: float = 0.25  # STOP once the geodesic distance to the goal is below this
    corner_reached_m: float = 0.1  # a path corner closer than this counts as passed
    max_stuck_steps: int = 8  # forward steps in a row that make no progress before giving up

    @property
    def forward_m(self) -> float:
        """MOVE_FORWARD step (m)."""
        return self.env.forward_step_m

    @property
    def turn_deg(self) -> float:
        """TURN_LEFT / TURN_RIGHT angle (deg)."""
        return self.env.turn_angle_deg

    @property
    def max_steps(self) -> int:
        """The episode's step limit."""
        return self.env.max_steps


def follow(
    surface: FollowSurface,
    start: Pose,
    goal: FloatArray,
    cfg: GtFollowerConfig = GtFollowerConfig(),
) -> GroundTruth | None:
    """Drive from `start` to `goal`; the `_gt` record, or None if the goal is not reached."""
    from hsgm.sim.motion import apply_vlnce

    goal = np.asarray(goal, dtype=np.float64)
    pose = start
    actions: list[int] = []
    locations = [pose.position.copy()]
    stuck = 0
    half_turn = math.radians(cfg.turn_deg) / 2 + 1e-6
    while len(actions) < cfg.max_steps:
        distance = surface.geodesic_distance(pose.position, goal)
        if not math.isfinite(distance):
            return None
        if distance < cfg.stop_distance_m:
            actions.append(int(VlnceAction.STOP))
            return GroundTruth(tuple(actions), len(locations) - 1, np.array(locations))
        corner = next_corner(surface.shortest_path(pose.position, goal), pose.position, cfg)
        wanted = math.atan2(corner[1] - pose.position[1], corner[0] - pose.position[0])
        error = float(wrap_angle(wanted - pose.yaw))
        if abs(error) > half_turn:
            action = VlnceAction.TURN_LEFT if error > 0 else VlnceAction.TURN_RIGHT
        else:
            action = VlnceAction.MOVE_FORWARD
        new_pose, _ = apply_vlnce(surface, pose, action, cfg.forward_m, cfg.turn_deg)
        actions.append(int(action))
        if action is VlnceAction.MOVE_FORWARD:
            moved = float(np.linalg.norm(new_pose.position - pose.position))
            stuck = stuck + 1 if moved < 0.2 * cfg.forward_m else 0
            if stuck >= cfg.max_stuck_steps:
                return None
            locations.append(new_pose.position.copy())
        pose = new_pose
    return None


def next_corner(path: FloatArray, position: FloatArray, cfg: GtFollowerConfig) -> FloatArray:
    """The first point of `path` horizontally farther than `corner_reached_m` from `position`."""
    path = np.asarray(path, dtype=np.float64).reshape(-1, 3)
    far = np.linalg.norm(path[:, :2] - position[:2], axis=1) > cfg.corner_reached_m
    idx = np.nonzero(far)[0]
    return path[idx[0]] if len(idx) else path[-1]
