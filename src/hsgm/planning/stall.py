"""Decision-level progress watches shared by the planners (world frame, metres)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from hsgm.types import FloatArray


@dataclass
class StallWatch:
    """Counts consecutive decisions in which the distance (m) toward one target (`key`) did not
    beat its best by `margin_m`; a new key or a real improvement starts the count again."""

    margin_m: float
    patience: int
    key: object = None
    best: float = np.inf
    count: int = 0

    def update(self, key: object, distance: float) -> bool:
        """Record one decision at `distance`; True once `patience` decisions brought no progress."""
        if key != self.key or distance < self.best - self.margin_m:
            self.key, self.best, self.count = key, distance, 0
            return False
        self.count += 1
        return self.count >= self.patience

    def reset(self) -> None:
        self.key, self.best, self.count = None, np.inf, 0


@dataclass
class FailedChoices:
    """Waypoints (world frame, m) the agent was sent to at a decision and hardly walked at all
    for before the next one: the follower could not reach them. Waypoints within `radius_m` of
    one are not offered again in the same episode."""

    moved_m: float = 0.3  # walking less than this (xy path length) between two decisions is a failure
    radius_m: float = 0.5
    episode: object = None
    last: tuple[int, FloatArray] | None = None  # (trajectory length at the choice, chosen waypoint xy)
    failed: list[FloatArray] = field(default_factory=list)

    def observe(self, episode: object, trajectory: FloatArray) -> None:
        """At a decision, with the episode's walked positions (N, 3): a new episode starts afresh;
        hardly any walk since the last choice marks that choice failed."""
        if episode != self.episode:
            self.episode, self.last, self.failed = episode, None, []
        traj = np.asarray(trajectory, dtype=np.float64).reshape(-1, 3)
        if self.last is not None and len(traj) and len(traj) >= self.last[0]:
            since = traj[max(self.last[0] - 1, 0) :, :2]
            if float(np.linalg.norm(np.diff(since, axis=0), axis=1).sum()) < self.moved_m:
                self.failed.append(self.last[1])
        self.last = None

    def chose(self, trajectory: FloatArray, target: FloatArray | None) -> None:
        """Record the decision's choice: a waypoint at `target`, or None (a turn or STOP)."""
        n = len(np.asarray(trajectory).reshape(-1, 3))
        self.last = None if target is None else (n, np.asarray(target, dtype=np.float64)[:2].copy())

    def usable(self, positions: FloatArray) -> npt.NDArray[np.bool_]:
        """(K,) False for the waypoints near a failed choice."""
        pos = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
        if not self.failed:
            return np.ones(len(pos), dtype=bool)
        d = np.linalg.norm(pos[:, None, :2] - np.asarray(self.failed)[None, :, :], axis=2)
        return np.asarray(d.min(axis=1) > self.radius_m)
