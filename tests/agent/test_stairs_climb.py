"""The oracle-driven agent climbs the sample staircase to the upper floor and stops at the goal."""

from __future__ import annotations

import numpy as np

from hsgm.agent import AgentConfig, AgentTask, HSGMAgent
from hsgm.perception.ground_truth import GroundTruthSegmenter
from hsgm.planning.factory import make_planner
from hsgm.scenes import samples
from hsgm.sim.env import NavEnv
from hsgm.types import Pose, VlnceAction

GOAL = np.array([11.0, 1.5, 2.88])  # on the upper slab, 2.5 m past the top step (x = 8.48)


def test_oracle_agent_climbs_the_staircase_and_stops_at_the_goal() -> None:
    scene = samples.staircase()
    env = NavEnv(scene)
    env.reset(options={"pose": Pose(np.array([1.0, 1.5, 0.0]), 0.0)})
    reference = env.navmesh.shortest_path(env.pose.position, GOAL)
    agent = HSGMAgent(AgentConfig(), make_planner("oracle"), GroundTruthSegmenter(scene.instances))
    agent.reset(AgentTask("Climb the stairs and stop on the landing.", reference_path=reference, goal_position=GOAL))
    action = None
    for _ in range(250):
        action = agent.act(env.typed_observation())
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            break
    assert action is VlnceAction.STOP
    assert np.linalg.norm(env.pose.position - GOAL) <= 1.0
    assert agent.map.active_floor == 1 and [f.index for f in agent.map.known_floors] == [0, 1]
    assert max(r.position[2] for r in agent.records) > 2.8  # it walked up, it was not carried
