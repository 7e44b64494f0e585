"""Room programmes: which furniture each room type gets, and where it goes.

Plan frame, metres. Essentials (bed, sofa, toilet, kitchen counter, dining set) are
searched exhaustively along every wall; optional pieces get a few random tries and
appear with probabilities scaled by `HouseConfig.furniture_density`. Windows go on
outside walls and a light on every ceiling.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from hsgm.scenes.house import pieces as pc
from hsgm.scenes.house.furniture import Furnisher, RoomSpace
from hsgm.scenes.house.parts import Canvas, Rect
from hsgm.scenes.house.pieces import LocalFrame


def _pictures(f: Furnisher, n: int) -> None:
    for _ in range(n):
        w = float(f.rng.uniform(0.4, 1.0))
        h = float(f.rng.uniform(0.3, 0.7))
        z = float(f.rng.uniform(1.3, 1.5))
        frame = f.on_wall_mount(w, z, z + h)
        if frame is not None:
            pc.picture(f.kit(frame), 0.0, w, z, h)


def _plant(f: Furnisher, size: float) -> None:
    frame = f.on_wall(size + 0.1, size + 0.1, 1.5, front=0.0, corner=True)
    if frame is not None:
        pc.plant(f.kit(frame), (size + 0.1) / 2, (size + 0.1) / 2, size)


def bedroom(f: Furnisher) -> None:
    r = f.space.interior
    double = min(r.w, r.h) >= 3.0
    bw, bd = (float(f.rng.choice([1.4, 1.6])), 2.1) if double else (0.95, 2.05)
    group = f.on_wall(bw + 1.0, bd, 1.05, tries=0)
    if group is not None:
        k = f.kit(group)
        pc.nightstand(k, 0.0, lamp=f.maybe(0.8))
        pc.nightstand(k, bw + 0.55, lamp=f.maybe(0.6))
        pc.bed(f.kit(LocalFrame(*group.point(0.5, 0.0), group.quarter)), bw, bd)
    else:
        fit = f.first_fit([bw, 0.95], bd, 1.05) or f.first_fit([0.95], bd, 1.05, front=0.45)
        if fit is not None:
            pc.bed(f.kit(fit[0]), fit[1], bd)
    if f.maybe(0.9):
        w = float(f.rng.uniform(1.0, 1.8))
        frame = f.on_wall(w, 0.6, 2.0)
        if frame is not None:
            pc.cabinet(f.kit(frame), w, 0.6, 2.0, doors=2 if w < 1.4 else 3, name="wardrobe")
    if f.maybe(0.6):
        w = float(f.rng.uniform(0.8, 1.2))
        frame = f.on_wall(w, 0.5, 0.9)
        if frame is not None:
            pc.chest(f.kit(frame), w)
    if f.maybe(0.3):
        _desk(f)
    if f.maybe(0.5):
        _plant(f, 0.4)
    if f.maybe(0.3):
        _floor_lamp(f)
    if f.maybe(0.4):
        frame = f.on_wall_mount(0.5, 1.1, 1.9)
        if frame is not None:
            pc.mirror(f.kit(frame), 0.0, 0.5, 1.1, 0.8)
    _pictures(f, int(f.rng.integers(1, 3)))


def _desk(f: Furnisher) -> None:
    w = float(f.rng.uniform(1.0, 1.4))
    frame = f.on_wall(w, 1.1, 0.92)
    if frame is not None:
        k = f.kit(frame)
        pc.table(k, 0.0, 0.0, w, 0.6, 0.74, name="desk")
        pc.chair(k, w / 2, 0.85, "+v", colors=("black", "gray", "white", "brown"), name="office chair")
        if f.maybe(0.7):
            pc.monitor(f.kit_at(frame, 0.74), w / 2)


def living_room(f: Furnisher, needs: set[str]) -> None:
    sw = float(f.rng.uniform(1.8, 2.4))
    fit = f.first_fit([sw, 1.6], 1.85, 0.85)
    sofa_side = None
    if fit is not None:
        k = f.kit(fit[0])
        sw = fit[1]
        pc.sofa(k, sw, 0.9)
        tw = float(f.rng.uniform(0.9, 1.2))
        pc.table(k, (sw - tw) / 2, 1.3, (sw + tw) / 2, 1.85, 0.42, name="coffee table")
    else:  # no room for a coffee table: a sofa alone
        fit = f.first_fit([sw, 1.6, 1.4], 0.9, 0.85)
        if fit is not None:
            sw = fit[1]
            pc.sofa(f.kit(fit[0]), sw, 0.9)
    if fit is not None:
        sofa_side = {0: "S", 1: "E", 2: "N", 3: "W"}[fit[0].quarter]
    opposite = {"S": "N", "N": "S", "E": "W", "W": "E"}
    tw = float(f.rng.uniform(1.2, 1.8))
    frame = f.on_wall(tw, 0.42, 1.45, sides=(opposite[sofa_side],)) if sofa_side else None
    others = tuple(x for x in f.space.walls if x != sofa_side)
    frame = frame or f.on_wall(tw, 0.42, 1.45, sides=others) or f.on_wall(tw, 0.42, 1.45)
    if frame is not None:
        pc.tv_stand(f.kit(frame), tw)
    if "dining" in needs and f.space.interior.area > 22.0 and _dining_set(f, 1.4, 0.9):
        needs.discard("dining")
    if f.maybe(0.85):
        frame = f.on_wall(0.85, 0.85, 0.85)
        if frame is not None:
            pc.sofa(f.kit(frame), 0.85, 0.85, category="chair", name="armchair")
    if f.maybe(0.7):
        w = float(f.rng.uniform(0.8, 1.2))
        frame = f.on_wall(w, 0.35, 1.8)
        if frame is not None:
            pc.shelving(f.kit(frame), w, 0.35, 1.8)
    if f.maybe(0.35):
        frame = f.on_wall(1.3, 0.55, 1.06)
        if frame is not None:
            pc.fireplace(f.kit(frame), 1.3)
    if f.maybe(0.6):
        _floor_lamp(f)
    for _ in range(int(f.rng.integers(1, 3))):
        _plant(f, float(f.rng.uniform(0.4, 0.6)))
    _pictures(f, int(f.rng.integers(1, 4)))


def _dining_set(f: Furnisher, w: float, d: float, margin: float = 0.6) -> bool:
    per_side = max(1, int(w // 0.65))
    ends = w >= 1.6
    gw, gd = w + (1.1 if ends else 0.0), d + 1.1
    frame = f.free_standing(gw, gd, 0.92, margin, tries=0)
    if frame is None:
        return False
    k = f.kit(frame)
    u0 = 0.55 if ends else 0.0
    pc.table(k, u0, 0.55, u0 + w, 0.55 + d, 0.75, name="dining table")
    for i in range(per_side):
        cu = u0 + w * (i + 0.5) / per_side
        pc.chair(k, cu, 0.27, "-v")
        pc.chair(k, cu, 0.55 + d + 0.28, "+v")
    if ends:
        pc.chair(k, 0.27, 0.55 + d / 2, "-u")
        pc.chair(k, u0 + w + 0.28, 0.55 + d / 2, "+u")
    if f.maybe(0.5):  # a small plant on the table
        pc.plant(f.kit_at(frame, 0.75), u0 + w / 2, 0.55 + d / 2, 0.25)
    return True


def _floor_lamp(f: Furnisher) -> None:
    frame = f.on_wall(0.4, 0.4, 1.7, front=0.0, corner=True)
    if frame is not None:
        pc.floor_lamp(f.kit(frame))


def dining_room(f: Furnisher) -> None:
    w = float(f.rng.uniform(1.4, 2.0))
    if not _dining_set(f, w, 0.95) and not _dining_set(f, 0.9, 0.9, margin=0.5):
        _dining_set(f, 0.8, 0.8, margin=0.4)
    if f.maybe(0.7):
        w = float(f.rng.uniform(1.2, 1.6))
        frame = f.on_wall(w, 0.45, 0.85)
        if frame is not None:
            pc.cabinet(f.kit(frame), w, 0.45, 0.85, doors=3, name="sideboard")
    if f.maybe(0.6):
        _plant(f, 0.5)
    _pictures(f, int(f.rng.integers(1, 3)))


def kitchen(f: Furnisher, needs: set[str]) -> None:
    sides = sorted(f.space.walls, key=lambda s: -f.space.side_length(s))
    for n, side in enumerate(sides[:2]):
        length = min(f.space.side_length(side) - 0.8, float(f.rng.uniform(2.0, 4.0)))
        if length < 1.2 or (n == 1 and not f.maybe(0.8)):
            continue
        frame = f.on_wall(length, 0.62, 0.92, sides=(side,), tries=0 if n == 0 else 30)
        if frame is None and n == 0:
            length = 1.4
            frame = f.on_wall(length, 0.62, 0.92, tries=0)
        if frame is not None:
            k = f.kit(frame)
            pc.counter_run(k, length, with_sink=n == 0, with_hob=True)
            f.space.mounts.append((frame.rect(0, 0, length, 0.35), 1.45, 2.15))
            pc.wall_cabinets(k, length)
    frame = f.on_wall(0.7, 0.7, 1.85, front=0.7)
    if frame is not None:
        pc.fridge(f.kit(frame))
    r = f.space.interior
    island = False
    if min(r.w, r.h) >= 3.8 and f.maybe(0.6):
        iw = float(f.rng.uniform(1.4, 2.0))
        frame = f.free_standing(iw, 1.35, 0.92, 0.7)
        if frame is not None:
            island = True
            k = f.kit(frame)
            pc.counter_run(k, iw, with_sink=False, with_hob=False)
            n = max(1, int(iw // 0.55))
            for i in range(n):
                pc.stool(k, iw * (i + 0.5) / n, 1.05)
    if "dining" in needs and (not island or r.area > 16.0) and (
            _dining_set(f, 1.2, 0.8) or _dining_set(f, 0.9, 0.9, margin=0.5)):
        needs.discard("dining")
    if r.area > 14.0 and f.maybe(0.6):
        w = float(f.rng.uniform(0.8, 1.2))
        frame = f.on_wall(w, 0.45, 0.9)
        if frame is not None:
            pc.cabinet(f.kit(frame), w, 0.45, 0.9, doors=2)
    if f.maybe(0.4):
        _plant(f, 0.35)
    _pictures(f, int(f.rng.integers(0, 2)))


def bathroom(f: Furnisher) -> None:
    frame = f.on_wall(0.4, 0.7, 0.8, front=0.5, tries=0)
    if frame is not None:
        pc.toilet(f.kit(frame))
    r = f.space.interior
    if max(r.w, r.h) >= 2.4 and f.maybe(0.7):
        w = float(f.rng.uniform(1.6, 1.7))
        frame = f.on_wall(w, 0.75, 0.55, corner=True, front=0.5, tries=0)
        if frame is not None:
            pc.bathtub(f.kit(frame), w)
    else:
        frame = f.on_wall(0.9, 0.9, 2.0, corner=True, front=0.5, tries=0)
        if frame is not None:
            pc.shower(f.kit(frame), 0.9)
    vanity = f.maybe(0.5)
    sw = 0.8 if vanity else 0.55
    frame = f.on_wall(sw, 0.5, 1.1, front=0.5)
    if frame is not None:
        k = f.kit(frame)
        if vanity:
            pc.cabinet(k, sw, 0.5, 0.8, doors=2, colors=("white", "brown", "gray"), name="bathroom vanity")
            pc.basin(k, 0.1, 0.05, 0.6, 0.4, 0.8, "sink", ("white",))
        else:
            pc.pedestal_sink(k, sw)
        foot = frame.rect(0.0, 0.0, sw, 0.1)
        f.space.mounts.append((foot, 1.2, 1.9))
        pc.mirror(k, 0.0, sw, 1.2, 0.7)
    for _ in range(int(f.rng.integers(1, 3))):
        frame = f.on_wall_mount(0.5, 0.6, 1.16)
        if frame is not None:
            pc.towel(f.kit(frame), 0.0, 0.5)
    if f.maybe(0.3):
        _plant(f, 0.3)


def office(f: Furnisher) -> None:
    _desk(f)
    for _ in range(int(f.rng.integers(1, 3))):
        w = float(f.rng.uniform(0.8, 1.2))
        frame = f.on_wall(w, 0.35, 1.9)
        if frame is not None:
            pc.shelving(f.kit(frame), w, 0.35, 1.9)
    if f.maybe(0.6):
        frame = f.on_wall(0.5, 0.6, 0.75)
        if frame is not None:
            pc.cabinet(f.kit(frame), 0.5, 0.6, 0.75, doors=1, colors=("gray", "white", "black"), name="filing cabinet")
    if f.maybe(0.6):
        _plant(f, 0.45)
    _pictures(f, int(f.rng.integers(1, 3)))


def laundry_room(f: Furnisher) -> None:
    frame = f.on_wall(1.25, 0.62, 0.85)
    if frame is not None:
        k = f.kit(frame)
        pc.washer(k, 0.0)
        pc.washer(k, 0.65, name="dryer")
        f.space.mounts.append((frame.rect(0, 0, 1.25, 0.3), 1.5, 1.53))
        pc.wall_shelf(k, 1.25, 1.5)
    if f.maybe(0.7):
        frame = f.on_wall(0.8, 0.5, 0.95)
        if frame is not None:
            k = f.kit(frame)
            pc.cabinet(k, 0.8, 0.5, 0.8, doors=2, colors=("white", "gray"), name="utility cabinet")
            pc.basin(k, 0.1, 0.05, 0.6, 0.4, 0.8, "sink", ("white", "silver"))
    if f.maybe(0.6):
        frame = f.on_wall(0.9, 0.4, 1.8)
        if frame is not None:
            pc.shelving(f.kit(frame), 0.9, 0.4, 1.8, name="shelf")


def closet(f: Furnisher) -> None:
    longest = max(f.space.walls, key=f.space.side_length)
    w = min(f.space.side_length(longest) - 0.1, 2.0)
    frame = f.on_wall(w, 0.6, 1.75, sides=(longest,), front=0.5) if w >= 0.6 else None
    if frame is not None:
        pc.clothes_rail(f.kit(frame), w)
    if f.maybe(0.8):
        frame = f.on_wall(0.8, 0.4, 1.9, front=0.5)
        if frame is not None:
            pc.shelving(f.kit(frame), 0.8, 0.4, 1.9, shelves=5, name="closet shelves")
    if f.maybe(0.4):
        frame = f.on_wall(0.8, 0.5, 0.9, front=0.5)
        if frame is not None:
            pc.chest(f.kit(frame), 0.8)


def hallway(f: Furnisher) -> None:
    r = f.space.interior
    if min(r.w, r.h) >= 1.3 and f.maybe(0.5):
        w = float(f.rng.uniform(0.8, 1.1))
        frame = f.on_wall(w, 0.3, 0.8)
        if frame is not None:
            pc.table(f.kit(frame), 0.0, 0.0, w, 0.3, 0.8, name="console table")
    if min(r.w, r.h) >= 1.3 and f.maybe(0.6):
        _plant(f, 0.35)
    if f.maybe(0.3):
        frame = f.on_wall_mount(0.6, 1.1, 1.9)
        if frame is not None:
            pc.mirror(f.kit(frame), 0.0, 0.6, 1.1, 0.8)
    _pictures(f, int(f.rng.integers(1, 3)))


def windows(f: Furnisher, room_type: str) -> None:
    """Windows spaced along the outside walls; curtains beside some of them."""
    sill = {"bathroom": 1.3, "kitchen": 1.0}.get(room_type, 0.9)
    top = 2.1
    for side in f.space.exterior:
        length = f.space.side_length(side)
        n = int(length // 2.6) + (1 if length >= 1.6 else 0)
        n = min(n, max(1, int(length // 1.8)))
        for i in range(n):
            w = min(1.4, length / n - 0.8) if room_type != "bathroom" else 0.6
            if w < 0.5:
                continue
            off = length * (i + 0.5) / n - w / 2
            drapes = room_type in ("bedroom", "living room", "dining room", "office") and f.maybe(0.6)
            if drapes and f.mount_at(side, off - 0.35, w + 0.7, 0.3, top + 0.15, 0.12) is not None:
                spot = f.space.side_frame(side, off)
                pc.window(f.kit(spot), 0.0, w, sill, top - sill)
                pc.curtains(f.kit(spot), 0.0, w, top + 0.1)
                continue
            if f.mount_at(side, off - 0.04, w + 0.08, sill - 0.05, top, 0.1) is not None:
                pc.window(f.kit(f.space.side_frame(side, off)), 0.0, w, sill, top - sill)


def ceiling_light(f: Furnisher, room_type: str) -> None:
    free = [f.space.interior]
    for k in f.space.keepouts:
        free = [p for q in free for p in q.minus(k)]
    free = [r for r in free if min(r.w, r.h) >= 0.5]
    if not free:
        return
    cx, cy = max(free, key=lambda r: r.area).center
    pendant = room_type in ("dining room", "kitchen") and not any(
        Rect(cx - 0.2, cy - 0.2, cx + 0.2, cy + 0.2).overlaps(r) and top > 1.7 for r, top in f.space.placed)
    pc.ceiling_light(f.kit(LocalFrame(0.0, 0.0, 0)), cx, cy, f.space.ceiling, pendant)


PROGRAMMES: dict[str, Callable[[Furnisher], None]] = {
    "bedroom": bedroom, "dining room": dining_room,
    "bathroom": bathroom, "office": office, "laundry room": laundry_room, "closet": closet,
    "hallway": hallway, "landing": hallway,
}


def furnish(canvas: Canvas, rng: np.random.Generator, space: RoomSpace, room_type: str, room_id: int,
            z0: float, density: float, needs: set[str]) -> None:
    """Furnish one room interior (or one cell of a hallway) by its type's programme.

    `needs` holds what the storey still lacks ("dining": a table to eat at); a kitchen
    or living room that provides it removes it.
    """
    if density <= 0.0:
        return
    f = Furnisher(canvas, rng, space, z0, room_id, density)
    if room_type == "kitchen":
        kitchen(f, needs)
    elif room_type == "living room":
        living_room(f, needs)
    else:
        PROGRAMMES[room_type](f)
    windows(f, room_type)
    ceiling_light(f, room_type)
