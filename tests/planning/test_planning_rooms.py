"""Rooms of the mapped floor (cut at doorways), the room an instruction names for its goal, and
where the final landmark counts as reached: in sight of its box, not behind a wall or round it."""

from __future__ import annotations

import numpy as np
from planning_builders import instance, make_context, two_rooms

from hsgm.mapping.layers import SemanticInstance
from hsgm.planning import STOP, HeuristicPlanner, PlannerAction, decompose
from hsgm.planning.frontier import frontier_map
from hsgm.planning.goal import final_goal
from hsgm.planning.heuristic import HeuristicConfig
from hsgm.planning.rooms import instance_room_types, room_map

WP = PlannerAction.to_waypoint


def test_the_doorway_parts_two_rooms_and_no_cell_crosses_the_wall() -> None:
    fm = frontier_map(two_rooms())
    assert fm is not None
    rooms = room_map(fm)
    assert rooms is not None
    left, right = rooms.rooms_at(np.array([[-1.5, 0.5], [1.5, 0.5]]))
    assert left > 0 and right > 0 and left != right
    beside_wall = rooms.rooms_at(np.array([[-0.1, 0.3], [0.35, 0.3], [-2.9, 1.9], [3.1, 1.9]]))
    assert beside_wall.tolist() == [left, right, left, right]
    assert set(np.unique(rooms.labels[fm.navigable]).tolist()) == {left, right}


def test_an_object_shares_the_room_types_of_the_typical_objects_beside_it() -> None:
    fm = frontier_map(two_rooms())
    assert fm is not None
    rooms = room_map(fm)
    assert rooms is not None
    objects = [instance(1, "bed", (2.0, 1.0)), instance(2, "cabinet", (2.6, 0.3)), instance(3, "cabinet", (-2.0, 1.0))]
    types = instance_room_types(rooms, objects)
    assert types == {1: {"bedroom"}, 2: {"bedroom"}, 3: frozenset()}


def test_the_goal_is_the_instance_in_the_room_the_instruction_names() -> None:
    near, in_bedroom = instance(1, "cabinet", (-0.3, 0.3)), instance(2, "cabinet", (2.6, 0.3))
    objects = [near, in_bedroom, instance(3, "bed", (2.0, 1.5))]
    points = [(-1.0, 1.0), (1.0, 1.7)]

    def goal_of(text: str) -> str:
        ctx = make_context(text, pose=(-2.9, 0.2, 0.0), points=points, objects=objects, geometric=two_rooms())
        return HeuristicPlanner(HeuristicConfig(start_exclude_m=1.0)).decide(ctx).thought  # rooms 3 m long

    assert "cabinet #1" in goal_of("Stop near the cabinet.")  # the nearer one
    assert "cabinet #2" in goal_of("Stop near the cabinet in the bedroom.")


def test_the_goal_lies_in_the_room_named_or_last_entered() -> None:
    def room_of(text: str) -> str | None:
        goal = final_goal(tuple(decompose(text)))
        assert goal is not None, text
        return goal.room

    assert room_of("Stop near the cabinet in the bedroom.") == "bedroom"
    assert room_of("Walk through the doorway into the bedroom, and wait by the black cupboard.") == "bedroom"
    assert room_of("Enter the bedroom. Pass the bed, and stop near the tan cabinet.") == "bedroom"
    assert room_of("Enter the bedroom. Exit the bedroom and stop at the table.") is None
    assert room_of("Enter the kitchen, go through the door and stop at the table.") is None
    assert room_of("Go up the stairs into the bedroom and stop at the table.") == "bedroom"
    assert room_of("Enter the bedroom, go up the stairs and stop at the table.") is None
    assert room_of("Walk past the sofa and stop near the cabinet.") is None


def test_the_agent_commits_to_a_goal_only_in_its_room_until_late() -> None:
    text = "Walk into the bedroom and stop near the cabinet."
    in_living_room = instance(1, "cabinet", (-0.3, 0.3))
    bed, in_bedroom = instance(3, "bed", (2.0, 1.5)), instance(2, "cabinet", (2.6, 0.3))
    planner = HeuristicPlanner(HeuristicConfig(start_exclude_m=1.0))

    def thought(objects: list[SemanticInstance], step: int = 10) -> str:
        ctx = make_context(text, pose=(-2.9, 0.2, 0.0), points=[(-1.0, 1.0), (1.0, 1.7)], objects=objects,
                           geometric=two_rooms(), step=step, max_steps=500)
        return planner.decide(ctx).thought

    assert "final landmark" not in thought([in_living_room, bed])  # the bedroom is mapped; no cabinet in it yet
    assert "final landmark" not in thought([in_living_room])  # no bedroom is mapped yet
    assert "cabinet #2" in thought([in_living_room, bed, in_bedroom])
    assert "final landmark cabinet #1" in thought([in_living_room, bed], step=400)  # late: the best there is


def test_a_cabinet_against_the_wall_is_not_reached_from_the_room_behind_it() -> None:
    fm = frontier_map(two_rooms())
    assert fm is not None
    cabinet = instance(1, "cabinet", (0.45, 0.5), size=0.3)  # in the right room, its back to the wall
    behind, before = (-0.4, 0.5), (1.2, 0.5)  # 0.7 m from its box either way
    assert fm.sees_box(np.array([behind, before]), cabinet.center, cabinet.extent).tolist() == [False, True]
    ctx = make_context("Stop near the cabinet.", pose=(*behind, 0.0), points=[(-1.0, 1.7), (1.0, 1.7)],
                       objects=[cabinet], geometric=two_rooms(), trajectory=np.array([[-2.9, 0.5, 0.0]]))
    decision = HeuristicPlanner().decide(ctx)
    assert decision.action == WP(2) and "behind a wall" in decision.thought  # round through the door
    there = make_context("Stop near the cabinet.", pose=(*before, 0.0), points=[(-1.0, 1.7)],
                         objects=[cabinet], geometric=two_rooms(), trajectory=np.array([[-2.9, 0.5, 0.0]]))
    assert HeuristicPlanner().decide(there).action == STOP


def test_at_the_edge_of_reach_the_agent_stops_rather_than_walk_round_to_the_far_side() -> None:
    chest = instance(1, "chest_of_drawers", (2.0, 1.0))  # box x in [1.7, 2.3], in the right room
    far_side = [(2.9, 1.0)]  # 0.6 m from the box, but round it
    ctx = make_context("Stop at the dresser.", pose=(0.6, 1.0, 0.0), points=far_side, objects=[chest],
                       geometric=two_rooms(), trajectory=np.array([[-2.9, 0.5, 0.0]]))
    decision = HeuristicPlanner().decide(ctx)
    assert decision.action == STOP and "no walk gets nearer" in decision.thought
