"""The gymnasium Env: motion semantics, collisions, action spaces, bad input, the contract."""

from __future__ import annotations

import numpy as np
import pytest

from hsgm.errors import ConfigError, SimulatorError
from hsgm.scenes import samples
from hsgm.sim.contract import check_navigation_env
from hsgm.sim.env import EnvConfig, NavEnv
from hsgm.types import Episode, Goal, PolarAction, Pose, VlnceAction


@pytest.fixture(scope="module")
def room_env() -> NavEnv:
    return NavEnv(samples.box_room(6.0, 4.0))


def test_contract(room_env: NavEnv) -> None:
    check_navigation_env(room_env, {"pose": Pose([1.0, 2.0, 0.0], 0.0)})


def test_four_forward_steps_move_one_metre(room_env: NavEnv) -> None:
    room_env.reset(options={"pose": Pose([1.0, 2.0, 0.0], 0.3)})
    start = room_env.pose.position.copy()
    for _ in range(4):
        *_, info = room_env.step(VlnceAction.MOVE_FORWARD)
        assert not info["collided"]
    np.testing.assert_allclose(np.linalg.norm(room_env.pose.position[:2] - start[:2]), 1.0, atol=1e-4)


def test_twenty_four_left_turns_return_the_heading(room_env: NavEnv) -> None:
    room_env.reset(options={"pose": Pose([3.0, 2.0, 0.0], 1.0)})
    for _ in range(24):
        room_env.step(VlnceAction.TURN_LEFT)
    assert room_env.pose.yaw == pytest.approx(1.0, abs=1e-9)
    room_env.step(VlnceAction.TURN_RIGHT)
    assert room_env.pose.yaw == pytest.approx(1.0 - np.deg2rad(15.0), abs=1e-9)


def test_walking_into_a_wall_slides_and_collides(room_env: NavEnv) -> None:
    # 45 deg toward the +x wall (x = 6, reachable x <= 5.8): the agent slides along it in +y
    room_env.reset(options={"pose": Pose([5.5, 1.0, 0.0], np.pi / 4)})
    collided = []
    for _ in range(4):
        *_, info = room_env.step(VlnceAction.MOVE_FORWARD)
        collided.append(info["collided"])
    assert any(collided) and info["collisions"] == sum(collided)
    x, y = room_env.pose.position[:2]
    assert x == pytest.approx(5.8, abs=0.06)
    assert y > 1.5  # slid along the wall instead of stopping


def test_stop_terminates_and_steps_truncate() -> None:
    env = NavEnv(samples.box_room(6.0, 4.0), config=EnvConfig(max_steps=3))
    env.reset(options={"pose": Pose([3.0, 2.0, 0.0], 0.0)})
    assert env.step(VlnceAction.TURN_LEFT)[3] is False
    env.step(VlnceAction.TURN_LEFT)
    _, _, terminated, truncated, _ = env.step(VlnceAction.TURN_LEFT)
    assert truncated and not terminated
    env.reset(options={"pose": Pose([3.0, 2.0, 0.0], 0.0)})
    _, _, terminated, truncated, info = env.step(VlnceAction.STOP)
    assert terminated and not truncated and info["stopped"]
    with pytest.raises(SimulatorError, match="after STOP"):
        env.step(VlnceAction.MOVE_FORWARD)


def test_polar_turns_then_moves_up_to_one_metre() -> None:
    env = NavEnv(samples.box_room(6.0, 4.0), config=EnvConfig(action_space="polar"))
    env.reset(options={"pose": Pose([1.0, 1.0, 0.0], 0.0)})
    env.step(PolarAction(turn_rad=np.pi / 2, forward_m=5.0))  # clipped to 1 m
    np.testing.assert_allclose(env.pose.position[:2], [1.0, 2.0], atol=1e-4)
    assert env.pose.yaw == pytest.approx(np.pi / 2)
    env.step(np.array([-np.pi / 2, 0.5, 0.0]))
    np.testing.assert_allclose(env.pose.position[:2], [1.5, 2.0], atol=1e-4)
    assert env.step(np.array([0.0, 0.0, 1.0]))[2] is True  # stop flag


def test_distance_to_goal_and_reward_follow_geodesics() -> None:
    env = NavEnv(samples.two_room_house())
    episode = Episode("7", "two_room_house", np.array([1.0, 2.0, 0.0]), 0.0, goals=(Goal(np.array([6.0, 2.0, 0.0])),))
    _, info = env.reset(options={"episode": episode})
    assert info["distance_to_goal"] == pytest.approx(5.0, abs=0.05)  # straight through the doorway
    _, reward, *_ = env.step(VlnceAction.MOVE_FORWARD)
    assert reward == pytest.approx(0.25, abs=0.01)


def test_bad_inputs_name_what_is_wrong(room_env: NavEnv) -> None:
    room_env.reset(options={"pose": Pose([3.0, 2.0, 0.0], 0.0)})
    with pytest.raises(SimulatorError, match="unknown action"):
        room_env.step(7)
    with pytest.raises(SimulatorError, match="not finite"):
        room_env.reset(options={"pose": Pose([np.inf, 0.0, 0.0], 0.0)})
    outside = Episode("42", "box_room", np.array([20.0, 20.0, 0.0]), 0.0)
    with pytest.raises(SimulatorError, match="episode 42: field 'start_position'"):
        room_env.reset(options={"episode": outside})
    with pytest.raises(ConfigError, match="action_space"):
        EnvConfig(action_space="teleport")  # type: ignore[arg-type]


def test_a_start_off_the_navmesh_is_named_in_the_frame_it_was_given_in() -> None:
    from hsgm.types import Instruction

    env = NavEnv(samples.two_room_house())
    with pytest.raises(SimulatorError, match=r"\[100\.0, -100\.0, 2\.8\] \(internal frame, z up\)"):
        env.reset(options={"pose": Pose([100.0, -100.0, 2.8], 0.0)})
    start = np.array([100.0, -100.0, 2.8])  # internal; the file says [100, 2.8, 100]
    episode = Episode("e1", "x.glb", start, 0.0, Instruction("go"), (Goal(np.zeros(3), 3.0),), np.zeros((0, 3)), 5.0, 0)
    with pytest.raises(SimulatorError, match=r"episode e1: field 'start_position' \[100\.0, 2\.8, 100\.0\] \(habitat frame"):
        env.reset(options={"episode": episode})
