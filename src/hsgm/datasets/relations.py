"""Geometric facts a human-style instruction may state, computed from a scene (internal z-up, m).

`SceneFacts` holds a scene's nameable landmarks (objects, and the structure people
point at), their boxes, rooms and doorways. Each relation here is a predicate on
that geometry: the chairs round a table, an object between two others, the end of a
hallway, the n-th door on one side of a walk, the object that tells a room apart.
Instructions state a relation only when its function says it holds.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from hsgm.datasets.route import Landmark, box_distance_xy, landmarks, same_level
from hsgm.scenes.categories import STRUCTURE
from hsgm.scenes.model import Doorway, Room, Scene
from hsgm.types import FloatArray

CHAIR_RING_M = 0.45  # a chair whose box is this close to a table's box belongs to it
BETWEEN_T = (0.2, 0.8)  # the projection onto A-B lies in this part of the segment
BETWEEN_OFFSET_M = 0.6  # and this close to the segment (m)
BETWEEN_SPAN_M = (1.0, 5.0)  # A and B are this far apart (centres, m)
END_ZONE_M = 1.6  # within this of a hallway's end (along its long axis) is "at the end"
WIDE_OPENING_M = 1.8  # a doorway at least this wide is an open-plan opening, not a door
FLAT = frozenset({"picture", "mirror", "cushion", "towel", "curtain", "lighting", "board_panel", "objects", "clothes"})
ANCHOR_MIN_M = 0.5  # a thing something stands "between" is at least this big (largest extent)


@dataclass(frozen=True)
class SceneFacts:
    """A scene's landmarks (K), their boxes (K x 2 x 3), rooms by id and doorways."""

    scene: Scene
    items: tuple[Landmark, ...]
    boxes: FloatArray
    rooms: Mapping[int, Room]
    doorways: tuple[Doorway, ...]

    @classmethod
    def from_scene(cls, scene: Scene) -> SceneFacts:
        items, boxes = landmarks(scene, structure=True)
        return cls(scene, tuple(items), boxes, {r.id: r for r in scene.rooms}, scene.doorways)

    def index(self, lm: Landmark) -> int:
        return next(k for k, it in enumerate(self.items) if it.instance_id == lm.instance_id)

    def box(self, lm: Landmark) -> FloatArray:
        return np.asarray(self.boxes[self.index(lm)])

    def centre(self, lm: Landmark) -> FloatArray:
        return np.asarray(self.box(lm).mean(axis=0))

    def in_room(self, room_id: int | None) -> list[int]:
        """Indices of the landmarks standing in room `room_id`."""
        return [k for k, it in enumerate(self.items) if room_id is not None and it.room_id == room_id]


def kind_of(lm: Landmark) -> str:
    """What a name tells apart: the fine-grained name if any, else the category."""
    return lm.name or lm.category


def chairs_around(facts: SceneFacts, table: Landmark) -> int:
    """Chairs in the table's room whose boxes come within `CHAIR_RING_M` of its box."""
    if table.category != "table":
        return 0
    box = facts.box(table)
    n = 0
    for k in facts.in_room(table.room_id):
        it = facts.items[k]
        if it.category != "chair":
            continue
        gap = _box_gap(box, facts.boxes[k])
        n += int(gap < CHAIR_RING_M)
    return n


def _box_gap(a: FloatArray, b: FloatArray) -> float:
    """Horizontal gap between two boxes (0 when they overlap in xy)."""
    gap = np.maximum(np.maximum(a[0, :2] - b[1, :2], b[0, :2] - a[1, :2]), 0.0)
    return float(np.linalg.norm(gap))


def between(p: FloatArray, a: FloatArray, b: FloatArray) -> bool:
    """Whether xy point `p` lies between centres `a` and `b` (inner part of the segment, close to it)."""
    ab = b[:2] - a[:2]
    span = float(np.linalg.norm(ab))
    if not BETWEEN_SPAN_M[0] <= span <= BETWEEN_SPAN_M[1]:
        return False
    t = float(np.dot(p[:2] - a[:2], ab) / span**2)
    offset = float(np.linalg.norm(p[:2] - (a[:2] + t * ab)))
    return BETWEEN_T[0] <= t <= BETWEEN_T[1] and offset <= BETWEEN_OFFSET_M


def pairs_around(
    facts: SceneFacts, p: FloatArray, room_id: int | None, exclude: int | None = None
) -> list[tuple[Landmark, Landmark]]:
    """Pairs of landmarks of different kinds in `room_id` that `p` lies between (closest pair first)."""
    ks = [
        k
        for k in facts.in_room(room_id)
        if facts.items[k].instance_id != exclude
        and facts.items[k].category not in FLAT
        and facts.items[k].size_m >= ANCHOR_MIN_M
    ]
    level = same_level(np.asarray(p, dtype=np.float64)[None], facts.boxes)[0] if len(facts.items) else []
    centres = facts.boxes.mean(axis=1)
    found: list[tuple[float, Landmark, Landmark]] = []
    for i, ka in enumerate(ks):
        for kb in ks[i + 1 :]:
            a, b = facts.items[ka], facts.items[kb]
            if kind_of(a) == kind_of(b) or not (level[ka] and level[kb]):
                continue
            if between(p, centres[ka], centres[kb]):
                found.append((float(np.linalg.norm(centres[ka, :2] - centres[kb, :2])), a, b))
    return [(a, b) for _, a, b in sorted(found, key=lambda x: x[0])]


def long_axis(room: Room) -> tuple[int, float, float]:
    """The axis (0: x, 1: y) along which the room's footprint is longest, and its extent (m)."""
    lo, hi = room.polygon.min(axis=0), room.polygon.max(axis=0)
    axis = int(np.argmax(hi - lo))
    return axis, float(lo[axis]), float(hi[axis])


def at_hallway_end(room: Room, p: FloatArray, heading: FloatArray) -> bool:
    """Whether `p` is at the end of hallway `room` that a walk along `heading` (xy) runs towards.

    The hallway must be at least twice as long as it is wide, and the walk must run
    along its long axis (within 45 deg).
    """
    lo, hi = room.polygon.min(axis=0), room.polygon.max(axis=0)
    ext = hi - lo
    axis, a, b = long_axis(room)
    if ext[axis] < 2.0 * ext[1 - axis] or ext[axis] < 3.0:
        return False
    h = np.asarray(heading[:2], dtype=np.float64)
    norm = float(np.linalg.norm(h))
    if norm < 1e-9 or abs(h[axis]) / norm < np.cos(np.radians(45.0)):
        return False
    end = b if h[axis] > 0 else a
    return abs(float(p[axis]) - end) <= END_ZONE_M


def doorway_between(facts: SceneFacts, a: int | None, b: int | None, near: FloatArray) -> Doorway | None:
    """The doorway joining rooms `a` and `b` nearest `near` (xy), if any."""
    cands = [d for d in facts.doorways if a is not None and b is not None and set(d.rooms) == {a, b}]
    if not cands:
        return None
    return min(cands, key=lambda d: float(np.linalg.norm(d.center - near[:2])))


def door_ordinal(facts: SceneFacts, hall: Room, entry: FloatArray, door: Doorway) -> tuple[int, str] | None:
    """(n, side) when `door` is the n-th door on its side of hallway `hall`, walking from `entry` (xy).

    Walking goes along the hallway's long axis towards `door`; the doors counted are the
    narrow ones (not open-plan openings) in the hallway's side walls between `entry` and
    `door`. None for a door at the hallway's end or right where the walk came in.
    """
    axis, _, _ = long_axis(hall)
    other = 1 - axis
    mid = float(hall.polygon[:, other].min() + hall.polygon[:, other].max()) / 2
    ahead = float(door.center[axis] - entry[axis])
    if abs(ahead) < 0.5 or abs(float(door.center[other]) - mid) < 0.3:
        return None
    sign = 1.0 if ahead > 0 else -1.0

    def side(d: Doorway) -> str:
        offset = float(d.center[other]) - mid  # left of a walk along +x is +y; along +y it is -x
        left = offset * sign > 0 if axis == 0 else offset * sign < 0
        return "left" if left else "right"

    doors = [
        d for d in facts.doorways
        if hall.id in d.rooms and d.width < WIDE_OPENING_M and abs(float(d.center[other]) - mid) >= 0.3
        and 0.5 <= (float(d.center[axis]) - float(entry[axis])) * sign <= abs(ahead) + 1e-6
    ]  # fmt: skip
    n = sum(side(d) == side(door) for d in doors)
    return (n, side(door)) if any(d is door for d in doors) else None


def distinctive(facts: SceneFacts, room_id: int | None, floor: int) -> Landmark | None:
    """The largest landmark in room `room_id` whose kind stands in no other room on `floor`."""
    if room_id is None:
        return None
    others: set[str] = set()
    for it in facts.items:
        r = facts.rooms.get(it.room_id) if it.room_id is not None else None
        if r is not None and r.floor == floor and it.room_id != room_id:
            others.add(kind_of(it))
    mine = [facts.items[k] for k in facts.in_room(room_id)]
    small = STRUCTURE | {"picture", "cushion", "towel", "lighting", "mirror", "plant"}
    own = [it for it in mine if kind_of(it) not in others and it.category not in small]
    own = [it for it in own if sum(kind_of(x) == kind_of(it) for x in mine) == 1]
    return max(own, key=lambda it: it.size_m) if own else None


def nearest_of_kind(facts: SceneFacts, lm: Landmark, p: FloatArray, margin_m: float = 1.0) -> bool:
    """Whether `lm` is, by `margin_m`, the nearest landmark of its kind to `p` in its room."""
    ks = [k for k in facts.in_room(lm.room_id) if kind_of(facts.items[k]) == kind_of(lm)]
    if len(ks) <= 1:
        return True
    d = box_distance_xy(np.asarray(p, dtype=np.float64)[None], facts.boxes[ks])[0]
    order = np.argsort(d)
    best = ks[int(order[0])]
    return facts.items[best].instance_id == lm.instance_id and float(d[order[1]] - d[order[0]]) >= margin_m
