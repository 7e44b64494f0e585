"""HSGMAgent on a real simulator: scripted planners exercise subtasks, STOP confirmation, backtracking."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from hsgm.agent import AgentConfig, AgentTask, HSGMAgent, agent_config_for
from hsgm.perception.ground_truth import GroundTruthSegmenter
from hsgm.planning.context import AROUND, LEFT, STOP, Decision, DecisionContext, PlannerAction
from hsgm.planning.subtasks import Subtask, TrackerConfig
from hsgm.scenes import samples
from hsgm.sim.env import EnvConfig, NavEnv
from hsgm.types import PolarAction, Pose, VlnceAction


class ScriptedPlanner:
    """Two subtasks; answers from a script (None: the farthest waypoint), recording every context."""

    def __init__(self, script: list[PlannerAction | None]) -> None:
        self.script = list(script)
        self.contexts: list[DecisionContext] = []
        self.tasks: list[AgentTask] = []  # one per reset

    def reset(self, task: AgentTask) -> None:
        self.tasks.append(task)

    def decompose(self, instruction: str) -> list[Subtask]:
        return [Subtask("walk into the kitchen", span=(0, 21)), Subtask("stop at the fridge", span=(26, 44))]

    def decide(self, ctx: DecisionContext) -> Decision:
        self.contexts.append(ctx)
        action = self.script.pop(0) if self.script else STOP
        if action is None:
            far = max(ctx.waypoints, key=lambda w: float(np.linalg.norm(w.position - ctx.pose.position)))
            action = PlannerAction.to_waypoint(far.id)
        return Decision(action, thought="scripted")


def _run(agent: HSGMAgent, env: NavEnv, steps: int) -> list[object]:
    actions = []
    for _ in range(steps):
        action = agent.act(env.typed_observation())
        actions.append(action)
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            break
    return actions


@pytest.fixture(scope="module")
def house() -> tuple[object, NavEnv]:
    scene = samples.two_room_house()
    return scene, NavEnv(scene)


def _agent(scene: object, planner: ScriptedPlanner, config: AgentConfig | None = None) -> HSGMAgent:
    return HSGMAgent(config or AgentConfig(), planner, GroundTruthSegmenter(scene.instances))  # type: ignore[attr-defined]


def test_stop_completes_subtasks_and_the_last_needs_two(house: tuple[object, NavEnv]) -> None:
    scene, env = house
    planner = ScriptedPlanner([STOP, LEFT, STOP, STOP])
    agent = _agent(scene, planner)
    env.reset(options={"pose": Pose([2.0, 2.0, 0.0], 0.0)})
    agent.reset(AgentTask("Walk into the kitchen and stop at the fridge.", max_steps=300))
    actions = _run(agent, env, 40)
    assert [c.step for c in planner.contexts] == [0, 0, 6, 6] and planner.contexts[0].max_steps == 300
    assert [t.max_steps for t in planner.tasks] == [300]  # the agent's reset reset the planner once
    # step 0: STOP ends subtask 1 (P1 recorded), then LEFT on subtask 2 queues 6 x 15 deg turns
    assert agent.records[0].decisions[0].subtask_index == 0 and agent.records[0].decisions[1].subtask_index == 1
    assert actions[:6] == [VlnceAction.TURN_LEFT] * 6
    # then STOP once (confirmation pending: the planner is asked again at once), STOP again ends the episode
    assert actions[-1] is VlnceAction.STOP and len(actions) == 7
    second = planner.contexts[-1]
    assert second.stop_pending and second.subtask_index == 1
    assert agent.subtask_statuses() == ["done", "done"]
    np.testing.assert_allclose(agent.subtask_ends()[0], [2.0, 2.0, 0.0], atol=0.05)
    assert env.pose.yaw == pytest.approx(np.pi / 2)


def test_waypoint_choice_is_followed_without_asking_again(house: tuple[object, NavEnv]) -> None:
    scene, env = house
    planner = ScriptedPlanner([None])
    agent = _agent(scene, planner)
    env.reset(options={"pose": Pose([1.0, 2.6, 0.0], 0.0)})
    agent.reset(AgentTask("Walk into the kitchen and stop at the fridge."))
    _run(agent, env, 25)
    decisions = [r for r in agent.records if r.kind == "decision"]
    follows = [r for r in agent.records if r.kind == "follow"]
    assert len(decisions) >= 1 and len(follows) >= 5
    assert all("VQ" not in r.timings_ms for r in follows)  # following never calls the planner
    assert all(k in decisions[0].timings_ms for k in ("IS", "PU", "WG", "BR", "VQ", "PP"))
    first = planner.contexts[0]
    assert first.images.front is not None and first.images.bev is not None
    assert first.images.front.shape == (480, 640, 3) and {w.id for w in first.waypoints} == set(
        range(1, len(first.waypoints) + 1))
    moved = np.linalg.norm(agent.records[-1].position[:2] - np.array([1.0, 2.6]))
    assert moved > 1.0


def test_backtracking_returns_to_the_subtask_start(house: tuple[object, NavEnv]) -> None:
    scene, env = house
    config = replace(AgentConfig(), tracker=TrackerConfig(step_limit=20, retries=1))
    planner = ScriptedPlanner([None] * 6)
    agent = _agent(scene, planner, config)
    start = np.array([1.0, 2.6, 0.0])
    env.reset(options={"pose": Pose(start, 0.0)})
    agent.reset(AgentTask("Walk into the kitchen and stop at the fridge."))
    _run(agent, env, 60)
    assert agent.backtrack_triggers == 1  # subtask 1 ran past its 20-step limit once
    after = [r for r in agent.records if r.step > 20]
    closest = min(float(np.linalg.norm(r.position[:2] - start[:2])) for r in after)
    assert closest < 0.6  # it drove back to where the subtask began


def test_polar_action_space_emits_polar_actions() -> None:
    scene = samples.two_room_house()
    env = NavEnv(scene, config=EnvConfig(action_space="polar"))
    agent = _agent(scene, ScriptedPlanner([AROUND, None, STOP, STOP]), agent_config_for("polar"))
    env.reset(options={"pose": Pose([1.0, 2.6, 0.0], 0.0)})
    agent.reset(AgentTask("Walk into the kitchen and stop at the fridge."))
    actions = _run(agent, env, 30)
    assert all(isinstance(a, PolarAction) for a in actions)
    assert actions[0].turn_rad == pytest.approx(np.pi) and actions[0].forward_m == 0.0  # type: ignore[union-attr]
    assert any(a.forward_m > 0.3 for a in actions if isinstance(a, PolarAction))
