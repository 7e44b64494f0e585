"""Exact A* over the global waypoint graph G (world z-up, metres).

Edge cost and heuristic are 3D Euclidean lengths (the heuristic is consistent, so the
first time the goal is popped its cost is optimal). There is no pop limit: a goal that
cannot be reached comes back as an explicit unreachable `AStarResult` with a reason.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Collection
from dataclasses import dataclass, field

import numpy as np

from hsgm.control.config import AStarConfig
from hsgm.mapping.waypoint_graph import WaypointGraph
from hsgm.types import FloatArray


def _no_points() -> FloatArray:
    return np.zeros((0, 3))


@dataclass(frozen=True)
class AStarResult:
    """A shortest path on G, or why there is none."""

    reachable: bool
    nodes: tuple[int, ...] = ()  # node ids from start to goal
    points: FloatArray = field(default_factory=_no_points)  # (K, 3) their positions
    cost: float = math.inf  # path length (m)
    start_node: int | None = None
    goal_node: int | None = None
    goal_snap_m: float = math.inf  # distance from the asked goal to goal_node
    expanded: int = 0  # nodes popped
    reason: str = ""  # why unreachable ("" when reachable)


def edge_key(i: int, j: int) -> tuple[int, int]:
    """Undirected edge key, for `blocked_edges`."""
    return (i, j) if i < j else (j, i)


def astar(
    graph: WaypointGraph,
    start_xyz: FloatArray,
    goal_xyz: FloatArray,
    config: AStarConfig | None = None,
    blocked_edges: Collection[tuple[int, int]] = (),
) -> AStarResult:
    """Shortest path from the node nearest `start_xyz` to the reachable node nearest `goal_xyz`.

    "Reachable" means in the start node's connected component; with `blocked_edges`
    (pairs made with `edge_key`) the search may still find no path.
    """
    cfg = config or AStarConfig()
    start = graph.nearest_node(start_xyz, cfg.max_start_snap_m)
    if start is None:
        return AStarResult(False, reason=f"no graph node within {cfg.max_start_snap_m} m of start")
    goal_p = np.asarray(goal_xyz, dtype=np.float64).reshape(3)
    component = int(graph.components()[start])
    limit = math.inf if cfg.max_goal_snap_m is None else cfg.max_goal_snap_m
    goal = graph.nearest_node(goal_p, limit, component=component)
    if goal is None:
        return AStarResult(False, start_node=start, reason=f"no node reachable from start within {limit} m of goal")
    snap = float(np.linalg.norm(graph.positions[goal] - goal_p))
    result = astar_nodes(graph, start, goal, blocked_edges)
    return AStarResult(
        result.reachable,
        result.nodes,
        result.points,
        result.cost,
        start,
        goal,
        snap,
        result.expanded,
        result.reason,
    )


def astar_nodes(
    graph: WaypointGraph, start: int, goal: int, blocked_edges: Collection[tuple[int, int]] = ()
) -> AStarResult:
    """Exact A* between two node ids."""
    alive = graph.alive
    if not (0 <= start < len(alive) and alive[start] and 0 <= goal < len(alive) and alive[goal]):
        return AStarResult(False, start_node=start, goal_node=goal, reason="start or goal not a node")
    pos = graph.position_list()
    gx, gy, gz = pos[goal]
    adj = graph.adjacency
    blocked = set(blocked_edges)
    h_cache: dict[int, float] = {}

    def h(v: int) -> float:
        d = h_cache.get(v)
        if d is None:
            x, y, z = pos[v]
            d = h_cache[v] = math.sqrt((x - gx) ** 2 + (y - gy) ** 2 + (z - gz) ** 2)
        return d

    g = {start: 0.0}
    parent = {start: start}
    heap = [(h(start), 0.0, start)]
    closed: set[int] = set()
    while heap:
        _, gu, u = heapq.heappop(heap)
        if u in closed:
            continue
        closed.add(u)
        if u == goal:
            return _result(graph, parent, start, goal, gu, len(closed))
        for v, w in adj[u].items():
            if v in closed or (blocked and edge_key(u, v) in blocked):
                continue
            gv = gu + w
            if gv < g.get(v, math.inf):
                g[v] = gv
                parent[v] = u
                heapq.heappush(heap, (gv + h(v), gv, v))
    return AStarResult(False, start_node=start, goal_node=goal, expanded=len(closed), reason="no path in graph")


def _result(
    graph: WaypointGraph, parent: dict[int, int], start: int, goal: int, cost: float, expanded: int
) -> AStarResult:
    nodes = [goal]
    while nodes[-1] != start:
        nodes.append(parent[nodes[-1]])
    nodes.reverse()
    points = graph.positions[nodes].copy()
    return AStarResult(True, tuple(nodes), points, cost, start, goal, 0.0, expanded)
