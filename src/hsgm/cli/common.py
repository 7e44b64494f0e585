"""Shared CLI helpers: resolving scene arguments, printing JSON."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from hsgm.errors import SceneError
from hsgm.scenes.io import MESH_SUFFIXES, load_scene
from hsgm.scenes.model import Scene


def resolve_scene(spec: str, up_axis: str | None = None) -> Scene:
    """A scene file path, `sample:<name>` (built-in sample), `house:<index>` (built-in spine house)
    or `open:<index>` (built-in open-style house)."""
    if spec.startswith("sample:"):
        from hsgm.scenes.samples import sample

        return sample(spec.split(":", 1)[1])
    if spec.startswith(("house:", "open:")):
        from hsgm.scenes.builtin import builtin_house, builtin_open_house

        kind, _, number = spec.partition(":")
        try:
            index = int(number)
        except ValueError as exc:
            raise SceneError(f"'{spec}': give a built-in house index, e.g. {kind}:0") from exc
        return builtin_house(index) if kind == "house" else builtin_open_house(index)
    path = Path(spec)
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise SceneError(f"'{spec}': give a scene file ({', '.join(MESH_SUFFIXES)}), sample:<name>, house:<index> "
                         "or open:<index>")
    return load_scene(path, up_axis)


def to_jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, np.floating | float):
        return round(float(value), 4) if np.isfinite(value) else None  # strict JSON: NaN (undefined) -> null
    if isinstance(value, np.integer):
        return int(value)
    return value


def print_json(value: Any) -> None:
    print(json.dumps(to_jsonable(value)))
