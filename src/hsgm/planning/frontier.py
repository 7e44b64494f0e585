"""Frontier scores of waypoints from the geometric layer (world frame, metres).

A frontier cell is a known navigable cell of a coarse 2D grid with an unknown 4-neighbour
(neither navigable nor obstacle): walking there reveals new space. Walls never make
frontiers, since the cells next to them are known obstacles. The walking distance to the
nearest frontier (over navigable cells, so never through a wall) ranks where to explore.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np
import numpy.typing as npt
from scipy import ndimage
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra
from scipy.spatial import cKDTree

from hsgm.mapping.layers import GeometricLayer
from hsgm.types import FloatArray

FEET_M = 0.2  # the floor under the agent's body may be unmapped (it is out of its views)
MAX_POINTS = 10000  # points per class read (a strided subset: a 0.25 m cell holds ~25 floor voxels of 5 cm)


def _cells(points: FloatArray, cell_m: float) -> npt.NDArray[np.int64]:
    """(N', 2) integer cells of the xy of (a strided subset of at most ~MAX_POINTS of) (N, 3) points."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    xy = pts[:: max(1, len(pts) // MAX_POINTS), :2]
    return np.floor(xy / cell_m).astype(np.int64)


@dataclass(frozen=True)
class FrontierMap:
    """A coarse 2D grid of one floor: navigable cells, frontier cells, and (`distance`) each
    navigable cell's walking distance (m, over navigable cells) to the nearest frontier cell."""

    origin: npt.NDArray[np.int64]  # (2,) cell index of grid entry [0, 0]
    cell_m: float
    navigable: npt.NDArray[np.bool_]  # (W, H)
    frontier: npt.NDArray[np.bool_]  # (W, H)

    @cached_property
    def distance(self) -> FloatArray:
        """(W, H) walk (m) to the nearest frontier cell, inf where not navigable or cut off from
        every frontier; computed on first use (only exploring needs it)."""
        return _walking_distance(self.navigable, self.frontier, self.cell_m)

    @property
    def cells(self) -> FloatArray:
        """(F, 2) xy centres (m) of the frontier cells."""
        return np.asarray((np.argwhere(self.frontier) + self.origin + 0.5) * self.cell_m, dtype=np.float64)

    def distances(self, positions: FloatArray) -> FloatArray:
        """(K,) walking distance (m) from each position's cell to the nearest frontier (inf: none)."""
        return self.lookup(self.distance, positions)

    def lookup(self, field: FloatArray, positions: FloatArray) -> FloatArray:
        """(K,) values of a (W, H) grid field at the cells of (K, 3) positions (inf outside)."""
        pos = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
        ij = np.floor(pos[:, :2] / self.cell_m).astype(np.int64) - self.origin
        inside = np.all((ij >= 0) & (ij < np.array(field.shape)), axis=1)
        out = np.full(len(pos), np.inf)
        out[inside] = field[ij[inside, 0], ij[inside, 1]]
        return out

    def walk_to_box(
        self, center: FloatArray, extent: FloatArray, reach_m: float, in_sight: bool = False
    ) -> FloatArray | None:
        """(W, H) walking distance (m) to the navigable cells within `reach_m` of an axis-aligned
        box (xy of `center`, `extent`); with `in_sight`, only to those that see the box (`sees_box`):
        not the ones behind the wall it stands against. None when no such cell is known."""
        ij = np.argwhere(self.navigable)
        xy = (ij + self.origin + 0.5) * self.cell_m
        gap = np.maximum(np.abs(xy - np.asarray(center)[:2]) - 0.5 * np.asarray(extent)[:2], 0.0)
        close = np.linalg.norm(gap, axis=1) <= reach_m
        if in_sight:
            close[close] = self.sees_box(xy[close], center, extent)
        return self._walk_to_cells(ij, close)

    def sees_box(
        self, points: FloatArray, center: FloatArray, extent: FloatArray, feet_m: float = 0.0, samples: int = 10
    ) -> npt.NDArray[np.bool_]:
        """(N,) whether a straight line from each (N, 2+) point to the box (xy of `center`,
        `extent`: to its nearest point, its centre or a face's middle) runs over navigable
        cells only, but for its first `feet_m` (`FEET_M` from the agent: the floor under it may
        be unmapped) and inside (or half a cell from) the box: a wall in between blocks all."""
        pts = np.atleast_2d(np.asarray(points, dtype=np.float64))[:, :2]
        half = 0.5 * np.asarray(extent, dtype=np.float64)[:2]
        c = np.asarray(center, dtype=np.float64)[:2]
        faces = c + half * np.array([[0, 0], [1, 0], [-1, 0], [0, 1], [0, -1]], dtype=np.float64)
        targets = np.concatenate([np.clip(pts, c - half, c + half)[:, None, :], np.broadcast_to(faces, (len(pts), 5, 2))], axis=1)
        t = np.linspace(0.0, 1.0, samples)[None, None, :, None]
        line = pts[:, None, None, :] + t * (targets - pts[:, None, :])[:, :, None, :]  # (N, T, S, 2)
        gap = np.linalg.norm(np.maximum(np.abs(line - c) - half, 0.0), axis=-1)
        ij = np.floor(line / self.cell_m).astype(np.int64) - self.origin
        inside = np.all((ij >= 0) & (ij < np.array(self.navigable.shape)), axis=-1)
        nav = np.zeros(inside.shape, dtype=bool)
        nav[inside] = self.navigable[ij[inside][:, 0], ij[inside][:, 1]]
        feet = t[..., 0] * np.linalg.norm(targets - pts[:, None, :], axis=-1)[:, :, None] <= feet_m
        clear = np.all(nav | (gap <= 0.5 * self.cell_m) | feet, axis=2)
        return np.asarray(clear.any(axis=1))

    def stand_point(
        self, center: FloatArray, extent: FloatArray, ring_m: float, cover_m: float, near_m: float
    ) -> FloatArray | None:
        """(2,) xy (m) of the cell to stop at beside a box (xy of `center`, `extent`) when the goal
        lies anywhere in its ring: the known navigable cells within `ring_m` of it that see it.

        Among the ring's cells within `near_m` of the box, the one from which the most ring
        cells lie within `cover_m` of walking (8-connected, over the known floor): the foot of a
        bed against a wall, not one of its sides, whose far side is a long walk round. Ties go
        to the cell nearest the box. None when the ring has no cell.
        """
        c, half = np.asarray(center, dtype=np.float64)[:2], 0.5 * np.asarray(extent, dtype=np.float64)[:2]
        # a walk of at most cover_m from a cell within near_m of the box to one within ring_m of
        # it never strays farther than half their sum from the box: the crop holds every such walk
        reach = 0.5 * (near_m + ring_m + cover_m) + self.cell_m
        lo = np.floor((c - half - reach) / self.cell_m).astype(np.int64) - self.origin
        hi = np.floor((c + half + reach) / self.cell_m).astype(np.int64) - self.origin + 1
        lo, hi = np.maximum(lo, 0), np.minimum(hi, np.array(self.navigable.shape))
        if np.any(hi <= lo):
            return None
        nav = self.navigable[lo[0] : hi[0], lo[1] : hi[1]]
        ij = np.argwhere(nav)
        xy = (ij + lo + self.origin + 0.5) * self.cell_m
        gap = np.linalg.norm(np.maximum(np.abs(xy - c) - half, 0.0), axis=1)
        ring = gap <= ring_m
        ring[ring] = self.sees_box(xy[ring], center, extent)
        cand = np.flatnonzero(ring & (gap <= near_m))
        if len(cand) == 0:
            return None
        graph, index = walking_graph(nav, self.cell_m, diagonal=True)
        walk = dijkstra(graph, directed=False, indices=index[ij[cand, 0], ij[cand, 1]], limit=cover_m)
        covered = (walk[:, index[ij[ring, 0], ij[ring, 1]]] <= cover_m).sum(axis=1)
        best = cand[np.lexsort((gap[cand], -covered))[0]]
        return np.asarray(xy[best], dtype=np.float64)

    def walk_to_points(self, points: FloatArray) -> FloatArray | None:
        """(W, H) walking distance (m) to the navigable cells holding any of (N, 3) points (their
        xy); None when none of them lies on a known navigable cell."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        ij = np.floor(pts[:, :2] / self.cell_m).astype(np.int64) - self.origin
        inside = np.all((ij >= 0) & (ij < np.array(self.navigable.shape)), axis=1)
        ij = ij[inside]
        return self._walk_to_cells(ij, self.navigable[ij[:, 0], ij[:, 1]])

    def _walk_to_cells(self, ij: npt.NDArray[np.int64], chosen: npt.NDArray[np.bool_]) -> FloatArray | None:
        """The walking-distance field to the grid cells `ij[chosen]`; None when none is chosen."""
        if not np.any(chosen):
            return None
        sources = np.zeros_like(self.navigable)
        sources[ij[chosen, 0], ij[chosen, 1]] = True
        return _walking_distance(self.navigable, sources, self.cell_m)


def frontier_map(layer: GeometricLayer, cell_m: float = 0.25) -> FrontierMap | None:
    """The frontier grid of `layer` on a `cell_m` grid; None when nothing is navigable yet.

    One-cell holes in the (strided) navigable set are closed, never across obstacle cells.
    """
    nav = _cells(layer.nav_points, cell_m)
    if len(nav) == 0:
        return None
    obs = _cells(layer.obstacle_points, cell_m)
    lo = nav.min(axis=0) - 1
    shape = tuple(nav.max(axis=0) - lo + 2)
    nav_g = np.zeros(shape, dtype=bool)
    nav_g[nav[:, 0] - lo[0], nav[:, 1] - lo[1]] = True
    obs_g = np.zeros(shape, dtype=bool)
    o = obs - lo
    inside = np.all((o >= 0) & (o < np.array(shape)), axis=1)
    obs_g[o[inside, 0], o[inside, 1]] = True
    nav_g = ndimage.binary_closing(nav_g, border_value=0) & ~obs_g
    known = nav_g | obs_g
    unknown_next = np.zeros(shape, dtype=bool)  # the grid's border stays known-free of nav cells
    unknown_next[1:-1, 1:-1] = ~(known[2:, 1:-1] & known[:-2, 1:-1] & known[1:-1, 2:] & known[1:-1, :-2])
    front = nav_g & unknown_next
    return FrontierMap(lo, cell_m, nav_g, front)


def walking_graph(
    nav: npt.NDArray[np.bool_], cell_m: float, diagonal: bool = False
) -> tuple[csr_matrix, npt.NDArray[np.int64]]:
    """The 4-connected graph of the `nav` cells (edges `cell_m` long; with `diagonal`, also the
    diagonals, `cell_m` * sqrt 2, between cells whose two shared neighbours are navigable too)
    and each cell's node index (W, H; -1 where not navigable)."""
    index = np.full(nav.shape, -1, dtype=np.int64)
    n = int(nav.sum())
    index[nav] = np.arange(n)
    rows, cols, lengths = [], [], []
    pairs: list[tuple[npt.NDArray[np.int64], npt.NDArray[np.int64], npt.NDArray[np.bool_] | None]] = [
        (index[:-1, :], index[1:, :], None),
        (index[:, :-1], index[:, 1:], None),
    ]
    if diagonal:  # (i, j)-(i+1, j+1) needs (i, j+1) and (i+1, j) open; (i, j+1)-(i+1, j) needs (i, j) and (i+1, j+1)
        down_open = nav[:-1, 1:] & nav[1:, :-1]
        up_open = nav[:-1, :-1] & nav[1:, 1:]
        pairs += [(index[:-1, :-1], index[1:, 1:], down_open), (index[:-1, 1:], index[1:, :-1], up_open)]
    for a, b, open_corner in pairs:
        both = (a >= 0) & (b >= 0)
        if open_corner is not None:
            both &= open_corner
        rows.append(a[both])
        cols.append(b[both])
        lengths.append(np.full(int(both.sum()), cell_m * (1.0 if open_corner is None else np.sqrt(2.0))))
    r, c = np.concatenate(rows), np.concatenate(cols)
    return csr_matrix((np.concatenate(lengths), (r, c)), shape=(n, n)), index


def _walking_distance(nav: npt.NDArray[np.bool_], sources: npt.NDArray[np.bool_], cell_m: float) -> FloatArray:
    """(W, H) shortest 4-connected path length (m) over `nav` cells to the nearest `sources` cell."""
    graph, index = walking_graph(nav, cell_m)
    out = np.full(nav.shape, np.inf)
    src = index[sources & nav]
    if graph.shape[0] == 0 or len(src) == 0:
        return out
    out[nav] = dijkstra(graph, directed=False, indices=src, min_only=True)
    return out


def without_visited(fm: FrontierMap, trajectory: FloatArray, radius_m: float = 1.0) -> FrontierMap:
    """`fm` less the frontier cells within `radius_m` (xy) of the walked path (N, 3): a frontier
    the agent stood next to and still could not see stays unknown, and would draw it back."""
    traj = np.asarray(trajectory, dtype=np.float64).reshape(-1, 3)[:, :2]
    cells = np.argwhere(fm.frontier)
    if len(traj) == 0 or len(cells) == 0:
        return fm
    xy = (cells + fm.origin + 0.5) * fm.cell_m
    seen = cKDTree(traj).query(xy, k=1, distance_upper_bound=radius_m)[0] <= radius_m
    frontier = fm.frontier.copy()
    frontier[cells[seen, 0], cells[seen, 1]] = False
    return replace(fm, frontier=frontier)


def frontier_cells(layer: GeometricLayer, cell_m: float = 0.25) -> FloatArray:
    """(F, 2) xy centres (m) of the frontier cells of `layer` on a `cell_m` grid."""
    fm = frontier_map(layer, cell_m)
    return np.zeros((0, 2)) if fm is None else fm.cells


def frontier_scores(frontier: FloatArray, positions: FloatArray, radius_m: float = 2.5, full: int = 8) -> FloatArray:
    """(K,) in [0, 1]: frontier cells within `radius_m` of each position, saturating at `full`."""
    pos = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    if len(frontier) == 0 or len(pos) == 0:
        return np.zeros(len(pos))
    d = np.linalg.norm(pos[:, None, :2] - np.asarray(frontier)[None, :, :2], axis=2)
    return np.asarray(np.minimum((d <= radius_m).sum(axis=1) / float(full), 1.0))
