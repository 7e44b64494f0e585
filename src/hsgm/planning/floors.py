"""Where the stairs of the active floor lead, from its geometric layer (world frame, metres)."""

from __future__ import annotations

import numpy as np

from hsgm.mapping.layers import GeometricLayer
from hsgm.planning.subtasks import DirectiveKind, Subtask
from hsgm.types import FloatArray

MIN_RISE_M = 0.15  # stair surfaces this far from the floor height tell the direction


def first_stairs(subtasks: tuple[Subtask, ...]) -> tuple[int, float] | None:
    """(subtask index, +1 up / -1 down) of the instruction's first stairs directive, or None."""
    for i, sub in enumerate(subtasks):
        for d in sub.directives:
            if d.kind is DirectiveKind.GO_UP_STAIRS:
                return i, 1.0
            if d.kind is DirectiveKind.GO_DOWN_STAIRS:
                return i, -1.0
    return None


def stairs_direction(layer: GeometricLayer) -> float | None:
    """+1 when the mapped stairs lead up from the floor, -1 down, None when no stairs are mapped."""
    stairs = np.asarray(layer.stair_points, dtype=np.float64).reshape(-1, 3)
    dz = stairs[:, 2] - layer.floor_height
    dz = dz[np.abs(dz) >= MIN_RISE_M]
    if len(dz) == 0:
        return None
    return 1.0 if float(np.median(dz)) > 0 else -1.0


def stair_points_toward(layer: GeometricLayer, sign: float, max_rise_m: float = np.inf) -> FloatArray:
    """(M, 3) the mapped stair surface that leads up (`sign` +1) or down (-1) from the floor:
    its points between MIN_RISE_M and `max_rise_m` above (below) the floor height."""
    stairs = np.asarray(layer.stair_points, dtype=np.float64).reshape(-1, 3)
    rise = sign * (stairs[:, 2] - layer.floor_height)
    return stairs[(rise >= MIN_RISE_M) & (rise <= max_rise_m)]


def stair_distances(layer: GeometricLayer, positions: FloatArray) -> FloatArray:
    """(K,) horizontal distance (m) from each position to the nearest mapped stair surface (inf: none)."""
    pos = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    stairs = np.asarray(layer.stair_points, dtype=np.float64).reshape(-1, 3)
    if len(stairs) == 0:
        return np.full(len(pos), np.inf)
    stairs = stairs[:: max(1, len(stairs) // 2000)]
    d = np.linalg.norm(pos[:, None, :2] - stairs[None, :, :2], axis=2)
    return np.asarray(d.min(axis=1))
