"""Exact A* over the global waypoint graph G (world z-up, metres).

Edge cost and heuristic are 3D Euclidean lengths (the heuristic is consistent, so the
first time the goal is popped its cost is optimal). There is no pop limit: a goal that
cannot be reached comes back as an explicit unreachable `AStarResult` with a reason.

The path starts at whichever node within `start_radius_m` gives the shortest total
(straight leg from the agent + path), among those whose leg passes the graph's edge
test: the nearest node may lie behind a wall corner or behind the agent. With no
free leg (a graph without layers, an agent pressed against a wall) it starts at the
nearest node, as the paper's planner does.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Collection, Mapping
from dataclasses import dataclass, field, replace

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
    cost: float = math.inf  # path length on G from start_node (m), without the agent's leg to it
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
    blocked_starts: Collection[int] = (),
) -> AStarResult:
    """Shortest path from the agent at `start_xyz` to the reachable node nearest `goal_xyz`.

    "Reachable" means in the start nodes' connected component; with `blocked_edges`
    (pairs made with `edge_key`) the search may still find no path. `blocked_starts`:
    nodes the path must not begin at (their leg from the agent hit something).
    """
    cfg = config or AStarConfig()
    legs = start_legs(graph, start_xyz, cfg, blocked_starts)
    if not legs:
        return AStarResult(False, reason=f"no graph node within {cfg.max_start_snap_m} m of start")
    goal_p = np.asarray(goal_xyz, dtype=np.float64).reshape(3)
    component = int(graph.components()[next(iter(legs))])
    limit = math.inf if cfg.max_goal_snap_m is None else cfg.max_goal_snap_m
    goal = graph.nearest_node(goal_p, limit, component=component)
    if goal is None:
        first = next(iter(legs))
        return AStarResult(False, start_node=first, reason=f"no node reachable from start within {limit} m of goal")
    snap = float(np.linalg.norm(graph.positions[goal] - goal_p))
    result = astar_nodes(graph, legs, goal, blocked_edges)
    return replace(result, goal_snap_m=snap)


def start_legs(
    graph: WaypointGraph, start_xyz: FloatArray, config: AStarConfig, blocked_starts: Collection[int] = ()
) -> dict[int, float]:
    """Candidate first nodes -> length of the straight leg to them (m), nearest first: the nodes
    within `start_radius_m` with a free leg, else the nearest node within `max_start_snap_m`;
    {} if none. All lie in the nearest node's connected component, the one the local waypoints'
    reachability filter reads, so every waypoint offered has a path."""
    p = np.asarray(start_xyz, dtype=np.float64).reshape(3)
    near = graph.nodes_within(p, max(config.start_radius_m, config.max_start_snap_m))
    labels = graph.components()
    near = near[labels[near] == labels[near[0]]] if len(near) else near
    near = near[~np.isin(near, np.fromiter(blocked_starts, dtype=np.int64))] if blocked_starts else near
    if len(near) == 0:
        return {}
    dist = np.linalg.norm(graph.positions[near] - p, axis=1)
    close = dist <= config.start_radius_m
    free = np.zeros(len(near), dtype=bool)
    free[close] = graph.legs_free(p, near[close], config.start_clearance_m)
    chosen = np.flatnonzero(free) if free.any() else np.array([0])
    return {int(near[k]): float(dist[k]) for k in chosen}


def astar_nodes(
    graph: WaypointGraph,
    start: int | Mapping[int, float],
    goal: int,
    blocked_edges: Collection[tuple[int, int]] = (),
) -> AStarResult:
    """Exact A* from a node id (or from several, each with its initial cost) to a node id."""
    sources = {start: 0.0} if isinstance(start, int) else dict(start)
    alive = graph.alive
    ok = all(0 <= v < len(alive) and alive[v] for v in sources) and 0 <= goal < len(alive) and alive[goal]
    first = next(iter(sources), None)
    if not ok or not sources:
        return AStarResult(False, start_node=first, goal_node=goal, reason="start or goal not a node")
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

    g = dict(sources)
    parent = {v: v for v in sources}
    heap = [(c + h(v), c, v) for v, c in sources.items()]
    heapq.heapify(heap)
    closed: set[int] = set()
    while heap:
        _, gu, u = heapq.heappop(heap)
        if u in closed:
            continue
        closed.add(u)
        if u == goal:
            return _result(graph, parent, goal, gu - sources[_source(parent, goal)], len(closed))
        for v, w in adj[u].items():
            if v in closed or (blocked and edge_key(u, v) in blocked):
                continue
            gv = gu + w
            if gv < g.get(v, math.inf):
                g[v] = gv
                parent[v] = u
                heapq.heappush(heap, (gv + h(v), gv, v))
    return AStarResult(False, start_node=first, goal_node=goal, expanded=len(closed), reason="no path in graph")


def _source(parent: dict[int, int], v: int) -> int:
    """The source node v's search tree grew from (a source is its own parent)."""
    while parent[v] != v:
        v = parent[v]
    return v


def _result(graph: WaypointGraph, parent: dict[int, int], goal: int, cost: float, expanded: int) -> AStarResult:
    """The path from the source it grew from to `goal`; `cost` is its length on G (m)."""
    nodes = [goal]
    while parent[nodes[-1]] != nodes[-1]:
        nodes.append(parent[nodes[-1]])
    nodes.reverse()
    points = graph.positions[nodes].copy()
    return AStarResult(True, tuple(nodes), points, cost, nodes[0], goal, 0.0, expanded)
