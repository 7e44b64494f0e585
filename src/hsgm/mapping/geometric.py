"""The geometric map of one floor: a voxel hash plus per-column classes (paper Sec. 3.2).

World frame z-up, metres. Heights are taken relative to the floor surface z = h:

- floor-level voxels: up-facing (normal n_z >= 0.9) with centre in
  [h - floor_band_below, h + obstacle_min)
- obstacle voxels: centre in [h + obstacle_min, h + agent_height + obstacle_top_margin]
- a column (the voxels above one 5 cm xy cell) is NAVIGABLE when it has a
  floor-level voxel and no obstacle voxel, OBSTACLE when it has an obstacle voxel,
  STAIR when it lies in a detected staircase (stairs.py) -- stairs join the
  navigable set and leave the obstacle set, as the paper's P_nav = P_nav_init u P_stair --
  unless its obstacle voxels reach more than a riser (`max_riser_m`) below its top
  surface: that is a wall beside the flight, not a step, and stays OBSTACLE.
- denoising: an obstacle column holding a single voxel with no obstacle neighbour
  column, and a navigable column with no navigable neighbour, are dropped.

Each update touches only the voxels its points hit and reclassifies only the
bounding box of the columns whose contents changed (plus a one-column border).
"""

from __future__ import annotations

import enum

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from hsgm.geometry.voxels import VoxelHash, VoxelUpdate, unpack_keys
from hsgm.mapping.columns import NO_MAX, ColumnGrid
from hsgm.mapping.config import GeometricConfig, StairConfig
from hsgm.mapping.layers import GeometricLayer
from hsgm.mapping.points import TILTED, UP_FACING, PointBatch, observation_points
from hsgm.mapping.stairs import stair_cells
from hsgm.types import FloatArray, Observation

IntArray = npt.NDArray[np.int64]
_RING = np.array([[1, 1, 1], [1, 0, 1], [1, 1, 1]], dtype=np.uint8)


class CellClass(enum.IntEnum):
    """Class of a voxel column."""

    UNKNOWN = 0
    NAVIGABLE = 1
    OBSTACLE = 2
    STAIR = 3


class _Buffer:
    """An append-only 2D array with amortised doubling."""

    def __init__(self, width: int, dtype: type) -> None:
        self._a: np.ndarray = np.zeros((256, width), dtype=dtype)
        self.n = 0

    def append(self, rows: np.ndarray) -> None:
        if self.n + len(rows) > len(self._a):
            new = np.zeros((max(2 * len(self._a), self.n + len(rows)), self._a.shape[1]), self._a.dtype)
            new[: self.n] = self._a[: self.n]
            self._a = new
        self._a[self.n : self.n + len(rows)] = rows
        self.n += len(rows)

    @property
    def data(self) -> np.ndarray:
        return self._a[: self.n]

    @property
    def nbytes(self) -> int:
        return int(self._a.nbytes)


class GeometricMap:
    """Voxels and column classes of one floor whose surface lies at z = floor_height (m)."""

    def __init__(
        self,
        floor_index: int = 0,
        floor_height: float = 0.0,
        config: GeometricConfig | None = None,
        stairs: StairConfig | None = None,
    ) -> None:
        self.config = config or GeometricConfig()
        self.stairs = stairs or StairConfig()
        self.floor_index = floor_index
        self.floor_height = float(floor_height)
        vs = self.config.voxel_size_m
        self.voxels = VoxelHash(vs)
        self.grid = ColumnGrid(block=max(1, round(self.stairs.cell_m / vs)))
        self._k_floor = int(np.floor(self.floor_height / vs))
        self._obst_xyz = _Buffer(3, np.float64)
        self._obst_ij = _Buffer(2, np.int64)
        self._tilt_ijk = _Buffer(3, np.int64)
        self._dirty: FloatArray = np.zeros((0, 3))
        self._version = 0
        self._cached: tuple[int, GeometricLayer] | None = None

    # ---- public ------------------------------------------------------------
    def update(self, obs: Observation) -> None:
        """Back-project all views of `obs` and integrate them."""
        self.integrate(observation_points(obs, self.config, self.stairs))

    def integrate(self, batch: PointBatch) -> None:
        """Add world points; reclassify the columns they changed; record dirty points."""
        self._dirty = np.zeros((0, 3))
        z = batch.points[:, 2]
        lo, hi = self.floor_height - self.config.window_below_m, self.floor_height + self.config.window_above_m
        if len(z) and (z.min() < lo or z.max() > hi):
            batch = batch.select((z >= lo) & (z <= hi))
        if not len(batch):
            return
        upd = self.voxels.insert(batch.points, batch.colors, batch.flags)
        touched, stairs_stale = self._accumulate(upd)
        if not len(touched):
            return
        w = self.grid.shape[1]
        rows, cols = touched // w, touched % w
        box = [int(rows.min()), int(rows.max()), int(cols.min()), int(cols.max())]
        if stairs_stale and self.stairs.enabled:
            box = _union_box(box, self._update_stairs())
        self._reclassify(*box)

    def snapshot(self) -> GeometricLayer:
        """The floor's layer: navigable / obstacle / stair voxel centres and the last dirty points."""
        if self._cached is None or self._cached[0] != self._version:
            self._cached = (self._version, self._build_layer())
        layer = self._cached[1]
        if layer.dirty_points is not self._dirty:
            layer = GeometricLayer(
                layer.voxel_size, layer.floor_index, layer.floor_height,
                layer.nav_points, layer.obstacle_points, layer.stair_points, self._dirty,
            )  # fmt: skip
            self._cached = (self._version, layer)
        return layer

    def classes_at(self, xy: npt.ArrayLike) -> npt.NDArray[np.uint8]:
        """CellClass of the columns containing world points xy (N, 2); UNKNOWN outside the map."""
        ij = np.floor(np.atleast_2d(np.asarray(xy, dtype=np.float64))[:, :2] / self.config.voxel_size_m)
        i, j = ij[:, 0].astype(np.int64), ij[:, 1].astype(np.int64)
        out = np.zeros(len(i), dtype=np.uint8)
        ok = self.grid.inside(i, j)
        out[ok] = self.grid["cls"].ravel()[self.grid.flat(i[ok], j[ok])]
        return out

    @property
    def nbytes(self) -> int:
        """Bytes held by the voxels, columns and obstacle lists."""
        buffers = (self._obst_xyz, self._obst_ij, self._tilt_ijk)
        return self.voxels.nbytes + self.grid.nbytes + sum(b.nbytes for b in buffers)

    # ---- accumulation --------------------------------------------------------
    def _accumulate(self, upd: VoxelUpdate) -> tuple[IntArray, bool]:
        """Fold newly valid voxels and newly gained flags into the column fields."""
        cfg, vs = self.config, self.config.voxel_size_m
        counts = self.voxels.counts[upd.slots]
        flags = self.voxels.flags[upd.slots]
        valid = counts >= cfg.min_hits
        new = valid & (upd.count_before < cfg.min_hits)
        gained = np.where(new, flags, flags & ~upd.flags_before) * valid
        event = new | (gained != 0)
        slots, new, gained = upd.slots[event], new[event], gained[event]
        if not len(slots):
            return np.zeros(0, dtype=np.int64), False
        ijk = unpack_keys(self.voxels.keys[slots])
        self.grid.ensure(ijk[:, 0], ijk[:, 1])
        col = self.grid.flat(ijk[:, 0], ijk[:, 1])
        k_rel = (ijk[:, 2] - self._k_floor).astype(np.int16)
        zc = (ijk[:, 2] + 0.5) * vs - self.floor_height
        g = {name: a.reshape(-1) for name, a in self.grid.arrays.items()}

        up = (gained & UP_FACING) != 0
        floor = up & (zc >= -cfg.floor_band_below_m) & (zc < cfg.obstacle_min_m)
        np.maximum.at(g["floor_top"], col[floor], k_rel[floor])
        obst = new & (zc >= cfg.obstacle_min_m) & (zc <= cfg.obstacle_max_m)
        np.add.at(g["obst_n"], col[obst], 1)
        np.minimum.at(g["obst_lo"], col[obst], k_rel[obst])
        self._obst_xyz.append(self.voxels.centers(slots[obst]))
        self._obst_ij.append(ijk[obst, :2])
        np.maximum.at(g["up_top"], col[up], k_rel[up])
        tilt = ((gained & TILTED) != 0) & (np.abs(zc) >= self.stairs.floor_junction_m)
        np.add.at(g["tilt_n"], col[tilt], 1)
        self._tilt_ijk.append(ijk[tilt])
        np.maximum.at(g["tilt_hi"], col[tilt], k_rel[tilt])
        raised = up & (zc >= cfg.obstacle_min_m)  # a new tread-like surface may validate tilted voxels
        sunk = up & (zc < -cfg.floor_band_below_m)  # ... or extend a flight going down, or its landing
        return col, bool(tilt.any() or raised.any() or sunk.any())

    def _update_stairs(self) -> list[int] | None:
        """Recluster stairs on the coarse grid; bounding box of columns whose stair status changed."""
        g = self.grid
        ijk = self._tilt_ijk.data - np.array([g.i0, g.j0, self._k_floor])
        new = stair_cells(ijk, g["up_top"], g.block, self.config.voxel_size_m, self.stairs, confirmed=g["stair"])
        diff = new != g["stair"]
        if not diff.any():
            return None
        g["stair"][...] = new
        r, c = np.nonzero(diff)
        return [int(r.min()), int(r.max()), int(c.min()), int(c.max())]

    # ---- classification ------------------------------------------------------
    def _reclassify(self, r0: int, r1: int, c0: int, c1: int) -> None:
        """Recompute classes of grid rows r0..r1, cols c0..c1 (inclusive) plus a one-column border."""
        h, w = self.grid.shape
        a0, a1, b0, b1 = max(r0 - 2, 0), min(r1 + 3, h), max(c0 - 2, 0), min(c1 + 3, w)
        cls = self._classify(np.s_[a0:a1, b0:b1])
        w0, w1, v0, v1 = max(r0 - 1, 0), min(r1 + 2, h), max(c0 - 1, 0), min(c1 + 2, w)
        inner = cls[w0 - a0 : w1 - a0, v0 - b0 : v1 - b0]
        old = self.grid["cls"][w0:w1, v0:v1]
        changed = inner != old
        if not changed.any():
            return
        rr, cc = np.nonzero(changed)
        flat = (rr + w0) * w + (cc + v0)
        old[...] = inner
        self._version += 1
        self._dirty = self._column_points(flat)

    def _classify(self, box: tuple[slice, slice]) -> npt.NDArray[np.uint8]:
        g = self.grid
        floor = g["floor_top"][box] != NO_MAX
        obst_n = g["obst_n"][box]
        obst = obst_n > 0
        if self.config.remove_isolated:
            obst &= ~((obst_n == 1) & (_neighbours(obst) == 0))
        nav = floor & ~obst
        if self.config.remove_isolated:
            nav &= _neighbours(nav) > 0
        up_top = g["up_top"][box]
        stair = g["stair"][box] & ((up_top != NO_MAX) | (g["tilt_n"][box] > 0))
        # a step's obstacle voxels (its riser) lie within a riser of its tread; a wall's reach far lower
        riser = round(self.stairs.max_riser_m / self.config.voxel_size_m)
        step_like = (up_top != NO_MAX) & (g["obst_lo"][box].astype(np.int32) >= up_top.astype(np.int32) - riser)
        stair &= ~obst | step_like
        out = np.zeros(floor.shape, dtype=np.uint8)
        out[nav] = CellClass.NAVIGABLE
        out[obst] = CellClass.OBSTACLE
        out[stair] = CellClass.STAIR
        return out

    # ---- snapshots -----------------------------------------------------------
    def _column_points(self, flat: IntArray) -> FloatArray:
        """One representative point per column: its surface (nav / stair), lowest obstacle, or the floor."""
        vs = self.config.voxel_size_m
        g = {name: a.reshape(-1) for name, a in self.grid.arrays.items()}
        cls = g["cls"][flat]
        k = np.full(len(flat), 0, dtype=np.int64)
        nav = cls == CellClass.NAVIGABLE
        k[nav] = g["floor_top"][flat[nav]]
        ob = cls == CellClass.OBSTACLE
        k[ob] = g["obst_lo"][flat[ob]]
        st = cls == CellClass.STAIR
        up = g["up_top"][flat[st]].astype(np.int64)
        k[st] = np.where(up != NO_MAX, up, g["tilt_hi"][flat[st]])
        z = (k + self._k_floor + 0.5) * vs
        z[cls == CellClass.UNKNOWN] = self.floor_height
        return np.column_stack([self.grid.centers_xy(flat, vs), z])

    def _build_layer(self) -> GeometricLayer:
        cls = self.grid["cls"].reshape(-1)
        nav_flat = np.flatnonzero((cls == CellClass.NAVIGABLE) | (cls == CellClass.STAIR))
        nav = self._column_points(nav_flat)
        stair = nav[cls[nav_flat] == CellClass.STAIR]
        ij = self._obst_ij.data
        keep = np.zeros(len(ij), dtype=bool)
        inside = self.grid.inside(ij[:, 0], ij[:, 1])
        keep[inside] = cls[self.grid.flat(ij[inside, 0], ij[inside, 1])] == CellClass.OBSTACLE
        obstacles = self._obst_xyz.data[keep]
        vs = self.config.voxel_size_m
        return GeometricLayer(vs, self.floor_index, self.floor_height, nav, obstacles, stair, self._dirty)


def _neighbours(mask: npt.NDArray[np.bool_]) -> npt.NDArray[np.uint8]:
    """Number of set cells among the 8 neighbours of each cell (outside counts as unset)."""
    return np.asarray(ndimage.convolve(mask.astype(np.uint8), _RING, mode="constant", cval=0))


def _union_box(box: list[int], other: list[int] | None) -> list[int]:
    if other is None:
        return box
    return [min(box[0], other[0]), max(box[1], other[1]), min(box[2], other[2]), max(box[3], other[3])]
