"""The oracle-driven agent climbs and descends the sample staircase and stops at the goal."""

from __future__ import annotations

import numpy as np

from hsgm.agent import AgentConfig, AgentTask, HSGMAgent
from hsgm.perception.ground_truth import GroundTruthSegmenter
from hsgm.planning.factory import make_planner
from hsgm.planning.oracle import PrivilegedInfo
from hsgm.scenes import samples
from hsgm.sim.env import NavEnv
from hsgm.types import Action, Pose, VlnceAction

LOWER = np.array([1.0, 1.5, 0.0])  # on the lower slab, 3 m before the bottom step (x = 4.0)
UPPER = np.array([11.0, 1.5, 2.88])  # on the upper slab, 2.5 m past the top step (x = 8.48)


def _drive(start: Pose, goal: np.ndarray, text: str) -> tuple[HSGMAgent, NavEnv, Action | None]:
    """Run the oracle agent from `start` along the navmesh path to `goal` (250 steps at most)."""
    scene = samples.staircase()
    env = NavEnv(scene)
    env.reset(options={"pose": start})
    reference = env.navmesh.shortest_path(env.pose.position, goal)
    privileged = PrivilegedInfo("stairs", goal_position=goal, reference_path=reference)
    agent = HSGMAgent(AgentConfig(), make_planner("oracle", privileged=privileged), GroundTruthSegmenter(scene.instances))
    agent.reset(AgentTask(text, episode_id="stairs"))
    action = None
    for _ in range(250):
        action = agent.act(env.typed_observation())
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            break
    return agent, env, action


def test_oracle_agent_climbs_the_staircase_and_stops_at_the_goal() -> None:
    agent, env, action = _drive(Pose(LOWER, 0.0), UPPER, "Climb the stairs and stop on the landing.")
    assert action is VlnceAction.STOP
    assert np.linalg.norm(env.pose.position - UPPER) <= 1.0
    assert agent.map.active_floor == 1 and [f.index for f in agent.map.known_floors] == [0, 1]
    assert max(r.position[2] for r in agent.records) > 2.8  # it walked up, it was not carried


def test_oracle_agent_descends_the_staircase_and_stops_at_the_goal() -> None:
    goal = np.array([1.5, 1.5, 0.0])  # on the lower slab, 2.5 m past the bottom step
    agent, env, action = _drive(Pose(UPPER, np.pi), goal, "Go down the stairs and stop at the bottom.")
    assert action is VlnceAction.STOP
    assert np.linalg.norm(env.pose.position - goal) <= 1.0
    assert agent.map.active_floor == 1 and [f.index for f in agent.map.known_floors] == [0, 1]
    assert agent.map.active_floor_height < 0.1  # floor 1 (discovered second) is the lower one
    assert min(r.position[2] for r in agent.records) < 0.2  # it walked down, it was not carried
