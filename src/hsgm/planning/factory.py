"""Planner factories by name ("heuristic", "oracle", "vlm"); no global registry."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from hsgm.errors import ConfigError
from hsgm.planning.context import Planner
from hsgm.planning.heuristic import HeuristicConfig, HeuristicPlanner
from hsgm.planning.oracle import OracleConfig, OraclePlanner
from hsgm.planning.vlm import VLMPlanner, VLMSettings


def _heuristic(config: HeuristicConfig | None = None, **_: Any) -> Planner:
    return HeuristicPlanner(config)


def _oracle(config: OracleConfig | None = None, **_: Any) -> Planner:
    return OraclePlanner(config)


def _vlm(settings: VLMSettings | None = None, api_key: str | None = None, **_: Any) -> Planner:
    return VLMPlanner(settings, api_key=api_key)


PLANNER_FACTORIES: dict[str, Callable[..., Planner]] = {
    "heuristic": _heuristic,
    "oracle": _oracle,
    "vlm": _vlm,
}


def make_planner(name: str, **kwargs: Any) -> Planner:
    """A new planner by name; kwargs: `config` (heuristic / oracle), `settings`, `api_key` (vlm)."""
    try:
        factory = PLANNER_FACTORIES[name]
    except KeyError:
        raise ConfigError(f"unknown planner {name!r}: choose one of {', '.join(sorted(PLANNER_FACTORIES))}") from None
    return factory(**kwargs)
