"""Scenes, poses and views for the geometric / semantic map tests (world z-up, metres)."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from hsgm.geometry.camera import T_world_camera, pixel_rays_optical
from hsgm.scenes.builder import SceneBuilder
from hsgm.scenes.model import Scene
from hsgm.scenes.samples import add_table, box_room, staircase, two_room_house
from hsgm.sim.renderer import Renderer
from hsgm.sim.rig import CameraRig
from hsgm.types import CameraSpec, FloatArray, Observation, Pose, View

RISE, RUN, STEPS = 0.18, 0.28, 16  # staircase() defaults
STAIR_X0, STAIR_X1, TOP = 4.0, 4.0 + STEPS * RUN, STEPS * RISE


def plane_view(pose: Pose, spec: CameraSpec, planes: list[tuple[tuple[float, float, float], float]]) -> View:
    """A view of infinite planes n . p = d, depth by exact ray-plane intersection (nearest hit)."""
    T = T_world_camera(pose, spec)
    rays = pixel_rays_optical(spec, 1) @ T[:3, :3].T  # world directions, optical z = 1
    origin = T[:3, 3]
    depth = np.full(rays.shape[:2], np.inf)
    for n, d in planes:
        nv = np.asarray(n, dtype=np.float64)
        denom = rays @ nv
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (d - origin @ nv) / denom
        depth = np.where((t > 1e-6) & (t < depth), t, depth)
    depth[~np.isfinite(depth)] = 0.0
    rgb = np.full((*depth.shape, 3), 128, dtype=np.uint8)
    return View(spec, rgb, depth.astype(np.float32), T)


def plane_observation(pose: Pose, planes: list[tuple[tuple[float, float, float], float]]) -> Observation:
    """The paper's three views (front / left / right) of the planes."""
    views = {c.name: plane_view(pose, c, planes) for c in CameraRig.paper().cameras}
    return Observation(views, pose)


def table_room(top_z: float) -> Scene:
    """A 4 x 3 m room (floor z = 0) with one 1.0 x 0.6 m table centred at (2.8, 1.5), top at top_z."""
    b = SceneBuilder(f"table_room_{top_z}")
    b.add_floor(0.0, 2.5)
    room = b.add_room("living room", 0, [[0, 0], [4, 0], [4, 3], [0, 3]])
    floor = b.new_instance("floor", room, "beige", "wood")
    b.add_box(floor, (-0.1, -0.1, -0.1), (4.1, 3.1, 0.0))
    wall = b.new_instance("wall", room, "white", "plain")
    b.add_box(wall, (-0.1, -0.1, 0.0), (4.1, 0.0, 2.5))
    b.add_box(wall, (-0.1, 3.0, 0.0), (4.1, 3.1, 2.5))
    b.add_box(wall, (-0.1, 0.0, 0.0), (0.0, 3.0, 2.5))
    b.add_box(wall, (4.0, 0.0, 0.0), (4.1, 3.0, 2.5))
    add_table(b, room, 2.8, 1.5, 1.0, 0.6, top_z)
    return b.build()


@lru_cache(maxsize=8)
def renderer(name: str) -> Renderer:
    scenes = {"box_room": box_room, "two_room_house": two_room_house, "staircase": staircase}
    if name.startswith("table_"):
        return Renderer(table_room(float(name.split("_")[1])))
    return Renderer(scenes[name]())


def observe(scene: str, pose: Pose) -> Observation:
    return Observation(renderer(scene).render(pose), pose)


def stair_feet_z(x: float) -> float:
    """Feet height of an agent at x on the staircase scene's centre line."""
    if x < STAIR_X0:
        return 0.0
    if x >= STAIR_X1:
        return TOP
    return (np.floor((x - STAIR_X0) / RUN) + 1) * RISE


def climb_poses(x0: float = 2.0, x1: float = 10.5, step: float = 0.25) -> list[Pose]:
    """Poses walking up the staircase along y = 1.5, facing +x."""
    return [Pose(np.array([x, 1.5, stair_feet_z(x)]), 0.0) for x in np.arange(x0, x1, step)]


def tread_height(x: FloatArray) -> FloatArray:
    """Top of the staircase surface at x (lower slab 0, treads, upper slab TOP)."""
    k = np.floor((np.asarray(x) - STAIR_X0) / RUN) + 1
    return np.clip(k, 0, STEPS) * RISE
