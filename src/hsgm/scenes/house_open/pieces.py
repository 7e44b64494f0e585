"""Furniture and clutter of the open style, built in an object's local frame (see house.pieces).

Local frame (metres): u along the wall the object backs onto, v away from it, z up
from the floor (or from the surface a `Kit` stands on). Round things are meshes
(prisms, frusta, spheres) rather than boxes, as in furnished models. Every instance
gets its fine-grained name (`hsgm.scenes.names`). Flat floor coverings (rugs, mats)
are parts of role "rug": furniture may stand on them.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from hsgm.scenes.house.pieces import FABRICS, WOODS, Color, Kit, chair, legs, table

RUG_H = 0.008  # rug thickness (m): under the navmesh's climb, furniture stands on it
METALS = ("silver", "black", "gray")
LEAF_GREENS: tuple[tuple[int, int, int], ...] = ((70, 128, 72), (60, 110, 60), (90, 150, 80), (50, 95, 55))
BRIGHT = ("red", "blue", "green", "yellow", "orange", "purple", "white", "black", "pink")


def _pick(k: Kit, options: Sequence[str]) -> str:
    return options[int(k.rng.integers(len(options)))]


def mesh(k: Kit, iid: int, v: npt.NDArray[np.float64], f: npt.NDArray[np.int64], color: Color = None,
         role: str = "furniture") -> None:
    """Add a local-frame mesh (u, v, z) to an instance."""
    c, s = ((1, 0), (0, 1), (-1, 0), (0, -1))[k.frame.quarter % 4]
    out = np.empty_like(v, dtype=np.float64)
    out[:, 0] = k.frame.ox + c * v[:, 0] - s * v[:, 1]
    out[:, 1] = k.frame.oy + s * v[:, 0] + c * v[:, 1]
    out[:, 2] = k.z0 + v[:, 2]
    k.canvas.mesh(iid, out, f, role, color)


def frustum_mesh(cu: float, cv: float, r0: float, r1: float, z0: float, z1: float, sides: int = 16,
                 caps: bool = True) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]:
    """A (truncated) cone about a vertical axis: radius r0 at z0, r1 at z1; outward winding."""
    a = np.linspace(0.0, 2 * np.pi, sides, endpoint=False)
    ring = np.stack([np.cos(a), np.sin(a)], axis=1)
    lo = np.c_[cu + r0 * ring[:, 0], cv + r0 * ring[:, 1], np.full(sides, z0)]
    hi = np.c_[cu + r1 * ring[:, 0], cv + r1 * ring[:, 1], np.full(sides, z1)]
    v = np.vstack([lo, hi, [[cu, cv, z0], [cu, cv, z1]]])
    i = np.arange(sides)
    j = (i + 1) % sides
    faces = [np.c_[i, j, sides + j], np.c_[i, sides + j, sides + i]]
    if caps:
        faces += [np.c_[np.full(sides, 2 * sides), j, i], np.c_[np.full(sides, 2 * sides + 1), sides + i, sides + j]]
    return v, np.vstack(faces).astype(np.int64)


def sphere_mesh(cu: float, cv: float, cz: float, r: float, rings: int = 6, sectors: int = 10
                ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]:
    """A latitude-longitude sphere; outward winding."""
    th = np.linspace(0.0, np.pi, rings + 1)
    ph = np.linspace(0.0, 2 * np.pi, sectors, endpoint=False)
    t, p = np.meshgrid(th, ph, indexing="ij")
    v = np.c_[cu + r * (np.sin(t) * np.cos(p)).ravel(), cv + r * (np.sin(t) * np.sin(p)).ravel(),
              cz + r * np.cos(t).ravel()]
    faces = []
    for a in range(rings):
        for b in range(sectors):
            p0, p1 = a * sectors + b, a * sectors + (b + 1) % sectors
            q0, q1 = p0 + sectors, p1 + sectors
            faces += [[p0, q0, q1], [p0, q1, p1]]
    return v, np.array(faces, dtype=np.int64)


def cylinder(k: Kit, iid: int, cu: float, cv: float, r: float, z0: float, z1: float, color: Color = None,
             sides: int = 16, role: str = "furniture") -> None:
    mesh(k, iid, *frustum_mesh(cu, cv, r, r, z0, z1, sides), color, role)


def horizontal_disc(k: Kit, iid: int, cu: float, cz: float, r: float, v0: float, v1: float, color: Color = None,
                    sides: int = 24, role: str = "mount") -> None:
    """A disc with its axis along local v (a clock face, a dartboard), from v0 to v1."""
    v, f = frustum_mesh(0.0, 0.0, r, r, v0, v1, sides)
    w = np.c_[cu + v[:, 0], v[:, 2], cz + v[:, 1]]
    mesh(k, iid, w, f[:, ::-1], color, role)


# ---- floor coverings and small things -------------------------------------------------------

def rug(k: Kit, u0: float, v0: float, u1: float, v1: float, name: str = "rug") -> int:
    iid = k.new("objects", ("red", "blue", "beige", "gray", "cream", "green", "brown", "purple"), "carpet", name)
    k.box(iid, (u0, v0, 0.0), (u1, v1, RUG_H), role="rug")
    border = _pick(k, ("white", "black", "brown", "yellow", "cream"))
    t = 0.06
    for a in ((u0, v0, u1, v0 + t), (u0, v1 - t, u1, v1), (u0, v0 + t, u0 + t, v1 - t), (u1 - t, v0 + t, u1, v1 - t)):
        k.box(iid, (a[0], a[1], RUG_H), (a[2], a[3], RUG_H + 0.002), border, role="rug")
    return iid


def trash_can(k: Kit, cu: float, cv: float, r: float = 0.15, h: float = 0.42) -> int:
    iid = k.new("objects", ("gray", "silver", "black", "white"), "plain", "trash can")
    mesh(k, iid, *frustum_mesh(cu, cv, r * 0.85, r, 0.0, h - 0.03, 16))
    cylinder(k, iid, cu, cv, r + 0.01, h - 0.03, h, None, 16)
    return iid


def vase(k: Kit, cu: float, cv: float, h: float = 0.3) -> int:
    iid = k.new("objects", ("white", "blue", "green", "black", "red", "cream"), "plain", "vase")
    mesh(k, iid, *frustum_mesh(cu, cv, 0.05, 0.08, 0.0, h * 0.6, 14))
    mesh(k, iid, *frustum_mesh(cu, cv, 0.08, 0.04, h * 0.6, h, 14))
    return iid


def bowl(k: Kit, cu: float, cv: float) -> int:
    iid = k.new("objects", ("white", "brown", "blue", "cream"), "plain", "bowl")
    mesh(k, iid, *frustum_mesh(cu, cv, 0.06, 0.13, 0.0, 0.08, 18))
    for i in range(3):
        a = 2.1 * i
        mesh(k, iid, *sphere_mesh(cu + 0.05 * np.cos(a), cv + 0.05 * np.sin(a), 0.1, 0.04, 5, 8),
             _pick(k, ("red", "orange", "yellow", "green")))
    return iid


def kettle(k: Kit, cu: float, cv: float) -> int:
    iid = k.new("objects", ("silver", "black", "white", "red"), "plain", "kettle")
    cylinder(k, iid, cu, cv, 0.1, 0.0, 0.02, "black", 16)
    mesh(k, iid, *frustum_mesh(cu, cv, 0.09, 0.065, 0.02, 0.22, 16))
    k.box(iid, (cu - 0.015, cv + 0.06, 0.18), (cu + 0.015, cv + 0.11, 0.26), "black")
    return iid


def jars(k: Kit, u0: float, u1: float, v: float, z: float, name: str = "jar") -> int:
    """A row of jars and tins on a shelf at height z (u from u0 to u1, centred at depth v)."""
    iid = k.new("objects", ("white", "cream", "silver", "green", "red", "yellow"), "plain", name)
    u = u0 + 0.02
    while True:
        r = float(k.rng.uniform(0.035, 0.055))
        h = float(k.rng.uniform(0.1, 0.22))
        if u + 2 * r > u1 - 0.02:
            break
        cylinder(k, iid, u + r, v, r, z, z + h, _pick(k, BRIGHT), 12)
        cylinder(k, iid, u + r, v, r * 0.9, z + h, z + h + 0.02, "white", 12)
        u += 2 * r + 0.02
    return iid


def boxes_row(k: Kit, u0: float, u1: float, v0: float, v1: float, z: float, h: float) -> int:
    """Storage boxes side by side on a shelf."""
    iid = k.new("objects", ("brown", "tan", "white", "blue", "gray"), "plain", "box")
    u = u0 + 0.03
    while u < u1 - 0.2:
        w = min(float(k.rng.uniform(0.18, 0.35)), u1 - 0.03 - u)
        k.box(iid, (u, v0, z), (u + w, v1, z + h * float(k.rng.uniform(0.7, 1.0))), _pick(k, ("brown", "tan", "white", "gray")))
        u += w + 0.02
    return iid


def candle_pair(k: Kit, cu: float, cv: float) -> int:
    iid = k.new("objects", ("white", "cream", "red"), "plain", "candle")
    for d in (-0.05, 0.05):
        cylinder(k, iid, cu + d, cv, 0.025, 0.0, 0.18 + d, None, 10)
    return iid


def books(k: Kit, u0: float, v0: float, z: float) -> int:
    """A small stack of books lying on a surface."""
    iid = k.new("objects", BRIGHT, "plain", "books")
    for i in range(int(k.rng.integers(2, 5))):
        w, d = float(k.rng.uniform(0.16, 0.24)), float(k.rng.uniform(0.12, 0.17))
        k.box(iid, (u0, v0, z + 0.035 * i), (u0 + w, v0 + d, z + 0.035 * (i + 1)), _pick(k, BRIGHT))
    return iid


def clock(k: Kit, cu: float, z: float, r: float = 0.16) -> int:
    """A round wall clock with a rim, face, twelve marks and two hands."""
    iid = k.new("objects", ("white", "black", "brown", "silver"), "plain", "clock")
    horizontal_disc(k, iid, cu, z, r, 0.0, 0.04, None, 24)
    horizontal_disc(k, iid, cu, z, r * 0.88, 0.04, 0.045, "white", 24)
    for i in range(12):
        a = i * np.pi / 6
        x, y = cu + 0.75 * r * np.sin(a), z + 0.75 * r * np.cos(a)
        k.box(iid, (x - 0.006, 0.045, y - 0.006), (x + 0.006, 0.05, y + 0.006), "black", "mount")
    k.box(iid, (cu - 0.005, 0.05, z), (cu + 0.005, 0.055, z + 0.7 * r), "black", "mount")
    k.box(iid, (cu, 0.05, z - 0.005), (cu + 0.5 * r, 0.055, z + 0.005), "black", "mount")
    return iid


def dartboard(k: Kit, cu: float, z: float) -> int:
    iid = k.new("board_panel", ("black",), "plain", "dartboard")
    for i, (r, c) in enumerate(((0.23, "black"), (0.17, "red"), (0.1, "green"), (0.03, "red"))):
        horizontal_disc(k, iid, cu, z, r, 0.0, 0.03 + 0.004 * i, c, 24)
    return iid


# ---- lamps, tables, seats ------------------------------------------------------------------

def round_floor_lamp(k: Kit, cu: float, cv: float) -> int:
    iid = k.new("lighting", ("white", "cream", "black", "yellow", "beige"), "fabric", "floor lamp")
    cylinder(k, iid, cu, cv, 0.14, 0.0, 0.03, "black", 20)
    cylinder(k, iid, cu, cv, 0.012, 0.03, 1.4, "black", 8)
    mesh(k, iid, *frustum_mesh(cu, cv, 0.2, 0.13, 1.35, 1.65, 20))
    return iid


def table_lamp(k: Kit, cu: float, cv: float) -> int:
    iid = k.new("lighting", ("white", "cream", "yellow", "beige"), "fabric", "table lamp")
    mesh(k, iid, *frustum_mesh(cu, cv, 0.07, 0.05, 0.0, 0.22, 14), _pick(k, ("white", "blue", "black", "green")))
    mesh(k, iid, *frustum_mesh(cu, cv, 0.14, 0.09, 0.22, 0.42, 16))
    return iid


def round_table(k: Kit, cu: float, cv: float, r: float, h: float, name: str, category: str = "table") -> int:
    """A round top on a pedestal and a round foot."""
    iid = k.new(category, (*WOODS, "white", "gray"), "wood", name)
    cylinder(k, iid, cu, cv, r, h - 0.03, h, None, 24)
    cylinder(k, iid, cu, cv, 0.04, 0.03, h - 0.03, None, 10)
    cylinder(k, iid, cu, cv, min(0.25, r * 0.7), 0.0, 0.03, None, 16)
    return iid


def bench(k: Kit, w: float, d: float = 0.4, h: float = 0.46, name: str = "bench") -> int:
    iid = k.new("seating", WOODS, "wood", name)
    k.box(iid, (0.0, 0.0, h - 0.05), (w, d, h))
    legs(k, iid, 0.03, 0.03, w - 0.03, d - 0.03, h - 0.05, 0.05)
    k.box(iid, (0.05, 0.05, 0.12), (w - 0.05, d - 0.05, 0.14))
    return iid


def ottoman(k: Kit, cu: float, cv: float) -> int:
    iid = k.new("seating", FABRICS, "fabric", "ottoman")
    cylinder(k, iid, cu, cv, 0.25, 0.0, 0.42, None, 20)
    return iid


def lounge_chair(k: Kit, w: float = 0.7, d: float = 1.8) -> int:
    """A sun lounger: a frame on legs and a pad, its back raised at v = 0."""
    iid = k.new("chair", ("white", "gray", "brown", "blue"), "fabric", "lounge chair")
    legs(k, iid, 0.02, 0.02, w - 0.02, d - 0.02, 0.3, 0.04, "gray")
    k.box(iid, (0.0, 0.5, 0.3), (w, d, 0.38))
    k.box(iid, (0.0, 0.0, 0.3), (w, 0.5, 0.38))
    k.box(iid, (0.0, 0.0, 0.38), (w, 0.12, 0.85))
    return iid


# ---- gym ---------------------------------------------------------------------------------------

def treadmill(k: Kit) -> int:
    """0.85 x 1.9 m: deck, belt, side rails, console posts and console at v = 0 (against the wall)."""
    iid = k.new("gym_equipment", ("black", "gray", "silver"), "plain", "treadmill")
    k.box(iid, (0.0, 0.25, 0.0), (0.85, 1.9, 0.12), "black")
    k.box(iid, (0.1, 0.3, 0.12), (0.75, 1.85, 0.16), "gray")
    for u in (0.0, 0.78):
        k.box(iid, (u, 0.25, 0.12), (u + 0.07, 1.9, 0.2))
        k.box(iid, (u + 0.01, 0.3, 0.16), (u + 0.06, 0.36, 1.25))
        k.box(iid, (u + 0.01, 0.36, 0.95), (u + 0.06, 0.9, 1.0))
    k.box(iid, (0.0, 0.1, 1.2), (0.85, 0.4, 1.4), "black")
    k.box(iid, (0.15, 0.3, 1.32), (0.7, 0.32, 1.38), (60, 90, 140))
    cylinder(k, iid, 0.425, 0.3, 0.1, 0.0, 0.12, "black", 12)
    return iid


def exercise_bike(k: Kit) -> int:
    """0.55 x 1.1 m: feet, frame, flywheel, saddle and handlebar."""
    iid = k.new("gym_equipment", ("black", "gray", "red", "silver"), "plain", "exercise bike")
    k.box(iid, (0.0, 0.1, 0.0), (0.55, 0.2, 0.06), "black")
    k.box(iid, (0.0, 0.9, 0.0), (0.55, 1.0, 0.06), "black")
    k.box(iid, (0.24, 0.15, 0.06), (0.31, 0.95, 0.14))
    horizontal_disc_x(k, iid, 0.275, 0.3, 0.45, 0.22)
    k.box(iid, (0.25, 0.75, 0.14), (0.3, 0.8, 0.85))
    k.box(iid, (0.18, 0.68, 0.85), (0.37, 0.95, 0.92), "black")
    k.box(iid, (0.25, 0.2, 0.14), (0.3, 0.25, 1.05))
    k.box(iid, (0.05, 0.15, 1.05), (0.5, 0.3, 1.09), "black")
    return iid


def horizontal_disc_x(k: Kit, iid: int, cu: float, cv: float, cz: float, r: float) -> None:
    """A wheel standing in the v-z plane (axis along u), 0.04 m thick, centred at (cu, cv, cz)."""
    v, f = frustum_mesh(0.0, 0.0, r, r, -0.02, 0.02, 18)
    w = np.c_[cu + v[:, 2], cv + v[:, 0], cz + v[:, 1]]  # a cyclic axis swap: a rotation, winding kept
    mesh(k, iid, w, f, "gray")


def dumbbell_rack(k: Kit, w: float = 1.2) -> int:
    """Two sloped tiers on a frame, each with dumbbells (two round heads on a handle)."""
    iid = k.new("gym_equipment", ("black", "gray"), "plain", "dumbbell rack")
    for u in (0.0, w - 0.05):
        k.box(iid, (u, 0.05, 0.0), (u + 0.05, 0.5, 0.05))
        k.box(iid, (u, 0.1, 0.05), (u + 0.05, 0.15, 0.8))
        k.box(iid, (u, 0.35, 0.05), (u + 0.05, 0.4, 0.55))
    for tier, (v, z) in enumerate(((0.12, 0.78), (0.37, 0.53))):
        k.box(iid, (0.05, v - 0.06, z - 0.04), (w - 0.05, v + 0.06, z))
        n = int((w - 0.1) // 0.2)
        for i in range(n):
            cu = 0.05 + (i + 0.5) * (w - 0.1) / n
            r = 0.045 + 0.006 * i + 0.01 * tier
            for dv in (-0.07, 0.07):
                mesh(k, iid, *_disc_along_v(cu, v + dv, z + r, r, 0.04), "black")
            mesh(k, iid, *_disc_along_v(cu, v, z + r, 0.015, 0.1), "silver")
    return iid


def _disc_along_v(cu: float, cv: float, cz: float, r: float, length: float
                  ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]:
    """A cylinder with its axis along local v, centred at (cu, cv, cz)."""
    v, f = frustum_mesh(0.0, 0.0, r, r, -length / 2, length / 2, 12)
    return np.c_[cu + v[:, 0], cv + v[:, 2], cz + v[:, 1]], f[:, ::-1]


def weight_bench(k: Kit) -> int:
    iid = k.new("seating", ("black", "red", "gray"), "fabric", "weight bench")
    k.box(iid, (0.0, 0.0, 0.38), (0.3, 1.2, 0.46))
    k.box(iid, (0.1, 0.1, 0.0), (0.2, 0.2, 0.38), "silver")
    k.box(iid, (0.1, 1.0, 0.0), (0.2, 1.1, 0.38), "silver")
    k.box(iid, (-0.1, 0.05, 0.0), (0.4, 0.15, 0.04), "silver")
    k.box(iid, (-0.1, 1.05, 0.0), (0.4, 1.15, 0.04), "silver")
    return iid


def yoga_mat(k: Kit, u0: float, v0: float) -> int:
    iid = k.new("gym_equipment", ("purple", "blue", "green", "pink", "black"), "carpet", "yoga mat")
    k.box(iid, (u0, v0, 0.0), (u0 + 0.62, v0 + 1.8, RUG_H), role="rug")
    return iid


# ---- game room, music --------------------------------------------------------------------------

def pool_table(k: Kit, w: float = 2.3, d: float = 1.3) -> int:
    """Slate bed with green cloth, cushion rails, six pockets, legs, and sixteen balls."""
    iid = k.new("table", ("brown", "black", "tan"), "wood", "pool table")
    h = 0.8
    k.box(iid, (0.0, 0.0, h - 0.17), (w, d, h - 0.05))
    k.box(iid, (0.1, 0.1, h - 0.05), (w - 0.1, d - 0.1, h - 0.03), "green")
    for r in ((0.0, 0.0, w, 0.1), (0.0, d - 0.1, w, d), (0.0, 0.1, 0.1, d - 0.1), (w - 0.1, 0.1, w, d - 0.1)):
        k.box(iid, (r[0], r[1], h - 0.05), (r[2], r[3], h))
    for pu in (0.1, w / 2, w - 0.1):
        for pv in (0.1, d - 0.1):
            cylinder(k, iid, pu, pv, 0.05, h - 0.07, h - 0.029, "black", 12)
    legs(k, iid, 0.1, 0.1, w - 0.1, d - 0.1, h - 0.17, 0.12)
    balls = k.new("objects", ("white",), "plain", "pool balls")
    rng = k.rng
    for _ in range(16):
        bu, bv = float(rng.uniform(0.2, w - 0.2)), float(rng.uniform(0.2, d - 0.2))
        mesh(k, balls, *sphere_mesh(bu, bv, h - 0.03 + 0.028, 0.028, 6, 10), _pick(k, BRIGHT))
    return iid


def ping_pong_table(k: Kit, w: float = 2.74, d: float = 1.52) -> int:
    iid = k.new("table", ("blue", "green"), "plain", "ping pong table")
    k.box(iid, (0.0, 0.0, 0.73), (w, d, 0.76))
    k.box(iid, (w / 2 - 0.005, -0.05, 0.76), (w / 2 + 0.005, d + 0.05, 0.91), "white")
    legs(k, iid, 0.3, 0.15, w - 0.3, d - 0.15, 0.73, 0.06, "black")
    return iid


def piano(k: Kit, w: float = 1.5) -> int:
    """An upright piano (its back on the wall): case, keybed with white and black keys, pedals."""
    iid = k.new("furniture", ("black", "brown", "white"), "wood", "piano")
    k.box(iid, (0.0, 0.0, 0.0), (w, 0.35, 1.25))
    for u in (0.0, w - 0.06):
        k.box(iid, (u, 0.35, 0.0), (u + 0.06, 0.62, 0.75))
    k.box(iid, (0.06, 0.35, 0.6), (w - 0.06, 0.62, 0.68))
    n = int((w - 0.12) // 0.0235)
    kw = (w - 0.12) / n
    for i in range(n):
        u = 0.06 + i * kw
        k.box(iid, (u + 0.001, 0.42, 0.68), (u + kw - 0.001, 0.6, 0.7), "white")
        if i % 7 not in (2, 6) and i < n - 1:
            k.box(iid, (u + kw * 0.65, 0.42, 0.7), (u + kw * 1.35, 0.52, 0.715), "black")
    k.box(iid, (0.06, 0.35, 1.0), (w - 0.06, 0.4, 1.2))
    for i in range(3):
        k.box(iid, (w / 2 - 0.12 + 0.09 * i, 0.35, 0.05), (w / 2 - 0.08 + 0.09 * i, 0.5, 0.07), "yellow")
    bench_ = k.new("stool", ("black", "brown"), "wood", "piano bench")
    k.box(bench_, (w / 2 - 0.35, 0.75, 0.46), (w / 2 + 0.35, 1.1, 0.52))
    legs(k, bench_, w / 2 - 0.33, 0.77, w / 2 + 0.33, 1.08, 0.46, 0.04)
    return iid


# ---- storage, entry, laundry -------------------------------------------------------------------

def shoe_rack(k: Kit, w: float) -> int:
    iid = k.new("shelving", ("brown", "white", "black", "tan"), "wood", "shoe rack")
    for z in (0.0, 0.22, 0.44):
        k.box(iid, (0.0, 0.0, z), (w, 0.32, z + 0.025))
    for u in (0.0, w - 0.025):
        k.box(iid, (u, 0.0, 0.025), (u + 0.025, 0.32, 0.44))
    shoes = k.new("objects", ("black", "brown", "white", "blue", "red"), "plain", "shoes")
    for z in (0.025, 0.245, 0.465):
        u = 0.05
        while u < w - 0.25 and k.rng.random() < 0.85:
            c = _pick(k, ("black", "brown", "white", "blue", "red", "gray"))
            for du in (0.0, 0.1):
                k.box(shoes, (u + du, 0.03, z), (u + du + 0.09, 0.29, z + 0.06), c)
                k.box(shoes, (u + du, 0.03, z + 0.06), (u + du + 0.09, 0.12, z + 0.1), c)
            u += 0.24
    return iid


def coat_rack(k: Kit) -> int:
    """A standing coat rack in a 0.5 m square with coats hung on it."""
    iid = k.new("shelving", ("brown", "black", "white"), "wood", "coat rack")
    cylinder(k, iid, 0.25, 0.25, 0.2, 0.0, 0.03, None, 16)
    cylinder(k, iid, 0.25, 0.25, 0.02, 0.03, 1.8, None, 8)
    for a in range(4):
        x, y = 0.25 + 0.1 * np.cos(a * np.pi / 2), 0.25 + 0.1 * np.sin(a * np.pi / 2)
        cylinder(k, iid, x, y, 0.015, 1.65, 1.7, None, 6)
    coats = k.new("clothes", ("black", "blue", "gray", "brown", "red", "beige"), "fabric", "clothes")
    for a in range(int(k.rng.integers(1, 4))):
        x, y = 0.25 + 0.12 * np.cos(a * np.pi / 2), 0.25 + 0.12 * np.sin(a * np.pi / 2)
        mesh(k, coats, *frustum_mesh(x, y, 0.1, 0.05, 0.85, 1.65, 10), _pick(k, ("black", "blue", "gray", "brown")))
    return iid


def laundry_basket(k: Kit, cu: float, cv: float) -> int:
    iid = k.new("clothes", ("white", "tan", "blue", "gray"), "plain", "laundry basket")
    mesh(k, iid, *frustum_mesh(cu, cv, 0.18, 0.22, 0.0, 0.5, 16))
    return iid


def ironing_board(k: Kit, w: float = 1.2) -> int:
    iid = k.new("furniture", ("blue", "white", "gray"), "fabric", "ironing board")
    k.box(iid, (0.0, 0.05, 0.85), (w, 0.4, 0.88))
    k.box(iid, (0.25, 0.2, 0.0), (0.3, 0.25, 0.85), "silver")
    k.box(iid, (w - 0.3, 0.2, 0.0), (w - 0.25, 0.25, 0.85), "silver")
    return iid


def pantry_shelves(k: Kit, w: float, d: float = 0.4, h: float = 2.0) -> int:
    """Five boards with jars, tins and boxes on them."""
    iid = k.new("shelving", ("white", "brown", "tan"), "wood", "pantry shelves")
    t = 0.025
    for u in (0.0, w - t):
        k.box(iid, (u, 0.0, 0.0), (u + t, d, h))
    zs = [0.05 + i * (h - 0.1) / 5 for i in range(6)]
    for z in zs:
        k.box(iid, (t, 0.0, z), (w - t, d, z + t))
    for z in zs[:-1]:
        if k.rng.random() < 0.5:
            jars(k, t, w - t, d / 2, z + t, "jar")
        else:
            boxes_row(k, t, w - t, 0.05, d - 0.05, z + t, 0.22)
    return iid


def wine_rack(k: Kit, w: float = 0.6, h: float = 1.0) -> int:
    """A lattice of cubbies (0.6 x 0.3 m face) with bottles lying in them, necks out."""
    iid = k.new("shelving", ("brown", "black", "tan"), "wood", "wine rack")
    t, cell = 0.02, 0.12
    for u in np.arange(0.0, w + 1e-9, cell):
        k.box(iid, (min(u, w - t), 0.0, 0.0), (min(u, w - t) + t, 0.3, h))
    for z in np.arange(0.0, h + 1e-9, cell):
        k.box(iid, (0.0, 0.0, min(z, h - t)), (w, 0.3, min(z, h - t) + t))
    bottles = k.new("objects", ("green", "brown", "black"), "plain", "bottles")
    for u in np.arange(cell / 2, w - cell / 2 + 1e-9, cell):
        for z in np.arange(cell / 2, h - cell / 2 + 1e-9, cell):
            if k.rng.random() < 0.7:
                mesh(k, bottles, *_disc_along_v(float(u), 0.14, float(z), 0.035, 0.26), _pick(k, ("green", "brown", "black")))
    return iid


def bar_counter(k: Kit, w: float) -> int:
    """A bar: counter body, overhanging top at 1.05 m, bottles on a back shelf."""
    iid = k.new("counter", ("brown", "black", "white", "gray"), "wood", "bar counter")
    k.box(iid, (0.0, 0.0, 0.0), (w, 0.5, 1.0))
    k.box(iid, (-0.02, 0.0, 1.0), (w + 0.02, 0.62, 1.05))
    bottles = k.new("objects", ("green", "brown", "white"), "plain", "bottles")
    u = 0.1
    while u < w - 0.1:
        cylinder(k, bottles, u, 0.2, 0.035, 1.05, 1.3, _pick(k, ("green", "brown", "white", "red")), 10)
        u += float(k.rng.uniform(0.12, 0.3))
    return iid


# ---- outdoors --------------------------------------------------------------------------------

def grill(k: Kit) -> int:
    iid = k.new("appliances", ("black", "silver", "red"), "plain", "grill")
    legs(k, iid, 0.0, 0.0, 0.7, 0.5, 0.6, 0.04, "black")
    k.box(iid, (0.0, 0.0, 0.6), (0.7, 0.5, 0.85))
    k.box(iid, (0.02, 0.02, 0.85), (0.68, 0.48, 1.0))
    k.box(iid, (0.25, 0.48, 0.92), (0.45, 0.52, 0.95), "black")
    return iid


def planter(k: Kit, w: float, d: float) -> int:
    """A long outdoor planter box with shrubs in it."""
    iid = k.new("plant", ("green",), "plain", "planter")
    k.box(iid, (0.0, 0.0, 0.0), (w, d, 0.45), _pick(k, ("gray", "brown", "white", "black")))
    n = max(1, int(w // 0.35))
    for i in range(n):
        cu = (i + 0.5) * w / n
        r = min(d, w / n) * 0.45
        mesh(k, iid, *sphere_mesh(cu, d / 2, 0.45 + r * 0.8, r, 5, 9), "green")
    return iid


def patio_set(k: Kit, r: float = 0.5) -> int:
    """A round patio table at the centre of a (2r + 1.1)-square group, with four chairs round it."""
    c = r + 0.55
    iid = round_table(k, c, c, r, 0.74, "patio table")
    for cu, cv, back in ((c, 0.27, "-v"), (c, 2 * c - 0.27, "+v"), (0.27, c, "-u"), (2 * c - 0.27, c, "+u")):
        chair(k, cu, cv, back, colors=("white", "black", "gray", "brown"), name="patio chair")
    return iid


def potted_plant(k: Kit, cu: float, cv: float, size: float) -> int:
    """A round pot with a tall, leafy crown of spheres; footprint `size` across."""
    iid = k.new("plant", ("green",), "plain", "potted plant")
    pot = _pick(k, ("white", "brown", "gray", "orange", "black", "cream"))
    ph = 0.25 + 0.25 * size
    mesh(k, iid, *frustum_mesh(cu, cv, size * 0.3, size * 0.38, 0.0, ph, 18), pot)
    cylinder(k, iid, cu, cv, 0.015, ph, ph + 0.3 * size, "brown", 6)
    for _ in range(6):
        rr = float(k.rng.uniform(0.22, 0.32)) * size
        x = float(k.rng.uniform(cu - size / 2 + rr, cu + size / 2 - rr))
        y = float(k.rng.uniform(cv - size / 2 + rr, cv + size / 2 - rr))
        z = ph + float(k.rng.uniform(0.3, 1.2)) * size
        leaf = LEAF_GREENS[int(k.rng.integers(len(LEAF_GREENS)))]
        mesh(k, iid, *sphere_mesh(x, y, z, rr, 6, 10), leaf)
    return iid


__all__ = ["RUG_H", "mesh", "table"]
