"""The navigable surface: a Recast/Detour navmesh, the library inside habitat-sim's PathFinder.

All points in and out are in hsgm's internal z-up frame (metres). Recast works in
habitat's y-up frame; `hsgm.geometry.frames` converts at this module's boundary.
The C++ binding is `hsgm.sim._recast` (built by `pip install -e .`, see setup.py).
"""

from __future__ import annotations

import hashlib
import json
import math
import struct
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, fields
from functools import cached_property
from itertools import pairwise
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from hsgm.errors import ConfigError, NavMeshError
from hsgm.geometry.frames import (
    R_HABITAT_INTERNAL,
    R_INTERNAL_HABITAT,
    habitat_to_internal,
    internal_to_habitat,
)

if TYPE_CHECKING:
    from hsgm.scenes.model import Scene

try:
    from hsgm.sim import _recast
except ImportError as exc:  # pragma: no cover - only when the extension was not built
    raise ImportError(
        "hsgm.sim._recast (the Recast/Detour binding) is not built: install librecast-dev "
        "(`sudo apt-get install librecast-dev`) and run `.venv/bin/pip install -e .` (or `make`)"
    ) from exc

NO_SURFACE_MESSAGE = "no navigable surface: does the scene have a floor?"
# Half extents (m) of the box searched for the nearest navmesh point, as Recast (x, y-up, z).
SNAP_HALF_EXTENTS = np.array([2.0, 4.0, 2.0], dtype=np.float32)
# try_step reports a collision when the achieved end misses the requested one by more (m, xy).
COLLISION_EPS_M = 1e-4
UNWALKABLE_CATEGORIES: tuple[str, ...] = ("ceiling",)  # from_scene: block, but never walk on
FLOOR_SLACK_M = 0.5  # a point belongs to the highest floor at or below z + this (as Scene)
_NOTHING_NEAR = "no navigable surface within 2 m horizontally / 4 m vertically of"
_FILE_MAGIC = b"HSGMNAV1"
_FILE_FORMAT = 1


@dataclass(frozen=True)
class NavMeshSettings:
    """Recast build settings: habitat-sim's NavMeshSettings defaults, with hsgm's agent size."""

    cell_size: float = 0.05  # horizontal voxel size (m)
    cell_height: float = 0.2  # vertical voxel size (m)
    agent_height: float = 1.2  # free height the agent needs above the floor (m)
    agent_radius: float = 0.2  # the walkable area is eroded by this (m)
    agent_max_climb: float = 0.2  # tallest ledge / stair rise the agent steps up (m)
    agent_max_slope_deg: float = 45.0  # steepest walkable slope (degrees)
    filter_low_hanging_obstacles: bool = True  # walk over obstacles lower than max climb
    filter_ledge_spans: bool = True  # drop spans next to drops deeper than max climb
    filter_walkable_low_height_spans: bool = True  # drop spans with less than agent height above
    region_min_size: float = 20.0  # islands smaller than this squared (cells) are removed
    region_merge_size: float = 20.0  # regions smaller than this squared (cells) get merged
    edge_max_len: float = 12.0  # longest polygon border edge (m; habitat divides by cell size)
    edge_max_error: float = 1.3  # max distance of simplified contours from raw ones (cells)
    verts_per_poly: int = 6  # max vertices per navmesh polygon (3..6)
    detail_sample_dist: float = 6.0  # detail-mesh sampling distance (x cell size; < 0.9 = off)
    detail_sample_max_error: float = 1.0  # detail-mesh max height error (x cell height)

    def validate(self) -> None:
        """Raise `ConfigError` for values Recast cannot use."""
        positive = ("cell_size", "cell_height", "agent_height", "edge_max_len")
        for name in positive:
            if not getattr(self, name) > 0:
                raise ConfigError(f"NavMeshSettings.{name} must be > 0, got {getattr(self, name)}")
        for name in ("agent_radius", "agent_max_climb", "region_min_size", "region_merge_size",
                     "edge_max_error", "detail_sample_dist", "detail_sample_max_error"):
            if not getattr(self, name) >= 0:
                raise ConfigError(f"NavMeshSettings.{name} must be >= 0, got {getattr(self, name)}")
        if not 0 <= self.agent_max_slope_deg < 90:
            raise ConfigError(f"NavMeshSettings.agent_max_slope_deg must be in [0, 90), got {self.agent_max_slope_deg}")
        if not 3 <= self.verts_per_poly <= 6:
            raise ConfigError(f"NavMeshSettings.verts_per_poly must be in 3..6, got {self.verts_per_poly}")
        if self.agent_height / self.cell_height < 3:
            raise ConfigError("NavMeshSettings.agent_height must be >= 3 x cell_height (Recast's limit)")

    def to_core(self) -> _recast.BuildSettings:
        """The binding's settings struct."""
        c = _recast.BuildSettings()
        c.cell_size, c.cell_height = self.cell_size, self.cell_height
        c.agent_height, c.agent_radius = self.agent_height, self.agent_radius
        c.max_climb, c.max_slope_deg = self.agent_max_climb, self.agent_max_slope_deg
        c.region_min_size, c.region_merge_size = self.region_min_size, self.region_merge_size
        c.edge_max_len, c.edge_max_error = self.edge_max_len, self.edge_max_error
        c.verts_per_poly = self.verts_per_poly
        c.detail_sample_dist = self.detail_sample_dist
        c.detail_sample_max_error = self.detail_sample_max_error
        c.filter_low_hanging = self.filter_low_hanging_obstacles
        c.filter_ledge = self.filter_ledge_spans
        c.filter_low_height = self.filter_walkable_low_height_spans
        return c


def _point(p: npt.ArrayLike, name: str) -> npt.NDArray[np.float32]:
    """A finite internal-frame point (3,) as Recast float32 (y up), or `NavMeshError` naming it."""
    try:
        a = np.asarray(p, dtype=np.float64)
        if a.shape != (3,):
            a = a.reshape(3)
    except (TypeError, ValueError) as exc:
        raise NavMeshError(f"navmesh query: {name} must be a 3D point (x, y, z in m), got {p!r}") from exc
    q = R_HABITAT_INTERNAL @ a
    if not math.isfinite(q[0] + q[1] + q[2]):
        raise NavMeshError(f"navmesh query: {name} must be finite, got {a.tolist()}")
    return q.astype(np.float32)


def _internal(q: npt.NDArray[np.float32]) -> npt.NDArray[np.float64]:
    """A Recast point (3,) -> internal frame."""
    return np.asarray(R_INTERNAL_HABITAT @ q.astype(np.float64))


class NavMesh:
    """A baked single-tile navmesh with habitat-like queries (internal z-up frame, m).

    Make one with `build`, `from_scene` or `load`. Queries are thread-safe
    (serialised in the binding, which releases the GIL while it works).
    """

    def __init__(
        self, core: _recast.NavMeshCore, settings: NavMeshSettings, floor_heights: Sequence[float] = ()
    ) -> None:
        self._core = core
        self.settings = settings
        self.floor_heights: tuple[float, ...] = _checked_floor_heights(floor_heights)

    # ---- construction and storage -------------------------------------------------

    @classmethod
    def build(
        cls,
        vertices: npt.ArrayLike,
        faces: npt.ArrayLike,
        settings: NavMeshSettings = NavMeshSettings(),
        floor_heights: Sequence[float] = (),
        walkable: npt.ArrayLike | None = None,
    ) -> NavMesh:
        """Bake a navmesh from a triangle soup: vertices (V, 3) internal frame (m), faces (F, 3).

        `floor_heights` (internal z, m) number the floors and align Recast's height cells so
        floor surfaces keep their true height (Recast otherwise rounds surfaces up by up to
        one cell height). `walkable` (F,) bool lets faces block the agent but never carry it.
        """
        settings.validate()
        _checked_floor_heights(floor_heights)
        v = np.asarray(vertices, dtype=np.float64)
        f = np.asarray(faces)
        if v.ndim != 2 or v.shape[1] != 3 or f.ndim != 2 or f.shape[1] != 3:
            raise NavMeshError(f"navmesh build: vertices must be V x 3 and faces F x 3, got {v.shape} and {f.shape}")
        if len(f) == 0 or len(v) < 3:
            raise NavMeshError(f"navmesh build: the mesh is empty; {NO_SURFACE_MESSAGE}")
        if not np.all(np.isfinite(v)):
            raise NavMeshError("navmesh build: vertices contain NaN or inf")
        if f.min() < 0 or f.max() >= len(v):
            raise NavMeshError("navmesh build: a face references a vertex that does not exist")
        mask = np.zeros(0, dtype=np.uint8) if walkable is None else np.asarray(walkable, dtype=bool).astype(np.uint8)
        if walkable is not None and mask.shape != (len(f),):
            raise NavMeshError(f"navmesh build: walkable must have one entry per face ({len(f)}), got {mask.shape}")
        v_recast = np.ascontiguousarray(internal_to_habitat(v), dtype=np.float32)
        f_int = np.ascontiguousarray(f, dtype=np.int32)
        origin = _height_origin(floor_heights, settings.cell_height)
        try:
            core = _recast.NavMeshCore.build(v_recast, f_int, mask, origin, settings.to_core())
        except _recast.NoSurfaceError as exc:
            raise NavMeshError(f"navmesh build: {exc}; {NO_SURFACE_MESSAGE}") from exc
        except (ValueError, RuntimeError) as exc:
            raise NavMeshError(f"navmesh build failed: {exc}") from exc
        return cls(core, settings, floor_heights)

    @classmethod
    def from_scene(
        cls,
        scene: Scene,
        settings: NavMeshSettings = NavMeshSettings(),
        unwalkable_categories: Sequence[str] = UNWALKABLE_CATEGORIES,
    ) -> NavMesh:
        """Bake the navmesh of a scene; floor heights come from `scene.floors`.

        Faces of `unwalkable_categories` instances (ceilings: their tops are roofs) still
        block the agent but carry no navmesh.
        """
        heights = [fl.height for fl in sorted(scene.floors, key=lambda fl: fl.index)]
        blocked = [iid for iid, inst in scene.instances.items() if inst.category in set(unwalkable_categories)]
        walkable = ~np.isin(scene.face_instance, blocked)
        try:
            return cls.build(scene.vertices, scene.faces, settings, heights, walkable)
        except NavMeshError as exc:
            raise NavMeshError(f"scene '{scene.name}': {exc}") from exc

    def save(self, path: str | Path) -> None:
        """Write the baked tile, settings and floor heights to `path` (binary)."""
        tile: bytes = self._core.data()
        header = {
            "format": _FILE_FORMAT,
            "settings": asdict(self.settings),
            "floor_heights": list(self.floor_heights),
            "tile_bytes": len(tile),
            "tile_sha256": hashlib.sha256(tile).hexdigest(),
        }
        blob = json.dumps(header).encode()
        try:
            Path(path).write_bytes(_FILE_MAGIC + struct.pack("<I", len(blob)) + blob + tile)
        except OSError as exc:
            raise NavMeshError(f"{path}: cannot write navmesh file ({exc.strerror})") from exc

    @classmethod
    def load(cls, path: str | Path) -> NavMesh:
        """Read a navmesh written by `save`; `NavMeshError` naming the file when missing or corrupt."""
        p = Path(path)
        try:
            raw = p.read_bytes()
        except OSError as exc:
            raise NavMeshError(f"{p}: cannot read navmesh file ({exc.strerror})") from exc
        header, tile = _parse_file(raw, p)
        try:
            settings = NavMeshSettings(**{k: header["settings"][k] for k in _setting_names()})
            core = _recast.NavMeshCore.from_data(tile)
        except (KeyError, TypeError, ValueError, RuntimeError) as exc:
            raise NavMeshError(f"{p}: corrupt navmesh file ({exc}); rebuild and save it again") from exc
        return cls(core, settings, header.get("floor_heights", ()))

    # ---- queries ----------------------------------------------------------------------

    def is_navigable(self, point: npt.ArrayLike, max_vertical_m: float = 0.5) -> bool:
        """True when the navmesh lies right under/over `point` (same xy, within max_vertical_m in z)."""
        p = _point(point, "point")
        if not max_vertical_m >= 0:
            raise NavMeshError(f"is_navigable: max_vertical_m must be >= 0, got {max_vertical_m}")
        return bool(self._core.is_navigable(p, float(max_vertical_m)))

    def snap_point(self, point: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """The nearest navmesh point (3,); `NavMeshError` when none is within 2 m (4 m in z)."""
        ref, q = self._core.nearest(_point(point, "point"), SNAP_HALF_EXTENTS)
        if ref == 0:
            raise NavMeshError(f"snap_point: {_NOTHING_NEAR} {np.asarray(point).tolist()}")
        return _internal(q)

    def sample_navigable_point(self, rng: np.random.Generator, floor: int | None = None) -> npt.NDArray[np.float64]:
        """A random navmesh point (area-weighted, Detour's findRandomPoint), optionally on one floor."""
        if floor is None:
            return _internal(self._core.random_points(self._seed(rng), 1)[0])
        n_floors = max(len(self.floor_heights), 1)
        if not 0 <= floor < n_floors:
            raise NavMeshError(f"sample_navigable_point: floor {floor} does not exist (floors 0..{n_floors - 1})")
        if self.navigable_area(floor) <= 0:
            raise NavMeshError(f"sample_navigable_point: floor {floor} has no navigable surface")
        for _ in range(64):
            pts = habitat_to_internal(self._core.random_points(self._seed(rng), 64))
            hit = np.nonzero(self._floors_of(pts[:, 2]) == floor)[0]
            if len(hit):
                return np.asarray(pts[hit[0]])
        raise NavMeshError(f"sample_navigable_point: no point found on floor {floor} after 4096 draws")

    def geodesic_distance(self, a: npt.ArrayLike, b: npt.ArrayLike) -> float:
        """Length (m) of the shortest walk from a to b (both snapped); inf when unreachable.

        As in habitat, the length of Detour's straight path: corners only where the walk
        turns in xy, so on stairs it is the chord, not the length along the treads.
        """
        return float(self._core.geodesic(_point(a, "a"), _point(b, "b"), SNAP_HALF_EXTENTS))

    def shortest_path(self, a: npt.ArrayLike, b: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Corners (N, 3) of the shortest walk, snapped start and end included; (0, 3) when unreachable."""
        return habitat_to_internal(self._core.path(_point(a, "a"), _point(b, "b"), SNAP_HALF_EXTENTS))

    def try_step(self, a: npt.ArrayLike, b: npt.ArrayLike) -> tuple[npt.NDArray[np.float64], bool]:
        """Slide from a towards b along the surface, like habitat's try_step: (end, collided).

        `collided` is True when the end misses b by more than 0.1 mm in xy (the move was cut
        short or deflected); the end's z is the navmesh height there. When no navmesh is
        near a, the end is a and collided is True.
        """
        end, collided = self._core.try_step(_point(a, "a"), _point(b, "b"), SNAP_HALF_EXTENTS, COLLISION_EPS_M)
        return _internal(end), bool(collided)

    def island(self, point: npt.ArrayLike) -> int:
        """Id (0..islands()-1) of the connected component the snapped point lies on."""
        ref, _ = self._core.nearest(_point(point, "point"), SNAP_HALF_EXTENTS)
        if ref == 0:
            raise NavMeshError(f"island: {_NOTHING_NEAR} {np.asarray(point).tolist()}")
        return int(self._core.island_of_ref(ref))

    def islands(self) -> int:
        """Number of connected components of the navmesh."""
        return int(self._core.island_count)

    def floor_of(self, point: npt.ArrayLike) -> int:
        """Floor index (position in `floor_heights`) of a point: highest floor at or below z + 0.5 m."""
        p = _point(point, "point")
        return int(self._floors_of(np.array([float(p[1])]))[0])

    def navigable_area(self, floor: int | None = None) -> float:
        """Area (m^2) of the detail mesh, all of it or of one floor."""
        _, floors, areas = self._triangle_data
        return float(areas.sum() if floor is None else areas[floors == floor].sum())

    def triangles(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int32]]:
        """Detail-mesh vertices (3T, 3) (internal frame, m) and faces (T, 3); vertices not shared."""
        tri, _, _ = self._triangle_data
        return tri.reshape(-1, 3).copy(), np.arange(len(tri) * 3, dtype=np.int32).reshape(-1, 3)

    @property
    def polygon_count(self) -> int:
        return int(self._core.poly_count)

    # ---- helpers ------------------------------------------------------------------------

    @cached_property
    def _triangle_data(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64], npt.NDArray[np.float64]]:
        """Detail triangles (T, 3, 3), their floor (T,) and area (T,), computed once."""
        verts, _ = self._core.detail_triangles()
        tri = habitat_to_internal(verts).reshape(-1, 3, 3)
        areas = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
        return tri, self._floors_of(tri[:, :, 2].mean(axis=1)), areas

    def _floors_of(self, z: npt.NDArray[np.float64]) -> npt.NDArray[np.int64]:
        """Floor index per height (same rule as `Scene.floor_of_height`)."""
        if len(self.floor_heights) < 2:
            return np.zeros(len(z), dtype=np.int64)
        heights = np.asarray(self.floor_heights)
        idx = np.searchsorted(heights, np.asarray(z) + FLOOR_SLACK_M, side="right") - 1
        return np.clip(idx, 0, len(heights) - 1).astype(np.int64)

    @staticmethod
    def _seed(rng: np.random.Generator) -> int:
        return int(rng.integers(0, 2**63 - 1))


def _checked_floor_heights(floor_heights: Sequence[float]) -> tuple[float, ...]:
    """Floor heights (internal z, m) as a tuple; `NavMeshError` unless finite and increasing."""
    h = tuple(float(x) for x in floor_heights)
    if not all(math.isfinite(x) for x in h) or any(b <= a for a, b in pairwise(h)):
        raise NavMeshError(f"navmesh: floor_heights must be finite and increasing (floor 0 lowest), got {list(h)}")
    return h


def _height_origin(floor_heights: Sequence[float], cell_height: float) -> float:
    """Recast y to put on a cell boundary: the floor height that minimises the others' rounding."""
    h = np.asarray(floor_heights, dtype=np.float64)
    if len(h) == 0:
        return math.nan
    worst = [np.max(np.mod(o - h, cell_height) % cell_height) for o in h]
    return float(h[int(np.argmin(worst))])


def _setting_names() -> list[str]:
    return [f.name for f in fields(NavMeshSettings)]


def _parse_file(raw: bytes, path: Path) -> tuple[dict[str, Any], bytes]:
    """Split a navmesh file into its JSON header and tile bytes, checking size and checksum."""
    corrupt = f"{path}: corrupt navmesh file"
    if not raw.startswith(_FILE_MAGIC) or len(raw) < len(_FILE_MAGIC) + 4:
        raise NavMeshError(f"{path}: not an hsgm navmesh file (bad magic); rebuild and save it again")
    (n,) = struct.unpack_from("<I", raw, len(_FILE_MAGIC))
    start = len(_FILE_MAGIC) + 4
    try:
        header = json.loads(raw[start:start + n].decode())
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise NavMeshError(f"{corrupt} (unreadable header: {exc}); rebuild and save it again") from exc
    if not isinstance(header, dict) or header.get("format") != _FILE_FORMAT:
        raise NavMeshError(f"{corrupt} (unknown format {header.get('format') if isinstance(header, dict) else None})")
    tile = raw[start + n:]
    if len(tile) != header.get("tile_bytes") or hashlib.sha256(tile).hexdigest() != header.get("tile_sha256"):
        raise NavMeshError(f"{corrupt} (tile data truncated or altered); rebuild and save it again")
    return header, tile


def measure(navmesh: NavMesh, rng: np.random.Generator, n: int = 200) -> dict[str, float]:
    """Median query timings over n random cases: geodesic (ms) and 0.25 m try_step (us)."""
    if n < 1:
        raise ConfigError(f"measure: n must be >= 1, got {n}")
    pts = np.stack([navmesh.sample_navigable_point(rng) for _ in range(2 * n)])
    geo = np.empty(n)
    for i in range(n):
        t0 = time.perf_counter()
        navmesh.geodesic_distance(pts[i], pts[n + i])
        geo[i] = time.perf_counter() - t0
    yaw = rng.uniform(-math.pi, math.pi, n)
    goals = pts[:n] + 0.25 * np.stack([np.cos(yaw), np.sin(yaw), np.zeros(n)], axis=1)
    step = np.empty(n)
    for i in range(n):
        t0 = time.perf_counter()
        navmesh.try_step(pts[i], goals[i])
        step[i] = time.perf_counter() - t0
    return {
        "geodesic_ms": float(np.median(geo) * 1e3),
        "try_step_us": float(np.median(step) * 1e6),
        "navmesh_polygons": float(navmesh.polygon_count),
        "navmesh_islands": float(navmesh.islands()),
    }


__all__ = ["NO_SURFACE_MESSAGE", "NavMesh", "NavMeshSettings", "measure"]
