"""HeuristicPlanner decisions on synthetic contexts whose right answer is known by construction."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest
from planning_builders import instance, make_context, waypoints

from hsgm.errors import PlannerError
from hsgm.planning import LEFT, RIGHT, STOP, DecisionContext, HeuristicPlanner, PlannerAction

Ctx = Callable[..., DecisionContext]
WP = PlannerAction.to_waypoint
AHEAD_LEFT_RIGHT_BACK = [(2.0, 0.0), (0.0, 2.0), (0.0, -2.0), (-2.0, 0.0)]
# the episode began 8 m behind the agent: goals lie >= 5 m from the start, and objects there are not the goal
FAR_START = np.array([[-8.0, 0.0, 0.0], [0.0, 0.0, 0.0]])


@pytest.fixture
def make_ctx() -> Ctx:
    return make_context


def test_waypoint_near_the_grounded_landmark(make_ctx: Ctx) -> None:
    ctx = make_ctx(
        "Walk past the couch",
        points=[(2, -2), (2, 2), (-2, 0)],
        objects=[instance(7, "sofa", (3.5, 2.5)), instance(8, "bed", (3, -3))],
    )
    assert HeuristicPlanner().decide(ctx).action == WP(2)


def test_colour_picks_the_matching_instance(make_ctx: Ctx) -> None:
    objects = [
        instance(1, "sofa", (3, 2), color=(176, 48, 44)),  # red, a bit nearer
        instance(2, "sofa", (3, -2.5), color=(128, 128, 130)),
    ]  # gray
    ctx = make_ctx("walk to the gray sofa", points=[(2, 2), (2, -2)], objects=objects)
    assert HeuristicPlanner().decide(ctx).action == WP(2)


def test_stop_near_the_final_landmark(make_ctx: Ctx) -> None:
    fridge = [instance(3, "appliances", (0.8, 0.0))]
    ctx = make_ctx("stop at the fridge", points=AHEAD_LEFT_RIGHT_BACK, objects=fridge, trajectory=FAR_START)
    assert HeuristicPlanner().decide(ctx).action == STOP
    at_start = make_ctx("stop at the fridge", points=AHEAD_LEFT_RIGHT_BACK, objects=fridge)
    assert HeuristicPlanner().decide(at_start).action != STOP  # beside the start: not the goal


def test_far_final_landmark_is_approached_not_stopped_at(make_ctx: Ctx) -> None:
    ctx = make_ctx("stop at the fridge", points=AHEAD_LEFT_RIGHT_BACK, objects=[instance(3, "appliances", (-4.0, 0.3))])
    assert HeuristicPlanner().decide(ctx).action == WP(4)


@pytest.mark.parametrize(
    ("text", "yaw", "expected"),
    [
        ("turn left", 0.0, 2),
        ("turn right", 0.0, 3),
        ("turn around", 0.0, 4),
        ("turn left", np.pi / 2, 4),
        ("turn right", np.pi / 2, 1),
    ],
)
def test_turn_directives_pick_waypoints_on_that_side(make_ctx: Ctx, text: str, yaw: float, expected: int) -> None:
    ctx = make_ctx(text, pose=(0.0, 0.0, yaw), points=AHEAD_LEFT_RIGHT_BACK)
    assert HeuristicPlanner().decide(ctx).action == WP(expected)


def test_turn_without_a_waypoint_on_that_side_turns_in_place(make_ctx: Ctx) -> None:
    assert HeuristicPlanner().decide(make_ctx("turn right", points=[(2, 0), (0, 2)])).action == RIGHT
    assert HeuristicPlanner().decide(make_ctx("turn left", points=[])).action == LEFT


def test_turn_subtask_completes_with_stop_on_the_next_decision(make_ctx: Ctx) -> None:
    planner = HeuristicPlanner()
    text = "Turn left and stop at the sofa"
    first = make_ctx(text, points=AHEAD_LEFT_RIGHT_BACK, episode_id="e1")
    assert planner.decide(first).action == WP(2)
    again = make_ctx(text, pose=(0.0, 2.0, np.pi / 2), points=[(0, 4), (2, 2)], episode_id="e1")
    assert planner.decide(again).action == STOP  # subtask 1 of 2 is done
    assert not again.is_final_subtask


def test_unseen_landmark_explores_novel_waypoints(make_ctx: Ctx) -> None:
    traj = np.array([[x, 0.0, 0.0] for x in np.linspace(-3, 0, 7)])
    ctx = make_ctx("stop at the fireplace", points=[(-2, 0.3), (2, 0.5), (0.3, -2)], trajectory=traj)
    assert HeuristicPlanner().decide(ctx).action == WP(2)


def test_go_up_the_stairs_prefers_the_higher_waypoint(make_ctx: Ctx) -> None:
    wps = waypoints([(2.0, 0.0, 0.0), (1.5, 1.0, 0.6), (0.0, -2.0, 0.0)])
    ctx = make_ctx("Go up the stairs and stop at the bed", wps=wps)
    assert HeuristicPlanner().decide(ctx).action == WP(2)


def test_objectnav_explores_then_goes_to_the_target_and_stops(make_ctx: Ctx) -> None:
    planner = HeuristicPlanner()
    text = "Navigate to the target object toilet and get as close to it as possible."
    traj = np.array([[-1.0, 0.0, 0.0], [-0.5, 0.0, 0.0], [0.0, 0.0, 0.0]])
    wps = waypoints([(-1.5, 0.2), (2.0, 1.0), (0.2, 1.0)], visited=[True, False, False])
    explore = make_ctx(text, wps=wps, task="objectnav", object_goal="toilet", trajectory=traj)
    assert planner.decide(explore).action == WP(2)  # unvisited, far from the past path
    seen = make_ctx(
        text,
        wps=wps,
        task="objectnav",
        object_goal="toilet",
        objects=[instance(5, "toilet", (0.2, 3.0)), instance(6, "sink", (2, 1))],
    )
    assert planner.decide(seen).action == WP(3)
    close = make_ctx(
        text,
        pose=(0.2, 2.3, 0.0),
        points=[(0.2, 0.5)],
        task="objectnav",
        object_goal="toilet",
        objects=[instance(5, "toilet", (0.2, 3.0))],
    )
    assert planner.decide(close).action == STOP


def test_objectnav_settles_when_no_decision_brings_it_closer(make_ctx: Ctx) -> None:
    text = "Navigate to the target object toilet and get as close to it as possible."
    planner = HeuristicPlanner()
    toilet = [instance(5, "toilet", (0.0, 1.25))]  # box 0.95 m away: past the 0.8 m settle distance
    stuck = [make_ctx(text, points=[(1.5, -1.0), (-1.5, -1.0)], task="objectnav", object_goal="toilet",
                      objects=toilet, episode_id="stall") for _ in range(4)]  # fmt: skip
    actions = [planner.decide(ctx).action for ctx in stuck]
    assert [a == STOP for a in actions] == [False, False, False, True]  # 3 decisions after the first: no closer


def test_objectnav_goal_names_go_through_the_synonyms(make_ctx: Ctx) -> None:
    ctx = make_ctx(
        "Navigate to the target object couch.",
        pose=(0, 0, 0),
        points=[(2, 0)],
        task="objectnav",
        object_goal="couch",
        objects=[instance(1, "sofa", (0.6, 0))],
    )
    assert HeuristicPlanner().decide(ctx).action == STOP


def test_non_english_is_refused_clearly(make_ctx: Ctx) -> None:
    ctx = make_ctx("stop at the sofa", points=[(1, 0)], language="hi-IN", episode_id="rxr-9")
    with pytest.raises(PlannerError, match=r"rxr-9.*English only"):
        HeuristicPlanner().decide(ctx)


class _Clock:
    """A `time` stand-in whose `perf_counter` advances 0.125 s per reading (exact in binary)."""

    def __init__(self) -> None:
        self.readings: list[float] = []

    def perf_counter(self) -> float:
        self.readings.append(100.0 + 0.125 * (len(self.readings) + 1))
        return self.readings[-1]


def test_decision_carries_its_reasoning_and_latency(make_ctx: Ctx, monkeypatch: pytest.MonkeyPatch) -> None:
    ctx = make_ctx("walk past the sofa", points=[(2, 0)], objects=[instance(1, "sofa", (3, 0))])
    clock = _Clock()
    monkeypatch.setattr("hsgm.planning.heuristic.time", clock)
    d = HeuristicPlanner().decide(ctx)
    assert "sofa" in d.thought and not d.fallback
    # the latency is the clock's time from the first reading in decide() to the last
    assert len(clock.readings) >= 2 and d.latency_s == clock.readings[-1] - clock.readings[0] > 0.0


def test_vague_directive_ends_when_the_next_target_is_in_sight(make_ctx: Ctx) -> None:
    text = "Walk down the hallway, then pass the sofa. Stop at the fridge."
    far = make_ctx(text, points=[(2, 0)], objects=[instance(1, "sofa", (9, 0))])
    assert HeuristicPlanner().decide(far).action == WP(1)  # sofa 8.7 m away: keep going
    near = make_ctx(text, points=[(2, 0)], objects=[instance(1, "sofa", (3.5, 0))])
    assert HeuristicPlanner().decide(near).action == STOP  # hallway subtask done


def test_backtrack_restarts_the_subtask_progress(make_ctx: Ctx) -> None:
    planner = HeuristicPlanner()
    text = "Turn left and stop at the sofa"
    assert planner.decide(make_ctx(text, points=AHEAD_LEFT_RIGHT_BACK, subtask_steps=5)).action == WP(2)
    # the tracker sent the agent back (its step count dropped): the turn is owed again
    assert planner.decide(make_ctx(text, points=AHEAD_LEFT_RIGHT_BACK, subtask_steps=0)).action == WP(2)


def test_the_instructions_last_landmark_is_approached_closely(make_ctx: Ctx) -> None:
    plant = [instance(1, "plant", (1.5, 0.0))]  # box 1.2 m away: "reached" for a mid-route landmark
    last = make_ctx("Walk to the plant and stop.", points=[(1.0, 0.0), (0.0, 2.0)], objects=plant, trajectory=FAR_START)
    assert HeuristicPlanner().decide(last).action == WP(1)
    mid = make_ctx("Walk to the plant and turn left into the kitchen.", points=[(1.0, 0.0)], objects=plant)
    assert HeuristicPlanner().decide(mid).action == STOP  # subtask 1 done, the kitchen comes next


def test_final_room_stop_needs_no_object_close_by(make_ctx: Ctx) -> None:
    text = "Wait inside the kitchen."
    assert HeuristicPlanner().decide(make_ctx(text, points=AHEAD_LEFT_RIGHT_BACK)).action == STOP  # unseen room
    near = make_ctx(text, points=AHEAD_LEFT_RIGHT_BACK, objects=[instance(2, "counter", (2.0, 0.0))])
    assert HeuristicPlanner().decide(near).action == STOP  # 1.7 m from a kitchen object: inside
    far = make_ctx(text, points=AHEAD_LEFT_RIGHT_BACK, objects=[instance(2, "counter", (5.0, 0.0))])
    assert HeuristicPlanner().decide(far).action == WP(1)


def test_a_long_intermediate_subtask_is_closed_before_backtracking(make_ctx: Ctx) -> None:
    text = "Walk down the hallway. Stop at the fridge."
    assert HeuristicPlanner().decide(make_ctx(text, points=[(2, 0)], subtask_steps=10)).action == WP(1)
    assert HeuristicPlanner().decide(make_ctx(text, points=[(2, 0)], subtask_steps=60)).action == STOP
    final = make_ctx(text, subtask_index=1, points=[(2, 0)], subtask_steps=60)
    assert HeuristicPlanner().decide(final).action == WP(1)  # the final subtask keeps looking


def test_final_door_stop_and_bounded_search_for_an_unseen_landmark(make_ctx: Ctx) -> None:
    door = make_ctx("Wait just past the door.", points=AHEAD_LEFT_RIGHT_BACK)
    assert HeuristicPlanner().decide(door).action == STOP  # doorways are rarely mapped objects
    planner = HeuristicPlanner()
    searching = [make_ctx("Stop at the fridge.", points=AHEAD_LEFT_RIGHT_BACK, episode_id="search", step=step)
                 for step in (0, 100, 300, 419, 420)]  # fmt: skip
    actions = [planner.decide(ctx).action for ctx in searching]
    assert all(a != STOP for a in actions[:4]) and actions[4] == STOP  # searched until step 420
    capped = [make_ctx("Stop at the fridge.", points=AHEAD_LEFT_RIGHT_BACK, episode_id="cap", step=step, max_steps=200)
              for step in (167, 168)]  # fmt: skip
    assert [planner.decide(ctx).action == STOP for ctx in capped] == [False, True]  # 0.84 of a 200-step cap
    fridge = [instance(3, "appliances", (-4.0, 0.3))]
    heading = [make_ctx("stop at the fridge", points=AHEAD_LEFT_RIGHT_BACK, objects=fridge, trajectory=FAR_START,
                        step=step, max_steps=500) for step in (480, 485)]  # fmt: skip
    assert [HeuristicPlanner().decide(ctx).action == STOP for ctx in heading] == [False, True]  # cap - 15


def test_no_closer_waypoint_turns_to_face_the_goal_once_then_stops(make_ctx: Ctx) -> None:
    planner = HeuristicPlanner()
    fridge = [instance(3, "appliances", (0.0, 1.8))]  # box 1.5 m to the left; the waypoints lie behind
    ctxs = [make_ctx("stop at the fridge", points=[(-1.5, 0.0)], objects=fridge, trajectory=FAR_START,
                     episode_id="face") for _ in range(2)]  # fmt: skip
    assert [planner.decide(c).action for c in ctxs] == [LEFT, STOP]


def test_late_in_the_episode_the_named_colour_is_waived(make_ctx: Ctx) -> None:
    white_fridge = [instance(3, "appliances", (-4.0, 0.3), color=(235, 235, 235))]
    early, late = (make_ctx("stop at the red fridge", points=AHEAD_LEFT_RIGHT_BACK, objects=white_fridge,
                            trajectory=FAR_START, step=step, max_steps=500) for step in (100, 300))  # fmt: skip
    assert "final landmark" not in HeuristicPlanner().decide(early).thought
    assert HeuristicPlanner().decide(late).action == WP(4)  # 0.7 of the 420-step search: take the white one
