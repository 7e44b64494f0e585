"""Agent settings: the map, decision, control, BEV and subtask configs plus the ablation switches."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from hsgm.control.config import ControlConfig, FollowerConfig, MotionConfig
from hsgm.errors import ConfigError
from hsgm.mapping.bev import BevChannels, BevConfig
from hsgm.mapping.config import MapConfig
from hsgm.mapping.decision_config import DecisionConfig
from hsgm.mapping.overlay import OverlayConfig
from hsgm.planning.context import OBJECTNAV_TEMPLATE
from hsgm.planning.subtasks import TrackerConfig


@dataclass(frozen=True)
class AgentConfig:
    """Everything `HSGMAgent` needs to know; defaults are the paper's."""

    map: MapConfig = field(default_factory=MapConfig)
    decision: DecisionConfig = field(default_factory=DecisionConfig)
    control: ControlConfig = field(default_factory=ControlConfig)
    bev: BevConfig = field(default_factory=BevConfig)
    overlay: OverlayConfig = field(default_factory=OverlayConfig)
    tracker: TrackerConfig = field(default_factory=TrackerConfig)
    subtasks: bool = True  # decompose the instruction (ablation: one subtask = the whole instruction)
    cot: bool = True  # ask the planner for structured reasoning (ablation: action only)
    turn_deg: float = 90.0  # LEFT / RIGHT turn of the planner; AROUND is 2x
    max_decisions_per_step: int = 4  # STOP confirmations / subtask hand-overs within one step
    decision_images: tuple[str, ...] = ("front", "left", "right", "bev")  # what the planner is shown
    collision_ratio: float = 0.5  # a forward move shorter than this fraction of its length is a collision
    record_images: bool = True  # keep the decision images in the step records (reports)

    def __post_init__(self) -> None:
        if self.max_decisions_per_step < 1:
            raise ConfigError("AgentConfig.max_decisions_per_step must be >= 1")
        unknown = set(self.decision_images) - {"front", "left", "right", "bev"}
        if unknown:
            raise ConfigError(f"AgentConfig.decision_images: unknown images {sorted(unknown)}")

    @property
    def action_space(self) -> str:
        return self.control.follower.motion.action_space


def agent_config_for(action_space: Literal["vlnce", "polar"] = "vlnce", **changes: object) -> AgentConfig:
    """An `AgentConfig` whose controller emits actions of `action_space`."""
    from dataclasses import replace

    motion = MotionConfig(action_space=action_space)
    control = ControlConfig(follower=FollowerConfig(motion=motion))
    return replace(AgentConfig(control=control), **changes)  # type: ignore[arg-type]


__all__ = ["OBJECTNAV_TEMPLATE", "AgentConfig", "BevChannels", "agent_config_for"]
