"""Stair clustering details the climb needs: hysteresis, tread fill, railings; open-space waypoints."""

from __future__ import annotations

import numpy as np
from decision_scenes import V, flight_grid, floor_patch

from hsgm.mapping.columns import NO_MAX
from hsgm.mapping.config import StairConfig
from hsgm.mapping.layers import GeometricLayer
from hsgm.mapping.local_waypoints import local_waypoints
from hsgm.mapping.stairs import stair_cells
from hsgm.mapping.waypoint_graph import WaypointGraph
from hsgm.types import Pose

CFG = StairConfig()
RUN, RISE = 8, 4  # 0.4 m treads (two 0.2 m cells, one of them with no tilted voxel), 0.2 m risers


def _flight(steps: int = 8, skip: tuple[int, ...] = (), k0: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """A flight rising along +i from row 4, 10 columns wide (see `flight_grid`)."""
    return flight_grid((120, 80), 4, k0, steps, RUN, RISE, skip)


def test_tilt_free_middles_of_deep_treads_join_the_flight() -> None:
    tilt, up_top = _flight()
    cells = stair_cells(tilt, up_top, 4, V, CFG)
    tilt_free = np.zeros_like(cells)
    tilt_free[[4 + s * RUN + 4 for s in range(8)], 30:40] = True  # 0.2 m past each nosing: no tilted voxel
    assert cells[tilt_free].all()
    assert not cells[:, :28].any() and not cells[:, 42:].any()  # the flight's width, give or take a cell


def test_a_confirmed_flight_survives_a_view_with_a_height_gap() -> None:
    full, up_top = _flight()
    confirmed = stair_cells(full, up_top, 4, V, CFG)
    assert confirmed.any()
    gappy, _ = _flight(skip=(3, 4))  # two risers unseen: the upper steps seen apart, 1.0 m up
    upper = np.s_[4 + 5 * RUN : 4 + 8 * RUN, 30:40]
    assert confirmed[upper].all()
    assert not stair_cells(gappy, up_top, 4, V, CFG)[upper].any()  # first seen like this: no flight
    again = stair_cells(gappy, up_top, 4, V, CFG, confirmed=confirmed)
    assert again[upper].all() and (again >= confirmed).all()  # ... but a known one stays


def test_a_confirmed_flight_goes_when_its_plane_test_fails() -> None:
    full, up_top = _flight()
    confirmed = stair_cells(full, up_top, 4, V, CFG)
    flat = full.copy()
    flat[:, 2] = 6  # the same columns now hold one flat edge 0.3 m up: no inclined plane
    flat_top = np.where(up_top != NO_MAX, 6, NO_MAX).astype(np.int16)
    assert not stair_cells(flat, flat_top, 4, V, CFG, confirmed=confirmed).any()


def test_a_confirmed_flight_goes_when_its_treads_leave_the_floor_in_one_bound() -> None:
    full, up_top = _flight()
    confirmed = stair_cells(full, up_top, 4, V, CFG)
    lifted, lifted_top = _flight(k0=5)  # the same plane, its lowest tread 0.45 m up: a sofa's seat, a table
    assert not stair_cells(lifted, lifted_top, 4, V, CFG).any()  # never a flight when first seen so ...
    assert not stair_cells(lifted, lifted_top, 4, V, CFG, confirmed=confirmed).any()  # ... nor once confirmed


def test_a_railing_above_a_descending_flight_does_not_spoil_it() -> None:
    tilt, up_top = _flight(k0=-8 * RISE - 1)  # the flight goes down from this floor
    rail_j = 40  # the railing around the opening, beside the flight's edge, 0.9 m above the floor
    rail = [(i, rail_j, k) for i in range(4, 4 + 8 * RUN) for k in (17, 18)]
    up_top[4 : 4 + 8 * RUN, rail_j] = 18
    posts = [(i, rail_j, k) for i in range(4, 4 + 8 * RUN, 18) for k in range(14, 17)]
    both = np.concatenate([tilt, np.array(rail + posts, dtype=np.int64)])
    cells = stair_cells(both, up_top, 4, V, CFG)
    assert cells[4 : 4 + 8 * RUN, 31:39].mean() > 0.9


def test_open_space_far_from_any_obstacle_still_has_waypoints() -> None:
    nav = floor_patch((0.0, 8.0), (0.0, 8.0))  # no wall within the 2 m obstacle band anywhere
    layer = GeometricLayer(V, 0, 0.0, nav_points=nav, obstacle_points=np.zeros((0, 3)))
    g = WaypointGraph()
    g.update(layer)
    agent = Pose(np.array([4.0, 4.0, 0.0]), 0.0)
    wps = local_waypoints(layer.nav_points, layer, agent, g)
    assert len(wps) >= 4
    d = [float(np.linalg.norm(w.position[:2] - agent.position[:2])) for w in wps]
    assert min(d) >= 0.3 and max(d) <= 3.0
