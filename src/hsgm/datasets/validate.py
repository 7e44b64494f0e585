"""Field checks for episode files: every failure names the file, the episode id and the field.

A `Where` carries the context (file, episode id); the `read_*` helpers take one
field of a JSON record, check its type and finiteness, and raise `DatasetError`.
Positions in messages are in the file's frame (habitat's, y up), as the user wrote
them: `file_point` turns an internal (z-up) point back into it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path, PurePosixPath
from typing import Any

import numpy as np

from hsgm.errors import DatasetError
from hsgm.geometry.frames import internal_to_habitat
from hsgm.types import FloatArray

_MISSING = object()


@dataclass(frozen=True)
class Where:
    """Where a record sits: the file and the episode id (None for top-level fields)."""

    file: str
    episode_id: str | None = None

    def fail(self, field: str, problem: str) -> DatasetError:
        """A `DatasetError` naming file, episode and field, with a hint to fix it."""
        ep = f"episode {self.episode_id}" if self.episode_id is not None else "top level"
        return DatasetError(f"{self.file}: {ep}: field '{field}': {problem}; fix the file or regenerate it")


def file_point(point_internal: Any, decimals: int = 3) -> list[float]:
    """An internal (z-up) point as the episode file writes it: habitat's frame, y up, rounded."""
    p = internal_to_habitat(np.asarray(point_internal, dtype=np.float64).reshape(3))
    return [round(float(c), decimals) + 0.0 for c in p]  # + 0.0: no "-0.0"


def _type_name(value: object) -> str:
    return "null" if value is None else type(value).__name__


def read_field(record: Mapping[str, Any], key: str, where: Where, prefix: str = "") -> Any:
    """`record[key]`, or `DatasetError` when it is missing."""
    value = record.get(key, _MISSING)
    if value is _MISSING:
        raise where.fail(prefix + key, "required field is missing")
    return value


def read_mapping(value: object, field: str, where: Where) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise where.fail(field, f"expected an object, got {_type_name(value)}")
    return value


def read_list(value: object, field: str, where: Where) -> list[Any]:
    if not isinstance(value, list):
        raise where.fail(field, f"expected a list, got {_type_name(value)}")
    return value


def read_str(value: object, field: str, where: Where) -> str:
    if not isinstance(value, str):
        raise where.fail(field, f"expected a string, got {_type_name(value)}")
    return value


def read_int(value: object, field: str, where: Where) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise where.fail(field, f"expected an integer, got {_type_name(value)}")
    return value


def read_float(value: object, field: str, where: Where) -> float:
    """A finite JSON number (int or float)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise where.fail(field, f"expected a number, got {_type_name(value)}")
    if not math.isfinite(value):
        raise where.fail(field, f"expected a finite number, got {value}")
    return float(value)


def read_vector(value: object, n: int, field: str, where: Where) -> FloatArray:
    """A list of `n` finite numbers."""
    items = read_list(value, field, where)
    if len(items) != n:
        raise where.fail(field, f"expected {n} numbers, got {len(items)}")
    return np.array([read_float(v, f"{field}[{i}]", where) for i, v in enumerate(items)])


def read_points(value: object, field: str, where: Where) -> FloatArray:
    """A list of [x, y, z] points -> (N, 3) array (habitat frame, unchanged)."""
    items = read_list(value, field, where)
    if not items:
        return np.zeros((0, 3))
    arr = np.asarray(items, dtype=object)
    if arr.ndim == 2 and arr.shape[1] == 3 and all(_is_number(v) for v in arr.ravel()):
        pts = arr.astype(np.float64)
        if np.all(np.isfinite(pts)):
            return pts
    return np.stack([read_vector(p, 3, f"{field}[{i}]", where) for i, p in enumerate(items)])


def _is_number(v: object) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def read_episode_id(record: Mapping[str, Any], where: Where) -> str:
    """`episode_id` as a string: JSON int or string accepted."""
    value = read_field(record, "episode_id", where)
    if isinstance(value, bool) or not isinstance(value, int | str):
        raise where.fail("episode_id", f"expected an integer or a string, got {_type_name(value)}")
    return str(value)


def read_int_list(value: object, field: str, where: Where) -> list[int]:
    items = read_list(value, field, where)
    return [read_int(v, f"{field}[{i}]", where) for i, v in enumerate(items)]


def check_scene_id(scene_id: str, where: Where) -> str:
    """Refuse a `scene_id` that is absolute or climbs out of the scenes directory."""
    if not scene_id:
        raise where.fail("scene_id", "is empty")
    pure = PurePosixPath(scene_id.replace("\\", "/"))
    if pure.is_absolute() or (len(scene_id) > 1 and scene_id[1] == ":"):
        raise where.fail("scene_id", f"'{scene_id}' is absolute; give a path relative to the scenes directory")
    depth = 0
    for part in pure.parts:
        depth += -1 if part == ".." else (0 if part == "." else 1)
        if depth < 0:
            raise where.fail("scene_id", f"'{scene_id}' resolves outside the scenes directory")
    return scene_id


def resolve_scene_path(scene_id: str, scenes_dir: str | Path, where: Where | None = None) -> Path:
    """`scenes_dir / scene_id`, refused (DatasetError) if it resolves outside `scenes_dir`.

    Symbolic links are resolved before the check.
    """
    where = where or Where("<episode>")
    check_scene_id(scene_id, where)
    root = Path(scenes_dir).expanduser().resolve()
    path = (root / scene_id).resolve()
    if not path.is_relative_to(root):
        raise where.fail("scene_id", f"'{scene_id}' resolves outside the scenes directory {root}")
    return path


def require_keys(record: Mapping[str, Any], keys: Sequence[str], where: Where) -> None:
    """Raise for the first key of `keys` missing from `record`."""
    for key in keys:
        read_field(record, key, where)
