"""RGB, depth and instance ids by Embree ray casting.

Two backends, chosen by `Renderer(backend=...)`:

- `embree` (default): our own binding of Embree 3 (`_embree.cpp`, Debian's libembree-dev).
  One BVH per scene, built once per process and shared by every renderer of that scene
  (`SceneBVHCache`); all views of a step are traced and shaded in one C++ pass, in tiles over
  `n_threads` threads with the GIL released, so renderers in several Python threads overlap.
- `open3d`: Open3D's `RaycastingScene` (which holds the GIL while casting and builds a BVH per
  renderer), kept as a fallback and as the reference the Embree path is tested against.

Both cast the same rays (cached base-frame directions rotated by the pose's yaw, scaled so
t_hit = z-depth) and shade hits with the same C++ kernel (`_shading.h`): colour, shading,
texture and ids come from per-face tables (no per-pixel Python). Depth is z-depth in metres
(0 = no hit or beyond the camera's max depth); instance -1 = nothing hit. The two backends'
images agree exactly except at a few pixels where a ray grazes a triangle edge (tested).
"""

from __future__ import annotations

import os
import threading
import time
import weakref
from collections import OrderedDict
from concurrent.futures import Future
from dataclasses import dataclass
from functools import lru_cache
from types import ModuleType
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import numpy.typing as npt

from hsgm.errors import ConfigError, SimulatorError
from hsgm.geometry.camera import T_world_camera, pixel_rays_optical
from hsgm.scenes.model import TEXTURES, Scene
from hsgm.sim import _raster  # type: ignore[attr-defined]
from hsgm.sim.rig import CameraRig
from hsgm.types import CameraSpec, Pose, View

if TYPE_CHECKING:
    from hsgm.sim import _embree

Backend = Literal["embree", "open3d"]
BACKENDS: tuple[Backend, ...] = ("embree", "open3d")
BuildQuality = Literal["low", "medium", "high"]

_LIGHT = np.array([0.35, 0.25, 0.9]) / np.linalg.norm([0.35, 0.25, 0.9])
_INVALID = np.iinfo(np.uint32).max
_SKY = np.array([[200, 215, 230, 255]], dtype=np.uint8).view(np.uint32)[0, 0]  # nothing hit: pale sky


def limit_blas_threads() -> None:
    """Keep idle BLAS threads from stealing cores from Embree (measured: +40 ms per 3-view step)."""
    from threadpoolctl import threadpool_limits

    threadpool_limits(limits=1, user_api="blas")


def usable_cores() -> int:
    """CPU cores this process may run on (its affinity mask)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _embree_module() -> ModuleType:
    try:
        from hsgm.sim import _embree
    except ImportError as exc:
        raise SimulatorError(
            f"the Embree renderer's extension hsgm.sim._embree cannot be loaded ({exc}): install Embree 3 "
            "(`sudo apt-get install libembree-dev`, `make` does it) and rebuild hsgm (`pip install -e .`), "
            "or render with Renderer(backend='open3d')"
        ) from exc
    return _embree


@dataclass(frozen=True)
class _FaceTables:
    """Per-face shading tables; faces in the order of a stable sort by instance id."""

    order: npt.NDArray[np.int64]  # sorted face k is scene face order[k]
    packed_rgba: npt.NDArray[np.uint32]  # F, sRGB x directional shading, packed as RGBA bytes
    texture: npt.NDArray[np.uint8]  # F, index into TEXTURES (per face, from its instance)
    face_instance: npt.NDArray[np.int32]  # F, instance id of each sorted face
    instance: npt.NDArray[np.int32]  # per Open3D geometry id (one per instance) -> instance id
    offsets: npt.NDArray[np.int64]  # per Open3D geometry id -> first face in the sorted face order


def _face_tables(scene: Scene) -> _FaceTables:
    order = np.argsort(scene.face_instance, kind="stable")
    inst_sorted = scene.face_instance[order]
    ids, starts = np.unique(inst_sorted, return_index=True)
    tri_v = scene.vertices[scene.faces[order]].astype(np.float64)
    normals = np.cross(tri_v[:, 1] - tri_v[:, 0], tri_v[:, 2] - tri_v[:, 0])
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)
    shade = 0.55 + 0.45 * np.abs(normals @ _LIGHT)
    rgb = scene.face_colors[order].astype(np.float64) * shade[:, None]
    tex_index = {name: k for k, name in enumerate(TEXTURES)}
    inst_tex = {iid: tex_index.get(inst.texture, 0) for iid, inst in scene.instances.items()}
    lut = np.zeros(int(inst_sorted.max()) + 1 if len(inst_sorted) else 1, dtype=np.uint8)
    for iid, t in inst_tex.items():
        if 0 <= iid < len(lut):
            lut[iid] = t
    rgba = np.concatenate([np.clip(rgb, 0, 255).astype(np.uint8), np.full((len(rgb), 1), 255, np.uint8)], axis=1)
    return _FaceTables(
        order=order.astype(np.int64),
        packed_rgba=np.ascontiguousarray(rgba).view(np.uint32).reshape(-1),
        texture=lut[inst_sorted],
        face_instance=np.ascontiguousarray(inst_sorted, dtype=np.int32),
        instance=ids.astype(np.int32),
        offsets=starts.astype(np.int64),
    )


@dataclass(frozen=True)
class SceneGeometry:
    """What every Embree renderer of one scene shares: its BVH and per-face tables (immutable)."""

    key: str  # Scene.content_hash()
    bvh: _embree.Bvh  # over the faces in `tables.order`
    tables: _FaceTables
    build_ms: float  # Embree's BVH build alone (rtcCommitScene)


def build_scene_geometry(scene: Scene, quality: BuildQuality = "medium", key: str | None = None) -> SceneGeometry:
    """A fresh BVH and face tables for `scene` (normally through a `SceneBVHCache`)."""
    tables = _face_tables(scene)
    vertices = np.ascontiguousarray(scene.vertices, dtype=np.float32)
    faces = np.ascontiguousarray(scene.faces[tables.order], dtype=np.uint32).reshape(-1, 3)
    bvh = _embree_module().Bvh(vertices, faces, quality)
    return SceneGeometry(key or scene.content_hash(), bvh, tables, float(bvh.build_ms))


class RenderStats:
    """Renders counted by the Embree renderers of one cache: calls, wall and CPU seconds (all of a
    render's threads); thread-safe. `hsgm bench eval` reads it for the CPU a step spends rendering."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._renders = 0
        self._wall_s = 0.0
        self._cpu_s = 0.0

    def add(self, wall_s: float, cpu_s: float) -> None:
        with self._lock:
            self._renders += 1
            self._wall_s += wall_s
            self._cpu_s += cpu_s

    def snapshot(self) -> dict[str, float]:
        """{"renders", "wall_s", "cpu_s"} so far."""
        with self._lock:
            return {"renders": self._renders, "wall_s": self._wall_s, "cpu_s": self._cpu_s}


class SceneBVHCache:
    """BVHs of the `capacity` most recently used scenes, keyed by `Scene.content_hash()`; thread-safe.

    Two renderers of one scene (equal content, even from different `Scene` objects) share one
    BVH; when several threads ask for a scene at once, one builds it and the others wait for it.
    A scene object's hash is computed once (remembered by object identity while it lives).
    """

    def __init__(self, capacity: int = 4, quality: BuildQuality = "medium") -> None:
        if capacity < 1:
            raise ConfigError(f"SceneBVHCache capacity must be >= 1, got {capacity}")
        if quality not in ("low", "medium", "high"):
            raise ConfigError(f"SceneBVHCache quality must be low, medium or high, got {quality!r}")
        self.capacity = capacity
        self.quality: BuildQuality = quality
        self.builds = 0  # BVHs built so far (a hit builds none)
        self.stats = RenderStats()  # what the renderers using this cache rendered
        self._items: OrderedDict[str, SceneGeometry] = OrderedDict()
        self._pending: dict[str, Future[SceneGeometry]] = {}
        self._keys: dict[int, tuple[weakref.ref[Scene], str]] = {}
        self._lock = threading.Lock()

    def __len__(self) -> int:
        with self._lock:
            return len(self._items)

    def key(self, scene: Scene) -> str:
        """The scene's content hash (remembered for this object)."""
        with self._lock:
            known = self._keys.get(id(scene))
            if known is not None and known[0]() is scene:
                return known[1]
        key = scene.content_hash()
        with self._lock:
            self._keys = {i: e for i, e in self._keys.items() if e[0]() is not None}  # forget dead scenes
            self._keys[id(scene)] = (weakref.ref(scene), key)
        return key

    def get(self, scene: Scene) -> SceneGeometry:
        """The scene's shared geometry, built on first use."""
        key = self.key(scene)
        with self._lock:
            hit = self._items.get(key)
            if hit is not None:
                self._items.move_to_end(key)
                return hit
            pending = self._pending.get(key)
            building = pending is None
            if pending is None:
                pending = self._pending[key] = Future()
        if not building:
            return pending.result()
        try:
            geometry = build_scene_geometry(scene, self.quality, key)
        except BaseException as exc:
            with self._lock:
                del self._pending[key]
            pending.set_exception(exc)
            raise
        with self._lock:
            self._items[key] = geometry
            while len(self._items) > self.capacity:
                self._items.popitem(last=False)
            del self._pending[key]
            self.builds += 1
        pending.set_result(geometry)
        return geometry

    def clear(self) -> None:
        with self._lock:
            self._items.clear()


def _build_open3d(scene: Scene, tables: _FaceTables, n_threads: int) -> Any:
    """Open3D's raycasting scene: one geometry per instance (geometry id -> instance by lookup)."""
    import open3d as o3d

    raycaster = o3d.t.geometry.RaycastingScene(nthreads=n_threads)
    faces_sorted = scene.faces[tables.order]
    ends = np.append(tables.offsets[1:], len(faces_sorted))
    vertices = o3d.core.Tensor.from_numpy(np.ascontiguousarray(scene.vertices, dtype=np.float32))
    for s, e in zip(tables.offsets, ends, strict=True):
        tri = o3d.core.Tensor.from_numpy(np.ascontiguousarray(faces_sorted[s:e], dtype=np.uint32))
        raycaster.add_triangles(vertices, tri)
    return raycaster


@dataclass(frozen=True)
class _RigRays:
    """Base-frame pixel rays of a rig's cameras, concatenated in rig order (read-only, shared)."""

    base: npt.NDArray[np.float32]  # (N, 3), scaled so optical z = 1 (t_hit = z-depth)
    per_camera: dict[str, npt.NDArray[np.float32]]  # name -> that camera's rows of `base`
    starts: npt.NDArray[np.int64]  # camera k owns rows starts[k] .. starts[k + 1]
    widths: npt.NDArray[np.int32]
    max_depth: npt.NDArray[np.float32]


@lru_cache(maxsize=8)
def _rig_rays(cameras: tuple[CameraSpec, ...]) -> _RigRays:
    """Computed once per rig (a renderer per episode made them anew: ~70 ms)."""
    from hsgm.geometry.camera import T_base_camera

    parts = []
    for spec in cameras:
        rays = pixel_rays_optical(spec).reshape(-1, 3)
        parts.append((rays @ T_base_camera(spec)[:3, :3].T).astype(np.float32))
    base = np.ascontiguousarray(np.concatenate(parts))
    base.setflags(write=False)
    starts = np.cumsum([0] + [len(p) for p in parts]).astype(np.int64)
    per_camera = {c.name: base[starts[k]:starts[k + 1]] for k, c in enumerate(cameras)}
    return _RigRays(base, per_camera, starts, np.array([c.width for c in cameras], dtype=np.int32),
                    np.array([c.max_depth_m for c in cameras], dtype=np.float32))


# The process's BVH cache, used by renderers not given one. Renderers are made per episode by
# code that knows nothing of BVHs (NavEnv, the evaluator's episode loop); this one documented
# object is how the episodes of a scene share its BVH. Pass `bvh_cache=` for a private cache.
PROCESS_BVH_CACHE = SceneBVHCache()


class Renderer:
    """Renders the views of a `CameraRig` for agent poses in one scene.

    `backend`: "embree" (default, our Embree binding, BVH shared through `bvh_cache`, default
    `PROCESS_BVH_CACHE`) or "open3d" (the fallback). `n_threads`: threads per render; 0 = every
    usable core. Thread-safe: several threads may call `render` on one renderer at once.
    """

    def __init__(self, scene: Scene, rig: CameraRig | None = None, n_threads: int = 0,
                 backend: Backend = "embree", bvh_cache: SceneBVHCache | None = None) -> None:
        if backend not in BACKENDS:
            raise ConfigError(f"renderer backend must be one of {', '.join(BACKENDS)}, got {backend!r}")
        if n_threads < 0:
            raise ConfigError(f"renderer n_threads must be >= 0 (0: every usable core), got {n_threads}")
        limit_blas_threads()
        self.scene = scene
        self.rig = rig or CameraRig.paper()
        self.backend: Backend = backend
        self.n_threads = n_threads
        rig_rays = _rig_rays(self.rig.cameras)
        self._rays_base = rig_rays.per_camera
        self._n_rays = len(rig_rays.base)
        self._local = threading.local()  # per-thread ray buffer of rays()
        self._raycaster: Any = None  # Open3D backend
        self._bvh: _embree.Bvh | None = None  # Embree backend: the scene's shared BVH
        self.geometry: SceneGeometry | None = None
        self._stats: RenderStats | None = None
        if backend == "embree":
            cache = bvh_cache if bvh_cache is not None else PROCESS_BVH_CACHE
            self.geometry = cache.get(scene)
            self._stats = cache.stats
            self._bvh = self.geometry.bvh
            self._tables = self.geometry.tables
            self._rig_rays = rig_rays
        else:
            self._tables = _face_tables(scene)
            self._raycaster = _build_open3d(scene, self._tables, n_threads)

    def _threads(self) -> int:
        return self.n_threads or usable_cores()

    def _embree_bvh(self) -> _embree.Bvh:
        if self._bvh is None:
            raise SimulatorError(f"this renderer uses the {self.backend} backend, which has no Embree BVH")
        return self._bvh

    def rays(self, pose: Pose) -> npt.NDArray[np.float32]:
        """Rays (N, 6) [origin, direction] of all cameras, concatenated in rig order.

        Base-frame directions are cached per camera; a pose only rotates them by yaw.
        The array is this thread's buffer of the renderer, overwritten by its next call.
        """
        out = getattr(self._local, "rays", None)
        if out is None:  # reused: a fresh 22 MB buffer per step costs page faults
            out = self._local.rays = np.empty((self._n_rays, 6), dtype=np.float32)
        start = 0
        for cam in self.rig.cameras:
            base = self._rays_base[cam.name]
            x, y, z = pose.position
            _raster.make_rays(base, float(pose.yaw), float(x), float(y), float(z + cam.height_m),
                              out[start:start + len(base)])
            start += len(base)
        return out

    def cast(self, rays: npt.NDArray[np.float32]) -> dict[str, npt.NDArray[np.generic]]:
        """Nearest hits of (N, 6) rays, without shading: `t_hit` (inf: none) and `face_ids`
        (index into the scene's faces; 2**32 - 1: none)."""
        if self.backend == "open3d":
            hits = self._cast_open3d(rays)
            gid, prim = hits["geometry_ids"], hits["primitive_ids"].astype(np.int64)
            hit = gid != _INVALID
            sorted_face = np.where(hit, self._tables.offsets[np.where(hit, gid, 0)] + prim, 0)
            face = np.where(hit, self._tables.order[sorted_face], _INVALID).astype(np.uint32)
            return {"t_hit": hits["t_hit"], "face_ids": face}
        t = np.empty(len(rays), dtype=np.float32)
        sorted_face = np.empty(len(rays), dtype=np.uint32)
        self._embree_bvh().intersect(np.ascontiguousarray(rays, dtype=np.float32), t, sorted_face, self._threads())
        hit = sorted_face != _INVALID
        face = np.where(hit, self._tables.order[np.where(hit, sorted_face, 0)], _INVALID).astype(np.uint32)
        return {"t_hit": t, "face_ids": face}

    def cast_raw(self, rays: npt.NDArray[np.float32]) -> None:
        """The backend's ray cast alone, results discarded (what `hsgm bench sim` times as raw)."""
        if self.backend == "open3d":
            self._cast_open3d(rays)
            return
        n = len(rays)
        self._embree_bvh().intersect(rays, np.empty(n, np.float32), np.empty(n, np.uint32), self._threads())

    def _cast_open3d(self, rays: npt.NDArray[np.float32]) -> dict[str, npt.NDArray[np.generic]]:
        """Open3D's hits for (N, 6) rays: t_hit, geometry_ids, primitive_ids (zero-copy views)."""
        import open3d as o3d

        hits = self._raycaster.cast_rays(o3d.core.Tensor.from_numpy(rays), nthreads=self.n_threads)
        return {k: hits[k].numpy() for k in ("t_hit", "geometry_ids", "primitive_ids")}

    def render(self, pose: Pose) -> dict[str, View]:
        """All views of the rig for an agent at `pose` (feet position, yaw)."""
        if not (np.all(np.isfinite(pose.position)) and np.isfinite(pose.yaw)):
            raise SimulatorError(f"cannot render a non-finite pose: position {pose.position.tolist()}, yaw {pose.yaw}")
        if self.backend == "open3d":
            return self._render_open3d(pose)
        return self._render_embree(pose)

    def _render_embree(self, pose: Pose) -> dict[str, View]:
        tb, rr = self._tables, self._rig_rays
        x, y, z = (float(v) for v in pose.position)
        cams = self.rig.cameras
        origins = np.array([[x, y, z + cam.height_m] for cam in cams], dtype=np.float32)
        rgb = np.empty((self._n_rays, 3), dtype=np.uint8)
        depth = np.empty(self._n_rays, dtype=np.float32)
        instance = np.empty(self._n_rays, dtype=np.int32)
        t0 = time.perf_counter()
        cpu_s = self._embree_bvh().render(rr.base, rr.starts, rr.widths, origins, float(pose.yaw), rr.max_depth,
                                          tb.packed_rgba, tb.texture, tb.face_instance, int(_SKY), rgb, depth,
                                          instance, self._threads())
        if self._stats is not None:
            self._stats.add(time.perf_counter() - t0, cpu_s)
        views: dict[str, View] = {}
        for k, cam in enumerate(cams):
            sl = slice(int(rr.starts[k]), int(rr.starts[k + 1]))
            views[cam.name] = View(
                camera=cam,
                rgb=rgb[sl].reshape(cam.height, cam.width, 3),
                depth=depth[sl].reshape(cam.height, cam.width),
                T_world_camera=T_world_camera(pose, cam),
                instance=instance[sl].reshape(cam.height, cam.width),
            )
        return views

    def _render_open3d(self, pose: Pose) -> dict[str, View]:
        rays = self.rays(pose)
        hits = self._cast_open3d(rays)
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
