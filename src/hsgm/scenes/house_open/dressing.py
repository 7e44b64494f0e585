"""Small things on surfaces: kettles on counters, vases on tables, lamps and books on dressers.

After a room's programme, each piece whose fine-grained name has a dressing gets a
few objects on its top surface, where no other part rises above it (a sink, a hob,
a TV). Positions are in the plan frame; parts are in the world frame.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from hsgm.scenes.house.furniture import Furnisher
from hsgm.scenes.house.parts import PlanTransform
from hsgm.scenes.house.pieces import Kit, LocalFrame
from hsgm.scenes.house_open import pieces as op

Maker = tuple[Callable[[Kit, float, float], int], float, float]  # build at (cu, cv), radius (m), height (m)

KETTLE: Maker = (op.kettle, 0.11, 0.27)
BOWL: Maker = (op.bowl, 0.14, 0.15)
VASE: Maker = (lambda k, u, v: op.vase(k, u, v, float(k.rng.uniform(0.22, 0.4))), 0.09, 0.4)
CANDLES: Maker = (op.candle_pair, 0.09, 0.24)
BOOKS: Maker = (lambda k, u, v: op.books(k, u - 0.12, v - 0.085, 0.0), 0.15, 0.15)
LAMP: Maker = (op.table_lamp, 0.15, 0.42)
JARS: Maker = (lambda k, u, v: op.jars(k, u - 0.14, u + 0.14, v, 0.0), 0.15, 0.25)
BOXES: Maker = (lambda k, u, v: op.boxes_row(k, u - 0.3, u + 0.3, v - 0.15, v + 0.15, 0.0, 0.3), 0.3, 0.3)

DRESSINGS: dict[str, tuple[tuple[Maker, ...], int, int]] = {  # name -> (makers, fewest, most)
    "kitchen counter": ((KETTLE, BOWL, JARS, JARS, VASE), 1, 4),
    "kitchen island": ((BOWL, VASE, BOOKS), 1, 2),
    "dining table": ((VASE, BOWL, CANDLES), 1, 2),
    "coffee table": ((BOOKS, CANDLES, BOWL, VASE), 1, 3),
    "desk": ((BOOKS, LAMP, BOOKS), 1, 2),
    "console table": ((VASE, LAMP, BOWL, BOOKS), 1, 2),
    "sideboard": ((VASE, CANDLES, BOOKS, LAMP), 1, 3),
    "dresser": ((LAMP, VASE, BOOKS), 1, 2),
    "tv stand": ((VASE, BOOKS, CANDLES), 0, 2),
    "nightstand": ((BOOKS,), 0, 1),
    "filing cabinet": ((BOOKS,), 0, 1),
    "bathroom vanity": ((JARS, CANDLES), 1, 2),
    "utility cabinet": ((JARS, BOXES), 0, 1),
    "wardrobe": ((BOXES,), 0, 1),
    "card table": ((BOOKS, BOWL), 0, 1),
    "patio table": ((VASE, CANDLES), 0, 1),
}


def dress_surfaces(f: Furnisher, first_instance: int) -> None:
    """Dress every piece made since `first_instance` whose name has a dressing."""
    canvas = f.canvas
    first_part = next((i for i, p in enumerate(canvas.parts) if p.instance >= first_instance), len(canvas.parts))
    parts = canvas.parts[first_part:]
    if not parts:
        return
    lo = np.array([p.lo for p in parts])
    hi = np.array([p.hi for p in parts])
    for iid in sorted({p.instance for p in parts}):
        name = canvas.builder.instances[iid].name
        if name not in DRESSINGS:
            continue
        mine = np.array([p.instance == iid for p in parts])
        top = int(np.argmax(np.where(mine, hi[: len(parts), 2], -np.inf)))
        makers, fewest, most = DRESSINGS[name]
        n = int(f.rng.integers(fewest, most + 1)) if f.density >= 1.0 else int(f.rng.integers(0, most + 1))
        for _ in range(n):
            maker = makers[int(f.rng.integers(len(makers)))]
            placed = _place(f, maker, lo[top], hi[top], lo, hi)
            if placed is not None:
                lo, hi = np.vstack([lo, placed[0]]), np.vstack([hi, placed[1]])


def _place(f: Furnisher, maker: Maker, top_lo: np.ndarray, top_hi: np.ndarray, lo: np.ndarray, hi: np.ndarray
           ) -> tuple[np.ndarray, np.ndarray] | None:
    """Put one object on the top box (world frame) where nothing else stands; its world box, or None."""
    build, r, h = maker
    z = float(top_hi[2])
    x0, y0, x1, y1 = top_lo[0] + r + 0.03, top_lo[1] + r + 0.03, top_hi[0] - r - 0.03, top_hi[1] - r - 0.03
    if x1 < x0 or y1 < y0:
        return None
    for _ in range(12):
        wx, wy = float(f.rng.uniform(x0, x1)), float(f.rng.uniform(y0, y1))
        blo = np.array([wx - r, wy - r, z + 0.001])
        bhi = np.array([wx + r, wy + r, z + h])
        if np.any(np.all((np.minimum(hi, bhi) - np.maximum(lo, blo)) > 1e-3, axis=1)):
            continue
        u, v = plan_point(f.canvas.transform, wx, wy)
        build(Kit(f.canvas, LocalFrame(0.0, 0.0, 0), z, f.room, f.rng), u, v)
        return blo, bhi
    return None


def plan_point(t: PlanTransform, wx: float, wy: float) -> tuple[float, float]:
    """The plan-frame point a world point comes from (the inverse of `PlanTransform.point`)."""
    u, v = (wy, wx) if t.swap else (wx, wy)
    return (-u if t.flip_x else u, -v if t.flip_y else v)


__all__ = ["DRESSINGS", "dress_surfaces"]
