"""The oracle-driven agent walks down the sample staircase to the lower floor and stops at the goal."""

from __future__ import annotations

import numpy as np

from hsgm.agent import AgentConfig, AgentTask, HSGMAgent
from hsgm.perception.ground_truth import GroundTruthSegmenter
from hsgm.planning.factory import make_planner
from hsgm.scenes import samples
from hsgm.sim.env import NavEnv
from hsgm.types import Pose, VlnceAction

START = Pose(np.array([11.0, 1.5, 2.88]), np.pi)  # on the upper slab, 2.5 m before the top step, facing down
GOAL = np.array([1.5, 1.5, 0.0])  # on the lower slab, 2.5 m past the bottom step (x = 4.0)


def test_oracle_agent_descends_the_staircase_and_stops_at_the_goal() -> None:
    scene = samples.staircase()
    env = NavEnv(scene)
    env.reset(options={"pose": START})
    reference = env.navmesh.shortest_path(env.pose.position, GOAL)
    agent = HSGMAgent(AgentConfig(), make_planner("oracle"), GroundTruthSegmenter(scene.instances))
    agent.reset(AgentTask("Go down the stairs and stop at the bottom.", reference_path=reference, goal_position=GOAL))
    action = None
    for _ in range(250):
        action = agent.act(env.typed_observation())
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            break
    assert action is VlnceAction.STOP
    assert np.linalg.norm(env.pose.position - GOAL) <= 1.0
    assert agent.map.active_floor == 1 and [f.index for f in agent.map.known_floors] == [0, 1]
    assert agent.map.active_floor_height < 0.1  # floor 1 (discovered second) is the lower one
    assert min(r.position[2] for r in agent.records) < 0.2  # it walked down, it was not carried
