"""OraclePlanner: follows the geodesic (or the reference path by arc-length progress), stops at the goal."""

from __future__ import annotations

import numpy as np
import pytest
from planning_builders import make_context, waypoints

from hsgm.errors import PlannerError
from hsgm.planning import AROUND, STOP, OraclePlanner, PlannerAction
from hsgm.planning.context import AgentTask
from hsgm.planning.oracle import PrivilegedInfo

WP = PlannerAction.to_waypoint
L_PATH = np.array([[0.0, 0.0, 0.0], [3.0, 0.0, 0.0], [3.0, 3.0, 0.0]])


PRIVILEGED = ("reference_path", "goal_position", "goal_distance")


def oracle(episode_id: str = "", **kw: object) -> OraclePlanner:
    """An oracle built, as the evaluator builds it, with the episode's privileged information."""
    return OraclePlanner(privileged=PrivilegedInfo(episode_id, **kw))  # type: ignore[arg-type]


def decide(**kw: object) -> PlannerAction:
    privileged = {k: kw.pop(k) for k in PRIVILEGED if k in kw}
    return oracle(**privileged).decide(make_context("go to the goal", **kw)).action  # type: ignore[arg-type]


def test_straight_path_takes_the_waypoint_ahead() -> None:
    path = np.array([[0.0, 0, 0], [5.0, 0, 0]])
    assert decide(points=[(0, 2), (2, 0), (-2, 0)], reference_path=path) == WP(2)


def test_corner_follows_the_path_not_the_heading() -> None:
    got = decide(pose=(3.0, 0.2, 0.0), points=[(5, 0), (3, 2), (1, 0)], reference_path=L_PATH, goal_position=L_PATH[-1])
    assert got == WP(2)


def test_stops_at_the_goal() -> None:
    assert decide(pose=(3.1, 2.8, 1.0), points=[(3, 1)], reference_path=L_PATH) == STOP


def test_goal_only_is_enough() -> None:
    got = decide(points=[(2, 0), (0, 2)], goal_position=np.array([0.0, 4.0, 0.0]))
    assert got == WP(2)


def test_turns_around_when_no_waypoint_advances_and_the_path_is_behind() -> None:
    path = np.array([[0.0, 0, 0], [-6.0, 0, 0]])
    assert decide(points=[(2, 0.5)], reference_path=path) == AROUND


def test_other_floor_waypoint_on_the_path_beats_a_near_one_off_it() -> None:
    path = np.array([[0.0, 0, 0], [2.0, 0, 0], [4.0, 0, 1.5], [6.0, 0, 3.0]])
    wps_xyz = [(2.0, 2.0, 0.0), (3.0, 0.0, 0.75)]
    ctx = make_context("up", wps=waypoints(wps_xyz))
    assert oracle(reference_path=path).decide(ctx).action == WP(2)


def test_needs_a_path_or_goal() -> None:
    with pytest.raises(PlannerError, match="reference path or goal"):
        decide(points=[(1, 0)])
    with pytest.raises(PlannerError, match="reference path or goal"):
        OraclePlanner().decide(make_context("go to the goal", points=[(1, 0)]))


def test_its_privileged_information_belongs_to_one_episode() -> None:
    planner = oracle("7", goal_position=np.array([4.0, 0.0, 0.0]))
    planner.reset(AgentTask("go", episode_id="7"))
    with pytest.raises(PlannerError, match="episode 8: the oracle was built with the privileged information of episode 7"):
        planner.reset(AgentTask("go", episode_id="8"))


def test_decompose_is_one_subtask() -> None:
    (s,) = OraclePlanner().decompose("  Walk to the sofa. Then stop.  ")
    assert s.text == "Walk to the sofa. Then stop." and s.span == (2, 30)


def test_oscillating_near_the_goal_settles_with_a_stop() -> None:
    # the agent keeps landing short of the waypoint it chose: its distance left never improves
    path = np.array([[0.0, 0, 0], [5.0, 0, 0]])
    ctx = make_context("go to the goal", pose=(4.0, 0.0, 0.0), points=[(4.6, 0.0)], episode_id="osc")
    planner = oracle("osc", reference_path=path)
    actions = [planner.decide(ctx).action for _ in range(5)]
    assert actions[:4] == [WP(1)] * 4 and actions[4] == STOP  # 1 m from the goal, inside half the 3 m radius
    short = make_context("go to the goal", pose=(2.8, 0.0, 0.0), points=[(3.4, 0.0)], episode_id="short")
    planner = oracle("short", reference_path=path)
    actions = [planner.decide(short).action for _ in range(13)]
    assert actions[:12] == [WP(1)] * 12 and actions[12] == STOP  # 2.2 m: stalled long inside the 3 m radius
    far = make_context("go to the goal", pose=(0.5, 0.0, 0.0), points=[(1.1, 0.0)], episode_id="far")
    planner = oracle("far", reference_path=path)
    assert all(planner.decide(far).action == WP(1) for _ in range(6))  # 4.5 m away: never settles there


def test_the_simulators_geodesic_beats_the_path_projection() -> None:
    """A wall runs along y = 1 with its door at x = 4: waypoint 2 at (3, 2) lies beside the
    path's last leg but 5 m of walking from the goal; waypoint 1 at (4, 0.5) leads to the door."""
    path = np.array([[0.0, 0.0, 0.0], [4.0, 0.0, 0.0], [4.0, 2.0, 0.0], [2.0, 2.0, 0.0]])
    walk = {(4.0, 0.5): 2.5, (3.0, 2.0): 1.0 + 4.0, (0.0, 0.0): 6.0}

    def geodesic(points: np.ndarray) -> np.ndarray:  # the walls' geodesic, by construction
        return np.array([walk[(round(float(p[0]), 1), round(float(p[1]), 1))] for p in points])

    wps = [(4.0, 0.5), (3.0, 2.0)]
    assert decide(points=wps, reference_path=path) == WP(2)  # path scoring: (3, 2) is near the last leg
    assert decide(points=wps, reference_path=path, goal_distance=geodesic) == WP(1)  # the door
