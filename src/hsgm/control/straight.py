"""The straight-line controller of the paper's "w/o plan-control separation" ablation.

It heads straight for the target, ignoring the waypoint graph: turn to face it, then
move forward (VLN-CE steps or one polar move), until within `goal_tolerance_m` (xy).
No replanning: collisions are the environment's to slide along and the stuck
detector's to notice.
"""

from __future__ import annotations

import numpy as np

from hsgm.control.config import FollowerConfig
from hsgm.control.follower import FollowStatus
from hsgm.control.primitives import step_toward
from hsgm.types import Action, FloatArray, Pose


class StraightLineController:
    """Same interface as `PathFollower` (set_goal / next_action / status), no graph."""

    def __init__(self, config: FollowerConfig | None = None) -> None:
        self.config = config or FollowerConfig()
        self.status = FollowStatus.IDLE
        self._goal: FloatArray | None = None

    @property
    def goal(self) -> FloatArray | None:
        return None if self._goal is None else self._goal.copy()

    def cancel(self) -> None:
        self.status = FollowStatus.IDLE
        self._goal = None

    def set_goal(self, goal_xyz: FloatArray, pose: Pose) -> None:
        self._goal = np.asarray(goal_xyz, dtype=np.float64).reshape(3).copy()
        self.status = FollowStatus.FOLLOWING

    def next_action(self, pose: Pose, collided: bool = False) -> Action | None:
        """The next primitive action toward the goal, or None once there (or idle)."""
        if self.status is not FollowStatus.FOLLOWING or self._goal is None:
            return None
        if np.linalg.norm(pose.position[:2] - self._goal[:2]) <= self.config.goal_tolerance_m:
            self.status = FollowStatus.ARRIVED
            return None
        return step_toward(pose, self._goal, self.config.motion)
