"""The final-landmark goal and the frontier scores, on hand-made instructions and grids."""

from __future__ import annotations

import numpy as np
from planning_builders import instance, make_context, two_rooms, waypoints

from hsgm.mapping.layers import GeometricLayer
from hsgm.planning import STOP, HeuristicPlanner, PlannerAction, decompose
from hsgm.planning.chain import chain_links, match_chain
from hsgm.planning.frontier import frontier_cells, frontier_map, frontier_scores
from hsgm.planning.goal import final_goal
from hsgm.planning.grounding import colour_matches

WP = PlannerAction.to_waypoint
RED, WHITE = (176, 48, 44), (235, 235, 235)


def test_final_goal_is_the_last_landmark() -> None:
    goal = final_goal(tuple(decompose("Pass the sofa, turn left and stop beside the fridge.")))
    assert goal is not None and goal.directive.landmark == "appliances"
    assert goal.stairs_until == -1


def test_no_final_goal_for_rooms_doors_or_nothing() -> None:
    for text in ("Walk into the kitchen and wait there.", "Go left and wait just past the door.", "Turn left."):
        assert final_goal(tuple(decompose(text))) is None, text


def test_stairs_put_the_goal_on_another_floor() -> None:
    subs = tuple(decompose("Pass the green plant. Go up the stairs. Stop next to the green plant."))
    goal = final_goal(subs)
    assert goal is not None and goal.stairs_until == 1
    green = (40, 150, 40)
    plants = (instance(1, "plant", (2, 0), color=green), instance(2, "plant", (3, 0), color=green, floor=1))
    match = match_chain(chain_links(subs, goal.directive), plants, np.zeros(3), 0)
    assert match is not None and [i.id for i in match.instances if i is not None] == [1, 2]


def test_seen_final_landmark_is_headed_for_from_the_first_subtask() -> None:
    text = "Exit the bedroom, turn left and walk down the hall. Stop beside the silver fridge."
    fridge = [instance(5, "appliances", (-4.0, 0.0), color=(190, 192, 196))]
    ctx = make_context(text, points=[(2, 0), (0, 2), (-2, 0)], objects=fridge)
    assert not ctx.is_final_subtask
    assert HeuristicPlanner().decide(ctx).action == WP(3)
    plain = make_context(text.replace("silver ", ""), points=[(2, 0), (0, 2), (-2, 0)], objects=fridge)
    assert HeuristicPlanner().decide(plain).action == WP(3)  # the only fridge: the chain needs no colour
    late = make_context(text.replace("silver ", ""), subtask_index=2, points=[(2, 0), (0, 2), (-2, 0)], objects=fridge)
    assert HeuristicPlanner().decide(late).action == WP(3)
    walked = np.array([[0.0, 0.0, 0.0], [-3.0, 0.0, 0.0]])
    close = make_context(text, pose=(-3.0, 0.0, np.pi), points=[(-1, 0)], objects=fridge, trajectory=walked)
    assert HeuristicPlanner().decide(close).action == STOP  # 0.7 m from its box: stop every subtask


def test_a_repeated_category_is_grounded_in_the_instructions_order() -> None:
    text = "Walk past the cabinet. Then pass the green plant. Stop near the cabinet."
    objs = [instance(1, "cabinet", (-3.5, 0.0)), instance(2, "cabinet", (4.0, 0.0)),
            instance(3, "plant", (2.5, 0.0), color=(40, 150, 40))]  # fmt: skip
    start = np.array([[-6.0, 0.0, 0.0], [0.0, 0.0, 0.0]])  # came past cabinet 1, the plant lies ahead
    ctx = make_context(text, subtask_index=1, points=[(-2, 0), (2, 0)], objects=objs, trajectory=start)
    decision = HeuristicPlanner().decide(ctx)
    assert decision.action == WP(2) and "cabinet #2" in decision.thought


def test_an_instance_beside_the_start_is_not_the_goal() -> None:
    text = "Exit the bedroom and walk down the hall. Stop beside the fridge."
    fridge = [instance(5, "appliances", (1.5, 0.0))]  # 1.2 m from the start: goals lie farther
    ctx = make_context(text, points=[(1.0, 0.0), (-2.0, 0.0)], objects=fridge)
    assert "final landmark" not in HeuristicPlanner().decide(ctx).thought


def _corridor() -> GeometricLayer:
    """Navigable cells over x in [-3, 3), y in [-1, 1); walls close -x and both sides; +x is unknown."""
    xs, ys = np.meshgrid(np.arange(-3.0, 3.0, 0.1) + 0.05, np.arange(-1.0, 1.0, 0.1) + 0.05)
    nav = np.c_[xs.ravel(), ys.ravel(), np.zeros(xs.size)]
    wx = np.arange(-3.5, 3.0, 0.1)
    walls = np.concatenate([
        np.c_[wx, np.full_like(wx, -1.1), np.ones_like(wx)],
        np.c_[wx, np.full_like(wx, 1.1), np.ones_like(wx)],
        np.c_[np.full(20, -3.1), np.linspace(-1.0, 1.0, 20), np.ones(20)],
    ])  # fmt: skip
    return GeometricLayer(0.1, 0, 0.0, nav_points=nav, obstacle_points=walls)


def test_frontier_is_at_the_open_end_only() -> None:
    cells = frontier_cells(_corridor())
    assert len(cells) > 0 and np.all(cells[:, 0] > 2.5)
    score = frontier_scores(cells, np.array([[2.5, 0.0, 0.0], [-2.5, 0.0, 0.0]]))
    assert score[0] > 0.5 and score[1] == 0.0


def test_exploration_prefers_the_frontier() -> None:
    wps = waypoints([(2.0, 0.0), (-2.0, 0.0)], visited=[True, False])
    blind = make_context("Stop beside the fridge.", pose=(0, 0, np.pi), wps=wps)
    assert HeuristicPlanner().decide(blind).action == WP(2)  # no map: the unvisited one
    mapped = make_context("Stop beside the fridge.", pose=(0, 0, np.pi), wps=wps, geometric=_corridor())
    assert HeuristicPlanner().decide(mapped).action == WP(1)  # the open end of the corridor


def test_colour_match_tolerates_shading_but_not_hue() -> None:
    dim_white = (130, 130, 128)  # white albedo at 0.55 shading
    assert colour_matches(dim_white, "white") and not colour_matches(dim_white, "red")
    assert colour_matches((97, 26, 24), "red") and not colour_matches((97, 26, 24), "white")
    assert colour_matches((10, 200, 10), None) and colour_matches((10, 200, 10), "wooden-ish")


def test_a_last_landmark_only_passed_is_no_goal() -> None:
    assert final_goal(tuple(decompose("Walk past the sofa and stop."))) is None
    goal = final_goal(tuple(decompose("Walk over to the fridge.")))
    assert goal is not None and goal.directive.landmark == "appliances"


def test_after_the_stairs_the_goal_is_not_on_the_start_floor() -> None:
    text = "Go up the stairs. Wait by the white table."
    table = [instance(1, "table", (-4.0, 0.0), color=WHITE)]
    planner = HeuristicPlanner()
    first = make_context(text, points=[(2, 0), (-2, 0)], objects=table, episode_id="up")
    assert "final landmark" not in planner.decide(first).thought  # the stairs come first
    same_floor = make_context(text, subtask_index=1, points=[(2, 0), (-2, 0)], objects=table, episode_id="up")
    assert "final landmark" not in planner.decide(same_floor).thought  # still on the start floor
    upstairs = [instance(1, "table", (-4.0, 0.0), color=WHITE, floor=1)]
    above = make_context(text, subtask_index=1, points=[(2, 0), (-2, 0)], objects=upstairs, floor_index=1,
                         episode_id="up")
    assert planner.decide(above).action == WP(2)


def test_walking_distance_goes_through_the_door_not_the_wall() -> None:
    fm = frontier_map(two_rooms())
    assert fm is not None and not fm.frontier.any()  # closed rooms: nothing left to explore
    field = fm.walk_to_box(np.array([2.0, 0.25, 0.4]), np.array([0.5, 0.5, 0.8]), reach_m=0.5)
    assert field is not None
    here, through_door = fm.lookup(field, np.array([[-0.5, 0.25, 0.0], [-0.5, 1.75, 0.0]]))
    assert through_door < here  # nearer the door beats nearer the object across the wall
    assert 3.0 <= here <= 4.5  # up 1.5 m to the door, across, down to the box: ~3.5 m, not 1.75 m
    agent = HeuristicPlanner()
    sofa = [instance(7, "sofa", (2.0, 0.25), size=0.5)]
    ctx = make_context("Stop next to the sofa.", pose=(-0.5, 0.25, 0.0), points=[(-0.3, 0.3), (-0.5, 1.75)],
                       objects=sofa, geometric=two_rooms(), trajectory=np.array([[-9.0, 0.0, 0.0]]))
    assert agent.decide(ctx).action == WP(2)  # the waypoint by the door, not the one against the wall
