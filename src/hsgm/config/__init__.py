"""Tools for trees of frozen config dataclasses: `--set` overrides and TOML / JSON rendering.

The experiment's own tree (`ExperimentConfig`) lives with the evaluator
(`hsgm.eval.experiment`); its presets in `hsgm.presets`.
"""

from hsgm.config.overrides import apply_overrides, coerce, parse_assignment, replace_path, set_path
from hsgm.config.render import field_docs, leaves, to_data, to_json, to_toml

__all__ = [
    "apply_overrides",
    "coerce",
    "field_docs",
    "leaves",
    "parse_assignment",
    "replace_path",
    "set_path",
    "to_data",
    "to_json",
    "to_toml",
]
