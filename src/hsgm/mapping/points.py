"""One step's views -> world points with colour and surface-orientation flags.

Back-projection follows `hsgm.geometry.backproject.backproject_depth` (same
cached pixel rays, same depth clip) but keeps the dense strided point image in
float32, because the normals need pixel neighbours. Each point carries flag bits:
`UP_FACING` (world n_z >= up_facing_nz: floors, treads, table tops) and `TILTED`
(n_z in the paper's stair band [0.2, 0.7]; |n_z| when `upward_only` is off).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import numpy.typing as npt

from hsgm.geometry.camera import pixel_rays_optical
from hsgm.mapping.config import GeometricConfig, StairConfig
from hsgm.mapping.stairs import normal_z_world
from hsgm.types import CameraSpec, Observation, View

UP_FACING = np.uint8(1)
TILTED = np.uint8(2)

PointArray = npt.NDArray[np.floating]


@dataclass(frozen=True)
class PointBatch:
    """World points of one step (N, 3, metres; float32 or float64) with sRGB (N, 3) and flags (N,)."""

    points: PointArray
    colors: npt.NDArray[np.uint8]
    flags: npt.NDArray[np.uint8]

    def __len__(self) -> int:
        return len(self.points)

    def select(self, keep: npt.NDArray[np.bool_]) -> PointBatch:
        return PointBatch(self.points[keep], self.colors[keep], self.flags[keep])

    @staticmethod
    def concat(batches: list[PointBatch]) -> PointBatch:
        if not batches:
            return PointBatch(np.zeros((0, 3), np.float32), np.zeros((0, 3), np.uint8), np.zeros(0, np.uint8))
        if len(batches) == 1:
            return batches[0]
        return PointBatch(
            np.concatenate([b.points for b in batches]),
            np.concatenate([b.colors for b in batches]),
            np.concatenate([b.flags for b in batches]),
        )


@lru_cache(maxsize=32)
def _ray_planes(spec: CameraSpec, stride: int) -> npt.NDArray[np.float32]:
    """Optical-frame rays with z = 1 as contiguous x / y planes (2, H/stride, W/stride)."""
    rays = np.ascontiguousarray(np.moveaxis(pixel_rays_optical(spec, stride)[..., :2], -1, 0), dtype=np.float32)
    rays.setflags(write=False)
    return rays


@lru_cache(maxsize=8)
def _even_grid(shape: tuple[int, ...]) -> npt.NDArray[np.bool_]:
    grid = np.zeros(shape, dtype=bool)
    grid[::2, ::2] = True
    grid.setflags(write=False)
    return grid


def view_points(view: View, geo: GeometricConfig, stairs: StairConfig) -> PointBatch:
    """Back-project one view (clipped to [min_depth, max_depth], strided) with colours and flags.

    Pixels nearer than `near_depth_m` use twice the stride: at stride 2 they
    are ~1.5 cm apart at 1 m, several per 5 cm voxel, and they are half of
    a downward-pitched view's pixels.
    """
    s = geo.pixel_stride
    d = np.ascontiguousarray(np.asarray(view.depth, dtype=np.float32)[::s, ::s])
    rays = _ray_planes(view.camera, s)
    p_cam = np.empty((3, *d.shape), dtype=np.float32)
    np.multiply(rays, d, out=p_cam[:2])
    p_cam[2] = d
    keep = (d > geo.min_depth_m) & (d <= geo.max_depth_m)
    if geo.near_depth_m > 0:  # near pixels are oversampled: keep every other one in both directions
        keep &= (d >= geo.near_depth_m) | _even_grid(d.shape)
    idx = np.flatnonzero(keep)
    T = view.T_world_camera.astype(np.float32)
    q = p_cam.reshape(3, -1)[:, idx]
    points = np.empty((len(idx), 3), dtype=np.float32)
    for row in range(3):
        points[:, row] = T[row, 0] * q[0] + T[row, 1] * q[1] + T[row, 2] * q[2] + T[row, 3]
    colors = np.asarray(view.rgb)[::s, ::s].reshape(-1, 3)[idx]
    nz = normal_z_world(p_cam, d, T[:3, :3], stairs).reshape(-1)[idx]
    flags = np.zeros(len(idx), dtype=np.uint8)
    with np.errstate(invalid="ignore"):
        flags[nz >= stairs.up_facing_nz] |= UP_FACING
        a = nz if stairs.upward_only else np.abs(nz)
        flags[(a >= stairs.normal_nz_min) & (a <= stairs.normal_nz_max)] |= TILTED
    return PointBatch(points, colors, flags)


def observation_points(obs: Observation, geo: GeometricConfig, stairs: StairConfig) -> PointBatch:
    """All views of one observation, as one batch of world points."""
    return PointBatch.concat([view_points(v, geo, stairs) for v in obs.views.values()])
