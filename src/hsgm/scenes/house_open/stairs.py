"""Stairs of the open style: straight, L-shaped (quarter landing) and U-shaped (half landing).

Plan frame, metres. A stair hall is a rectangle whose south side (smaller y) is a
wall; the first flight runs along that wall, climbing towards +x (or -x when
mirrored). Every riser is `rise` high; the steps are solid from the lower floor up,
so nothing walks under them. The upper floor gets a hole over the whole stair
footprint, railed on every edge that is neither a wall nor the arrival edge.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hsgm.scenes.house.config import HouseConfig
from hsgm.scenes.house.parts import Canvas, Rect, rect_union_outline
from hsgm.scenes.house.stairs import RAIL_H, RAIL_T, _sloped_bar, level_railing

SHAPES = ("straight", "L", "U")
APPROACH = 1.0  # clear floor before the first step and after the last (m)
GAP = 0.1  # balustrade between the two flights of a U stair (m)


@dataclass(frozen=True)
class Flight:
    """Treads `first`..`first + treads - 1` (riser counts, 1 = lowest) climbing along `axis` by `sign`."""

    rect: Rect
    axis: str
    sign: int
    first: int
    treads: int
    run: float

    def tread(self, j: int) -> Rect:
        """Footprint of the j-th tread of this flight (0-based from its foot)."""
        r = self.rect
        if self.axis == "x":
            a = r.x0 + j * self.run if self.sign > 0 else r.x1 - (j + 1) * self.run
            return Rect(a, r.y0, a + self.run, r.y1)
        a = r.y0 + j * self.run if self.sign > 0 else r.y1 - (j + 1) * self.run
        return Rect(r.x0, a, r.x1, a + self.run)


@dataclass(frozen=True)
class StairDesign:
    """A stair in a hall: flights, the landing between them, and where one gets on and off (plan frame)."""

    shape: str
    hall: Rect
    flights: tuple[Flight, ...]
    landing: Rect | None
    risers: int
    rise: float
    run: float
    width: float
    bottom: tuple[float, float]  # on the lower floor, half the approach before the first step
    top: tuple[float, float]  # on the upper floor, half the approach past the last step
    arrival: tuple[tuple[float, float], tuple[float, float]]  # the hole's edge one steps off at

    @property
    def footprint(self) -> tuple[Rect, ...]:
        """The rectangles the stair covers (and the upper floor's hole)."""
        extra = (self.landing,) if self.landing is not None else ()
        gap = (self._gap,) if self.shape == "U" else ()
        return tuple(f.rect for f in self.flights) + extra + gap

    @property
    def bounds(self) -> Rect:
        rs = self.footprint
        return Rect(min(r.x0 for r in rs), min(r.y0 for r in rs), max(r.x1 for r in rs), max(r.y1 for r in rs))

    @property
    def _gap(self) -> Rect:
        a, b = self.flights
        return Rect(max(a.rect.x0, b.rect.x0), a.rect.y1, min(a.rect.x1, b.rect.x1), b.rect.y0)

    @property
    def landing_height(self) -> float:
        """Landing top above the lower floor (m); 0 without a landing."""
        return (self.flights[0].first + self.flights[0].treads) * self.rise if self.landing is not None else 0.0


def risers_for(cfg: HouseConfig) -> int:
    return math.ceil(cfg.storey_height / cfg.stair_max_rise - 1e-9)


def hall_size(cfg: HouseConfig, shape: str) -> tuple[float, float]:
    """Smallest hall (along x, along y) on wall centre lines that holds a stair of `shape` (m)."""
    t, w, run = cfg.wall_thickness, cfg.stair_width, cfg.stair_run
    n = risers_for(cfg) - 1  # tread tops below the upper floor
    if shape == "straight":
        return (round(t + 2 * APPROACH + n * run + 0.02, 2), round(t + w + 1.3, 2))
    n1 = (n - 1) // 2
    if shape == "L":
        n2 = n - 1 - n1
        # the second flight climbs across the hall: leave APPROACH of floor past its top, so the
        # hall's two sides (the lower flight's side and the far side) stay joined on the floor
        return (round(t + APPROACH + n1 * run + w + 0.02, 2), round(t / 2 + w + n2 * run + APPROACH, 2))
    return (round(t + APPROACH + n1 * run + w + 0.02, 2), round(t + 2 * w + GAP + APPROACH, 2))


def design_stairs(cfg: HouseConfig, hall: Rect, shape: str, mirrored: bool) -> StairDesign:
    """The stair of `shape` in `hall`, its first flight along the hall's south wall."""
    half, w, run = cfg.wall_thickness / 2, cfg.stair_width, cfg.stair_run
    risers = risers_for(cfg)
    rise = cfg.storey_height / risers
    n = risers - 1
    y0, x0 = hall.y0 + half, hall.x0 + half + APPROACH
    if shape == "straight":
        f1 = Flight(Rect(x0, y0, x0 + n * run, y0 + w), "x", 1, 1, n, run)
        flights: tuple[Flight, ...] = (f1,)
        landing = None
        top = (f1.rect.x1 + APPROACH / 2, y0 + w / 2)
        arrival = ((f1.rect.x1, y0), (f1.rect.x1, y0 + w))
    else:
        n1 = (n - 1) // 2
        n2 = n - 1 - n1
        f1 = Flight(Rect(x0, y0, x0 + n1 * run, y0 + w), "x", 1, 1, n1, run)
        e = f1.rect.x1
        if shape == "L":
            landing = Rect(e, y0, e + w, y0 + w)
            f2 = Flight(Rect(e, y0 + w, e + w, y0 + w + n2 * run), "y", 1, n1 + 2, n2, run)
            top = (e + w / 2, f2.rect.y1 + APPROACH / 2)
            arrival = ((e, f2.rect.y1), (e + w, f2.rect.y1))
        else:
            landing = Rect(e, y0, e + w, y0 + 2 * w + GAP)
            f2 = Flight(Rect(e - n2 * run, y0 + w + GAP, e, y0 + 2 * w + GAP), "x", -1, n1 + 2, n2, run)
            top = (f2.rect.x0 - APPROACH / 2, f2.rect.y0 + w / 2)
            arrival = ((f2.rect.x0, f2.rect.y0), (f2.rect.x0, f2.rect.y1))
        flights = (f1, f2)
    bottom = (x0 - APPROACH / 2, y0 + w / 2)
    flights = tuple(Flight(_snap(f.rect), f.axis, f.sign, f.first, f.treads, f.run) for f in flights)
    landing = _snap(landing) if landing is not None else None
    design = StairDesign(shape, hall, flights, landing, risers, rise, run, w, bottom, top, arrival)
    return _mirror(design) if mirrored else design


def _snap(r: Rect) -> Rect:
    """Round to 1 um so rectangles that meet share coordinates exactly."""
    return Rect(round(r.x0, 6), round(r.y0, 6), round(r.x1, 6), round(r.y1, 6))


def _mirror(d: StairDesign) -> StairDesign:
    """The same stair reflected across the hall's vertical centre line (climbing towards -x)."""
    c = d.hall.x0 + d.hall.x1

    def r(q: Rect) -> Rect:
        return Rect(c - q.x1, q.y0, c - q.x0, q.y1)

    def p(q: tuple[float, float]) -> tuple[float, float]:
        return (c - q[0], q[1])

    flights = tuple(Flight(r(f.rect), f.axis, -f.sign if f.axis == "x" else f.sign, f.first, f.treads, f.run)
                    for f in d.flights)
    landing = r(d.landing) if d.landing is not None else None
    return StairDesign(d.shape, d.hall, flights, landing, d.risers, d.rise, d.run, d.width,
                       p(d.bottom), p(d.top), (p(d.arrival[0]), p(d.arrival[1])))


def build_open_stairs(canvas: Canvas, d: StairDesign, z0: float, rooms: tuple[int, int], color: str,
                      walls: tuple[tuple[Rect, ...], tuple[Rect, ...]]) -> None:
    """Solid treads and landing, balustrades on the open sides, railing round the upper hole.

    `rooms` are the lower and upper room ids; `walls` the plan rectangles of wall on the
    lower and the upper storey along which no balustrade or railing is needed.
    """
    lower_room, upper_room = rooms
    wall_faces, upper_faces = walls
    steps = canvas.instance("stairs", lower_room, color, "wood", "stairs")
    for f in d.flights:
        for j in range(f.treads):
            t = f.tread(j)
            canvas.box(steps, (t.x0, t.y0, z0), (t.x1, t.y1, z0 + (f.first + j) * d.rise), "structure")
    if d.landing is not None:
        lr = d.landing
        canvas.box(steps, (lr.x0, lr.y0, z0), (lr.x1, lr.y1, z0 + d.landing_height), "structure")
    rail = canvas.instance("railing", lower_room, "black", "plain", "railing")
    for f in d.flights:
        for side in _open_sides(f, d, wall_faces):
            _flight_balustrade(canvas, rail, f, side, z0, d.rise)
    if d.shape == "U":
        _centre_wall(canvas, rail, d, z0)
    upper = canvas.instance("railing", upper_room, "black", "plain", "railing")
    _hole_railing(canvas, upper, d, z0 + d.risers * d.rise, upper_faces)


def _open_sides(f: Flight, d: StairDesign, walls: tuple[Rect, ...]) -> list[str]:
    """Long sides of a flight ("lo" / "hi" across it) that face neither a wall nor the U's centre wall."""
    r = f.rect
    edges = {"lo": Rect(r.x0, r.y0 - 0.02, r.x1, r.y0), "hi": Rect(r.x0, r.y1, r.x1, r.y1 + 0.02)} if f.axis == "x" \
        else {"lo": Rect(r.x0 - 0.02, r.y0, r.x0, r.y1), "hi": Rect(r.x1, r.y0, r.x1 + 0.02, r.y1)}
    blocked = list(walls) + ([d._gap] if d.shape == "U" else []) + ([d.landing] if d.landing is not None else [])
    return [s for s, e in edges.items() if not any(_touches(e, b) for b in blocked) and not _inside_footprint(e, d, f)]


def _touches(a: Rect, b: Rect) -> bool:
    return a.overlaps(b.shrink(-0.005), tol=0.01)


def _inside_footprint(edge: Rect, d: StairDesign, own: Flight) -> bool:
    return any(edge.overlaps(o.rect, tol=0.01) for o in d.flights if o is not own)


def _flight_balustrade(canvas: Canvas, iid: int, f: Flight, side: str, z0: float, rise: float) -> None:
    """A post on every other tread along one long side and a sloped rail on the posts."""
    across = (f.rect.y0, f.rect.y0 + RAIL_T) if side == "lo" else (f.rect.y1 - RAIL_T, f.rect.y1)
    if f.axis == "y":
        across = (f.rect.x0, f.rect.x0 + RAIL_T) if side == "lo" else (f.rect.x1 - RAIL_T, f.rect.x1)
    ends = []
    for j in range(f.treads):
        t = f.tread(j)
        z = z0 + (f.first + j) * rise
        c = 0.5 * (t.x0 + t.x1) if f.axis == "x" else 0.5 * (t.y0 + t.y1)
        if j % 2 == 0 or j == f.treads - 1:
            lo, hi = _post(f.axis, c, across, z)
            canvas.box(iid, lo, hi, "structure")
        ends.append((c, z + RAIL_H))
    (ca, za), (cb, zb) = ends[0], ends[-1]
    if abs(cb - ca) < 1e-6:
        return
    v, faces = _sloped_bar(ca, cb, za, zb, across[0], across[1], RAIL_T)
    if f.axis == "y":
        v = v[:, [1, 0, 2]]
        faces = faces[:, ::-1]
    canvas.mesh(iid, v, faces, role="structure")


def _post(axis: str, c: float, across: tuple[float, float], z: float
          ) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    if axis == "x":
        return (c - RAIL_T / 2, across[0], z), (c + RAIL_T / 2, across[1], z + RAIL_H)
    return (across[0], c - RAIL_T / 2, z), (across[1], c + RAIL_T / 2, z + RAIL_H)


def _centre_wall(canvas: Canvas, iid: int, d: StairDesign, z0: float) -> None:
    """The U's wall between its flights, stepping up with the higher flight to rail height."""
    g = d._gap
    f2 = d.flights[1]
    for j in range(f2.treads):
        t = f2.tread(j)
        x0, x1 = max(t.x0, g.x0), min(t.x1, g.x1)
        if x1 - x0 < 1e-6:
            continue
        top = z0 + (f2.first + j) * d.rise + RAIL_H
        canvas.box(iid, (x0, g.y0, z0), (x1, g.y1, top), "structure")


def _hole_railing(canvas: Canvas, iid: int, d: StairDesign, top: float, walls: tuple[Rect, ...]) -> None:
    """Rails (top and knee rail, posts <= 0.9 m apart) along the hole's free edges on the upper floor."""
    poly = rect_union_outline(list(d.footprint))
    a0, a1 = np.array(d.arrival[0]), np.array(d.arrival[1])
    for i in range(len(poly)):
        p, q = poly[i], poly[(i + 1) % len(poly)]
        for s, e in _free_pieces(p, q, a0, a1):
            r = _edge_band(s, e, poly)
            if any(_touches(r, b) for b in walls):
                continue
            level_railing(canvas, iid, r, top)


def _free_pieces(p: np.ndarray, q: np.ndarray, a0: np.ndarray, a1: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """The edge p-q less the arrival edge a0-a1 where they lie on one line."""
    d = q - p
    length = float(np.linalg.norm(d))
    u = d / length
    def cross(w: np.ndarray) -> float:
        return float(u[0] * w[1] - u[1] * w[0])

    on_line = abs(cross(a0 - p)) < 1e-6 and abs(cross(a1 - p)) < 1e-6
    if not on_line:
        return [(p, q)]
    s0, s1 = sorted((float(np.dot(a0 - p, u)), float(np.dot(a1 - p, u))))
    out = []
    if s0 > 1e-6:
        out.append((p, p + u * min(s0, length)))
    if s1 < length - 1e-6:
        out.append((p + u * max(s1, 0.0), q))
    return [(a, b) for a, b in out if np.linalg.norm(b - a) > 0.05]


def _edge_band(s: np.ndarray, e: np.ndarray, poly: np.ndarray) -> Rect:
    """A RAIL_T-thick strip along an outline edge, on the outside (the upper floor's side)."""
    d = (e - s) / np.linalg.norm(e - s)
    out = np.array([d[1], -d[0]])  # right of a counter-clockwise edge is outside
    c = np.stack([s, e, s + out * RAIL_T, e + out * RAIL_T])
    lo, hi = c.min(axis=0), c.max(axis=0)
    return Rect(float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))


def stairs_metadata(canvas: Canvas, d: StairDesign, z0: float, lower_floor: int) -> dict[str, object]:
    """World-frame record of the stair, in the spine style's keys plus `shape`, `flights`, `landing`."""
    t = canvas.transform

    def r(*xs: float) -> list[float]:
        return [round(float(x), 4) + 0.0 for x in xs]

    def corners(q: Rect) -> list[list[float]]:
        w = canvas.world_rect(q)
        return [r(w.x0, w.y0), r(w.x1, w.y0), r(w.x1, w.y1), r(w.x0, w.y1)]

    def direction(f: Flight) -> list[float]:
        v = (float(f.sign), 0.0) if f.axis == "x" else (0.0, float(f.sign))
        return r(*t.point(*v))

    top_z = z0 + d.risers * d.rise
    b, u = t.point(*d.bottom), t.point(*d.top)
    return {
        "floors": [lower_floor, lower_floor + 1], "shape": d.shape,
        "footprint": corners(d.bounds), "hall": corners(d.hall),
        "bottom": r(b[0], b[1], z0), "top": r(u[0], u[1], top_z),
        "direction": direction(d.flights[0]), "risers": d.risers, "rise": round(d.rise, 6), "run": d.run,
        "width": round(d.width, 4),
        "flights": [{"footprint": corners(f.rect), "direction": direction(f), "steps": f.treads,
                     "first_riser": f.first} for f in d.flights],
        "landing": None if d.landing is None else {"footprint": corners(d.landing),
                                                     "height": round(z0 + d.landing_height, 6)},
    }
