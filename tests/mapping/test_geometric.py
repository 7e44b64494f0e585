"""GeometricMap: walls, floors, tables, denoising and incremental updates, known by construction."""

from __future__ import annotations

import numpy as np
import pytest
from map_scenes import observe, plane_observation

from hsgm.errors import ConfigError
from hsgm.mapping.config import GeometricConfig
from hsgm.mapping.geometric import CellClass, GeometricMap
from hsgm.mapping.points import UP_FACING, PointBatch, observation_points
from hsgm.types import Pose

V = 0.05
FLOOR = ((0.0, 0.0, 1.0), 0.0)


def _batch(points: np.ndarray, up: bool) -> PointBatch:
    n = len(points)
    flags = np.full(n, UP_FACING if up else 0, dtype=np.uint8)
    return PointBatch(np.asarray(points, dtype=np.float64), np.zeros((n, 3), np.uint8), flags)


def _floor_patch(x0: float, x1: float, y0: float, y1: float, z: float = 0.01) -> np.ndarray:
    g = np.mgrid[x0:x1:V, y0:y1:V].reshape(2, -1).T + V / 2
    return np.column_stack([g, np.full(len(g), z)])


def test_wall_plane_gives_obstacles_in_its_voxel_column_only() -> None:
    wall_x = 2.02  # inside voxel column 40: [2.00, 2.05)
    obs = plane_observation(Pose(np.array([0.0, 0.0, 0.0]), 0.0), [FLOOR, ((1.0, 0.0, 0.0), wall_x)])
    m = GeometricMap()
    m.update(obs)
    layer = m.snapshot()
    obst = layer.obstacle_points
    assert len(obst) > 100
    np.testing.assert_allclose(obst[:, 0], 2.025)
    cfg = GeometricConfig()
    assert obst[:, 2].min() >= cfg.obstacle_min_m and obst[:, 2].max() <= cfg.obstacle_max_m
    nav = layer.nav_points
    assert len(nav) > 1000 and nav[:, 0].max() < 2.0
    assert set(np.round(nav[:, 2], 3)) <= {-0.025, 0.025}
    assert m.classes_at([[1.0, 0.0], [2.03, 0.0], [2.3, 0.0]]).tolist() == [
        CellClass.NAVIGABLE,
        CellClass.OBSTACLE,
        CellClass.UNKNOWN,
    ]


def test_box_room_obstacles_lie_on_the_walls_and_the_floor_is_navigable() -> None:
    m = GeometricMap()
    for yaw in (0.0, np.pi):
        m.update(observe("box_room", Pose(np.array([2.0, 1.5, 0.0]), yaw)))
    layer = m.snapshot()
    o = layer.obstacle_points
    dist = np.min(np.abs(np.column_stack([o[:, 0], o[:, 0] - 4.0, o[:, 1], o[:, 1] - 3.0])), axis=1)
    assert dist.max() <= V / 2 + 1e-6  # every obstacle voxel contains a wall face
    for wall in (np.abs(o[:, 0]) < V, np.abs(o[:, 0] - 4) < V, np.abs(o[:, 1]) < V, np.abs(o[:, 1] - 3) < V):
        assert wall.sum() >= 50
    assert len(layer.stair_points) == 0
    xs, ys = np.meshgrid(np.arange(0.3, 3.71, 0.2), np.arange(0.3, 2.71, 0.2))
    inner = np.column_stack([xs.ravel(), ys.ravel()])
    assert (m.classes_at(inner) == CellClass.NAVIGABLE).all()
    nav = layer.nav_points
    assert np.abs(nav[:, 2] - 0.025).max() <= V + 1e-6


@pytest.mark.parametrize(("top_z", "expected"), [(0.5, CellClass.OBSTACLE), (1.5, CellClass.NAVIGABLE)])
def test_area_under_a_table_is_navigable_only_above_agent_height(top_z: float, expected: CellClass) -> None:
    m = GeometricMap()
    for pose in (
        Pose(np.array([1.0, 1.5, 0.0]), 0.0),
        Pose(np.array([1.0, 0.6, 0.0]), 0.3),
        Pose(np.array([1.0, 2.4, 0.0]), -0.3),
    ):
        m.update(observe(f"table_{top_z}", pose))
    under = np.array([[2.8, 1.5], [2.6, 1.4], [3.0, 1.6], [2.5, 1.35]])  # away from the legs
    assert (m.classes_at(under) == expected).all()
    assert (m.classes_at([[1.5, 1.5], [2.0, 0.5]]) == CellClass.NAVIGABLE).all()


def test_dirty_points_are_exactly_the_columns_that_changed() -> None:
    m = GeometricMap()
    m.update(observe("two_room_house", Pose(np.array([2.0, 2.0, 0.0]), 0.0)))
    xs, ys = np.meshgrid(np.arange(-0.2, 8.2, V) + V / 2, np.arange(-0.2, 4.2, V) + V / 2)
    cells = np.column_stack([xs.ravel(), ys.ravel()])
    before = m.classes_at(cells)
    m.update(observe("two_room_house", Pose(np.array([5.5, 2.0, 0.0]), np.pi / 2)))
    after = m.classes_at(cells)
    changed = {tuple(c) for c in np.floor(cells[before != after] / V).astype(int)}
    dirty = {tuple(c) for c in np.floor(m.snapshot().dirty_points[:, :2] / V).astype(int)}
    assert len(changed) > 100
    assert dirty == changed
    m.update(observe("two_room_house", Pose(np.array([5.5, 2.0, 0.0]), np.pi / 2)))
    assert len(m.snapshot().dirty_points) == 0


def test_incremental_updates_equal_one_batch_update() -> None:
    poses = [
        Pose(np.array([2.0, 2.0, 0.0]), 0.0),
        Pose(np.array([5.0, 1.0, 0.0]), 2.0),
        Pose(np.array([1.0, 3.0, 0.0]), -1.0),
    ]
    cfg = GeometricConfig()
    m_steps, m_once = GeometricMap(), GeometricMap()
    batches = [observation_points(observe("two_room_house", p), cfg, m_steps.stairs) for p in poses]
    for b in batches:
        m_steps.integrate(b)
    m_once.integrate(PointBatch.concat(batches))
    la, lb = m_steps.snapshot(), m_once.snapshot()
    for name in ("nav_points", "obstacle_points", "stair_points"):
        pa, pb = getattr(la, name), getattr(lb, name)
        assert len(pa) == len(pb)
        np.testing.assert_allclose(pa[np.lexsort(pa.T)], pb[np.lexsort(pb.T)])


def test_isolated_voxels_are_denoised() -> None:
    m = GeometricMap()
    floor = _floor_patch(0.0, 1.0, 0.0, 1.0)
    lone_floor = np.array([[5.0, 5.0, 0.01]])
    m.integrate(_batch(np.vstack([floor, lone_floor]), up=True))
    speck = np.array([[0.52, 0.52, 0.7]])  # one voxel floating over the floor
    leg = np.array([[0.22, 0.22, 0.61], [0.22, 0.22, 0.66]])  # two stacked voxels
    m.integrate(_batch(np.vstack([speck, leg]), up=False))
    assert m.classes_at([[0.52, 0.52], [0.22, 0.22], [5.0, 5.0]]).tolist() == [
        CellClass.NAVIGABLE,
        CellClass.OBSTACLE,
        CellClass.UNKNOWN,
    ]
    obst = m.snapshot().obstacle_points
    np.testing.assert_allclose(obst, [[0.225, 0.225, 0.625], [0.225, 0.225, 0.675]])


def test_floor_level_needs_an_up_facing_surface() -> None:
    m = GeometricMap()
    m.integrate(_batch(_floor_patch(0.0, 0.5, 0.0, 0.5), up=False))  # e.g. the base of a wall
    assert (m.classes_at([[0.25, 0.25]]) == CellClass.UNKNOWN).all()


def test_points_outside_the_floor_window_are_not_kept() -> None:
    m = GeometricMap(floor_height=0.0)
    m.integrate(_batch(np.array([[0.0, 0.0, 4.0], [0.0, 0.0, -3.5], [0.0, 0.0, 1.0]]), up=False))
    assert len(m.voxels) == 1


def test_snapshot_is_cached_until_something_changes() -> None:
    m = GeometricMap()
    obs = observe("box_room", Pose(np.array([2.0, 1.5, 0.0]), 0.0))
    m.update(obs)
    first = m.snapshot()
    assert m.snapshot() is first
    m.update(obs)
    again = m.snapshot()
    assert again.nav_points is first.nav_points and len(again.dirty_points) == 0


def test_memory_stays_flat_when_revisiting() -> None:
    m = GeometricMap()
    obs = observe("box_room", Pose(np.array([2.0, 1.5, 0.0]), 0.0))
    m.update(obs)
    n_voxels, nbytes = len(m.voxels), m.nbytes
    for _ in range(3):
        m.update(obs)
    assert len(m.voxels) == n_voxels and m.nbytes == nbytes


def test_bad_config_raises() -> None:
    with pytest.raises(ConfigError):
        GeometricConfig(pixel_stride=0)
    with pytest.raises(ConfigError):
        GeometricConfig(min_depth_m=5.0, max_depth_m=4.0)


def _grid_points(x: tuple[float, float], y: tuple[float, float], z: tuple[float, float], step: float = 0.025) -> np.ndarray:
    axes = [np.arange(lo + step / 2, hi, step) if hi - lo > step else np.array([(lo + hi) / 2]) for lo, hi in (x, y, z)]
    return np.stack([a.ravel() for a in np.meshgrid(*axes, indexing="ij")], axis=1)


def test_a_wall_along_a_flight_stays_an_obstacle_while_the_steps_become_stairs() -> None:
    """Eight 0.2 m steps with 0.4 m treads rise along +x from x = 1 (y in [0, 0.9)); a wall
    2 m high stands along their side (y in [0.9, 1.0): in the flight's 0.2 m clustering
    cells), its top seen from above."""
    up, tilted, plain = [], [], []
    up.append(_grid_points((0.0, 1.0), (-1.0, 1.0), (0.0, 0.01)))  # the floor before the flight
    for s in range(8):
        x0, z = 1.0 + 0.4 * s, 0.2 * (s + 1)
        up.append(_grid_points((x0, x0 + 0.4), (0.0, 0.9), (z - 0.01, z)))  # tread
        tilted.append(_grid_points((x0, x0 + 0.03), (0.0, 0.9), (z - 0.2, z)))  # riser and nosing
    plain.append(_grid_points((1.0, 4.2), (0.9, 1.0), (0.0, 2.0), step=0.05))  # the wall's face
    up.append(_grid_points((1.0, 4.2), (0.9, 1.0), (1.99, 2.0)))  # ... and its top
    parts = [(p, UP_FACING) for p in up] + [(p, np.uint8(2)) for p in tilted] + [(p, np.uint8(0)) for p in plain]
    pts = np.concatenate([p for p, _ in parts])
    flags = np.concatenate([np.full(len(p), f, dtype=np.uint8) for p, f in parts])
    gm = GeometricMap(0, 0.0, GeometricConfig())
    gm.integrate(PointBatch(pts, np.zeros((len(pts), 3), dtype=np.uint8), flags))
    treads = gm.classes_at(np.array([[1.0 + 0.4 * s + 0.2, 0.5] for s in range(1, 8)]))
    assert (treads == CellClass.STAIR).mean() >= 0.8  # the steps (above the obstacle band's floor) are stairs
    wall = gm.classes_at(np.array([[x, 0.95] for x in np.arange(1.2, 4.2, 0.2)]))
    assert (wall == CellClass.OBSTACLE).all()
