"""Small hand-built scenes with known geometry, for tests, benchmarks and the demo.

Frames: internal z-up, metres. Floor surfaces are at z = floor height; slabs are
0.1 m thick below it; walls are 0.1 m thick.
"""

from __future__ import annotations

from hsgm.scenes.builder import SceneBuilder
from hsgm.scenes.model import Scene

WALL_T = 0.1
WALL_H = 2.5


def _slab(b: SceneBuilder, iid: int, x0: float, y0: float, x1: float, y1: float, z: float) -> None:
    b.add_box(iid, (x0, y0, z - 0.1), (x1, y1, z))


def _walls_around(b: SceneBuilder, iid: int, x0: float, y0: float, x1: float, y1: float, z: float = 0.0, h: float = WALL_H) -> None:
    """Four walls whose inner faces are the rectangle [x0, x1] x [y0, y1]."""
    t = WALL_T
    b.add_box(iid, (x0 - t, y0 - t, z), (x1 + t, y0, z + h))
    b.add_box(iid, (x0 - t, y1, z), (x1 + t, y1 + t, z + h))
    b.add_box(iid, (x0 - t, y0, z), (x0, y1, z + h))
    b.add_box(iid, (x1, y0, z), (x1 + t, y1, z + h))


def add_table(b: SceneBuilder, room: int, x: float, y: float, sx: float, sy: float, top_z: float, color: str = "brown") -> int:
    """A table: a 4 cm top at `top_z` on four 5 cm legs; free space underneath."""
    iid = b.new_instance("table", room, color, "wood")
    b.add_box(iid, (x - sx / 2, y - sy / 2, top_z - 0.04), (x + sx / 2, y + sy / 2, top_z))
    for dx in (-1, 1):
        for dy in (-1, 1):
            cx, cy = x + dx * (sx / 2 - 0.05), y + dy * (sy / 2 - 0.05)
            b.add_box(iid, (cx - 0.025, cy - 0.025, 0.0), (cx + 0.025, cy + 0.025, top_z - 0.04))
    return iid


def add_chair(b: SceneBuilder, room: int, x: float, y: float, color: str = "black") -> int:
    """A 0.45 m chair: seat at 0.45 m, back on the +y side, four legs."""
    iid = b.new_instance("chair", room, color, "plain")
    s = 0.225
    b.add_box(iid, (x - s, y - s, 0.42), (x + s, y + s, 0.47))
    b.add_box(iid, (x - s, y + s - 0.05, 0.47), (x + s, y + s, 0.95))
    for dx in (-1, 1):
        for dy in (-1, 1):
            cx, cy = x + dx * (s - 0.03), y + dy * (s - 0.03)
            b.add_box(iid, (cx - 0.02, cy - 0.02, 0.0), (cx + 0.02, cy + 0.02, 0.42))
    return iid


def box_room(width: float = 4.0, depth: float = 3.0, height: float = WALL_H, ceiling: bool = True) -> Scene:
    """One empty room, interior [0, width] x [0, depth], floor at z = 0."""
    b = SceneBuilder("box_room")
    b.add_floor(0.0, height)
    room = b.add_room("living room", 0, [[0.0, 0.0], [width, 0.0], [width, depth], [0.0, depth]])
    floor = b.new_instance("floor", room, "beige", "wood")
    wall = b.new_instance("wall", room, "white", "plain")
    _slab(b, floor, -WALL_T, -WALL_T, width + WALL_T, depth + WALL_T, 0.0)
    _walls_around(b, wall, 0.0, 0.0, width, depth, 0.0, height)
    if ceiling:
        ceil = b.new_instance("ceiling", room, "white", "plain")
        b.add_box(ceil, (-WALL_T, -WALL_T, height), (width + WALL_T, depth + WALL_T, height + 0.1))
    return b.build()


def two_room_house() -> Scene:
    """Two 4 x 4 m rooms side by side, joined by a 1.0 m doorway, with furniture.

    Room 0 (living room): x in [0, 3.95]; room 1 (kitchen): x in [4.05, 8].
    The partition wall x in [3.95, 4.05] has a doorway at y in [1.5, 2.5].
    """
    b = SceneBuilder("two_room_house")
    b.add_floor(0.0, WALL_H)
    living = b.add_room("living room", 0, [[0.0, 0.0], [3.95, 0.0], [3.95, 4.0], [0.0, 4.0]])
    kitchen = b.add_room("kitchen", 0, [[4.05, 0.0], [8.0, 0.0], [8.0, 4.0], [4.05, 4.0]])
    floor = b.new_instance("floor", None, "beige", "wood")
    wall = b.new_instance("wall", None, "white", "plain")
    ceil = b.new_instance("ceiling", None, "white", "plain")
    _slab(b, floor, -WALL_T, -WALL_T, 8 + WALL_T, 4 + WALL_T, 0.0)
    _walls_around(b, wall, 0.0, 0.0, 8.0, 4.0)
    b.add_box(wall, (3.95, 0.0, 0.0), (4.05, 1.5, WALL_H))
    b.add_box(wall, (3.95, 2.5, 0.0), (4.05, 4.0, WALL_H))
    b.add_box(wall, (3.95, 1.5, 2.1), (4.05, 2.5, WALL_H))  # lintel over the doorway
    b.add_box(ceil, (-WALL_T, -WALL_T, WALL_H), (8 + WALL_T, 4 + WALL_T, WALL_H + 0.1))
    b.add_doorway((4.0, 2.0), 1.0, 0, (living, kitchen), axis="y")
    sofa = b.new_instance("sofa", living, "gray", "fabric")
    b.add_box(sofa, (0.3, 3.1, 0.0), (2.3, 3.95, 0.45))
    b.add_box(sofa, (0.3, 3.75, 0.45), (2.3, 3.95, 0.85))
    add_table(b, living, 1.3, 1.2, 1.2, 0.7, 0.75, "brown")
    add_chair(b, living, 1.3, 0.35, "black")
    counter = b.new_instance("counter", kitchen, "white", "stone")
    b.add_box(counter, (6.0, 3.4, 0.0), (8.0, 4.0, 0.9))
    fridge = b.new_instance("appliances", kitchen, "silver", "plain")
    b.add_box(fridge, (7.3, 0.0, 0.0), (8.0, 0.7, 1.8))
    plant = b.new_instance("plant", kitchen, "green", "plain")
    b.add_box(plant, (4.3, 3.5, 0.0), (4.6, 3.8, 0.4))
    b.add_box(plant, (4.2, 3.4, 0.4), (4.7, 3.9, 1.0))
    return b.build()


def l_corridor(width: float = 1.2, leg: float = 6.0) -> Scene:
    """An L-shaped corridor: leg A along +x (y in [0, width]), leg B along +y (x in [leg - width, leg])."""
    b = SceneBuilder("l_corridor")
    b.add_floor(0.0, WALL_H)
    b.add_room("hallway", 0, [[0.0, 0.0], [leg, 0.0], [leg, leg], [leg - width, leg], [leg - width, width], [0.0, width]])
    floor = b.new_instance("floor", 0, "gray", "tiles")
    wall = b.new_instance("wall", 0, "white", "plain")
    t = WALL_T
    _slab(b, floor, -t, -t, leg + t, width + t, 0.0)
    _slab(b, floor, leg - width - t, width + t, leg + t, leg + t, 0.0)
    b.add_box(wall, (-t, -t, 0), (leg + t, 0, WALL_H))  # outer south
    b.add_box(wall, (leg, 0, 0), (leg + t, leg + t, WALL_H))  # outer east
    b.add_box(wall, (-t, 0, 0), (0, width + t, WALL_H))  # west end
    b.add_box(wall, (-t, width, 0), (leg - width, width + t, WALL_H))  # inner north of leg A
    b.add_box(wall, (leg - width - t, width, 0), (leg - width, leg + t, WALL_H))  # inner west of leg B
    b.add_box(wall, (leg - width - t, leg, 0), (leg, leg + t, WALL_H))  # north end
    return b.build()


def staircase(rise: float = 0.18, run: float = 0.28, steps: int = 16, width: float = 1.2) -> Scene:
    """Two 4 x 3 m slabs joined by a straight staircase along +x (no walls, no ceiling).

    Lower floor z = 0, x in [0, 4]; stairs x in [4, 4 + steps * run]; upper floor
    z = steps * rise beyond. The stairs' width is centred on y = 1.5.
    """
    b = SceneBuilder("staircase")
    top = steps * rise
    x_top = 4.0 + steps * run
    b.add_floor(0.0, top)
    b.add_floor(top, 2.5)
    lower = b.add_room("hallway", 0, [[0, 0], [4, 0], [4, 3], [0, 3]])
    upper = b.add_room("landing", 1, [[x_top, 0], [x_top + 4, 0], [x_top + 4, 3], [x_top, 3]])
    f0 = b.new_instance("floor", lower, "beige", "wood")
    f1 = b.new_instance("floor", upper, "beige", "wood")
    st = b.new_instance("stairs", None, "brown", "wood")
    _slab(b, f0, 0.0, 0.0, 4.0, 3.0, 0.0)
    _slab(b, f1, x_top, 0.0, x_top + 4.0, 3.0, top)
    y0, y1 = 1.5 - width / 2, 1.5 + width / 2
    for k in range(steps):
        x0 = 4.0 + k * run
        b.add_box(st, (x0, y0, 0.0 if k == 0 else (k) * rise - 0.1), (x0 + run, y1, (k + 1) * rise))
    b.metadata["stairs"] = {"x0": 4.0, "x1": x_top, "rise": rise, "run": run, "top": top}
    return b.build()


SAMPLES = {
    "box_room": box_room,
    "two_room_house": two_room_house,
    "l_corridor": l_corridor,
    "staircase": staircase,
}


def sample(name: str) -> Scene:
    """A built-in sample scene by name."""
    from hsgm.errors import SceneError

    if name not in SAMPLES:
        raise SceneError(f"unknown sample scene '{name}'; known: {', '.join(SAMPLES)}")
    return SAMPLES[name]()


__all__ = ["SAMPLES", "add_chair", "add_table", "box_room", "l_corridor", "sample", "staircase", "two_room_house"]
