"""The Recast/Detour navmesh on scenes whose free space is known by construction.

Recast erodes the walkable area by the agent radius (0.2 m) on a 5 cm grid whose cell
centres sit on the scene's bounds grid, so walls aligned to 5 cm end up 0.225 m from
the navmesh edge (radius + half a cell). Floors keep their true height (aligned cells).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from hsgm.errors import ConfigError, NavMeshError
from hsgm.scenes import samples
from hsgm.scenes.builder import SceneBuilder
from hsgm.scenes.model import Scene
from hsgm.sim.navmesh import NavMesh, NavMeshSettings

RADIUS = 0.2
EDGE = 0.225  # distance from a 5 cm-aligned wall to the navmesh edge (see module doc)


def around_corner(a: tuple[float, float], b: tuple[float, float], c: tuple[float, float], r: float) -> float:
    """Shortest planar walk from a to b around a disc (centre c, radius r) that blocks the chord.

    Tangent from a, arc on the side away from the chord, tangent to b.
    """
    pa, pb, pc = (np.asarray(p, dtype=np.float64) for p in (a, b, c))
    da, db = np.linalg.norm(pa - pc), np.linalg.norm(pb - pc)
    chord_angle = math.acos(float(np.dot(pa - pc, pb - pc)) / (da * db))
    arc = 2 * math.pi - chord_angle - math.acos(r / da) - math.acos(r / db)
    return math.sqrt(da**2 - r**2) + math.sqrt(db**2 - r**2) + r * arc


def two_closed_rooms() -> Scene:
    """Two 3 x 3 m rooms side by side sharing a wall x in [3, 3.1], no door."""
    b = SceneBuilder("two_closed_rooms")
    b.add_floor(0.0)
    floor = b.new_instance("floor")
    wall = b.new_instance("wall")
    b.add_box(floor, (-0.1, -0.1, -0.1), (6.2, 3.1, 0.0))
    for x0, x1 in ((0.0, 3.0), (3.1, 6.1)):
        b.add_box(wall, (x0 - 0.1, -0.1, 0.0), (x1 + 0.1, 0.0, 2.5))
        b.add_box(wall, (x0 - 0.1, 3.0, 0.0), (x1 + 0.1, 3.1, 2.5))
        b.add_box(wall, (x0 - 0.1, 0.0, 0.0), (x0, 3.0, 2.5))
        b.add_box(wall, (x1, 0.0, 0.0), (x1 + 0.1, 3.0, 2.5))
    return b.build()


def grid_house(chairs_per_room: int = 8) -> Scene:
    """A ~330 m2 two-floor house: 3 x 2 rooms of 5 x 5 m per floor, doors between
    neighbours, a stair hall east of the rooms (16 steps of 0.1875 x 0.28 m, 3 m up) and
    tessellated chairs (528 triangles each) for a realistic triangle count (51k).
    """
    b = SceneBuilder("grid_house")
    wall, slab, step = b.new_instance("wall"), b.new_instance("floor"), b.new_instance("stairs")
    rng = np.random.default_rng(0)
    for z in (0.0, 3.0):
        b.add_floor(z, 2.9)
        if z == 0.0:
            b.add_box(slab, (-0.1, -0.1, -0.1), (17.6, 10.1, 0.0))
        else:
            b.add_box(slab, (-0.1, -0.1, 2.9), (15.1, 10.1, 3.0))
            b.add_box(slab, (15.1, 4.98, 2.9), (17.6, 10.1, 3.0))  # landing; the flight's opening is south of it
        _grid_walls(b, wall, z)
        for i in range(3):
            for j in range(2):
                for _ in range(chairs_per_room):
                    _tessellated_chair(b, 5 * i + rng.uniform(0.6, 4.4), 5 * j + rng.uniform(0.6, 4.4), z)
    for k in range(16):  # the flight hugs the hall's east wall
        y0 = 0.5 + 0.28 * k
        b.add_box(step, (16.3, y0, max(0.0, k * 0.1875 - 0.1)), (17.5, y0 + 0.28, (k + 1) * 0.1875))
    return b.build()


def _grid_walls(b: SceneBuilder, wall: int, z: float) -> None:
    """Outer walls of rooms and hall, partitions with 1 m doors, doors into the hall."""
    h = 2.9

    def box(x0: float, y0: float, x1: float, y1: float) -> None:
        b.add_box(wall, (x0, y0, z), (x1, y1, z + h))

    box(-0.1, -0.1, 17.6, 0.0)
    box(-0.1, 10.0, 17.6, 10.1)
    box(-0.1, 0.0, 0.0, 10.0)
    box(17.5, 0.0, 17.6, 10.0)
    for x in (5.0, 10.0):  # partitions between columns, a door at y in [2, 3] and [7, 8]
        for y0, y1 in ((0.0, 2.0), (3.0, 7.0), (8.0, 10.0)):
            box(x - 0.05, y0, x + 0.05, y1)
    for x0 in (0.0, 5.0, 10.0):  # partition between rows, a door at x in [x0 + 2, x0 + 3]
        box(x0, 4.95, x0 + 2.0, 5.05)
        box(x0 + 3.0, 4.95, x0 + 5.0, 5.05)
    door = (2.0, 3.0) if z == 0.0 else (7.0, 8.0)  # hall: beside the flight / on the landing
    box(15.0, 0.0, 15.1, door[0])
    box(15.0, door[1], 15.1, 10.0)


def _tessellated_chair(b: SceneBuilder, x: float, y: float, z: float) -> None:
    iid = b.new_instance("chair")
    for dx in (-0.2, 0.2):
        for dy in (-0.2, 0.2):
            b.add_box(iid, (x + dx - 0.02, y + dy - 0.02, z), (x + dx + 0.02, y + dy + 0.02, z + 0.42))
    for s in range(40):
        b.add_box(iid, (x - 0.22 + 0.011 * s, y - 0.22, z + 0.42), (x - 0.22 + 0.011 * (s + 1), y + 0.22, z + 0.47))


@pytest.fixture(scope="module")
def corridor() -> NavMesh:
    return NavMesh.from_scene(samples.l_corridor())


@pytest.fixture(scope="module")
def stairs() -> NavMesh:
    return NavMesh.from_scene(samples.staircase())


# ---- geodesics ---------------------------------------------------------------------------


def test_l_corridor_geodesic_is_the_walk_around_the_eroded_inner_corner(corridor: NavMesh) -> None:
    # Leg A: y in [0, 1.2]; leg B: x in [4.8, 6]; the inner wall corner is (4.8, 1.2).
    # Start and goal sit in the middle of the legs' far ends, so the walk wraps the corner.
    a, b = (0.5, 0.6), (5.4, 5.5)
    expected = around_corner(a, b, (4.8, 1.2), RADIUS)  # 8.951 m
    d = corridor.geodesic_distance([*a, 0.0], [*b, 0.0])
    assert abs(d - expected) < 0.05
    straight = math.dist(a, b)
    assert d > straight + 1.5  # the corner really is in the way (chord 6.93 m)


def test_l_corridor_geodesic_along_one_leg_is_the_straight_distance(corridor: NavMesh) -> None:
    assert corridor.geodesic_distance([0.5, 0.6, 0.0], [4.0, 0.6, 0.0]) == pytest.approx(3.5, abs=1e-3)


def test_shortest_path_turns_at_the_inner_corner_and_sums_to_the_geodesic(corridor: NavMesh) -> None:
    a, b = np.array([0.5, 0.6, 0.0]), np.array([5.4, 5.5, 0.0])
    path = corridor.shortest_path(a, b)
    assert path.shape[1] == 3 and len(path) >= 3
    np.testing.assert_allclose(path[0], a, atol=1e-3)
    np.testing.assert_allclose(path[-1], b, atol=1e-3)
    length = np.linalg.norm(np.diff(path, axis=0), axis=1).sum()
    assert length == pytest.approx(corridor.geodesic_distance(a, b), abs=1e-4)
    corners = path[1:-1, :2]
    dist_to_corner = np.linalg.norm(corners - [4.8, 1.2], axis=1)
    assert np.all((dist_to_corner > RADIUS - 1e-3) & (dist_to_corner < RADIUS + 0.06))


def test_closed_rooms_are_unreachable_from_each_other() -> None:
    nm = NavMesh.from_scene(two_closed_rooms())
    a, b = [1.5, 1.5, 0.0], [4.6, 1.5, 0.0]
    assert nm.geodesic_distance(a, b) == math.inf
    assert nm.shortest_path(a, b).shape == (0, 3)
    assert nm.islands() == 2
    assert nm.island(a) != nm.island(b)
    assert nm.geodesic_distance(a, [1.5, 2.5, 0.0]) == pytest.approx(1.0, abs=1e-3)


def test_doorway_joins_the_two_room_house() -> None:
    nm = NavMesh.from_scene(samples.two_room_house())
    # Straight through the 1 m doorway at y in [1.5, 2.5] of the wall x in [3.95, 4.05].
    assert nm.geodesic_distance([3.0, 2.0, 0.0], [5.0, 2.0, 0.0]) == pytest.approx(2.0, abs=1e-3)
    assert nm.island([1.0, 1.0, 0.0]) == nm.island([6.0, 1.0, 0.0])


def test_staircase_joins_the_two_slabs(stairs: NavMesh) -> None:
    # 16 steps of 0.18 x 0.28 m: x in [4, 8.48], top at 2.88 m. Detour's straight path has
    # corners only where the walk turns in xy, so the straight walk's length is the chord.
    a, b = [2.0, 1.5, 0.0], [10.5, 1.5, 2.88]
    d = stairs.geodesic_distance(a, b)
    assert d == pytest.approx(math.hypot(8.5, 2.88), abs=0.05)
    assert stairs.islands() == 1
    assert stairs.floor_of(a) == 0 and stairs.floor_of(b) == 1
    tread = stairs.snap_point([6.38, 1.5, 1.5])  # the middle of step 9 (tread at 1.62 m)
    assert tread[2] == pytest.approx(1.62, abs=0.2)  # within one cell height


def test_the_stairs_of_a_two_floor_grid_house_join_its_floors() -> None:
    scene = grid_house()
    assert len(scene.faces) > 50_000
    nm = NavMesh.from_scene(scene)
    assert nm.floor_heights == (0.0, 3.0)
    down, up = [2.5, 2.5, 0.0], [2.5, 2.5, 3.0]  # the same spot in room 0 on both floors
    d = nm.geodesic_distance(down, up)
    # At least: to the hall door (2.5, 12.5 m), then the flight (4.48 m run, 3 m rise), then
    # back along the landing and the upper rooms.
    assert 12.5 + math.hypot(4.48, 3.0) < d < 40.0
    assert nm.island(down) == nm.island(up)
    assert nm.floor_of(down) == 0 and nm.floor_of(up) == 1
    assert 100.0 < nm.navigable_area(0) < 174.0 and 100.0 < nm.navigable_area(1) < 162.0


def test_staircase_with_a_0_4_m_rise_does_not_join_the_slabs() -> None:
    nm = NavMesh.from_scene(samples.staircase(rise=0.4, steps=8))  # 0.4 m > max climb 0.2 m
    assert nm.geodesic_distance([2.0, 1.5, 0.0], [8.5, 1.5, 3.2]) == math.inf
    assert nm.island([2.0, 1.5, 0.0]) != nm.island([8.5, 1.5, 3.2])


# ---- sliding ------------------------------------------------------------------------------


def test_try_step_into_a_wall_slides_along_it_and_collides(corridor: NavMesh) -> None:
    # Leg A's south wall is y = 0; walk diagonally into it from the corridor centre.
    end, collided = corridor.try_step([2.0, 0.6, 0.0], [2.5, -0.2, 0.0])
    assert collided
    assert end[1] == pytest.approx(EDGE, abs=1e-3)  # stopped at the eroded edge
    assert end[0] == pytest.approx(2.5, abs=1e-3)  # the along-wall part of the move is kept
    assert end[2] == pytest.approx(0.0, abs=1e-3)


def test_try_step_in_open_space_reaches_the_goal_without_collision(corridor: NavMesh) -> None:
    end, collided = corridor.try_step([2.0, 0.6, 0.0], [2.25, 0.6, 0.0])
    assert not collided
    np.testing.assert_allclose(end, [2.25, 0.6, 0.0], atol=1e-3)


def test_try_step_up_the_stairs_follows_the_step_height(stairs: NavMesh) -> None:
    end, collided = stairs.try_step([6.0, 1.5, 1.2], [6.25, 1.5, 1.2])
    assert not collided
    assert end[0] == pytest.approx(6.25, abs=1e-3)
    assert 1.0 < end[2] < 1.8  # on the flight (steps 7-8 are at 1.26-1.44 m)


# ---- sampling, snapping, area --------------------------------------------------------


def test_sampled_points_are_navigable_deterministic_and_respect_the_floor(stairs: NavMesh) -> None:
    pts = [stairs.sample_navigable_point(np.random.default_rng(7)) for _ in range(2)]
    np.testing.assert_array_equal(pts[0], pts[1])
    rng = np.random.default_rng(0)
    for floor in (0, 1):
        for _ in range(30):
            p = stairs.sample_navigable_point(rng, floor=floor)
            assert stairs.is_navigable(p)
            assert stairs.floor_of(p) == floor
            assert (p[2] >= 2.88 - 0.5) == (floor == 1)  # floor 1 starts 0.5 m below its slab
    xs = np.array([stairs.sample_navigable_point(rng)[0] for _ in range(200)])
    assert np.all((xs > 0.0) & (xs < 12.48))
    slab = (4.0 - EDGE) * (3.0 - 2 * EDGE)  # open at x = 4 where the flight starts
    flight = 4.48 * (1.2 - 2 * EDGE)
    assert np.mean(xs < 4.0) == pytest.approx(slab / (2 * slab + flight), abs=0.1)  # area-weighted


def test_is_navigable_and_snap_point_in_a_box_room() -> None:
    nm = NavMesh.from_scene(samples.box_room())  # interior [0, 4] x [0, 3]
    assert nm.is_navigable([2.0, 1.5, 0.0])
    assert nm.is_navigable([2.0, 1.5, 0.4])
    assert not nm.is_navigable([2.0, 1.5, 1.0])  # more than 0.5 m above the floor
    assert not nm.is_navigable([0.1, 1.5, 0.0])  # inside the eroded margin
    np.testing.assert_allclose(nm.snap_point([0.05, 1.5, 0.3]), [EDGE, 1.5, 0.0], atol=1e-3)
    np.testing.assert_allclose(nm.snap_point([2.0, 1.5, 0.3]), [2.0, 1.5, 0.0], atol=1e-3)


def test_navigable_area_and_triangles_of_a_box_room() -> None:
    nm = NavMesh.from_scene(samples.box_room())
    assert nm.islands() == 1  # the ceiling's top is not walkable
    assert nm.navigable_area() == pytest.approx((4 - 2 * EDGE) * (3 - 2 * EDGE), abs=1e-3)
    assert nm.navigable_area(0) == pytest.approx(nm.navigable_area())
    vertices, faces = nm.triangles()
    assert faces.shape[1] == 3 and faces.max() == len(vertices) - 1
    np.testing.assert_allclose(vertices.min(axis=0), [EDGE, EDGE, 0.0], atol=1e-3)
    np.testing.assert_allclose(vertices.max(axis=0), [4 - EDGE, 3 - EDGE, 0.0], atol=1e-3)
    with_roof = NavMesh.from_scene(samples.box_room(), unwalkable_categories=())
    assert with_roof.islands() == 2  # habitat's behaviour: the roof is a second island


def test_navigable_area_per_floor(stairs: NavMesh) -> None:
    lower = (4.0 - 2 * EDGE) * (3.0 - 2 * EDGE)
    assert stairs.navigable_area(0) > lower  # the slab plus the lower half of the flight
    assert stairs.navigable_area(0) + stairs.navigable_area(1) == pytest.approx(stairs.navigable_area())
    assert stairs.navigable_area(5) == 0.0


# ---- storage ------------------------------------------------------------------------------


def test_save_load_round_trip_answers_identically(stairs: NavMesh, tmp_path: Path) -> None:
    path = tmp_path / "staircase.navmesh"
    stairs.save(path)
    loaded = NavMesh.load(path)
    assert loaded.settings == stairs.settings
    assert loaded.floor_heights == stairs.floor_heights == (0.0, 2.88)
    a, b = [2.0, 1.5, 0.0], [10.5, 1.5, 2.88]
    assert loaded.geodesic_distance(a, b) == stairs.geodesic_distance(a, b)
    np.testing.assert_array_equal(loaded.shortest_path(a, b), stairs.shortest_path(a, b))
    for got, want in zip(loaded.try_step(a, [2.0, -1.0, 0.0]), stairs.try_step(a, [2.0, -1.0, 0.0]), strict=True):
        np.testing.assert_array_equal(got, want)
    np.testing.assert_array_equal(loaded.triangles()[0], stairs.triangles()[0])
    np.testing.assert_array_equal(
        loaded.sample_navigable_point(np.random.default_rng(3)),
        stairs.sample_navigable_point(np.random.default_rng(3)),
    )


@pytest.mark.parametrize("damage", ["truncate", "flip", "garbage", "header"])
def test_load_of_a_corrupt_file_names_it(stairs: NavMesh, tmp_path: Path, damage: str) -> None:
    path = tmp_path / "bad.navmesh"
    stairs.save(path)
    raw = bytearray(path.read_bytes())
    if damage == "truncate":
        raw = raw[: len(raw) - 100]
    elif damage == "flip":
        raw[-50] ^= 0xFF
    elif damage == "garbage":
        raw = bytearray(b"not a navmesh at all")
    else:
        raw[14] = ord("}")
    path.write_bytes(bytes(raw))
    with pytest.raises(NavMeshError, match=r"bad\.navmesh"):
        NavMesh.load(path)


def test_load_of_a_missing_file_names_it(tmp_path: Path) -> None:
    with pytest.raises(NavMeshError, match=r"missing\.navmesh"):
        NavMesh.load(tmp_path / "missing.navmesh")


# ---- bad input ----------------------------------------------------------------------------


def test_non_finite_points_name_the_argument(corridor: NavMesh) -> None:
    with pytest.raises(NavMeshError, match=r"\bb must be finite"):
        corridor.geodesic_distance([0.5, 0.6, 0.0], [np.nan, 0.6, 0.0])
    with pytest.raises(NavMeshError, match=r"\ba must be finite"):
        corridor.try_step([np.inf, 0.6, 0.0], [1.0, 0.6, 0.0])
    with pytest.raises(NavMeshError, match="point must be a 3D point"):
        corridor.snap_point([1.0, 2.0])


def test_points_far_from_the_navmesh(corridor: NavMesh) -> None:
    with pytest.raises(NavMeshError, match="no navigable surface within"):
        corridor.snap_point([50.0, 50.0, 0.0])
    with pytest.raises(NavMeshError, match="no navigable surface within"):
        corridor.island([50.0, 50.0, 0.0])
    assert corridor.geodesic_distance([50.0, 50.0, 0.0], [0.5, 0.6, 0.0]) == math.inf
    end, collided = corridor.try_step([50.0, 50.0, 0.0], [50.0, 50.2, 0.0])
    assert collided and np.allclose(end, [50.0, 50.0, 0.0], atol=1e-4)


def test_a_mesh_without_a_floor_has_no_navigable_surface() -> None:
    b = SceneBuilder("walls_only")
    wall = b.new_instance("wall")
    b.add_box(wall, (0.0, 0.0, 0.0), (4.0, 0.1, 2.5))
    with pytest.raises(NavMeshError, match="does the scene have a floor"):
        NavMesh.from_scene(b.build())
    with pytest.raises(NavMeshError, match="does the scene have a floor"):
        NavMesh.build(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int32))


def test_bad_meshes_and_settings_are_rejected() -> None:
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=np.float64)
    with pytest.raises(NavMeshError, match="vertex that does not exist"):
        NavMesh.build(v, [[0, 1, 3]])
    with pytest.raises(NavMeshError, match="NaN or inf"):
        NavMesh.build(np.where(v == 1, np.nan, v), [[0, 1, 2]])
    with pytest.raises(NavMeshError, match="floor_heights must be finite and increasing"):
        NavMesh.build(v, [[0, 1, 2]], floor_heights=(3.0, 0.0))
    with pytest.raises(ConfigError, match="agent_max_slope_deg"):
        NavMesh.build(v, [[0, 1, 2]], NavMeshSettings(agent_max_slope_deg=95.0))
    with pytest.raises(ConfigError, match="cell_size"):
        NavMeshSettings(cell_size=0.0).validate()
    nm = NavMesh.from_scene(samples.staircase())
    with pytest.raises(NavMeshError, match="floor 2 does not exist"):
        nm.sample_navigable_point(np.random.default_rng(0), floor=2)
