"""Local waypoints A_curr: the numbered candidates the planner chooses from (paper Alg. 1).

World frame z-up, metres. From the navigable voxels seen in the current step's views:
denoise and downsample at half of `voxel_m` (a cell needs `min_cell_fill` of its area
in voxels; its point is the voxel nearest the cell's centroid), keep points passing
the graph's cylinder check, then the distance filters (xy distance to the agent, xy
distance to the nearest obstacle voxel in the agent's height band above the point;
points on stairs skip both obstacle bands -- a flight's open side has no obstacle
near, its walls stand a stairwell's width apart, its own steps sit in the band, yet
its treads are the only way up; the cylinder check keeps them clear of its walls --
and the "at most" band is dropped when no point off the stairs passes it: open space
far from any wall), an optional bearing filter, the reachability filter (the point's
nearest graph node is in the agent's connected component; when no point passes both it
and the "at least" band -- a passage narrower than twice the band, beside a bed -- the
band is dropped and the cylinder check alone keeps them clear), and the semantic filter
(objects whose box comes within `object_radius_m`: "prefer" keeps those first when
capping to `max_waypoints`, "require" drops the others). Each `voxel_m` cell then
keeps its survivor nearest the survivors' centroid: the paper's 1 m spacing, but a
cell whose middle point fails a filter (a doorway's frame, a post) is not lost.
Waypoints are numbered 1..K from left to right as the agent sees them (decreasing
bearing relative to its heading).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from hsgm.mapping.cylinder_index import FloorIndex, cell_keys, cell_representatives, crop_layer, cylinders_blocked
from hsgm.mapping.decision_config import LocalWaypointConfig
from hsgm.mapping.layers import GeometricLayer, SemanticLayer, Waypoint
from hsgm.mapping.waypoint_graph import WaypointGraph
from hsgm.types import FloatArray, Pose

_SUBCELLS = 2  # the filters run on cells of voxel_m / this; each voxel_m cell then keeps one survivor


def local_waypoints(
    view_nav_points: FloatArray,
    layer: GeometricLayer,
    agent: Pose,
    graph: WaypointGraph,
    semantic: SemanticLayer | None = None,
    config: LocalWaypointConfig | None = None,
) -> tuple[Waypoint, ...]:
    """A_curr for this step (visited flags are set by `History.mark_visited`).

    view_nav_points: (N, 3) navigable voxel centres seen in this step's views (world, m);
    layer: the current floor's geometric layer (obstacles and stairs are read from it);
    graph: the global graph, already updated with `layer`.
    """
    cfg = config or LocalWaypointConfig()
    pts = np.asarray(view_nav_points, dtype=np.float64).reshape(-1, 3)
    if len(pts) == 0:
        return ()
    cand = _downsample(pts, layer, cfg.voxel_m / _SUBCELLS, cfg)
    cand = cand[_agent_distance_ok(cand, agent, cfg) & _bearing_ok(cand, agent, cfg)]
    if len(cand) == 0:
        return ()
    index = _local_index(layer, agent, cfg, graph)
    cand = cand[_cylinder_ok(cand, index, graph)]
    kept = _clear_and_reachable(cand, index, agent, graph, cfg)
    if len(kept) == 0 and cfg.min_obstacle_m is not None:  # a passage narrower than the band: the cylinders decide
        kept = _clear_and_reachable(cand, index, agent, graph, replace(cfg, min_obstacle_m=None))
    cand = _one_per_cell(kept, cfg.voxel_m, layer.floor_index)
    nodes = graph.nearest_nodes(cand, cfg.node_snap_m)
    near = _near_objects(cand, semantic, layer.floor_index, cfg)
    order = _select(cand, near, agent, cfg)
    return tuple(
        Waypoint(id=k + 1, position=cand[i].copy(), node=int(nodes[i]), near_objects=near[i])
        for k, i in enumerate(order)
    )


def _clear_and_reachable(
    cand: FloatArray, index: FloorIndex, agent: Pose, graph: WaypointGraph, cfg: LocalWaypointConfig
) -> FloatArray:
    """The candidates passing the obstacle-distance and reachability filters."""
    cand = cand[_obstacle_distance_ok(cand, index, cfg, graph)]
    nodes = graph.nearest_nodes(cand, cfg.node_snap_m)
    keep = _reachable(nodes, agent, graph) if cfg.require_reachable else nodes >= 0
    return cand[keep]


def _downsample(pts: FloatArray, layer: GeometricLayer, cell_m: float, cfg: LocalWaypointConfig) -> FloatArray:
    """One point per `cell_m` cell holding at least `min_cell_fill` of its area in voxels."""
    keys = cell_keys(pts, cell_m, layer.floor_index)
    fill = cfg.min_cell_fill * (cell_m / layer.voxel_size) ** 2
    _, reps = cell_representatives(pts, keys, max(1, int(np.ceil(fill))))
    return reps


def _one_per_cell(cand: FloatArray, cell_m: float, floor: int) -> FloatArray:
    """The candidate nearest the centroid of the candidates in each `cell_m` cell."""
    if len(cand) == 0:
        return cand
    _, reps = cell_representatives(cand, cell_keys(cand, cell_m, floor), 1)
    return reps


def _local_index(layer: GeometricLayer, agent: Pose, cfg: LocalWaypointConfig, graph: WaypointGraph) -> FloorIndex:
    """Obstacle / stair indexes over the part of the layer the filters can reach."""
    gcfg = graph.config
    reach = max(cfg.max_obstacle_m or 0.0, cfg.min_obstacle_m or 0.0, gcfg.agent_radius_m)
    radius = cfg.max_agent_m + reach + layer.voxel_size
    centre = np.asarray(agent.position[:2], dtype=np.float64).reshape(1, 2)
    return FloorIndex.build(crop_layer(layer, centre, radius, nav=False))


def _cylinder_ok(cand: FloatArray, index: FloorIndex, graph: WaypointGraph) -> np.ndarray:
    return ~cylinders_blocked(index, cand, graph.config.agent_radius_m, graph.config)


def _agent_distance_ok(cand: FloatArray, agent: Pose, cfg: LocalWaypointConfig) -> np.ndarray:
    d_agent = np.linalg.norm(cand[:, :2] - agent.position[:2], axis=1)
    return np.asarray((d_agent >= cfg.min_agent_m) & (d_agent <= cfg.max_agent_m))


def _obstacle_distance_ok(
    cand: FloatArray, index: FloorIndex, cfg: LocalWaypointConfig, graph: WaypointGraph
) -> np.ndarray:
    ok = np.ones(len(cand), dtype=bool)
    if cfg.min_obstacle_m is None and cfg.max_obstacle_m is None:
        return ok
    g = graph.config
    search = max(cfg.max_obstacle_m or 0.0, cfg.min_obstacle_m or 0.0)
    d_obs = index.obstacles.nearest_in_band(cand, search, g.cylinder_below_m, g.agent_height_m)
    on_stairs = np.zeros(len(cand), dtype=bool)
    if index.stairs.n_points:
        on_stairs = index.stairs.any_in_cylinders(cand, g.agent_radius_m, g.cylinder_below_m, g.agent_height_m)
    if cfg.min_obstacle_m is not None:  # on a flight its walls are a stairwell's width apart: the cylinder test decides
        ok &= (d_obs >= cfg.min_obstacle_m) | on_stairs
    if cfg.max_obstacle_m is not None:
        far = d_obs > cfg.max_obstacle_m
        if (ok & ~far & ~on_stairs).any():  # else open space: no point off the stairs lies near structure
            ok &= ~far | on_stairs
    return ok


def relative_bearing(points: FloatArray, agent: Pose) -> FloatArray:
    """Angle (rad, + left) of each point seen from the agent, in (-pi, pi]."""
    d = np.asarray(points, dtype=np.float64).reshape(-1, 3)[:, :2] - agent.position[:2]
    ang = np.arctan2(d[:, 1], d[:, 0]) - agent.yaw
    return np.asarray(np.pi - np.mod(np.pi - ang, 2.0 * np.pi))


def _bearing_ok(cand: FloatArray, agent: Pose, cfg: LocalWaypointConfig) -> np.ndarray:
    if cfg.max_bearing_deg is None:
        return np.ones(len(cand), dtype=bool)
    return np.abs(relative_bearing(cand, agent)) <= np.deg2rad(cfg.max_bearing_deg)


def _reachable(nodes: np.ndarray, agent: Pose, graph: WaypointGraph) -> np.ndarray:
    start = graph.nearest_node(agent.position)
    if start is None:
        return np.zeros(len(nodes), dtype=bool)
    labels = graph.components()
    ok = nodes >= 0
    ok[ok] = labels[nodes[ok]] == labels[start]
    return ok


def _near_objects(
    cand: FloatArray, semantic: SemanticLayer | None, floor: int, cfg: LocalWaypointConfig
) -> list[tuple[int, ...]]:
    """Ids of the instances whose xy box lies within `object_radius_m` of each candidate."""
    instances = [] if semantic is None or cfg.semantic == "off" else semantic.instances
    instances = [o for o in instances if o.floor_index == floor]
    if not instances or len(cand) == 0:
        return [() for _ in range(len(cand))]
    centre = np.array([o.center[:2] for o in instances], dtype=np.float64)
    half = 0.5 * np.array([o.extent[:2] for o in instances], dtype=np.float64)
    gap = np.maximum(np.abs(cand[:, None, :2] - centre[None]) - half[None], 0.0)
    near = np.linalg.norm(gap, axis=2) <= cfg.object_radius_m
    ids = np.array([o.id for o in instances])
    return [tuple(int(i) for i in ids[row]) for row in near]


def _select(cand: FloatArray, near: list[tuple[int, ...]], agent: Pose, cfg: LocalWaypointConfig) -> list[int]:
    """Indices of the kept candidates, numbered left to right."""
    idx = np.arange(len(cand))
    has = np.array([len(n) > 0 for n in near], dtype=bool)
    if cfg.semantic == "require":
        idx = idx[has]
    if cfg.max_waypoints is not None and len(idx) > cfg.max_waypoints:
        dist = np.linalg.norm(cand[idx, :2] - agent.position[:2], axis=1)
        prefer = has[idx] if cfg.semantic == "prefer" else np.zeros(len(idx), dtype=bool)
        idx = idx[np.lexsort((dist, ~prefer))][: cfg.max_waypoints]
    bearing = relative_bearing(cand[idx], agent)
    return [int(i) for i in idx[np.lexsort((cand[idx, 1], cand[idx, 0], -bearing))]]
