"""Grounding of parsed landmarks and rooms to semantic-map instances (world frame, metres)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from hsgm.mapping.layers import SemanticInstance, SemanticLayer
from hsgm.planning.lexicon import ROOM_OBJECTS
from hsgm.scenes.categories import COLOR_NAMES
from hsgm.types import FloatArray

OTHER_FLOOR_PENALTY_M = 8.0  # an instance on another floor counts as this much farther
COLOUR_MISMATCH_PENALTY_M = 4.0  # a colour that does not match the qualifier
MIN_SHADE = 0.55  # darkest directional shading of a lit surface (observed = shade x albedo)
COLOUR_MARGIN = 40.0  # sRGB distance beyond the best name that still counts as a match

_NAMES = tuple(COLOR_NAMES)
_REFS = np.array([COLOR_NAMES[n] for n in _NAMES], dtype=np.float64)


def shade_tolerant_distances(rgb: tuple[int, int, int]) -> FloatArray:
    """(C,) sRGB distance from an observed mean colour to each COLOR_NAMES entry, under the best
    brightening in [1, 1/MIN_SHADE] (shading darkens a surface, so dim white still reads white)."""
    o = np.asarray(rgb, dtype=np.float64)
    scale = np.clip(_REFS @ o / max(float(o @ o), 1e-9), 1.0, 1.0 / MIN_SHADE)
    return np.asarray(np.linalg.norm(scale[:, None] * o[None, :] - _REFS, axis=1))


def colour_matches(rgb: tuple[int, int, int], name: str | None, margin: float = COLOUR_MARGIN) -> bool:
    """True when `name` is not a colour, or is within `margin` of the best-fitting colour name."""
    if name is None or name not in COLOR_NAMES:
        return True
    d = shade_tolerant_distances(rgb)
    return bool(d[_NAMES.index(name)] <= d.min() + margin)


def box_distance(point: FloatArray, inst: SemanticInstance) -> float:
    """Horizontal distance (m) from a point to an instance's axis-aligned box (0 inside)."""
    d = np.abs(np.asarray(point, dtype=np.float64)[:2] - inst.center[:2]) - 0.5 * inst.extent[:2]
    return float(np.linalg.norm(np.maximum(d, 0.0)))


def box_distances(points: FloatArray, inst: SemanticInstance) -> FloatArray:
    """(N,) horizontal distances (m) from points (N, 3) to an instance's box."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    d = np.abs(pts[:, :2] - inst.center[:2]) - 0.5 * inst.extent[:2]
    return np.asarray(np.linalg.norm(np.maximum(d, 0.0), axis=1))


def distances_to_boxes(point: FloatArray, instances: Sequence[SemanticInstance]) -> FloatArray:
    """(N,) horizontal distances (m) from one point to each instance's box (0 inside)."""
    if not instances:
        return np.zeros(0)
    centre = np.array([i.center[:2] for i in instances], dtype=np.float64)
    half = 0.5 * np.array([i.extent[:2] for i in instances], dtype=np.float64)
    gap = np.maximum(np.abs(np.asarray(point, dtype=np.float64)[:2] - centre) - half, 0.0)
    return np.asarray(np.linalg.norm(gap, axis=1))


def ground(
    semantic: SemanticLayer,
    position: FloatArray,
    floor_index: int,
    landmark: str | None = None,
    room: str | None = None,
    qualifier: str | None = None,
) -> SemanticInstance | None:
    """The instance best matching a landmark category (else a room's typical objects).

    Nearest first; instances on another floor and colour mismatches are penalised.
    """
    if landmark is not None:
        labels: tuple[str, ...] = (landmark,)
    elif room is not None:
        labels = ROOM_OBJECTS.get(room, ())
    else:
        return None
    cands = [i for i in semantic.instances if i.label in labels]
    if not cands:
        return None
    pos = np.asarray(position, dtype=np.float64)
    best, best_cost = None, np.inf
    for inst in cands:
        cost = box_distance(pos, inst)
        if inst.floor_index != floor_index:
            cost += OTHER_FLOOR_PENALTY_M
        if landmark is not None and not colour_matches(inst.color, qualifier):
            cost += COLOUR_MISMATCH_PENALTY_M
        if cost < best_cost:
            best, best_cost = inst, cost
    return best
