"""The decision map's history: trajectory, visited waypoints, subtask end points P_1..P_k.

World frame z-up, metres. A waypoint is visited when it lies within
`visited_radius_m` (3D) of the past path, the polyline through the recorded agent
positions (the authors' rule, 0.8 m). `snapshot` produces the `DecisionLayer` the
BEV draws.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from hsgm.mapping.decision_config import HistoryConfig
from hsgm.mapping.layers import DecisionLayer, Waypoint
from hsgm.types import FloatArray, Pose


def distance_to_polyline(points: FloatArray, polyline: FloatArray) -> FloatArray:
    """Distance (m) from each point (N, 3) to the polyline (M, 3); inf if M == 0."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    line = np.asarray(polyline, dtype=np.float64).reshape(-1, 3)
    if len(line) == 0:
        return np.full(len(p), np.inf)
    if len(line) == 1:
        return np.asarray(np.linalg.norm(p - line[0], axis=1))
    a, b = line[:-1], line[1:]
    ab = b - a
    len2 = np.maximum(np.sum(ab * ab, axis=1), 1e-18)
    t = np.clip(np.einsum("nmk,mk->nm", p[:, None, :] - a[None], ab) / len2, 0.0, 1.0)
    closest = a[None] + t[..., None] * ab[None]
    return np.asarray(np.linalg.norm(p[:, None, :] - closest, axis=2).min(axis=1))


class History:
    """Agent positions so far and the end point of each finished subtask."""

    def __init__(self, config: HistoryConfig | None = None) -> None:
        self.config = config or HistoryConfig()
        self._trajectory: list[FloatArray] = []
        self._endpoints: list[FloatArray] = []
        self._last_pose: Pose | None = None

    def reset(self) -> None:
        self._trajectory.clear()
        self._endpoints.clear()
        self._last_pose = None

    def record(self, pose: Pose) -> None:
        """Append the agent's position (skipped if it moved less than min_record_step_m)."""
        self._last_pose = pose
        p = pose.position.copy()
        if self._trajectory and (np.linalg.norm(p - self._trajectory[-1]) < self.config.min_record_step_m):
            return
        self._trajectory.append(p)
        cap = self.config.max_trajectory_points
        if cap is not None and len(self._trajectory) > cap:
            del self._trajectory[: len(self._trajectory) - cap]

    def end_subtask(self, pose: Pose) -> None:
        """Record P_k, where the current subtask finished."""
        self._endpoints.append(pose.position.copy())

    @property
    def trajectory(self) -> FloatArray:
        """(N, 3) recorded agent positions, oldest first."""
        if not self._trajectory:
            return np.zeros((0, 3))
        return np.array(self._trajectory)

    @property
    def subtask_endpoints(self) -> tuple[FloatArray, ...]:
        return tuple(p.copy() for p in self._endpoints)

    def visited_mask(self, points: FloatArray) -> np.ndarray:
        """Per point (N, 3): within visited_radius_m of the past path?"""
        d = distance_to_polyline(points, self.trajectory)
        return np.asarray(d <= self.config.visited_radius_m)

    def mark_visited(self, waypoints: tuple[Waypoint, ...]) -> tuple[Waypoint, ...]:
        """The same waypoints with `visited` set by the past-path rule."""
        if not waypoints:
            return ()
        mask = self.visited_mask(np.array([w.position for w in waypoints]))
        return tuple(replace(w, visited=bool(v)) for w, v in zip(waypoints, mask, strict=True))

    def snapshot(self, waypoints: tuple[Waypoint, ...] = (), agent: Pose | None = None) -> DecisionLayer:
        """The DecisionLayer for the BEV: waypoints (visited flags set), trajectory, P_1..P_k."""
        return DecisionLayer(
            waypoints=self.mark_visited(waypoints),
            trajectory=self.trajectory,
            subtask_endpoints=self.subtask_endpoints,
            agent=agent if agent is not None else self._last_pose,
        )
