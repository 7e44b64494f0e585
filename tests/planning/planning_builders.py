"""Builders of synthetic planner inputs: waypoints, semantic instances, decision contexts.

Imported by the planning tests (a uniquely named module, not a conftest).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from hsgm.mapping.layers import GeometricLayer, SemanticInstance, SemanticLayer, Waypoint
from hsgm.planning import (
    ActionKind,
    DecisionContext,
    StopOutcome,
    SubtaskTracker,
    TrackerConfig,
    decompose,
)
from hsgm.types import Pose


def waypoints(points: Sequence[Sequence[float]], visited: Sequence[bool] = ()) -> tuple[Waypoint, ...]:
    """Waypoints 1..K at the given (x, y) or (x, y, z) positions (world, m)."""
    out = []
    for i, p in enumerate(points):
        xyz = np.array([*p, 0.0][:3], dtype=np.float64) if len(p) == 2 else np.asarray(p, float)
        out.append(Waypoint(i + 1, xyz, i, visited=bool(visited[i]) if visited else False))
    return tuple(out)


def instance(
    iid: int,
    label: str,
    xy: Sequence[float],
    size: float = 0.6,
    color: tuple[int, int, int] = (128, 128, 130),
    floor: int = 0,
) -> SemanticInstance:
    return SemanticInstance(
        iid, label, np.array([xy[0], xy[1], 0.4]), np.array([size, size, 0.8]), color, 500, 3, floor
    )


def make_context(
    instruction: str,
    subtask_index: int = 0,
    pose: Sequence[float] = (0.0, 0.0, 0.0),
    points: Sequence[Sequence[float]] = (),
    objects: Sequence[SemanticInstance] = (),
    **kw: Any,
) -> DecisionContext:
    """A context for `instruction`: pose (x, y, yaw[, z]), waypoints at `points`, `objects`."""
    subtasks = tuple(decompose(instruction))
    p = Pose(np.array([pose[0], pose[1], pose[3] if len(pose) > 3 else 0.0]), float(pose[2]))
    return DecisionContext(
        instruction=instruction,
        pose=p,
        subtask=subtasks[subtask_index],
        subtask_index=subtask_index,
        subtask_count=len(subtasks),
        subtasks=subtasks,
        waypoints=kw.pop("wps", None) or waypoints(points),
        semantic=SemanticLayer(tuple(objects)),
        **kw,
    )


@dataclass
class ToyWorld:
    """A closed loop without a simulator: an open rectangle, objects, a ring of waypoints.

    The agent teleports to the waypoint chosen; objects enter the semantic layer once within
    `sight_m`; waypoints closer than 0.4 m to an object box or outside the bounds are dropped.
    """

    objects: Sequence[SemanticInstance]
    bounds: tuple[float, float, float, float] = (-10.0, 10.0, -10.0, 10.0)  # xmin xmax ymin ymax
    sight_m: float = 6.0
    ring_m: tuple[float, ...] = (1.2, 2.5)

    def waypoints_at(self, pose: Pose, traj: np.ndarray) -> tuple[Waypoint, ...]:
        ang = pose.yaw + np.deg2rad(np.arange(0, 360, 30))
        pts = np.concatenate([pose.position[:2] + r * np.c_[np.cos(ang), np.sin(ang)] for r in self.ring_m])
        x0, x1, y0, y1 = self.bounds
        keep = (pts[:, 0] > x0) & (pts[:, 0] < x1) & (pts[:, 1] > y0) & (pts[:, 1] < y1)
        for o in self.objects:
            d = np.abs(pts - o.center[:2]) - 0.5 * o.extent[:2]
            keep &= np.linalg.norm(np.maximum(d, 0), axis=1) > 0.4
        pts = pts[keep]
        visited = [bool(len(traj)) and float(np.min(np.linalg.norm(traj[:, :2] - p, axis=1))) < 0.8 for p in pts]
        return waypoints([tuple(p) for p in pts], visited)

    def seen(self, pose: Pose, seen: dict[int, SemanticInstance]) -> SemanticLayer:
        for o in self.objects:
            if np.linalg.norm(o.center[:2] - pose.position[:2]) <= self.sight_m:
                seen[o.id] = o
        return SemanticLayer(tuple(seen.values()))

    def run(
        self, planner: Any, instruction: str, pose: Pose, max_decisions: int = 60, **kw: Any
    ) -> tuple[Pose, int, list[str]]:
        """Run until the episode ends; (final pose, decisions, action labels)."""
        subtasks = (
            tuple(planner.decompose(instruction)) if kw.get("task", "vln") == "vln" else tuple(decompose(instruction))
        )
        tracker = SubtaskTracker(subtasks, pose, TrackerConfig(step_limit=1000))
        traj = [pose.position.copy()]
        seen: dict[int, SemanticInstance] = {}
        labels: list[str] = []
        for n in range(max_decisions):
            tarr = np.array(traj)
            wps = self.waypoints_at(pose, tarr)
            ctx = DecisionContext(
                instruction=instruction,
                pose=pose,
                subtask=subtasks[tracker.index],
                subtask_index=tracker.index,
                subtask_count=len(subtasks),
                subtasks=subtasks,
                waypoints=wps,
                semantic=self.seen(pose, seen),
                trajectory=tarr,
                subtask_start=tracker.anchor(),
                subtask_steps=tracker.steps_in_subtask,
                stop_pending=tracker.stop_pending,
                episode_id="toy",
                **kw,
            )
            action = planner.decide(ctx).action
            labels.append(action.label)
            tracker.on_step()
            if action.kind is ActionKind.STOP:
                if tracker.on_stop(pose) is StopOutcome.EPISODE_DONE:
                    return pose, n + 1, labels
                continue
            tracker.on_action()
            if action.kind is ActionKind.WAYPOINT:
                target = next(w for w in wps if w.id == action.waypoint).position
                step = target - pose.position
                pose = Pose(target, float(np.arctan2(step[1], step[0])))
                traj.append(target.copy())
            else:
                turn = {ActionKind.LEFT: np.pi / 2, ActionKind.RIGHT: -np.pi / 2, ActionKind.AROUND: np.pi}
                pose = Pose(pose.position, pose.yaw + turn[action.kind])
        return pose, max_decisions, labels


def two_rooms() -> GeometricLayer:
    """Two 3 x 2 m rooms side by side (x < 0 and x > 0.2), a wall at x = 0.1 with a door at y in [1.5, 2)."""
    xs, ys = np.meshgrid(np.arange(-3.0, 3.2, 0.1) + 0.05, np.arange(0.0, 2.0, 0.1) + 0.05)
    wall_x = (xs > 0.0) & (xs < 0.2)
    door = wall_x & (ys > 1.5)
    nav_mask = ~wall_x | door
    nav = np.c_[xs[nav_mask], ys[nav_mask], np.zeros(int(nav_mask.sum()))]
    wall = np.c_[xs[wall_x & ~door], ys[wall_x & ~door], np.ones(int((wall_x & ~door).sum()))]
    bx = np.arange(-3.1, 3.3, 0.1)
    border = np.concatenate([np.c_[bx, np.full_like(bx, -0.05)], np.c_[bx, np.full_like(bx, 2.05)],
                             np.c_[np.full(21, -3.05), np.linspace(0, 2, 21)],
                             np.c_[np.full(21, 3.25), np.linspace(0, 2, 21)]])  # fmt: skip
    obstacles = np.vstack([wall, np.c_[border, np.ones(len(border))]])
    return GeometricLayer(0.1, 0, 0.0, nav_points=nav, obstacle_points=obstacles)
