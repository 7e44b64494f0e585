"""The decision context carries the active floor's geometric layer (for frontier-based planners)."""

from __future__ import annotations

import numpy as np

from hsgm.agent import AgentConfig, AgentTask, HSGMAgent
from hsgm.perception.ground_truth import GroundTruthSegmenter
from hsgm.planning.context import STOP, Decision, DecisionContext
from hsgm.planning.subtasks import Subtask
from hsgm.scenes import samples
from hsgm.sim.env import NavEnv
from hsgm.types import Pose


class _Recorder:
    """One subtask; STOP at once, recording the contexts."""

    def __init__(self) -> None:
        self.contexts: list[DecisionContext] = []
        self.tasks: list[AgentTask] = []  # one per reset

    def reset(self, task: AgentTask) -> None:
        self.tasks.append(task)

    def decompose(self, instruction: str) -> list[Subtask]:
        return [Subtask(instruction, span=(0, len(instruction)))]

    def decide(self, ctx: DecisionContext) -> Decision:
        self.contexts.append(ctx)
        return Decision(STOP)


def test_context_has_the_geometric_layer_of_the_active_floor() -> None:
    scene = samples.two_room_house()
    env = NavEnv(scene)
    env.reset(options={"pose": Pose(np.array([2.0, 2.0, 0.0]), 0.0)})
    planner = _Recorder()
    agent = HSGMAgent(AgentConfig(), planner, GroundTruthSegmenter(scene.instances))
    agent.reset(AgentTask("Stop."))
    agent.act(env.typed_observation())
    geo = planner.contexts[0].geometric
    assert geo is not None and geo.floor_index == planner.contexts[0].floor_index
    assert len(geo.nav_points) > 100
    # the agent stands on what the layer calls navigable
    d = np.linalg.norm(geo.nav_points[:, :2] - np.array([2.0, 2.0]), axis=1)
    assert float(d.min()) < 0.5
