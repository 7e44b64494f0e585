"""The heuristic planner on instructions that take the stairs, and its memory of failed
choices, on hand-made geometric layers (world frame, metres)."""

from __future__ import annotations

from typing import Any

import numpy as np
from planning_builders import make_context, waypoints

from hsgm.mapping.layers import GeometricLayer
from hsgm.planning import STOP, DecisionContext, HeuristicPlanner, PlannerAction
from hsgm.planning.frontier import frontier_map, without_visited

WP = PlannerAction.to_waypoint
UP = "Walk past the sofa. Go up the stairs. Stop at the bed."  # subtasks: pass / stairs / stop


def _floor_with_flight(rise: float = 2.8) -> GeometricLayer:
    """A floor over x in [-3, 2) and a flight over x in [2, 6) rising by `rise` (m) along +x."""
    xs, ys = np.meshgrid(np.arange(-3.0, 2.0, 0.1) + 0.05, np.arange(-1.0, 1.0, 0.1) + 0.05)
    floor = np.c_[xs.ravel(), ys.ravel(), np.zeros(xs.size)]
    sx, sy = np.meshgrid(np.arange(2.0, 6.0, 0.1) + 0.05, np.arange(-0.5, 0.5, 0.1) + 0.05)
    stairs = np.c_[sx.ravel(), sy.ravel(), rise * (sx.ravel() - 2.0) / 4.0]
    return GeometricLayer(0.1, 0, 0.0, nav_points=np.vstack([floor, stairs]), stair_points=stairs)


def _ctx(text: str = UP, **kw: Any) -> DecisionContext:
    return make_context(text, episode_id="stairs", **kw)


def test_once_the_flight_is_mapped_the_subtasks_before_the_stairs_are_closed() -> None:
    points = [(-2.0, 0.0), (1.0, 0.5)]
    blind = _ctx(points=points)
    assert HeuristicPlanner().decide(blind).action != STOP  # no map: the directives lead on
    mapped = HeuristicPlanner().decide(_ctx(points=points, geometric=_floor_with_flight()))
    assert mapped.action == STOP and "stairs up are mapped" in mapped.thought


def test_the_walk_leads_to_the_foot_of_the_flight_not_under_its_top() -> None:
    # waypoint 1 stands on the floor under the flight's upper end, waypoint 2 before its foot
    ctx = _ctx(subtask_index=1, points=[(5.0, 0.0), (1.2, 0.0)], geometric=_floor_with_flight())
    decision = HeuristicPlanner().decide(ctx)
    assert decision.action == WP(2) and "to the stairs up" in decision.thought


def test_on_the_flight_the_waypoint_that_rises_most_is_taken() -> None:
    wps = waypoints([(1.0, 0.0, 0.0), (4.0, 0.0, 1.4), (3.2, 0.5, 0.84)])
    ctx = _ctx(subtask_index=1, pose=(2.6, 0.0, 0.0, 0.42), wps=wps, geometric=_floor_with_flight())
    decision = HeuristicPlanner().decide(ctx)
    assert decision.action == WP(2) and "on the stairs" in decision.thought


def test_the_stairs_subtask_is_closed_before_the_tracker_would_backtrack() -> None:
    planner = HeuristicPlanner()
    ctx = _ctx(subtask_index=1, points=[(1.2, 0.0)], geometric=_floor_with_flight(), subtask_steps=50)
    decision = planner.decide(ctx)
    assert decision.action == STOP and "still on the way up" in decision.thought
    last = _ctx("Go up the stairs.", points=[(1.2, 0.0)], geometric=_floor_with_flight(), subtask_steps=50)
    assert planner.decide(last).action == WP(1)  # the last subtask is never closed early


def test_once_up_a_turn_around_does_not_lead_back_down_the_flight() -> None:
    text = "Go up the stairs. Turn around. Stop at the bed."
    planner = HeuristicPlanner()
    planner.decide(_ctx(text, points=[(1.0, 0.0)]))  # the episode begins on the floor below (z = 0)
    # at the top, facing +x: waypoint 1 lies behind and down the flight (unvisited, so it would
    # score higher), waypoint 2 behind on the upper floor
    wps = waypoints([(4.5, 0.0, 1.9), (4.6, 0.6, 2.8)], visited=[False, True])
    top = _ctx(text, subtask_index=1, pose=(6.5, 0.0, 0.0, 2.8), wps=wps, floor_index=1)
    assert planner.decide(top).action == WP(2)


def test_the_room_at_the_head_of_the_stairs_is_entered_on_arrival() -> None:
    text = "Go up the stairs. Walk into the landing. Wait there."

    def landing_decision(x: float) -> str:
        planner = HeuristicPlanner()
        planner.decide(_ctx(text, points=[(1.0, 0.0)]))  # the episode begins on the floor below
        off = _ctx(text, pose=(6.5, 0.0, 0.0, 2.8), points=[(8.5, 0.0, 2.8)], floor_index=1)
        assert planner.decide(off).action == STOP  # off the flight: the stairs subtask is done
        later = _ctx(text, subtask_index=1, pose=(x, 0.0, 0.0, 2.8), points=[(x + 2.0, 0.0, 2.8)], floor_index=1)
        return planner.decide(later).action.label

    assert landing_decision(7.5) == STOP.label  # a metre on: in the landing the stairs led into
    assert landing_decision(11.0) != STOP.label  # 4.5 m on, the landing is not where it stands


def test_a_waypoint_the_agent_could_not_walk_to_is_not_chosen_again() -> None:
    planner = HeuristicPlanner()
    here = np.zeros((3, 3))
    wps = waypoints([(2.0, 0.0), (-2.0, 0.0)])
    first = planner.decide(make_context("Stop beside the fridge.", wps=wps, trajectory=here, episode_id="f"))
    assert first.action.waypoint is not None
    stuck = np.zeros((9, 3))  # six more steps, all on the spot: the follower failed
    again = planner.decide(make_context("Stop beside the fridge.", wps=wps, trajectory=stuck, episode_id="f"))
    assert again.action.waypoint is not None and again.action != first.action
    walked = np.r_[stuck, [[0.0, 0.5, 0.0], [0.0, 1.0, 0.0]]]  # a real walk keeps the choices open
    fresh = HeuristicPlanner()
    fresh.decide(make_context("Stop beside the fridge.", wps=wps, trajectory=here, episode_id="g"))
    after = fresh.decide(make_context("Stop beside the fridge.", wps=wps, trajectory=walked, episode_id="g"))
    assert after.action == first.action


def test_frontier_cells_beside_the_walked_path_are_dropped() -> None:
    fm = frontier_map(_floor_with_flight())
    assert fm is not None and len(fm.cells) > 0
    walked = np.array([[x, 0.0, 0.0] for x in np.arange(-3.0, 0.0, 0.25)])
    left = without_visited(fm, walked, radius_m=1.0).cells
    near = np.linalg.norm(left[:, None, :] - walked[None, :, :2], axis=2).min(axis=1)
    assert 0 < len(left) < len(fm.cells) and near.min() > 1.0
