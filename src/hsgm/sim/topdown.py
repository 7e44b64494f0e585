"""Top-down views of a scene per floor: orthographic colour from above plus the navmesh."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from hsgm.scenes.model import Scene
from hsgm.sim.navmesh import NavMesh


def floor_heights(scene: Scene) -> list[float]:
    return [f.height for f in scene.floors] or [float(scene.bounds[0, 2])]


def floor_index_of_heights(heights: tuple[float, ...] | list[float], z: npt.NDArray[np.float64]) -> npt.NDArray[np.int64]:
    """Per z (m): the index of the highest floor surface at or below z + 0.5 m (0 below all)."""
    if not len(heights):
        return np.zeros(len(z), dtype=np.int64)
    hs = np.asarray(heights, dtype=np.float64)
    return np.maximum(np.searchsorted(hs, z + 0.5, side="right") - 1, 0).astype(np.int64)


def topdown_grid(scene: Scene, resolution_m: float) -> tuple[npt.NDArray[np.float64], int, int]:
    """Origin (xmin, ymax) and the width, height (px) of a grid covering the scene's xy bounds."""
    lo, hi = scene.bounds[0, :2] - 0.5, scene.bounds[1, :2] + 0.5
    w = int(np.ceil((hi[0] - lo[0]) / resolution_m))
    h = int(np.ceil((hi[1] - lo[1]) / resolution_m))
    return np.array([lo[0], hi[1]]), w, h


def navigability_map(scene: Scene, navmesh: NavMesh, floor: int, resolution_m: float = 0.025) -> npt.NDArray[np.uint8]:
    """H x W x 3 image of one floor seen from above: scene colour dimmed, navigable area tinted green.

    Row 0 is the scene's max y (north up), column 0 its min x. Colour comes from
    casting rays straight down from 1.9 m above the floor (under the ceiling).
    """
    import open3d as o3d

    heights = floor_heights(scene)
    z_floor = heights[min(floor, len(heights) - 1)]
    origin, w, h = topdown_grid(scene, resolution_m)
    xs = origin[0] + (np.arange(w) + 0.5) * resolution_m
    ys = origin[1] - (np.arange(h) + 0.5) * resolution_m
    gx, gy = np.meshgrid(xs, ys)
    rays = np.zeros((h * w, 6), dtype=np.float32)
    rays[:, 0], rays[:, 1], rays[:, 2] = gx.ravel(), gy.ravel(), z_floor + 1.9
    rays[:, 5] = -1.0
    rc = o3d.t.geometry.RaycastingScene()
    rc.add_triangles(o3d.core.Tensor.from_numpy(np.ascontiguousarray(scene.vertices)),
                     o3d.core.Tensor.from_numpy(scene.faces.astype(np.uint32)))
    hits = rc.cast_rays(o3d.core.Tensor.from_numpy(rays))
    prim = hits["primitive_ids"].numpy().astype(np.int64)
    t = hits["t_hit"].numpy()
    hit = np.isfinite(t) & (t < 2.5)
    rgb = np.full((h * w, 3), 255.0)
    rgb[hit] = scene.face_colors[prim[hit]] * 0.55 + 60.0
    mask = _navmesh_mask(navmesh, floor, origin, w, h, resolution_m)
    rgb[mask] = rgb[mask] * 0.4 + np.array([60.0, 200.0, 90.0]) * 0.6
    return np.clip(rgb, 0, 255).astype(np.uint8).reshape(h, w, 3)


def _navmesh_mask(navmesh: NavMesh, floor: int, origin: npt.NDArray[np.float64], w: int, h: int,
                  resolution_m: float) -> npt.NDArray[np.bool_]:
    """Pixels covered by navmesh triangles of `floor` (flattened H*W boolean)."""
    from PIL import Image, ImageDraw

    vertices, faces = navmesh.triangles()
    img = Image.new("L", (w, h), 0)
    if len(faces):
        tri = vertices[faces]
        floors = floor_index_of_heights(navmesh.floor_heights, tri[:, :, 2].mean(axis=1))
        draw = ImageDraw.Draw(img)
        px = (tri[..., 0] - origin[0]) / resolution_m
        py = (origin[1] - tri[..., 1]) / resolution_m
        for k in np.nonzero(floors == floor)[0]:  # a few thousand triangles, drawn once
            draw.polygon([(px[k, j], py[k, j]) for j in range(3)], fill=255)
    return np.asarray(img).reshape(-1) > 0
