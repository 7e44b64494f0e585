"""`hsgm bench map`: per-module latency of the map stack on a replayed trajectory.

A ground-truth trajectory (VLN-CE actions) is recorded through the scene, visiting
far-apart points on every floor; each pose is rendered (not timed) and fed to the
modules in order: IS (ground-truth segmentation, 3 views), PU (geometric +
semantic + floor update), WG (global graph update + local waypoints), BR (BEV +
front overlay), PP (one A* query on G). Medians in ms; the map's memory after
500 steps in MB.

`largest_two_floor(style)` names the built-in two-floor house of a style (spine /
open) with the most triangles; `compare` runs several scenes in one process and
checks the targets of issue 18 on each.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from hsgm.agent.views import nav_points_in_views
from hsgm.control.astar import astar
from hsgm.datasets.gt import follow
from hsgm.errors import SceneError
from hsgm.mapping.bev import rasterize_bev
from hsgm.mapping.decision_config import DecisionConfig
from hsgm.mapping.history import History
from hsgm.mapping.hsgm_map import HSGMMap
from hsgm.mapping.local_waypoints import local_waypoints
from hsgm.mapping.overlay import overlay_view
from hsgm.mapping.waypoint_graph import WaypointGraph
from hsgm.perception.ground_truth import GroundTruthSegmenter
from hsgm.scenes.model import Scene
from hsgm.sim.motion import apply_vlnce
from hsgm.sim.navmesh import NavMesh
from hsgm.sim.renderer import Renderer
from hsgm.types import Observation, Pose, VlnceAction

TARGETS_MS = {"pu_ms": 50.0, "wg_ms": 40.0, "br_ms": 25.0, "pp_ms": 3.0}  # per-step medians (issue 18)
TARGET_MAP_MB = 300.0  # map memory after 500 steps (issue 18)
STYLES = ("spine", "open")


def largest_two_floor(style: str) -> str:
    """`house:<i>` / `open:<i>` of the built-in two-floor house of `style` with the most triangles
    (houses are generated and cached on first use)."""
    from hsgm.scenes import builtin

    if style not in STYLES:
        raise SceneError(f"unknown house style {style!r}; give one of {', '.join(STYLES)}")
    houses, load, prefix = (
        (builtin.BUILTIN_HOUSES, builtin.builtin_house, "house")
        if style == "spine"
        else (builtin.BUILTIN_OPEN_HOUSES, builtin.builtin_open_house, "open")
    )
    two_floor = [i for i, (_, floors) in enumerate(houses) if floors == 2]
    return f"{prefix}:{max(two_floor, key=lambda i: len(load(i).faces))}"


def meets_targets(result: dict[str, Any]) -> dict[str, bool]:
    """Which of issue 18's targets one `bench_map` result meets (memory: False unless 500 steps were mapped)."""
    out = {key: bool(result[key] <= limit) for key, limit in TARGETS_MS.items()}
    mb = result.get("map_mb_after_500_steps")
    out["map_mb_after_500_steps"] = mb is not None and result["steps_mapped"] >= 500 and mb <= TARGET_MAP_MB
    return out


def compare(scenes: dict[str, Scene], steps: int = 120, memory_steps: int = 500, seed: int = 0) -> dict[str, Any]:
    """`bench_map` on each named scene in turn (one process, one machine state) and the targets met."""
    results = {name: bench_map(scene, steps, memory_steps, seed) for name, scene in scenes.items()}
    return {
        "targets": {**TARGETS_MS, "map_mb_after_500_steps": TARGET_MAP_MB},
        "scenes": results,
        "meets": {name: meets_targets(r) for name, r in results.items()},
    }


def record_trajectory(scene: Scene, navmesh: NavMesh, min_steps: int, seed: int = 0) -> list[Pose]:
    """Poses of a ground-truth walk through far-apart points (all floors), at least `min_steps` long."""
    rng = np.random.default_rng(seed)
    floors = [f.index for f in scene.floors] or [0]
    pose = Pose(navmesh.sample_navigable_point(rng, floor=floors[0]), 0.0)
    poses = [pose]
    attempts = 0
    while len(poses) < min_steps and attempts < 200:
        attempts += 1
        floor = floors[(len(poses) // 150) % len(floors)]
        goal = navmesh.sample_navigable_point(rng, floor=floor)
        if not 4.0 < navmesh.geodesic_distance(pose.position, goal) < 40.0:
            continue
        gt = follow(navmesh, pose, goal)
        if gt is None:
            continue
        for a in gt.actions:
            if a == VlnceAction.STOP:
                break
            pose, _ = apply_vlnce(navmesh, pose, VlnceAction(a))
            poses.append(pose)
    return poses


def bench_map(scene: Scene, steps: int = 120, memory_steps: int = 500, seed: int = 0) -> dict[str, Any]:
    """Medians over `steps` replayed steps, and the map's memory after `memory_steps` steps."""
    navmesh = NavMesh.from_scene(scene)
    poses = record_trajectory(scene, navmesh, max(steps, memory_steps), seed)
    renderer = Renderer(scene)
    segmenter = GroundTruthSegmenter(scene.instances)
    hsgm_map = HSGMMap()
    decision = DecisionConfig()
    graph = WaypointGraph(decision.graph)
    history = History(decision.history)
    times: dict[str, list[float]] = {k: [] for k in ("is_ms", "pu_ms", "wg_ms", "br_ms", "pp_ms")}
    memory_mb: list[float] = []
    rng = np.random.default_rng(seed + 1)
    for k, pose in enumerate(poses[:memory_steps]):
        obs = Observation(renderer.render(pose), pose, k)
        t0 = time.perf_counter()
        masks = [m for v in obs.views.values() for m in segmenter.segment(v)]
        t1 = time.perf_counter()
        hsgm_map.update(obs, masks)
        t2 = time.perf_counter()
        history.record(pose)
        if k >= steps:  # past the timed window: keep mapping for the memory figure only
            if k % 50 == 0 or k == memory_steps - 1:
                memory_mb.append(hsgm_map.nbytes / 2**20)
            continue
        layer = hsgm_map.geometric()
        graph.update(layer)
        seen = nav_points_in_views(layer.nav_points, obs.views.values(), pose.position,
                                   decision.local.max_agent_m + 0.5)
        wps = history.mark_visited(local_waypoints(seen, layer, pose, graph, hsgm_map.semantic(), decision.local))
        t3 = time.perf_counter()
        rasterize_bev(layer, hsgm_map.semantic(hsgm_map.active_floor), history.snapshot(wps, pose), pose=pose)
        overlay_view(obs.views["front"], wps)
        t4 = time.perf_counter()
        goal = graph.positions[rng.integers(graph.n_nodes)] if graph.n_nodes else pose.position
        astar(graph, pose.position, goal)
        t5 = time.perf_counter()
        for key, dt in zip(times, (t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4), strict=True):
            times[key].append(dt * 1e3)
    return {
        "scene": scene.name,
        "triangles": len(scene.faces),
        "steps_timed": len(times["pu_ms"]),
        "steps_mapped": min(len(poses), memory_steps),
        **{k: round(float(np.median(v)), 2) for k, v in times.items()},
        "graph_nodes": int(graph.n_nodes),
        "map_mb_after_500_steps": round(memory_mb[-1], 1) if memory_mb else None,
        "map_mb_curve": [round(m, 1) for m in memory_mb],
        "floors_seen": len(hsgm_map.known_floors),
    }
