"""Planner factories by name ("heuristic", "oracle", "vlm"); no global registry.

Each name maps to a `PlannerSpec`: its factory, whether it is built with the episode's
privileged information (the oracle only: the evaluator hands it over through the factory,
never through the decision context), and how it runs the subtask tracker.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

from hsgm.errors import ConfigError
from hsgm.planning.context import Planner
from hsgm.planning.heuristic import HeuristicConfig, HeuristicPlanner
from hsgm.planning.oracle import OracleConfig, OraclePlanner, PrivilegedInfo
from hsgm.planning.subtasks import TrackerConfig
from hsgm.planning.vlm import VLMConfig, VLMPlanner


def _heuristic(config: HeuristicConfig | None = None) -> Planner:
    return HeuristicPlanner(config)


def _oracle(config: OracleConfig | None = None, privileged: PrivilegedInfo | None = None) -> Planner:
    return OraclePlanner(config, privileged)


def _vlm(config: VLMConfig | None = None, api_key: str | None = None) -> Planner:
    return VLMPlanner(config, api_key=api_key)


def _no_retries(tracker: TrackerConfig) -> TrackerConfig:
    """One subtask and no language: its step budget means nothing; never backtrack."""
    return replace(tracker, retries=0)


@dataclass(frozen=True)
class PlannerSpec:
    """How to build one kind of planner."""

    factory: Callable[..., Planner]
    config: type  # the planner's own config class (its factory's `config`)
    privileged: bool = False  # built with the episode's `PrivilegedInfo` (simulator knowledge)
    tracker: Callable[[TrackerConfig], TrackerConfig] = lambda t: t  # its subtask tracker settings


PLANNER_FACTORIES: dict[str, PlannerSpec] = {
    "heuristic": PlannerSpec(_heuristic, HeuristicConfig),
    "oracle": PlannerSpec(_oracle, OracleConfig, privileged=True, tracker=_no_retries),
    "vlm": PlannerSpec(_vlm, VLMConfig),
}


def planner_spec(name: str) -> PlannerSpec:
    """The spec of planner `name`; an unknown name is a `ConfigError` listing the choices."""
    try:
        return PLANNER_FACTORIES[name]
    except KeyError:
        raise ConfigError(f"unknown planner {name!r}: choose one of {', '.join(sorted(PLANNER_FACTORIES))}") from None


def make_planner(name: str, privileged: PrivilegedInfo | None = None, **kwargs: Any) -> Planner:
    """A new planner by name; kwargs: `config` (its own config), `api_key` (vlm). `privileged` is
    accepted only by a planner whose spec asks for it (the oracle)."""
    spec = planner_spec(name)
    if privileged is not None and not spec.privileged:
        raise ConfigError(f"planner {name!r} sees only what a robot could see; it takes no privileged information")
    if spec.privileged:
        kwargs["privileged"] = privileged
    try:
        return spec.factory(**kwargs)
    except TypeError as exc:  # a misspelt keyword
        raise ConfigError(f"planner {name!r}: {exc}") from exc
