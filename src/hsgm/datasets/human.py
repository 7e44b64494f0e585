"""Human-style route instructions (`--instruction-style human`), shaped on R2R-CE train.

`describe_human(route, walk, facts, rng)` says a route the way people write it: a
few short clauses per sentence ("walk out of the bedroom and turn left"), landmarks
by their fine-grained names and synonyms, by relations computed from the scene
(`hsgm.datasets.relations`: "the table with four chairs", "the second door on the
left", "the end of the hallway", "the top of the stairs", "the room with the
piano"), and a goal relation drawn among those that hold (in front of, next to,
between, just inside, at the end of, ...), not always the nearest object. The
length is drawn per instruction from a log-normal with the train split's median and
90th percentile; of several candidate wordings the one nearest that length is kept.
Frames: internal z-up, metres.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from itertools import pairwise

import numpy as np

from hsgm.datasets import human_phrases as hp
from hsgm.datasets import relations as rel
from hsgm.datasets.instructions import has_repeats, word_count
from hsgm.datasets.route import Landmark, Route, RouteEvent, box_distance_xy, densify, room_ids_along, same_level
from hsgm.types import FloatArray

Z90 = 1.2816  # the standard normal's 90th percentile
SMALL = frozenset({"cushion", "towel", "clothes", "objects"})  # not worth a clause of their own


@dataclass(frozen=True)
class HumanConfig:
    """Length targets (R2R-CE train) and the randomness of human-style wording."""

    # The drawn target's median and 90th percentile, a little above train's 25 and 41: a route
    # cannot always fill the longest targets, so what comes out lands on train's (open houses).
    words_median: float = 25.5
    words_p90: float = 52.0
    min_words: int = 6
    max_words: int = 100
    sentence_words: tuple[float, float] = (9.0, 17.0)  # a sentence closes once it reaches a length drawn here
    final_alone_prob: float = 0.55  # the last sentence is the stop clause alone (else: last move + stop)
    color_prob: float = 0.3  # name a landmark's colour when that still identifies it
    relation_prob: float = 0.6  # name a landmark by a relation (chairs round it, between two) when one holds
    special_turn_prob: float = 0.7  # say where a turn is (end of the hallway, top of the stairs) when known
    candidates: int = 24  # wordings tried per instruction


@dataclass(frozen=True)
class Walk:
    """A path densified every 0.2 m: points (N x 3, internal frame, m) and arclength (m)."""

    pts: FloatArray
    s: FloatArray

    @classmethod
    def of(cls, path: FloatArray) -> Walk:
        pts, s = densify(path)
        return cls(pts, s)

    @property
    def length(self) -> float:
        return float(self.s[-1])

    def at(self, s: float) -> FloatArray:
        return np.asarray(self.pts[int(np.clip(np.searchsorted(self.s, s), 0, len(self.s) - 1))])

    def heading(self, s0: float, s1: float) -> FloatArray:
        """The xy direction from arclength `s0` to `s1` (zero when they coincide)."""
        return np.asarray(self.at(s1)[:2] - self.at(s0)[:2])

    def climbs(self, slope: float = 0.25) -> list[tuple[float, float, str]]:
        """(s start, s end, 'up' / 'down') of each stretch rising or falling more than 0.5 m."""
        dz = np.diff(self.pts[:, 2]) / np.maximum(np.diff(self.s), 1e-9)
        steep = np.abs(dz) > slope
        out: list[tuple[float, float, str]] = []
        i = 0
        while i < len(steep):
            j = i
            while j < len(steep) and steep[j]:
                j += 1
            if j > i and abs(self.pts[j, 2] - self.pts[i, 2]) > 0.5:
                out.append((float(self.s[i]), float(self.s[j]), "up" if self.pts[j, 2] > self.pts[i, 2] else "down"))
            i = max(j, i + 1)
        return out


@dataclass(frozen=True)
class _Part:
    """One thing to say about the route: its wordings, how likely it is said, where, what."""

    options: tuple[str, ...]
    keep: float  # chance of being said (1: always)
    s: float
    kind: str  # start | exit | enter | hall | turn | pass | stairs | before
    room_id: int | None = None


@dataclass(frozen=True)
class _Goal:
    """Where to stop: the relation, its clauses alone and after a last move, a move it needs before."""

    relation: str
    alone: tuple[str, ...]
    joined: tuple[str, ...]
    before: _Part | None = None


@dataclass(frozen=True)
class _Ctx:
    """What one instruction is written from; `words` and `names` keep each room's and each
    landmark's name once chosen, so one thing is called one way throughout."""

    walk: Walk
    facts: rel.SceneFacts
    route: Route
    rng: np.random.Generator
    cfg: HumanConfig
    words: dict[int | None, str]
    names: dict[int, str]


def draw_words(rng: np.random.Generator, cfg: HumanConfig = HumanConfig()) -> int:
    """A target length: log-normal with the configured median and 90th percentile."""
    sigma = math.log(cfg.words_p90 / cfg.words_median) / Z90
    n = cfg.words_median * math.exp(sigma * float(rng.standard_normal()))
    return int(np.clip(round(n), cfg.min_words, cfg.max_words))


def describe_human(
    route: Route, walk: Walk, facts: rel.SceneFacts, rng: np.random.Generator, cfg: HumanConfig = HumanConfig()
) -> str:
    """A human-style instruction for `route` along `walk` in the scene of `facts`."""
    ctx = _Ctx(walk, facts, route, rng, cfg, {}, {})
    target = draw_words(rng, cfg)
    goal = _choose_goal(ctx)
    parts = _parts(ctx)
    if goal.before is not None:
        parts.append(goal.before)
    best = (math.inf, "")
    for _ in range(max(1, cfg.candidates)):
        verbosity = float(rng.random())
        chosen = [p for p in parts if p.keep >= 1.0 or rng.random() < p.keep * (0.3 + 1.4 * verbosity)]
        text = _assemble(chosen, goal, ctx)
        score = abs(word_count(text) - target) + (50.0 if has_repeats(text) else 0.0)
        if score < best[0]:
            best = (score, text)
    return best[1]


# --- names -------------------------------------------------------------------------------


def name_words(lm: Landmark) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(words that name only its kind, words any instance of its category shares) of a landmark.

    'armchair' names the kind; 'chair', a synonym it shares with other chairs, is a
    category word and identifies it only where it is the one chair.
    """
    cat = hp.CATEGORY_NAMES.get(lm.category, (lm.category.replace("_", " "),))
    if lm.name is None:
        return (), cat
    words, others = _synonyms(lm.name, lm.category)
    own = tuple(w for w in words if w not in others and w not in cat)
    shared = tuple(w for w in words if w not in own)
    return own, tuple(dict.fromkeys((*shared, *cat)))


def _synonyms(name: str, category: str) -> tuple[tuple[str, ...], frozenset[str]]:
    """The name with its synonyms, and the words other names of its category use.

    From the scenes' names table when there is one, else our own short list.
    """
    try:
        from hsgm.scenes.names import OBJECT_NAMES, words_for
    except ImportError:  # a scenes package without a names table
        return (name, *hp.NAME_SYNONYMS.get(name, ())), frozenset()
    others = frozenset(
        w for o in OBJECT_NAMES.values() if o.category == category and o.name != name for w in (o.name, *o.synonyms)
    )
    return words_for(name), others


def simple_name(ctx: _Ctx, lm: Landmark, at: FloatArray | None = None) -> str | None:
    """A bare name that identifies `lm` in its room (or, at `at`, as the nearest of its kind)."""
    fine, cat = name_words(lm)
    mine = [ctx.facts.items[k] for k in ctx.facts.in_room(lm.room_id)] or [lm]
    options: list[str] = []
    if fine and sum(rel.kind_of(x) == rel.kind_of(lm) for x in mine) == 1:
        options += list(fine)
    if sum(x.category == lm.category for x in mine) == 1:
        options += list(cat)
    if not options and at is not None and rel.nearest_of_kind(ctx.facts, lm, at):
        options += list(fine or cat)
    if not options:
        return None
    return _remember(ctx, lm, options)


def _remember(ctx: _Ctx, lm: Landmark, options: Sequence[str]) -> str:
    """The name `lm` was given before in this instruction when it is among `options`, else a new pick."""
    said = ctx.names.get(lm.instance_id)
    if said is None or said not in options:
        said = str(ctx.rng.choice(list(options)))
        ctx.names.setdefault(lm.instance_id, said)
    return said


def refer(ctx: _Ctx, lm: Landmark, at: FloatArray | None = None) -> list[str]:
    """Noun phrases (no article) that tell `lm` apart in its room: a bare name, with its colour,
    by a relation (the chairs round it, two things it stands between); empty when none does."""
    fine, cat = name_words(lm)
    word = _remember(ctx, lm, fine or cat)
    base = simple_name(ctx, lm, at)
    out = [base] if base else []
    if lm.color and _colour_tells(ctx, lm) and ctx.rng.random() < ctx.cfg.color_prob * 2:
        out.append(f"{lm.color} {base or word}")
    rich = _relational(ctx, lm, word)
    if rich and (not out or ctx.rng.random() < ctx.cfg.relation_prob):
        out += rich * 2
    return out


def _colour_tells(ctx: _Ctx, lm: Landmark) -> bool:
    """Whether no other landmark of its kind in its room has its colour."""
    mine = [ctx.facts.items[k] for k in ctx.facts.in_room(lm.room_id)]
    return sum(rel.kind_of(x) == rel.kind_of(lm) and x.color == lm.color for x in mine) <= 1


def _relational(ctx: _Ctx, lm: Landmark, base: str) -> list[str]:
    """Names by relation that tell `lm` apart: the chairs round a table, two things it stands between."""
    out: list[str] = []
    mine = [ctx.facts.items[k] for k in ctx.facts.in_room(lm.room_id)]
    same = [x for x in mine if rel.kind_of(x) == rel.kind_of(lm) and x.instance_id != lm.instance_id]
    n = rel.chairs_around(ctx.facts, lm)
    if 2 <= n < len(hp.NUMBER_WORDS) and all(rel.chairs_around(ctx.facts, x) != n for x in same):
        out.append(f"{base} with {hp.NUMBER_WORDS[n]} chairs")
    for a, b in rel.pairs_around(ctx.facts, ctx.facts.centre(lm), lm.room_id, exclude=lm.instance_id)[:1]:
        na, nb = _unique_name(ctx, a), _unique_name(ctx, b)
        alone = not any(rel.between(ctx.facts.centre(x), ctx.facts.centre(a), ctx.facts.centre(b)) for x in same)
        if na and nb and alone and base not in (na, nb):
            out.append(f"{base} between the {na} and the {nb}")
    return out


def _unique_name(ctx: _Ctx, lm: Landmark) -> str | None:
    """A bare name of `lm` only if it is the one of its kind in its room."""
    mine = [ctx.facts.items[k] for k in ctx.facts.in_room(lm.room_id)]
    fine, cat = name_words(lm)
    if fine and sum(rel.kind_of(x) == rel.kind_of(lm) for x in mine) == 1:
        return _remember(ctx, lm, fine)
    if sum(x.category == lm.category for x in mine) == 1:
        return _remember(ctx, lm, cat)
    return None


def room_word(ctx: _Ctx, room_id: int | None, area: bool = False) -> str:
    """What people call a room; an open-plan zone (`area`, or one with a wide opening) as an
    area ('the dining area'), the same way throughout an instruction."""
    key = room_id
    area = area or any(room_id in d.rooms and d.width >= rel.WIDE_OPENING_M for d in ctx.facts.doorways)
    if key not in ctx.words:
        kind = room_type(ctx, room_id) or "room"
        table = hp.AREA_NAMES if area and kind in hp.AREA_NAMES else hp.ROOM_NAMES
        ctx.words[key] = str(ctx.rng.choice(list(table.get(kind, (kind.replace("_", " "),)))))
    return ctx.words[key]


def room_type(ctx: _Ctx, room_id: int | None) -> str | None:
    room = ctx.facts.rooms.get(room_id) if room_id is not None else None
    return None if room is None else room.type


# --- the route's parts ---------------------------------------------------------------------


def _parts(ctx: _Ctx) -> list[_Part]:
    events = [e for e in ctx.route.events if not _within_flight(ctx.walk, e)]
    out: list[_Part] = []
    i = 0
    while i < len(events):
        e = events[i]
        nxt = events[i + 1] if i + 1 < len(events) else None
        if e.kind == "exit" and nxt is not None and nxt.kind == "enter" and nxt.s - e.s < 3.0:
            out += _crossing(ctx, e, nxt, events[:i])
            i += 2
            continue
        out += _event_parts(ctx, e, events[:i])
        i += 1
    return _last_crossing_kept(out)


def _flight_end(walk: Walk, s: float) -> float | None:
    """Where the staircase that starts at `s` ends: its last flight (flights 4 m apart or less join)."""
    climbs = walk.climbs()
    k = next((i for i, c in enumerate(climbs) if abs(c[0] - s) < 1.0), None)
    if k is None:
        return None
    end = climbs[k][1]
    for start_b, end_b, way in climbs[k + 1 :]:
        if way != climbs[k][2] or start_b - end >= 4.0:
            break
        end = end_b
    return end


def _within_flight(walk: Walk, e: RouteEvent) -> bool:
    """Whether `e` is a second flight, or a turn on the half landing, of one staircase (said once)."""
    climbs = walk.climbs()
    if e.kind == "turn" and any(s0 + 0.3 < e.s < s1 - 0.3 for s0, s1, _ in climbs):
        return True  # a turn on the stairs themselves
    for (_, end_a, way_a), (start_b, _, way_b) in pairwise(climbs):
        if way_a == way_b and start_b - end_a < 4.0:
            if e.kind == "stairs" and abs(e.s - start_b) < 1.0:
                return True
            if e.kind in ("turn", "exit", "enter") and end_a - 0.5 <= e.s <= start_b + 0.5:
                return True
    return False


def _last_crossing_kept(parts: list[_Part]) -> list[_Part]:
    """The last room change is always said (the goal's room depends on it)."""
    k = next((j for j in range(len(parts) - 1, -1, -1) if parts[j].kind in ("enter", "exit")), None)
    if k is None:
        return parts
    p = parts[k]
    return [*parts[:k], _Part(p.options, 1.0, p.s, p.kind, p.room_id), *parts[k + 1 :]]


def _event_parts(ctx: _Ctx, e: RouteEvent, before: list[RouteEvent]) -> list[_Part]:
    if e.kind == "start":
        d = e.direction or "straight"
        ahead = [p for p in _toward(ctx, e.s) if p.kind != "straight" or d != "straight"]
        return [_Part(hp.START[d], 0.35 if d == "straight" else 0.85, e.s, "start"), *ahead]
    if e.kind == "exit":
        first = not any(x.kind == "exit" for x in before)
        opts = _fmt(hp.EXIT, room=room_word(ctx, e.room_id)) + (hp.EXIT_START if first else ())
        return [_Part(opts, 0.8, e.s, "exit", e.room_id)]
    if e.kind == "enter":
        bank = hp.ENTER_ON if room_type(ctx, e.room_id) in hp.ON_ROOMS else hp.ENTER
        return [_Part(_fmt(bank, room=room_word(ctx, e.room_id)), 0.5, e.s, "enter", e.room_id), *_hall(ctx, e)]
    if e.kind == "turn":
        return _turn(ctx, e)
    if e.kind == "pass" and e.landmark is not None:
        return _pass(ctx, e, e.landmark)
    if e.kind == "stairs" and e.direction in hp.STAIRS:
        return [_Part(hp.STAIRS[e.direction] + _stairs_to(ctx, e), 1.0, e.s, "stairs")]
    return []


def _stairs_to(ctx: _Ctx, e: RouteEvent) -> tuple[str, ...]:
    """'go up the stairs to the second floor': the storey the flight ends on, counted from the lowest."""
    end = _flight_end(ctx.walk, e.s)
    if end is None or not ctx.facts.scene.floors:
        return ()
    floor = ctx.facts.scene.floor_of_height(float(ctx.walk.at(end + 0.4)[2]))
    order = sorted(f.index for f in ctx.facts.scene.floors)
    n = order.index(floor) if floor in order else len(hp.FLOOR_WORDS)
    if n >= len(hp.FLOOR_WORDS):
        return ()
    return tuple(o.format(floor=hp.FLOOR_WORDS[n]) for o in hp.STAIRS_TO[str(e.direction)][:2])


def _fmt(options: Sequence[str], **fields: str) -> tuple[str, ...]:
    return tuple(o.format(**fields) for o in options)


def _crossing(ctx: _Ctx, ex: RouteEvent, en: RouteEvent, before: list[RouteEvent]) -> list[_Part]:
    """Leaving one room for the next: by names, by the door's place in a hallway, by what is inside."""
    here = ctx.walk.at(en.s)
    door = rel.doorway_between(ctx.facts, ex.room_id, en.room_id, here)
    room = ctx.facts.rooms.get(en.room_id) if en.room_id is not None else None
    kind = room.type if room is not None else ""
    wide = door is not None and door.width >= rel.WIDE_OPENING_M
    y, x = room_word(ctx, en.room_id, area=wide), room_word(ctx, ex.room_id)
    opts = list(_fmt(hp.ENTER, room=y))
    if kind in hp.OUTSIDE_ROOMS:
        opts = list(_fmt(hp.ENTER_OUTSIDE, room=y))
    elif kind in hp.ON_ROOMS:
        opts = list(_fmt(hp.ENTER_ON, room=y))
    elif wide:
        opts = list(_fmt(hp.ENTER_AREA, room=y))
    else:
        opts += _fmt(hp.ENTER_DOOR, room=y)
        if x != y:
            opts += [o.format(room=y, room2=x) for o in hp.ENTER_FROM]
        opts += _nth_door(ctx, ex, door, before)
        opts += _door_side(ctx, ex, en, y)
    opts += _room_with(ctx, en.room_id, room)
    return [_Part(tuple(opts), 0.9, ex.s, "enter", en.room_id), *_hall(ctx, en)]


def _nth_door(ctx: _Ctx, ex: RouteEvent, door: object, before: list[RouteEvent]) -> list[str]:
    """'enter the second door on the left' when leaving a hallway by a door it can count."""
    hall = ctx.facts.rooms.get(ex.room_id) if ex.room_id is not None else None
    if hall is None or hall.type != "hallway" or door is None:
        return []
    entered = [x.s for x in before if x.kind == "enter" and x.room_id == ex.room_id]
    entry = ctx.walk.at(entered[-1] if entered else 0.0)
    got = rel.door_ordinal(ctx.facts, hall, entry, door)  # type: ignore[arg-type]
    if got is None or got[0] >= len(hp.ORDINALS):
        return []
    n, side = got
    return [o.format(nth=hp.ORDINALS[n], side=side) for o in hp.ENTER_NTH] * 2  # said as often as the rest


def _door_side(ctx: _Ctx, ex: RouteEvent, en: RouteEvent, word: str) -> list[str]:
    """'enter the bathroom on your left': the doorway lies to one side of the walk 1.5 m before it."""
    s_a, s_b = max(0.0, ex.s - 3.0), max(0.0, ex.s - 1.5)
    heading = ctx.walk.heading(s_a, s_b)
    to = ctx.walk.at(en.s)[:2] - ctx.walk.at(s_b)[:2]
    if ex.s < 3.0 or not 50.0 <= _angle(heading, to) <= 130.0:
        return []
    side = "left" if heading[0] * to[1] - heading[1] * to[0] > 0 else "right"
    return [o.format(room=word, side=side) for o in hp.ENTER_SIDE]


def _room_with(ctx: _Ctx, room_id: int | None, room: object) -> list[str]:
    """'the room with the piano' when an object tells the room apart on its floor."""
    if room is None or room_id is None:
        return []
    lm = rel.distinctive(ctx.facts, room_id, ctx.facts.rooms[room_id].floor)
    if lm is None:
        return []
    fine, cat = name_words(lm)
    name = _remember(ctx, lm, fine or cat)
    return [o.format(obj=name) for o in hp.ENTER_WITH]


def _hall(ctx: _Ctx, en: RouteEvent) -> list[_Part]:
    """'walk down the hallway' (to its end) after entering a hallway walked along for 3 m or more."""
    room = ctx.facts.rooms.get(en.room_id) if en.room_id is not None else None
    if room is None or room.type != "hallway":
        return []
    later = [x.s for x in ctx.route.events if x.s > en.s and x.kind in ("exit", "goal")]
    end = later[0] if later else ctx.walk.length
    if end - en.s < 3.0:
        return []
    at_end = rel.at_hallway_end(room, ctx.walk.at(end), ctx.walk.heading(end - 1.5, end))
    opts = hp.HALL_END if at_end and end < ctx.walk.length - 0.5 else hp.HALL
    return [_Part(opts, 0.6, en.s + 0.1, "hall", en.room_id)]


def _turn(ctx: _Ctx, e: RouteEvent) -> list[_Part]:
    if e.direction == "around":
        return [_Part(hp.TURN_AROUND, 0.9, e.s, "turn")]
    d = str(e.direction)
    if e.slight:
        return [_Part(_fmt(hp.TURN_SLIGHT, dir=d), 0.3, e.s, "turn")]
    special = _turn_where(ctx, e, d)
    if special and ctx.rng.random() < ctx.cfg.special_turn_prob:
        return [_Part(tuple(special), 0.9, e.s, "turn"), *_toward(ctx, e.s)]
    return [_Part(_fmt(hp.TURN, dir=d), 0.8, e.s, "turn"), *_toward(ctx, e.s)]


def _toward(ctx: _Ctx, s0: float) -> list[_Part]:
    """'walk towards the sofa' when the leg from `s0` (>= 2 m straight) heads at a landmark in view."""
    later = [e.s for e in ctx.route.events if e.s > s0 + 0.3 and e.kind in ("turn", "stairs", "goal")]
    s1 = min(later, default=ctx.walk.length)
    if s1 - s0 < 2.0:
        return []
    start = ctx.walk.at(s0 + 0.3)
    heading = ctx.walk.heading(s0 + 0.3, s1)
    room_id = _room_id(ctx, start)
    straight = [_Part(hp.STRAIGHT, 0.25, s0 + 0.2, "straight")] if s1 - s0 >= 4.0 else []
    for _, lm in _near_objects(ctx, start, room_id, 8.0) if room_id is not None else []:
        to = ctx.facts.centre(lm)[:2] - start[:2]
        reached = float(box_distance_xy(ctx.walk.at(s1)[None], ctx.facts.box(lm)[None])[0, 0]) < 2.5
        if reached and float(np.linalg.norm(to)) >= 2.0 and _angle(heading, to) <= 20.0 and lm.category not in rel.FLAT:
            names = refer(ctx, lm)
            if names:
                return [_Part(tuple(o.format(obj=n) for n in names for o in hp.TOWARD), 0.4, s0 + 0.2, "toward")]
    return straight


def _turn_where(ctx: _Ctx, e: RouteEvent, d: str) -> list[str]:
    """Wordings that say where a turn is, each only where it holds."""
    p = ctx.walk.at(e.s)
    out: list[str] = []
    room_id = _room_id(ctx, p)
    room = ctx.facts.rooms.get(room_id) if room_id is not None else None
    if room is not None and room.type == "hallway" and rel.at_hallway_end(room, p, ctx.walk.heading(e.s - 1.5, e.s)):
        out += _fmt(hp.TURN_HALL_END, dir=d)
    for _, s1, way in ctx.walk.climbs():
        if 0.0 <= e.s - s1 <= 2.5:
            out += _fmt(hp.TURN_TOP if way == "up" else hp.TURN_BOTTOM, dir=d)
    if e.near_door:
        out += _fmt(hp.TURN_DOOR, dir=d)
    lm = _object_at(ctx, p, room_id, 1.0) if room_id is not None else None  # seen from inside its room
    for name in refer(ctx, lm, p) if lm is not None else []:
        out += _fmt(hp.TURN_AT, dir=d, obj=name)
    return out


def _pass(ctx: _Ctx, e: RouteEvent, lm: Landmark) -> list[_Part]:
    p = ctx.walk.at(e.s)
    if lm.room_id != _room_id(ctx, p) or lm.category in SMALL:
        return []  # said only from inside its room (not through a doorway gap)
    names = refer(ctx, lm, p)
    if not names:
        return []
    opts = [o for n in names for o in (*_fmt(hp.PASS, obj=n), *_fmt(hp.PASS_SIDE, obj=n, side=str(e.direction)))]
    for a, b in rel.pairs_around(ctx.facts, p, lm.room_id)[:1]:
        na, nb = _unique_name(ctx, a), _unique_name(ctx, b)
        if na and nb and _within(ctx, p, (a, b), 1.6):
            opts = list(_fmt(hp.PASS_BETWEEN, a=na, b=nb)) * 2
    return [_Part(tuple(opts), 0.45, e.s, "pass", lm.room_id)]


def _room_id(ctx: _Ctx, p: FloatArray) -> int | None:
    rid = int(room_ids_along(ctx.facts.scene, np.asarray(p, dtype=np.float64)[None])[0])
    return None if rid < 0 else rid


def _near_objects(ctx: _Ctx, p: FloatArray, room_id: int | None, radius: float) -> list[tuple[float, Landmark]]:
    """(distance, landmark) within `radius` (xy, to the box) of `p`, on its storey and in its room."""
    f = ctx.facts
    if not f.items:
        return []
    d = box_distance_xy(np.asarray(p, dtype=np.float64)[None], f.boxes)[0]
    level = same_level(np.asarray(p, dtype=np.float64)[None], f.boxes)[0]
    ok = [k for k in np.argsort(d) if level[k] and d[k] < radius and (room_id is None or f.items[k].room_id == room_id)]
    return [(float(d[k]), f.items[k]) for k in ok]


def _object_at(ctx: _Ctx, p: FloatArray, room_id: int | None, radius: float) -> Landmark | None:
    near = _near_objects(ctx, p, room_id, radius)
    return near[0][1] if near else None


def _within(ctx: _Ctx, p: FloatArray, lms: Sequence[Landmark], radius: float) -> bool:
    d = box_distance_xy(np.asarray(p, dtype=np.float64)[None], np.stack([ctx.facts.box(x) for x in lms]))[0]
    return bool(np.all(d < radius))


# --- the goal ------------------------------------------------------------------------------


def _choose_goal(ctx: _Ctx) -> _Goal:
    """A goal relation drawn among those that hold, by `GOAL_WEIGHT`."""
    options = _goal_options(ctx)
    weights = np.array([hp.GOAL_WEIGHT.get(g.relation, 0.5) for g in options])
    return options[int(ctx.rng.choice(len(options), p=weights / weights.sum()))]


def _goal_options(ctx: _Ctx) -> list[_Goal]:
    walk, route = ctx.walk, ctx.route
    g = walk.pts[-1]
    goal_ev = route.events[-1]
    room_id = goal_ev.room_id if goal_ev.kind == "goal" else _room_id(ctx, g)
    out = _object_goals(ctx, g, room_id)
    out += _place_goals(ctx, g, room_id)
    if not out:
        out.append(_Goal("none", ("stop there", "wait there", "stop"), ("stop", "wait there")))
    return out


def _object_goals(ctx: _Ctx, g: FloatArray, room_id: int | None) -> list[_Goal]:
    """Goals by an object near the goal, one per relation, each object drawn among those it holds for."""
    heading = ctx.walk.heading(ctx.walk.length - 1.0, ctx.walk.length)
    by_rel: dict[str, list[list[str]]] = {}
    near = _near_objects(ctx, g, room_id, 1.6) if room_id is not None else []
    for d, lm in [x for x in near if x[1].category not in SMALL][:4]:
        name = refer(ctx, lm, g)
        if not name:
            continue
        to = ctx.facts.centre(lm)[:2] - g[:2]
        facing = _angle(heading, to) <= 50.0
        for relation, holds in (("next", d <= 0.8), ("at", d <= 0.5), ("near", d <= 1.6), ("front", d <= 1.3 and facing),
                                ("there", d <= 1.2 and facing)):  # fmt: skip
            if holds:
                by_rel.setdefault(relation, []).append(name)
    out: list[_Goal] = []
    in_room = _goal_room_suffix(ctx, room_id) or _goal_side_suffix(ctx, g, room_id, heading)
    for relation, options in by_rel.items():
        names = options[int(ctx.rng.integers(len(options)))]
        if relation == "there":
            before = _Part(
                tuple(o.format(obj=n) for n in names for o in hp.THERE_BEFORE["obj"]), 1.0, ctx.walk.length, "before"
            )
            out.append(_Goal("there", hp.GOAL["there"], (), before))
            continue
        clauses = tuple(o.format(obj=n) for n in names for o in hp.GOAL[relation])
        out.append(_Goal(relation, clauses + tuple(c + in_room for c in clauses if in_room), clauses))
    out += _between_goal(ctx, g, room_id)
    return out


def _goal_room_suffix(ctx: _Ctx, room_id: int | None) -> str:
    """' in the kitchen' for a goal object in a room worth naming (not a hallway or landing)."""
    kind = room_type(ctx, room_id)
    if kind is None or kind in ("hallway", "landing") or kind in hp.ON_ROOMS:
        return ""
    return f" in the {room_word(ctx, room_id)}"


def _goal_side_suffix(ctx: _Ctx, g: FloatArray, room_id: int | None, heading: FloatArray) -> str:
    """' with the mirror on your left': a second landmark within 2 m, clearly to one side at the stop."""
    for _, lm in _near_objects(ctx, g, room_id, 2.0)[1:3] if room_id is not None else []:
        names = refer(ctx, lm, g)
        to = ctx.facts.centre(lm)[:2] - g[:2]
        angle = _angle(heading, to)
        if names and 50.0 <= angle <= 130.0:
            side = "left" if heading[0] * to[1] - heading[1] * to[0] > 0 else "right"
            return str(ctx.rng.choice(list(hp.GOAL_SIDE))).format(obj=names[0], side=side)
    return ""


def _between_goal(ctx: _Ctx, g: FloatArray, room_id: int | None) -> list[_Goal]:
    for a, b in rel.pairs_around(ctx.facts, g, room_id):
        na, nb = _unique_name(ctx, a), _unique_name(ctx, b)
        if na and nb and _within(ctx, g, (a, b), 2.0):
            clauses = _fmt(hp.GOAL["between"], a=na, b=nb)
            return [_Goal("between", clauses, clauses)]
    return []


def _angle(a: FloatArray, b: FloatArray) -> float:
    na, nb = float(np.linalg.norm(a)), float(np.linalg.norm(b))
    if na < 1e-9 or nb < 1e-9:
        return 180.0
    return float(np.degrees(np.arccos(np.clip(np.dot(a, b) / (na * nb), -1.0, 1.0))))


def _by_door(ctx: _Ctx, enter: RouteEvent) -> bool:
    """Whether the room was entered through a door (a narrow doorway), not an open-plan opening."""
    before = [e for e in ctx.route.events if e.kind == "exit" and e.s <= enter.s]
    if not before:
        return False
    door = rel.doorway_between(ctx.facts, before[-1].room_id, enter.room_id, ctx.walk.at(enter.s))
    return door is not None and door.width < rel.WIDE_OPENING_M


def _place_goals(ctx: _Ctx, g: FloatArray, room_id: int | None) -> list[_Goal]:
    """Goals by the place: just inside a room, the end of a hallway, the stairs, the room, a doorway."""
    walk, facts = ctx.walk, ctx.facts
    room = facts.rooms.get(room_id) if room_id is not None else None
    out: list[_Goal] = []
    enters = [e for e in ctx.route.events if e.kind == "enter"]
    inside_ok = room is not None and room.type not in hp.ON_ROOMS and enters and _by_door(ctx, enters[-1])
    if inside_ok and enters[-1].room_id == room_id and walk.length - enters[-1].s <= 2.5:
        word = room_word(ctx, room_id)
        out.append(
            _Goal(
                "inside", _fmt(hp.GOAL["inside"], room=word), ("stop once you are inside", "wait just inside the door")
            )
        )
    heading = walk.heading(walk.length - 1.5, walk.length)
    if room is not None and room.type == "hallway" and rel.at_hallway_end(room, g, heading):
        out.append(_Goal("hall_end", hp.GOAL["hall_end"], hp.GOAL["hall_end"]))
        out.append(_Goal("there", hp.GOAL["there"], (), _Part(hp.THERE_BEFORE["hall_end"], 1.0, walk.length, "before")))
    for _, s1, way in walk.climbs()[-1:]:
        if walk.length - s1 <= 3.0:
            key = "top" if way == "up" else "bottom"
            out.append(_Goal(key, hp.GOAL[key], hp.GOAL[key]))
    if room is not None and (enters or room.type != "hallway"):
        word = room_word(ctx, room_id)
        bank = hp.GOAL_ON if room.type in hp.ON_ROOMS else hp.GOAL["room"]
        out.append(_Goal("room", _fmt(bank, room=word), _fmt(bank, room=word)))
    if any(d.floor == room.floor and float(np.linalg.norm(d.center - g[:2])) <= 0.8 for d in facts.doorways if room):
        out.append(_Goal("doorway", hp.GOAL["doorway"], hp.GOAL["doorway"]))
    return out


# --- sentences -----------------------------------------------------------------------------


def _assemble(chosen: list[_Part], goal: _Goal, ctx: _Ctx) -> str:
    """Parts in order, 1-3 to a sentence, then the goal alone or after the last move."""
    rng, cfg = ctx.rng, ctx.cfg
    texts = [(p, str(rng.choice(list(p.options)))) for p in chosen]
    final_move: tuple[_Part, str] | None = None
    if goal.joined and texts and rng.random() >= cfg.final_alone_prob:
        final_move = texts.pop()
    sentences: list[str] = []
    group: list[str] = []
    limit = rng.uniform(*cfg.sentence_words)
    for p, text in texts:
        group.append(text)
        if word_count(" ".join(group)) >= limit or len(group) == 3 or p.kind == "before":
            sentences.append(_join(group, rng))
            group, limit = [], rng.uniform(*cfg.sentence_words)
    if group:
        sentences.append(_join(group, rng))
    sentences.append(_final(goal, final_move, rng))
    return " ".join(_capitalise(s) + "." for s in sentences)


def _final(goal: _Goal, move: tuple[_Part, str] | None, rng: np.random.Generator) -> str:
    if move is None:
        return str(rng.choice(list(goal.alone)))
    part, text = move
    if part.kind == "enter" and goal.relation == "room":
        return f"{text} and {rng.choice(['stop', 'wait there', 'stop there'])}"
    if part.kind == "enter" and goal.relation == "inside":
        return f"{text} and {rng.choice(['stop once you are inside', 'wait just inside the door', 'stop just inside'])}"
    return f"{text} and {rng.choice(list(goal.joined))}"


def _join(group: list[str], rng: np.random.Generator) -> str:
    if len(group) == 1:
        return group[0]
    head = group[:-1]
    text = head[0]
    for part in head[1:]:
        text += ", " + part
    return text + str(rng.choice(list(hp.JOIN))) + group[-1]


def _capitalise(text: str) -> str:
    text = re.sub(r"\s+", " ", text.strip())
    return text[:1].upper() + text[1:]
