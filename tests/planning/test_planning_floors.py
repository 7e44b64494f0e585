"""Stairs direction and the ObjectNav floor switch, on hand-made geometric layers."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np
from planning_builders import instance, make_context, waypoints

from hsgm.mapping.layers import GeometricLayer
from hsgm.planning import STOP, DecisionContext, HeuristicPlanner, PlannerAction
from hsgm.planning.floors import stair_distances, stairs_direction
from hsgm.planning.heuristic import HeuristicConfig

WP = PlannerAction.to_waypoint


def _floor_with_stairs(rise: float) -> GeometricLayer:
    """A flat floor over x in [-3, 2] and a flight of stairs over x in [2, 4] rising by `rise` (m)."""
    xs, ys = np.meshgrid(np.arange(-3.0, 2.0, 0.1), np.arange(-1.0, 1.0, 0.1))
    floor = np.c_[xs.ravel(), ys.ravel(), np.zeros(xs.size)]
    sx, sy = np.meshgrid(np.arange(2.0, 4.0, 0.1), np.arange(-0.5, 0.5, 0.1))
    stairs = np.c_[sx.ravel(), sy.ravel(), rise * (sx.ravel() - 2.0) / 2.0]
    return GeometricLayer(0.1, 0, 0.0, nav_points=np.vstack([floor, stairs]), stair_points=stairs)


def test_stairs_direction_and_distance() -> None:
    assert stairs_direction(_floor_with_stairs(1.4)) == 1.0
    assert stairs_direction(_floor_with_stairs(-1.4)) == -1.0
    assert stairs_direction(GeometricLayer(0.1, 0, 0.0)) is None
    d = stair_distances(_floor_with_stairs(1.4), np.array([[0.0, 0.0, 0.0], [3.0, 0.0, 0.5]]))
    assert abs(d[0] - 2.0) < 0.06
    assert d[1] < 0.06


def _objectnav_ctx(**kw: Any) -> DecisionContext:
    return make_context(
        "Navigate to the target object bed and get as close to it as possible.",
        task="objectnav", object_goal="bed", points=[(-2.0, 0.0), (2.5, 0.0, 0.35)],
        geometric=_floor_with_stairs(1.4), episode_id="on", **kw,
    )  # fmt: skip


def test_objectnav_takes_the_stairs_when_the_target_is_on_another_floor() -> None:
    upstairs_bed = [instance(1, "bed", (-1.0, 0.0), floor=1)]
    ctx = _objectnav_ctx(objects=upstairs_bed)
    decision = HeuristicPlanner().decide(ctx)
    assert decision.action == WP(2) and "stairs" in decision.thought


def test_objectnav_explores_this_floor_before_the_stairs() -> None:
    ctx = _objectnav_ctx()
    assert "exploring" in HeuristicPlanner().decide(ctx).thought
    impatient = HeuristicPlanner(HeuristicConfig(objectnav_floor_decisions=0))
    assert impatient.decide(ctx).action == WP(2)


def test_go_up_the_stairs_heads_for_the_mapped_stair_surface() -> None:
    geo = _floor_with_stairs(1.4)
    ctx = make_context("Go up the stairs.", points=[(-2.0, 1.0), (1.5, 0.0)], geometric=geo)
    assert HeuristicPlanner().decide(ctx).action == WP(2)


def test_objectnav_target_seen_through_the_stairwell_is_on_another_floor() -> None:
    below = instance(1, "bed", (-2.5, 0.0))
    below = replace(below, center=np.array([-2.5, 0.0, -2.4]))  # mapped from here, but a storey down
    decision = HeuristicPlanner().decide(_objectnav_ctx(objects=[below]))
    assert "not on this floor" in decision.thought
    here = HeuristicPlanner().decide(_objectnav_ctx(objects=[instance(1, "bed", (-2.5, 0.0))]))
    assert here.action == WP(1) and "seen" in here.thought


def test_objectnav_does_not_settle_far_from_an_unreachable_target() -> None:
    ctx = _objectnav_ctx(objects=[instance(1, "bed", (0.0, 2.5), size=1.0)], wps=waypoints([(0.0, -1.0), (1.0, 0.5)]))
    assert HeuristicPlanner().decide(ctx).action != STOP  # 2 m from its box, no waypoint nearer: look on
