"""Named presets: the paper's set-up, VLN-CE's standard one, ours, and the paper's ablations.

A base preset is a whole `ExperimentConfig`:
- `paper`: the paper's rig (480 x 640, HFOV 135 deg, pitch -35 deg, 1.2 m), the authors'
  turn-then-move motion (`polar`), the paper's 200-step cap and 0.3 m ObjectNav success,
  GPT-5 as the VLM;
- `vlnce-standard`: VLN-CE's standard agent protocol (15 deg turns, 0.25 m forward steps,
  the 500-step cap) with the paper's rig and VLM;
- `ours`: this project's defaults (the embedded heuristic planner, VLN-CE's action space).

An ablation is a function of the `AgentConfig`, so it applies on any base: the BEV layers
(none / geo / geo+sem / geo+sem+dec), w/o subtask decomposition, w/o plan-control
separation (straight-line controller), w/o structured chain of thought.
`preset("paper,no-cot")` is the paper's set-up with one ablation.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

from hsgm.agent.config import AgentConfig
from hsgm.control.config import ControlConfig
from hsgm.errors import ConfigError
from hsgm.eval.experiment import ExperimentConfig
from hsgm.eval.runner import RunConfig
from hsgm.mapping.bev import BevChannels
from hsgm.planning.vlm import VLMConfig
from hsgm.sim.env import EnvConfig

Preset = Callable[[AgentConfig], AgentConfig]
PAPER_VLM = VLMConfig(model="gpt-5")  # the paper's VLM in all its experiments


def _paper() -> ExperimentConfig:
    env = EnvConfig(action_space="polar", max_steps=200)
    return ExperimentConfig(env=env, planner=PAPER_VLM, run=RunConfig(objectnav_success_m=0.3))


def _vlnce_standard() -> ExperimentConfig:
    env = EnvConfig(action_space="vlnce", forward_step_m=0.25, turn_angle_deg=15.0, max_steps=500)
    return ExperimentConfig(env=env, planner=PAPER_VLM)


BASES: dict[str, Callable[[], ExperimentConfig]] = {
    "paper": _paper,
    "vlnce-standard": _vlnce_standard,
    "ours": ExperimentConfig,
}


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


def preset_names() -> tuple[str, ...]:
    """Every name `preset` takes: the bases, then the ablations."""
    return (*BASES, *ABLATIONS)


def preset(spec: str = "ours") -> ExperimentConfig:
    """The tree of `spec`: a base name, optionally followed by ablations ('paper,no-cot'); an
    ablation alone applies to `ours`."""
    names = [p.strip() for p in spec.split(",") if p.strip()] or ["ours"]
    unknown = [n for n in names if n not in BASES and n not in ABLATIONS]
    if unknown:
        raise ConfigError(f"unknown preset '{unknown[0]}': choose from {', '.join(preset_names())}")
    bases = [n for n in names if n in BASES]
    if len(bases) > 1 or (bases and names[0] != bases[0]):
        raise ConfigError(f"preset '{spec}': name at most one base ({', '.join(BASES)}), first, then ablations")
    tree = BASES[bases[0] if bases else "ours"]()
    for name in names[len(bases):]:
        tree = replace(tree, agent=ablation(name)(tree.agent))
    return tree
