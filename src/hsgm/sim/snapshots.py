"""Write what the simulator sees as PNGs: views, depth, instance colouring, top-down navigability."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import numpy.typing as npt

from hsgm.geometry.frames import habitat_to_internal
from hsgm.scenes.model import Scene
from hsgm.sim.navmesh import NavMesh
from hsgm.sim.renderer import Renderer
from hsgm.sim.topdown import floor_heights, navigability_map
from hsgm.types import Pose

# Anchors of a perceptually ordered colour ramp (dark blue -> teal -> yellow) for depth.
_RAMP = np.array([[48, 18, 59], [40, 110, 200], [30, 190, 160], [160, 220, 60], [250, 230, 40]], dtype=np.float64)


def colorize_depth(depth: npt.NDArray[np.float32], max_depth_m: float) -> npt.NDArray[np.uint8]:
    """H x W depth (m) -> H x W x 3; no return (0) is black."""
    x = np.clip(depth / max_depth_m, 0.0, 1.0) * (len(_RAMP) - 1)
    i = np.minimum(x.astype(np.int64), len(_RAMP) - 2)
    f = (x - i)[..., None]
    rgb = _RAMP[i] * (1 - f) + _RAMP[i + 1] * f
    rgb[depth <= 0] = 0
    return rgb.astype(np.uint8)


def colorize_instances(instance: npt.NDArray[np.int32]) -> npt.NDArray[np.uint8]:
    """H x W ids -> distinct colours per id (hashing); -1 is black."""
    ids = instance.astype(np.int64)
    h = (ids * 2654435761) & 0xFFFFFF
    rgb = np.stack([(h >> 16) & 255, (h >> 8) & 255, h & 255], axis=-1).astype(np.uint8) | np.uint8(40)
    rgb[ids < 0] = 0
    return rgb


def default_pose(scene: Scene, navmesh: NavMesh, seed: int = 0) -> Pose:
    """A navigable start on the lowest floor: the centre of the largest room when navigable."""
    rooms = sorted((r for r in scene.rooms if r.floor == 0), key=lambda r: -r.area)
    z0 = floor_heights(scene)[0]
    for room in rooms[:3]:
        c = np.append(room.polygon.mean(axis=0), z0)
        if navmesh.is_navigable(c, 0.3):
            return Pose(navmesh.snap_point(c), 0.0)
    return Pose(navmesh.sample_navigable_point(np.random.default_rng(seed), floor=0), 0.0)


def write_scene_snapshots(scene: Scene, out: Path, position_habitat: npt.NDArray[np.float64] | None,
                          yaw_deg: float, seed: int = 0) -> list[Path]:
    """Render views at a pose and a navigability map per floor into `out`; returns the paths."""
    from PIL import Image

    out.mkdir(parents=True, exist_ok=True)
    navmesh = NavMesh.from_scene(scene)
    if position_habitat is None:
        pose = default_pose(scene, navmesh, seed)
        pose = Pose(pose.position, pose.yaw + np.deg2rad(yaw_deg))
    else:
        pose = Pose(habitat_to_internal(position_habitat), float(np.deg2rad(yaw_deg) + np.pi / 2))
    renderer = Renderer(scene)
    paths: list[Path] = []
    for name, view in renderer.render(pose).items():
        for kind, image in (("rgb", view.rgb), ("depth", colorize_depth(view.depth, view.camera.max_depth_m)),
                            ("instance", colorize_instances(view.instance if view.instance is not None else
                                                            np.full(view.depth.shape, -1, np.int32)))):
            path = out / f"{name}_{kind}.png"
            Image.fromarray(image).save(path)
            paths.append(path)
    for floor in range(max(1, len(scene.floors))):
        path = out / f"topdown_navigable_floor{floor}.png"
        Image.fromarray(navigability_map(scene, navmesh, floor)).save(path)
        paths.append(path)
    return paths
