"""Floor plans of the open style: a great room with rooms opening off it, wings, patio, balcony.

Plan frame (see `hsgm.scenes.house.parts`), metres, cells on wall centre lines. The
*main block* x in [0, W], y in [0, D] has a *service band* y in [0, Ds] (entryway,
stair hall, bathroom, laundry, pantry, ...) and a *great room* y in [Ds, D] of
open-plan zones (living, dining, kitchen) with no wall between them. An L footprint
adds one wing north of the great room, a U two (with the patio between them).
Upstairs, a landing corridor y in [Ds, Ds + wc] runs the block's length with rooms
either side; a balcony may stand out of a bedroom's north wall.

Opening kinds, beyond the spine style's "door" and "open" (a cased opening):
"zone" (a zone join: no wall at all), "low" (a low wall: the wall stands to its
sill), "glass" (a glass door to the patio or balcony, one leaf fixed) and "front"
(the closed front door).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np

from hsgm.errors import SceneError
from hsgm.scenes.categories import OUTDOOR_ROOM_TYPES
from hsgm.scenes.house.config import HouseConfig
from hsgm.scenes.house.layout import FloorPlan, Opening, RoomPlan, Segment, _door, wall_segments
from hsgm.scenes.house.parts import EPS, Rect
from hsgm.scenes.house.walls import FRAME_PROUD
from hsgm.scenes.house_open.stairs import SHAPES, StairDesign, design_stairs, hall_size

LOW_WALL_SILL = 1.0  # top of a low wall above the floor (m)
GLASS_DOOR_WIDTH = (1.8, 2.2)  # wall opening of a glass door (m); one leaf of it stays shut
FRONT_DOOR_WIDTH = 1.0  # the front door's opening (m)
JOIN_STRIP = 0.35  # furniture keeps this far from a zone join on either side (m)
PASSAGE = 1.4  # width of a join kept free of furniture for 0.6 m either side, so one can walk through (m)
MIN_JOIN = 1.4  # shortest wall segment opened as a zone join (m)

# Width along a band (m) of the rooms that fill the service band and the upper bands.
BAND_WIDTH: dict[str, tuple[float, float]] = {
    "bedroom": (3.2, 4.4), "bathroom": (1.9, 2.6), "office": (2.6, 3.4), "library": (2.8, 3.8),
    "laundry room": (1.8, 2.4), "closet": (1.3, 1.8), "pantry": (1.4, 2.0), "gym": (3.2, 4.2),
    "game room": (4.0, 5.0),
}
BAND_POOLS: dict[str, dict[str, float]] = {
    "single": {"bathroom": 2.0, "laundry room": 1.5, "office": 1.0, "bedroom": 2.5, "closet": 0.6},
    "ground": {"bathroom": 1.5, "laundry room": 1.5, "office": 1.0, "library": 0.8, "gym": 0.8, "closet": 0.8},
    "upper_s": {"bathroom": 2.5, "closet": 1.2, "laundry room": 0.8, "office": 1.0, "bedroom": 1.0},
    "upper_n": {"bedroom": 5.0, "gym": 0.7, "game room": 0.7, "library": 0.7, "office": 0.5, "bathroom": 0.6},
}
BAND_CAPS: dict[str, int] = {"laundry room": 1, "closet": 1, "office": 1, "library": 1, "gym": 1,
                             "game room": 1, "bathroom": 2, "pantry": 1}
WINGS: dict[str, tuple[tuple[str, ...], ...]] = {
    "single": (("bedroom", "bathroom"), ("bedroom", "closet"), ("bedroom",), ("bedroom",), ("gym",),
               ("game room",), ("library",)),
    "ground": (("gym",), ("game room",), ("library",), ("office",), ("bedroom", "bathroom")),
}
# Smallest side of a room (m, centre lines): what its programme needs to stand in it.
MIN_SIDE: dict[str, float] = {
    "bedroom": 2.9, "bathroom": 1.6, "kitchen": 2.8, "living room": 3.4, "dining room": 2.8, "office": 2.4,
    "library": 2.6, "laundry room": 1.6, "closet": 1.2, "pantry": 1.3, "gym": 2.9, "game room": 3.4,
    "entryway": 1.6, "landing": 1.1, "patio": 2.2, "balcony": 1.3,
}


@dataclass(frozen=True)
class Join:
    """A zone join: a wall segment with no wall (or a low wall on part of it) between two zones.

    `clear` is the stretch [lo, hi] one can walk through (the join's `Doorway`);
    `passage` the part of it furniture leaves free on both sides (PASSAGE wide, or all of
    a shorter join); `low` the stretch that has a low wall, if any.
    """

    segment: Segment
    clear: tuple[float, float]
    passage: tuple[float, float]
    low: tuple[float, float] | None = None


@dataclass
class OpenFloor:
    """One storey: the plan (indoor rooms first, outdoor ones last; walls treat outdoors as outside)."""

    plan: FloorPlan
    joins: list[Join] = field(default_factory=list)

    @property
    def index(self) -> int:
        return self.plan.index

    def outdoor(self, i: int) -> bool:
        return self.plan.rooms[i].type in OUTDOOR_ROOM_TYPES

    @property
    def indoor_count(self) -> int:
        return sum(not self.outdoor(i) for i in range(len(self.plan.rooms)))


@dataclass
class OpenHousePlan:
    shape: str  # footprint: "rect", "L" or "U"
    main: Rect  # the main block
    service_depth: float
    floors: list[OpenFloor]
    stairs: StairDesign | None
    hall: Rect | None  # the stair hall cell (part of the entryway below, the landing above)


def plan_open_house(rng: np.random.Generator, cfg: HouseConfig, n_floors: int) -> OpenHousePlan:
    """Sample open-style plans until one meets every rule (deterministic given rng)."""
    if n_floors not in (1, 2):
        raise SceneError(f"generate_house: floors must be 1 or 2, got {n_floors}")
    for _ in range(cfg.max_attempts):
        plan = _try_plan(rng, cfg, n_floors)
        if plan is not None and _plan_ok(plan, cfg):
            return plan
    raise SceneError(f"generate_house(style='open'): no floor plan met the HouseConfig limits in "
                     f"{cfg.max_attempts} tries; widen rooms_min/rooms_max or area_min/area_max")


def _q(x: float) -> float:
    return round(x, 2)


def _u(rng: np.random.Generator, lo: float, hi: float) -> float:
    return _q(float(rng.uniform(lo, hi)))


def _try_plan(rng: np.random.Generator, cfg: HouseConfig, n_floors: int) -> OpenHousePlan | None:
    shape = str(rng.choice(["rect", "L", "U"], p=[0.25, 0.4, 0.35] if n_floors == 2 else [0.1, 0.45, 0.45]))
    stair = str(rng.choice(SHAPES, p=[0.3, 0.35, 0.35])) if n_floors == 2 else None
    hall_w, hall_d = hall_size(cfg, stair) if stair else (0.0, 0.0)
    ds = _q(max(hall_d, float(rng.uniform(3.2, 4.2))))
    depth = _q(ds + float(rng.uniform(4.8, 6.4)))
    width = _u(rng, 10.5, 15.0)
    main = Rect(0.0, 0.0, width, depth)
    zones = _great_room(rng, main, ds)
    if zones is None:
        return None
    kitchen_east = zones[-1].type == "kitchen"
    kind = "single" if n_floors == 1 else "ground"
    service = _service_band(rng, Rect(0.0, 0.0, width, ds), kind, kitchen_east, (hall_w if stair else 0.0))
    if service is None:
        return None
    rooms, hall = service
    wings = _wings(rng, main, shape, kind, {r.type for r in rooms})
    indoor = zones + rooms + [r for w in wings for r in w]
    patio = _patio(rng, main, shape, wings)
    ground = _floor(0, indoor, [patio] if patio is not None else [])
    if not _ground_openings(rng, cfg, ground, len(zones), wings):
        return None
    floors = [ground]
    design = None
    if stair is not None and hall is not None:
        design = design_stairs(cfg, hall, stair, bool(rng.random() < 0.5))
        upper = _upper_floor(rng, cfg, main, ds, hall, wings)
        if upper is None:
            return None
        floors.append(upper)
    return OpenHousePlan(shape, main, ds, floors, design, hall)


def _floor(index: int, indoor: list[RoomPlan], outdoor: list[RoomPlan]) -> OpenFloor:
    plan = FloorPlan(index, indoor + outdoor)
    plan.segments = wall_segments(indoor)
    return OpenFloor(plan)


def _great_room(rng: np.random.Generator, main: Rect, ds: float) -> list[RoomPlan] | None:
    """Living, dining and kitchen zones side by side across the great room (west to east)."""
    kw, dw = _u(rng, 3.2, 4.4), _u(rng, 3.0, 4.0)
    lw = main.w - kw - dw
    types = ["living room", "dining room", "kitchen"]
    widths = [lw, dw, kw]
    if lw < 4.2:  # too narrow for three zones: the kitchen takes the dining table
        types, widths = ["living room", "kitchen"], [main.w - kw, kw]
        if widths[0] < 4.2:
            return None
    if rng.random() < 0.5:
        types, widths = types[::-1], widths[::-1]
    xs = [0.0, *itertools.accumulate(widths)]
    xs = [_q(x) for x in xs[:-1]] + [main.x1]
    return [RoomPlan(t, [Rect(a, ds, b, main.y1)]) for t, a, b in zip(types, xs[:-1], xs[1:], strict=True)]


def _fill_band(rng: np.random.Generator, length: float, pool: dict[str, float], counts: dict[str, int]
               ) -> list[tuple[str, float]]:
    """Room types and widths that fill `length` exactly (widths scaled by at most ~20 %)."""
    picked: list[tuple[str, float]] = []
    total = 0.0
    while total < length - EPS:
        names = [n for n in pool if counts.get(n, 0) < BAND_CAPS.get(n, 99)] or ["closet"]
        p = np.array([pool.get(n, 0.5) for n in names])
        t = names[int(rng.choice(len(names), p=p / p.sum()))]
        w = float(rng.uniform(*BAND_WIDTH[t]))
        picked.append((t, w))
        counts[t] = counts.get(t, 0) + 1
        total += w
    if len(picked) > 1:
        shorter = total - picked[-1][1]
        if abs(np.log(length / shorter)) < abs(np.log(length / total)):
            t, _ = picked.pop()
            counts[t] -= 1
            total = shorter
    return [(t, w * length / total) for t, w in picked]


def _row(rng: np.random.Generator, band: Rect, x0: float, x1: float, pool: dict[str, float],
         counts: dict[str, int]) -> list[RoomPlan]:
    """Rooms filling band's x range [x0, x1]."""
    if x1 - x0 < EPS:
        return []
    if x1 - x0 < 1.2:  # a sliver: a closet, which the plan check then refuses
        return [RoomPlan("closet", [Rect(x0, band.y0, x1, band.y1)])]
    out, x = [], x0
    fill = _fill_band(rng, x1 - x0, pool, counts)
    for i, (t, w) in enumerate(fill):
        xe = x1 if i == len(fill) - 1 else _q(x + w)
        out.append(RoomPlan(t, [Rect(x, band.y0, xe, band.y1)]))
        x = xe
    return out


def _service_band(rng: np.random.Generator, band: Rect, kind: str, kitchen_east: bool, hall_w: float
                  ) -> tuple[list[RoomPlan], Rect | None] | None:
    """Entryway (with the stair hall), a pantry at the kitchen's end and rooms from the pool."""
    entry_w = _u(rng, 1.8, 2.6)
    pantry_w = _u(rng, *BAND_WIDTH["pantry"])
    group = _q(entry_w + hall_w)
    rest = band.w - group - pantry_w
    if rest < 2.0:
        return None
    counts: dict[str, int] = {"pantry": 1}
    lead = _q(float(rng.uniform(0.0, min(rest, 4.5)))) if rng.random() < 0.6 else 0.0
    lead = 0.0 if lead < 1.8 else lead
    # west to east with the kitchen at the east end: [lead rooms] entry [hall] [rooms] pantry
    ex0 = lead
    stair_first = hall_w > 0 and rng.random() < 0.5
    hx0 = ex0 if stair_first else _q(ex0 + entry_w)
    hall = Rect(hx0, band.y0, _q(hx0 + hall_w), band.y1) if hall_w > 0 else None
    cx0 = _q(ex0 + hall_w) if stair_first else ex0
    entry_cell = Rect(cx0, band.y0, _q(cx0 + entry_w), band.y1)
    cells = [entry_cell] + ([hall] if hall is not None else [])
    rooms = [RoomPlan("entryway", sorted(cells))]
    pool = BAND_POOLS[kind]
    rooms += _row(rng, band, 0.0, lead, pool, counts)
    rooms += _row(rng, band, _q(ex0 + group), _q(band.x1 - pantry_w), pool, counts)
    rooms.append(RoomPlan("pantry", [Rect(_q(band.x1 - pantry_w), band.y0, band.x1, band.y1)]))
    if not kitchen_east:
        rooms = [_mirror_room(r, band) for r in rooms]
        hall = _mirror_rect(hall, band) if hall is not None else None
    return rooms, hall


def _mirror_rect(r: Rect, band: Rect) -> Rect:
    c = band.x0 + band.x1
    return Rect(_q(c - r.x1), r.y0, _q(c - r.x0), r.y1)


def _mirror_room(room: RoomPlan, band: Rect) -> RoomPlan:
    return RoomPlan(room.type, sorted(_mirror_rect(c, band) for c in room.cells))


def _wings(rng: np.random.Generator, main: Rect, shape: str, kind: str, taken: set[str]) -> list[list[RoomPlan]]:
    """Wings north of the great room: none (rect), one at an end (L) or one at each end (U).

    `taken` are the storey's room types so far: a type capped at one per storey is not repeated.
    """
    ends = {"rect": [], "L": [str(rng.choice(["W", "E"]))], "U": ["W", "E"]}[shape]
    wings: list[list[RoomPlan]] = []
    used: set[tuple[str, ...]] = set()
    for end in ends:
        ww, dw = _u(rng, 3.3, 4.6), _u(rng, 3.6, 6.6)
        x0, x1 = (main.x0, _q(main.x0 + ww)) if end == "W" else (_q(main.x1 - ww), main.x1)
        once = {t for t in taken if BAND_CAPS.get(t, 99) == 1}
        options = [o for o in WINGS[kind] if (o not in used or o == ("bedroom",)) and not once & set(o)]
        types = options[int(rng.integers(len(options)))] if options else ("bedroom",)
        used.add(types)
        taken |= set(types)
        if len(types) == 2 and dw < 5.4:
            dw = _u(rng, 5.4, 6.6)
        y0 = main.y1
        if len(types) == 1:
            wings.append([RoomPlan(types[0], [Rect(x0, y0, x1, _q(y0 + dw))])])
            continue
        split = _q(y0 + float(rng.uniform(3.2, dw - 2.2)))
        wings.append([RoomPlan(types[0], [Rect(x0, y0, x1, split)]), RoomPlan(types[1], [Rect(x0, split, x1, _q(y0 + dw))])])
    return wings


def _patio(rng: np.random.Generator, main: Rect, shape: str, wings: list[list[RoomPlan]]) -> RoomPlan | None:
    """A patio north of the great room: the U's courtyard, or a stretch beside the L's wing."""
    if rng.random() < 0.15:
        return None
    taken = [(w[0].cells[0].x0, w[0].cells[0].x1) for w in wings]
    if shape == "U":
        x0, x1 = taken[0][1], taken[1][0]
        depth = min(max(c.y1 for r in w for c in r.cells) for w in wings) - main.y1
        d = _q(min(depth, float(rng.uniform(2.6, 4.0))))
        return RoomPlan("patio", [Rect(x0, main.y1, x1, _q(main.y1 + d))]) if x1 - x0 >= 2.6 else None
    free = (taken[0][1], main.x1) if taken and taken[0][0] <= main.x0 else (main.x0, taken[0][0] if taken else main.x1)
    w = min(free[1] - free[0], _u(rng, 3.2, 5.5))
    if w < 2.6:
        return None
    a = _q(float(rng.uniform(free[0], max(free[0], free[1] - w))))
    return RoomPlan("patio", [Rect(a, main.y1, _q(a + w), _q(main.y1 + _u(rng, 2.4, 3.6)))])


def _shared(fp: FloorPlan) -> dict[tuple[int, int], list[Segment]]:
    out: dict[tuple[int, int], list[Segment]] = {}
    for s in fp.segments:
        if s.low >= 0 and s.high >= 0:
            out.setdefault((min(s.low, s.high), max(s.low, s.high)), []).append(s)
    return out


def _ground_openings(rng: np.random.Generator, cfg: HouseConfig, floor: OpenFloor, n_zones: int,
                     wings: list[list[RoomPlan]]) -> bool:
    """Zone joins, the entryway's opening, doors off the great room, glass and front doors."""
    fp = floor.plan
    shared = _shared(fp)
    zones = set(range(n_zones))
    entry = next(i for i, r in enumerate(fp.rooms) if r.type == "entryway")
    entry_segs: list[Segment] = []
    for (a, b), segs in shared.items():
        if a in zones and b in zones:
            for s in segs:
                _zone_join(rng, floor, cfg, s)
        elif entry in (a, b) and (a in zones or b in zones):
            entry_segs += segs
    opened = [s for s in entry_segs if s.length >= MIN_JOIN] or [max(entry_segs, key=lambda s: s.length)]
    for s in opened:  # a shorter piece stays wall, a stub beside a longer join
        _entry_join(rng, floor, cfg, s)
    index = {id(r): i for i, r in enumerate(fp.rooms)}
    for i, room in enumerate(fp.rooms):
        if i in zones or i == entry or floor.outdoor(i):
            continue
        inner = next((w[0] for w in wings if room in w[1:]), None)
        targets = {index[id(inner)]} if inner is not None else (
            {z for z in zones if fp.rooms[z].type == "kitchen"} if room.type == "pantry" else zones)
        if not _door_to(rng, cfg, fp, shared, i, targets) and not _door_to(rng, cfg, fp, shared, i, zones):
            return False
    _front_door(cfg, fp, entry)
    return _glass_doors(rng, cfg, fp, zones, "patio")


def _zone_join(rng: np.random.Generator, floor: OpenFloor, cfg: HouseConfig, seg: Segment) -> None:
    """No wall at all along `seg`; its clear stretch runs between the door-frame faces at its ends
    (a door beside the join may stand FRAME_PROUD out of the wall)."""
    half = cfg.wall_thickness / 2 + FRAME_PROUD
    floor.plan.openings.append(Opening(seg, seg.a, seg.b, cfg.ceiling_height, "zone"))
    clear = (_q(seg.a + half), _q(seg.b - half))
    floor.joins.append(Join(seg, clear, _passage(rng, clear)))


def _passage(rng: np.random.Generator, clear: tuple[float, float]) -> tuple[float, float]:
    """A PASSAGE-wide stretch at a random place along a join's clear stretch."""
    a, b = clear
    if b - a <= PASSAGE:
        return clear
    lo = _q(float(rng.uniform(a, b - PASSAGE)))
    return (lo, _q(lo + PASSAGE))


def _entry_join(rng: np.random.Generator, floor: OpenFloor, cfg: HouseConfig, seg: Segment) -> None:
    """A space opens on another: fully, or past a low wall over one end of the segment."""
    if seg.length < 3.2 or rng.random() >= 0.55:
        _zone_join(rng, floor, cfg, seg)
        return
    half = cfg.wall_thickness / 2 + FRAME_PROUD
    low_len = _q(float(rng.uniform(1.0, seg.length - 1.8)))
    if rng.random() < 0.5:  # low wall at the segment's start, the way through at its end
        low, way = (seg.a, _q(seg.a + low_len)), (_q(seg.a + low_len), seg.b)
        clear = (way[0], _q(way[1] - half))
    else:
        low, way = (_q(seg.b - low_len), seg.b), (seg.a, _q(seg.b - low_len))
        clear = (_q(way[0] + half), way[1])
    floor.plan.openings.append(Opening(seg, low[0], low[1], cfg.ceiling_height, "low", LOW_WALL_SILL))
    floor.plan.openings.append(Opening(seg, way[0], way[1], cfg.ceiling_height, "zone"))
    floor.joins.append(Join(seg, clear, _passage(rng, clear), low))


def _door_to(rng: np.random.Generator, cfg: HouseConfig, fp: FloorPlan, shared: dict[tuple[int, int], list[Segment]],
             room: int, targets: set[int], avoid: Rect | None = None) -> bool:
    """A door from `room` into one of `targets`, on the longest wall they share (none on `avoid`'s sides)."""
    segs = [s for (a, b), ss in shared.items() for s in ss
            if ((a == room and b in targets) or (b == room and a in targets))
            and (avoid is None or not _on_side_of(s, avoid))]
    return any(_door(rng, cfg, fp, seg) for seg in sorted(segs, key=lambda s: -s.length))


def _on_side_of(s: Segment, r: Rect) -> bool:
    """True when segment `s` runs along a side of rectangle `r`."""
    if s.axis == "x":
        return s.line in (r.y0, r.y1) and s.a < r.x1 - EPS and r.x0 < s.b - EPS
    return s.line in (r.x0, r.x1) and s.a < r.y1 - EPS and r.y0 < s.b - EPS


def _front_door(cfg: HouseConfig, fp: FloorPlan, entry: int) -> None:
    """A closed front door centred in the entry cell's outside wall."""
    cell = fp.rooms[entry].cells[0] if len(fp.rooms[entry].cells) == 1 else min(fp.rooms[entry].cells, key=lambda c: c.w)
    for s in fp.segments:
        if s.axis == "x" and s.line == cell.y0 and -1 in (s.low, s.high) and entry in (s.low, s.high):
            a, b = max(s.a, cell.x0), min(s.b, cell.x1)
            if b - a >= FRONT_DOOR_WIDTH + 0.4:
                m = 0.5 * (a + b)
                fp.openings.append(Opening(s, _q(m - FRONT_DOOR_WIDTH / 2), _q(m + FRONT_DOOR_WIDTH / 2),
                                           cfg.door_height, "front"))
                return


def _glass_doors(rng: np.random.Generator, cfg: HouseConfig, fp: FloorPlan, rooms: set[int], outdoor: str) -> bool:
    """A glass door from one of `rooms` to each outdoor room of type `outdoor` (False if none fits)."""
    for out in fp.rooms:
        if out.type != outdoor:
            continue
        cell = out.cells[0]
        best: tuple[float, Segment, float, float] | None = None
        for s in fp.segments:
            inside = s.high if s.low == -1 else s.low
            if s.axis != "x" or s.line != cell.y0 or -1 not in (s.low, s.high) or inside not in rooms:
                continue
            a, b = max(s.a, cell.x0) + 0.3, min(s.b, cell.x1) - 0.3
            pref = {"living room": 2.0, "dining room": 1.5, "bedroom": 1.5, "landing": 1.0}.get(fp.rooms[inside].type, 0.5)
            if b - a >= GLASS_DOOR_WIDTH[0] and (best is None or pref * (b - a) > best[0]):
                best = (pref * (b - a), s, a, b)
        if best is None:
            return False
        _, seg, a, b = best
        w = min(_u(rng, *GLASS_DOOR_WIDTH), b - a)
        lo = _q(float(rng.uniform(a, max(a, b - w))))
        fp.openings.append(Opening(seg, lo, _q(lo + w), cfg.door_height, "glass"))
    return True


def _upper_floor(rng: np.random.Generator, cfg: HouseConfig, main: Rect, ds: float, hall: Rect,
                 wings: list[list[RoomPlan]]) -> OpenFloor | None:
    """Landing corridor with rooms either side, maybe a loft behind a low wall and a balcony."""
    wc = _u(rng, 1.2, 1.45)
    south, north = Rect(0.0, 0.0, main.x1, ds), Rect(0.0, _q(ds + wc), main.x1, main.y1)
    if north.h < 3.0:
        return None
    corridor = Rect(0.0, ds, main.x1, _q(ds + wc))
    counts: dict[str, int] = {}
    rooms = [RoomPlan("landing", [hall, corridor])]
    rooms += _row(rng, south, 0.0, hall.x0, BAND_POOLS["upper_s"], counts)
    rooms += _row(rng, south, hall.x1, main.x1, BAND_POOLS["upper_s"], counts)
    rooms += _row(rng, north, 0.0, main.x1, BAND_POOLS["upper_n"], counts)
    _ensure(rooms, "bathroom", ("closet", "laundry room", "office"))
    wing_x = [(w[0].cells[0].x0, w[0].cells[0].x1) for w in wings]
    balcony = _balcony(rng, rooms, north, wing_x) if rng.random() < 0.65 else None
    floor = _floor(1, rooms, [balcony] if balcony is not None else [])
    fp = floor.plan
    shared = _shared(fp)
    loft = next((i for i, r in enumerate(fp.rooms) if r.type in ("game room", "library")), None)
    for i in range(1, floor.indoor_count):
        if i == loft and rng.random() < 0.6:
            seg = max(shared.get((0, i), []), key=lambda s: s.length, default=None)
            if seg is not None and seg.length >= 3.2:
                _entry_join(rng, floor, cfg, seg)
                continue
        if not _door_to(rng, cfg, fp, shared, i, {0}, avoid=hall):
            return None
    if balcony is not None and not _glass_doors(rng, cfg, fp, set(range(floor.indoor_count)), "balcony"):
        return None
    return floor


def _ensure(rooms: list[RoomPlan], need: str, donors: tuple[str, ...]) -> None:
    """Turn a donor-type room into `need` when the floor has none."""
    if any(r.type == need for r in rooms):
        return
    for r in rooms:
        if r.type in donors:
            r.type = need
            return


def _balcony(rng: np.random.Generator, rooms: list[RoomPlan], north: Rect, wing_x: list[tuple[float, float]]
             ) -> RoomPlan | None:
    """A balcony out of a north bedroom's outside wall, clear of the wings' roofs."""
    cands = [r.cells[0] for r in rooms if r.type in ("bedroom", "library", "game room") and r.cells[0].y1 == north.y1]
    for c in [cands[i] for i in rng.permutation(len(cands))]:
        lo, hi = c.x0 + 0.3, c.x1 - 0.3
        for a, b in wing_x:
            if a < hi and lo < b:
                lo, hi = (max(lo, b), hi) if a <= lo else (lo, min(hi, a))
        if hi - lo >= 2.4:
            w = min(hi - lo, _u(rng, 2.4, 4.0))
            x0 = _q(float(rng.uniform(lo, max(lo, hi - w))))
            return RoomPlan("balcony", [Rect(x0, north.y1, _q(x0 + w), _q(north.y1 + _u(rng, 1.4, 1.9)))])
    return None


def _plan_ok(plan: OpenHousePlan, cfg: HouseConfig) -> bool:
    types = [r.type for f in plan.floors for r in f.plan.rooms]
    if types.count("bedroom") < 2 or "bathroom" not in types or types.count("kitchen") != 1:
        return False
    if len(plan.floors) == 2 and [r.type for r in plan.floors[1].plan.rooms].count("bedroom") < 2:
        return False  # the bedrooms are upstairs
    for f in plan.floors:
        n = f.indoor_count
        area = sum(r.area for i, r in enumerate(f.plan.rooms) if not f.outdoor(i))
        if not (cfg.rooms_min <= n <= cfg.rooms_max and cfg.area_min <= area <= cfg.area_max):
            return False
        ftypes = [r.type for r in f.plan.rooms]
        if "bedroom" in ftypes and "bathroom" not in ftypes:
            return False
        for r in f.plan.rooms:
            if min(min(c.w, c.h) for c in r.cells) < MIN_SIDE.get(r.type, 1.0) and r.type not in ("landing", "entryway"):
                return False
    return True
