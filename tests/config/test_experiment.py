"""The experiment tree: presets, derived settings, and a round trip through `config show` and `--set`."""

from __future__ import annotations

import json
import subprocess
import sys
from typing import Any

import pytest

from hsgm.config import leaves
from hsgm.errors import ConfigError
from hsgm.eval.experiment import DERIVED, ExperimentConfig, changed_fields
from hsgm.planning.heuristic import HeuristicConfig
from hsgm.planning.vlm import VLMConfig
from hsgm.presets import BASES, preset, preset_names


def _text(value: Any) -> str | None:
    """How a leaf is written on the command line; None where it can't be (tuples of groups, tables)."""
    if value is None:
        return "none"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float, str)):
        return str(value)
    if isinstance(value, tuple) and all(isinstance(v, (int, float, str)) for v in value):
        return ",".join(str(v) for v in value)
    return None


def _assignments(tree: ExperimentConfig) -> list[str]:
    out = []
    for path, value in leaves(tree):
        dotted = ".".join(path)
        text = _text(value)
        if text is None or any(dotted.startswith(d) for d in DERIVED):
            continue
        out.append(f"{dotted}={text}")
    return out


@pytest.mark.parametrize("name", [*BASES, "paper,no-cot", "bev-geo", "no-plan-control"])
def test_a_preset_is_rebuilt_from_its_shown_leaves_by_set(name: str) -> None:
    tree = preset(name)
    rebuilt = ExperimentConfig().with_planner(tree.planner_name).with_overrides(_assignments(tree))
    assert changed_fields(rebuilt, tree) == []
    assert rebuilt == tree


def test_presets_differ_where_they_say() -> None:
    paper, standard, ours = preset("paper"), preset("vlnce-standard"), preset("ours")
    assert (paper.env.action_space, paper.env.max_steps, paper.planner_name) == ("polar", 200, "vlm")
    assert isinstance(paper.planner, VLMConfig) and paper.planner.model == "gpt-5"
    assert (standard.env.action_space, standard.env.forward_step_m, standard.env.turn_angle_deg,
            standard.env.max_steps) == ("vlnce", 0.25, 15.0, 500)
    assert isinstance(ours.planner, HeuristicConfig) and ours == ExperimentConfig()
    assert changed_fields(paper, standard) == ["env.action_space", "env.max_steps",
                                               "agent.control.follower.motion.action_space", "run.objectnav_success_m"]
    assert paper.run.objectnav_success_m == 0.3 and standard.run.objectnav_success_m == 0.1


def test_ablations_apply_on_a_base() -> None:
    tree = preset("paper,bev-geo")
    assert tree.env.action_space == "polar"
    assert (tree.agent.bev.channels.geometric, tree.agent.bev.channels.semantic) == (True, False)
    assert preset("no-cot").agent.cot is False and preset("no-cot").env == preset("ours").env


def test_the_agent_moves_as_the_env_says() -> None:
    tree = ExperimentConfig().with_overrides(["env.action_space=polar", "env.forward_step_m=0.5",
                                               "env.turn_angle_deg=30"])
    motion = tree.agent.control.follower.motion
    assert (motion.action_space, motion.forward_step_m, motion.turn_step_deg) == ("polar", 0.5, 30.0)


@pytest.mark.parametrize("text", ["agent.control.follower.motion.forward_step_m=0.5", "planner.cot=false"])
def test_derived_settings_are_refused(text: str) -> None:
    tree = preset("paper")
    with pytest.raises(ConfigError, match="derived from another setting"):
        tree.with_overrides([text])


def test_the_vlm_reasons_as_the_agent_ablation_says() -> None:
    tree = preset("paper").with_overrides(["agent.cot=false"])
    assert isinstance(tree.planner, VLMConfig) and tree.planner.cot is False


def test_planner_history_length_and_switching_planners() -> None:
    tree = preset("paper").with_overrides(["planner.history_length=16"])
    assert isinstance(tree.planner, VLMConfig) and tree.planner.history_length == 16
    heuristic = tree.with_overrides(["planner=heuristic", "planner.goal_ring_m=2.0"])
    assert isinstance(heuristic.planner, HeuristicConfig) and heuristic.planner.goal_ring_m == 2.0
    with pytest.raises(ConfigError, match="unknown field; 'planner' has stop_distance_m"):
        heuristic.with_overrides(["planner.history_length=3"])


def test_unknown_presets_name_the_choices() -> None:
    with pytest.raises(ConfigError, match="unknown preset 'papr': choose from paper, vlnce-standard, ours, full"):
        preset("papr")
    with pytest.raises(ConfigError, match="at most one base"):
        preset("paper,ours")
    assert set(BASES) < set(preset_names())


def _hsgm(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "hsgm.cli.main", *args], capture_output=True, text=True, check=False)


def test_config_show_json_is_the_resolved_tree() -> None:
    done = _hsgm("config", "show", "--preset", "paper", "--set", "planner.history_length=16", "--format", "json")
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    assert data["planner"]["kind"] == "vlm" and data["planner"]["history_length"] == 16
    assert data == preset("paper").with_overrides(["planner.history_length=16"]).to_data()


def test_config_show_toml_carries_doc_lines() -> None:
    done = _hsgm("config", "show", "--preset", "vlnce-standard")
    assert done.returncode == 0, done.stderr
    assert 'action_space = "vlnce"  # VLN-CE discrete' in done.stdout
    assert '[planner]\nkind = "vlm"\n' in done.stdout and "history_length = 8  # earlier decisions" in done.stdout


def test_a_bad_set_is_one_line_and_exit_2() -> None:
    done = _hsgm("config", "show", "--set", "agent.bev.size_m=big")
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.strip() == "hsgm: error: --set agent.bev.size_m=big: expected a number"
