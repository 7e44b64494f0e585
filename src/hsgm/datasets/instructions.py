"""Route instructions in R2R style (15-60 words) and RxR style (60-150 words, en-US).

`describe(route, rng, style)` turns the events of a `Route` into text: each event
becomes a clause drawn from `hsgm.datasets.phrases`; clauses are joined into
sentences with varied connectors, some events become leading phrases ("once you are
in the kitchen, turn right"), colours are named with some probability, and
passed landmarks are dropped or details added until the word count fits.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from hsgm.datasets import phrases as ph
from hsgm.datasets.route import Landmark, Route, RouteEvent

STYLES: dict[str, tuple[int, int]] = {"r2r": (15, 60), "rxr": (60, 150)}
_AN = re.compile(r"\b([Aa]) (?=[aeioAEIO])")


@dataclass(frozen=True)
class InstructionConfig:
    """Randomness of the wording."""

    color_prob: float = 0.7  # name a landmark's colour when known
    side_prob: float = 0.5  # say which side a passed landmark is on
    lead_prob: float = 0.3  # turn an event into a leading phrase of the next clause
    combine_doors_prob: float = 0.6  # "leave the X and enter the Y" in one clause
    attempts: int = 16  # tries to meet the word range


@dataclass(frozen=True)
class _Clause:
    text: str  # lower-case clause, no final punctuation
    lead: str | None = None  # the same event as a leading phrase, if it has one
    sentence: bool = False  # already a full sentence
    goal: bool = False  # says where to stop (details are never added after it)
    kind: str = ""  # the route event it came from


def word_count(text: str) -> int:
    return len(text.split())


def describe(
    route: Route,
    rng: np.random.Generator,
    style: str = "r2r",
    cfg: InstructionConfig = InstructionConfig(),
) -> str:
    """An instruction for `route` within the style's word range (best effort if impossible)."""
    lo, hi = STYLES[style]
    best = ""
    for attempt in range(cfg.attempts):
        keep = 1.0 - attempt / cfg.attempts  # drop more passed landmarks on later tries
        clauses = _clauses(route, rng, style, cfg, keep)
        text = _assemble(clauses, rng, cfg)
        fillers = _fillers(route, rng, style)
        while word_count(text) < lo and fillers:
            goal_at = next((k for k, c in enumerate(clauses) if c.goal), len(clauses))
            at = int(rng.integers(min(1, goal_at), goal_at + 1))
            clauses.insert(at, fillers.pop())
            text = _assemble(clauses, rng, cfg)
        if lo <= word_count(text) <= hi and not has_repeats(text):
            return text
        mid = (lo + hi) / 2
        if not best or abs(word_count(text) - mid) < abs(word_count(best) - mid):
            best = text
    return _truncate(best, hi)


def has_repeats(text: str) -> bool:
    """Whether a clause of three or more words occurs twice (reads as a template)."""
    parts = [p.strip() for p in re.split(r"[.,;!?]| and then | then | and ", text.lower())]
    parts = [p for p in parts if len(p.split()) >= 3]
    return len(parts) != len(set(parts))


def landmark_name(lm: Landmark, rng: np.random.Generator, cfg: InstructionConfig) -> str:
    """'gray sofa', 'couch', ... (no article)."""
    noun = str(rng.choice(ph.CATEGORY_WORDS.get(lm.category, (lm.category.replace("_", " "),))))
    if lm.color and rng.random() < cfg.color_prob:
        return f"{lm.color} {noun}"
    return noun


def room_name(room: str | None, rng: np.random.Generator) -> str:
    return str(rng.choice(ph.ROOM_WORDS.get(room or "", (room or "room",))))


def _pick(rng: np.random.Generator, options: Sequence[str], **fields: str) -> str:
    return str(rng.choice(list(options))).format(**fields)


def _clauses(route: Route, rng: np.random.Generator, style: str, cfg: InstructionConfig, keep: float) -> list[_Clause]:
    events = [e for e in route.events if e.kind != "pass" or rng.random() < keep]
    out: list[_Clause] = []
    i = 0
    while i < len(events):
        e = events[i]
        nxt = events[i + 1] if i + 1 < len(events) else None
        if e.kind == "exit" and nxt is not None and nxt.kind == "enter" and rng.random() < cfg.combine_doors_prob:
            text = _pick(rng, ph.EXIT_ENTER, room=room_name(e.room, rng), room2=room_name(nxt.room, rng))
            out.append(_Clause(text, _pick(rng, ph.ENTER_LEAD, room=room_name(nxt.room, rng))))
            i += 2
            continue
        out.extend(_event_clauses(e, nxt, route, rng, style, cfg))
        i += 1
    return out


def _event_clauses(
    e: RouteEvent,
    nxt: RouteEvent | None,
    route: Route,
    rng: np.random.Generator,
    style: str,
    cfg: InstructionConfig,
) -> list[_Clause]:
    rxr = style == "rxr"
    if e.kind == "start":
        return _start_clauses(e, route, rng, rxr, cfg)
    if e.kind == "exit":
        exit_text = _pick(rng, ph.EXIT, room=room_name(e.room, rng))
        return [_Clause(exit_text, _pick(rng, ph.EXIT_LEAD, room=room_name(e.room, rng)), kind="exit")]
    if e.kind == "enter":
        room = room_name(e.room, rng)
        if rxr and rng.random() < 0.5:
            now_in = _capitalise_sentences(_pick(rng, ph.RXR_ENTER, room=room_name(e.room, rng)) + ".")
            return [_Clause(_pick(rng, ph.ENTER, room=room)), _Clause(now_in, sentence=True)]
        return [_Clause(_pick(rng, ph.ENTER, room=room), _pick(rng, ph.ENTER_LEAD, room=room), kind="enter")]
    if e.kind == "turn":
        return [_Clause(_turn_text(e, nxt, rng, rxr, cfg))]
    if e.kind == "pass" and e.landmark is not None:
        return [_pass_clause(e, e.landmark, rng, rxr, cfg)]
    if e.kind == "stairs" and e.direction in ph.STAIRS:
        d = e.direction
        return [_Clause(_pick(rng, ph.STAIRS[d]), _pick(rng, ph.STAIRS_LEAD[d]))]
    if e.kind == "goal":
        entered = [x for x in route.events if x.kind == "enter"]
        just_entered = bool(entered) and entered[-1].room == e.room and e.s - entered[-1].s < 3.0
        return _goal_clauses(e, rng, rxr, cfg, just_entered)
    return []


def _start_clauses(
    e: RouteEvent, route: Route, rng: np.random.Generator, rxr: bool, cfg: InstructionConfig
) -> list[_Clause]:
    out: list[_Clause] = []
    if rxr:
        if e.room and rng.random() < 0.85:
            out.append(_Clause(_pick(rng, ph.RXR_START, room=room_name(e.room, rng)), sentence=True))
        for lm in route.start_landmarks[: int(rng.integers(1, 3))]:
            obj = landmark_name(lm, rng, cfg)
            seen = _Clause(_pick(rng, ph.RXR_START_OBJ, obj=obj), sentence=True)
            out.insert(0 if rng.random() < 0.25 else len(out), seen)
    turn = e.direction or "straight"
    if turn != "straight" or rng.random() < (0.8 if rxr else 0.4):
        text = _pick(rng, ph.START_TURN[turn])
        if not rxr and e.room and rng.random() < 0.25:
            text = _pick(rng, ph.START_ROOM_LEAD, room=room_name(e.room, rng)) + ", " + text
        out.append(_Clause(text))
    return out


def _turn_text(
    e: RouteEvent,
    nxt: RouteEvent | None,
    rng: np.random.Generator,
    rxr: bool,
    cfg: InstructionConfig,
) -> str:
    if e.direction == "around":
        return _pick(rng, ph.TURN_AROUND)
    d = str(e.direction)
    upcoming = nxt.landmark if nxt is not None and nxt.kind == "pass" and nxt.s - e.s < 1.5 else None
    if e.slight:
        text = _pick(rng, ph.TURN_SLIGHT, dir=d)
    elif e.near_door and rng.random() < 0.5:
        text = _pick(rng, ph.TURN_DOOR, dir=d)
    elif upcoming is not None and rng.random() < 0.5:
        text = _pick(rng, ph.TURN_AT, dir=d, obj=landmark_name(upcoming, rng, cfg))
    else:
        text = _pick(rng, ph.TURN, dir=d)
    if rxr and upcoming is not None and rng.random() < 0.4:
        text += " " + _pick(rng, ph.RXR_TURN_EXTRA, obj=landmark_name(upcoming, rng, cfg))
    return text


def _pass_clause(e: RouteEvent, lm: Landmark, rng: np.random.Generator, rxr: bool, cfg: InstructionConfig) -> _Clause:
    obj = landmark_name(lm, rng, cfg)
    side = str(e.direction)
    if rxr and rng.random() < 0.6:
        return _Clause(_pick(rng, ph.RXR_SEE, obj=obj, side=side))
    options = ph.PASS_SIDE if rng.random() < cfg.side_prob else ph.PASS
    return _Clause(_pick(rng, options, obj=obj, side=side), _pick(rng, ph.PASS_LEAD, obj=obj))


def _goal_clauses(
    e: RouteEvent, rng: np.random.Generator, rxr: bool, cfg: InstructionConfig, just_entered: bool
) -> list[_Clause]:
    lm = e.landmark
    if rxr:
        if lm is not None:
            return [_Clause(_pick(rng, ph.RXR_GOAL, obj=landmark_name(lm, rng, cfg)), sentence=True, goal=True)]
        if e.room:
            return [_Clause(_pick(rng, ph.RXR_GOAL_ROOM, room=room_name(e.room, rng)), sentence=True, goal=True)]
    if lm is None and e.room and just_entered:
        text = _pick(rng, ph.GOAL_JUST_INSIDE)
        return [_Clause(text, goal=True)]
    if lm is not None:
        options = ph.GOAL_OBJ_ROOM if e.room and rng.random() < 0.3 else ph.GOAL_OBJ
        text = _pick(rng, options, obj=landmark_name(lm, rng, cfg), room=room_name(e.room, rng))
    elif e.room:
        text = _pick(rng, ph.GOAL_ROOM, room=room_name(e.room, rng))
    else:
        text = _pick(rng, ph.GOAL_NONE)
    out = [_Clause(text, goal=True)]
    if rng.random() < 0.25:
        out.append(_Clause(_pick(rng, ph.GOAL_SENTENCE), sentence=True, goal=True))
    return out


def _assemble(clauses: list[_Clause], rng: np.random.Generator, cfg: InstructionConfig) -> str:
    """Join clauses into sentences: leading phrases, 1-3 clauses a sentence, varied connectors."""
    units: list[_Clause] = []
    i = 0
    while i < len(clauses):
        c = clauses[i]
        nxt = clauses[i + 1] if i + 1 < len(clauses) else None
        mergeable = nxt is not None and not nxt.sentence and not (c.kind == "enter" and nxt.kind == "exit")
        if c.lead and nxt is not None and mergeable and rng.random() < cfg.lead_prob:
            units.append(_Clause(f"{c.lead}, {nxt.text}", lead=c.lead))
            i += 2
            continue
        units.append(c)
        i += 1
    sentences: list[str] = []
    group: list[str] = []
    for k, u in enumerate(units):
        if u.lead and group:  # a leading phrase opens a new sentence
            sentences.extend(_flush(group, rng, not sentences))
            group = []
        if u.sentence:
            sentences.extend(_flush(group, rng, not sentences))
            group = []
            sentences.append(u.text)
            continue
        group.append(u.text)
        last = k + 1 == len(units) or units[k + 1].sentence
        if last or len(group) >= int(rng.integers(1, 4)):
            sentences.extend(_flush(group, rng, not sentences))
            group = []
    return _AN.sub(r"\1n ", " ".join(sentences))


def _flush(group: list[str], rng: np.random.Generator, first: bool) -> list[str]:
    if not group:
        return []
    text = group[0]
    for part in group[1:]:
        text += str(rng.choice(list(ph.JOIN))) + part
    opener = "" if first else str(rng.choice(list(ph.OPENER)))
    text = opener + text if opener and not text.startswith(opener.strip()) else text
    return [_capitalise_sentences(text.rstrip(" ,") + ".")]


def _capitalise_sentences(text: str) -> str:
    parts = re.split(r"(?<=[.!?]) ", text)
    return " ".join(p[:1].upper() + p[1:] for p in parts if p)


def _fillers(route: Route, rng: np.random.Generator, style: str) -> list[_Clause]:
    """Detail clauses to reach the minimum length, used from the end of the list.

    RxR: what rooms hold first, then straight-on phrases and the walk's length, then
    chatter; R2R: straight-on phrases.
    """
    if style != "rxr":
        return [_Clause(ph.STRAIGHT[k]) for k in rng.permutation(len(ph.STRAIGHT))]
    lms = [lm for lm in dict.fromkeys(e.landmark for e in route.events if e.landmark) if lm != route.goal_landmark]
    has = [_pick(rng, ph.RXR_ROOM_HAS, obj=landmark_name(lm, rng, InstructionConfig())) for lm in lms]
    metres = _pick(rng, ph.RXR_DISTANCE, n=str(max(2, round(route.length))))
    middle = [*ph.RXR_STRAIGHT, metres]
    groups = [list(ph.RXR_CHATTER), middle, has]  # popped from the end: room contents first
    out: list[_Clause] = []
    for group in groups:
        out += [_Clause(group[k], sentence=True) for k in rng.permutation(len(group))]
    return out


def _truncate(text: str, hi: int) -> str:
    """Keep whole sentences up to `hi` words (always the last sentence: the goal)."""
    sentences = re.split(r"(?<=[.!?]) ", text)
    if word_count(text) <= hi or len(sentences) < 2:
        return " ".join(text.split()[:hi])
    last = sentences[-1]
    kept: list[str] = []
    for s in sentences[:-1]:
        if word_count(" ".join([*kept, s, last])) > hi:
            break
        kept.append(s)
    return " ".join([*kept, last])
