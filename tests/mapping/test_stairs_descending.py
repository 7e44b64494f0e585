"""Going down stairs: a flight seen from above, its landing on the floor below, the switch near it."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pytest
from decision_scenes import V, flight_grid
from map_scenes import STAIR_X0, TOP

from hsgm.agent.views import nav_points_in_views
from hsgm.datasets.gt import follow
from hsgm.mapping.config import FloorConfig, MapConfig, StairConfig
from hsgm.mapping.hsgm_map import HSGMMap
from hsgm.mapping.local_waypoints import local_waypoints
from hsgm.mapping.stairs import stair_cells
from hsgm.mapping.waypoint_graph import WaypointGraph
from hsgm.scenes.samples import staircase
from hsgm.sim.env import NavEnv
from hsgm.types import FloatArray, Pose, VlnceAction

CFG = StairConfig(landing_reach_m=1.0)  # the landing growth is off by default; these tests switch it on
RUN, RISE, STEPS = 8, 4, 8  # 0.4 m treads, 0.2 m risers (5 cm voxels)
FOOT = 40  # row of the flight's first riser; rows below it are the landing
K_LOW = -STEPS * RISE - 1  # the lower floor, 1.65 m below this floor (the top tread is at -0.05 m)
REACH = round(CFG.landing_reach_m / V)


def _descending_flight(hidden: tuple[int, ...] = ()) -> tuple[np.ndarray, np.ndarray]:
    """A flight going down from this floor along -i (rows), 10 columns wide, onto a lower floor
    that spans rows 0..FOOT and columns 20..50. Tilted voxels on every riser except those of the
    steps in `hidden` (a flight seen from above hides its risers); up-facing tops everywhere."""
    tilt, up_top = flight_grid((160, 80), FOOT, K_LOW, STEPS, RUN, RISE, skip=hidden)
    up_top[:FOOT, 20:50] = K_LOW
    return tilt, up_top


def test_a_flight_going_down_is_found_when_the_risers_next_to_the_floor_are_hidden() -> None:
    tilt, up_top = _descending_flight(hidden=(5, 6, 7))  # the three steps below the floor's edge
    cells = stair_cells(tilt, up_top, 4, V, CFG)
    step6 = np.s_[FOOT + 6 * RUN : FOOT + 7 * RUN, 31:39]  # its tread 0.25 m below the floor
    assert cells[step6].all()
    assert cells[FOOT : FOOT + 5 * RUN, 31:39].all()
    no_reach = StairConfig(tread_reach_m=0.0, landing_reach_m=0.0)  # treads next to the floor not followed
    assert not stair_cells(tilt, up_top, 4, V, no_reach).any()


def test_the_landing_at_a_flights_foot_joins_it_up_to_the_reach() -> None:
    tilt, up_top = _descending_flight()
    up_top[FOOT - 12 : FOOT - 8, 42:46] = K_LOW + 15  # a table top 0.75 m above the landing
    cells = stair_cells(tilt, up_top, 4, V, CFG)
    assert cells[FOOT - REACH : FOOT, 30:40].all()  # 1 m of landing past the last step
    assert not cells[: FOOT - REACH - 1].any()  # and no farther
    assert not cells[FOOT - 12 : FOOT - 8, 42:46].any()  # the table is not level with the landing
    assert cells[FOOT - 6 : FOOT, 20:30].all()  # the landing is level beside the flight too
    off = stair_cells(tilt, up_top, 4, V, StairConfig(landing_reach_m=0.0))
    assert not off[: FOOT - 12].any()  # without it the map stops at the foot (plus the plane tolerance)


def test_the_landing_is_not_grown_over_a_floor_one_step_too_low() -> None:
    tilt, up_top = _descending_flight()
    up_top[: FOOT - 4, 20:50] = K_LOW - 8  # the floor drops 0.4 m a little past the foot
    cells = stair_cells(tilt, up_top, 4, V, CFG)
    assert cells[FOOT - 4 : FOOT, 30:40].all()
    assert not cells[: FOOT - 4].any()


# ---- the sample staircase, walked down with the real renderer and navmesh ----------------------

START = Pose(np.array([9.0, 1.5, TOP]), np.pi)  # on the upper floor, 0.52 m before the top step, facing down
GOAL = np.array([2.5, 1.5, 0.0])  # on the lower floor, 1.5 m past the flight's foot (x = 4.0)
PAST_FOOT = STAIR_X0 - 0.6  # landing points lie beyond this x: farther than the plane's tolerance alone reaches


@dataclass
class Step:
    pose: Pose
    floor: int  # active floor after the update
    switched: bool
    waypoints: list[FloatArray]
    landing_nodes: int  # nodes of the active floor's map on the lower floor past the foot
    landing_min_x: float  # the smallest x of those nodes (inf: none)
    landing_path: list[tuple[float, float, float, bool]] = field(default_factory=list)  # (x, y, z, stair)


def _landing_path(
    graph: WaypointGraph, floor: int, agent: FloatArray
) -> tuple[FloatArray, list[tuple[float, float, float, bool]]]:
    """Landing nodes of `floor` past the foot (N, 3), and the graph path from the agent's node to the
    farthest of them it reaches (x, y, z, is_stair per node; empty if none)."""
    import networkx as nx

    ids = graph.node_ids()
    pos = graph.positions[ids]
    on = ids[(np.array([graph.floor_of(int(i)) for i in ids]) == floor) & (np.abs(pos[:, 2]) < 0.1)
             & (pos[:, 0] < PAST_FOOT)]  # fmt: skip
    start = graph.nearest_node(agent, 0.5)
    if not len(on) or start is None:
        return graph.positions[on], []
    g = graph.to_networkx()
    reach = nx.single_source_dijkstra_path(g, start)
    ends = [int(i) for i in on if int(i) in reach]
    if not ends:
        return graph.positions[on], []
    end = min(ends, key=lambda i: graph.positions[i][0])
    path = []
    for n in reach[end]:
        x, y, z = (float(v) for v in graph.positions[n])
        path.append((x, y, z, graph.is_stair(n)))
    return graph.positions[on], path


@pytest.fixture(scope="module")
def descent() -> list[Step]:
    return walk_down()


def walk_down() -> list[Step]:
    """Drive the env along the navmesh's shortest path START -> GOAL, mapping every step."""
    env = NavEnv(staircase())
    env.reset(options={"pose": START})
    gt = follow(env.navmesh, START, GOAL)
    assert gt is not None
    hsgm, graph = HSGMMap(MapConfig(stairs=CFG)), WaypointGraph()
    steps: list[Step] = []
    actions = [a for a in gt.actions if a != VlnceAction.STOP]
    for k in range(len(actions) + 1):
        if k:
            env.step(actions[k - 1])
        obs = env.typed_observation()
        hsgm.update(obs)
        layer = hsgm.geometric()
        graph.update(layer)
        seen = nav_points_in_views(layer.nav_points, obs.views.values(), obs.pose.position, 3.5)
        wps = local_waypoints(seen, layer, obs.pose, graph)
        landing, path = _landing_path(graph, hsgm.active_floor, obs.pose.position)
        min_x = float(landing[:, 0].min()) if len(landing) else np.inf
        wp = [w.position for w in wps]
        steps.append(Step(obs.pose, hsgm.active_floor, hsgm.floor_switched, wp, len(landing), min_x, path))
    return steps


def test_from_high_up_the_flight_the_graph_reaches_the_landing_through_stair_nodes(descent: list[Step]) -> None:
    upper = descent[0].floor
    before_switch = [s for s in descent if s.floor == upper]
    high = [s for s in before_switch if s.pose.position[2] >= 0.75 * TOP and s.landing_path]
    assert high, "no landing node reachable in G while the agent was in the top quarter of the flight"
    assert before_switch[-1].landing_path  # ... nor from its last step before the floor switch
    path = high[0].landing_path
    assert path[0][2] >= 0.75 * TOP - 0.3 and abs(path[-1][2]) < 0.1  # from the agent down to the lower floor
    assert STAIR_X0 - CFG.landing_reach_m - 0.5 <= path[-1][0] < PAST_FOOT  # past the foot, within the reach
    assert all(stair for *_, stair in path[1:])  # down the flight on stair nodes (the landing is stair too)
    landing_x = [s.landing_min_x for s in descent if s.floor == upper and s.landing_nodes]
    assert min(landing_x) >= STAIR_X0 - CFG.landing_reach_m - 0.5  # a bounded strip, not the whole floor below


def test_local_waypoints_lead_down_the_flight_to_its_last_treads(descent: list[Step]) -> None:
    first = descent[0]
    down = [w for w in first.waypoints if w[0] < STAIR_X0 + 16 * 0.28 and w[2] < TOP - 0.5]
    assert down, f"no waypoint down the flight from the top: {first.waypoints}"
    upper = first.floor
    below = FloorConfig().platform_max_below_m  # from there the floor below is a platform: the map switches
    low = [w for s in descent if s.floor == upper for w in s.waypoints if w[2] <= below and w[0] < STAIR_X0 + 4 * 0.28]
    assert low, "no local waypoint on the flight's last treads or its foot before the floor switch"


def test_walking_down_switches_to_the_lower_floor_from_the_last_treads(descent: list[Step]) -> None:
    switches = [s for s in descent if s.switched]
    assert len(switches) == 1
    s = switches[0]
    below = FloorConfig().platform_max_below_m  # the floor below is a platform this far under the feet
    assert s.floor != descent[0].floor and 0.1 < s.pose.position[2] <= below + 0.02
    assert s.pose.position[0] < STAIR_X0 + 4 * 0.28  # on one of the last four treads (0.28 m runs)
    assert descent[-1].floor == s.floor
