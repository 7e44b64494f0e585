"""What a route does, read off a scene: rooms left and entered, turns, landmarks, stairs.

Input is a path in the internal z-up frame (metres), usually the navmesh's
shortest path (its corners are the decision points). Output is an ordered list of
`RouteEvent`s that `hsgm.datasets.instructions` turns into words.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from itertools import pairwise

import numpy as np
import numpy.typing as npt

from hsgm.scenes.categories import STRUCTURE
from hsgm.scenes.model import Instance, Scene
from hsgm.types import FloatArray

NOT_LANDMARKS = STRUCTURE | {"objects", "misc", "void", "lighting", "blinds", "curtain"}
PLAIN_NAMES = frozenset({"wall", "door", "door frame", "window", "stairs", "ceiling light", "pendant lamp"})
STEP_M = 0.2  # densification step along the path


@dataclass(frozen=True)
class RouteConfig:
    """Thresholds for reading a route."""

    turn_min_deg: float = 28.0  # smaller heading changes are "keep going"
    sharp_turn_deg: float = 62.0  # at or above: a full turn, else "slight"
    around_deg: float = 150.0  # at or above: turn around
    merge_turns_m: float = 1.0  # corners closer than this along the path merge into one turn
    pass_distance_m: float = 1.3  # landmarks within this (xy, to their box) are "passed"
    goal_landmark_m: float = 1.6  # the goal's landmark lies within this of the goal
    min_room_run_m: float = 0.6  # shorter stays in a room are noise (doorway corners)
    stairs_slope: float = 0.25  # |dz / ds| above this is climbing stairs
    structure_landmarks: bool = False  # railings, columns and named structure are landmarks too


@dataclass(frozen=True)
class Landmark:
    """An object an instruction can name: category, colour name (or None), its room type and id."""

    instance_id: int
    category: str
    color: str | None
    room: str | None
    size_m: float  # largest box extent
    room_id: int | None = None  # the scene room it stands in (None: none)
    name: str | None = None  # fine-grained name ("armchair"); None: the category is all we know


@dataclass(frozen=True)
class RouteEvent:
    """One thing that happens along the route, at arclength `s` (m).

    kind: start | exit | enter | turn | pass | stairs | goal.
    direction: for turns 'left' / 'right' / 'around'; for stairs 'up' / 'down';
    for passed landmarks the side they are on.
    """

    kind: str
    s: float
    room: str | None = None
    direction: str | None = None
    slight: bool = False
    landmark: Landmark | None = None
    near_door: bool = False
    room_id: int | None = None  # the scene room left / entered / stopped in


@dataclass(frozen=True)
class Route:
    """A read route: events in order, total length (m), start/goal rooms, floors crossed."""

    events: tuple[RouteEvent, ...]
    length: float
    start_room: str | None
    goal_room: str | None
    floor_change: int  # goal floor - start floor
    start_landmarks: tuple[Landmark, ...]  # seen around the start (for RxR-style openings)
    goal_landmark: Landmark | None


def densify(path: FloatArray, step: float = STEP_M) -> tuple[FloatArray, FloatArray]:
    """Points every `step` m along a polyline and their arclength (m)."""
    path = np.asarray(path, dtype=np.float64).reshape(-1, 3)
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    cum = np.concatenate(([0.0], np.cumsum(seg)))
    if cum[-1] <= 0:
        return path[:1], np.zeros(1)
    s = np.append(np.arange(0.0, cum[-1], step), cum[-1])
    pts = np.stack([np.interp(s, cum, path[:, k]) for k in range(3)], axis=1)
    return pts, s


def floors_of(scene: Scene, z: FloatArray) -> npt.NDArray[np.int64]:
    """Floor index of each height (the scene's rule: highest floor at or below z + 0.5)."""
    if not scene.floors:
        return np.zeros(len(z), dtype=np.int64)
    heights = np.array([f.height for f in scene.floors])
    index = np.array([f.index for f in scene.floors])
    below = heights[None, :] <= z[:, None] + 0.5
    score = np.where(below, heights[None, :], -np.inf)
    pick = np.where(below.any(axis=1), np.argmax(score, axis=1), np.argmin(heights))
    return np.asarray(index[pick])


def room_ids_along(scene: Scene, pts: FloatArray) -> npt.NDArray[np.int64]:
    """Room id of each point (-1 outside every room of its floor)."""
    floors = floors_of(scene, pts[:, 2])
    out = np.full(len(pts), -1, dtype=np.int64)
    for room in scene.rooms:
        inside = (floors == room.floor) & room.contains(pts[:, :2]) & (out < 0)
        out[inside] = room.id
    return out


def room_runs(ids: npt.NDArray[np.int64], s: FloatArray, min_run: float) -> list[tuple[int, float, float]]:
    """(room id, s start, s end) runs, ignoring -1 gaps and runs shorter than `min_run`."""
    runs: list[tuple[int, float, float]] = []
    start = 0
    for i in range(1, len(ids) + 1):
        if i == len(ids) or ids[i] != ids[start]:
            if ids[start] >= 0:
                runs.append((int(ids[start]), float(s[start]), float(s[i - 1])))
            start = i
    keep = [r for k, r in enumerate(runs) if r[2] - r[1] >= min_run or k in (0, len(runs) - 1)]
    merged: list[tuple[int, float, float]] = []
    for r in keep:
        if merged and merged[-1][0] == r[0]:
            merged[-1] = (r[0], merged[-1][1], r[2])
        else:
            merged.append(r)
    return merged


def turn_events(path: FloatArray, cfg: RouteConfig) -> list[tuple[float, float]]:
    """(s, signed heading change in deg, + = left) at the path's corners, close ones merged."""
    path = np.asarray(path, dtype=np.float64)
    d = np.diff(path[:, :2], axis=0)
    seg = np.linalg.norm(d, axis=1)
    keep = seg > 0.05
    d, seg = d[keep], seg[keep]
    if len(d) < 2:
        return []
    s_corner = np.cumsum(seg)[:-1]
    heading = np.arctan2(d[:, 1], d[:, 0])
    change = np.degrees((np.diff(heading) + np.pi) % (2 * np.pi) - np.pi)
    turns: list[tuple[float, float]] = []
    for s, a in zip(s_corner.tolist(), change.tolist(), strict=True):
        if turns and s - turns[-1][0] < cfg.merge_turns_m:
            turns[-1] = (turns[-1][0], turns[-1][1] + a)
        else:
            turns.append((s, a))
    return [(s, a) for s, a in turns if abs(a) >= cfg.turn_min_deg]


def _on_stairs(pts: FloatArray, s: FloatArray, cfg: RouteConfig) -> npt.NDArray[np.bool_]:
    """Dense points on a climbing or descending stretch."""
    out = np.zeros(len(pts), dtype=bool)
    if len(pts) < 2:
        return out
    slope = np.abs(np.diff(pts[:, 2])) / np.maximum(np.diff(s), 1e-9) > cfg.stairs_slope
    out[1:] |= slope
    out[:-1] |= slope
    return out


def stairs_events(pts: FloatArray, s: FloatArray, cfg: RouteConfig) -> list[tuple[float, str]]:
    """(s, 'up'/'down') where the path starts to climb or descend."""
    if len(pts) < 3:
        return []
    dz = np.diff(pts[:, 2]) / np.maximum(np.diff(s), 1e-9)
    climbing = np.abs(dz) > cfg.stairs_slope
    out: list[tuple[float, str]] = []
    i = 0
    while i < len(climbing):
        if climbing[i]:
            j = i
            while j < len(climbing) and climbing[j]:
                j += 1
            rise = pts[j, 2] - pts[i, 2]
            if abs(rise) > 0.5:
                out.append((float(s[i]), "up" if rise > 0 else "down"))
            i = j
        else:
            i += 1
    return out


def landmarks(scene: Scene, structure: bool = False) -> tuple[list[Landmark], FloatArray]:
    """Nameable instances and their boxes (K x 2 x 3).

    With `structure`, what people also point at joins them: railings, columns, and any
    instance whose fine-grained name says more than its plain kind ("low wall", "glass
    door", "rug", "floor lamp"; not "wall", "door frame" or a floor).
    """
    bounds = scene.instance_bounds()
    rooms = {r.id: r.type for r in scene.rooms}
    items, boxes = [], []
    for iid, inst in scene.instances.items():
        if iid not in bounds or (inst.category in NOT_LANDMARKS and not (structure and _structure_landmark(inst))):
            continue
        box = bounds[iid]
        size = float(np.max(box[1] - box[0]))
        if size < 0.25:
            continue
        room = rooms.get(inst.room_id) if inst.room_id is not None else None
        items.append(Landmark(iid, inst.category, inst.color_name, room, size, inst.room_id, inst.name))
        boxes.append(box)
    return items, np.array(boxes).reshape(-1, 2, 3)


def _structure_landmark(inst: Instance) -> bool:
    """A part of the building (or a small named thing) people point at; see `landmarks`."""
    if inst.category in ("railing", "column"):
        return True
    return inst.name is not None and inst.name not in PLAIN_NAMES and inst.category not in ("floor", "ceiling", "void")


def box_distance_xy(pts: FloatArray, boxes: FloatArray) -> FloatArray:
    """Horizontal distance (M x K) from points to boxes; NaN-free, 0 inside."""
    lo, hi = boxes[None, :, 0, :2], boxes[None, :, 1, :2]
    p = pts[:, None, :2]
    gap = np.maximum(np.maximum(lo - p, p - hi), 0.0)
    return np.asarray(np.linalg.norm(gap, axis=2))


def same_level(pts: FloatArray, boxes: FloatArray) -> npt.NDArray[np.bool_]:
    """Whether each box (K) spans the storey of each point (M)."""
    z = pts[:, None, 2]
    return np.asarray((boxes[None, :, 0, 2] < z + 1.8) & (boxes[None, :, 1, 2] > z + 0.05))


def read_route(
    scene: Scene,
    path: FloatArray,
    start_yaw: float | None = None,
    cfg: RouteConfig = RouteConfig(),
    marks: tuple[Sequence[Landmark], FloatArray] | None = None,
) -> Route:
    """Events along `path` (internal frame) in `scene`, ordered by arclength.

    With `start_yaw` (rad) the start event says how to turn onto the route:
    'straight', 'left', 'right' or 'around'. `marks` are the scene's `landmarks` when
    the caller has them already (they are the same for every route in a scene).
    """
    pts, s = densify(path)
    names = {r.id: r.type for r in scene.rooms}
    rooms = room_ids_along(scene, pts)  # where each point stands, for what it can see
    ids = np.where(_on_stairs(pts, s, cfg), -1, rooms)  # stairs belong to no room: leave below, enter on top
    runs = room_runs(ids, s, cfg.min_room_run_m)
    events: list[RouteEvent] = []
    for (ra, _, end_a), (rb, start_b, _) in pairwise(runs):
        events.append(RouteEvent("exit", end_a, room=names[ra], room_id=ra))
        events.append(RouteEvent("enter", start_b, room=names[rb], room_id=rb))
    doors = [e.s for e in events]
    for st, a in turn_events(path, cfg):
        if start_yaw is not None and (st < 1.0 or (st < 2.5 and abs(a) >= cfg.around_deg)):
            continue  # the start event already says how to face the first metres
        direction = "around" if abs(a) >= cfg.around_deg else ("left" if a > 0 else "right")
        near = any(abs(st - d) < 1.2 for d in doors)
        room = _room_at(runs, names, st)
        events.append(RouteEvent("turn", st, room, direction, abs(a) < cfg.sharp_turn_deg, None, near))
    for st, direction in stairs_events(pts, s, cfg):
        events.append(RouteEvent("stairs", st, direction=direction))
        events = [_exit_before(e, st) for e in events]
    items, boxes = (list(marks[0]), marks[1]) if marks is not None else landmarks(scene, cfg.structure_landmarks)
    goal_lm = _goal_landmark(pts[-1], int(rooms[-1]), items, boxes, cfg)
    events.extend(_passed(pts, s, rooms, items, boxes, goal_lm, cfg))
    start_lms = _near(pts[0], int(rooms[0]), items, boxes, 3.0)
    start_room = names[runs[0][0]] if runs else None
    goal_room = names[runs[-1][0]] if runs else None
    floor_pts = floors_of(scene, pts[[0, -1], 2])
    goal_id = runs[-1][0] if runs else None
    events.append(RouteEvent("goal", float(s[-1]), goal_room, landmark=goal_lm, room_id=goal_id))
    events.sort(key=lambda e: (e.s, _ORDER[e.kind]))
    return Route(
        events=(RouteEvent("start", 0.0, start_room, _start_turn(path, start_yaw)), *events),
        length=float(s[-1]),
        start_room=start_room,
        goal_room=goal_room,
        floor_change=int(floor_pts[1] - floor_pts[0]),
        start_landmarks=tuple(start_lms),
        goal_landmark=goal_lm,
    )


def _exit_before(e: RouteEvent, stairs_s: float) -> RouteEvent:
    """Leaving a room just after the stairs begin is said before the stairs."""
    if e.kind == "exit" and stairs_s <= e.s < stairs_s + 2.5:
        return RouteEvent("exit", stairs_s - 0.01, e.room, room_id=e.room_id)
    return e


def _start_turn(path: FloatArray, yaw: float | None) -> str | None:
    """How the agent turns from `yaw` onto the path's first metre."""
    if yaw is None:
        return None
    pts, s = densify(path)
    ahead = pts[min(int(np.searchsorted(s, 1.0)), len(pts) - 1)] - pts[0]
    if np.linalg.norm(ahead[:2]) < 1e-6:
        return "straight"
    diff = np.degrees((np.arctan2(ahead[1], ahead[0]) - yaw + np.pi) % (2 * np.pi) - np.pi)
    if abs(diff) < 40:
        return "straight"
    if abs(diff) > 140:
        return "around"
    return "left" if diff > 0 else "right"


_ORDER = {"start": 0, "exit": 1, "stairs": 2, "enter": 3, "turn": 4, "pass": 5, "goal": 6}


def _room_at(runs: list[tuple[int, float, float]], names: dict[int, str], s: float) -> str | None:
    for rid, a, b in runs:
        if a - 0.3 <= s <= b + 0.3:
            return names[rid]
    return None


def _in_room(items: list[Landmark], room: npt.ArrayLike) -> npt.NDArray[np.bool_]:
    """Whether each landmark (K) stands in `room` (scene room ids: a scalar, or (M, 1) for M
    points), so that no wall hides it; a point in no room (-1: on the stairs, in a doorway
    gap) takes every landmark."""
    own = np.array([-2 if lm.room_id is None else lm.room_id for lm in items], dtype=np.int64)
    room = np.asarray(room, dtype=np.int64)
    return np.asarray((own == room) | (room < 0))


def _near(p: FloatArray, room: int, items: list[Landmark], boxes: FloatArray, radius: float) -> list[Landmark]:
    """Up to four landmarks within `radius` of `p` (nearest first), in its room (`room`)."""
    if not items:
        return []
    d = box_distance_xy(p[None], boxes)[0]
    ok = same_level(p[None], boxes)[0] & (d < radius) & _in_room(items, room)
    return [items[k] for k in np.argsort(d) if ok[k]][:4]


def _goal_landmark(
    goal: FloatArray, room: int, items: list[Landmark], boxes: FloatArray, cfg: RouteConfig
) -> Landmark | None:
    near = _near(goal, room, items, boxes, cfg.goal_landmark_m)
    return near[0] if near else None


def _passed(
    pts: FloatArray,
    s: FloatArray,
    rooms: npt.NDArray[np.int64],
    items: list[Landmark],
    boxes: FloatArray,
    goal_lm: Landmark | None,
    cfg: RouteConfig,
) -> list[RouteEvent]:
    """Landmarks the path passes in their room (`rooms`: the room of each point), with the side
    they are on, at most one per 1.5 m."""
    if not items or len(pts) < 2:
        return []
    level = same_level(pts, boxes) & _in_room(items, rooms[:, None])
    d = np.where(level, box_distance_xy(pts, boxes), np.inf)
    centres = boxes.mean(axis=1)[None, :, :2]
    to_centre = np.where(level, np.linalg.norm(pts[:, None, :2] - centres, axis=2), np.inf)
    nearest = np.argmin(to_centre, axis=0)  # where the walk is abreast of the landmark
    close = d.min(axis=0) < cfg.pass_distance_m
    heading = np.gradient(pts[:, :2], axis=0)
    out: list[RouteEvent] = []
    out_dist: list[float] = []
    for k in np.nonzero(close)[0][np.argsort(s[nearest[close]])]:
        i = int(nearest[k])
        if items[k] == goal_lm or s[i] < 0.6 or s[-1] - s[i] < 1.0:
            continue
        dist = float(d[:, k].min())
        if out and s[i] - out[-1].s < 1.5:
            if dist >= out_dist[-1]:
                continue
            out.pop()  # keep the closer of two landmarks passed together
            out_dist.pop()
        out_dist.append(dist)
        centre = boxes[k].mean(axis=0)[:2] - pts[i, :2]
        cross = heading[i, 0] * centre[1] - heading[i, 1] * centre[0]
        out.append(RouteEvent("pass", float(s[i]), direction="left" if cross > 0 else "right", landmark=items[k]))
    return out
