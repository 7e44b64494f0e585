"""The global waypoint graph G on synthetic layers whose answers are known by construction."""

from __future__ import annotations

import numpy as np
import pytest
from decision_scenes import (
    V,
    door_room,
    floor_patch,
    house,
    house_path,
    reveal_stream,
    slab,
    solid_wall_room,
    wall,
    without,
)

from hsgm.errors import ConfigError
from hsgm.mapping.decision_config import GraphConfig
from hsgm.mapping.layers import GeometricLayer
from hsgm.mapping.waypoint_graph import WaypointGraph


def graph_of(layer: GeometricLayer, **cfg: float | bool) -> WaypointGraph:
    g = WaypointGraph(GraphConfig(**cfg))  # type: ignore[arg-type]
    g.update(layer)
    return g


def node_positions(g: WaypointGraph) -> np.ndarray:
    return g.positions[g.node_ids()]


def signature(g: WaypointGraph) -> tuple[set[tuple[float, ...]], set[tuple[tuple[float, ...], ...]]]:
    """Nodes and edges by position, so graphs built in different orders compare equal."""
    key = {int(i): tuple(np.round(g.positions[i], 9)) for i in g.node_ids()}
    nodes = set(key.values())
    edges = {tuple(sorted((key[int(i)], key[int(j)]))) for i, j in g.edges()}
    return nodes, edges


def partition(g: WaypointGraph) -> set[frozenset[tuple[float, ...]]]:
    """Connected components as sets of node positions."""
    labels = g.components()
    ids = g.node_ids()
    return {frozenset(tuple(np.round(g.positions[i], 9)) for i in ids[labels[ids] == c]) for c in set(labels[ids])}


def crossing_y(g: WaypointGraph, x: float) -> np.ndarray:
    """y where each edge crosses the vertical line at x (edges that do not cross are left out)."""
    e = g.edges()
    a, b = g.positions[e[:, 0]], g.positions[e[:, 1]]
    crosses = (a[:, 0] - x) * (b[:, 0] - x) < 0
    a, b = a[crosses], b[crosses]
    t = (x - a[:, 0]) / (b[:, 0] - a[:, 0])
    return a[:, 1] + t * (b[:, 1] - a[:, 1])


# A 0.3 m cell at x, y in [0.3, 0.6): its node is the voxel nearest the centroid 0.45,
# the tie broken toward smaller coordinates: (0.425, 0.425, 0.025).
CELL = floor_patch((0.3, 0.6), (0.3, 0.6))
NODE = np.array([0.425, 0.425, 0.025])


def test_single_cell_makes_its_centroid_node() -> None:
    g = graph_of(GeometricLayer(V, 0, 0.0, nav_points=CELL))
    np.testing.assert_allclose(node_positions(g), [NODE])


def test_cylinder_check_rejects_node_015_m_from_a_wall_and_keeps_one_025_m_away() -> None:
    near = wall((0.55, 0.65), (0.0, 1.0))  # nearest wall voxel centres at x = 0.575: 0.15 m
    far = wall((0.65, 0.75), (0.0, 1.0))  # at x = 0.675: 0.25 m
    assert graph_of(GeometricLayer(V, 0, 0.0, nav_points=CELL, obstacle_points=near)).n_nodes == 0
    g = graph_of(GeometricLayer(V, 0, 0.0, nav_points=CELL, obstacle_points=far))
    np.testing.assert_allclose(node_positions(g), [NODE])


def test_cylinder_check_ignores_obstacles_above_the_agent_height() -> None:
    shelf = slab((0.55, 0.65), (0.0, 1.0), (1.3, 1.8))  # 0.15 m away but above 0.025 + 1.2 m
    g = graph_of(GeometricLayer(V, 0, 0.0, nav_points=CELL, obstacle_points=shelf))
    assert g.n_nodes == 1
    low = slab((0.55, 0.65), (0.0, 1.0), (1.1, 1.2))  # inside the band: rejected
    assert graph_of(GeometricLayer(V, 0, 0.0, nav_points=CELL, obstacle_points=low)).n_nodes == 0


def test_sparse_cells_are_denoised() -> None:
    speck = floor_patch((0.3, 0.35), (0.3, 0.4))  # 2 voxels of the 36 a cell holds
    assert graph_of(GeometricLayer(V, 0, 0.0, nav_points=speck)).n_nodes == 0


def test_edge_through_the_doorway_exists_and_none_crosses_the_wall() -> None:
    g = graph_of(door_room())
    assert len(np.unique(g.components()[g.node_ids()])) == 1
    y = crossing_y(g, 3.05)
    assert len(y) > 0
    r = g.config.edge_clearance_m
    assert y.min() >= 1.5 + r - V and y.max() <= 2.5 - r + V  # only through the door, with clearance


def test_no_edge_through_a_solid_wall() -> None:
    g = graph_of(solid_wall_room())
    assert len(crossing_y(g, 3.05)) == 0
    assert len(np.unique(g.components()[g.node_ids()])) == 2


def test_no_edge_across_unobserved_floor() -> None:
    nav = without(floor_patch((0.0, 3.0), (0.0, 2.0)), (1.4, 1.9), (0.0, 2.0))  # 0.5 m unseen strip
    g = graph_of(GeometricLayer(V, 0, 0.0, nav_points=nav))
    assert len(crossing_y(g, 1.65)) == 0
    assert len(np.unique(g.components()[g.node_ids()])) == 2


def test_edges_respect_length_and_height_limits() -> None:
    g = graph_of(door_room())
    e = g.edges()
    d = g.positions[e[:, 0]] - g.positions[e[:, 1]]
    assert np.linalg.norm(d, axis=1).max() <= 1.0 + 1e-9
    w = np.array([g.neighbors(int(i))[int(j)] for i, j in e])
    np.testing.assert_allclose(w, np.linalg.norm(d, axis=1))


def staircase(n_steps: int = 6, rise: float = 0.15, run: float = 0.3) -> GeometricLayer:
    """Steps along +x (y in [0, 1)): treads are nav + stair voxels, risers obstacle voxels."""
    treads, risers = [], []
    for k in range(n_steps):
        z = k * rise
        treads.append(slab((k * run, (k + 1) * run), (0.0, 1.0), (z, z + V)))
        if k:
            risers.append(slab((k * run, k * run + V), (0.0, 1.0), (z - rise + V, z)))
    nav = np.concatenate(treads)
    riser = np.concatenate(risers)
    # the mapper sees the tilted stair surface as obstacle-ish geometry too: a thin band above each tread
    above = np.concatenate([t + np.array([0.0, 0.0, 0.2]) for t in treads])
    return GeometricLayer(V, 0, 0.0, nav_points=nav, obstacle_points=np.concatenate([riser, above]), stair_points=nav)


def test_stair_nodes_are_kept_and_connect_bottom_to_top() -> None:
    layer = staircase()
    g = graph_of(layer)
    ids = g.node_ids()
    assert len(ids) > 0 and all(g.is_stair(int(i)) for i in ids)
    z = g.positions[ids, 2]
    assert z.min() < 0.1 and z.max() > 0.7
    assert len(np.unique(g.components()[ids])) == 1
    assert graph_of(layer, stair_exempt=False).n_nodes == 0


def test_a_wall_beside_the_flight_still_blocks_stair_nodes_and_edges() -> None:
    """The stair exemption waives the flight's own low steps, not a tall wall along its side:
    no node within the agent radius of the wall, no edge from the flight through it to the
    corridor beyond (at the height of the top tread, like the floor above beside a stairwell)."""
    stairs = staircase()  # y in [0, 1), treads up to z = 0.75
    wall = slab((0.0, 1.8), (1.0, 1.05), (0.0, 2.0))
    corridor = slab((0.0, 1.8), (1.05, 2.0), (0.75, 0.75 + V))
    layer = GeometricLayer(
        V, 0, 0.0, nav_points=np.concatenate([stairs.nav_points, corridor]),
        obstacle_points=np.concatenate([stairs.obstacle_points, wall]), stair_points=stairs.stair_points,
    )  # fmt: skip
    g = graph_of(layer)
    pos = g.positions[g.node_ids()]
    on_flight = pos[:, 1] < 1.0
    assert on_flight.any() and (pos[~on_flight, 1] > 1.05).any()
    assert (1.0 - pos[on_flight, 1] > GraphConfig().agent_radius_m).all()  # clear of the wall
    e = g.edges()
    crossing = (g.positions[e[:, 0], 1] < 1.0) != (g.positions[e[:, 1], 1] < 1.0)
    assert not crossing.any()
    z = g.positions[g.node_ids()[on_flight], 2]
    assert z.min() < 0.1 and z.max() > 0.7  # the steps themselves are still exempt, bottom to top


def test_the_staircase_joins_two_floors() -> None:
    """Floor 0 holds the hall and the flight (treads 0.15 m apart up to z = 0.75); floor 1
    only the landing at z = 0.9 beyond the top tread, with no stair voxels of its own."""
    stairs = staircase()
    hall = floor_patch((-1.5, 0.0), (0.0, 1.0))
    lower = GeometricLayer(
        V, 0, 0.0, nav_points=np.concatenate([hall, stairs.nav_points]),
        obstacle_points=stairs.obstacle_points, stair_points=stairs.stair_points,
    )  # fmt: skip
    landing = floor_patch((1.8, 3.0), (0.0, 1.0), z=0.9)
    upper = GeometricLayer(V, 1, 0.9, nav_points=landing)
    g = WaypointGraph()
    g.update(lower)
    g.update(upper)
    cross = [(int(i), int(j)) for i, j in g.edges() if g.floor_of(int(i)) != g.floor_of(int(j))]
    assert cross and all(g.is_stair(i) or g.is_stair(j) for i, j in cross)
    assert len(partition(g)) == 1
    assert signature(g) == signature(both_floors(lower, upper))
    apart = GeometricLayer(V, 1, 2.0, nav_points=floor_patch((1.8, 3.0), (0.0, 1.0), z=2.0))  # 1.25 m above
    far = both_floors(lower, apart)
    assert len(partition(far)) == 2


def both_floors(a: GeometricLayer, b: GeometricLayer) -> WaypointGraph:
    g = WaypointGraph()
    g.update(b)
    g.update(a)
    return g


def test_incremental_updates_equal_a_full_rebuild() -> None:
    nav, obstacles = house()
    layers = reveal_stream(nav, obstacles, house_path(0.5)[:24], radius=3.0)
    g = WaypointGraph()
    for layer in layers:
        g.update(layer)
        g.components()  # labels are then carried across updates, not recomputed
    full = graph_of(layers[-1])
    assert g.n_nodes > 100 and g.n_edges > 1000
    assert signature(g) == signature(full)
    assert partition(g) == partition(full)


def test_incremental_update_handles_a_closing_door_and_removed_nodes() -> None:
    opened, closed = door_room(), solid_wall_room()
    door_wall = wall((3.0, 3.1), (1.5, 2.5))
    door_floor = floor_patch((3.0, 3.1), (1.5, 2.5))
    g = WaypointGraph()
    g.update(opened)
    before = g.n_nodes
    g.update(
        GeometricLayer(
            V,
            0,
            0.0,
            nav_points=closed.nav_points,
            obstacle_points=closed.obstacle_points,
            dirty_points=np.concatenate([door_wall, door_floor]),
        )
    )
    assert g.n_nodes < before
    assert signature(g) == signature(graph_of(closed))
    assert len(partition(g)) == 2
    g.update(
        GeometricLayer(
            V,
            0,
            0.0,
            nav_points=opened.nav_points,
            obstacle_points=opened.obstacle_points,
            dirty_points=np.concatenate([door_wall, door_floor]),
        )
    )
    assert signature(g) == signature(graph_of(opened))


def test_update_without_dirty_points_changes_nothing() -> None:
    g = graph_of(door_room())
    before = signature(g)
    u = g.update(door_room())
    assert (u.nodes_added, u.nodes_removed, u.pairs_checked) == (0, 0, 0)
    assert signature(g) == before


def test_rebuild_ignores_dirty_points() -> None:
    g = graph_of(door_room())
    g.rebuild(solid_wall_room())
    assert signature(g) == signature(graph_of(solid_wall_room()))


def test_segment_is_free_and_nearest_node() -> None:
    g = graph_of(door_room())
    assert g.segment_is_free(np.array([2.5, 2.0, 0.025]), np.array([3.5, 2.0, 0.025]), floor=0)
    assert not g.segment_is_free(np.array([2.5, 0.5, 0.025]), np.array([3.5, 0.5, 0.025]), floor=0)
    i = g.nearest_node(np.array([1.0, 1.0, 0.0]))
    assert i is not None and np.linalg.norm(g.position(i)[:2] - [1.0, 1.0]) < 0.3
    assert g.nearest_node(np.array([50.0, 50.0, 0.0]), max_distance=1.0) is None


def test_from_edges_and_networkx_copy() -> None:
    g = WaypointGraph.from_edges(np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0]]), [(0, 1), (1, 2)])
    nxg = g.to_networkx()
    assert nxg.number_of_nodes() == 3 and nxg.number_of_edges() == 2
    assert nxg.edges[0, 1]["weight"] == pytest.approx(1.0)
    with pytest.raises(ConfigError):
        WaypointGraph.from_edges(np.zeros((2, 3)), [(0, 5)])


def test_bad_layers_and_configs_raise() -> None:
    with pytest.raises(ConfigError):
        WaypointGraph().update(GeometricLayer(0.0, 0, 0.0))
    with pytest.raises(ConfigError):
        WaypointGraph().update(GeometricLayer(V, 0, 0.0, nav_points=np.zeros((4, 2))))
    with pytest.raises(ConfigError):
        GraphConfig(node_voxel_m=0.0)


def test_components_follow_added_edges_across_updates() -> None:
    room = door_room()
    seen = room.nav_points[:, 0] < 2.7  # node cells are 0.3 m: x = 2.7 is a cell border
    first = GeometricLayer(V, 0, 0.0, nav_points=room.nav_points[seen])
    g = WaypointGraph()
    g.update(first)
    assert len(partition(g)) == 1
    island = floor_patch((4.5, 5.4), (0.3, 1.2))  # a patch seen through the door, not yet connected
    second = GeometricLayer(V, 0, 0.0, nav_points=np.concatenate([first.nav_points, island]), dirty_points=island)
    g.update(second)
    assert g._labels is not None  # only edges were added: labels were carried, not recomputed
    assert partition(g) == partition(graph_of(second)) and len(partition(g)) == 2
    g.update(
        GeometricLayer(
            V, 0, 0.0, nav_points=room.nav_points, obstacle_points=room.obstacle_points,
            dirty_points=np.concatenate([room.nav_points[~seen], room.obstacle_points]),
        )
    )  # fmt: skip
    assert partition(g) == partition(graph_of(room)) and len(partition(g)) == 1
