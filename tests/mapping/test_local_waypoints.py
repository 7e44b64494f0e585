"""Local waypoints A_curr (paper Algorithm 1) on synthetic layers."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from decision_scenes import V, floor_patch, slab, wall, without

from hsgm.errors import ConfigError
from hsgm.mapping.decision_config import LocalWaypointConfig
from hsgm.mapping.layers import GeometricLayer, SemanticInstance, SemanticLayer
from hsgm.mapping.local_waypoints import local_waypoints, relative_bearing
from hsgm.mapping.waypoint_graph import WaypointGraph
from hsgm.types import Pose

AGENT = Pose(np.array([3.0, 4.0, 0.0]), 0.0)  # facing +x


def split_room() -> GeometricLayer:
    """An 8 x 8 m room with outer walls, split by a solid wall at x in [4.9, 5.0)."""
    walls = [
        ((0.0, 8.0), (0.0, 0.1)),
        ((0.0, 8.0), (7.9, 8.0)),
        ((0.0, 0.1), (0.0, 8.0)),
        ((7.9, 8.0), (0.0, 8.0)),
        ((4.9, 5.0), (0.0, 8.0)),
    ]
    nav = floor_patch((0.0, 8.0), (0.0, 8.0))
    for x, y in walls:
        nav = without(nav, x, y)
    return GeometricLayer(V, 0, 0.0, nav_points=nav, obstacle_points=np.concatenate([wall(x, y) for x, y in walls]))


@pytest.fixture(scope="module")
def scene() -> tuple[GeometricLayer, WaypointGraph]:
    layer = split_room()
    g = WaypointGraph()
    g.update(layer)
    return layer, g


def obstacle_distance(p: np.ndarray, obstacles: np.ndarray) -> float:
    band = (obstacles[:, 2] >= p[2] - 0.05) & (obstacles[:, 2] <= p[2] + 1.2)
    return float(np.linalg.norm(obstacles[band, :2] - p[:2], axis=1).min())


def test_every_waypoint_respects_every_band_and_is_reachable(scene: tuple[GeometricLayer, WaypointGraph]) -> None:
    layer, g = scene
    wps = local_waypoints(layer.nav_points, layer, AGENT, g, config=LocalWaypointConfig(max_waypoints=None))
    assert len(wps) >= 8
    labels = g.components()
    agent_node = g.nearest_node(AGENT.position)
    assert agent_node is not None
    for w in wps:
        d_agent = np.linalg.norm(w.position[:2] - AGENT.position[:2])
        assert 0.3 <= d_agent <= 3.0
        assert 0.3 <= obstacle_distance(w.position, layer.obstacle_points) <= 2.0
        assert labels[w.node] == labels[agent_node]
        assert np.linalg.norm(g.position(w.node) - w.position) <= 0.75
        assert w.position[0] < 4.9  # nothing behind the solid wall, though it is within 3 m
        assert not w.visited and w.near_objects == ()
    assert [w.id for w in wps] == list(range(1, len(wps) + 1))


def test_points_behind_the_wall_pass_the_other_filters_without_reachability(
    scene: tuple[GeometricLayer, WaypointGraph],
) -> None:
    layer, g = scene
    cfg = LocalWaypointConfig(max_waypoints=None, require_reachable=False)
    wps = local_waypoints(layer.nav_points, layer, AGENT, g, config=cfg)
    assert any(w.position[0] > 5.0 for w in wps)


def test_waypoints_are_numbered_left_to_right(scene: tuple[GeometricLayer, WaypointGraph]) -> None:
    layer, g = scene
    wps = local_waypoints(layer.nav_points, layer, AGENT, g, config=LocalWaypointConfig(max_waypoints=None))
    bearing = relative_bearing(np.array([w.position for w in wps]), AGENT)
    assert np.all(np.diff(bearing) <= 1e-12)


def test_authors_variant_bands_and_heading_filter(scene: tuple[GeometricLayer, WaypointGraph]) -> None:
    layer, g = scene
    cfg = replace(LocalWaypointConfig.authors(), max_waypoints=None)
    wps = local_waypoints(layer.nav_points, layer, AGENT, g, config=cfg)
    assert wps
    bearing = np.degrees(np.abs(relative_bearing(np.array([w.position for w in wps]), AGENT)))
    assert bearing.max() <= 75.0
    d = np.linalg.norm(np.array([w.position[:2] for w in wps]) - AGENT.position[:2], axis=1)
    assert d.min() >= 0.4


def test_only_the_views_points_make_waypoints(scene: tuple[GeometricLayer, WaypointGraph]) -> None:
    layer, g = scene
    ahead = layer.nav_points[layer.nav_points[:, 0] > AGENT.position[0]]
    wps = local_waypoints(ahead, layer, AGENT, g, config=LocalWaypointConfig(max_waypoints=None))
    assert wps and all(w.position[0] > AGENT.position[0] for w in wps)
    assert local_waypoints(np.zeros((0, 3)), layer, AGENT, g) == ()


def sofa(x: float, y: float) -> SemanticInstance:
    return SemanticInstance(7, "sofa", np.array([x, y, 0.4]), np.array([0.4, 0.4, 0.8]), (90, 40, 40), 500, 3)


def test_semantic_filter_prefers_and_requires_points_near_objects(
    scene: tuple[GeometricLayer, WaypointGraph],
) -> None:
    layer, g = scene
    sem = SemanticLayer((sofa(3.0, 1.0),))  # by the wall at y = 0.1, south of the agent
    everything = local_waypoints(layer.nav_points, layer, AGENT, g, sem, LocalWaypointConfig(max_waypoints=None))
    near = [w for w in everything if w.near_objects == (7,)]
    assert 0 < len(near) < len(everything)
    for w in near:  # box edge within 1.5 m
        gap = np.maximum(np.abs(w.position[:2] - [3.0, 1.0]) - 0.2, 0.0)
        assert np.linalg.norm(gap) <= 1.5
    required = local_waypoints(layer.nav_points, layer, AGENT, g, sem, LocalWaypointConfig(semantic="require"))
    assert {tuple(w.position) for w in required} == {tuple(w.position) for w in near}
    capped = local_waypoints(layer.nav_points, layer, AGENT, g, sem, LocalWaypointConfig(max_waypoints=len(near)))
    assert {tuple(w.position) for w in capped} == {tuple(w.position) for w in near}
    off = local_waypoints(layer.nav_points, layer, AGENT, g, sem, LocalWaypointConfig(semantic="off"))
    assert all(w.near_objects == () for w in off)


def test_config_is_checked() -> None:
    with pytest.raises(ConfigError):
        LocalWaypointConfig(min_agent_m=3.0, max_agent_m=1.0)
    with pytest.raises(ConfigError):
        LocalWaypointConfig(semantic="maybe")  # type: ignore[arg-type]


def test_a_cell_whose_middle_is_blocked_still_offers_a_waypoint() -> None:
    """A 0.1 m post stands in the middle of the 1 m cell [3, 4) x [4, 5): the point nearest the
    cell's centroid is beside the post and fails the filters, but the rest of the cell is open
    floor, so the cell still gets a waypoint, clear of the post."""
    layer = split_room()
    post = wall((3.45, 3.55), (4.45, 4.55))
    layer = replace(layer, nav_points=without(layer.nav_points, (3.45, 3.55), (4.45, 4.55)),
                    obstacle_points=np.concatenate([layer.obstacle_points, post]))
    g = WaypointGraph()
    g.update(layer)
    agent = Pose(np.array([2.0, 2.5, 0.0]), np.pi / 4)  # the cell lies ~2 m ahead, left of the heading
    wps = local_waypoints(layer.nav_points, layer, agent, g, config=LocalWaypointConfig(max_waypoints=None))
    in_cell = [w.position for w in wps if 3.0 <= w.position[0] < 4.0 and 4.0 <= w.position[1] < 5.0]
    assert len(in_cell) == 1
    assert obstacle_distance(in_cell[0], post) >= LocalWaypointConfig().min_obstacle_m


def test_a_narrow_stairwell_still_offers_waypoints_up_its_flight() -> None:
    """Six 0.15 m steps (0.3 m runs) rise along +x between two walls 0.8 m apart: with a
    0.45 m obstacle band no tread point is far enough from both walls, yet the flight is the
    only way up, and the agent cylinder (0.2 m) fits its middle."""
    treads = np.concatenate([slab((0.3 * k, 0.3 * (k + 1)), (0.1, 0.9), (0.15 * k, 0.15 * k + V)) for k in range(6)])
    walls = np.concatenate([wall((-1.5, 1.8), (0.05, 0.1)), wall((-1.5, 1.8), (0.9, 0.95))])
    hall = floor_patch((-1.5, 0.0), (0.1, 0.9))
    layer = GeometricLayer(V, 0, 0.0, nav_points=np.concatenate([hall, treads]), obstacle_points=walls,
                           stair_points=treads)
    g = WaypointGraph()
    g.update(layer)
    agent = Pose(np.array([-1.0, 0.5, 0.0]), 0.0)  # in the hall, facing up the flight
    cfg = LocalWaypointConfig(min_obstacle_m=0.45)
    wps = local_waypoints(layer.nav_points, layer, agent, g, config=cfg)
    up = [w for w in wps if w.position[2] > 0.3]
    assert up, "no waypoint on the flight"
    assert all(obstacle_distance(w.position, walls) >= 0.2 for w in up)  # the agent radius clear of both walls
    assert not [w for w in wps if w.position[0] < -0.3]  # in the hall (every point nearer a wall) the band holds


def test_a_passage_narrower_than_the_obstacle_band_still_offers_waypoints_along_it() -> None:
    """A 0.56 m wide passage between a bed-like block and a wall, 4 m long: no point lies 0.3 m
    from both sides, so the band alone would leave the agent no waypoint at all (it turned in
    place until the step cap); the cylinder check still keeps every waypoint clear of both."""
    walls = np.concatenate([wall((0.0, 4.0), (0.0, 0.1)), wall((0.0, 4.0), (0.66, 0.76))])
    layer = GeometricLayer(V, 0, 0.0, nav_points=floor_patch((0.0, 4.0), (0.1, 0.66)), obstacle_points=walls)
    g = WaypointGraph()
    g.update(layer)
    agent = Pose(np.array([0.5, 0.38, 0.0]), 0.0)  # facing along the passage
    wps = local_waypoints(layer.nav_points, layer, agent, g)
    assert wps, "no waypoint in the passage"
    assert max(w.position[0] for w in wps) > 2.0  # they lead along it
    assert all(obstacle_distance(w.position, walls) >= g.config.agent_radius_m for w in wps)
    strict = local_waypoints(layer.nav_points, layer, agent, g, config=LocalWaypointConfig(min_obstacle_m=0.2))
    assert all(obstacle_distance(w.position, walls) >= 0.2 for w in strict)  # where the band can hold, it holds
