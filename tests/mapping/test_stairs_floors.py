"""Stairs (normals + clusters) and floors (platforms + switch rule), known by construction."""

from __future__ import annotations

import numpy as np
import pytest
from map_scenes import (
    STAIR_X0,
    STAIR_X1,
    TOP,
    climb_poses,
    observe,
    plane_observation,
    tread_height,
)

from hsgm.mapping.columns import NO_MAX
from hsgm.mapping.config import FloorConfig, GeometricConfig, StairConfig
from hsgm.mapping.floors import FloorManager, detect_platform
from hsgm.mapping.geometric import CellClass, GeometricMap
from hsgm.mapping.hsgm_map import HSGMMap
from hsgm.mapping.points import TILTED, UP_FACING, view_points
from hsgm.mapping.stairs import stair_cells
from hsgm.types import Pose

V = 0.05
CFG = StairConfig()


def _cells(ijk: list[tuple[int, int, int]], up_top: np.ndarray | None = None) -> np.ndarray:
    """Stair columns of an 80 x 80 grid; by default each column's tread is its highest tilted voxel."""
    a = np.array(ijk, dtype=np.int64)
    if up_top is None:
        up_top = np.full((80, 80), NO_MAX, dtype=np.int16)
        np.maximum.at(up_top, (a[:, 0], a[:, 1]), a[:, 2].astype(np.int16))
    return stair_cells(a, up_top, 4, V, CFG)


def _flight(steps: int = 8, rise: int = 4, run: int = 6) -> list[tuple[int, int, int]]:
    """Tilted voxels on each riser and the first two tread voxels behind its nosing.

    Steps rise along +i (0.2 m rise, 0.3 m run with 5 cm voxels), 10 columns wide.
    """
    out = []
    for s in range(steps):
        i0 = 4 + s * run
        for j in range(30, 40):
            out += [(i0, j, k) for k in range(s * rise, (s + 1) * rise + 1)]
            out += [(i0 + di, j, (s + 1) * rise) for di in (1, 2)]
    return out


def test_tilted_normals_of_a_60_degree_ramp_and_up_facing_floor() -> None:
    n = (-np.sin(np.pi / 3), 0.0, np.cos(np.pi / 3))  # n_z = 0.5: inside [0.2, 0.7]
    ramp = (n, float(np.dot(n, [2.0, 0.0, 0.0])))
    obs = plane_observation(Pose(np.array([0.0, 0.0, 0.0]), 0.0), [((0.0, 0.0, 1.0), 0.0), ramp])
    b = view_points(obs.views["front"], GeometricConfig(), CFG)
    on_ramp = b.points[:, 2] > 0.1
    on_floor = b.points[:, 2] < 0.01
    assert on_ramp.sum() > 1000 and on_floor.sum() > 1000
    ramp_tilted = (b.flags[on_ramp] & TILTED) > 0
    floor_up = (b.flags[on_floor] & UP_FACING) > 0
    assert ramp_tilted.mean() > 0.95 and floor_up.mean() > 0.95
    assert ((b.flags[on_floor] & TILTED) > 0).mean() < 0.02  # only along the junction


def test_stair_cells_accept_a_flight() -> None:
    cells = _cells(_flight())
    i, j = np.nonzero(cells)
    assert cells.sum() > 0 and i.min() <= 4 and i.max() >= 4 + 7 * 6 and j.min() <= 30 and j.max() >= 39


def test_stair_cells_reject_flat_edges_and_tall_gaps() -> None:
    wall_base = [(i, 20, 2) for i in range(0, 80)]  # one long junction at one height
    assert not _cells(wall_base).any()
    sofa = [(i, j, k) for i in range(10, 50) for j in (20, 21) for k in (0, 9, 17)]  # 0, 0.45, 0.85 m
    assert not _cells(sofa).any()
    assert not _cells(_flight(steps=1)).any()  # a single 0.2 m step rises too little
    narrow = [v for v in _flight() if v[1] == 30][:35]  # too few voxels
    assert not _cells(narrow).any()


def test_stair_cells_need_a_first_step_at_the_floor() -> None:
    lifted = [(i, j, k + 10) for i, j, k in _flight()]  # the lowest tread 0.7 m up: a bed, not a flight
    assert not _cells(lifted).any()
    down = [(i, j, k - 4 * 8 - 1) for i, j, k in _flight()]  # going down from the floor: top tread at -0.05 m
    assert _cells(down).any()


def test_stair_cells_need_treads_above_the_tilted_voxels() -> None:
    flight = _flight()
    no_treads = np.full((80, 80), NO_MAX, dtype=np.int16)  # e.g. the vertical edges of window frames
    assert not _cells(flight, no_treads).any()
    far_above = np.full((80, 80), 60, dtype=np.int16)  # a surface 3 m up is no tread of these edges
    assert not _cells(flight, far_above).any()


def test_stair_cells_reject_an_unordered_heap_of_heights() -> None:
    rng = np.random.default_rng(0)
    heap = [
        (int(i), int(j), int(k))
        for i, j, k in zip(rng.integers(20, 40, 400), rng.integers(20, 40, 400), rng.integers(0, 20, 400), strict=True)
    ]
    assert not _cells(heap).any()


def test_no_false_stairs_in_a_furnished_house() -> None:
    m = GeometricMap()
    for x in (1.0, 3.0, 5.0, 7.0):
        for yaw in (0.0, np.pi):
            m.update(observe("two_room_house", Pose(np.array([x, 2.0, 0.0]), yaw)))
    assert len(m.snapshot().stair_points) == 0


def test_staircase_yields_stairs_and_a_floor_switch_at_the_top() -> None:
    hsgm = HSGMMap()
    switches = []
    for pose in climb_poses(2.5, 10.0, 0.35):
        hsgm.update(observe("staircase", pose))
        if hsgm.floor_switched:
            switches.append((float(pose.position[0]), hsgm.active_floor, hsgm.active_floor_height))
    assert len(switches) == 1
    x, floor, height = switches[0]
    assert x >= STAIR_X1 - 0.3 and floor == 1 and height == pytest.approx(TOP, abs=0.02)
    assert [f.index for f in hsgm.known_floors] == [0, 1]

    lower = hsgm.geometric(0)
    stairs = lower.stair_points
    on_flight = (stairs[:, 0] > STAIR_X0 + 0.05) & (stairs[:, 0] < STAIR_X1 - 0.05)
    assert on_flight.sum() > 1000  # the flight is 4.48 x 1.2 m: ~2150 columns
    s = stairs[on_flight]
    assert np.all(np.abs(s[:, 1] - 1.5) <= 0.6 + V)  # within the flight's width
    surface_voxel = (np.floor(tread_height(s[:, 0]) / V + 1e-9) + 0.5) * V
    err = np.abs(s[:, 2] - surface_voxel)
    assert np.mean(err <= V / 2 + 1e-6) > 0.8  # the tread's surface voxel (columns on a riser: either)
    assert (s[:, 2] > 2.0).any()  # the flight is followed to the top on the lower floor's map
    nav = {tuple(p) for p in np.round(lower.nav_points, 6)}
    assert all(tuple(p) in nav for p in np.round(s[:50], 6))  # stairs are part of the navigable set
    flight_xy = np.array([[5.0, 1.5], [6.5, 1.2], [8.0, 1.8]])
    assert (hsgm.geometric_map(0).classes_at(flight_xy) == CellClass.STAIR).all()
    upper = hsgm.geometric()
    assert upper.floor_index == 1 and upper.floor_height == pytest.approx(TOP, abs=0.02)
    assert len(upper.nav_points) > 1000


def _disc(z: float, radius: float, tilt: float = 0.0) -> np.ndarray:
    g = np.mgrid[-radius:radius:0.02, -radius:radius:0.02].reshape(2, -1).T
    g = g[np.hypot(g[:, 0], g[:, 1]) <= radius]
    return np.column_stack([g, z + np.tan(tilt) * g[:, 0]])


def _tread(z: float) -> np.ndarray:
    """A 0.28 x 1.2 m step tread at height z, centred on the origin."""
    g = np.mgrid[-0.14:0.14:0.02, -0.6:0.6:0.02].reshape(2, -1).T
    return np.column_stack([g, np.full(len(g), z)])


def test_detect_platform_on_a_landing_but_not_on_a_tread_or_a_slope() -> None:
    cfg = FloorConfig()
    landing = detect_platform(_disc(1.0, 1.5), np.array([0.0, 0.0, 1.0]), cfg)
    assert landing is not None
    assert landing.height == pytest.approx(1.0, abs=1e-6) and landing.normal[2] == pytest.approx(1.0)
    assert landing.area_m2 > 5.0
    assert detect_platform(_tread(1.0), np.array([0.0, 0.0, 1.0]), cfg) is None  # 0.34 m2 < 1 m2
    slope = _disc(1.0, 1.5, tilt=np.deg2rad(25.0))  # |n_z| = 0.91 < 0.95
    assert detect_platform(slope, np.array([0.0, 0.0, 1.0]), cfg) is None
    far = _disc(1.0, 1.5) + np.array([3.0, 0.0, 0.0])  # a landing out of reach
    assert detect_platform(far, np.array([0.0, 0.0, 1.0]), cfg) is None


def test_switch_rule_needs_both_a_platform_and_a_large_height_change() -> None:
    fm = FloorManager(FloorConfig(floor_to_ceiling_m=2.5))  # alpha * H = 1.875 m
    assert fm.update(Pose(np.array([0.0, 0.0, 0.0]), 0.0), _disc(0.0, 1.5)) is False
    assert fm.active_index == 0 and fm.active_height == 0.0
    assert fm.update(Pose(np.array([0.0, 0.0, 1.5]), 0.0), _disc(1.5, 1.5)) is False  # platform, |dH| too small
    assert fm.update(Pose(np.array([0.0, 0.0, 2.0]), 0.0), _tread(2.0)) is False  # |dH| large, no platform
    assert fm.update(Pose(np.array([0.0, 0.0, 2.9]), 0.0), _disc(2.9, 1.5)) is True
    assert fm.active_index == 1 and fm.active_height == pytest.approx(2.9)
    assert fm.update(Pose(np.array([0.0, 0.0, 0.05]), 0.0), _disc(0.05, 1.5)) is True  # back down: floor 0 again
    assert fm.active_index == 0 and len(fm.floors) == 2
    assert fm.active_map is fm.map(0)
    with pytest.raises(KeyError, match="no floor 5"):
        fm.map(5)


def test_a_floor_a_few_risers_below_the_feet_is_a_platform_even_under_a_densely_seen_tread() -> None:
    cfg = FloorConfig()  # platform_max_below_m = 0.7
    feet = np.array([0.0, 0.0, 0.55])
    dense_tread = np.repeat(_tread(0.55), 20, axis=0)  # 20x the points per m2 of the floor: the camera's near field
    floor = _disc(0.0, 1.5) + np.array([1.6, 0.0, 0.0])  # the floor past the foot of the flight
    platform = detect_platform(np.concatenate([dense_tread, floor]), feet, cfg)
    assert platform is not None and platform.height == pytest.approx(0.0, abs=1e-6)
    assert detect_platform(floor, np.array([0.0, 0.0, 0.9]), cfg) is None  # 0.9 m below: out of the window


def test_a_half_landing_is_no_floor_even_when_the_agent_is_high_enough() -> None:
    fm = FloorManager(FloorConfig(floor_to_ceiling_m=2.5))  # alpha * H = 1.875 m
    fm.update(Pose(np.array([0.0, 0.0, 0.0]), 0.0), _disc(0.0, 1.5))
    assert fm.update(Pose(np.array([0.0, 0.0, 1.9]), 0.0), _disc(1.4, 1.5)) is False  # the landing at 1.4 m
    assert fm.update(Pose(np.array([0.0, 0.0, 2.3]), 0.0), _disc(1.9, 1.5)) is True  # 1.9 m up: a floor
    assert fm.active_height == pytest.approx(1.9)
