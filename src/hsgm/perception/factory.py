"""Segmenters by name: a plain dict from name to factory (no registry, no plug-ins)."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, fields
from typing import Any, Literal

from hsgm.errors import ConfigError
from hsgm.perception.base import Segmenter
from hsgm.perception.ground_truth import DEFAULT_MIN_PIXELS, GroundTruthSegmenter
from hsgm.perception.yoloe import YoloEConfig, YoloESegmenter


def _ground_truth(**kwargs: Any) -> Segmenter:
    """kwargs: instance_table (e.g. scene.instances), ignore, min_pixels."""
    return GroundTruthSegmenter(**kwargs)


def _yoloe(**kwargs: Any) -> Segmenter:
    """kwargs: the fields of `YoloEConfig` (weights, text_encoder, conf, ...)."""
    return YoloESegmenter.from_config(YoloEConfig(**kwargs))


@dataclass(frozen=True)
class SegmenterConfig:
    """Which segmenter the agent runs, and its settings."""

    kind: Literal["gt", "yoloe"] = "gt"  # gt: the simulator's instance ids; yoloe: YOLO-E on the RGB views
    min_pixels: int = DEFAULT_MIN_PIXELS  # gt: instances covering fewer pixels of a view are dropped
    yoloe: YoloEConfig = field(default_factory=YoloEConfig)  # yoloe: weights, vocabulary, thresholds

    def __post_init__(self) -> None:
        if self.kind not in SEGMENTERS:
            raise ConfigError(f"--segmenter {self.kind!r} is unknown: choose one of {', '.join(sorted(SEGMENTERS))}")
        if self.min_pixels < 1:
            raise ConfigError(f"SegmenterConfig.min_pixels must be >= 1, got {self.min_pixels}")

    def factory_kwargs(self) -> dict[str, Any]:
        """The keyword arguments of `make_segmenter(self.kind, ...)` (gt also needs `instance_table`)."""
        if self.kind == "gt":
            return {"min_pixels": self.min_pixels}
        return {f.name: getattr(self.yoloe, f.name) for f in fields(self.yoloe)}


SEGMENTERS: Mapping[str, Callable[..., Segmenter]] = {
    "gt": _ground_truth,
    "yoloe": _yoloe,
}


def make_segmenter(name: str, **kwargs: Any) -> Segmenter:
    """Build the segmenter called `name` ("gt" or "yoloe") from its keyword arguments."""
    try:
        factory = SEGMENTERS[name]
    except KeyError:
        raise ConfigError(
            f"unknown segmenter '{name}': choose one of {sorted(SEGMENTERS)}"
        ) from None
    try:
        return factory(**kwargs)
    except TypeError as exc:  # a misspelt or missing keyword
        raise ConfigError(f"segmenter '{name}': {exc}") from exc
