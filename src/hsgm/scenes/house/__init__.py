"""Procedural houses: multi-room, one- or two-storey homes with furniture of mpcat40 categories.

`generate_house(seed, floors, style=...)` returns a `Scene` (internal z-up frame, metres);
the same seed, floors, config and style always give the same scene (`content_hash`).
This package is the "spine" style (a hallway with rooms off it, one straight flight);
`hsgm.scenes.house_open` is the "open" style, built from this package's pieces.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from hsgm.errors import ConfigError
from hsgm.scenes.builder import SceneBuilder
from hsgm.scenes.house.config import HouseConfig
from hsgm.scenes.house.furniture import FRONT, MARGIN, RoomSpace
from hsgm.scenes.house.layout import (
    STAIR_APPROACH,
    STAIR_LANDING,
    FloorPlan,
    HousePlan,
    Opening,
    StairPlan,
    plan_house,
)
from hsgm.scenes.house.parts import Canvas, Part, PlanTransform, Rect, inset_orthogonal, rect_union_outline
from hsgm.scenes.house.programmes import furnish
from hsgm.scenes.house.stairs import Point3, build_stairs
from hsgm.scenes.house.walls import CEILING_T, GROUND_T, Storey, build_storey, pick
from hsgm.scenes.model import Scene

HALLS = ("hallway", "landing")


@dataclass(frozen=True)
class GeneratedHouse:
    """A generated scene with the plan it came from and every box part (world frame), for checks."""

    scene: Scene
    plan: HousePlan
    parts: tuple[Part, ...]
    transform: PlanTransform


STYLES = ("spine", "open")  # "spine": a corridor with rooms off it; "open": an open-plan great room


def generate_house(seed: int, floors: int = 1, config: HouseConfig | None = None, style: str = "spine") -> Scene:
    """A furnished house of `floors` storeys (1 or 2) from `seed`, of `style` (see STYLES); internal frame, metres."""
    if style == "spine":
        return build_house(seed, floors, config).scene
    if style == "open":
        from hsgm.scenes.house_open import build_open_house

        return build_open_house(seed, floors, config).scene
    raise ConfigError(f"generate_house: unknown style '{style}'; use one of {', '.join(STYLES)}")


def build_house(seed: int, floors: int = 1, config: HouseConfig | None = None) -> GeneratedHouse:
    """`generate_house` plus the floor plan and part records."""
    cfg = config or HouseConfig()
    rng = np.random.default_rng([int(seed), int(floors)])
    plan = plan_house(rng, cfg, floors)
    transform = PlanTransform(bool(rng.random() < 0.5), bool(rng.random() < 0.5), bool(rng.random() < 0.5))
    builder = SceneBuilder(f"house_{seed}_{floors}f")
    canvas = Canvas(builder, transform)
    room_ids = _add_rooms(builder, canvas, cfg, plan)
    exterior = pick(rng, ("white", "cream", "tan", "gray", "beige"))
    for fp in plan.floors:
        _build_floor(canvas, rng, cfg, plan, fp, room_ids[fp.index], exterior)
    if plan.stairs is not None:
        ends = build_stairs(canvas, plan.stairs, 0.0, room_ids[0][0], room_ids[1][0],
                            pick(rng, ("brown", "tan", "white", "gray")))
        builder.metadata["stairs"] = [_stairs_metadata(canvas, plan.stairs, *ends)]
    else:
        builder.metadata["stairs"] = []
    for fp in plan.floors:
        _furnish_floor(canvas, rng, cfg, plan, fp, room_ids[fp.index])
    builder.metadata.update({
        "generator": "hsgm.scenes.house", "seed": int(seed), "floors": int(floors),
        "config": asdict(cfg), "frame": "metadata coordinates are internal (z up, metres)",
    })
    return GeneratedHouse(builder.build(), plan, tuple(canvas.parts), transform)


def _add_rooms(builder: SceneBuilder, canvas: Canvas, cfg: HouseConfig, plan: HousePlan) -> list[list[int]]:
    ids: list[list[int]] = []
    for fp in plan.floors:
        builder.add_floor(fp.index * cfg.storey_height, cfg.ceiling_height)
    for fp in plan.floors:
        row = []
        for room in fp.rooms:
            poly = inset_orthogonal(rect_union_outline(room.cells), cfg.wall_thickness / 2)
            row.append(builder.add_room(room.type, fp.index, canvas.transform.points(poly)))
        ids.append(row)
    return ids


def _build_floor(canvas: Canvas, rng: np.random.Generator, cfg: HouseConfig, plan: HousePlan,
                 fp: FloorPlan, ids: list[int], exterior: str) -> None:
    top = fp.index == len(plan.floors) - 1
    hole = plan.stairs.flight if plan.stairs is not None else None
    storey = Storey(
        z0=fp.index * cfg.storey_height,
        floor_t=GROUND_T if fp.index == 0 else cfg.slab_thickness - CEILING_T,
        ceiling_t=0.1 if top else CEILING_T,
        floor_hole=hole if fp.index == 1 else None,
        ceiling_hole=hole if fp.index == 0 and not top else None,
    )
    build_storey(canvas, rng, cfg, fp, storey, ids, exterior)
    for o in fp.openings:
        cx, cy = canvas.transform.point(*o.center)
        rooms = (ids[o.segment.low], ids[o.segment.high])
        canvas.builder.add_doorway((cx, cy), o.width, fp.index, rooms, canvas.transform.axis(o.segment.axis))


def _stairs_metadata(canvas: Canvas, sp: StairPlan, bottom: Point3, top: Point3) -> dict[str, object]:
    """World-frame description of the flight: footprint, hall, end points, direction, steps."""
    t = canvas.transform
    fl = canvas.world_rect(sp.flight)
    hall = canvas.world_rect(sp.hall)
    b, u = t.point(bottom[0], bottom[1]), t.point(top[0], top[1])
    d = np.array(t.point(float(sp.direction), 0.0))

    def r(*xs: float) -> list[float]:
        return [round(float(x), 4) + 0.0 for x in xs]

    return {
        "floors": [sp.lower_floor, sp.lower_floor + 1],
        "footprint": [r(fl.x0, fl.y0), r(fl.x1, fl.y0), r(fl.x1, fl.y1), r(fl.x0, fl.y1)],
        "hall": [r(hall.x0, hall.y0), r(hall.x1, hall.y0), r(hall.x1, hall.y1), r(hall.x0, hall.y1)],
        "bottom": r(b[0], b[1], float(bottom[2])), "top": r(u[0], u[1], float(top[2])),
        "direction": r(d[0], d[1]), "risers": sp.risers, "rise": round(sp.rise, 6), "run": sp.run,
        "width": r(fl.w if abs(d[1]) > 0 else fl.h)[0],
    }


def _furnish_floor(canvas: Canvas, rng: np.random.Generator, cfg: HouseConfig, plan: HousePlan,
                   fp: FloorPlan, ids: list[int]) -> None:
    z0 = fp.index * cfg.storey_height
    types = [r.type for r in fp.rooms]
    needs = {"dining"} if "kitchen" in types and "dining room" not in types else set()
    order = sorted(range(len(fp.rooms)), key=lambda i: types[i] != "kitchen")  # kitchen first
    for i in order:
        for cell in fp.rooms[i].cells:
            space = _room_space(cfg, plan, fp, i, cell)
            furnish(canvas, rng, space, types[i], ids[i], z0, cfg.furniture_density, needs)


def _room_space(cfg: HouseConfig, plan: HousePlan, fp: FloorPlan, index: int, cell: Rect) -> RoomSpace:
    """Interior of one cell with keep-out zones at its openings, open sides and the stairs."""
    half = cfg.wall_thickness / 2
    interior = cell.shrink(half)
    keepouts: list[Rect] = []
    probes: list[Rect] = []
    for o in fp.openings:
        if index in (o.segment.low, o.segment.high) and _on_cell_edge(o, cell):
            k, p = _opening_zones(o, index == o.segment.low, half)
            keepouts.append(k)
            probes.append(p)
    open_sides: list[str] = []
    for other in fp.rooms[index].cells:
        if other is cell:
            continue
        side, strip = _shared_edge(cell, other, half)
        if side:
            open_sides.append(side)
            keepouts.append(strip)
            probes.append(_probe_in(strip, side))
    if plan.stairs is not None and fp.rooms[index].type in HALLS and plan.stairs.hall == cell:
        fl = plan.stairs.flight
        keepouts.append(Rect(cell.x0, fl.y0 - 0.7, cell.x1, cell.y1))
        probes.append(Rect(fl.x0, fl.y0 - 0.7 + MARGIN - 0.05, fl.x1, fl.y0 - 0.7 + MARGIN + 0.1))
    walls = tuple(s for s in ("S", "E", "N", "W") if s not in open_sides)
    exterior = tuple(s for s in walls if _outside_share(fp, index, cell, s) > 0.6)
    return RoomSpace(interior, keepouts, probes, walls, exterior, cfg.ceiling_height)


def _outside_share(fp: FloorPlan, index: int, cell: Rect, side: str) -> float:
    """Fraction of a cell side that is exterior wall."""
    axis, line, a, b = {"S": ("x", cell.y0, cell.x0, cell.x1), "N": ("x", cell.y1, cell.x0, cell.x1),
                        "W": ("y", cell.x0, cell.y0, cell.y1), "E": ("y", cell.x1, cell.y0, cell.y1)}[side]
    total = sum(max(0.0, min(b, s.b) - max(a, s.a)) for s in fp.segments
                if s.axis == axis and s.line == line and -1 in (s.low, s.high) and index in (s.low, s.high))
    return total / (b - a)


def _on_cell_edge(o: Opening, cell: Rect) -> bool:
    seg = o.segment
    m = 0.5 * (o.lo + o.hi)
    if seg.axis == "x":
        return seg.line in (cell.y0, cell.y1) and cell.x0 < m < cell.x1
    return seg.line in (cell.x0, cell.x1) and cell.y0 < m < cell.y1


def _opening_zones(o: Opening, room_is_low: bool, half: float) -> tuple[Rect, Rect]:
    """Keep-out (1 m deep) and connectivity probe in front of an opening, on the room's side."""
    seg = o.segment
    sign = -1.0 if room_is_low else 1.0
    face = seg.line + sign * half

    def zone(a: float, b: float, d0: float, d1: float) -> Rect:
        p, q = sorted((face + sign * d0, face + sign * d1))
        return Rect(a, p, b, q) if seg.axis == "x" else Rect(p, a, q, b)

    keep = zone(o.lo - 0.2, o.hi + 0.2, 0.0, 1.0 if o.kind == "door" else 0.8)
    probe = zone(o.lo + 0.15, o.hi - 0.15, MARGIN + 0.02, MARGIN + FRONT / 2)
    return keep, probe


def _shared_edge(cell: Rect, other: Rect, half: float) -> tuple[str, Rect]:
    """Which side of `cell` opens onto `other` (same room), and a 1.2 m keep-out strip there."""
    d = 1.2
    x0, x1 = max(cell.x0, other.x0), min(cell.x1, other.x1)
    y0, y1 = max(cell.y0, other.y0), min(cell.y1, other.y1)
    if x1 - x0 > 0.5 and other.y1 == cell.y0:
        return "S", Rect(x0, cell.y0, x1, cell.y0 + d)
    if x1 - x0 > 0.5 and other.y0 == cell.y1:
        return "N", Rect(x0, cell.y1 - d, x1, cell.y1)
    if y1 - y0 > 0.5 and other.x1 == cell.x0:
        return "W", Rect(cell.x0, y0, cell.x0 + d, y1)
    if y1 - y0 > 0.5 and other.x0 == cell.x1:
        return "E", Rect(cell.x1 - d, y0, cell.x1, y1)
    return "", Rect(0, 0, 0, 0)


def _probe_in(strip: Rect, side: str) -> Rect:
    a, b = MARGIN + 0.05, MARGIN + 0.3
    if side == "S":
        return Rect(strip.x0 + 0.3, strip.y0 + a, strip.x1 - 0.3, strip.y0 + b)
    if side == "N":
        return Rect(strip.x0 + 0.3, strip.y1 - b, strip.x1 - 0.3, strip.y1 - a)
    if side == "W":
        return Rect(strip.x0 + a, strip.y0 + 0.3, strip.x0 + b, strip.y1 - 0.3)
    return Rect(strip.x1 - b, strip.y0 + 0.3, strip.x1 - a, strip.y1 - 0.3)


__all__ = ["STAIR_APPROACH", "STAIR_LANDING", "STYLES", "GeneratedHouse", "HouseConfig", "build_house", "generate_house"]
