"""Room programmes of the open style: what each room type holds, and the clutter of a lived-in home.

Plan frame, metres. The spine style's programmes furnish the room types both styles
share; the open style adds its own types (gym, game room, library, pantry,
entryway, patio, balcony) and, in every room, rugs, lamps, plants, bins, clocks and
small things on counters, tables and dressers. Everything goes through the
Furnisher, so doors, joins and paths stay clear; rugs lie flat under furniture.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np

from hsgm.scenes.house import pieces as pc
from hsgm.scenes.house import programmes as spine
from hsgm.scenes.house.furniture import Furnisher
from hsgm.scenes.house.parts import Canvas, Rect
from hsgm.scenes.house.pieces import Kit, LocalFrame
from hsgm.scenes.house_open import pieces as op
from hsgm.scenes.house_open.dressing import dress_surfaces, plan_point
from hsgm.scenes.house_open.spaces import OpenSpace


def _free_area(f: Furnisher, clear_of_furniture: bool = False, smallest: float = 1.0) -> Rect | None:
    """The largest part of the interior outside every keep-out (and every piece, if asked)."""
    free = [f.space.interior]
    blocks = f.space.keepouts + ([r for r, _ in f.space.placed] if clear_of_furniture else [])
    for k in blocks:
        free = [p for q in free for p in q.minus(k)]
    free = [r for r in free if min(r.w, r.h) >= smallest]
    return max(free, key=lambda r: r.area) if free else None


def _rug(f: Furnisher, share: float = 0.6, name: str = "rug") -> None:
    """A rug in the middle of the open floor (furniture may stand on it)."""
    r = _free_area(f)
    if r is None or not f.maybe(0.85):
        return
    w, h = max(0.8, r.w * share), max(0.6, r.h * share)
    cx, cy = r.center
    op.rug(f.kit(LocalFrame(0.0, 0.0, 0)), cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2, name)


def _mat(f: Furnisher, w: float, h: float, name: str) -> None:
    """A mat of w x h (m) on floor no piece stands on."""
    r = _free_area(f, clear_of_furniture=True, smallest=min(w, h))
    if r is not None and r.w >= w and r.h >= h:
        cx, cy = r.center
        op.rug(f.kit(LocalFrame(0.0, 0.0, 0)), cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2, name)


def _rug_under(f: Furnisher, first: int, piece: str, margin: float) -> bool:
    """A rug under the last `piece` (a fine-grained name) made since instance `first`, `margin` beyond it."""
    ids = [i for i in range(first, len(f.canvas.builder.instances)) if f.canvas.builder.instances[i].name == piece]
    if not ids:
        return False
    r = _plan_bounds(f, ids[-1])
    g = f.space.interior
    lo_x, lo_y = max(g.x0 + 0.05, r.x0 - margin), max(g.y0 + 0.05, r.y0 - margin)
    hi_x, hi_y = min(g.x1 - 0.05, r.x1 + margin), min(g.y1 - 0.05, r.y1 + margin)
    if hi_x - lo_x < 0.6 or hi_y - lo_y < 0.6:
        return False
    op.rug(f.kit(LocalFrame(0.0, 0.0, 0)), lo_x, lo_y, hi_x, hi_y, "rug")
    return True


def _island(f: Furnisher) -> None:
    """A kitchen island (a counter run standing free) with bar stools along its far side."""
    iw = float(f.rng.uniform(1.3, 1.9))
    frame = f.free_standing(iw, 1.35, 0.92, 0.75, tries=0)
    if frame is None:
        return
    k = f.kit(frame)
    iid = pc.counter_run(k, iw, with_sink=False, with_hob=False)
    f.canvas.builder.instances[iid] = replace(f.canvas.builder.instances[iid], name="kitchen island")
    n = max(1, int(iw // 0.55))
    for i in range(n):
        pc.stool(k, iw * (i + 0.5) / n, 1.05)


def _made(f: Furnisher, first: int, name: str) -> bool:
    """True when a piece named `name` was made since instance `first`."""
    return any(f.canvas.builder.instances[i].name == name for i in range(first, len(f.canvas.builder.instances)))


def _plan_bounds(f: Furnisher, iid: int) -> Rect:
    """Plan-frame footprint of an instance's parts."""
    pts = [plan_point(f.canvas.transform, x, y) for p in f.canvas.parts if p.instance == iid
           for x, y in ((p.lo[0], p.lo[1]), (p.hi[0], p.hi[1]))]
    xs, ys = [p[0] for p in pts], [p[1] for p in pts]
    return Rect(min(xs), min(ys), max(xs), max(ys))


def _corner(f: Furnisher, size: float, top: float) -> LocalFrame | None:
    return f.on_wall(size, size, top, front=0.0, corner=True)


def _plants(f: Furnisher, n: int, lo: float = 0.35, hi: float = 0.6) -> None:
    for _ in range(n):
        size = float(f.rng.uniform(lo, hi))
        frame = _corner(f, size + 0.05, 0.5 + 1.6 * size) or f.on_wall(size + 0.05, size + 0.05, 0.5 + 1.6 * size, front=0.0)
        if frame is not None:
            op.potted_plant(f.kit(frame), (size + 0.05) / 2, (size + 0.05) / 2, size)


def _lamp(f: Furnisher) -> None:
    frame = _corner(f, 0.42, 1.7)
    if frame is not None:
        op.round_floor_lamp(f.kit(frame), 0.21, 0.21)


def _bin(f: Furnisher) -> None:
    frame = f.on_wall(0.34, 0.34, 0.45, front=0.0, corner=True)
    if frame is not None:
        op.trash_can(f.kit(frame), 0.17, 0.17)


def _clock(f: Furnisher) -> None:
    frame = f.on_wall_mount(0.36, 1.75, 2.1, depth=0.06)
    if frame is not None:
        op.clock(f.kit(frame), 0.18, 1.93)


def _side_table(f: Furnisher) -> None:
    frame = f.on_wall(0.5, 0.5, 0.98, front=0.3)
    if frame is not None:
        k = f.kit(frame)
        op.round_table(k, 0.25, 0.25, 0.24, 0.55, "side table")
        op.table_lamp(f.kit_at(frame, 0.55), 0.25, 0.25)


def _armchair(f: Furnisher) -> None:
    frame = f.on_wall(0.85, 0.85, 0.85)
    if frame is not None:
        pc.sofa(f.kit(frame), 0.85, 0.85, category="chair", name="armchair")


def living_room(f: Furnisher, needs: set[str]) -> None:
    first = len(f.canvas.builder.instances)
    spine.living_room(f, needs)
    if f.maybe(0.85):
        _rug_under(f, first, "coffee table", 0.6)
    if f.maybe(0.4):  # an upright piano and its bench
        frame = f.on_wall(1.5, 1.15, 1.25, front=0.4, tries=0)
        if frame is not None:
            op.piano(f.kit(frame), 1.5)
    if f.maybe(0.6):  # a loveseat beside the sofa's group
        frame = f.on_wall(1.5, 0.85, 0.85)
        if frame is not None:
            pc.sofa(f.kit(frame), 1.5, 0.85, name="sofa")
    if f.maybe(0.7):
        _side_table(f)
    if f.maybe(0.4):
        frame = f.free_standing(0.5, 0.5, 0.42, 0.4)
        if frame is not None:
            op.ottoman(f.kit(frame), 0.25, 0.25)
    if f.maybe(0.6):
        _armchair(f)
    _lamp(f)
    _plants(f, int(f.rng.integers(1, 3)))
    if f.maybe(0.6):
        _clock(f)
    if f.space.interior.area > 22.0 and f.maybe(0.25):  # a gym corner
        frame = f.on_wall(0.55, 1.1, 1.1, front=0.4, corner=True)
        if frame is not None:
            op.exercise_bike(f.kit(frame))


def _dining_set(f: Furnisher) -> bool:
    """The largest dining set that fits, tables 1.8 down to 0.9 m, 0.6 down to 0.4 m clear round it
    (a zone's open sides give room beyond its polygon; the free-floor check needs > MARGIN)."""
    for margin in (0.6, 0.5, 0.4):
        for w in (1.8, 1.6, 1.4, 1.2):
            if spine._dining_set(f, w, 0.95, margin):
                return True
    return spine._dining_set(f, 0.9, 0.9, margin=0.4)


def dining_room(f: Furnisher) -> None:
    first = len(f.canvas.builder.instances)
    _dining_set(f)
    if f.maybe(0.8):
        _rug_under(f, first, "dining table", 0.75)
    if f.maybe(0.7):
        w = float(f.rng.uniform(1.2, 1.6))
        frame = f.on_wall(w, 0.45, 0.85)
        if frame is not None:
            pc.cabinet(f.kit(frame), w, 0.45, 0.85, doors=3, name="sideboard")
    if f.maybe(0.3):
        frame = f.on_wall(0.6, 0.3, 1.0)
        if frame is not None:
            op.wine_rack(f.kit(frame))
    spine._pictures(f, int(f.rng.integers(1, 3)))
    _plants(f, 1)
    if f.maybe(0.5):
        _clock(f)


def kitchen(f: Furnisher, needs: set[str]) -> None:
    first = len(f.canvas.builder.instances)
    spine.kitchen(f, needs)
    if not _made(f, first, "refrigerator"):  # the random tries missed: search every wall
        frame = f.on_wall(0.7, 0.7, 1.85, front=0.6, tries=0)
        if frame is not None:
            pc.fridge(f.kit(frame))
        else:
            needs.add("fridge")  # the pantry takes it
    if min(f.space.interior.w, f.space.interior.h) >= 3.0 and f.maybe(0.75):
        _island(f)
    _bin(f)
    if f.maybe(0.4):
        _plants(f, 1, 0.3, 0.4)
    if f.maybe(0.4):
        _clock(f)


def bedroom(f: Furnisher) -> None:
    first = len(f.canvas.builder.instances)
    spine.bedroom(f)
    if f.maybe(0.7):
        _rug_under(f, first, "bed", 0.5)
    if f.maybe(0.5):
        frame = f.on_wall(0.48, 0.48, 0.52, front=0.0, corner=True)
        if frame is not None:
            op.laundry_basket(f.kit(frame), 0.24, 0.24)
    if f.maybe(0.5):
        _armchair(f)
    if f.maybe(0.35):
        w = float(f.rng.uniform(0.8, 1.1))
        frame = f.on_wall(w, 0.32, 1.9)
        if frame is not None:
            pc.shelving(f.kit(frame), w, 0.32, 1.9, name="bookshelf")
    _plants(f, int(f.rng.integers(1, 3)))
    if f.maybe(0.5):
        _bin(f)
    if f.maybe(0.4):
        _clock(f)


def bathroom(f: Furnisher) -> None:
    spine.bathroom(f)
    _bin(f)
    if f.maybe(0.6):
        _plants(f, 1, 0.3, 0.4)
    if f.maybe(0.7):
        _mat(f, 0.8, 0.55, "rug")


def office(f: Furnisher) -> None:
    _rug(f, 0.5)
    spine.office(f)
    _bin(f)
    if f.maybe(0.5):
        _armchair(f)
    _lamp(f)
    if f.maybe(0.5):
        frame = f.on_wall_mount(1.2, 1.0, 1.9, depth=0.03)
        if frame is not None:
            _whiteboard(f.kit(frame))


def _whiteboard(k: Kit) -> None:
    iid = k.new("board_panel", ("white",), "plain", "whiteboard")
    k.box(iid, (0.0, 0.0, 1.0), (1.2, 0.03, 1.9), "silver", "mount")
    k.box(iid, (0.03, 0.03, 1.03), (1.17, 0.035, 1.87), "white", "mount")


def library(f: Furnisher) -> None:
    _rug(f, 0.6)
    for _ in range(int(f.rng.integers(2, 5))):
        w = float(f.rng.uniform(0.9, 1.3))
        frame = f.on_wall(w, 0.35, 2.1)
        if frame is not None:
            pc.shelving(f.kit(frame), w, 0.35, 2.1, shelves=5, name="bookshelf")
    for _ in range(int(f.rng.integers(1, 3))):
        _armchair(f)
    _side_table(f)
    _lamp(f)
    if f.maybe(0.5):
        spine._desk(f)
    _plants(f, 1)
    if f.maybe(0.5):
        _clock(f)
    spine._pictures(f, int(f.rng.integers(0, 2)))


def gym(f: Furnisher) -> None:
    frame = f.on_wall(0.85, 1.9, 1.4, front=0.5, tries=0)
    if frame is not None:
        op.treadmill(f.kit(frame))
    frame = f.on_wall(0.55, 1.1, 1.1, front=0.4)
    if frame is not None:
        op.exercise_bike(f.kit(frame))
    w = float(f.rng.uniform(1.0, 1.4))
    frame = f.on_wall(w, 0.5, 0.85, tries=0)
    if frame is not None:
        op.dumbbell_rack(f.kit(frame), w)
    frame = f.free_standing(0.5, 1.2, 0.46, 0.5)  # the bench's feet stick out 0.1 m each side
    if frame is not None:
        op.weight_bench(f.kit(LocalFrame(*frame.point(0.1, 0.0), frame.quarter)))
    r = _free_area(f, clear_of_furniture=True, smallest=0.7)
    if r is not None and r.w >= 0.7 and r.h >= 1.9:
        op.yoga_mat(f.kit(LocalFrame(0.0, 0.0, 0)), r.center[0] - 0.31, r.center[1] - 0.9)
    if f.maybe(0.8):
        frame = f.on_wall_mount(1.2, 0.4, 2.0, depth=0.03)
        if frame is not None:
            pc.mirror(f.kit(frame), 0.0, 1.2, 0.4, 1.6)
    _plants(f, 1)
    _clock(f)
    if f.maybe(0.5):
        frame = f.on_wall(0.6, 0.35, 0.9)
        if frame is not None:
            pc.shelving(f.kit(frame), 0.6, 0.35, 0.9, shelves=2, name="towel rack", books=False)


def game_room(f: Furnisher) -> None:
    ok = False
    if f.maybe(0.8):
        frame = f.free_standing(2.3, 1.3, 0.85, 0.85, tries=0)
        if frame is not None:
            op.pool_table(f.kit(frame))
            ok = True
    if not ok:
        frame = f.free_standing(2.74, 1.52, 0.91, 0.7, tries=0) or f.free_standing(1.0, 1.0, 0.9, 0.6)
        if frame is not None:
            if f.space.placed[-1][0].area > 2.0:
                op.ping_pong_table(f.kit(frame))
            else:
                op.round_table(f.kit(frame), 0.5, 0.5, 0.45, 0.74, "card table")
    if f.maybe(0.6):
        w = float(f.rng.uniform(1.4, 2.0))
        frame = f.on_wall(w, 1.1, 1.3)
        if frame is not None:
            k = f.kit(frame)
            op.bar_counter(k, w)
            n = max(1, int(w // 0.55))
            for i in range(n):
                pc.stool(k, w * (i + 0.5) / n, 0.88, 0.75)
    for _ in range(int(f.rng.integers(1, 3))):
        _armchair(f)
    if f.maybe(0.8):
        frame = f.on_wall_mount(0.5, 1.3, 1.8, depth=0.05)
        if frame is not None:
            op.dartboard(f.kit(frame), 0.25, 1.55)
    if f.maybe(0.5):
        frame = f.on_wall(1.2, 0.42, 1.45)
        if frame is not None:
            pc.tv_stand(f.kit(frame), 1.2)
    _lamp(f)
    _plants(f, 1)
    _clock(f)
    spine._pictures(f, int(f.rng.integers(1, 3)))


def pantry(f: Furnisher, needs: set[str]) -> None:
    if "fridge" in needs:
        frame = f.on_wall(0.7, 0.7, 1.85, front=0.6, tries=0)
        if frame is not None:
            pc.fridge(f.kit(frame))
            needs.discard("fridge")
    for side in sorted(f.space.walls, key=lambda s: -f.space.side_length(s)):
        w = min(f.space.side_length(side) - 0.05, 2.0)
        if w >= 0.6:
            frame = f.on_wall(w, 0.4, 2.0, front=0.5, sides=(side,), tries=0)
            if frame is not None:
                op.pantry_shelves(f.kit(frame), w)
    if f.maybe(0.5):
        _bin(f)


def laundry_room(f: Furnisher) -> None:
    spine.laundry_room(f)
    frame = f.on_wall(0.48, 0.48, 0.52, front=0.0, corner=True)
    if frame is not None:
        op.laundry_basket(f.kit(frame), 0.24, 0.24)
    if f.maybe(0.5):
        frame = f.on_wall(1.2, 0.45, 0.9)
        if frame is not None:
            op.ironing_board(f.kit(frame), 1.2)
    _bin(f)


def entryway(f: Furnisher) -> None:
    w = float(f.rng.uniform(0.7, 1.0))
    frame = f.on_wall(w, 0.32, 0.5, front=0.5)
    if frame is not None:
        op.shoe_rack(f.kit(frame), w)
    if f.maybe(0.7):
        frame = f.on_wall(1.0, 0.4, 0.5, front=0.5)
        if frame is not None:
            op.bench(f.kit(frame), 1.0)
    frame = _corner(f, 0.5, 1.8) or f.on_wall(0.5, 0.5, 1.8, front=0.3)
    if frame is not None:
        op.coat_rack(f.kit(frame))
    if f.maybe(0.7):
        frame = f.on_wall(0.9, 0.32, 1.1, front=0.5)
        if frame is not None:
            pc.table(f.kit(frame), 0.0, 0.0, 0.9, 0.32, 0.8, name="console table")
    if f.maybe(0.6):
        frame = f.on_wall_mount(0.6, 1.1, 1.9)
        if frame is not None:
            pc.mirror(f.kit(frame), 0.0, 0.6, 1.1, 0.8)
    _plants(f, 1, 0.3, 0.45)
    spine._pictures(f, int(f.rng.integers(0, 2)))
    _mat(f, 0.9, 0.6, "doormat")


def landing(f: Furnisher) -> None:
    spine.hallway(f)
    if f.maybe(0.4):
        w = float(f.rng.uniform(0.8, 1.2))
        frame = f.on_wall(w, 0.32, 1.9, front=0.6)
        if frame is not None:
            pc.shelving(f.kit(frame), w, 0.32, 1.9, name="bookshelf")
    _plants(f, int(f.rng.integers(1, 3)), 0.3, 0.45)
    if f.maybe(0.5):
        _clock(f)
    r = _free_area(f, clear_of_furniture=True, smallest=0.7)
    if r is not None and f.maybe(0.6):
        cx, cy = r.center
        w, h = (min(2.4, r.w * 0.7), 0.7) if r.w > r.h else (0.7, min(2.4, r.h * 0.7))
        op.rug(f.kit(LocalFrame(0.0, 0.0, 0)), cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2, "rug")


def patio(f: Furnisher) -> None:
    frame = f.free_standing(2.1, 2.1, 0.92, 0.45, tries=0)
    if frame is not None:
        op.patio_set(f.kit(frame), 0.5)
    elif (frame := f.free_standing(1.9, 1.9, 0.92, 0.4, tries=0)) is not None:
        op.patio_set(f.kit(frame), 0.4)
    else:
        _bistro(f, ("E", "N", "W", "S"))
    for _ in range(int(f.rng.integers(1, 3))):
        frame = f.on_wall(0.7, 1.8, 0.85, front=0.3)
        if frame is not None:
            op.lounge_chair(f.kit(frame))
    if f.maybe(0.6):
        frame = f.on_wall(0.7, 0.5, 1.0, front=0.5)
        if frame is not None:
            op.grill(f.kit(frame))
    _plants(f, int(f.rng.integers(1, 3)), 0.45, 0.7)


def _bistro(f: Furnisher, sides: tuple[str, ...]) -> None:
    """A bistro set along an edge: a small round table between two chairs."""
    frame = f.on_wall(1.5, 0.6, 0.92, front=0.4, sides=sides, tries=0)
    if frame is not None:
        k = f.kit(frame)
        op.round_table(k, 0.75, 0.3, 0.28, 0.72, "patio table")
        pc.chair(k, 0.25, 0.3, "-u", colors=("white", "black", "gray"), name="patio chair")
        pc.chair(k, 1.25, 0.3, "+u", colors=("white", "black", "gray"), name="patio chair")


def balcony(f: Furnisher) -> None:
    _bistro(f, ("N", "E", "W"))
    w = min(1.2, f.space.interior.w - 0.4)
    frame = f.on_wall(w, 0.35, 0.9, front=0.3) if w >= 0.6 else None
    if frame is not None:
        op.planter(f.kit(frame), w, 0.35)
    _plants(f, 1, 0.35, 0.5)


def closet(f: Furnisher) -> None:
    spine.closet(f)
    if f.maybe(0.5):
        _mat(f, 0.7, 0.5, "rug")


def _ceiling_light(f: Furnisher, room_type: str) -> None:
    """A light at the centre of the largest free area: a pendant over dining and kitchen zones
    where nothing (a tall piece, a wall cabinet) stands under it, else flush on the ceiling."""
    r = _free_area(f) or f.space.interior
    cx, cy = r.center
    spot = Rect(cx - 0.2, cy - 0.2, cx + 0.2, cy + 0.2)
    clear = not any(spot.overlaps(q) and top > 1.7 for q, top in f.space.placed) and not any(
        spot.overlaps(q) and z1 > 1.7 for q, _, z1 in f.space.mounts)
    pc.ceiling_light(f.kit(LocalFrame(0.0, 0.0, 0)), cx, cy, f.space.ceiling,
                     room_type in ("dining room", "kitchen") and clear)


PROGRAMMES: dict[str, Callable[[Furnisher], None]] = {
    "bedroom": bedroom, "dining room": dining_room, "bathroom": bathroom, "office": office,
    "laundry room": laundry_room, "closet": closet, "landing": landing, "hallway": landing,
    "gym": gym, "game room": game_room, "library": library, "entryway": entryway,
    "patio": patio, "balcony": balcony,
}
OUTDOOR = ("patio", "balcony")


def furnish_open(canvas: Canvas, rng: np.random.Generator, s: OpenSpace, room_id: int, z0: float,
                 density: float, needs: set[str]) -> None:
    """Furnish one cell by its room type's programme, then dress the surfaces in it.

    `needs` holds what the storey still lacks ("dining": a table to eat at; "fridge": one
    the kitchen had no wall for, which the pantry takes).
    """
    if density <= 0.0:
        return
    f = Furnisher(canvas, rng, s.space, z0, room_id, density)
    first = len(canvas.builder.instances)
    if s.type == "kitchen":
        kitchen(f, needs)
    elif s.type == "living room":
        living_room(f, needs)
    elif s.type == "pantry":
        pantry(f, needs)
    else:
        PROGRAMMES[s.type](f)
    if s.type not in OUTDOOR:
        spine.windows(f, s.type)
        _ceiling_light(f, s.type)
    dress_surfaces(f, first)
