"""`hsgm bench sim`: rendering, navmesh and step timings (medians) on one scene."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np

from hsgm.scenes.model import Scene
from hsgm.sim.env import NavEnv
from hsgm.sim.navmesh import NavMesh, measure
from hsgm.sim.snapshots import default_pose
from hsgm.types import VlnceAction


def _median_ms(fn: Callable[[], object], repeats: int) -> float:
    fn()  # warm-up
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times) * 1e3)


def bench_sim(scene: Scene, repeats: int = 20, seed: int = 0) -> dict[str, Any]:
    """Medians over `repeats` runs: Embree casting alone, full 3-view render, navmesh build/queries, a step."""
    builds = []
    for _ in range(max(3, repeats // 4)):
        t0 = time.perf_counter()
        navmesh = NavMesh.from_scene(scene)
        builds.append(time.perf_counter() - t0)
    env = NavEnv(scene, navmesh)
    rng = np.random.default_rng(seed)
    pose = default_pose(scene, navmesh, seed)
    renderer = env.renderer
    rays = renderer.rays(pose)
    embree_ms = _median_ms(lambda: renderer.cast(rays), repeats)
    render_ms = _median_ms(lambda: renderer.render(pose), repeats)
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
        "embree_ms": round(embree_ms, 2),
        "render_3views_ms": round(render_ms, 2),
        "render_over_embree": round(render_ms / embree_ms, 3),
        "navmesh_build_s": round(float(np.median(builds)), 4),
        "navigable_area_m2": round(navmesh.navigable_area(), 1),
        "geodesic_ms": round(queries["geodesic_ms"], 4),
        "try_step_us": round(queries["try_step_us"], 2),
        "step_ms": round(step_ms, 2),
    }
