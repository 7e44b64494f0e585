"""The oracle planner: a diagnostic upper bound of the map + waypoint + control stack.

It picks the local waypoint that best advances toward the goal and STOPs there. It alone is
handed what only the simulator knows (`PrivilegedInfo`, by the evaluator, through its
factory). When that holds the simulator's geodesic distance to the goal (`goal_distance`, as
habitat's shortest-path follower reads the navmesh), that distance scores the waypoints:
it knows walls and floors. Otherwise it reads the episode's reference path (or goal):
progress by arc length along the path, penalised by lateral offset, and near the goal the
walk over the mapped floor (a waypoint behind the wall of the goal's room is close in a
straight line only). World frame, metres.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from hsgm.errors import PlannerError
from hsgm.planning.context import AROUND, LEFT, RIGHT, STOP, AgentTask, Decision, DecisionContext, PlannerAction
from hsgm.planning.frontier import frontier_map
from hsgm.planning.stall import StallWatch
from hsgm.planning.subtasks import Subtask
from hsgm.types import FloatArray


@dataclass(frozen=True)
class OracleConfig:
    """Oracle thresholds (m) and the weight of leaving the reference path."""

    stop_distance_m: float = 0.5  # STOP this close to the goal (well inside the 3 m radius)
    lateral_weight: float = 1.5  # metres of progress one metre off the path costs
    z_weight: float = 2.0  # height differences count this much more (other floor = far)
    min_progress_m: float = 0.2  # a waypoint must advance this much to be worth taking
    patience: int = 4  # decisions without beating the best distance left before settling (STOP when close)
    settle_patience: int = 12  # ...and this many before settling anywhere within `settle_fraction`
    settle_fraction: float = 0.8  # of the success radius (it turns between two waypoints short of the goal)
    near_goal_m: float = 1.5  # this close (straight line) to the goal, the walk to it decides


@dataclass(frozen=True)
class PrivilegedInfo:
    """What only the simulator knows of one episode (internal frame, m): for the oracle alone."""

    episode_id: str
    goal_position: FloatArray | None = None  # (3,)
    reference_path: FloatArray | None = None  # (N, 3), the reference (or ground-truth) path
    goal_distance: Callable[[FloatArray], FloatArray] | None = None  # (N, 3) -> (N,) geodesic m to the goal


def _project(path: FloatArray, points: FloatArray, z_weight: float) -> tuple[FloatArray, FloatArray]:
    """(arc length along `path` of each point's projection, distance to the path), both (N,)."""
    scale = np.array([1.0, 1.0, z_weight])
    P = path * scale
    Q = points.reshape(-1, 3) * scale
    a, b = P[:-1], P[1:]
    seg = b - a
    seg_len = np.linalg.norm(seg, axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seg_len)])
    denom = np.maximum(seg_len**2, 1e-12)
    t = np.clip(np.einsum("nsk,sk->ns", Q[:, None, :] - a[None], seg) / denom, 0.0, 1.0)
    foot = a[None] + t[..., None] * seg[None]
    dist = np.linalg.norm(Q[:, None, :] - foot, axis=2)  # (N, S)
    arc = cum[:-1][None] + t * seg_len[None]
    # prefer the latest segment among near-equal distances, so loops do not pull backwards
    best = np.argmin(dist - 1e-6 * np.arange(dist.shape[1])[None], axis=1)
    rows = np.arange(len(Q))
    return arc[rows, best], dist[rows, best]


class OraclePlanner:
    """Follows the reference path to the goal; needs the episode's `PrivilegedInfo` (a path or a goal)."""

    name = "oracle"

    def __init__(self, config: OracleConfig | None = None, privileged: PrivilegedInfo | None = None) -> None:
        self.config = config or OracleConfig()
        self.privileged = privileged
        self._watch = StallWatch(self.config.min_progress_m, self.config.patience)  # keyed by episode

    def reset(self, task: AgentTask) -> None:
        """A new episode: it must be the one the privileged information is about."""
        if self.privileged is not None and task.episode_id != self.privileged.episode_id:
            raise PlannerError(f"episode {task.episode_id}: the oracle was built with the privileged information "
                               f"of episode {self.privileged.episode_id}; build one oracle per episode")
        self._watch.reset()

    def decompose(self, instruction: str) -> list[Subtask]:
        """One subtask: the whole instruction (the oracle needs no language)."""
        text = instruction.strip()
        start = instruction.find(text) if text else 0
        return [Subtask(text, (), (start, start + len(text)))]

    def decide(self, ctx: DecisionContext) -> Decision:
        t0 = time.perf_counter()
        action, why = self._choose(ctx)
        return Decision(
            action=action, thought=why, plan=f"action {action.label}", raw_text=why, latency_s=time.perf_counter() - t0
        )

    def _path(self, ctx: DecisionContext) -> FloatArray:
        info = self.privileged
        goal = None if info is None else info.goal_position
        path = None if info is None else info.reference_path
        if path is None or len(path) == 0:
            if goal is None:
                raise PlannerError(
                    f"episode {ctx.episode_id}: the oracle planner needs the episode's reference "
                    "path or goal position (PrivilegedInfo, given to its factory by the evaluator)"
                )
            path = np.asarray(goal, dtype=np.float64).reshape(1, 3)
        path = np.asarray(path, dtype=np.float64).reshape(-1, 3)
        if goal is not None and np.linalg.norm(path[-1] - np.asarray(goal)) > 1e-6:
            path = np.vstack([path, np.asarray(goal, dtype=np.float64).reshape(1, 3)])
        if len(path) == 1:  # a goal only: the straight segment from the agent
            path = np.vstack([ctx.pose.position, path])
        return path

    def _choose(self, ctx: DecisionContext) -> tuple[PlannerAction, str]:
        cfg = self.config
        path = self._path(ctx)
        goal = path[-1]
        scale = np.array([1.0, 1.0, cfg.z_weight])
        to_goal = float(np.linalg.norm((goal - ctx.pose.position) * scale))
        if to_goal <= cfg.stop_distance_m:
            return STOP, f"at the goal ({to_goal:.2f} m)"
        total = float(np.sum(np.linalg.norm(np.diff(path * scale, axis=0), axis=1)))
        arc0, lat0 = _project(path, ctx.pose.position, cfg.z_weight)
        here = total - arc0[0] + cfg.lateral_weight * lat0[0]
        pos = ctx.waypoint_positions()
        distance = None if self.privileged is None else self.privileged.goal_distance
        geodesic = None if distance is None else distance(np.vstack([ctx.pose.position, pos]))
        if geodesic is not None and np.isfinite(geodesic[0]):
            here = to_goal = float(geodesic[0])
            walk = np.full(len(pos) + 1, np.inf)
        else:
            geodesic = None
            walk = self._walk_to_goal(ctx, goal, np.vstack([ctx.pose.position, pos]), scale)
            to_goal = float(walk[0]) if np.isfinite(walk[0]) else to_goal  # the walk, where the map knows it
        close = to_goal <= ctx.goal_radius * 0.5
        if self._watch.update(ctx.episode_id, here) and close:
            return STOP, f"no progress for {cfg.patience} decisions; goal {to_goal:.2f} m away"
        if self._watch.count >= cfg.settle_patience and to_goal <= ctx.goal_radius * cfg.settle_fraction:
            return STOP, f"no progress for {cfg.settle_patience} decisions; goal {to_goal:.2f} m away"
        if len(pos) == 0:
            return self._turn_toward(ctx, path, arc0[0]) or LEFT, "no waypoints: turning"
        if geodesic is not None:  # the simulator's shortest path to the goal: walls and floors included
            remaining = np.asarray(geodesic[1:], dtype=np.float64)
        else:
            arc, lat = _project(path, pos, cfg.z_weight)
            remaining = total - arc + cfg.lateral_weight * lat
            # near the goal the walk to it decides (the path's end may be off the waypoint grid)
            remaining = np.minimum(remaining, walk[1:])
        i = int(np.argmin(remaining))
        if remaining[i] > here - cfg.min_progress_m:
            if close:
                return STOP, f"no waypoint gets closer; goal {to_goal:.2f} m away"
            turn = self._turn_toward(ctx, path, arc0[0])
            if turn is not None:
                return turn, "no waypoint advances: turning toward the path"
        k = ctx.waypoints[i].id
        return PlannerAction.to_waypoint(k), f"waypoint {k}: {remaining[i]:.1f} m left on the path"

    def _walk_to_goal(self, ctx: DecisionContext, goal: FloatArray, points: FloatArray, scale: FloatArray) -> FloatArray:
        """(K,) walking distance (m) over the mapped floor from each point to the goal, for points
        within `near_goal_m` of it (straight line, z weighted); inf elsewhere, or everywhere when
        the goal is not on the mapped floor (it may lie behind a wall: progress along the path decides)."""
        direct = np.linalg.norm((points - goal) * scale, axis=1)
        near = direct < self.config.near_goal_m
        out = np.full(len(points), np.inf)
        if not near.any():
            return out
        fm = frontier_map(ctx.geometric) if ctx.geometric is not None else None
        field = None if fm is None else fm.walk_to_box(goal, np.zeros(3), fm.cell_m)
        if fm is None or field is None:  # the goal's surroundings are not mapped: the path decides
            return out
        out[near] = fm.lookup(field, points[near]) + np.abs(points[near, 2] - goal[2]) * scale[2]
        return out

    def _turn_toward(self, ctx: DecisionContext, path: FloatArray, arc: float) -> PlannerAction | None:
        """LEFT / RIGHT / AROUND toward the path ~1.5 m ahead; None when it is already ahead."""
        cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
        s = min(arc + 1.5, cum[-1])
        j = int(np.clip(np.searchsorted(cum, s), 1, len(path) - 1))
        rel = path[j, :2] - ctx.pose.position[:2]
        bearing = (np.arctan2(rel[1], rel[0]) - ctx.pose.yaw + np.pi) % (2 * np.pi) - np.pi
        if abs(bearing) > np.deg2rad(135):
            return AROUND
        if abs(bearing) < np.deg2rad(45):
            return None
        return LEFT if bearing > 0 else RIGHT
