"""Floors: one geometric map per storey and the paper's floor-switch rule (supplementary).

A platform is a horizontal plane (|n_z| >= 0.95) under the agent: fitted to the
step's points within `platform_radius_m` (xy) of the feet, lying at most
`platform_max_offset_m` above and `platform_max_below_m` below the feet, whose
inliers cover at least `platform_min_area_m2` (counted as distinct 5 cm cells, so
the density of image points does not matter). The fit is robust without random
sampling: the height band covering the most area seeds the inlier set, a
least-squares plane (SVD) is fitted to it and the inliers are re-selected by
distance to that plane. The window reaches a few risers below the feet because a
floor is mapped only while it is active: an agent going down a flight must switch
to the floor below from its last treads, or that floor would never be navigable
in its map (going up, the top tread is level with the floor above).

Switch rule: on a platform and |z_feet - h_active| >= alpha * H_floor, with the
platform itself that far from the active floor (a half landing is not a floor) ->
the platform's height becomes the active floor (an existing floor within
`same_floor_tolerance_m`, or a new one). Floor indices count in discovery order.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from hsgm.mapping.config import FloorConfig, GeometricConfig, StairConfig
from hsgm.mapping.geometric import GeometricMap
from hsgm.types import FloatArray, Pose

PointArray = npt.NDArray[np.floating]
_AREA_CELL_M = 0.05


@dataclass(frozen=True)
class Platform:
    """A horizontal plane under the agent (world frame, m)."""

    height: float  # plane z below the agent's feet
    normal: FloatArray  # (3,) unit normal, n_z > 0
    area_m2: float  # area covered by inliers near the agent
    n_inliers: int


@dataclass(frozen=True)
class FloorInfo:
    """A known floor: discovery index and floor-surface height (m)."""

    index: int
    height: float


def detect_platform(points: PointArray, feet: FloatArray, cfg: FloorConfig) -> Platform | None:
    """The platform under an agent whose feet are at `feet` (3,), or None."""
    feet = np.asarray(feet, dtype=np.float64)
    p = np.asarray(points)
    f = feet.astype(p.dtype)
    r2 = (p[:, 0] - f[0]) ** 2 + (p[:, 1] - f[1]) ** 2
    dz = p[:, 2] - f[2]
    near = (r2 <= cfg.platform_radius_m**2) & (dz <= cfg.platform_max_offset_m) & (dz >= -cfg.platform_max_below_m)
    p = p[near].astype(np.float64)
    if len(p) < 3:
        return None
    z0 = feet[2] - cfg.platform_max_below_m
    bins = np.floor((p[:, 2] - z0) / cfg.platform_inlier_m).astype(np.int64)
    cells = _area_cells(p, feet)
    mode = _widest_band(cells, bins)
    seed = np.abs(p[:, 2] - (z0 + (mode + 0.5) * cfg.platform_inlier_m)) <= cfg.platform_inlier_m
    if seed.sum() < 3:
        return None
    centre = p[seed].mean(axis=0)
    normal = np.linalg.svd(p[seed] - centre, full_matrices=False)[2][-1]
    normal = normal if normal[2] >= 0 else -normal
    if abs(normal[2]) < cfg.platform_min_nz:
        return None
    inl = np.abs((p - centre) @ normal) <= cfg.platform_inlier_m
    area = len(np.unique(cells[inl])) * _AREA_CELL_M**2
    height = float(centre[2] - (normal[0] * (feet[0] - centre[0]) + normal[1] * (feet[1] - centre[1])) / normal[2])
    if area < cfg.platform_min_area_m2 or not -cfg.platform_max_below_m <= height - feet[2] <= cfg.platform_max_offset_m:
        return None
    return Platform(height, normal, float(area), int(inl.sum()))


def _area_cells(p: FloatArray, feet: FloatArray) -> npt.NDArray[np.int64]:
    """(N,) key of the 5 cm xy cell of each point (counted to measure areas)."""
    ij = np.floor((p[:, :2] - feet[:2]) / _AREA_CELL_M).astype(np.int64) + (1 << 20)
    return np.asarray((ij[:, 0] << 21) | ij[:, 1])


def _widest_band(cells: npt.NDArray[np.int64], bins: npt.NDArray[np.int64]) -> int:
    """The height bin whose points cover the most distinct 5 cm cells (area, not point count:
    the tread under the camera gets far more pixels per square metre than the floor beyond)."""
    keys = np.unique((bins << 42) | cells)
    return int(np.argmax(np.bincount(keys >> 42)))


class FloorManager:
    """Known floors, their geometric maps, and which one is active."""

    def __init__(
        self,
        config: FloorConfig | None = None,
        geometric: GeometricConfig | None = None,
        stairs: StairConfig | None = None,
    ) -> None:
        self.config = config or FloorConfig()
        self._geo = geometric or GeometricConfig()
        self._stairs = stairs or StairConfig()
        self._floors: list[FloorInfo] = []
        self._maps: dict[int, GeometricMap] = {}
        self._active = 0
        self.last_platform: Platform | None = None
        self.switched = False  # whether the last update changed the active floor

    @property
    def floors(self) -> tuple[FloorInfo, ...]:
        return tuple(self._floors)

    @property
    def active_index(self) -> int:
        return self._active

    @property
    def active_height(self) -> float:
        return self._floors[self._active].height if self._floors else 0.0

    @property
    def active_map(self) -> GeometricMap:
        return self.map(self._active)

    def map(self, index: int) -> GeometricMap:
        """The geometric map of floor `index` (raises KeyError for an unknown floor)."""
        if index not in self._maps:
            known = ", ".join(str(f.index) for f in self._floors) or "none yet"
            raise KeyError(f"no floor {index} in the map (known floors: {known})")
        return self._maps[index]

    def update(self, pose: Pose, points: PointArray) -> bool:
        """Apply the switch rule for an agent at `pose` seeing `points` (N, 3); True on a switch."""
        self.switched = False
        self.last_platform = None
        z = float(pose.position[2])
        if not self._floors:
            self._activate(self._add_floor(z))
            return False
        if abs(z - self.active_height) < self.config.switch_alpha * self.config.floor_to_ceiling_m:
            return False
        platform = detect_platform(points, pose.position, self.config)
        self.last_platform = platform
        if platform is None or abs(platform.height - self.active_height) < self.config.switch_alpha * self.config.floor_to_ceiling_m:
            return False
        target = self._floor_at(platform.height)
        if target is None:
            target = self._add_floor(platform.height)
        self._activate(target)
        self.switched = True
        return True

    @property
    def nbytes(self) -> int:
        return int(sum(m.nbytes for m in self._maps.values()))

    def _floor_at(self, height: float) -> int | None:
        for f in self._floors:
            if abs(f.height - height) <= self.config.same_floor_tolerance_m:
                return f.index
        return None

    def _add_floor(self, height: float) -> int:
        index = len(self._floors)
        self._floors.append(FloorInfo(index, float(height)))
        self._maps[index] = GeometricMap(index, float(height), self._geo, self._stairs)
        return index

    def _activate(self, index: int) -> None:
        self._active = index
