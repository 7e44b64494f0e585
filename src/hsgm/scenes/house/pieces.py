"""Furniture built from parts, in an object's local frame.

Local frame (metres): u along the wall the object backs onto, v away from that wall
(v = 0 at the wall), z up from the floor. A `Kit` maps local boxes into the plan
frame through a quarter-turn `LocalFrame`, so free space under tables, chairs and
beds on legs is real.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from hsgm.scenes.house.parts import Canvas, Rect

Color = str | Sequence[int] | None


@dataclass(frozen=True)
class LocalFrame:
    """Plan xy of local (u, v): origin (ox, oy) and a rotation by `quarter` x 90 degrees."""

    ox: float
    oy: float
    quarter: int

    def point(self, u: float, v: float) -> tuple[float, float]:
        c, s = ((1, 0), (0, 1), (-1, 0), (0, -1))[self.quarter % 4]
        return (self.ox + c * u - s * v, self.oy + s * u + c * v)

    def rect(self, u0: float, v0: float, u1: float, v1: float) -> Rect:
        a, b = self.point(u0, v0), self.point(u1, v1)
        return Rect(min(a[0], b[0]), min(a[1], b[1]), max(a[0], b[0]), max(a[1], b[1]))


@dataclass
class Kit:
    """Adds local-frame boxes of furniture standing on a floor at z0."""

    canvas: Canvas
    frame: LocalFrame
    z0: float
    room: int
    rng: np.random.Generator

    def new(self, category: str, colors: Sequence[str], texture: str = "plain", name: str | None = None) -> int:
        """A new instance of `category` in a colour drawn from `colors`; `name` is its fine-grained name."""
        return self.canvas.instance(category, self.room, colors[int(self.rng.integers(len(colors)))], texture, name)

    def box(self, iid: int, lo: Sequence[float], hi: Sequence[float], color: Color = None, role: str = "furniture") -> None:
        r = self.frame.rect(lo[0], lo[1], hi[0], hi[1])
        self.canvas.box(iid, (r.x0, r.y0, self.z0 + lo[2]), (r.x1, r.y1, self.z0 + hi[2]), role, color)

    def color(self, iid: int) -> str:
        return self.canvas.builder.instances[iid].color_name or "gray"


WOODS = ("brown", "tan", "white", "black")
FABRICS = ("gray", "blue", "beige", "green", "brown", "black", "red", "cream")


def legs(k: Kit, iid: int, u0: float, v0: float, u1: float, v1: float, h: float, t: float = 0.05,
         color: Color = None) -> None:
    for u in (u0, u1 - t):
        for v in (v0, v1 - t):
            k.box(iid, (u, v, 0.0), (u + t, v + t, h), color)


def table(k: Kit, u0: float, v0: float, u1: float, v1: float, h: float, category: str = "table",
          name: str = "table") -> int:
    """Top, four legs and an apron frame under the top."""
    iid = k.new(category, WOODS, "wood", name)
    k.box(iid, (u0, v0, h - 0.04), (u1, v1, h))
    legs(k, iid, u0 + 0.03, v0 + 0.03, u1 - 0.03, v1 - 0.03, h - 0.04)
    a, z = 0.02, h - 0.04
    k.box(iid, (u0 + 0.08, v0 + 0.04, z - 0.08), (u1 - 0.08, v0 + 0.04 + a, z))
    k.box(iid, (u0 + 0.08, v1 - 0.04 - a, z - 0.08), (u1 - 0.08, v1 - 0.04, z))
    k.box(iid, (u0 + 0.04, v0 + 0.08, z - 0.08), (u0 + 0.04 + a, v1 - 0.08, z))
    k.box(iid, (u1 - 0.04 - a, v0 + 0.08, z - 0.08), (u1 - 0.04, v1 - 0.08, z))
    return iid


def chair(k: Kit, cu: float, cv: float, back: str, category: str = "chair", colors: Sequence[str] = WOODS,
          name: str = "chair") -> int:
    """A 0.44 m chair centred at (cu, cv) with its back on side `back` ("-u", "+u", "-v", "+v")."""
    iid = k.new(category, colors, "wood", name)
    s = 0.22
    u0, v0, u1, v1 = cu - s, cv - s, cu + s, cv + s
    k.box(iid, (u0, v0, 0.42), (u1, v1, 0.47))
    legs(k, iid, u0 + 0.02, v0 + 0.02, u1 - 0.02, v1 - 0.02, 0.42, 0.04)
    b = {"-v": (u0, v0, u1, v0 + 0.04), "+v": (u0, v1 - 0.04, u1, v1),
         "-u": (u0, v0, u0 + 0.04, v1), "+u": (u1 - 0.04, v0, u1, v1)}[back]
    along_u = back in ("-v", "+v")
    k.box(iid, (b[0], b[1], 0.8), (b[2], b[3], 0.92))  # top rail
    for i in range(4):  # two posts and two slats
        f0, f1 = (0.0, 0.05) if i == 0 else (0.95, 1.0) if i == 1 else (0.3 + 0.25 * (i - 2), 0.36 + 0.25 * (i - 2))
        if along_u:
            k.box(iid, (u0 + f0 * 2 * s, b[1], 0.47), (u0 + f1 * 2 * s, b[3], 0.8))
        else:
            k.box(iid, (b[0], v0 + f0 * 2 * s, 0.47), (b[2], v0 + f1 * 2 * s, 0.8))
    k.box(iid, (u0 + 0.03, cv - 0.01, 0.15), (u1 - 0.03, cv + 0.01, 0.18))  # stretchers
    k.box(iid, (cu - 0.01, v0 + 0.03, 0.2), (cu + 0.01, v1 - 0.03, 0.23))
    return iid


def stool(k: Kit, cu: float, cv: float, h: float = 0.65) -> int:
    iid = k.new("stool", ("black", "brown", "tan", "white"), "wood", "bar stool")
    k.box(iid, (cu - 0.18, cv - 0.18, h - 0.04), (cu + 0.18, cv + 0.18, h))
    legs(k, iid, cu - 0.16, cv - 0.16, cu + 0.16, cv + 0.16, h - 0.04, 0.035)
    return iid


def bed(k: Kit, w: float, d: float) -> int:
    """Bed on legs with frame, mattress, blanket, headboard at v = 0 and pillows (cushions)."""
    iid = k.new("bed", ("blue", "white", "gray", "beige", "green", "red", "cream", "purple"), "fabric", "bed")
    wood = k.rng.choice(np.array(["brown", "white", "black", "tan"]))
    legs(k, iid, 0.05, 0.1, w - 0.05, d - 0.05, 0.2, 0.06, str(wood))
    k.box(iid, (0.02, 0.08, 0.2), (w - 0.02, d, 0.35), str(wood))
    k.box(iid, (0.0, 0.0, 0.0), (w, 0.08, 1.05), str(wood))
    k.box(iid, (0.05, 0.1, 0.35), (w - 0.05, d - 0.03, 0.55), "white")
    k.box(iid, (0.03, 0.7, 0.55), (w - 0.03, d - 0.01, 0.58))
    n = 2 if w > 1.2 else 1
    pw = (w - 0.2) / n - 0.05
    for i in range(n):
        p = k.new("cushion", ("white", "cream", "gray", "blue", "beige"), "fabric", "pillow")
        u = 0.1 + i * (pw + 0.05)
        k.box(p, (u, 0.15, 0.55), (u + pw, 0.55, 0.68))
    return iid


def nightstand(k: Kit, u0: float, w: float = 0.45, d: float = 0.4, lamp: bool = True) -> int:
    iid = k.new("cabinet", WOODS, "wood", "nightstand")
    k.box(iid, (u0, 0.0, 0.05), (u0 + w, d - 0.01, 0.55))
    k.box(iid, (u0 + 0.03, 0.0, 0.0), (u0 + w - 0.03, d - 0.04, 0.05))
    k.box(iid, (u0 + 0.03, d - 0.01, 0.3), (u0 + w - 0.03, d, 0.5))
    if lamp:
        light = k.new("lighting", ("white", "cream", "yellow"), "fabric", "table lamp")
        c = u0 + w / 2
        k.box(light, (c - 0.06, 0.14, 0.55), (c + 0.06, 0.26, 0.58), "black")
        k.box(light, (c - 0.015, 0.185, 0.58), (c + 0.015, 0.215, 0.8), "black")
        k.box(light, (c - 0.13, 0.07, 0.8), (c + 0.13, 0.33, 0.98))
    return iid


def cabinet(k: Kit, w: float, d: float, h: float, category: str = "cabinet", doors: int = 2,
            colors: Sequence[str] = WOODS, name: str = "cabinet") -> int:
    """A closed carcass on a plinth with `doors` proud front panels (wardrobe, sideboard, chest)."""
    iid = k.new(category, colors, "wood", name)
    k.box(iid, (0.0, 0.0, 0.08), (w, d - 0.02, h))
    k.box(iid, (0.04, 0.0, 0.0), (w - 0.04, d - 0.06, 0.08))
    pw = w / doors
    for i in range(doors):
        k.box(iid, (i * pw + 0.01, d - 0.02, 0.1), ((i + 1) * pw - 0.01, d - 0.005, h - 0.02))
        hu = (i + 1) * pw - 0.05 if i % 2 == 0 else i * pw + 0.03
        zc = min(1.0, 0.5 * h + 0.05)
        k.box(iid, (hu, d - 0.005, zc - 0.06), (hu + 0.02, d, zc + 0.06), "silver")
    return iid


def chest(k: Kit, w: float, d: float = 0.5, h: float = 0.85) -> int:
    iid = k.new("chest_of_drawers", WOODS, "wood", "dresser")
    legs(k, iid, 0.02, 0.02, w - 0.02, d - 0.04, 0.1, 0.05)
    k.box(iid, (0.0, 0.0, 0.1), (w, d - 0.02, h))
    n = 3 if h < 0.95 else 4
    dh = (h - 0.14) / n
    for i in range(n):
        z = 0.12 + i * dh
        k.box(iid, (0.02, d - 0.02, z), (w - 0.02, d, z + dh - 0.02))
    return iid


def sofa(k: Kit, w: float, d: float, category: str = "sofa", name: str = "sofa") -> int:
    """Sofa (or armchair) on feet: base, back at v = 0, two arms, and cushions leaning on the back."""
    iid = k.new(category, FABRICS, "fabric", name)
    legs(k, iid, 0.05, 0.05, w - 0.05, d - 0.05, 0.1, 0.05, "black")
    k.box(iid, (0.0, 0.0, 0.1), (w, d, 0.32))
    k.box(iid, (0.0, 0.0, 0.32), (w, 0.2, 0.85))
    for u in (0.0, w - 0.18):
        k.box(iid, (u, 0.2, 0.32), (u + 0.18, d, 0.62))
    seats = max(1, int((w - 0.36) // 0.6))
    sw = (w - 0.36) / seats
    for i in range(seats):  # seat cushions, part of the sofa
        k.box(iid, (0.18 + i * sw + 0.005, 0.2, 0.32), (0.18 + (i + 1) * sw - 0.005, d - 0.02, 0.42))
        k.box(iid, (0.18 + i * sw + 0.005, 0.2, 0.42), (0.18 + (i + 1) * sw - 0.005, 0.22, 0.8))
    if category == "sofa":
        n = max(1, int((w - 0.36) // 0.6))
        step = (w - 0.36) / n
        for i in range(n):
            c = k.new("cushion", ("red", "yellow", "white", "blue", "orange", "green", "pink"), "fabric", "throw pillow")
            u = 0.18 + i * step + (step - 0.42) / 2
            k.box(c, (u, 0.22, 0.42), (u + 0.42, 0.36, 0.8))
    return iid


def tv_stand(k: Kit, w: float) -> int:
    stand = cabinet(k, w, 0.42, 0.5, "cabinet", doors=2, colors=("black", "white", "brown", "gray"), name="tv stand")
    tv = k.new("tv_monitor", ("black",), "plain", "tv")
    sw = min(w - 0.2, 1.3)
    c = w / 2
    k.box(tv, (c - 0.15, 0.1, 0.5), (c + 0.15, 0.3, 0.52))
    k.box(tv, (c - 0.03, 0.18, 0.52), (c + 0.03, 0.22, 0.6))
    k.box(tv, (c - sw / 2, 0.16, 0.6), (c + sw / 2, 0.22, 0.6 + sw * 0.57))
    return stand


def monitor(k: Kit, cu: float) -> int:
    """A computer screen (tv_monitor) on a foot at the back of a desk top (z = 0 is the top)."""
    iid = k.new("tv_monitor", ("black", "silver", "white"), "plain", "computer monitor")
    k.box(iid, (cu - 0.12, 0.08, 0.0), (cu + 0.12, 0.26, 0.015))
    k.box(iid, (cu - 0.025, 0.12, 0.015), (cu + 0.025, 0.16, 0.15))
    k.box(iid, (cu - 0.28, 0.16, 0.1), (cu + 0.28, 0.19, 0.45), "black")
    return iid


def floor_lamp(k: Kit) -> int:
    """A standing lamp in a 0.4 m square: base, pole and shade."""
    iid = k.new("lighting", ("white", "cream", "black", "yellow"), "fabric", "floor lamp")
    k.box(iid, (0.08, 0.08, 0.0), (0.32, 0.32, 0.03), "black")
    k.box(iid, (0.185, 0.185, 0.03), (0.215, 0.215, 1.35), "black")
    k.box(iid, (0.04, 0.04, 1.35), (0.36, 0.36, 1.65))
    return iid


def shelving(k: Kit, w: float, d: float, h: float, shelves: int = 4, name: str = "bookshelf",
             books: bool = True) -> int:
    """Open shelves: sides, top, bottom, back panel and boards, with compartments of real depth."""
    iid = k.new("shelving", ("brown", "white", "black", "tan"), "wood", name)
    t = 0.025
    k.box(iid, (0.0, 0.0, 0.0), (w, t, h))
    for u in (0.0, w - t):
        k.box(iid, (u, t, 0.0), (u + t, d, h))
    for i in range(shelves + 1):
        z = 0.05 + i * (h - 0.05 - t) / shelves
        k.box(iid, (t, t, z), (w - t, d, z + t))
    k.box(iid, (t, t, 0.0), (w - t, d, 0.05))
    gap = (h - 0.05 - t) / shelves
    for i in range(shelves if books else 0):
        if k.rng.random() < 0.25:
            continue
        z = 0.05 + i * gap + t
        u = t + float(k.rng.uniform(0.0, 0.1))
        while u < w - t - 0.3 and k.rng.random() < 0.93:
            bw, bh = float(k.rng.uniform(0.025, 0.06)), float(k.rng.uniform(0.5, 0.85)) * (gap - t)
            color = BOOK_COLORS[int(k.rng.integers(len(BOOK_COLORS)))]
            k.box(iid, (u, t + 0.02, z), (u + bw, min(d, t + 0.22), z + bh), color)
            u += bw + 0.003
    return iid


BOOK_COLORS = ("red", "blue", "green", "yellow", "black", "white", "brown", "orange", "purple", "beige")


def plant(k: Kit, cu: float, cv: float, size: float) -> int:
    """Potted plant centred at (cu, cv): pot, stem and two tiers of foliage; footprint `size`."""
    iid = k.new("plant", ("green",), "plain", "potted plant")
    pot = str(k.rng.choice(np.array(["white", "brown", "gray", "orange", "black"])))
    p = size * 0.35
    ph = 0.3 + 0.2 * size
    k.box(iid, (cu - p, cv - p, 0.0), (cu + p, cv + p, ph), pot)
    k.box(iid, (cu - 0.02, cv - 0.02, ph), (cu + 0.02, cv + 0.02, ph + 0.15), "brown")
    s = size / 2
    base = ph + 0.15
    k.box(iid, (cu - s * 0.6, cv - s * 0.6, base), (cu + s * 0.6, cv + s * 0.6, base + size * 1.1))
    for _ in range(10):  # leaf clusters around the crown, inside the footprint
        a = float(k.rng.uniform(0.15, 0.3)) * size
        x = float(k.rng.uniform(cu - s + a, cu + s - a))
        y = float(k.rng.uniform(cv - s + a, cv + s - a))
        z = base + float(k.rng.uniform(0.1, 1.1)) * size
        k.box(iid, (x - a, y - a, z), (x + a, y + a, z + a))
    return iid


def fireplace(k: Kit, w: float) -> int:
    iid = k.new("fireplace", ("gray", "white", "red", "beige"), "stone", "fireplace")
    d = 0.45
    k.box(iid, (0.0, 0.0, 0.0), (w, d + 0.1, 0.08))
    k.box(iid, (0.0, 0.0, 0.08), (0.3, d, 1.0))
    k.box(iid, (w - 0.3, 0.0, 0.08), (w, d, 1.0))
    k.box(iid, (0.3, 0.0, 0.08), (w - 0.3, 0.12, 1.0), "black")
    k.box(iid, (0.3, 0.0, 0.8), (w - 0.3, d, 1.0))
    k.box(iid, (0.0, 0.0, 1.0), (w, d + 0.05, 1.06))
    return iid


def counter_run(k: Kit, length: float, with_sink: bool, with_hob: bool) -> int:
    """Base cabinets with a worktop; a sink basin and a hob stand on the worktop."""
    iid = k.new("counter", ("white", "gray", "black", "beige"), "stone", "kitchen counter")
    body = str(k.rng.choice(np.array(["white", "brown", "gray", "tan"])))
    k.box(iid, (0.0, 0.0, 0.1), (length, 0.58, 0.86), body)
    k.box(iid, (0.0, 0.0, 0.0), (length, 0.52, 0.1), "black")
    k.box(iid, (0.0, 0.0, 0.86), (length, 0.62, 0.9))
    n = max(1, round(length / 0.6))
    for i in range(n):  # cabinet doors with handles under the worktop
        a, b = i * length / n + 0.005, (i + 1) * length / n - 0.005
        k.box(iid, (a, 0.58, 0.12), (b, 0.6, 0.84), body)
        k.box(iid, (a + 0.04, 0.6, 0.74), (b - 0.04, 0.615, 0.76), "silver")
    hob_at = None
    if with_hob and length >= 1.6:  # hob at one end, sink clear of it
        hob_at = 0.1 if k.rng.random() < 0.5 else length - 0.7
        hob = k.new("appliances", ("black", "silver"), "plain", "stove")
        k.box(hob, (hob_at, 0.06, 0.9), (hob_at + 0.6, 0.56, 0.92))
    if with_sink:
        lo, hi = (0.8, length - 0.65) if hob_at == 0.1 else (0.05, length - 1.45 if hob_at else length - 0.65)
        if hi >= lo:
            basin(k, float(k.rng.uniform(lo, hi)), 0.08, 0.6, 0.45, 0.9, "sink", ("silver", "white"))
    return iid


def basin(k: Kit, u0: float, v0: float, w: float, d: float, z: float, category: str,
          colors: Sequence[str], depth: float = 0.15, name: str = "sink") -> int:
    """An open basin (bottom and four walls) standing at height z, plus a tap behind it."""
    iid = k.new(category, colors, "plain", name)
    t = 0.03
    k.box(iid, (u0, v0, z), (u0 + w, v0 + d, z + t))
    k.box(iid, (u0, v0, z + t), (u0 + w, v0 + t, z + depth))
    k.box(iid, (u0, v0 + d - t, z + t), (u0 + w, v0 + d, z + depth))
    k.box(iid, (u0, v0 + t, z + t), (u0 + t, v0 + d - t, z + depth))
    k.box(iid, (u0 + w - t, v0 + t, z + t), (u0 + w, v0 + d - t, z + depth))
    c = u0 + w / 2
    k.box(iid, (c - 0.02, max(0.0, v0 - 0.06), z), (c + 0.02, v0, z + depth + 0.15), "silver")
    return iid


def pedestal_sink(k: Kit, w: float) -> int:
    iid = basin(k, 0.0, 0.05, w, 0.45, 0.72, "sink", ("white",))
    k.box(iid, (w / 2 - 0.09, 0.1, 0.0), (w / 2 + 0.09, 0.28, 0.72), "white")
    return iid


def toilet(k: Kit) -> int:
    iid = k.new("toilet", ("white",), "plain", "toilet")
    k.box(iid, (0.03, 0.0, 0.38), (0.37, 0.2, 0.78))
    k.box(iid, (0.11, 0.2, 0.0), (0.29, 0.55, 0.3))
    k.box(iid, (0.02, 0.2, 0.3), (0.38, 0.68, 0.4))
    k.box(iid, (0.04, 0.22, 0.4), (0.36, 0.66, 0.43))
    return iid


def bathtub(k: Kit, w: float) -> int:
    iid = k.new("bathtub", ("white", "cream"), "plain", "bathtub")
    d, h, t = 0.75, 0.55, 0.06
    k.box(iid, (0.0, 0.0, 0.0), (w, d, 0.1))
    k.box(iid, (0.0, 0.0, 0.1), (w, t, h))
    k.box(iid, (0.0, d - t, 0.1), (w, d, h))
    k.box(iid, (0.0, t, 0.1), (t, d - t, h))
    k.box(iid, (w - t, t, 0.1), (w, d - t, h))
    return iid


def shower(k: Kit, w: float) -> int:
    iid = k.new("shower", ("white", "silver", "gray"), "tiles", "shower")
    k.box(iid, (0.0, 0.0, 0.0), (w, w, 0.06))
    k.box(iid, (w - 0.02, 0.0, 0.06), (w, w, 2.0), "silver")
    k.box(iid, (0.0, w - 0.02, 0.06), (w * 0.5, w, 2.0), "silver")
    k.box(iid, (w / 2 - 0.08, 0.0, 1.9), (w / 2 + 0.08, 0.12, 1.95), "silver")
    return iid


def washer(k: Kit, u0: float, name: str = "washing machine") -> int:
    iid = k.new("appliances", ("white", "silver", "white"), "plain", name)
    k.box(iid, (u0, 0.0, 0.0), (u0 + 0.6, 0.6, 0.85))
    k.box(iid, (u0 + 0.12, 0.6, 0.2), (u0 + 0.48, 0.62, 0.56), "gray")
    return iid


def fridge(k: Kit) -> int:
    iid = k.new("appliances", ("silver", "white", "black"), "plain", "refrigerator")
    k.box(iid, (0.0, 0.0, 0.0), (0.7, 0.68, 1.85))
    k.box(iid, (0.55, 0.68, 0.9), (0.6, 0.7, 1.4), "gray")
    return iid


def clothes_rail(k: Kit, w: float) -> int:
    """A hanging rail with garments (category clothes) against the wall."""
    iid = k.new("clothes", ("blue", "white", "black", "gray", "red", "beige"), "fabric", "clothes")
    k.box(iid, (0.0, 0.28, 1.7), (w, 0.31, 1.73), "silver")
    n = max(2, int(w / 0.12))
    for i in range(n):
        u = w * (i + 0.5) / n
        k.box(iid, (u - 0.03, 0.06, 0.95 + 0.2 * (i % 2)), (u + 0.03, 0.54, 1.7))
    return iid


# Wall-mounted pieces: local v = 0 is the wall face; z is height above the floor.
def picture(k: Kit, u0: float, w: float, z0: float, h: float) -> int:
    iid = k.new("picture", ("red", "blue", "green", "yellow", "orange", "purple", "white", "black"), "plain", "picture")
    frame = str(k.rng.choice(np.array(["black", "brown", "white", "yellow"])))
    t = 0.03
    k.box(iid, (u0, 0.0, z0), (u0 + w, 0.03, z0 + t), frame, "mount")
    k.box(iid, (u0, 0.0, z0 + h - t), (u0 + w, 0.03, z0 + h), frame, "mount")
    k.box(iid, (u0, 0.0, z0 + t), (u0 + t, 0.03, z0 + h - t), frame, "mount")
    k.box(iid, (u0 + w - t, 0.0, z0 + t), (u0 + w, 0.03, z0 + h - t), frame, "mount")
    k.box(iid, (u0 + t, 0.0, z0 + t), (u0 + w - t, 0.02, z0 + h - t), None, "mount")
    return iid


def mirror(k: Kit, u0: float, w: float, z0: float, h: float) -> int:
    iid = k.new("mirror", ("silver",), "plain", "mirror")
    k.box(iid, (u0, 0.0, z0), (u0 + w, 0.025, z0 + h), None, "mount")
    return iid


def towel(k: Kit, u0: float, w: float) -> int:
    iid = k.new("towel", ("white", "blue", "red", "yellow", "green", "pink", "gray"), "fabric", "towel")
    k.box(iid, (u0, 0.0, 1.1), (u0 + w, 0.06, 1.14), "silver", "mount")
    k.box(iid, (u0 + 0.03, 0.06, 0.6), (u0 + w - 0.03, 0.09, 1.16), None, "mount")
    return iid


def wall_cabinets(k: Kit, w: float) -> int:
    iid = k.new("cabinet", ("white", "brown", "gray", "tan"), "wood", "wall cabinet")
    k.box(iid, (0.0, 0.0, 1.45), (w, 0.33, 2.15), None, "mount")
    n = max(1, round(w / 0.5))
    for i in range(n):
        k.box(iid, (i * w / n + 0.01, 0.33, 1.47), ((i + 1) * w / n - 0.01, 0.35, 2.13), None, "mount")
    return iid


def wall_shelf(k: Kit, w: float, z: float) -> int:
    iid = k.new("shelving", ("white", "brown", "black"), "wood", "wall shelf")
    k.box(iid, (0.0, 0.0, z), (w, 0.3, z + 0.03), None, "mount")
    return iid


def window(k: Kit, u0: float, w: float, z0: float, h: float) -> int:
    """A window on the wall face: frame, mullion, sill and a sky-blue pane (no opening is cut)."""
    iid = k.new("window", ("white", "white", "black", "brown"), "plain", "window")
    t = 0.05
    k.box(iid, (u0, 0.0, z0), (u0 + w, 0.06, z0 + t), None, "mount")
    k.box(iid, (u0 - 0.03, 0.0, z0 - 0.04), (u0 + w + 0.03, 0.09, z0), None, "mount")
    k.box(iid, (u0, 0.0, z0 + h - t), (u0 + w, 0.06, z0 + h), None, "mount")
    k.box(iid, (u0, 0.0, z0 + t), (u0 + t, 0.06, z0 + h - t), None, "mount")
    k.box(iid, (u0 + w - t, 0.0, z0 + t), (u0 + w, 0.06, z0 + h - t), None, "mount")
    k.box(iid, (u0 + w / 2 - 0.02, 0.0, z0 + t), (u0 + w / 2 + 0.02, 0.05, z0 + h - t), None, "mount")
    k.box(iid, (u0 + t, 0.0, z0 + t), (u0 + w - t, 0.02, z0 + h - t), (170, 205, 235), "mount")
    return iid


def curtains(k: Kit, u0: float, w: float, top: float) -> int:
    """A pair of curtains hanging beside a window from a rail at `top`."""
    iid = k.new("curtain", ("white", "beige", "blue", "red", "green", "gray", "cream"), "fabric", "curtain")
    k.box(iid, (u0 - 0.3, 0.09, top), (u0 + w + 0.3, 0.11, top + 0.03), "black", "mount")
    k.box(iid, (u0 - 0.3, 0.04, 0.35), (u0 - 0.04, 0.09, top), None, "mount")
    k.box(iid, (u0 + w + 0.04, 0.04, 0.35), (u0 + w + 0.3, 0.09, top), None, "mount")
    return iid


def ceiling_light(k: Kit, cu: float, cv: float, ceiling: float, pendant: bool) -> int:
    iid = k.new("lighting", ("white", "cream", "black", "yellow"), "plain", "pendant lamp" if pendant else "ceiling light")
    if pendant:
        k.box(iid, (cu - 0.01, cv - 0.01, ceiling - 0.6), (cu + 0.01, cv + 0.01, ceiling), "black")
        k.box(iid, (cu - 0.2, cv - 0.2, ceiling - 0.8), (cu + 0.2, cv + 0.2, ceiling - 0.6))
    else:
        k.box(iid, (cu - 0.2, cv - 0.2, ceiling - 0.08), (cu + 0.2, cv + 0.2, ceiling))
    return iid
