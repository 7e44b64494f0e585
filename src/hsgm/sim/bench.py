"""`hsgm bench sim`: rendering, navmesh and step timings (medians) on one scene.

Rendering is measured for both backends in the same run, interleaved (one call of each in
turn), so a busy machine slows them alike and their ratios stay fair: the Embree renderer with
every usable core, with 1 and with 2 threads, and Open3D's path (the renderer before issue 18).
`*_cores_used` is the process's CPU time over wall time during those calls: below the thread
count, the machine's other work took the cores; `*_cpu_ms` is that CPU time (on a busy machine
the fairer comparison: equal CPU for 1 and 2 threads means the work splits without overhead).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from hsgm.scenes.model import Scene
from hsgm.sim.env import NavEnv
from hsgm.sim.navmesh import NavMesh, measure
from hsgm.sim.renderer import Renderer, SceneBVHCache, build_scene_geometry, usable_cores
from hsgm.sim.snapshots import default_pose
from hsgm.types import Pose, VlnceAction


def _median_ms(fn: Callable[[], object], repeats: int) -> float:
    fn()  # warm-up
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times) * 1e3)


def _interleaved(fns: dict[str, Callable[[], object]], repeats: int) -> dict[str, tuple[float, float, float]]:
    """Per name: median wall ms, median process CPU / wall and median process CPU ms of its calls,
    calls taken in turn."""
    for fn in fns.values():
        fn()  # warm-up
    wall: dict[str, list[float]] = {k: [] for k in fns}
    cores: dict[str, list[float]] = {k: [] for k in fns}
    cpu: dict[str, list[float]] = {k: [] for k in fns}
    for _ in range(repeats):
        for name, fn in fns.items():
            t0, c0 = time.perf_counter(), time.process_time()
            fn()
            dt, dc = time.perf_counter() - t0, time.process_time() - c0
            wall[name].append(dt)
            cores[name].append(dc / dt if dt > 0 else 0.0)
            cpu[name].append(dc)
    return {k: (float(np.median(wall[k]) * 1e3), float(np.median(cores[k])), float(np.median(cpu[k]) * 1e3))
            for k in fns}


def bench_render(scene: Scene, pose: Pose, repeats: int) -> dict[str, Any]:
    """Embree (all cores, 1 and 2 threads) against Open3D's path; BVH and renderer build times."""
    from hsgm.sim import _embree

    geometry_ms, bvh_ms = [], []
    for _ in range(3):
        t0 = time.perf_counter()
        bvh_ms.append(build_scene_geometry(scene).build_ms)
        geometry_ms.append((time.perf_counter() - t0) * 1e3)
    t0 = time.perf_counter()
    open3d = Renderer(scene, backend="open3d")
    open3d_build_ms = (time.perf_counter() - t0) * 1e3
    cache = SceneBVHCache()
    embree, one, two = (Renderer(scene, n_threads=n, bvh_cache=cache) for n in (0, 1, 2))
    rays = embree.rays(pose).copy()
    t = _interleaved({"embree_cast": lambda: embree.cast_raw(rays), "open3d_cast": lambda: open3d.cast_raw(rays),
                      "embree": lambda: embree.render(pose), "open3d": lambda: open3d.render(pose),
                      "threads_1": lambda: one.render(pose), "threads_2": lambda: two.render(pose)}, repeats)
    return {
        "backend": embree.backend, "embree_version": _embree.EMBREE_VERSION, "threads": usable_cores(),
        "load_avg_1m": round(os.getloadavg()[0], 2),
        "embree_ms": round(t["embree_cast"][0], 2),
        "render_3views_ms": round(t["embree"][0], 2),
        "render_over_embree": round(t["embree"][0] / t["embree_cast"][0], 3),
        "open3d_cast_ms": round(t["open3d_cast"][0], 2),
        "open3d_render_3views_ms": round(t["open3d"][0], 2),
        "render_over_open3d": round(t["embree"][0] / t["open3d"][0], 3),
        "render_threads_1_ms": round(t["threads_1"][0], 2),
        "render_threads_2_ms": round(t["threads_2"][0], 2),
        "threads_2_speedup": round(t["threads_1"][0] / t["threads_2"][0], 3),
        "render_threads_1_cores_used": round(t["threads_1"][1], 2),
        "render_threads_2_cores_used": round(t["threads_2"][1], 2),
        "render_threads_1_cpu_ms": round(t["threads_1"][2], 2),
        "render_threads_2_cpu_ms": round(t["threads_2"][2], 2),
        "open3d_render_cpu_ms": round(t["open3d"][2], 2),
        "bvh_build_ms": round(float(np.median(bvh_ms)), 2),
        "scene_geometry_ms": round(float(np.median(geometry_ms)), 2),
        "open3d_renderer_build_ms": round(open3d_build_ms, 2),
    }


def bench_sim(scene: Scene, repeats: int = 20, seed: int = 0) -> dict[str, Any]:
    """Medians over `repeats` runs: ray casting alone and the full 3-view render for both renderer
    backends and 1 / 2 threads, the BVH build, navmesh build/queries, a step."""
    builds = []
    for _ in range(max(3, repeats // 4)):
        t0 = time.perf_counter()
        navmesh = NavMesh.from_scene(scene)
        builds.append(time.perf_counter() - t0)
    env = NavEnv(scene, navmesh)
    rng = np.random.default_rng(seed)
    pose = default_pose(scene, navmesh, seed)
    render = bench_render(scene, pose, repeats)
    env.reset(options={"pose": pose})

    def forward() -> None:
        _, _, _, _, info = env.step(VlnceAction.MOVE_FORWARD)
        if info["collided"]:  # keep walking in open space: turn around when blocked
            for _ in range(12):
                env.step(VlnceAction.TURN_LEFT)

    step_ms = _median_ms(forward, repeats)
    queries = measure(navmesh, rng, n=max(200, repeats))
    n_rays = sum(c.width * c.height for c in env.config.rig.cameras)
    return {
        "scene": scene.name,
        "triangles": len(scene.faces),
        "rays_per_step": n_rays,
        "repeats": repeats,
        **render,
        "navmesh_build_s": round(float(np.median(builds)), 4),
        "navigable_area_m2": round(navmesh.navigable_area(), 1),
        "geodesic_ms": round(queries["geodesic_ms"], 4),
        "try_step_us": round(queries["try_step_us"], 2),
        "step_ms": round(step_ms, 2),
    }
