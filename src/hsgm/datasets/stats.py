"""Summary statistics of a split (what `hsgm dataset stats --json` prints).

Floors are told apart from heights alone (no scene needed): an episode is
multi-floor when its goal (R2R / RxR: the goal or a reference point; ObjectNav: every
view point of the closest goal object) is more than `FLOOR_GAP_M` above or below
the start.

Scene statistics (`rooms_per_house`, `open_plan_fraction`: the share of rooms joined to
another by an opening at least `WIDE_OPENING_M` wide, `triangles_mean`) need the
scenes; without them they are None.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from hsgm.datasets.dataset import Dataset
from hsgm.datasets.relations import WIDE_OPENING_M
from hsgm.scenes.model import Scene
from hsgm.types import Episode

FLOOR_GAP_M = 1.0  # storeys are >= 2.5 m apart; stairs are the only way between
_SENTENCE_END = re.compile(r"[.!?]+")


def sentence_count(text: str) -> int:
    """Sentences in an instruction: stretches of words ended by '.', '!' or '?' (or the end)."""
    return sum(1 for part in _SENTENCE_END.split(text) if part.strip())


def dataset_stats(dataset: Dataset, scenes: Mapping[str, Scene] | None = None) -> dict[str, Any]:
    """episodes, scenes, geodesic mean / median (m), instruction words, multi-floor share, ...

    `scenes` (by `scene_id`) adds rooms per house, the open-plan share and triangles.
    """
    eps = dataset.episodes
    geo = np.array([e.geodesic_distance for e in eps if e.geodesic_distance is not None])
    words = [len(e.instruction.text.split()) for e in eps if e.instruction is not None]
    sentences = [sentence_count(e.instruction.text) for e in eps if e.instruction is not None]
    refs = [len(e.reference_path) for e in eps if e.reference_path is not None]
    multi = [is_multi_floor(e, dataset) for e in eps]
    return {
        "kind": dataset.kind,
        "episodes": len(eps),
        "scenes": len(dataset.scene_ids),
        "geodesic_mean": _mean(geo),
        "geodesic_median": float(np.median(geo)) if len(geo) else None,
        "geodesic_min": float(geo.min()) if len(geo) else None,
        "geodesic_max": float(geo.max()) if len(geo) else None,
        "instruction_words_mean": _mean(words),
        "instruction_words_min": min(words, default=None),
        "instruction_words_max": max(words, default=None),
        "multi_floor_fraction": _mean([float(m) for m in multi]),
        "reference_points_mean": _mean(refs),
        "multi_floor_scenes": len({e.scene_id for e, m in zip(eps, multi, strict=True) if m}),
        "instruction_words_median": float(np.median(words)) if words else None,
        "instruction_words_p90": float(np.percentile(words, 90)) if words else None,
        "sentences_mean": _mean(sentences),
        **scene_stats([scenes[i] for i in dataset.scene_ids if i in scenes] if scenes else []),
    }


def scene_stats(scenes: Sequence[Scene]) -> dict[str, float | None]:
    """Rooms per house, the share of rooms with a wide opening to another, triangles per house."""
    if not scenes:
        return {"rooms_per_house": None, "open_plan_fraction": None, "triangles_mean": None}
    rooms = sum(len(s.rooms) for s in scenes)
    open_rooms = sum(len(open_plan_rooms(s)) for s in scenes)
    return {
        "rooms_per_house": rooms / len(scenes),
        "open_plan_fraction": open_rooms / rooms if rooms else 0.0,
        "triangles_mean": float(np.mean([len(s.faces) for s in scenes])),
    }


def open_plan_rooms(scene: Scene) -> set[int]:
    """Ids of rooms joined to another room by an opening at least `WIDE_OPENING_M` wide."""
    rooms = {r.id for r in scene.rooms}
    return {rid for d in scene.doorways if d.width >= WIDE_OPENING_M for rid in d.rooms if rid in rooms}


def _mean(values: Any) -> float | None:
    arr = np.asarray(values, dtype=np.float64)
    return float(arr.mean()) if arr.size else None


def is_multi_floor(episode: Episode, dataset: Dataset) -> bool:
    """Whether the episode's goal lies on another storey than its start (by height)."""
    z0 = float(episode.start_position[2])
    if episode.object_category is not None:
        goal_id = episode.extra.get("info", {}).get("closest_goal_object_id")
        goals = [g for g in episode.goals if g.object_id == str(goal_id)] or list(episode.goals)
        vps = [g.view_points for g in goals if g.view_points is not None and len(g.view_points)]
        if not vps:
            return False
        return bool(np.min(np.abs(np.concatenate(vps)[:, 2] - z0)) > FLOOR_GAP_M)
    heights = [g.position[2] for g in episode.goals]
    if episode.reference_path is not None:
        heights.extend(episode.reference_path[:, 2].tolist())
    return bool(heights) and float(np.max(np.abs(np.asarray(heights) - z0))) > FLOOR_GAP_M
