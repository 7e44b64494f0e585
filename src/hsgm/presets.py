"""Named presets: the paper's set-up, VLN-CE's standard one, and the paper's ablations.

Each preset is a function of the base `AgentConfig` so presets compose with the
CLI's other settings. The ablations are those of the paper's tables: BEV layers
(none / geo / geo+sem / geo+sem+dec), w/o subtask decomposition, w/o plan-control
separation (straight-line controller), w/o structured chain of thought.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

from hsgm.agent.config import AgentConfig
from hsgm.control.config import ControlConfig
from hsgm.errors import ConfigError
from hsgm.mapping.bev import BevChannels

Preset = Callable[[AgentConfig], AgentConfig]


def _bev(name: str) -> Preset:
    def apply(cfg: AgentConfig) -> AgentConfig:
        channels = BevChannels.from_ablation(name)
        images = cfg.decision_images if name != "none" else tuple(i for i in cfg.decision_images if i != "bev")
        return replace(cfg, bev=replace(cfg.bev, channels=channels), decision_images=images)

    return apply


def _straight(cfg: AgentConfig) -> AgentConfig:
    control = ControlConfig(controller="straight", astar=cfg.control.astar, follower=cfg.control.follower,
                            stuck=cfg.control.stuck)
    return replace(cfg, control=control)


ABLATIONS: dict[str, Preset] = {
    "full": lambda cfg: cfg,
    "bev-none": _bev("none"),
    "bev-geo": _bev("geo"),
    "bev-geo-sem": _bev("geo+sem"),
    "no-subtasks": lambda cfg: replace(cfg, subtasks=False),
    "no-plan-control": _straight,
    "no-cot": lambda cfg: replace(cfg, cot=False),
}

ABLATION_GROUPS: dict[str, tuple[str, ...]] = {
    "bev": ("bev-none", "bev-geo", "bev-geo-sem", "full"),
    "modules": ("full", "no-subtasks", "no-plan-control", "no-cot"),
    "all": ("bev-none", "bev-geo", "bev-geo-sem", "full", "no-subtasks", "no-plan-control", "no-cot"),
}


def ablation(name: str) -> Preset:
    """The preset called `name` (see `ABLATIONS`)."""
    try:
        return ABLATIONS[name]
    except KeyError:
        raise ConfigError(f"unknown ablation '{name}': choose from {', '.join(ABLATIONS)}") from None


def expand_ablations(spec: str) -> tuple[str, ...]:
    """'all', 'bev', 'modules' or a comma list of preset names -> preset names, in order."""
    names: list[str] = []
    for part in (p.strip() for p in spec.split(",") if p.strip()):
        for name in ABLATION_GROUPS.get(part, (part,)):
            ablation(name)
            if name not in names:
                names.append(name)
    if not names:
        raise ConfigError("--ablations needs at least one preset, e.g. --ablations all")
    return tuple(names)
