"""Scores of the local waypoints for the rule-based planner (world frame, metres, radians).

Every choice that is not "the waypoint nearest a grounded target" ranks the waypoints by the
same terms: agreement with a wanted bearing, distance from the path walked (novelty), not yet
visited, step length, unexplored space near the waypoint (frontier cells) and, when exploring,
the walk from the waypoint to the nearest frontier.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hsgm.planning.context import DecisionContext
from hsgm.planning.frontier import FrontierMap, frontier_scores
from hsgm.types import FloatArray


@dataclass(frozen=True)
class ScoreWeights:
    """Weights of the waypoint score's terms."""

    direction: float = 1.0  # agreement with the wanted bearing
    novelty: float = 1.0  # distance from the past path (capped at 2 m)
    unvisited: float = 0.5  # bonus of an unvisited waypoint
    distance: float = 0.3  # step length (capped at 3 m)
    frontier: float = 1.0  # frontier cells (unexplored space) near a waypoint
    frontier_path: float = 0.5  # exploring: penalty per metre of walk from a waypoint to the nearest frontier


def bearings(ctx: DecisionContext) -> FloatArray:
    """(K,) bearing (rad, + left, in [-pi, pi)) of each waypoint relative to the agent's heading."""
    pos = ctx.waypoint_positions()
    if len(pos) == 0:
        return np.zeros(0)
    rel = pos[:, :2] - ctx.pose.position[:2]
    ang = np.arctan2(rel[:, 1], rel[:, 0]) - ctx.pose.yaw
    return np.asarray((ang + np.pi) % (2 * np.pi) - np.pi)


def novelty(ctx: DecisionContext, pos: FloatArray) -> FloatArray:
    """(K,) horizontal distance (m, capped at 2) from each of `pos` (K, 3) to the past path."""
    traj = np.asarray(ctx.trajectory, dtype=np.float64).reshape(-1, 3)
    if len(traj) == 0:
        return np.full(len(pos), 2.0)
    d = np.linalg.norm(pos[:, None, :2] - traj[None, ::2, :2], axis=2).min(axis=1)
    return np.asarray(np.minimum(d, 2.0))


def waypoint_scores(
    ctx: DecisionContext, weights: ScoreWeights, frontier: FrontierMap | None, bearing: float | None
) -> FloatArray:
    """(K,) score of each waypoint (higher is better): wanted `bearing` (rad, None: any),
    novelty, unvisited, step length, frontier cells near it."""
    pos = ctx.waypoint_positions()
    reach = np.linalg.norm(pos[:, :2] - ctx.pose.position[:2], axis=1)
    unvisited = np.array([not w.visited for w in ctx.waypoints], dtype=np.float64)
    cells = np.zeros((0, 2)) if frontier is None else frontier.cells
    score = (
        weights.novelty * novelty(ctx, pos)
        + weights.unvisited * unvisited
        + weights.distance * np.minimum(reach, 3.0)
        + weights.frontier * frontier_scores(cells, pos)
    )
    if bearing is not None:
        score += weights.direction * 2.0 * np.cos(bearings(ctx) - bearing)
    return np.asarray(score)


def explore_scores(
    ctx: DecisionContext, weights: ScoreWeights, frontier: FrontierMap | None, bearing: float | None
) -> FloatArray:
    """(K,) `waypoint_scores` less the walk (m, capped at 20) from each waypoint to the nearest
    frontier."""
    score = waypoint_scores(ctx, weights, frontier, bearing)
    if frontier is not None and frontier.frontier.any():
        walk = frontier.distances(ctx.waypoint_positions())
        score -= weights.frontier_path * np.minimum(walk, 20.0)
    return score
