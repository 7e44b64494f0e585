"""Walls, slabs, doors and outdoor floors of one open-style storey (plan frame, metres).

Builds on the spine style's wall pieces: each wall centre line carries a half leaf per
room, the exterior leaf wraps the indoor footprint, and openings cut both. Zone joins
have no wall, low walls stand to their sill, glass doors keep one leaf shut (a pane
in the wall plane), the front door is a closed leaf. Patios are a slab at floor
level; balconies a slab with a railing round their free edges.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from hsgm.scenes.house.config import HouseConfig
from hsgm.scenes.house.layout import Opening, Segment
from hsgm.scenes.house.parts import Canvas, Rect
from hsgm.scenes.house.stairs import RAIL_H, RAIL_T
from hsgm.scenes.house.walls import (
    DEFAULT_FLOOR,
    DEFAULT_WALL,
    FLOOR_FINISH,
    FRAME_PROUD,
    FRAME_W,
    WALL_FINISH,
    Storey,
    _along,
    _door_frame,
    _exterior_leaf,
    _wall_leaves,
    pick,
)
from hsgm.scenes.house_open.layout import OpenFloor

OUTSIDE_FINISH = (("gray", "tan", "beige", "brown"), ("stone", "tiles", "wood"))
GLASS_RGB = (175, 210, 230)


@dataclass(frozen=True)
class StoreyWork:
    """Where one storey sits and what it must leave open: holes for the stairs, roofed cells."""

    storey: Storey
    floor_holes: tuple[Rect, ...] = ()
    ceiling_holes: tuple[Rect, ...] = ()
    covered: tuple[Rect, ...] = ()  # plan cells with a storey above (a thin ceiling); the rest get a roof


def build_open_storey(canvas: Canvas, rng: np.random.Generator, cfg: HouseConfig, floor: OpenFloor,
                      work: StoreyWork, room_ids: list[int], exterior_color: str) -> None:
    """Floors, ceilings, walls with their openings, door frames, glass and front doors, outdoor slabs."""
    fp = floor.plan
    st = work.storey
    wall_iids: list[int] = []
    for i, (room, rid) in enumerate(zip(fp.rooms, room_ids, strict=True)):
        if floor.outdoor(i):
            wall_iids.append(-1)
            _outdoor_floor(canvas, rng, cfg, room.type, room.cells[0], rid, st)
            continue
        colors, textures = FLOOR_FINISH.get(room.type, DEFAULT_FLOOR)
        fl = canvas.instance("floor", rid, pick(rng, colors), pick(rng, textures), "floor")
        ce = canvas.instance("ceiling", rid, "white", "plain", "ceiling")
        tex = "tiles" if room.type in ("bathroom", "laundry room") else "plain"
        wall_iids.append(canvas.instance("wall", rid, pick(rng, WALL_FINISH.get(room.type, DEFAULT_WALL)), tex, "wall"))
        top = st.z0 + cfg.ceiling_height
        for cell in room.cells:
            slab(canvas, fl, cell, st.z0 - st.floor_t, st.z0, work.floor_holes)
            roofed = not any(cell.overlaps(c) for c in work.covered)
            slab(canvas, ce, cell, top, top + (0.1 if roofed else st.ceiling_t), work.ceiling_holes)
    by_segment: dict[Segment, list[Opening]] = {}
    for o in fp.openings:
        by_segment.setdefault(o.segment, []).append(o)
    low_iids = _low_wall_instances(canvas, fp.openings, room_ids, wall_iids)
    for seg in fp.segments:
        _wall_leaves(canvas, cfg, seg, by_segment.get(seg, []), st.z0, low_iids.get(seg, wall_iids))
    outer = canvas.instance("wall", None, exterior_color, "plain", "wall")
    cells = [c for i, r in enumerate(fp.rooms) if not floor.outdoor(i) for c in r.cells]
    gaps = [(_leaf_gap(cfg, o), o.height) for o in fp.openings if o.kind in ("glass", "front")]
    _exterior_leaf(canvas, cfg, outer, cells, st, gaps)
    for o in fp.openings:
        inside = o.segment.high if o.segment.low < 0 else o.segment.low
        if o.kind == "door":
            side = o.segment.high if fp.rooms[o.segment.low].type in ("landing", "entryway") else o.segment.low
            _door_frame(canvas, cfg, o, st.z0, room_ids[side], rng)
        elif o.kind == "glass":
            _glass_door(canvas, cfg, o, st.z0, room_ids[inside], rng)
        elif o.kind == "front":
            _front_door(canvas, cfg, o, st.z0, room_ids[inside], rng)


def slab(canvas: Canvas, iid: int, cell: Rect, z_lo: float, z_hi: float, holes: Sequence[Rect]) -> None:
    """A slab over `cell` with `holes` cut out."""
    pieces = [cell]
    for h in holes:
        pieces = [p for q in pieces for p in q.minus(h)]
    for p in pieces:
        canvas.box(iid, (p.x0, p.y0, z_lo), (p.x1, p.y1, z_hi), "structure")


def _low_wall_instances(canvas: Canvas, openings: list[Opening], room_ids: list[int], wall_iids: list[int]
                        ) -> dict[Segment, list[int]]:
    """Wall instances for segments with a low wall: both leaves there are a 'low wall' instance."""
    out: dict[Segment, list[int]] = {}
    for o in openings:
        seg = o.segment
        if o.kind != "low" or seg in out:
            continue
        ids = list(wall_iids)
        for side in (seg.low, seg.high):
            color = canvas.builder.instances[wall_iids[side]].color_name or "white"
            ids[side] = canvas.instance("wall", room_ids[side], color, "plain", "low wall")
        out[seg] = ids
    return out


def _leaf_gap(cfg: HouseConfig, o: Opening) -> Rect:
    """The exterior leaf's part in front of an outside opening (plan frame)."""
    seg = o.segment
    t = cfg.exterior_leaf + 0.01
    outside_high = seg.high < 0
    p, q = (seg.line, seg.line + t) if outside_high else (seg.line - t, seg.line)
    return Rect(o.lo, p, o.hi, q) if seg.axis == "x" else Rect(p, o.lo, q, o.hi)


def glass_door_clear(o: Opening) -> tuple[float, float]:
    """The stretch [lo, hi] of a glass door one can walk through: the fixed leaf is its first half."""
    return (0.5 * (o.lo + o.hi) + 0.03, o.hi)


def _wall_span(cfg: HouseConfig, seg: Segment) -> tuple[float, float]:
    """Across-the-wall extent of an exterior wall: the inner half leaf and the outer leaf."""
    half = cfg.wall_thickness / 2
    if seg.high < 0:
        return seg.line - half, seg.line + cfg.exterior_leaf
    return seg.line - cfg.exterior_leaf, seg.line + half


def _glass_door(canvas: Canvas, cfg: HouseConfig, o: Opening, z0: float, room: int, rng: np.random.Generator) -> None:
    """Frame round an outside opening, a mullion, and the fixed glass leaf over half of it."""
    seg = o.segment
    frame = canvas.instance("door", room, pick(rng, ("white", "black", "gray", "brown")), "plain", "glass door")
    p, q = _wall_span(cfg, seg)
    p, q = p - FRAME_PROUD, q + FRAME_PROUD
    head = z0 + o.height
    canvas.box(frame, *_along(seg, o.lo - FRAME_W, o.lo, p, q, z0, head + FRAME_W), "structure")
    canvas.box(frame, *_along(seg, o.hi, o.hi + FRAME_W, p, q, z0, head + FRAME_W), "structure")
    canvas.box(frame, *_along(seg, o.lo, o.hi, p, q, head, head + FRAME_W), "structure")
    shut = (o.lo, 0.5 * (o.lo + o.hi))
    mid = 0.5 * (p + q)
    canvas.box(frame, *_along(seg, shut[0], shut[1], mid - 0.03, mid + 0.03, z0, z0 + 0.05), "structure")
    canvas.box(frame, *_along(seg, shut[0], shut[1], mid - 0.03, mid + 0.03, head - 0.05, head), "structure")
    edge = shut[1]
    canvas.box(frame, *_along(seg, edge - 0.03, edge + 0.03, mid - 0.03, mid + 0.03, z0, head), "structure")
    canvas.box(frame, *_along(seg, shut[0], shut[1], mid - 0.008, mid + 0.008, z0 + 0.05, head - 0.05),
               "structure", GLASS_RGB)


def _front_door(canvas: Canvas, cfg: HouseConfig, o: Opening, z0: float, room: int, rng: np.random.Generator) -> None:
    """A framed, closed front door: the leaf fills the opening, with a handle on the inside."""
    seg = o.segment
    iid = canvas.instance("door", room, pick(rng, ("brown", "red", "white", "black", "blue")), "wood", "front door")
    p, q = _wall_span(cfg, seg)
    head = z0 + o.height
    canvas.box(iid, *_along(seg, o.lo - FRAME_W, o.lo, p - FRAME_PROUD, q + FRAME_PROUD, z0, head + FRAME_W), "structure")
    canvas.box(iid, *_along(seg, o.hi, o.hi + FRAME_W, p - FRAME_PROUD, q + FRAME_PROUD, z0, head + FRAME_W), "structure")
    canvas.box(iid, *_along(seg, o.lo, o.hi, p - FRAME_PROUD, q + FRAME_PROUD, head, head + FRAME_W), "structure")
    mid = 0.5 * (p + q)
    canvas.box(iid, *_along(seg, o.lo, o.hi, mid - 0.025, mid + 0.025, z0, head), "structure")
    inner = p - 0.05 if seg.high < 0 else q
    canvas.box(iid, *_along(seg, o.hi - 0.12, o.hi - 0.06, inner, inner + 0.05, z0 + 0.95, z0 + 1.1), "structure", "silver")


def _outdoor_floor(canvas: Canvas, rng: np.random.Generator, cfg: HouseConfig, room_type: str, cell: Rect,
                   rid: int, st: Storey) -> None:
    """A patio slab at floor level, or a balcony slab with a railing on its three free edges."""
    colors, textures = OUTSIDE_FINISH
    iid = canvas.instance("floor", rid, pick(rng, colors), pick(rng, textures), f"{room_type} floor")
    canvas.box(iid, (cell.x0, cell.y0, st.z0 - st.floor_t), (cell.x1, cell.y1, st.z0), "structure")
    if room_type != "balcony":
        return
    rail = canvas.instance("railing", rid, pick(rng, ("black", "white", "gray")), "plain", "balcony railing")
    t = RAIL_T
    sides = [Rect(cell.x0, cell.y1 - t, cell.x1, cell.y1), Rect(cell.x0, cell.y0 + cfg.exterior_leaf, cell.x0 + t, cell.y1 - t),
             Rect(cell.x1 - t, cell.y0 + cfg.exterior_leaf, cell.x1, cell.y1 - t)]
    for r in sides:
        canvas.box(rail, (r.x0, r.y0, st.z0 + RAIL_H + 0.1 - t), (r.x1, r.y1, st.z0 + RAIL_H + 0.1), "structure")
        canvas.box(rail, (r.x0, r.y0, st.z0), (r.x1, r.y1, st.z0 + 0.08), "structure")
        n = max(2, int(np.ceil(max(r.w, r.h) / 0.12)) + 1)
        for k in np.linspace(0.0, 1.0, n):
            cx = r.x0 + k * (r.w - t) if r.w > r.h else r.x0
            cy = r.y0 if r.w > r.h else r.y0 + k * (r.h - t)
            canvas.box(rail, (cx, cy, st.z0 + 0.08), (cx + 0.025, cy + 0.025, st.z0 + RAIL_H + 0.1 - t), "structure")
