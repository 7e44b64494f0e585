"""Open-style procedural houses: an open-plan great room with rooms off it, wings, patio, stairs.

`build_open_house(seed, floors, config)` returns a `GeneratedHouse` (internal z-up
frame, metres); `hsgm.scenes.house.generate_house(..., style="open")` is the usual
door in. Every instance carries a fine-grained `name` (`hsgm.scenes.names`).

Rooms: each open-plan zone (living, dining, kitchen, entryway) is a `Room`; each
zone join is a `Doorway` over the join's clear stretch (its width can be the whole
wall's length). `metadata["open_plan"]` lists those doorways by index with the
join's end points (world frame) and whether a low wall stands on part of it.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

import numpy as np

from hsgm.scenes.builder import SceneBuilder
from hsgm.scenes.house.config import HouseConfig
from hsgm.scenes.house.layout import Opening, Segment
from hsgm.scenes.house.parts import Canvas, Part, PlanTransform, Rect, inset_orthogonal, rect_union_outline
from hsgm.scenes.house.walls import CEILING_T, GROUND_T, Storey, pick
from hsgm.scenes.house_open.layout import OpenFloor, OpenHousePlan, plan_open_house
from hsgm.scenes.house_open.programmes import furnish_open
from hsgm.scenes.house_open.spaces import room_spaces
from hsgm.scenes.house_open.stairs import build_open_stairs, stairs_metadata
from hsgm.scenes.house_open.storey import StoreyWork, build_open_storey, glass_door_clear
from hsgm.scenes.model import Scene
from hsgm.scenes.names import DEFAULT_NAMES

GENERATOR = "hsgm.scenes.house_open"
DETAIL = 12  # rings of rounded soft furnishings (sofas, beds, cushions, curtains); posts get 2x sides


@dataclass(frozen=True)
class OpenHouse:
    """A generated open-style scene with the plan it came from and every box part (world frame)."""

    scene: Scene
    plan: OpenHousePlan
    parts: tuple[Part, ...]
    transform: PlanTransform


def build_open_house(seed: int, floors: int = 1, config: HouseConfig | None = None) -> OpenHouse:
    """An open-style house of `floors` storeys (1 or 2) from `seed`, with its plan and part records."""
    cfg = config or HouseConfig()
    rng = np.random.default_rng([int(seed), int(floors), 0x0BE7])
    plan = plan_open_house(rng, cfg, floors)
    transform = PlanTransform(bool(rng.random() < 0.5), bool(rng.random() < 0.5), bool(rng.random() < 0.5))
    builder = SceneBuilder(f"house_open_{seed}_{floors}f")
    canvas = Canvas(builder, transform, named=True, detail=DETAIL)
    room_ids = _add_rooms(builder, canvas, cfg, plan)
    exterior = pick(rng, ("white", "cream", "tan", "gray", "beige"))
    for f in plan.floors:
        build_open_storey(canvas, rng, cfg, f, _storey_work(cfg, plan, f), room_ids[f.index], exterior)
    _add_doorways(canvas, cfg, plan, room_ids)
    builder.metadata["stairs"] = _build_stairs(canvas, rng, cfg, plan, room_ids)
    for f in plan.floors:
        types = {r.type for r in f.plan.rooms}
        needs = {"dining"} if "kitchen" in types and "dining room" not in types else set()
        for space in room_spaces(cfg, plan, f):
            furnish_open(canvas, rng, space, room_ids[f.index][space.room], f.index * cfg.storey_height,
                         cfg.furniture_density, needs)
    _name_the_rest(builder)
    builder.metadata.update({
        "generator": GENERATOR, "style": "open", "shape": plan.shape, "seed": int(seed), "floors": int(floors),
        "config": asdict(cfg), "frame": "metadata coordinates are internal (z up, metres)",
    })
    return OpenHouse(builder.build(), plan, tuple(canvas.parts), transform)


def _add_rooms(builder: SceneBuilder, canvas: Canvas, cfg: HouseConfig, plan: OpenHousePlan) -> list[list[int]]:
    for f in plan.floors:
        builder.add_floor(f.index * cfg.storey_height, cfg.ceiling_height)
    ids: list[list[int]] = []
    for f in plan.floors:
        row = []
        for i, room in enumerate(f.plan.rooms):
            poly = rect_union_outline(room.cells)
            poly = inset_orthogonal(poly, cfg.wall_thickness / 2) if not f.outdoor(i) else poly
            row.append(builder.add_room(room.type, f.index, canvas.transform.points(poly)))
        ids.append(row)
    return ids


def _storey_work(cfg: HouseConfig, plan: OpenHousePlan, f: OpenFloor) -> StoreyWork:
    top = f.index == len(plan.floors) - 1
    hole = plan.stairs.footprint if plan.stairs is not None else ()
    covered = () if top else tuple(c for r in plan.floors[f.index + 1].plan.rooms for c in r.cells)
    storey = Storey(
        z0=f.index * cfg.storey_height,
        floor_t=GROUND_T if f.index == 0 else cfg.slab_thickness - CEILING_T,
        ceiling_t=CEILING_T,
    )
    return StoreyWork(storey, hole if f.index == 1 else (), hole if f.index == 0 and not top else (), covered)


def _add_doorways(canvas: Canvas, cfg: HouseConfig, plan: OpenHousePlan, room_ids: list[list[int]]) -> None:
    """Doorways for doors, cased openings, glass doors and zone joins; the joins also in metadata."""
    b = canvas.builder
    t = canvas.transform
    joins: list[dict[str, object]] = []
    for f in plan.floors:
        ids = room_ids[f.index]
        for o in f.plan.openings:
            seg = o.segment
            inside = seg.high if seg.low < 0 else seg.low
            if o.kind in ("door", "open"):
                rooms = (ids[seg.low], ids[seg.high])
            elif o.kind == "glass":
                outdoor = _outdoor_room_at(f, o)
                rooms = (ids[inside], ids[outdoor])
                lo, hi = glass_door_clear(o)
                o = replace(o, lo=lo, hi=hi)
            else:
                continue
            b.add_doorway(t.point(*o.center), o.width, f.index, rooms, t.axis(seg.axis))
        for j in f.joins:
            seg = j.segment
            c = Opening(seg, j.clear[0], j.clear[1], 0.0, "zone")
            b.add_doorway(t.point(*c.center), c.width, f.index, (ids[seg.low], ids[seg.high]), t.axis(seg.axis))
            a, e = ((seg.a, seg.line), (seg.b, seg.line)) if seg.axis == "x" else ((seg.line, seg.a), (seg.line, seg.b))
            joins.append({"doorway": len(b.doorways) - 1, "floor": f.index, "rooms": [ids[seg.low], ids[seg.high]],
                          "ends": [_r(*t.point(*a)), _r(*t.point(*e))], "low_wall": j.low is not None})
    b.metadata["open_plan"] = {"joins": joins, "note": "zone joins: no wall (or a low wall on part); "
                               "each is the Doorway at index 'doorway', its width the clear stretch"}


def _r(*xs: float) -> list[float]:
    return [round(float(x), 4) + 0.0 for x in xs]


def _outdoor_room_at(f: OpenFloor, o: Opening) -> int:
    """The outdoor room a glass door leads to (the one whose cell touches the opening's centre)."""
    cx, cy = o.center
    for i, r in enumerate(f.plan.rooms):
        c = r.cells[0]
        if f.outdoor(i) and c.x0 - 1e-6 <= cx <= c.x1 + 1e-6 and c.y0 - 1e-6 <= cy <= c.y1 + 1e-6:
            return i
    raise AssertionError("a glass door leads to no outdoor room")  # a plan bug, not a user error


def _build_stairs(canvas: Canvas, rng: np.random.Generator, cfg: HouseConfig, plan: OpenHousePlan,
                  room_ids: list[list[int]]) -> list[dict[str, object]]:
    if plan.stairs is None:
        return []
    d = plan.stairs
    lower = next(i for i, r in enumerate(plan.floors[0].plan.rooms) if d.hall in r.cells)
    upper = next(i for i, r in enumerate(plan.floors[1].plan.rooms) if d.hall in r.cells)
    walls = tuple(_wall_faces(cfg, f, d.hall) for f in plan.floors[:2])
    build_open_stairs(canvas, d, 0.0, (room_ids[0][lower], room_ids[1][upper]),
                      pick(rng, ("brown", "tan", "white", "gray")), (walls[0], walls[1]))
    return [stairs_metadata(canvas, d, 0.0, 0)]


def _wall_faces(cfg: HouseConfig, f: OpenFloor, h: Rect) -> tuple[Rect, ...]:
    """Plan rectangles of the walls (both leaves) on the stair hall's sides, on one storey."""
    half = cfg.wall_thickness / 2
    out = []
    segs: list[Segment] = f.plan.segments
    open_segs = {o.segment for o in f.plan.openings if o.kind in ("zone", "low")}
    for s in segs:
        if s in open_segs:
            continue
        if s.axis == "x" and s.line in (h.y0, h.y1) and s.a < h.x1 and h.x0 < s.b:
            out.append(Rect(max(s.a, h.x0), s.line - half, min(s.b, h.x1), s.line + half))
        if s.axis == "y" and s.line in (h.x0, h.x1) and s.a < h.y1 and h.y0 < s.b:
            out.append(Rect(s.line - half, max(s.a, h.y0), s.line + half, min(s.b, h.y1)))
    return tuple(out)


def _name_the_rest(builder: SceneBuilder) -> None:
    """Give every instance still without a name its category's default name."""
    for iid, inst in list(builder.instances.items()):
        if inst.name is None:
            builder.instances[iid] = replace(inst, name=DEFAULT_NAMES.get(inst.category, inst.category))


__all__ = ["GENERATOR", "OpenHouse", "build_open_house"]
