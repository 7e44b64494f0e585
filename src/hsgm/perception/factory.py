"""Segmenters by name: a plain dict from name to factory (no registry, no plug-ins)."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from hsgm.errors import ConfigError
from hsgm.perception.base import Segmenter
from hsgm.perception.ground_truth import GroundTruthSegmenter
from hsgm.perception.yoloe import YoloEConfig, YoloESegmenter


def _ground_truth(**kwargs: Any) -> Segmenter:
    """kwargs: instance_table (e.g. scene.instances), ignore, min_pixels."""
    return GroundTruthSegmenter(**kwargs)


def _yoloe(**kwargs: Any) -> Segmenter:
    """kwargs: the fields of `YoloEConfig` (weights, text_encoder, conf, ...)."""
    return YoloESegmenter.from_config(YoloEConfig(**kwargs))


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
