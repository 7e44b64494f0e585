"""Furnishable spaces of an open-style storey: each room cell's interior, keep-outs and probes.

Plan frame, metres. Keep-outs stay empty: the floor in front of doors and glass
doors, a strip along every zone join (so its `Doorway` is clear), a passage through
each join, the stair hall. Probes are the zones the free floor must link (just
inside each way in). A side without a wall (a zone join, a cell of the same room)
is no wall to stand things against; a low wall takes furniture but no pictures.
"""

from __future__ import annotations

from dataclasses import dataclass

from hsgm.scenes.house import _on_cell_edge, _opening_zones, _outside_share, _probe_in, _shared_edge
from hsgm.scenes.house.config import HouseConfig
from hsgm.scenes.house.furniture import FRONT, MARGIN, RoomSpace
from hsgm.scenes.house.layout import Opening
from hsgm.scenes.house.parts import Rect
from hsgm.scenes.house_open.layout import JOIN_STRIP, LOW_WALL_SILL, Join, OpenFloor, OpenHousePlan
from hsgm.scenes.house_open.storey import glass_door_clear

PASSAGE_DEPTH = 0.6  # the passage through a join stays free this far from its line, either side (m)
OUTDOOR_EDGE = 0.15  # patio furniture keeps this far from the slab's free edges (m)


@dataclass(frozen=True)
class OpenSpace:
    """One cell of a room to furnish: the room's index on its floor and its type."""

    space: RoomSpace
    room: int
    type: str
    cell: Rect


def room_spaces(cfg: HouseConfig, plan: OpenHousePlan, floor: OpenFloor) -> list[OpenSpace]:
    """Every furnishable cell of `floor` (the stair hall is left empty), kitchens first."""
    out = []
    for i, room in enumerate(floor.plan.rooms):
        for cell in room.cells:
            if plan.hall is not None and cell == plan.hall:
                continue
            space = _outdoor_space(cfg, floor, i, cell) if floor.outdoor(i) else _indoor_space(cfg, floor, i, cell)
            out.append(OpenSpace(space, i, room.type, cell))
    return sorted(out, key=lambda s: s.type != "kitchen")


def _indoor_space(cfg: HouseConfig, floor: OpenFloor, index: int, cell: Rect) -> RoomSpace:
    half = cfg.wall_thickness / 2
    fp = floor.plan
    keepouts: list[Rect] = []
    probes: list[Rect] = []
    for o in fp.openings:
        if index not in (o.segment.low, o.segment.high) or not _on_cell_edge(o, cell):
            continue
        if o.kind in ("door", "open"):
            k, p = _opening_zones(o, index == o.segment.low, half)
        elif o.kind == "glass":
            k, p = _glass_zones(o, index == o.segment.low, half)
        elif o.kind == "front":
            k, p = _opening_zones(o, index == o.segment.low, half)
            keepouts.append(k)
            continue
        else:
            continue
        keepouts.append(k)
        probes.append(p)
    open_sides: list[str] = []
    for j in floor.joins:
        if index in (j.segment.low, j.segment.high) and _join_on_cell(j, cell):
            zones, probe = _join_zones(j, index == j.segment.low, half, cell)
            keepouts += zones
            probes += [probe] if probe is not None else []
            if j.low is None and _covers_side(j, cell):
                open_sides.append(_side_of(j, cell))
    for other in fp.rooms[index].cells:
        if other is not cell:
            side, strip = _shared_edge(cell, other, half)
            if side:
                open_sides.append(side)
                keepouts.append(strip)
                probes.append(_probe_in(strip, side))
    walls = tuple(s for s in ("S", "E", "N", "W") if s not in open_sides)
    exterior = tuple(s for s in walls if _outside_share(fp, index, cell, s) > 0.6)
    space = RoomSpace(cell.shrink(half), keepouts, probes, walls, exterior, cfg.ceiling_height)
    for j in floor.joins:  # nothing hangs above a low wall
        if j.low is not None and index in (j.segment.low, j.segment.high) and _join_on_cell(j, cell):
            space.mounts.append((_band(j, j.low, index == j.segment.low, half, 0.0, 0.3), LOW_WALL_SILL,
                                 cfg.ceiling_height))
    return space


def _outdoor_space(cfg: HouseConfig, floor: OpenFloor, index: int, cell: Rect) -> RoomSpace:
    """A patio or balcony: the slab less the exterior leaf and a free-edge margin."""
    inner = Rect(cell.x0 + OUTDOOR_EDGE, cell.y0 + cfg.exterior_leaf, cell.x1 - OUTDOOR_EDGE, cell.y1 - OUTDOOR_EDGE)
    keepouts, probes = [], []
    for o in floor.plan.openings:
        if o.kind == "glass" and o.segment.axis == "x" and o.segment.line == cell.y0 and cell.x0 <= o.center[0] <= cell.x1:
            k, p = _glass_zones(o, False, cfg.exterior_leaf)
            keepouts.append(k)
            probes.append(p)
    return RoomSpace(inner, keepouts, probes, ("S", "E", "N", "W"), (), 3.0)  # things stand by the edges too


def _glass_zones(o: Opening, room_is_low: bool, face: float) -> tuple[Rect, Rect]:
    """Keep-out in front of the whole glass door; probe in front of its open leaf."""
    lo, hi = glass_door_clear(o)
    keep, _ = _opening_zones(Opening(o.segment, o.lo, o.hi, o.height, "door"), room_is_low, face)
    _, probe = _opening_zones(Opening(o.segment, lo, hi, o.height, "door"), room_is_low, face)
    return keep, probe


def _join_on_cell(j: Join, cell: Rect) -> bool:
    """True when the join's clear stretch runs along a side of `cell` (for more than 0.1 m)."""
    s = j.segment
    a, b = j.clear
    if s.axis == "x":
        return s.line in (cell.y0, cell.y1) and min(b, cell.x1) - max(a, cell.x0) > 0.1
    return s.line in (cell.x0, cell.x1) and min(b, cell.y1) - max(a, cell.y0) > 0.1


def _covers_side(j: Join, cell: Rect) -> bool:
    """True when the join takes (nearly) the whole side of the cell: nothing stands against it."""
    length = cell.w if j.segment.axis == "x" else cell.h
    return j.segment.length >= 0.6 * length


def _side_of(j: Join, cell: Rect) -> str:
    s = j.segment
    if s.axis == "x":
        return "S" if s.line == cell.y0 else "N"
    return "W" if s.line == cell.x0 else "E"


def _band(j: Join, span: tuple[float, float], room_is_low: bool, half: float, d0: float, d1: float) -> Rect:
    """The strip [d0, d1] (m) from the wall face into the room, along `span` of the join's line."""
    s = j.segment
    sign = -1.0 if room_is_low else 1.0
    face = s.line + sign * half
    p, q = sorted((face + sign * d0, face + sign * d1))
    return Rect(span[0], p, span[1], q) if s.axis == "x" else Rect(p, span[0], q, span[1])


def _join_zones(j: Join, room_is_low: bool, half: float, cell: Rect) -> tuple[list[Rect], Rect | None]:
    """Keep-outs (a strip along the clear stretch, the passage) and a probe in the passage,
    on this cell's part of the join (no passage nor probe when the passage is beside another cell)."""
    c0, c1 = (cell.x0, cell.x1) if j.segment.axis == "x" else (cell.y0, cell.y1)
    strip = _band(j, (max(j.clear[0], c0), min(j.clear[1], c1)), room_is_low, 0.0, 0.0, JOIN_STRIP)
    lo, hi = max(j.passage[0], c0), min(j.passage[1], c1)
    if hi - lo < 0.6:
        return [strip], None
    passage = _band(j, (lo, hi), room_is_low, 0.0, 0.0, PASSAGE_DEPTH)
    probe = _band(j, (lo + 0.15, hi - 0.15), room_is_low, half, MARGIN + 0.02, MARGIN + FRONT / 2)
    return [strip, passage], probe
