"""In-memory datasets: episodes (internal z-up frame) plus what their file carried besides.

`Dataset.kind` is one of `KINDS`. `extra` keeps the file's unmodelled top-level
fields so writing it back preserves them.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from hsgm.types import Episode, FloatArray, Goal

KINDS: tuple[str, ...] = ("r2r", "rxr", "objectnav")


@dataclass(frozen=True)
class GroundTruth:
    """One `_gt` record: VLN-CE action ids ending in 0 and the dense path (internal frame, m)."""

    actions: tuple[int, ...]
    forward_steps: int
    locations: FloatArray  # N x 3, start + one point after every forward step


@dataclass(frozen=True)
class ViewPoint:
    """An ObjectNav view point: agent position (internal frame, m), yaw (rad), IoU of the object."""

    position: FloatArray
    yaw: float
    iou: float
    rotation: tuple[float, ...] | None = None  # the file's quaternion, kept for exact round trips


@dataclass(frozen=True)
class ObjectGoal:
    """An ObjectNav goal object: centre (internal frame, m) and the points it is seen from."""

    object_id: int | str
    object_category: str
    position: FloatArray
    view_points: tuple[ViewPoint, ...]
    extra: Mapping[str, Any] = field(default_factory=dict)  # object_name, room_id, ...

    def as_goal(self, radius: float = 0.1) -> Goal:
        """The generic `Goal` (view points as an N x 3 array)."""
        vps = np.array([v.position for v in self.view_points]).reshape(-1, 3)
        return Goal(self.position, radius, str(self.object_id), vps)


@dataclass(frozen=True)
class Dataset:
    """Episodes of one split, with vocabulary, ground truth and ObjectNav goals."""

    kind: str
    episodes: tuple[Episode, ...]
    path: Path | None = None
    vocab: Mapping[str, Any] | None = None  # R2R's `instruction_vocab`, verbatim
    gt: Mapping[str, GroundTruth] = field(default_factory=dict)  # keyed by episode id
    goals_by_category: Mapping[str, tuple[ObjectGoal, ...]] = field(default_factory=dict)
    extra: Mapping[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.episodes)

    @property
    def scene_ids(self) -> tuple[str, ...]:
        """Distinct scene ids in first-seen order."""
        return tuple(dict.fromkeys(e.scene_id for e in self.episodes))

    def episode(self, episode_id: str) -> Episode:
        for e in self.episodes:
            if e.episode_id == str(episode_id):
                return e
        raise KeyError(episode_id)

    def filter(self, languages: tuple[str, ...] | None = None) -> Dataset:
        """Episodes whose instruction language is in `languages` (None keeps all)."""
        if languages is None:
            return self
        keep = tuple(e for e in self.episodes if e.instruction is not None and e.instruction.language in languages)
        ids = {e.episode_id for e in keep}
        return replace(self, episodes=keep, gt={k: v for k, v in self.gt.items() if k in ids})


def goals_key(scene_id: str, category: str) -> str:
    """habitat's `goals_by_category` key: `<scene file name>_<category>`."""
    return f"{Path(scene_id).name}_{category}"
