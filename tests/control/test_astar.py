"""A* on hand-made graphs with known shortest paths, and on a map-built graph."""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest
from control_scenes import door_room_graph

from hsgm.control.astar import astar, astar_nodes, edge_key
from hsgm.control.config import AStarConfig
from hsgm.mapping.waypoint_graph import WaypointGraph

# 0 (0,0) - 1 (1,0) - 2 (2,0) - 3 (3,0) along the bottom, plus a detour 0 - 4 (1,2) - 3
# and a shortcut 1 - 5 (2, 0.5) - 3 that is longer than 1-2-3.
POS = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0], [1, 2, 0], [2, 0.5, 0], [10, 10, 0], [11, 10, 0]])
EDGES = [(0, 1), (1, 2), (2, 3), (0, 4), (4, 3), (1, 5), (5, 3), (6, 7)]


@pytest.fixture()
def graph() -> WaypointGraph:
    return WaypointGraph.from_edges(POS, EDGES)


def test_known_shortest_path(graph: WaypointGraph) -> None:
    r = astar(graph, np.array([0.1, 0.1, 0.0]), np.array([3.0, 0.2, 0.0]))
    assert r.reachable and r.reason == ""
    assert r.nodes == (0, 1, 2, 3)
    assert r.cost == pytest.approx(3.0)
    np.testing.assert_allclose(r.points, POS[[0, 1, 2, 3]])
    assert (r.start_node, r.goal_node) == (0, 3)
    assert r.goal_snap_m == pytest.approx(0.2)


def test_blocked_edge_takes_the_next_best_path(graph: WaypointGraph) -> None:
    r = astar_nodes(graph, 0, 3, blocked_edges={edge_key(2, 1)})
    assert r.nodes == (0, 1, 5, 3)
    assert r.cost == pytest.approx(1.0 + 2 * math.hypot(1.0, 0.5))


def test_disconnected_goal_is_unreachable(graph: WaypointGraph) -> None:
    r = astar_nodes(graph, 0, 6)
    assert not r.reachable and r.nodes == () and math.isinf(r.cost) and r.reason
    assert r.expanded == 6  # every node of the start's component was popped: no pop limit
    far = astar(graph, POS[0], POS[6], AStarConfig(max_goal_snap_m=1.0))
    assert not far.reachable and "goal" in far.reason
    nowhere = astar(graph, np.array([50.0, 50.0, 0.0]), POS[3])
    assert not nowhere.reachable and "start" in nowhere.reason


def test_goal_in_another_component_snaps_to_the_nearest_reachable_node(graph: WaypointGraph) -> None:
    r = astar(graph, POS[0], POS[6])
    assert r.reachable and r.goal_node == 4  # (1, 2) is the start component's node nearest (10, 10)
    assert r.goal_snap_m == pytest.approx(math.hypot(9.0, 8.0))


def test_matches_dijkstra_on_a_map_built_graph() -> None:
    g = door_room_graph()
    nxg = g.to_networkx()
    ids = g.node_ids()
    rng = np.random.default_rng(3)
    for a, b in rng.choice(ids, size=(10, 2)):
        r = astar_nodes(g, int(a), int(b))
        assert r.reachable
        assert r.cost == pytest.approx(nx.dijkstra_path_length(nxg, int(a), int(b)), rel=1e-9)
        assert np.sum(np.linalg.norm(np.diff(r.points, axis=0), axis=1)) == pytest.approx(r.cost)


def test_the_path_begins_on_the_agents_side_of_a_wall_not_at_the_nearest_node() -> None:
    g = door_room_graph()  # wall at x in [3.0, 3.1), door at y in [1.5, 2.5)
    agent, goal = np.array([3.14, 0.6, 0.0]), np.array([5.5, 0.6, 0.0])
    nearest = g.nearest_node(agent)
    assert nearest is not None and g.position(nearest)[0] < 3.0  # across the wall, 0.34 m away
    r = astar(g, agent, goal)
    assert r.reachable and g.position(r.nodes[0])[0] > 3.1  # east of the wall, with the agent
    leg = float(np.linalg.norm(r.points[0] - agent))
    assert leg <= AStarConfig().start_radius_m and leg + r.cost < 2.6  # straight east, not through the door
    paper = astar(g, agent, goal, AStarConfig(start_radius_m=0.01))  # only the nearest node: the paper's start
    assert paper.nodes[0] == nearest and paper.cost > 4.0  # west of the wall, round through the door
    other = astar(g, agent, goal, blocked_starts={r.nodes[0]})
    assert other.reachable and other.nodes[0] != r.nodes[0] and g.position(other.nodes[0])[0] > 3.1
