"""Planners see only what a robot could see: simulator knowledge reaches the oracle alone, through its factory."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hsgm.agent import AgentTask as AgentsTask
from hsgm.errors import ConfigError
from hsgm.planning.context import AgentTask, DecisionContext
from hsgm.planning.factory import PLANNER_FACTORIES, make_planner, planner_spec
from hsgm.planning.oracle import OraclePlanner, PrivilegedInfo

PRIVILEGED_FIELDS = {f.name for f in dataclasses.fields(PrivilegedInfo)} - {"episode_id"}


@pytest.mark.parametrize("cls", [DecisionContext, AgentTask])
def test_what_every_planner_is_given_holds_no_simulator_knowledge(cls: type) -> None:
    names = {f.name for f in dataclasses.fields(cls)}
    assert {"goal_position", "reference_path", "goal_distance"} == PRIVILEGED_FIELDS
    assert not names & PRIVILEGED_FIELDS
    assert not any("geodesic" in n or "reference" in n or n.startswith("goal_p") for n in names)


def test_the_agents_task_is_the_planners_task() -> None:
    assert AgentsTask is AgentTask


def test_only_the_oracle_is_built_with_privileged_information() -> None:
    assert [name for name, spec in PLANNER_FACTORIES.items() if spec.privileged] == ["oracle"]
    info = PrivilegedInfo("1", goal_position=np.array([1.0, 0.0, 0.0]))
    oracle = make_planner("oracle", privileged=info)
    assert isinstance(oracle, OraclePlanner) and oracle.privileged is info
    for name in ("heuristic", "vlm"):
        with pytest.raises(ConfigError, match=f"planner '{name}' sees only what a robot could see"):
            make_planner(name, privileged=info)


def test_planner_specs_name_the_choices() -> None:
    with pytest.raises(ConfigError, match="unknown planner 'gpt': choose one of heuristic, oracle, vlm"):
        planner_spec("gpt")
    with pytest.raises(ConfigError, match=r"planner 'heuristic':.*unexpected keyword"):
        make_planner("heuristic", settings=None)
