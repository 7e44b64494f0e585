"""Follow an A* path on the waypoint graph with primitive actions (world z-up, metres).

`set_goal` plans with A*; each `next_action(pose, collided)` returns the action that
moves toward the next path point (see `primitives.step_toward`), or None once the goal
is reached or cannot be reached (`status` says which). Path points count as reached
within `waypoint_tolerance_m` (the last one within `goal_tolerance_m`), xy; the path
ends at the goal itself when that lies within `final_leg_m` of its nearest node (a
waypoint 0.4 m away whose node is 0.2 m away must still be walked to). The
follower replans from the current pose after a reported collision (avoiding the edge
it was on, when `block_edge_on_collision`) or when the agent is more than
`drift_replan_m` from the segment it follows; a collision on the leg from the agent to
the path's first node makes the replan begin elsewhere. When the graph changed under the path
(a node moved or vanished, an edge failed its re-test) it replans too; those replans
do not count toward `max_replans`.
"""

from __future__ import annotations

import enum

import numpy as np

from hsgm.control.astar import AStarResult, astar, edge_key
from hsgm.control.config import AStarConfig, FollowerConfig
from hsgm.control.primitives import step_toward
from hsgm.mapping.waypoint_graph import WaypointGraph
from hsgm.types import Action, FloatArray, Pose


class FollowStatus(enum.Enum):
    IDLE = "idle"  # no goal set
    FOLLOWING = "following"
    ARRIVED = "arrived"
    UNREACHABLE = "unreachable"  # A* found no path (see `last_plan.reason`)
    FAILED = "failed"  # too many replans


def distance_to_segment_xy(p: FloatArray, a: FloatArray, b: FloatArray) -> float:
    """xy distance (m) from p to the segment a-b."""
    ab = b[:2] - a[:2]
    t = float(np.clip(np.dot(p[:2] - a[:2], ab) / max(float(np.dot(ab, ab)), 1e-18), 0.0, 1.0))
    return float(np.linalg.norm(p[:2] - (a[:2] + t * ab)))


class PathFollower:
    """A* path -> primitive actions, with replanning."""

    def __init__(
        self,
        graph: WaypointGraph,
        config: FollowerConfig | None = None,
        astar_config: AStarConfig | None = None,
    ) -> None:
        self.graph = graph
        self.config = config or FollowerConfig()
        self.astar_config = astar_config or AStarConfig()
        self.status = FollowStatus.IDLE
        self.last_plan: AStarResult | None = None
        self.replans = 0
        self._goal: FloatArray | None = None
        self._points = np.zeros((0, 3))
        self._nodes: tuple[int, ...] = ()
        self._i = 0  # index of the path point being approached
        self._prev = np.zeros(3)  # where the current segment starts
        self._blocked: set[tuple[int, int]] = set()
        self._blocked_starts: set[int] = set()
        self._graph_version = -1

    @property
    def remaining_path(self) -> FloatArray:
        """(K, 3) path points still ahead, the one being approached first."""
        return self._points[self._i :].copy()

    @property
    def goal(self) -> FloatArray | None:
        return None if self._goal is None else self._goal.copy()

    def cancel(self) -> None:
        self.status = FollowStatus.IDLE
        self._goal = None
        self._points = np.zeros((0, 3))
        self._nodes = ()

    def set_goal(self, goal_xyz: FloatArray, pose: Pose) -> AStarResult:
        """Plan from `pose` to `goal_xyz`; resets the replan count and blocked edges."""
        self._goal = np.asarray(goal_xyz, dtype=np.float64).reshape(3).copy()
        self.replans = 0
        self._blocked.clear()
        self._blocked_starts.clear()
        return self._plan(pose)

    def next_action(self, pose: Pose, collided: bool = False) -> Action | None:
        """The next primitive action, or None when arrived / unreachable / failed / idle.

        `collided`: the environment reported a collision on the previous action.
        """
        if self.status is not FollowStatus.FOLLOWING:
            return None
        if collided and self.config.replan_on_collision:
            self._block_current_edge()
            if not self._replan(pose):
                return None
        elif self.graph.version != self._graph_version and not self._path_still_in_graph():
            self._plan(pose)
            if self.status is not FollowStatus.FOLLOWING:
                return None
        self._advance(pose)
        if self.status is not FollowStatus.FOLLOWING:
            return None
        target = self._points[self._i]
        if distance_to_segment_xy(pose.position, self._prev, target) > self.config.drift_replan_m:
            if not self._replan(pose):
                return None
            self._advance(pose)
            if self.status is not FollowStatus.FOLLOWING:
                return None
        return step_toward(pose, self._points[self._i], self.config.motion)

    # ----------------------------------------------------------------- internals
    def _plan(self, pose: Pose) -> AStarResult:
        goal = self._goal if self._goal is not None else pose.position
        result = astar(self.graph, pose.position, goal, self.astar_config, self._blocked, self._blocked_starts)
        if not result.reachable and (self._blocked or self._blocked_starts):
            self._blocked.clear()  # the blocked edges were the only way: try them again
            self._blocked_starts.clear()
            result = astar(self.graph, pose.position, goal, self.astar_config)
        self.last_plan = result
        self._graph_version = self.graph.version
        if not result.reachable:
            self.status = FollowStatus.UNREACHABLE
            self._points, self._nodes = np.zeros((0, 3)), ()
            return result
        self.status = FollowStatus.FOLLOWING
        self._points, self._nodes = result.points, result.nodes
        if 0.0 < result.goal_snap_m <= self.config.final_leg_m:
            self._points = np.vstack([result.points, goal[None]])  # the goal itself, past its nearest node
        self._i = 0
        self._prev = pose.position.copy()
        self._skip_start(pose)
        return result

    def _replan(self, pose: Pose) -> bool:
        if self.replans >= self.config.max_replans:
            self.status = FollowStatus.FAILED
            return False
        self.replans += 1
        return self._plan(pose).reachable

    def _skip_start(self, pose: Pose) -> None:
        """Drop the start node when the agent already stands past it toward the next one."""
        if len(self._points) < 2:
            return
        p0, p1 = self._points[0, :2], self._points[1, :2]
        if np.linalg.norm(pose.position[:2] - p1) <= np.linalg.norm(p0 - p1):
            self._i = 1

    def _advance(self, pose: Pose) -> None:
        """Move past every path point already reached; ARRIVED after the last one."""
        cfg = self.config
        last = len(self._points) - 1
        while self._i <= last:
            tol = cfg.goal_tolerance_m if self._i == last else cfg.waypoint_tolerance_m
            if np.linalg.norm(pose.position[:2] - self._points[self._i, :2]) > tol:
                return
            self._prev = self._points[self._i].copy()
            self._i += 1
        self.status = FollowStatus.ARRIVED

    def _path_still_in_graph(self) -> bool:
        """Do the remaining path's nodes and edges still exist, unmoved, in the graph?"""
        self._graph_version = self.graph.version
        alive, pos = self.graph.alive, self.graph.positions
        first = max(self._i, 1)
        for k in range(first - 1, len(self._nodes)):
            n = self._nodes[k]
            if n >= len(alive) or not alive[n] or not np.array_equal(pos[n], self._points[k]):
                return False
            if k >= first and not self.graph.has_edge(self._nodes[k - 1], n):
                return False
        return True

    def _block_current_edge(self) -> None:
        if not self.config.block_edge_on_collision or not self._i < len(self._nodes):
            return
        if self._i == 0:  # the agent's own leg to the first node
            self._blocked_starts.add(self._nodes[0])
        else:
            self._blocked.add(edge_key(self._nodes[self._i - 1], self._nodes[self._i]))
