"""Floor plans: a hallway spine with rows of rooms, a public wing, doors and a stair hall.

Plan frame (see `parts`): x runs along the hallway, y across it, metres. Rooms tile
each storey's footprint as cells whose shared edges are wall centre lines.

Layout: a *private wing* x in [0, Lp] holds a corridor y in [dB, dB + wc] with a
row of rooms either side (band B below, band A above; band B may be absent), and
a *public wing* x in [Lp, Lp + Lq] at the corridor's end (living, dining, kitchen
on the ground floor, a bedroom suite upstairs). Two-storey houses reserve a stair
hall in band A, part of the hallway on both storeys.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from hsgm.errors import SceneError
from hsgm.scenes.house.config import HouseConfig
from hsgm.scenes.house.parts import EPS, Rect

# Sensible floor areas per room type (m2, wall centre lines) and smallest side (m).
ROOM_AREA: dict[str, tuple[float, float]] = {
    "bedroom": (7.5, 28.0), "bathroom": (3.0, 12.0), "kitchen": (6.0, 25.0),
    "living room": (12.0, 50.0), "dining room": (7.0, 30.0), "hallway": (2.5, 70.0),
    "landing": (2.5, 70.0), "office": (5.5, 20.0), "laundry room": (3.0, 11.0), "closet": (1.5, 9.0),
}
MIN_SIDE: dict[str, float] = {
    "bedroom": 2.8, "bathroom": 1.5, "kitchen": 2.2, "living room": 3.0, "dining room": 3.1,
    "hallway": 1.1, "landing": 1.1, "office": 2.2, "laundry room": 1.5, "closet": 1.1,
}
# Width along the corridor of rooms in the rows (m).
ROW_WIDTH: dict[str, tuple[float, float]] = {
    "bedroom": (2.9, 4.2), "bathroom": (1.8, 2.6), "office": (2.4, 3.4),
    "laundry room": (1.8, 2.4), "closet": (1.3, 1.9),
}
ROW_POOLS: dict[str, dict[str, float]] = {
    "single": {"bedroom": 4.0, "bathroom": 2.0, "office": 1.0, "closet": 1.0, "laundry room": 1.0},
    "ground": {"bathroom": 1.5, "office": 2.0, "laundry room": 1.5, "closet": 1.2, "bedroom": 1.5},
    "upper": {"bedroom": 4.0, "bathroom": 2.0, "closet": 1.0, "office": 1.0, "laundry room": 0.5},
}
# Which neighbour a room without a hallway wall prefers to open into.
DOOR_PREFERENCE: dict[str, tuple[str, ...]] = {
    "bathroom": ("bedroom", "landing", "hallway"), "closet": ("bedroom", "office"),
    "kitchen": ("dining room", "living room"), "dining room": ("living room", "kitchen"),
}
STAIR_APPROACH = 0.9  # clear floor before the first step (m)
STAIR_LANDING = 1.0  # clear floor after the last step (m)


@dataclass
class RoomPlan:
    """A room: type and the cells (plan-frame rectangles on wall centre lines) it covers."""

    type: str
    cells: list[Rect]

    @property
    def area(self) -> float:
        return sum(c.area for c in self.cells)


@dataclass(frozen=True)
class Segment:
    """A straight piece of wall centre line between two rooms (-1 = outside).

    The wall runs along `axis` at coordinate `line` over [a, b]; `low` is the room on
    the side of smaller coordinates, `high` the other.
    """

    axis: str
    line: float
    a: float
    b: float
    low: int
    high: int

    @property
    def length(self) -> float:
        return self.b - self.a


@dataclass(frozen=True)
class Opening:
    """A clear opening [lo, hi] along a wall segment; kind "door" (framed) or "open".

    Height and sill are above the floor (m): the wall is cut from `sill` to `height`,
    so a low wall is an opening with a sill (the open style's half-height walls).
    """

    segment: Segment
    lo: float
    hi: float
    height: float
    kind: str
    sill: float = 0.0

    @property
    def width(self) -> float:
        return self.hi - self.lo

    @property
    def center(self) -> tuple[float, float]:
        m = 0.5 * (self.lo + self.hi)
        return (m, self.segment.line) if self.segment.axis == "x" else (self.segment.line, m)


@dataclass
class FloorPlan:
    """One storey: rooms, the wall segments between them and the openings in those walls."""

    index: int
    rooms: list[RoomPlan]
    segments: list[Segment] = field(default_factory=list)
    openings: list[Opening] = field(default_factory=list)

    @property
    def area(self) -> float:
        return sum(r.area for r in self.rooms)


@dataclass(frozen=True)
class StairPlan:
    """A straight flight in the stair hall, ascending along plan x by `direction` (+1 or -1)."""

    hall: Rect  # the stair hall cell
    flight: Rect  # footprint of the steps
    direction: int
    risers: int
    rise: float
    run: float
    lower_floor: int


@dataclass
class HousePlan:
    floors: list[FloorPlan]
    stairs: StairPlan | None


def plan_house(rng: np.random.Generator, cfg: HouseConfig, n_floors: int) -> HousePlan:
    """Sample floor plans until one meets every rule of `cfg` (deterministic given rng)."""
    if n_floors not in (1, 2):
        raise SceneError(f"generate_house: floors must be 1 or 2, got {n_floors}")
    for _ in range(cfg.max_attempts):
        plan = _try_plan(rng, cfg, n_floors)
        if plan is not None and _plan_ok(plan, cfg):
            return plan
    raise SceneError(
        f"generate_house: no floor plan met the HouseConfig limits in {cfg.max_attempts} tries; "
        "widen rooms_min/rooms_max or area_min/area_max"
    )


def _q(x: float) -> float:
    """Snap to the 1 cm plan grid so shared edges compare exactly."""
    return round(x, 2)


def _u(rng: np.random.Generator, lo_hi: tuple[float, float]) -> float:
    return _q(float(rng.uniform(*lo_hi)))


def _try_plan(rng: np.random.Generator, cfg: HouseConfig, n_floors: int) -> HousePlan | None:
    wc, dA = _u(rng, cfg.corridor_width), _u(rng, cfg.band_depth)
    dB = 0.0 if rng.random() < 0.2 else _u(rng, cfg.band_depth)
    Dp = _q(dB + wc + dA)
    Lq = _u(rng, (4.8, 8.0))
    if n_floors == 1:
        Dq = _u(rng, (max(5.8, Dp - 2.5), Dp + 2.5))
        yq0 = _public_offset(rng, dB, wc, Dp, Dq)
    else:  # the landing runs on into the wing, so its rows must stay room-deep
        extra = 0.0 if rng.random() < 0.5 else _u(rng, (0.5, 1.2))
        Dq = _q(Dp + extra)
        yq0 = 0.0 if dB == 0.0 or rng.random() < 0.5 else -extra
    target = float(rng.uniform(cfg.area_min * 1.05, min(cfg.area_max * 0.85, cfg.area_min * 2.6)))
    stair_len = _stair_hall_length(cfg) if n_floors == 2 else 0.0
    length = (target - Lq * Dq) / Dp
    split = n_floors == 1 and length > 9.0 and rng.random() < 0.4  # bedroom wings both sides
    Lp2 = _q(length * float(rng.uniform(0.35, 0.5))) if split else 0.0
    Lp = _q(float(np.clip(length - Lp2, max(4.5, stair_len + 1.3), 14.0)))
    rows = {"A": Rect(0.0, _q(dB + wc), Lp, Dp), "B": Rect(0.0, 0.0, Lp, dB)}
    corridor = Rect(0.0, dB, Lp, _q(dB + wc))
    public = Rect(Lp, yq0, _q(Lp + Lq), _q(yq0 + Dq))
    x2 = public.x1
    rows2 = {"A": Rect(x2, rows["A"].y0, _q(x2 + Lp2), Dp), "B": Rect(x2, 0.0, _q(x2 + Lp2), dB)}
    corridor2 = Rect(x2, dB, _q(x2 + Lp2), corridor.y1)
    hall = _stair_hall(rng, rows["A"], stair_len) if n_floors == 2 else None
    floors: list[FloorPlan] = []
    for f in range(n_floors):
        kind = "single" if n_floors == 1 else ("ground" if f == 0 else "upper")
        hall_type = "landing" if f > 0 else "hallway"
        hall_cells = [corridor] + ([hall] if hall is not None else [])
        rooms = [RoomPlan(hall_type, hall_cells)]
        counts: dict[str, int] = {}
        rooms += _row_rooms(rng, rows, hall, kind, counts)
        opens: list[tuple[int, int]] = []
        if kind == "upper":
            if not (Lp * Dp >= cfg.area_min and rng.random() < 0.3):  # else the wing has a flat roof
                upper = _upper_wing(rng, public, corridor, counts)
                if upper is None:
                    return None
                rooms[0].cells += upper[0]
                rooms += upper[1]
        else:
            wing, opens = _public_wing(rng, public, corridor, len(rooms))
            rooms += wing
        if split:
            rooms += [RoomPlan("hallway", [corridor2]), *_row_rooms(rng, rows2, None, kind, counts)]
        if kind != "ground":
            _ensure_types(rooms, ("bathroom", "bedroom"))
        fp = FloorPlan(f, rooms)
        fp.segments = wall_segments(rooms)
        if not _add_openings(rng, cfg, fp, opens):
            return None
        floors.append(fp)
    stairs = _stairs(cfg, hall, rows["A"], rng) if hall is not None else None
    return HousePlan(floors, stairs)


def _public_offset(rng: np.random.Generator, dB: float, wc: float, Dp: float, Dq: float) -> float:
    lo, hi = dB + wc + 0.3 - Dq, dB - 0.3  # the corridor's end lies inside the wing's west wall
    options = [y for y in (0.0, Dp - Dq) if lo <= y <= hi]
    if options and rng.random() < 0.6:
        return _q(options[int(rng.integers(len(options)))])
    return _q(float(rng.uniform(lo, hi)))


def _stair_hall_length(cfg: HouseConfig) -> float:
    risers = math.ceil(cfg.storey_height / cfg.stair_max_rise - 1e-9)
    return _q(cfg.wall_thickness + STAIR_APPROACH + (risers - 1) * cfg.stair_run + STAIR_LANDING + 0.02)


def _stair_hall(rng: np.random.Generator, row: Rect, length: float) -> Rect:
    spare = row.w - length
    pick = rng.random()
    x0 = spare if pick < 0.4 else (0.0 if pick < 0.6 else float(rng.uniform(0.0, spare)))
    x0 = _q(x0)
    if x0 < 1.3:
        x0 = 0.0
    x1 = _q(x0 + length)
    if row.x1 - x1 < 1.3:
        x1 = row.x1
    return Rect(x0, row.y0, x1, row.y1)


def _stairs(cfg: HouseConfig, hall: Rect, row: Rect, rng: np.random.Generator) -> StairPlan:
    risers = math.ceil(cfg.storey_height / cfg.stair_max_rise - 1e-9)
    rise = cfg.storey_height / risers
    length = (risers - 1) * cfg.stair_run
    half = cfg.wall_thickness / 2
    y1 = row.y1 - half
    direction = 1 if rng.random() < 0.5 else -1
    x0 = hall.x0 + half + STAIR_APPROACH if direction > 0 else hall.x1 - half - STAIR_APPROACH - length
    flight = Rect(x0, y1 - cfg.stair_width, x0 + length, y1)
    return StairPlan(hall, flight, direction, risers, rise, cfg.stair_run, 0)


def _fill_row(rng: np.random.Generator, length: float, pool: dict[str, float],
              counts: dict[str, int]) -> list[tuple[str, float]]:
    """Room types and widths that fill a row segment of `length` exactly (counts: per storey so far)."""
    picked: list[tuple[str, float]] = []
    total = 0.0
    while total < length - EPS:
        names = [n for n in pool if counts.get(n, 0) < ROW_CAPS.get(n, 99)] or ["bedroom"]
        p = np.array([pool.get(n, 1.0) for n in names])
        t = names[int(rng.choice(len(names), p=p / p.sum()))]
        w = float(rng.uniform(*ROW_WIDTH[t]))
        picked.append((t, w))
        counts[t] = counts.get(t, 0) + 1
        total += w
    keep = picked
    if len(picked) > 1:
        shorter = total - picked[-1][1]
        if abs(math.log(length / shorter)) < abs(math.log(length / total)):
            keep, total = picked[:-1], shorter
    return [(t, w * length / total) for t, w in keep]


ROW_CAPS: dict[str, int] = {"laundry room": 1, "closet": 1, "office": 1, "bathroom": 2}  # per storey


def _row_rooms(rng: np.random.Generator, rows: dict[str, Rect], hall: Rect | None, kind: str,
               counts: dict[str, int]) -> list[RoomPlan]:
    """Rooms filling the rows beside a corridor; `counts` tallies types on this storey."""
    pool = ROW_POOLS[kind]
    rooms: list[RoomPlan] = []
    for name, row in rows.items():
        if row.h < EPS:
            continue
        spans = [(row.x0, row.x1)]
        if name == "A" and hall is not None:
            spans = [(row.x0, hall.x0), (hall.x1, row.x1)]
        for s0, s1 in spans:
            if s1 - s0 < 1.2:
                continue
            x = s0
            fill = _fill_row(rng, s1 - s0, pool, counts)
            for i, (t, w) in enumerate(fill):
                x1 = s1 if i == len(fill) - 1 else _q(x + w)
                rooms.append(RoomPlan(t, [Rect(x, row.y0, x1, row.y1)]))
                x = x1
    return rooms


def _split_y(rng: np.random.Generator, r: Rect, corridor: Rect, n: int) -> list[Rect] | None:
    """Split r across y into n strips; the corridor's end stays inside one strip."""
    for _ in range(20):
        cuts = np.sort(rng.uniform(r.y0 + 2.0, r.y1 - 2.0, size=n - 1)) if r.h > 4.0 * n / 2 else None
        if cuts is None:
            return None
        ys = [r.y0, *[_q(float(c)) for c in cuts], r.y1]
        if any(b - a < 2.6 for a, b in itertools.pairwise(ys)):
            continue
        if all(not (corridor.y0 - 0.3 < c < corridor.y1 + 0.3) for c in ys[1:-1]):
            return [Rect(r.x0, a, r.x1, b) for a, b in itertools.pairwise(ys)]
    return None


def _corridor_strip(strips: Sequence[Rect], corridor: Rect) -> int:
    return next(i for i, s in enumerate(strips) if s.y0 <= corridor.y0 and s.y1 >= corridor.y1)


def _public_wing(rng: np.random.Generator, wing: Rect, corridor: Rect, first_id: int
                 ) -> tuple[list[RoomPlan], list[tuple[int, int]]]:
    """Living, dining and kitchen, often open-plan; returns rooms and open-plan pairs (room ids)."""
    variant = int(rng.choice(3, p=[0.4, 0.3, 0.3]))
    if variant == 2 and wing.w >= 6.8:
        xs = _q(float(rng.uniform(wing.x0 + 3.6, wing.x1 - 3.0)))
        back = _split_y(rng, Rect(xs, wing.y0, wing.x1, wing.y1), Rect(xs, wing.y0, xs, wing.y0), 2)
        if back is not None:
            rooms = [RoomPlan("living room", [Rect(wing.x0, wing.y0, xs, wing.y1)])]
            order = ["dining room", "kitchen"] if rng.random() < 0.5 else ["kitchen", "dining room"]
            rooms += [RoomPlan(t, [c]) for t, c in zip(order, back, strict=True)]
            opens = [(first_id, first_id + 1 + order.index("dining room"))]
            if rng.random() < 0.6:
                opens.append((first_id + 1, first_id + 2))
            return rooms, opens
    n = 3 if variant == 1 else 2
    strips = _split_y(rng, wing, corridor, n) or [wing]
    k = _corridor_strip(strips, corridor)
    if len(strips) == 1:
        return [RoomPlan("living room", strips)], []
    others = ["kitchen"] if len(strips) == 2 else ["dining room", "kitchen"]
    types: list[str] = []
    it = iter(others if k == 0 else others[::-1])
    for i in range(len(strips)):
        types.append("living room" if i == k else next(it))
    rooms = [RoomPlan(t, [c]) for t, c in zip(types, strips, strict=True)]
    opens = [(first_id + i, first_id + i + 1) for i in range(len(strips) - 1) if rng.random() < 0.75]
    if len(strips) == 2 and wing.w >= 5.6 and rng.random() < 0.6:
        kit = rooms[1 - k]
        c = kit.cells[0]
        xs = _q(float(rng.uniform(c.x0 + 2.6, c.x1 - 2.6)))
        kit.cells = [Rect(c.x0, c.y0, xs, c.y1)]
        rooms.append(RoomPlan("dining room", [Rect(xs, c.y0, c.x1, c.y1)]))
        opens = [(first_id + k, first_id + 2)] + ([(first_id + 1 - k, first_id + 2)] if rng.random() < 0.6 else [])
    return rooms, opens


def _upper_wing(rng: np.random.Generator, wing: Rect, corridor: Rect, counts: dict[str, int]
                ) -> tuple[list[Rect], list[RoomPlan]] | None:
    """The landing runs on into the wing with rows of rooms either side, maybe a bedroom at its end.

    Returns the landing's extra cells and the rooms, or None when a row would be too shallow.
    """
    below, above = corridor.y0 - wing.y0, wing.y1 - corridor.y1
    if any(EPS < d < 2.4 for d in (below, above)):
        return None
    end_w = _q(float(rng.uniform(2.9, 3.8))) if rng.random() < 0.6 and wing.w > 6.0 else 0.0
    xe = _q(wing.x1 - end_w)
    cells = [Rect(wing.x0, corridor.y0, xe, corridor.y1)]
    rows = {"A": Rect(wing.x0, corridor.y1, xe, wing.y1), "B": Rect(wing.x0, wing.y0, xe, corridor.y0)}
    rooms = _row_rooms(rng, rows, None, "upper", counts)
    if end_w > 0:
        rooms.append(RoomPlan("bedroom", [Rect(xe, wing.y0, wing.x1, wing.y1)]))
    return cells, rooms


def _ensure_types(rooms: list[RoomPlan], needed: Sequence[str]) -> None:
    """Turn the best-sized row room into each needed type that is missing."""
    for t in needed:
        if any(r.type == t for r in rooms):
            continue
        lo, hi = ROW_WIDTH[t]
        cands = [r for r in rooms if r.type in ROW_WIDTH and sum(x.type == r.type for x in rooms) > 1]
        if cands:
            best = min(cands, key=lambda r: abs(r.cells[0].w - 0.5 * (lo + hi)))
            best.type = t


def wall_segments(rooms: Sequence[RoomPlan]) -> list[Segment]:
    """Every wall centre-line piece between two different rooms, or a room and outside."""
    cells = [(c, i) for i, r in enumerate(rooms) for c in r.cells]
    out: list[Segment] = []
    for axis in ("x", "y"):
        edges: dict[float, list[tuple[float, float, int, int]]] = {}
        for c, i in cells:
            if axis == "x":  # walls along x sit on y = const lines
                edges.setdefault(c.y1, []).append((c.x0, c.x1, i, 0))  # room below the line
                edges.setdefault(c.y0, []).append((c.x0, c.x1, i, 1))  # room above the line
            else:
                edges.setdefault(c.x1, []).append((c.y0, c.y1, i, 0))
                edges.setdefault(c.x0, []).append((c.y0, c.y1, i, 1))
        for line in sorted(edges):
            out += _segments_on_line(axis, line, edges[line])
    return out


def _segments_on_line(axis: str, line: float, spans: list[tuple[float, float, int, int]]) -> list[Segment]:
    cuts = sorted({p for a, b, _, _ in spans for p in (a, b)})
    pieces: list[Segment] = []
    for p, q in itertools.pairwise(cuts):
        mid = 0.5 * (p + q)
        side = [-1, -1]
        for a, b, i, s in spans:
            if a < mid < b:
                side[s] = i
        if side[0] == side[1]:
            continue
        if pieces and pieces[-1].b == p and (pieces[-1].low, pieces[-1].high) == (side[0], side[1]):
            last = pieces.pop()
            pieces.append(Segment(axis, line, last.a, q, side[0], side[1]))
        else:
            pieces.append(Segment(axis, line, p, q, side[0], side[1]))
    return pieces


def _add_openings(rng: np.random.Generator, cfg: HouseConfig, fp: FloorPlan, opens: list[tuple[int, int]]) -> bool:
    """Open-plan openings, a door from every room to the hallway or a neighbour; False if cut off."""
    shared: dict[tuple[int, int], list[Segment]] = {}
    for s in fp.segments:
        if s.low >= 0 and s.high >= 0:
            shared.setdefault((min(s.low, s.high), max(s.low, s.high)), []).append(s)
    linked: list[tuple[int, int]] = []
    for pair in opens:
        seg = max(shared.get((min(pair), max(pair)), []), key=lambda s: s.length, default=None)
        if seg is not None and seg.length >= 2.2:
            w_lo = max(1.4, 0.45 * seg.length)
            w_hi = max(w_lo, min(0.7 * seg.length, seg.length - 0.8))
            width = min(_q(float(rng.uniform(w_lo, w_hi))), seg.length - 0.8)
            lo = _q(float(rng.uniform(seg.a + 0.4, max(seg.a + 0.4, seg.b - 0.4 - width))))
            fp.openings.append(Opening(seg, lo, _q(lo + width), cfg.open_plan_height, "open"))
            linked.append(pair)
    halls = {i for i, r in enumerate(fp.rooms) if r.type in ("hallway", "landing")}
    for i in range(len(fp.rooms)):
        if i in halls:
            continue
        segs = [s for (a, b), ss in shared.items() if (a == i and b in halls) or (b == i and a in halls) for s in ss]
        seg = max(segs, key=lambda s: s.length, default=None)
        if seg is not None and _door(rng, cfg, fp, seg):
            linked.append((seg.low, seg.high))
    return _connect_rest(rng, cfg, fp, shared, linked, {min(halls)})  # a second hallway must link up too


def _connect_rest(rng: np.random.Generator, cfg: HouseConfig, fp: FloorPlan,
                  shared: dict[tuple[int, int], list[Segment]], linked: list[tuple[int, int]], halls: set[int]) -> bool:
    reached = _reach(halls, linked)
    while len(reached) < len(fp.rooms):
        progress = False
        for i in range(len(fp.rooms)):
            if i in reached:
                continue
            prefs = DOOR_PREFERENCE.get(fp.rooms[i].type, ())
            cands = [(j, s) for (a, b), ss in shared.items() for s in ss
                     for j in ((b,) if a == i else (a,) if b == i else ()) if j in reached]
            cands.sort(key=lambda js: (prefs.index(fp.rooms[js[0]].type) if fp.rooms[js[0]].type in prefs
                                       else len(prefs), -js[1].length))
            for j, s in cands:
                if _door(rng, cfg, fp, s):
                    linked.append((i, j))
                    reached = _reach(halls, linked)
                    progress = True
                    break
        if not progress:
            return False
    return True


def _reach(start: set[int], links: list[tuple[int, int]]) -> set[int]:
    seen = set(start)
    grew = True
    while grew:
        grew = False
        for a, b in links:
            if (a in seen) != (b in seen):
                seen |= {a, b}
                grew = True
    return seen


def _door(rng: np.random.Generator, cfg: HouseConfig, fp: FloorPlan, seg: Segment) -> bool:
    """Put a door (or a cased opening on a short corridor end) into `seg`; False if it can't fit."""
    half, w = cfg.wall_thickness / 2, cfg.door_width
    room_lo, room_hi = seg.a + half + 0.12, seg.b - half - 0.12
    if room_hi - room_lo < w - EPS:
        return False
    if room_hi - room_lo < w + 0.5:
        lo = 0.5 * (room_lo + room_hi) - min(room_hi - room_lo, 1.2) / 2
        hi = lo + min(room_hi - room_lo, 1.2)
    else:
        pick = rng.random()
        lo = room_lo + 0.1 if pick < 0.35 else (room_hi - 0.1 - w if pick < 0.7 else
                                                float(rng.uniform(room_lo, room_hi - w)))
        hi = lo + w
    fp.openings.append(Opening(seg, _q(lo), _q(lo) + _q(hi - lo), cfg.door_height, "door"))
    return True


def _plan_ok(plan: HousePlan, cfg: HouseConfig) -> bool:
    types = [r.type for f in plan.floors for r in f.rooms]
    if "bedroom" not in types or "bathroom" not in types or types.count("kitchen") != 1:
        return False
    for f in plan.floors:
        if not (cfg.rooms_min <= len(f.rooms) <= cfg.rooms_max and cfg.area_min <= f.area <= cfg.area_max):
            return False
        ftypes = [r.type for r in f.rooms]
        if "bedroom" in ftypes and "bathroom" not in ftypes:
            return False
        for r in f.rooms:
            lo, hi = ROOM_AREA[r.type]
            if not lo <= r.area <= hi or min(min(c.w, c.h) for c in r.cells) < MIN_SIDE[r.type]:
                return False
    return True
