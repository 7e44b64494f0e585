"""Synthetic geometric layers for the decision-map tests (world z-up, m, 5 cm voxels).

Points are voxel centres ((i + 0.5) * v), as a geometric map produces them.
"""

from __future__ import annotations

import itertools

import numpy as np

from hsgm.mapping.columns import NO_MAX
from hsgm.mapping.layers import GeometricLayer
from hsgm.types import FloatArray

V = 0.05  # voxel size (m)


def centres(lo: float, hi: float, v: float = V) -> FloatArray:
    """Voxel centres covering [lo, hi) on a grid of pitch v anchored at 0."""
    i0, i1 = int(np.floor(lo / v + 1e-9)), int(np.ceil(hi / v - 1e-9))
    return np.asarray((np.arange(i0, i1) + 0.5) * v, dtype=np.float64)


def slab(x: tuple[float, float], y: tuple[float, float], z: tuple[float, float]) -> FloatArray:
    """All voxel centres of an axis-aligned box [x0, x1) x [y0, y1) x [z0, z1)."""
    gx, gy, gz = np.meshgrid(centres(*x), centres(*y), centres(*z), indexing="ij")
    return np.stack([gx.ravel(), gy.ravel(), gz.ravel()], axis=1)


def floor_patch(x: tuple[float, float], y: tuple[float, float], z: float = 0.0) -> FloatArray:
    """Navigable surface voxels of a flat floor at height z (one voxel layer)."""
    return slab(x, y, (z, z + V))


def wall(x: tuple[float, float], y: tuple[float, float]) -> FloatArray:
    """Obstacle voxels of a wall (the map's obstacle band, 0.2-1.8 m)."""
    return slab(x, y, (0.2, 1.8))


def without(points: FloatArray, x: tuple[float, float], y: tuple[float, float]) -> FloatArray:
    """`points` minus those whose xy lies in the box."""
    inside = (points[:, 0] >= x[0]) & (points[:, 0] < x[1])
    inside &= (points[:, 1] >= y[0]) & (points[:, 1] < y[1])
    return points[~inside]


def door_room() -> GeometricLayer:
    """A 6 x 4 m floor cut by a wall at x in [3.0, 3.1) with a 1 m door at y in [1.5, 2.5)."""
    nav = without(floor_patch((0.0, 6.0), (0.0, 4.0)), (3.0, 3.1), (0.0, 1.5))
    nav = without(nav, (3.0, 3.1), (2.5, 4.0))
    obstacles = np.concatenate([wall((3.0, 3.1), (0.0, 1.5)), wall((3.0, 3.1), (2.5, 4.0))])
    return GeometricLayer(V, 0, 0.0, nav_points=nav, obstacle_points=obstacles)


def solid_wall_room() -> GeometricLayer:
    """The door room with its door closed: the wall runs the full 4 m."""
    nav = without(floor_patch((0.0, 6.0), (0.0, 4.0)), (3.0, 3.1), (0.0, 4.0))
    return GeometricLayer(V, 0, 0.0, nav_points=nav, obstacle_points=wall((3.0, 3.1), (0.0, 4.0)))


def house() -> tuple[FloatArray, FloatArray]:
    """A 15 x 10 m floor: outer walls, an inner wall at x = 7.5 and one at y = 5 with
    1 m doors, and a 1 x 0.6 m table-height box. Returns (nav, obstacle) voxels."""
    nav = floor_patch((0.0, 15.0), (0.0, 10.0))
    walls = [
        ((0.0, 15.0), (0.0, 0.1)),
        ((0.0, 15.0), (9.9, 10.0)),
        ((0.0, 0.1), (0.0, 10.0)),
        ((14.9, 15.0), (0.0, 10.0)),
        ((7.5, 7.6), (0.0, 2.0)),
        ((7.5, 7.6), (3.0, 10.0)),
        ((0.0, 3.0), (5.0, 5.1)),
        ((4.0, 7.5), (5.0, 5.1)),
        ((10.0, 11.0), (7.0, 7.6)),
    ]
    for x, y in walls:
        nav = without(nav, x, y)
    obstacles = np.concatenate([wall(x, y) for x, y in walls])
    return nav, obstacles


def reveal_stream(nav: FloatArray, obstacles: FloatArray, path: FloatArray, radius: float) -> list[GeometricLayer]:
    """One layer per agent position on `path`: voxels within `radius` (xy) of any position
    so far are known; dirty_points are the voxels first seen at that step."""
    seen_nav = np.zeros(len(nav), dtype=bool)
    seen_obs = np.zeros(len(obstacles), dtype=bool)
    layers = []
    for p in path:
        new_nav = ~seen_nav & (np.linalg.norm(nav[:, :2] - p[:2], axis=1) <= radius)
        new_obs = ~seen_obs & (np.linalg.norm(obstacles[:, :2] - p[:2], axis=1) <= radius)
        seen_nav |= new_nav
        seen_obs |= new_obs
        dirty = np.concatenate([nav[new_nav], obstacles[new_obs]])
        layers.append(
            GeometricLayer(
                V,
                0,
                0.0,
                nav_points=nav[seen_nav],
                obstacle_points=obstacles[seen_obs],
                dirty_points=dirty,
            )
        )
    return layers


def house_path(step: float = 0.25) -> FloatArray:
    """An agent route through the house's rooms and doors, sampled every `step` metres."""
    corners = np.array(
        [
            [2.0, 2.0],
            [6.5, 2.5],
            [8.5, 2.5],
            [12.0, 3.0],
            [12.5, 8.5],
            [8.5, 8.0],
            [8.5, 2.5],
            [6.0, 2.5],
            [3.5, 3.5],
            [3.5, 7.5],
            [1.5, 8.5],
        ]
    )
    pts = [corners[0]]
    for a, b in itertools.pairwise(corners):
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / step)))
        pts.extend(a + (b - a) * (k / n) for k in range(1, n + 1))
    xy = np.asarray(pts)
    return np.column_stack([xy, np.zeros(len(xy))])


def flight_grid(
    shape: tuple[int, int], row0: int, k0: int, steps: int = 8, run: int = 8, rise: int = 4, skip: tuple[int, ...] = ()
) -> tuple[np.ndarray, np.ndarray]:
    """Column-grid input of `stair_cells` for a flight rising along +i from row `row0`, columns
    30..39: tilted voxels (i, j, k) on each step's riser (from k0 + s * rise up to its tread) and
    nosing, and the up-facing top of every tread column (`up_top`, NO_MAX elsewhere). The risers
    of the steps in `skip` were not seen; their treads were."""
    up_top = np.full(shape, NO_MAX, dtype=np.int16)
    tilt = []
    for s in range(steps):
        i0 = row0 + s * run
        up_top[i0 : i0 + run, 30:40] = k0 + (s + 1) * rise
        if s in skip:
            continue
        for j in range(30, 40):
            tilt += [(i0, j, k0 + k) for k in range(s * rise, (s + 1) * rise + 1)]
            tilt.append((i0 + 1, j, k0 + (s + 1) * rise))
    return np.array(tilt, dtype=np.int64), up_top
