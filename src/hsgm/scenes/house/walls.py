"""Walls with thickness and openings, door frames, floor slabs and ceilings of one storey.

Plan frame, metres; a storey's floor surface is at z0. Each wall centre line carries
two half-thickness leaves, one per room (so each room's walls form one instance);
exterior walls add an outer leaf around the footprint.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from hsgm.scenes.house.config import HouseConfig
from hsgm.scenes.house.layout import FloorPlan, Opening, Segment
from hsgm.scenes.house.parts import EPS, Canvas, Rect, rect_union_outline

CEILING_T = 0.05  # ceiling board under the slab above (m)
GROUND_T = 0.1  # ground floor slab (m)
FRAME_W = 0.06  # door frame member width (m)
FRAME_PROUD = 0.02  # frame sticks out of the wall face by this much (m)

FLOOR_FINISH: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "bedroom": (("beige", "gray", "blue", "cream", "tan"), ("carpet", "wood")),
    "bathroom": (("white", "gray", "blue", "beige"), ("tiles",)),
    "kitchen": (("gray", "white", "beige", "tan"), ("tiles", "stone")),
    "laundry room": (("gray", "white"), ("tiles",)),
    "closet": (("beige", "gray", "brown"), ("carpet", "wood")),
}
DEFAULT_FLOOR = (("brown", "tan", "beige"), ("wood",))
WALL_FINISH: dict[str, tuple[str, ...]] = {
    "bedroom": ("white", "cream", "blue", "green", "pink", "beige", "yellow"),
    "bathroom": ("white", "blue", "cream", "gray"),
    "kitchen": ("white", "cream", "yellow"),
    "office": ("white", "gray", "green", "beige"),
}
DEFAULT_WALL = ("white", "cream", "beige")


@dataclass(frozen=True)
class Storey:
    """Where a storey sits: floor surface z0, slab thickness below it, ceiling thickness above."""

    z0: float
    floor_t: float
    ceiling_t: float
    floor_hole: Rect | None = None  # stair opening cut from this storey's floor (plan frame)
    ceiling_hole: Rect | None = None  # stair opening cut from this storey's ceiling


def pick(rng: np.random.Generator, options: tuple[str, ...]) -> str:
    return options[int(rng.integers(len(options)))]


def build_storey(canvas: Canvas, rng: np.random.Generator, cfg: HouseConfig, fp: FloorPlan,
                 storey: Storey, room_ids: list[int], exterior_color: str) -> None:
    """Floors, ceilings, walls (with openings), the exterior leaf and door frames of a storey."""
    wall_iids = []
    for plan_room, rid in zip(fp.rooms, room_ids, strict=True):
        colors, textures = FLOOR_FINISH.get(plan_room.type, DEFAULT_FLOOR)
        floor = canvas.instance("floor", rid, pick(rng, colors), pick(rng, textures))
        ceiling = canvas.instance("ceiling", rid, "white", "plain")
        wall_tex = "tiles" if plan_room.type == "bathroom" else "plain"
        wall_iids.append(canvas.instance("wall", rid, pick(rng, WALL_FINISH.get(plan_room.type, DEFAULT_WALL)), wall_tex))
        for cell in plan_room.cells:
            _slab(canvas, floor, cell, storey.z0 - storey.floor_t, storey.z0, storey.floor_hole)
            top = storey.z0 + cfg.ceiling_height
            _slab(canvas, ceiling, cell, top, top + storey.ceiling_t, storey.ceiling_hole)
    by_segment: dict[Segment, list[Opening]] = {}
    for o in fp.openings:
        by_segment.setdefault(o.segment, []).append(o)
    for seg in fp.segments:
        _wall_leaves(canvas, cfg, seg, by_segment.get(seg, []), storey.z0, wall_iids)
    outer = canvas.instance("wall", None, exterior_color, "plain")
    cells = [c for r in fp.rooms for c in r.cells]
    _exterior_leaf(canvas, cfg, outer, cells, storey)
    for o in fp.openings:
        if o.kind == "door":
            room = o.segment.high if fp.rooms[o.segment.low].type in ("hallway", "landing") else o.segment.low
            _door_frame(canvas, cfg, o, storey.z0, room_ids[room], rng)


def _slab(canvas: Canvas, iid: int, cell: Rect, z_lo: float, z_hi: float, hole: Rect | None) -> None:
    pieces = cell.minus(hole) if hole is not None else [cell]
    for p in pieces:
        canvas.box(iid, (p.x0, p.y0, z_lo), (p.x1, p.y1, z_hi), "structure")


def _along(seg: Segment, a: float, b: float, p: float, q: float, z0: float, z1: float
           ) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """Box corners for [a, b] along the wall, [p, q] across it, [z0, z1] up."""
    if seg.axis == "x":
        return (a, p, z0), (b, q, z1)
    return (p, a, z0), (q, b, z1)


def _wall_leaves(canvas: Canvas, cfg: HouseConfig, seg: Segment, openings: list[Opening], z0: float,
                 wall_iids: list[int]) -> None:
    half = cfg.wall_thickness / 2
    top = z0 + cfg.ceiling_height
    cuts = sorted((o.lo, o.hi, o.height, o.sill) for o in openings)
    for room, (p, q) in ((seg.low, (seg.line - half, seg.line)), (seg.high, (seg.line, seg.line + half))):
        if room < 0:
            continue
        iid = wall_iids[room]
        x = seg.a
        for lo, hi, h, sill in cuts:
            if lo - x > EPS:
                canvas.box(iid, *_along(seg, x, lo, p, q, z0, top), "structure")
            if sill > EPS:
                canvas.box(iid, *_along(seg, lo, hi, p, q, z0, z0 + sill), "structure")
            if top - (z0 + h) > EPS:
                canvas.box(iid, *_along(seg, lo, hi, p, q, z0 + h, top), "structure")
            x = hi
        if seg.b - x > EPS:
            canvas.box(iid, *_along(seg, x, seg.b, p, q, z0, top), "structure")


def _exterior_leaf(canvas: Canvas, cfg: HouseConfig, iid: int, cells: list[Rect], storey: Storey,
                   gaps: Sequence[tuple[Rect, float]] = ()) -> None:
    """Outer leaf along the footprint outline, lengthened at convex corners to close them.

    `gaps` are (plan rectangle, head height above the floor) cut through the leaf from the
    slab's underside to the head (an outside door; the outdoor slab runs on under it).
    """
    poly = rect_union_outline(cells)
    t = cfg.exterior_leaf
    n = len(poly)
    prev, nxt = np.roll(poly, 1, axis=0), np.roll(poly, -1, axis=0)
    cross = (poly[:, 0] - prev[:, 0]) * (nxt[:, 1] - poly[:, 1]) - (poly[:, 1] - prev[:, 1]) * (nxt[:, 0] - poly[:, 0])
    convex = cross > 0
    z_lo, z_hi = storey.z0 - storey.floor_t, storey.z0 + cfg.ceiling_height + storey.ceiling_t
    for i in range(n):
        p, q = poly[i], poly[(i + 1) % n]
        d = (q - p) / np.linalg.norm(q - p)
        out = np.array([d[1], -d[0]])  # right of a counter-clockwise edge is outside
        a = p - d * (t if convex[i] else 0.0)
        b = q + d * (t if convex[(i + 1) % n] else 0.0)
        c = np.stack([a, b, a + out * t, b + out * t])
        lo, hi = c.min(axis=0), c.max(axis=0)
        _leaf_box(canvas, iid, Rect(lo[0], lo[1], hi[0], hi[1]), z_lo, z_hi, storey.z0, gaps)


def _leaf_box(canvas: Canvas, iid: int, r: Rect, z_lo: float, z_hi: float, z0: float,
              gaps: Sequence[tuple[Rect, float]]) -> None:
    """One leaf box, less the door gaps that cross it (a head piece stays above each gap)."""
    cut = [(g, h) for g, h in gaps if r.overlaps(g)]
    if not cut:
        canvas.box(iid, (r.x0, r.y0, z_lo), (r.x1, r.y1, z_hi), "structure")
        return
    head = min(z0 + h for _, h in cut)
    pieces = [r]
    for g, _ in cut:
        pieces = [p for q in pieces for p in q.minus(g)]
    for p in pieces:
        canvas.box(iid, (p.x0, p.y0, z_lo), (p.x1, p.y1, head), "structure")
    canvas.box(iid, (r.x0, r.y0, head), (r.x1, r.y1, z_hi), "structure")


def _door_frame(canvas: Canvas, cfg: HouseConfig, o: Opening, z0: float, room_id: int,
                rng: np.random.Generator) -> None:
    """Jambs and head around a door opening (no leaf: the way stays open)."""
    seg = o.segment
    iid = canvas.instance("door", room_id, pick(rng, ("white", "brown", "white", "tan")), "wood")
    p, q = seg.line - cfg.wall_thickness / 2 - FRAME_PROUD, seg.line + cfg.wall_thickness / 2 + FRAME_PROUD
    head = z0 + o.height
    canvas.box(iid, *_along(seg, o.lo - FRAME_W, o.lo, p, q, z0, head + FRAME_W), "structure")
    canvas.box(iid, *_along(seg, o.hi, o.hi + FRAME_W, p, q, z0, head + FRAME_W), "structure")
    canvas.box(iid, *_along(seg, o.lo, o.hi, p, q, head, head + FRAME_W), "structure")
