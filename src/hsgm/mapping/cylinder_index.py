"""Exact vertical-cylinder queries against voxel-centre point sets (world z-up, m).

The decision map asks two questions many thousand times per step: "is any point
inside this upright cylinder?" (agent footprint, edge clearance, floor support) and
"how far is the nearest point in this height band?". `CylinderIndex` answers both
exactly for points that are voxel centres of one grid (what `GeometricLayer` holds):
points are grouped in vertical columns, a dense xy raster with a distance transform
settles most queries at once (clearly far from every column / own column inside the
band), and the rest go through a KD-tree over the column centres plus a sorted
per-column height list.

Also here, shared by the waypoint graph and the local waypoints: `FloorIndex` (the
three indexes of one layer), `crop_layer`, the edge test `segments_clear`, and the
voxel-downsampling helpers `cell_keys` / `cell_representatives`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

from hsgm.mapping.decision_config import GraphConfig
from hsgm.mapping.layers import GeometricLayer
from hsgm.types import FloatArray

_PAD_M = 16.0  # height padding between columns in the sorted height key (m)
_MAX_RASTER_CELLS = 64_000_000  # beyond this the raster shortcut is skipped
_RASTER_MIN_QUERIES = 2_000  # smaller batches go straight to the KD-tree
_XY_BITS, _Z_BITS = 20, 14  # bits of a cell key per horizontal / vertical cell index


class CylinderIndex:
    """Voxel-centre points grouped in vertical columns, for cylinder and band queries."""

    def __init__(self, points: FloatArray, voxel_size: float) -> None:
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        self.voxel_size = float(voxel_size)
        self.n_points = len(pts)
        if self.n_points == 0:
            return
        v = self.voxel_size
        self._phase = pts[0, :2] / v - np.floor(pts[0, :2] / v)
        ij = np.rint(pts[:, :2] / v - self._phase).astype(np.int64)
        self._lo = ij.min(axis=0)
        self._shape = ij.max(axis=0) - self._lo + 1
        flat = (ij[:, 0] - self._lo[0]) * self._shape[1] + (ij[:, 1] - self._lo[1])
        z = pts[:, 2]
        self._z0 = float(z.min())
        self._span = float(z.max()) - self._z0 + 2.0 * _PAD_M
        key = flat * self._span + (z - self._z0 + _PAD_M)  # column-major, then height
        order = np.argsort(key)
        self._zkey = key[order]
        flat_sorted, z_sorted = flat[order], z[order]
        start = np.flatnonzero(np.diff(flat_sorted, prepend=-1))
        end = np.append(start[1:], len(order)) - 1
        cells = flat_sorted[start]
        self._col_xy = pts[order[start], :2]
        self._col_zmin, self._col_zmax = z_sorted[start], z_sorted[end]
        self._col_flat = cells
        self._tree: cKDTree | None = None
        self._raster: np.ndarray | None = None
        self._dist: FloatArray | None = None

    def _column_raster(self) -> np.ndarray | None:
        """Column id per xy cell of the grid (-1: none), built on first use; None if too large."""
        n_cells = int(self._shape[0]) * int(self._shape[1])
        if self._raster is None and n_cells <= _MAX_RASTER_CELLS:
            raster = np.full(n_cells, -1, dtype=np.int64)
            raster[self._col_flat] = np.arange(len(self._col_flat))
            self._raster = raster.reshape(int(self._shape[0]), int(self._shape[1]))
        return self._raster

    def _column_tree(self) -> cKDTree:
        if self._tree is None:
            self._tree = cKDTree(self._col_xy)
        return self._tree

    def _distance_raster(self, raster: np.ndarray) -> FloatArray:
        """Distance (m) from each raster cell centre to the nearest column centre."""
        if self._dist is None:
            self._dist = ndimage.distance_transform_edt(raster < 0) * self.voxel_size
        return self._dist

    def _cells_of(self, xy: FloatArray) -> tuple[np.ndarray, np.ndarray]:
        """Raster cell of each query (nearest column-grid centre) and whether it is inside."""
        ij = np.rint(xy / self.voxel_size - self._phase).astype(np.int64) - self._lo
        inside = np.all((ij >= 0) & (ij < self._shape), axis=1)
        return ij, inside

    def any_in_cylinders(self, centers: FloatArray, radius: float, z_below: float, z_above: float) -> np.ndarray:
        """Per centre: is a point within `radius` in xy and in [z - z_below, z + z_above]?

        The cylinder is closed (boundary points count). Returns a bool array (M,).
        """
        c = np.asarray(centers, dtype=np.float64).reshape(-1, 3)
        out = np.zeros(len(c), dtype=bool)
        if self.n_points == 0 or len(c) == 0:
            return out
        todo = np.ones(len(c), dtype=bool)
        raster = self._column_raster() if len(c) >= _RASTER_MIN_QUERIES else None
        if raster is not None:
            self._settle_by_raster(raster, c, radius, z_below, z_above, out, todo)
        idx = np.flatnonzero(todo)
        if len(idx):
            out[idx] = self._exact_any(c[idx], radius, z_below, z_above)
        return out

    def _settle_by_raster(
        self,
        raster: np.ndarray,
        c: FloatArray,
        radius: float,
        z_below: float,
        z_above: float,
        out: np.ndarray,
        todo: np.ndarray,
    ) -> None:
        """Decide the easy queries in place: far from every column, or own column in band."""
        ij, inside = self._cells_of(c[:, :2])
        half_diag = self.voxel_size * np.sqrt(0.5) + 1e-9
        bmin, bmax = self._col_xy.min(axis=0), self._col_xy.max(axis=0)
        outside_gap = np.maximum(np.maximum(bmin - c[:, :2], c[:, :2] - bmax), 0.0)
        dist = np.linalg.norm(outside_gap, axis=1) + half_diag  # lower bound + slack, outside
        ins = np.flatnonzero(inside)
        dist[ins] = self._distance_raster(raster)[ij[ins, 0], ij[ins, 1]]
        todo[dist > radius + half_diag] = False
        col = np.full(len(c), -1, dtype=np.int64)
        col[ins] = raster[ij[ins, 0], ij[ins, 1]]
        has = np.flatnonzero(col >= 0)
        if len(has) == 0:
            return
        k = col[has]
        lo, hi = c[has, 2] - z_below, c[has, 2] + z_above
        in_band = ((self._col_zmin[k] >= lo) & (self._col_zmin[k] <= hi)) | (
            (self._col_zmax[k] >= lo) & (self._col_zmax[k] <= hi)
        )
        near = np.linalg.norm(self._col_xy[k] - c[has, :2], axis=1) <= radius
        hit = has[in_band & near]
        out[hit] = True
        todo[hit] = False

    def _pairs(self, centers: FloatArray, radius: float) -> tuple[np.ndarray, np.ndarray, FloatArray]:
        """(query index, column index, xy distance) of every column within `radius`."""
        qtree = cKDTree(centers[:, :2])
        m = qtree.sparse_distance_matrix(self._column_tree(), radius, output_type="ndarray")
        return m["i"], m["j"], m["v"]

    def _in_band(self, cols: np.ndarray, z: FloatArray, z_below: float, z_above: float) -> np.ndarray:
        """Does column `cols[k]` hold a point with height in [z[k] - z_below, z[k] + z_above]?"""
        top = self._span - 1e-9
        base = self._col_flat[cols] * self._span
        lo = np.clip(z - z_below - self._z0 + _PAD_M, 0.0, top) + base
        hi = np.clip(z + z_above - self._z0 + _PAD_M, 0.0, top) + base
        n = np.searchsorted(self._zkey, hi, side="right") - np.searchsorted(self._zkey, lo, side="left")
        return n > 0

    def _exact_any(self, c: FloatArray, radius: float, z_below: float, z_above: float) -> np.ndarray:
        qi, cj, _ = self._pairs(c, radius)
        out = np.zeros(len(c), dtype=bool)
        hit = self._in_band(cj, c[qi, 2], z_below, z_above)
        out[qi[hit]] = True
        return out

    def nearest_in_band(self, centers: FloatArray, max_radius: float, z_below: float, z_above: float) -> FloatArray:
        """Per centre: xy distance (m) to the nearest point in the height band, inf if none
        within `max_radius`."""
        c = np.asarray(centers, dtype=np.float64).reshape(-1, 3)
        out = np.full(len(c), np.inf)
        if self.n_points == 0 or len(c) == 0:
            return out
        qi, cj, d = self._pairs(c, max_radius)
        hit = self._in_band(cj, c[qi, 2], z_below, z_above)
        np.minimum.at(out, qi[hit], d[hit])
        return out


@dataclass(frozen=True)
class FloorIndex:
    """Cylinder indexes over one floor's layer, rebuilt once per update."""

    layer: GeometricLayer
    nav: CylinderIndex
    obstacles: CylinderIndex
    stairs: CylinderIndex

    @staticmethod
    def build(layer: GeometricLayer) -> FloorIndex:
        v = layer.voxel_size
        return FloorIndex(
            layer,
            CylinderIndex(layer.nav_points, v),
            CylinderIndex(layer.obstacle_points, v),
            CylinderIndex(layer.stair_points, v),
        )


def crop_layer(layer: GeometricLayer, centers_xy: FloatArray, radius: float, nav: bool = True) -> GeometricLayer:
    """`layer` keeping (at least) every point within `radius` (xy) of some centre.

    With `nav=False` the navigable points are dropped (for obstacle-only queries).
    """
    cell = max(radius / 2.0, layer.voxel_size)
    k = int(np.ceil(radius / cell))
    lo = centers_xy.min(axis=0) - (k + 1) * cell
    ij = np.floor((centers_xy - lo) / cell).astype(np.int64)
    shape = ij.max(axis=0) + k + 2
    marks = np.zeros(shape + 2, dtype=bool)  # one False cell of border on each side
    marks[ij[:, 0] + 1, ij[:, 1] + 1] = True
    marks = ndimage.binary_dilation(marks, np.ones((2 * k + 1, 2 * k + 1), dtype=bool))
    marks[0, :] = marks[-1, :] = marks[:, 0] = marks[:, -1] = False

    def keep(points: FloatArray) -> FloatArray:
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        ix = np.clip((pts[:, 0] - lo[0]) / cell + 1.0, 0.0, shape[0] + 1).astype(np.int64)
        iy = np.clip((pts[:, 1] - lo[1]) / cell + 1.0, 0.0, shape[1] + 1).astype(np.int64)
        return pts[marks[ix, iy]]

    return replace(
        layer,
        nav_points=keep(layer.nav_points) if nav else np.zeros((0, 3)),
        obstacle_points=keep(layer.obstacle_points),
        stair_points=keep(layer.stair_points),
    )


def segments_clear(
    p: FloatArray, q: FloatArray, index: FloorIndex | Sequence[FloorIndex], cfg: GraphConfig
) -> np.ndarray:
    """Edge test of each segment p[k] -> q[k]; bool (E,).

    Every interior sample (every `edge_sample_m`) needs a navigable voxel within
    `support_radius_m` (xy) and `support_dz_m` (height) in some index, and no obstacle
    voxel within `edge_clearance_m` (xy) in [z - cylinder_below_m, z + agent_height_m]
    in any index (see `cylinders_blocked` for the stairs).
    """
    indexes = [index] if isinstance(index, FloorIndex) else list(index)
    n_edges = len(p)
    d = q - p
    n = np.maximum(np.ceil(np.linalg.norm(d, axis=1) / cfg.edge_sample_m).astype(np.int64) - 1, 0)
    total = int(n.sum())
    if total == 0:
        return np.ones(n_edges, dtype=bool)
    eid = np.repeat(np.arange(n_edges), n)
    rank = np.arange(total) - np.repeat(np.cumsum(n) - n, n)
    t = (rank + 1) / (n[eid] + 1)
    s = p[eid] + t[:, None] * d[eid]
    supported = np.zeros(total, dtype=bool)
    for ix in indexes:
        todo = np.flatnonzero(~supported)
        supported[todo] = ix.nav.any_in_cylinders(s[todo], cfg.support_radius_m, cfg.support_dz_m, cfg.support_dz_m)
    rest = np.flatnonzero(supported)
    blocked = cylinders_blocked(indexes, s[rest], cfg.edge_clearance_m, cfg)
    bad = ~supported
    bad[rest[blocked]] = True
    return np.bincount(eid[bad], minlength=n_edges) == 0


def cylinders_blocked(
    index: FloorIndex | Sequence[FloorIndex], centers: FloatArray, radius: float, cfg: GraphConfig
) -> np.ndarray:
    """Does an obstacle voxel of any index lie in the agent cylinder at each centre (M, 3)? bool (M,).

    The cylinder spans `radius` (xy) and [z - cylinder_below_m, z + agent_height_m]. With
    `stair_exempt` (paper isValid), a cylinder touching stair voxels ignores the obstacle
    voxels less than `stair_step_m` above its centre -- the flight's own steps, wherever the
    detector missed them -- but walls, railings and the edge of the floor above still block it.
    """
    indexes = [index] if isinstance(index, FloorIndex) else list(index)
    c = np.asarray(centers, dtype=np.float64).reshape(-1, 3)
    below, h = cfg.cylinder_below_m, cfg.agent_height_m
    blocked = np.zeros(len(c), dtype=bool)
    for ix in indexes:
        todo = np.flatnonzero(~blocked)
        blocked[todo] = ix.obstacles.any_in_cylinders(c[todo], radius, below, h)
    if not cfg.stair_exempt or not blocked.any():
        return blocked
    b = np.flatnonzero(blocked)
    on_stairs = np.zeros(len(b), dtype=bool)
    for ix in indexes:
        if ix.stairs.n_points:
            todo = np.flatnonzero(~on_stairs)
            on_stairs[todo] = ix.stairs.any_in_cylinders(c[b[todo]], radius, below, h)
    b = b[on_stairs]
    high = np.zeros(len(b), dtype=bool)
    for ix in indexes:
        todo = np.flatnonzero(~high)
        high[todo] = ix.obstacles.any_in_cylinders(c[b[todo]], radius, -cfg.stair_step_m, h)
    blocked[b] = high
    return blocked


def cell_keys(points: FloatArray, cell_m: float, floor_index: int) -> np.ndarray:
    """Int64 key of the (floor, ix, iy, iz) cell of each point (cubic cells of `cell_m`)."""
    ijk = np.floor(np.asarray(points, dtype=np.float64).reshape(-1, 3) / cell_m).astype(np.int64)
    xy_off, z_off = 1 << (_XY_BITS - 1), 1 << (_Z_BITS - 1)
    key: np.ndarray = np.full(len(ijk), floor_index + 128, dtype=np.int64)
    key = (key << _Z_BITS) | (ijk[:, 2] + z_off)
    key = (key << _XY_BITS) | (ijk[:, 0] + xy_off)
    return (key << _XY_BITS) | (ijk[:, 1] + xy_off)


def cell_representatives(points: FloatArray, keys: np.ndarray, min_count: int) -> tuple[np.ndarray, FloatArray]:
    """Per cell with >= min_count points: the point nearest (xy) to the cell's xy centroid.

    Ties are broken by coordinates, so the result does not depend on point order.
    Returns (cell keys sorted, representative points (K, 3)).
    """
    if len(points) == 0:
        return np.zeros(0, dtype=np.int64), np.zeros((0, 3))
    order = np.argsort(keys, kind="stable")
    k, p = keys[order], points[order]
    start = np.flatnonzero(np.diff(k, prepend=k[0] - 1))
    counts = np.diff(np.append(start, len(k)))
    cells = k[start]
    centroid = np.add.reduceat(p[:, :2], start, axis=0) / counts[:, None]
    group = np.repeat(np.arange(len(cells)), counts)
    d2 = np.sum((p[:, :2] - centroid[group]) ** 2, axis=1)
    best_d2 = np.minimum.reduceat(d2, start)
    tied = np.flatnonzero(d2 == best_d2[group])  # the nearest points, ties included
    t = tied[np.lexsort((p[tied, 2], p[tied, 1], p[tied, 0], group[tied]))]
    first = t[np.flatnonzero(np.diff(group[t], prepend=-1))]  # smallest coordinates per cell
    keep = counts >= min_count
    return cells[keep], p[first][keep]


def pairs_between(q_pos: FloatArray, q_ids: np.ndarray, tree: cKDTree, ids: np.ndarray, radius: float) -> np.ndarray:
    """(q id, node id) pairs within `radius` (3D) of each query node."""
    if len(q_ids) == 0:
        return np.zeros((0, 2), dtype=np.int64)
    m = cKDTree(q_pos).sparse_distance_matrix(tree, radius, output_type="ndarray")
    return np.stack([q_ids[m["i"]], ids[m["j"]]], axis=1)
