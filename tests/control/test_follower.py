"""Path following with primitive actions, simulated with ideal kinematics."""

from __future__ import annotations

import math

import numpy as np
import pytest
from control_scenes import door_room_graph, drive, hits_wall

from hsgm.control.config import AStarConfig, FollowerConfig, MotionConfig
from hsgm.control.follower import FollowStatus, PathFollower
from hsgm.control.primitives import apply_action, step_toward, wrap_angle
from hsgm.control.straight import StraightLineController
from hsgm.errors import ConfigError
from hsgm.mapping.waypoint_graph import WaypointGraph
from hsgm.types import PolarAction, Pose, VlnceAction

START = Pose(np.array([1.0, 0.8, 0.0]), math.pi / 2)  # facing +y, the door is to the east
GOAL = np.array([5.0, 3.2, 0.0])


def test_kinematic_model() -> None:
    m = MotionConfig()
    p = apply_action(Pose(np.zeros(3), 0.0), VlnceAction.MOVE_FORWARD, m)
    np.testing.assert_allclose(p.position, [0.25, 0.0, 0.0])
    assert apply_action(p, VlnceAction.TURN_LEFT, m).yaw == pytest.approx(math.radians(15))
    assert apply_action(p, VlnceAction.TURN_RIGHT, m).yaw == pytest.approx(-math.radians(15))
    q = apply_action(p, PolarAction(turn_rad=math.pi / 2, forward_m=1.0), m)
    np.testing.assert_allclose(q.position, [0.25, 1.0, 0.0], atol=1e-12)
    assert wrap_angle(3 * math.pi) == pytest.approx(math.pi)


def test_step_toward_turns_until_within_half_a_step() -> None:
    m = MotionConfig()
    pose = Pose(np.zeros(3), 0.0)
    assert step_toward(pose, np.array([1.0, 0.13, 0.0]), m) == VlnceAction.MOVE_FORWARD  # 7.4 deg
    assert step_toward(pose, np.array([1.0, 0.14, 0.0]), m) == VlnceAction.TURN_LEFT  # 8.0 deg
    assert step_toward(pose, np.array([1.0, -0.14, 0.0]), m) == VlnceAction.TURN_RIGHT
    polar = step_toward(pose, np.array([0.0, 3.0, 0.0]), MotionConfig(action_space="polar"))
    assert isinstance(polar, PolarAction)
    assert polar.turn_rad == pytest.approx(math.pi / 2) and polar.forward_m == pytest.approx(1.0)


@pytest.mark.parametrize("space", ["vlnce", "polar"])
def test_reaches_the_goal_through_the_door_within_025_m(space: str) -> None:
    g = door_room_graph()
    cfg = FollowerConfig(motion=MotionConfig(action_space=space))  # type: ignore[arg-type]
    f = PathFollower(g, cfg)
    plan = f.set_goal(GOAL, START)
    assert plan.reachable and f.status is FollowStatus.FOLLOWING
    end, trace = drive(START, f.next_action, cfg.motion)
    assert f.status is FollowStatus.ARRIVED
    assert plan.goal_node is not None
    goal_node = g.position(plan.goal_node)
    assert np.linalg.norm(end.position[:2] - goal_node[:2]) <= 0.25
    assert np.linalg.norm(goal_node[:2] - GOAL[:2]) < 0.3
    assert not hits_wall(trace, radius=0.1)  # went through the door, clear of its sides
    assert len(trace) < (150 if space == "vlnce" else 20)
    assert f.next_action(end) is None


def test_collision_triggers_a_replan_avoiding_the_edge() -> None:
    g = door_room_graph()
    f = PathFollower(g)
    f.set_goal(GOAL, START)
    pose = START
    for _ in range(8):
        action = f.next_action(pose)
        assert action is not None
        pose = apply_action(pose, action, f.config.motion)
    assert f.next_action(pose, collided=True) is not None
    assert f.replans == 1
    drive(pose, f.next_action, f.config.motion)
    assert f.status is FollowStatus.ARRIVED


def test_a_collision_on_the_leg_to_the_first_node_makes_the_replan_begin_elsewhere() -> None:
    g = door_room_graph()
    f = PathFollower(g)
    start = Pose(np.array([1.0, 0.8, 0.0]), 0.0)
    f.set_goal(GOAL, start)
    first = f.last_plan.nodes[0] if f.last_plan else -1
    assert f.next_action(start) is not None
    assert f.next_action(start, collided=True) is not None  # still at the start: the leg itself hit something
    assert f.replans == 1 and f.last_plan is not None and f.last_plan.nodes[0] != first
    drive(start, f.next_action, f.config.motion)
    assert f.status is FollowStatus.ARRIVED


def test_a_goal_off_the_graph_is_walked_to_not_left_at_its_nearest_node() -> None:
    g = WaypointGraph.from_edges(np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]), [(0, 1)])
    goal = np.array([1.45, 0.0, 0.0])  # 0.45 m past node 1, inside final_leg_m
    f = PathFollower(g)
    start = Pose(np.array([0.9, 0.0, 0.0]), 0.0)  # already within goal_tolerance_m of node 1
    f.set_goal(goal, start)
    end, _ = drive(start, f.next_action, f.config.motion)
    assert f.status is FollowStatus.ARRIVED
    assert np.linalg.norm(end.position[:2] - goal[:2]) <= f.config.goal_tolerance_m
    far = PathFollower(g)
    far.set_goal(np.array([2.0, 0.0, 0.0]), start)  # 1 m past the node: beyond final_leg_m, the node ends it
    assert far.next_action(start) is None and far.status is FollowStatus.ARRIVED


def test_drift_triggers_a_replan() -> None:
    g = door_room_graph()
    f = PathFollower(g)
    f.set_goal(GOAL, START)
    f.next_action(START)
    assert f.replans == 0
    pushed = Pose(START.position + np.array([0.0, 1.5, 0.0]), START.yaw)  # far off the first segment
    assert f.next_action(pushed) is not None
    assert f.replans == 1
    drive(pushed, f.next_action, f.config.motion)
    assert f.status is FollowStatus.ARRIVED


def test_unreachable_goal_and_replan_limit() -> None:
    g = door_room_graph(door=False)
    f = PathFollower(g, astar_config=AStarConfig(max_goal_snap_m=0.5))
    plan = f.set_goal(GOAL, START)
    assert not plan.reachable and f.status is FollowStatus.UNREACHABLE
    assert f.next_action(START) is None
    limited = PathFollower(door_room_graph(), FollowerConfig(max_replans=1))
    limited.set_goal(GOAL, START)
    assert limited.next_action(START, collided=True) is not None
    assert limited.next_action(START, collided=True) is None
    assert limited.status is FollowStatus.FAILED


def test_straight_line_controller_ignores_the_graph() -> None:
    c = StraightLineController()
    start = Pose(np.array([1.0, 0.5, 0.0]), 0.0)
    c.set_goal(np.array([5.0, 0.5, 0.0]), start)
    end, trace = drive(start, c.next_action, c.config.motion)
    assert c.status is FollowStatus.ARRIVED
    assert np.linalg.norm(end.position[:2] - [5.0, 0.5]) <= 0.25
    assert hits_wall(trace)  # straight through the wall: no graph, no A*
    polar = StraightLineController(FollowerConfig(motion=MotionConfig(action_space="polar")))
    polar.set_goal(np.array([3.0, 4.0, 0.0]), Pose(np.zeros(3), 0.0))
    end, trace = drive(Pose(np.zeros(3), 0.0), polar.next_action, polar.config.motion)
    assert np.linalg.norm(end.position[:2] - [3.0, 4.0]) <= 0.25 and len(trace) == 6  # 5 m in 1 m moves


def test_follower_config_is_checked() -> None:
    with pytest.raises(ConfigError):
        MotionConfig(action_space="teleport")  # type: ignore[arg-type]
    with pytest.raises(ConfigError):
        FollowerConfig(goal_tolerance_m=0.0)


def test_replans_when_the_map_closes_the_path() -> None:
    from control_scenes import V, _slab

    from hsgm.mapping.layers import GeometricLayer

    g = door_room_graph()
    f = PathFollower(g)
    f.set_goal(GOAL, START)
    assert f.next_action(START) is not None
    assert f.last_plan is not None and f.last_plan.reachable
    # the door turns out to be closed: the graph update removes the door nodes and edges
    nav = _slab((0.0, 6.0), (0.0, 4.0), (0.0, V))
    nav = nav[~((nav[:, 0] > 3.0) & (nav[:, 0] < 3.1))]
    wall = _slab((3.0, 3.1), (0.0, 4.0), (0.2, 1.8))
    g.update(GeometricLayer(V, 0, 0.0, nav_points=nav, obstacle_points=wall, dirty_points=wall))
    before = f.last_plan
    f.next_action(START)
    assert f.last_plan is not before  # replanned on the new graph, without a collision
    assert f.replans == 0
    assert f.last_plan.reachable and np.linalg.norm(f.last_plan.points[-1][:2] - GOAL[:2]) > 1.0  # goal side cut off
