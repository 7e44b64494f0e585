"""`ExperimentConfig`: the one frozen tree of an evaluation's settings.

It composes the components' own configs, each defined beside its component:
`env` (the simulator: action space, step sizes, step cap, camera rig), `agent`
(map, decision, control, BEV, subtasks), `segmenter`, `planner` (the chosen
planner's own config: `HeuristicConfig`, `OracleConfig` or `VLMConfig`) and
`run` (how the episodes are spread and resumed). A setting lives in one place:
the agent's motion primitives and the VLM's chain-of-thought switch are derived
from `env` and `agent.cot` when the tree is built, and `--set` refuses to set them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from hsgm.agent.config import AgentConfig
from hsgm.config import apply_overrides, replace_path, to_data, to_json, to_toml
from hsgm.control.config import MotionConfig
from hsgm.errors import ConfigError
from hsgm.eval.episode import EpisodeConfig
from hsgm.eval.runner import RunConfig
from hsgm.perception.factory import SegmenterConfig
from hsgm.planning.heuristic import HeuristicConfig
from hsgm.planning.oracle import OracleConfig
from hsgm.planning.vlm import VLMConfig
from hsgm.sim.env import EnvConfig

PlannerConfig = HeuristicConfig | OracleConfig | VLMConfig
PLANNER_CONFIGS: Mapping[str, type[PlannerConfig]] = {
    "heuristic": HeuristicConfig,
    "oracle": OracleConfig,
    "vlm": VLMConfig,
}
DERIVED: Mapping[str, str] = {
    "agent.control.follower.motion": "set env.action_space / env.forward_step_m / env.turn_angle_deg / "
                                     "env.polar_max_forward_m instead",
    "planner.cot": "set agent.cot instead (the ablation switch)",
}


@dataclass(frozen=True)
class ExperimentConfig:
    """Everything one evaluation is run with; build it from a preset (`hsgm.presets.preset`)."""

    env: EnvConfig = field(default_factory=EnvConfig)
    agent: AgentConfig = field(default_factory=AgentConfig)
    segmenter: SegmenterConfig = field(default_factory=SegmenterConfig)
    planner: PlannerConfig = field(default_factory=HeuristicConfig)
    run: RunConfig = field(default_factory=RunConfig)

    def __post_init__(self) -> None:
        if not isinstance(self.planner, tuple(PLANNER_CONFIGS.values())):
            raise ConfigError(f"ExperimentConfig.planner must be one of {', '.join(PLANNER_CONFIGS)}' configs")
        object.__setattr__(self, "agent", _agent_moving_as(self.agent, self.env))
        if isinstance(self.planner, VLMConfig) and self.planner.cot != self.agent.cot:
            object.__setattr__(self, "planner", replace(self.planner, cot=self.agent.cot))

    @property
    def planner_name(self) -> str:
        """'heuristic', 'oracle' or 'vlm': the kind of `planner`."""
        return planner_kind(self.planner) or "heuristic"

    def with_planner(self, name: str) -> ExperimentConfig:
        """This tree with the planner `name` in its default config (kept when it is that kind already)."""
        if name not in PLANNER_CONFIGS:
            raise ConfigError(f"--planner {name!r} is unknown: choose one of {', '.join(PLANNER_CONFIGS)}")
        return self if self.planner_name == name else replace(self, planner=PLANNER_CONFIGS[name]())

    def with_overrides(self, assignments: Sequence[str]) -> ExperimentConfig:
        """This tree with `--set PATH=VALUE` assignments applied (`planner=NAME` switches the planner)."""
        tree = self
        for text in assignments:
            key, _, value = text.partition("=")
            key = key.strip()
            if key == "planner" and value.strip() in PLANNER_CONFIGS:
                tree = tree.with_planner(value.strip())
                continue
            for path, what in DERIVED.items():
                if key == path or key.startswith(path + "."):
                    raise ConfigError(f"--set {key}: derived from another setting; {what}")
            tree = apply_overrides(tree, [text])
        return tree

    def with_values(self, values: Mapping[str, Any]) -> ExperimentConfig:
        """This tree with typed values set at dotted paths (the CLI's shortcut flags); None skips a path."""
        tree = self
        for path, value in values.items():
            if value is not None:
                tree = replace_path(tree, tuple(path.split(".")), value)
        return tree

    def episode_settings(self) -> EpisodeConfig:
        """What each worker runs an episode with: the tree's parts, the planner by name and config."""
        vlm = self.planner if isinstance(self.planner, VLMConfig) else VLMConfig()
        own = None if isinstance(self.planner, VLMConfig) else self.planner
        run = self.run
        return EpisodeConfig(
            planner=self.planner_name, planner_config=own, segmenter=self.segmenter.kind,
            segmenter_kwargs=self.segmenter.factory_kwargs(), agent=self.agent, env=self.env, vlm=vlm,
            scenes_dir=run.scenes_dir, episode_time_limit_s=run.episode_time_limit_s,
            objectnav_success_m=run.objectnav_success_m, save_images=run.save_images, dataset_name=run.dataset,
        )

    def to_data(self) -> dict[str, Any]:
        """Plain data (JSON types), the planner's group with its `kind`."""
        return dict(to_data(self, planner_kind))

    def to_json(self) -> str:
        return to_json(self, planner_kind)

    def to_toml(self, docs: bool = True) -> str:
        return to_toml(self, planner_kind, docs)


def planner_kind(node: Any) -> str | None:
    """The planner name of a planner config (None for any other group)."""
    return next((name for name, cls in PLANNER_CONFIGS.items() if type(node) is cls), None)


def _agent_moving_as(agent: AgentConfig, env: EnvConfig) -> AgentConfig:
    """`agent` whose controller emits `env`'s primitives (action space, step and turn sizes)."""
    motion = MotionConfig(action_space=env.action_space, turn_step_deg=env.turn_angle_deg,
                          forward_step_m=env.forward_step_m, max_forward_m=env.polar_max_forward_m)
    follower = agent.control.follower
    if follower.motion == motion:
        return agent
    control = replace(agent.control, follower=replace(follower, motion=motion))
    return replace(agent, control=control)


def changed_fields(a: ExperimentConfig, b: ExperimentConfig) -> list[str]:
    """Dotted paths of the leaves where two trees differ (a planner of another kind: 'planner')."""
    return _diff(a.to_data(), b.to_data(), ())


def _diff(a: Any, b: Any, path: tuple[str, ...]) -> list[str]:
    if isinstance(a, dict) and isinstance(b, dict) and a.get("kind") == b.get("kind"):
        keys = list(a) + [k for k in b if k not in a]
        return [p for k in keys for p in _diff(a.get(k), b.get(k), (*path, k))]
    return [] if a == b else [".".join(path) or "(root)"]


__all__ = ["DERIVED", "PLANNER_CONFIGS", "ExperimentConfig", "PlannerConfig", "changed_fields", "planner_kind"]
