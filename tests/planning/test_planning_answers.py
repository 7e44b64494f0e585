"""Tolerant answer parsing, action labels, and the planner factory."""

from __future__ import annotations

import pytest

from hsgm.errors import ConfigError, PlannerError
from hsgm.planning import (
    AROUND,
    LEFT,
    STOP,
    ActionKind,
    HeuristicPlanner,
    OraclePlanner,
    PlannerAction,
    VLMConfig,
    VLMPlanner,
    make_planner,
)
from hsgm.planning.answers import extract_json, parse_fields
from hsgm.planning.vlm import price_of


@pytest.mark.parametrize(
    ("text", "action"),
    [
        ('{"action": "3"}', "3"),
        ('```json\n{"Action": 4, "plan": "go"}\n```', 4),
        ('Sure! {"thought": "a } in text", "action": "LEFT"} and some trailing words', "LEFT"),
        ("Movement: none\nThought: the door is ahead\nAction: 3", "3"),
        ("**Action:** STOP", "STOP"),
    ],
)
def test_tolerant_parser(text: str, action: object) -> None:
    assert parse_fields(text)["action"] == action


def test_extract_json_rejects_non_objects() -> None:
    assert extract_json("[1, 2]") is None and extract_json("") is None


@pytest.mark.parametrize(
    ("value", "expected"),
    [
        ("3", PlannerAction.to_waypoint(3)),
        (5, PlannerAction.to_waypoint(5)),
        ("waypoint 2", PlannerAction.to_waypoint(2)),
        ("Turn Left", LEFT),
        ("around", AROUND),
        ("STOP.", STOP),
        ("fly", None),
        (True, None),
        (None, None),
    ],
)
def test_action_labels(value: object, expected: PlannerAction | None) -> None:
    assert PlannerAction.parse(value) == expected
    if expected is not None:
        assert PlannerAction.parse(expected.label) == expected


def test_waypoint_action_needs_an_id() -> None:
    with pytest.raises(PlannerError):
        PlannerAction(ActionKind.WAYPOINT)
    with pytest.raises(PlannerError):
        PlannerAction(ActionKind.STOP, 2)


def test_factory_by_name() -> None:
    assert isinstance(make_planner("heuristic"), HeuristicPlanner)
    assert isinstance(make_planner("oracle"), OraclePlanner)
    vlm = make_planner("vlm", config=VLMConfig(base_url="http://127.0.0.1:9/v1"), api_key="k")
    assert isinstance(vlm, VLMPlanner)
    with pytest.raises(ConfigError, match="heuristic, oracle, vlm"):
        make_planner("gpt")


def test_price_table_prefix_and_unknown_models() -> None:
    prices = {"gpt-4o": (2.5, 10.0), "gpt-4o-mini": (0.15, 0.6)}
    assert price_of(prices, "gpt-4o-mini-2024-07-18", 1_000_000, 0) == pytest.approx(0.15)
    assert price_of(prices, "qwen2.5-vl", 10_000, 10_000) == 0.0


def test_settings_are_validated() -> None:
    with pytest.raises(ConfigError):
        VLMConfig(retries=-1)
