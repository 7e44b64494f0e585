"""A straight staircase with solid steps, a handrail, and a railed opening in the floor above.

Plan frame, metres. The flight climbs from the lower storey's floor (z0) by
`risers` equal risers; its last riser steps onto the upper floor surface.
"""

from __future__ import annotations

import numpy as np

from hsgm.scenes.house.layout import STAIR_APPROACH, STAIR_LANDING, StairPlan
from hsgm.scenes.house.parts import Canvas, Rect

RAIL_H = 0.9  # handrail height above the pitch line / floor (m)
RAIL_T = 0.05  # handrail and post section (m)


Point3 = tuple[float, float, float]


def build_stairs(canvas: Canvas, sp: StairPlan, z0: float, lower_room: int, upper_room: int,
                 color: str) -> tuple[Point3, Point3]:
    """Steps, handrail and upper railing; returns the plan-frame points (m) on the floor just
    before the first step and on the landing just after the last one."""
    steps = canvas.instance("stairs", lower_room, color, "wood")
    f = sp.flight
    for k in range(1, sp.risers):
        a, b = _tread(sp, k)
        canvas.box(steps, (a, f.y0, z0), (b, f.y1, z0 + k * sp.rise), "structure")
    rail = canvas.instance("railing", lower_room, "black", "plain")
    _flight_handrail(canvas, rail, sp, z0)
    top = z0 + sp.risers * sp.rise
    upper = canvas.instance("railing", upper_room, "black", "plain")
    _opening_railing(canvas, upper, sp, top)
    start_x = f.x0 - STAIR_APPROACH / 2 if sp.direction > 0 else f.x1 + STAIR_APPROACH / 2
    end_x = f.x1 + STAIR_LANDING / 2 if sp.direction > 0 else f.x0 - STAIR_LANDING / 2
    yc = 0.5 * (f.y0 + f.y1)
    return (start_x, yc, z0), (end_x, yc, top)


def _tread(sp: StairPlan, k: int) -> tuple[float, float]:
    """Plan-x extent of tread k (1-based, counted from the bottom)."""
    if sp.direction > 0:
        return sp.flight.x0 + (k - 1) * sp.run, sp.flight.x0 + k * sp.run
    return sp.flight.x1 - k * sp.run, sp.flight.x1 - (k - 1) * sp.run


def _flight_handrail(canvas: Canvas, iid: int, sp: StairPlan, z0: float) -> None:
    """Posts on every other tread along the open side and a sloped rail on top of them."""
    y0 = sp.flight.y0
    for k in range(1, sp.risers, 2):
        a, b = _tread(sp, k)
        xc = 0.5 * (a + b)
        z = z0 + k * sp.rise
        canvas.box(iid, (xc - RAIL_T / 2, y0, z), (xc + RAIL_T / 2, y0 + RAIL_T, z + RAIL_H), "structure")
    first, last = _tread(sp, 1), _tread(sp, sp.risers - 1)
    xa, xb = 0.5 * sum(first), 0.5 * sum(last)
    za, zb = z0 + sp.rise + RAIL_H, z0 + (sp.risers - 1) * sp.rise + RAIL_H
    canvas.mesh(iid, *_sloped_bar(xa, xb, za, zb, y0, y0 + RAIL_T, RAIL_T), role="structure")


def _sloped_bar(xa: float, xb: float, za: float, zb: float, y0: float, y1: float, t: float
                ) -> tuple[np.ndarray, np.ndarray]:
    """A bar of square-ish section from (xa, za) to (xb, zb) (top face at z, bottom at z - t)."""
    lo, hi = (xa, za), (xb, zb)
    if xb < xa:
        lo, hi = hi, lo
    v = np.array([
        [lo[0], y0, lo[1] - t], [hi[0], y0, hi[1] - t], [hi[0], y1, hi[1] - t], [lo[0], y1, lo[1] - t],
        [lo[0], y0, lo[1]], [hi[0], y0, hi[1]], [hi[0], y1, hi[1]], [lo[0], y1, lo[1]],
    ])
    f = np.array([[0, 2, 1], [0, 3, 2], [4, 5, 6], [4, 6, 7], [0, 1, 5], [0, 5, 4],
                  [2, 3, 7], [2, 7, 6], [1, 2, 6], [1, 6, 5], [3, 0, 4], [3, 4, 7]])
    return v, f


def _opening_railing(canvas: Canvas, iid: int, sp: StairPlan, top: float) -> None:
    """Railing on the upper floor along the opening's open long side and its far (lower) end."""
    f = sp.flight
    low_end = f.x0 if sp.direction > 0 else f.x1
    end_a, end_b = (low_end - RAIL_T, low_end) if sp.direction > 0 else (low_end, low_end + RAIL_T)
    long_rail = Rect(min(f.x0, end_a), f.y0 - RAIL_T, max(f.x1, end_b), f.y0)
    end_rail = Rect(end_a, f.y0 - RAIL_T, end_b, f.y1)
    for r in (long_rail, end_rail):
        level_railing(canvas, iid, r, top)


def level_railing(canvas: Canvas, iid: int, r: Rect, top: float) -> None:
    """A railing along the footprint `r` on a floor at height `top` (m): handrail, bottom rail
    and posts at most 0.9 m apart, all structure."""
    canvas.box(iid, (r.x0, r.y0, top + RAIL_H - RAIL_T), (r.x1, r.y1, top + RAIL_H), "structure")
    canvas.box(iid, (r.x0, r.y0, top + 0.1), (r.x1, r.y1, top + 0.1 + RAIL_T), "structure")
    n = max(2, int(np.ceil(max(r.w, r.h) / 0.9)) + 1)
    for s in np.linspace(0.0, 1.0, n):
        cx = r.x0 + s * (r.w - RAIL_T) if r.w > r.h else r.x0
        cy = r.y0 if r.w > r.h else r.y0 + s * (r.h - RAIL_T)
        canvas.box(iid, (cx, cy, top), (cx + RAIL_T, cy + RAIL_T, top + RAIL_H - RAIL_T), "structure")
