"""Frontier scores of waypoints from the geometric layer (world frame, metres).

A frontier cell is a known navigable cell of a coarse 2D grid with an unknown 4-neighbour
(neither navigable nor obstacle): walking there reveals new space. Walls never make
frontiers, since the cells next to them are known obstacles.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from hsgm.mapping.layers import GeometricLayer
from hsgm.types import FloatArray

MAX_POINTS = 30000  # points per class read (a strided subset: a 0.25 m cell holds ~25 floor voxels of 5 cm)


def _cells(points: FloatArray, cell_m: float) -> npt.NDArray[np.int64]:
    """(N', 2) integer cells of the xy of (a strided subset of at most ~MAX_POINTS of) (N, 3) points."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    xy = pts[:: max(1, len(pts) // MAX_POINTS), :2]
    return np.floor(xy / cell_m).astype(np.int64)


def frontier_cells(layer: GeometricLayer, cell_m: float = 0.25) -> FloatArray:
    """(F, 2) xy centres (m) of the frontier cells of `layer` on a `cell_m` grid."""
    nav = _cells(layer.nav_points, cell_m)
    if len(nav) == 0:
        return np.zeros((0, 2))
    obs = _cells(layer.obstacle_points, cell_m)
    lo = nav.min(axis=0) - 1
    shape = tuple(nav.max(axis=0) - lo + 2)
    nav_g = np.zeros(shape, dtype=bool)
    nav_g[nav[:, 0] - lo[0], nav[:, 1] - lo[1]] = True
    known = nav_g.copy()
    o = obs - lo
    inside = np.all((o >= 0) & (o < np.array(shape)), axis=1)
    known[o[inside, 0], o[inside, 1]] = True
    unknown_next = np.zeros(shape, dtype=bool)  # the grid's border stays known-free of nav cells
    unknown_next[1:-1, 1:-1] = ~(known[2:, 1:-1] & known[:-2, 1:-1] & known[1:-1, 2:] & known[1:-1, :-2])
    front = np.argwhere(nav_g & unknown_next) + lo
    return np.asarray((front + 0.5) * cell_m, dtype=np.float64)


def frontier_scores(frontier: FloatArray, positions: FloatArray, radius_m: float = 2.5, full: int = 8) -> FloatArray:
    """(K,) in [0, 1]: frontier cells within `radius_m` of each position, saturating at `full`."""
    pos = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    if len(frontier) == 0 or len(pos) == 0:
        return np.zeros(len(pos))
    d = np.linalg.norm(pos[:, None, :2] - np.asarray(frontier)[None, :, :2], axis=2)
    return np.asarray(np.minimum((d <= radius_m).sum(axis=1) / float(full), 1.0))
