"""RGB, depth and instance ids by Embree ray casting (Open3D `RaycastingScene`).

One Open3D geometry per scene instance, so a hit's geometry id maps to the
instance id by lookup. All views of a step are cast in one batch; colour,
shading, texture and ids come from per-face tables (no per-pixel Python).
Depth is z-depth in metres (0 = no hit or beyond the camera's max depth).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from hsgm.errors import SimulatorError
from hsgm.geometry.camera import T_world_camera, pixel_rays_optical
from hsgm.scenes.model import TEXTURES, Scene
from hsgm.sim import _raster  # type: ignore[attr-defined]
from hsgm.sim.rig import CameraRig
from hsgm.types import CameraSpec, FloatArray, Pose, View

_LIGHT = np.array([0.35, 0.25, 0.9]) / np.linalg.norm([0.35, 0.25, 0.9])
_INVALID = np.iinfo(np.uint32).max
_SKY = np.array([[200, 215, 230, 255]], dtype=np.uint8).view(np.uint32)[0, 0]  # nothing hit: pale sky


def limit_blas_threads() -> None:
    """Keep idle BLAS threads from stealing cores from Embree (measured: +40 ms per 3-view step)."""
    from threadpoolctl import threadpool_limits

    threadpool_limits(limits=1, user_api="blas")


@dataclass(frozen=True)
class _FaceTables:
    packed_rgba: npt.NDArray[np.uint32]  # F, sRGB x directional shading, packed as RGBA bytes
    texture: npt.NDArray[np.uint8]  # F, index into TEXTURES (per face, from its instance)
    instance: npt.NDArray[np.int32]  # per geometry id -> instance id
    offsets: npt.NDArray[np.int64]  # per geometry id -> first face in the sorted face order


class Renderer:
    """Renders the views of a `CameraRig` for agent poses in one scene."""

    def __init__(self, scene: Scene, rig: CameraRig | None = None, n_threads: int = 0) -> None:
        import open3d as o3d

        limit_blas_threads()
        self.scene = scene
        self.rig = rig or CameraRig.paper()
        self._n_threads = n_threads
        self._raycaster = o3d.t.geometry.RaycastingScene(nthreads=n_threads)
        self._tables = self._build(scene)
        self._rays_base = {c.name: self._camera_rays_base(c) for c in self.rig.cameras}
        self._n_rays = sum(len(r) for r in self._rays_base.values())
        self._ray_buffer = np.empty((self._n_rays, 6), dtype=np.float32)

    def _build(self, scene: Scene) -> _FaceTables:
        import open3d as o3d

        order = np.argsort(scene.face_instance, kind="stable")
        faces_sorted = scene.faces[order]
        inst_sorted = scene.face_instance[order]
        ids, starts = np.unique(inst_sorted, return_index=True)
        ends = np.append(starts[1:], len(order))
        vertices = o3d.core.Tensor.from_numpy(np.ascontiguousarray(scene.vertices, dtype=np.float32))
        for s, e in zip(starts, ends, strict=True):
            tri = o3d.core.Tensor.from_numpy(np.ascontiguousarray(faces_sorted[s:e], dtype=np.uint32))
            self._raycaster.add_triangles(vertices, tri)
        tri_v = scene.vertices[faces_sorted].astype(np.float64)
        normals = np.cross(tri_v[:, 1] - tri_v[:, 0], tri_v[:, 2] - tri_v[:, 0])
        normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)
        shade = 0.55 + 0.45 * np.abs(normals @ _LIGHT)
        rgb = scene.face_colors[order].astype(np.float64) * shade[:, None]
        tex_index = {name: k for k, name in enumerate(TEXTURES)}
        inst_tex = {iid: tex_index.get(inst.texture, 0) for iid, inst in scene.instances.items()}
        lut = np.zeros(int(inst_sorted.max()) + 1 if len(inst_sorted) else 1, dtype=np.uint8)
        for iid, t in inst_tex.items():
            if iid < len(lut):
                lut[iid] = t
        rgba = np.concatenate([np.clip(rgb, 0, 255).astype(np.uint8), np.full((len(rgb), 1), 255, np.uint8)], axis=1)
        return _FaceTables(
            packed_rgba=np.ascontiguousarray(rgba).view(np.uint32).reshape(-1),
            texture=lut[inst_sorted],
            instance=ids.astype(np.int32),
            offsets=starts.astype(np.int64),
        )

    @staticmethod
    def _camera_rays_base(spec: CameraSpec) -> FloatArray:
        """Pixel rays (H*W, 3) in the base frame, scaled so optical z = 1 (t_hit = z-depth)."""
        from hsgm.geometry.camera import T_base_camera

        rays = pixel_rays_optical(spec).reshape(-1, 3)
        R = T_base_camera(spec)[:3, :3]
        return np.ascontiguousarray((rays @ R.T).astype(np.float32))

    def rays(self, pose: Pose) -> npt.NDArray[np.float32]:
        """Rays (N, 6) [origin, direction] of all cameras, concatenated in rig order.

        Base-frame directions are cached per camera; a pose only rotates them by yaw.
        The array is the renderer's own buffer, overwritten by the next call.
        """
        out = self._ray_buffer  # reused: a fresh 22 MB buffer per step costs page faults
        start = 0
        for cam in self.rig.cameras:
            base = self._rays_base[cam.name]
            x, y, z = pose.position
            _raster.make_rays(base, float(pose.yaw), float(x), float(y), float(z + cam.height_m),
                              out[start:start + len(base)])
            start += len(base)
        return out

    def cast(self, rays: npt.NDArray[np.float32]) -> dict[str, npt.NDArray[np.generic]]:
        """Embree hits for (N, 6) rays: t_hit, geometry_ids, primitive_ids (zero-copy views)."""
        import open3d as o3d

        hits = self._raycaster.cast_rays(o3d.core.Tensor.from_numpy(rays), nthreads=self._n_threads)
        return {k: hits[k].numpy() for k in ("t_hit", "geometry_ids", "primitive_ids")}

    def render(self, pose: Pose) -> dict[str, View]:
        """All views of the rig for an agent at `pose` (feet position, yaw)."""
        if not (np.all(np.isfinite(pose.position)) and np.isfinite(pose.yaw)):
            raise SimulatorError(f"cannot render a non-finite pose: position {pose.position.tolist()}, yaw {pose.yaw}")
        rays = self.rays(pose)
        hits = self.cast(rays)
        views: dict[str, View] = {}
        start = 0
        tb = self._tables
        for cam in self.rig.cameras:
            n = cam.width * cam.height
            sl = slice(start, start + n)
            rgb = np.empty((n, 3), dtype=np.uint8)
            depth = np.empty(n, dtype=np.float32)
            instance = np.empty(n, dtype=np.int32)
            _raster.shade(rays[sl], hits["t_hit"][sl], hits["geometry_ids"][sl], hits["primitive_ids"][sl],
                          tb.offsets, tb.instance, tb.packed_rgba, tb.texture, float(cam.max_depth_m), int(_SKY),
                          rgb, depth, instance)
            views[cam.name] = View(
                camera=cam,
                rgb=rgb.reshape(cam.height, cam.width, 3),
                depth=depth.reshape(cam.height, cam.width),
                T_world_camera=T_world_camera(pose, cam),
                instance=instance.reshape(cam.height, cam.width),
            )
            start += n
        return views


def _hash_noise(cells: npt.NDArray[np.float32]) -> npt.NDArray[np.float32]:
    """Integer hash of lattice cells (N, 3) -> [0, 1); the kernel's `hash_noise`."""
    c = cells.astype(np.int32).astype(np.uint32)
    h = (c[:, 0] * np.uint32(73856093)) ^ (c[:, 1] * np.uint32(19349663)) ^ (c[:, 2] * np.uint32(83492791))
    h ^= h >> np.uint32(13)
    h *= np.uint32(0x5BD1E995)
    h ^= h >> np.uint32(15)
    return ((h & np.uint32(0xFFFF)).astype(np.float32) / np.float32(65536.0)).astype(np.float32)


def _wave(x: npt.NDArray[np.float32]) -> npt.NDArray[np.float32]:
    """A cheap periodic wave in [-1, 1], period 2 pi; the kernel's `wave`."""
    u = (x * np.float32(0.15915494)) % np.float32(1.0) * 2 - 1
    return (4.0 * u * (1.0 - np.abs(u))).astype(np.float32)


def _texture_factor(tex: npt.NDArray[np.uint8], p: npt.NDArray[np.float32]) -> npt.NDArray[np.float32]:
    """Brightness factor (~0.75-1.1) of procedural textures at world points p (N, 3).

    The numpy reference of the C++ kernel in `_raster.cpp` (a test keeps them equal).
    """
    out = np.ones(len(tex), dtype=np.float32)
    wood = tex == TEXTURES.index("wood")
    if wood.any():
        q = p[wood]
        plank = np.floor(q[:, 1] / 0.14 + 0.37 * np.floor(q[:, 2] / 0.14))
        seam = np.abs((q[:, 1] / 0.14) % 1.0 - 0.5) > 0.46
        grain = 0.93 + 0.05 * _wave(22.0 * q[:, 0] + 7.0 * plank) + 0.06 * (_hash_noise(np.stack([plank, plank, plank], 1)) - 0.5)
        out[wood] = np.where(seam, 0.75, grain)
    tiles = tex == TEXTURES.index("tiles")
    if tiles.any():
        frac = np.abs((p[tiles] / 0.4) % 1.0 - 0.5)
        grout = np.sort(frac, axis=1)[:, -2] > 0.46  # near a grid line in two of three axes
        out[tiles] = np.where(grout, 0.72, 1.0)
    noisy = tex >= TEXTURES.index("fabric")
    if noisy.any():
        scale = np.where(tex[noisy] == TEXTURES.index("stone"), 6.0, 25.0).astype(np.float32)
        out[noisy] = 0.9 + 0.18 * _hash_noise(np.floor(p[noisy] * scale[:, None]))
    return out
