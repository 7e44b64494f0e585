"""Rule-based parsing of one instruction clause into motion directives with grounded targets.

Every `Directive` keeps the exact character span of the instruction it came from. English only.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from hsgm.planning.lexicon import COLOR_WORDS, GENERIC_ROOM, OBJECT_SYNONYMS, ROOM_SYNONYMS
from hsgm.planning.subtasks import TURN_KINDS, Directive, DirectiveKind

K = DirectiveKind
_MOD = r"(?:(?:first|second|third|next|slight|slightly|sharp|hard|quick|immediate|soft|gentle|90\s+degrees?|90-degree)\s+)*"
_TURN_VERB = r"(?:turn|turning|go|head|veer|bear|take|make|hang|swing|curve|walk|step|move|rotate|pivot|face)"
_STAIRS = r"(?:stairs|staircase|stairway|stairwell|steps|stair|flights?\s+of\s+stairs)"
_QUANT = r"(?:(?:the|a|one|two|three|all\s+the|some|this|that|these|those|short|small|long|few|wooden|carpeted)\s+)*"
_STOP_PREP = (
    r"(?:next\s+to|in\s+front\s+of|close\s+to|closer\s+to|just\s+past|"
    r"(?:once|when)\s+you(?:'re|\s+are)\s+(?:at|inside|in|near|by|next\s+to)|"
    r"(?:once|when)\s+you\s+(?:reach|get\s+to)|"
    r"inside|beside|between|under|facing|before|alongside|after|past|near|at|on|in|by)"
)


_ROOMS = (
    "(?:" + "|".join(sorted((re.escape(r) for r in ROOM_SYNONYMS if r != GENERIC_ROOM), key=len, reverse=True)) + ")"
)


def _side(word: str) -> str:
    return (
        rf"\b(?:{_TURN_VERB}\s+{_MOD}(?:a\s+|an\s+|the\s+|(?:to|towards?)\s+(?:the|your)\s+)?{_MOD}{word}"
        rf"(?:\s+turn)?|{_MOD}{word}\s+turn)\b"
    )


def _stairs(way: str, alt: str, verb2: str, end: str) -> str:
    verbs = r"(?:go|going|walk|head|climb|take|proceed|continue|run|move|make\s+your\s+way)"
    return (
        rf"\b(?:{verbs}\s+(?:back\s+)?{way}\s+{_QUANT}{_STAIRS}|{verb2}(?:ing)?\s+(?:{way}\s+)?"
        rf"{_QUANT}{_STAIRS}|{verb2}|{verbs}\s+{alt}|{alt}|{way}\s+{_QUANT}{_STAIRS}|"
        rf"take\s+the\s+{_STAIRS}\s+{way}|(?:(?:when|once|after|until)\s+you\s+(?:reach|get\s+to)\s+|at\s+)?"
        rf"the\s+{end}\s+of\s+the\s+{_STAIRS})\b"
    )


# (kind, pattern); the longest match wins where several start at the same place
TRIGGERS: tuple[tuple[DirectiveKind, re.Pattern[str]], ...] = tuple(
    (k, re.compile(p, re.IGNORECASE))
    for k, p in (
        (K.TURN_AROUND,
         r"\b(?:(?:turn|turning|spin|swing|go|head|walk|come|rotate)\s+(?:yourself\s+|back\s+)?"
         r"(?:all\s+the\s+way\s+)?around(?!\s+(?:the|a|an|this|that|it)\b)|turn\s+(?:180(?:\s+degrees)?|back)|"
         r"make\s+a\s+u-?turn|u-?turn|about[- ]face|double\s+back|(?:turn\s+to\s+)?face\s+the\s+"
         r"(?:other|opposite)\s+(?:way|direction))\b"),
        (K.TURN_LEFT, _side("left")),
        (K.TURN_RIGHT, _side("right")),
        (K.GO_UP_STAIRS, _stairs("up", "upstairs", "(?:climb|ascend)", "top")),
        (K.GO_DOWN_STAIRS, _stairs("down", "downstairs", "descend", "bottom")),
        (K.EXIT_ROOM,
         r"\b(?:exit(?:ing)?|leave|leaving|(?:(?:walk|go|step|head|get|come|move|turn)\s+)?out\s+"
         r"(?:of|from|the)|outside(?:\s+of)?|(?:go|walk|head|move|come)\s+from)\b"),
        (K.ENTER_ROOM,
         r"\b(?:enter(?:ing)?|into|in\s+to|inside(?:\s+of)?|(?:once|when|now)\s+you(?:'re|\s+are)\s+(?:now\s+)?in|"
         r"you(?:'re|\s+are)\s+now\s+in|you(?:'ll|\s+will|\s+should)\s+now\s+be\s+in)\b"),
        (K.PASS,
         r"\b(?:(?:walk|go|going|move|head|continue|keep\s+walking|run)\s+)?(?:past|passing|pass(?:\s+by)?)\b|"
         r"\b(?:walk|go|move)\s+by\b|\bafter(?=\s+the\b)|"
         r"\b(?:keep|(?:walk|go|move)\s+with)(?=\s+the\s+[^,.;]*?\s+on\s+your\s+(?:left|right))"),
        (K.GO_THROUGH, r"\b(?:(?:go|walk|head|move|step|pass|continue)\s+)?(?:through|between)\b"),
        (K.GO_TO,
         r"\b(?:until\s+(?:you\s+)?(?:reach|get\s+to|arrive\s+at|come\s+to|see|are\s+(?:at|in|near|by))|"
         r"(?:go|walk|head|move|proceed|continue|run|make\s+your\s+way|get|navigate|come)\s+(?:over\s+|back\s+)?"
         r"(?:to(?:wards?)?|toward|for)|towards?|approach|reach|find|locate|look\s+for|"
         rf"to(?=\s+the\s+{_ROOMS}\b))\b"),
        (K.GO_STRAIGHT,
         r"\b(?:(?:go|walk|move|head|continue|keep|proceed|carry\s+on)\s+(?:going\s+|walking\s+|moving\s+)?"
         r"(?:straight(?:\s+ahead)?|forward|ahead|down|along|across|up)|straight\s+ahead|straight|"
         r"forward|continue|keep\s+going|down\s+the|along\s+the|across\s+the)\b"),
        (K.STOP_AT,
         rf"\b(?:stop|wait|stand|halt|pause|remain|stay|(?:be\s+)?standing(?=\s+(?:right\s+|just\s+)?"
         rf"(?:next|beside|by|near|in\s+front)))(?:\s+(?:right|just|directly))?(?:\s+{_STOP_PREP})?\b"),
        (K.GO_TO,
         r"\b(?:once|when)\s+you(?:'re|\s+are)\s+(?:right\s+)?(?:next\s+to|beside|near|by|in\s+front\s+of)\b"),
    )
)  # fmt: skip

_PUNCT = re.compile(r"[,.;:!?]")
_WILL_BE_BY_YOU = re.compile(
    r"\s+will\s+be\s+(?:right\s+|just\s+)?(?:beside|next\s+to|in\s+front\s+of|near|by)\s+you\b", re.I
)
_THERE = re.compile(r"^\s*there\s*,\s*", re.I)
_NEAR = re.compile(r"\b(?:by|near|beside|next\s+to|in\s+front\s+of|close\s+to|closer\s+to|alongside)\b", re.I)
_TURN_GAP = re.compile(
    r"^\s*(?:at|after|by|near|before|(?:when|until|once)\s+you\s+(?:reach|see|get\s+to|pass))\b", re.I
)


def _phrase_pattern(phrases: list[str]) -> re.Pattern[str]:
    alts = sorted(phrases, key=len, reverse=True)
    body = "|".join(re.escape(p).replace(r"\ ", r"\s+") for p in alts)
    return re.compile(rf"\b(?:{body})(?:e?s)?\b", re.IGNORECASE)


_NOUNS = {**ROOM_SYNONYMS, **OBJECT_SYNONYMS}
_NOUN_RE = _phrase_pattern(list(_NOUNS))
_COLOR_RE = re.compile(r"\b(" + "|".join(sorted(COLOR_WORDS, key=len, reverse=True)) + r")\b", re.I)
_IN_THE = re.compile(r"\s+(?:in|inside|of)\s+(?:the\s+|this\s+|that\s+)?", re.IGNORECASE)  # "X in the ROOM"


@dataclass(frozen=True)
class Mention:
    """A landmark or room named in the text, with its colour qualifier; offsets into the text."""

    start: int
    end: int
    landmark: str | None
    room: str | None
    qualifier: str | None


def normalise_phrase(text: str) -> str:
    """Lower-case, single spaces, plural 's'/'es' removed where the singular is known."""
    t = re.sub(r"\s+", " ", text.strip().lower())
    if t in _NOUNS:
        return t
    for cut in (2, 1):
        if len(t) > cut and t[:-cut] in _NOUNS and t.endswith("es"[-cut:]):
            return t[:-cut]
    return t


def ground_word(text: str) -> tuple[str | None, str | None]:
    """(mpcat40 category, room type) for a landmark word or phrase; (None, None) if unknown."""
    t = normalise_phrase(text)
    if t in OBJECT_SYNONYMS:
        return OBJECT_SYNONYMS[t], None
    if t in ROOM_SYNONYMS:
        room = ROOM_SYNONYMS[t]
        return None, (None if room == GENERIC_ROOM else room)
    return None, None


def find_mentions(text: str) -> list[Mention]:
    """Landmarks and rooms named in `text`; "bathroom sink" and "the sink in the bathroom" are
    one mention each (sink, in bathroom)."""
    raw: list[Mention] = []
    for match in _NOUN_RE.finditer(text):
        landmark, room = ground_word(match.group(0))
        start, qual = _colour_before(text, match.start())
        raw.append(Mention(start, match.end(), landmark, room, qual))
    out: list[Mention] = []
    for m in raw:
        prev = out[-1] if out else None
        if prev and prev.landmark is None and m.landmark and not text[prev.end : m.start].strip():
            out[-1] = Mention(prev.start, m.end, m.landmark, prev.room, m.qualifier or prev.qualifier)
        elif prev and prev.landmark and prev.room is None and m.room and _IN_THE.fullmatch(text, prev.end, m.start):
            out[-1] = Mention(prev.start, m.end, prev.landmark, m.room, prev.qualifier)  # "the cabinet in the bedroom"
        else:
            out.append(m)
    return out


def _colour_before(text: str, noun_start: int) -> tuple[int, str | None]:
    """A colour word within the three words before a noun: (mention start, colour name)."""
    window_start = noun_start
    for _ in range(3):
        m = re.search(r"(\S+)\s+$", text[:window_start])
        if not m or re.search(r"[,.;!?]", m.group(1)):
            break
        window_start = m.start()
    best: tuple[int, str | None] = (noun_start, None)
    for c in _COLOR_RE.finditer(text, window_start, noun_start):
        best = (c.start(), COLOR_WORDS[c.group(1).lower()])
    return best


@dataclass(frozen=True)
class _Trigger:
    kind: DirectiveKind
    start: int
    end: int


_TURN_ABSORBS = re.compile(r"^(?:after|(?:when|once|until)\s+you\s+(?:reach|get\s+to|pass))$", re.I)


def find_triggers(text: str) -> list[_Trigger]:
    """Non-overlapping directive triggers, leftmost first, the longest at each start.

    "turn left when you reach the sofa" / "turn left after the door" stay one turn directive
    whose landmark says where to turn.
    """
    found = [
        _Trigger(kind, m.start(), m.end())
        for kind, pattern in TRIGGERS
        for m in pattern.finditer(text)
        if m.end() > m.start()
    ]
    found.sort(key=lambda t: (t.start, -(t.end - t.start)))
    out: list[_Trigger] = []
    for t in found:
        if out and t.start < out[-1].end:
            continue
        prev = out[-1] if out else None
        if prev is not None and prev.kind in TURN_KINDS and _TURN_ABSORBS.match(text[prev.end : t.end].strip()):
            continue
        out.append(t)
    return out


_NEEDS_OBJECT = frozenset({K.ENTER_ROOM, K.PASS, K.GO_TO})


def parse_directives(text: str, offset: int = 0) -> list[Directive]:
    """Directives of one clause; spans are offsets into the instruction (`offset` = clause start)."""
    triggers = find_triggers(text)
    mentions = find_mentions(text)
    out: list[Directive] = []
    for i, trig in enumerate(triggers):
        limit = triggers[i + 1].start if i + 1 < len(triggers) else len(text)
        mention = _attached_mention(text, trig, mentions, limit)
        if mention is None and trig.kind in _NEEDS_OBJECT:
            continue
        kind = _refine_kind(text, trig, mention)
        end = mention.end if mention else trig.end
        out.append(
            Directive(
                kind=kind,
                text=text[trig.start : end],
                span=(offset + trig.start, offset + end),
                landmark=mention.landmark if mention else None,
                room=mention.room if mention else None,
                qualifier=mention.qualifier if mention else None,
            )
        )
    out.extend(_goal_beside_you(text, offset, mentions))
    out.sort(key=lambda d: d.span)
    return _merge_straights(out, text, offset)


def _goal_beside_you(text: str, offset: int, mentions: list[Mention]) -> list[Directive]:
    """ "The sofa will be right beside you": a stop-near directive spanning mention to "you"."""
    out = []
    for m in mentions:
        w = _WILL_BE_BY_YOU.match(text, m.end)
        if w is not None and m.landmark is not None:
            out.append(
                Directive(
                    K.STOP_NEAR,
                    text[m.start : w.end()],
                    (offset + m.start, offset + w.end()),
                    m.landmark,
                    m.room,
                    m.qualifier,
                )
            )
    return out


def _attached_mention(text: str, trig: _Trigger, mentions: list[Mention], limit: int) -> Mention | None:
    """The first mention after the trigger, before the next trigger, close and in the same phrase."""
    for m in mentions:
        if m.start < trig.end or m.start >= limit:
            continue
        gap = text[trig.end : m.start]
        if trig.kind in (K.STOP_AT, K.STOP_NEAR):
            gap = _THERE.sub(" ", gap)
        if _PUNCT.search(gap) or len(gap) > 45:
            return None
        if trig.kind in TURN_KINDS and not _TURN_GAP.match(gap):
            return None
        return m
    return None


def _refine_kind(text: str, trig: _Trigger, mention: Mention | None) -> DirectiveKind:
    kind = trig.kind
    near_text = text[trig.start : mention.start if mention else trig.end]
    if kind is K.STOP_AT and _NEAR.search(near_text):
        return K.STOP_NEAR
    if kind is K.ENTER_ROOM and mention is not None and mention.room is None:
        return K.GO_THROUGH if mention.landmark == "door" else K.GO_TO
    if kind is K.EXIT_ROOM and mention is not None and mention.landmark not in (None, "door"):
        return K.GO_STRAIGHT
    return kind


def _merge_straights(ds: list[Directive], text: str, offset: int) -> list[Directive]:
    """'walk straight down the hallway': adjacent go-straight pieces become one directive."""
    out: list[Directive] = []
    for d in ds:
        prev = out[-1] if out else None
        joinable = (
            prev is not None
            and prev.kind is K.GO_STRAIGHT
            and d.kind is K.GO_STRAIGHT
            and prev.target is None
            and not text[prev.span[1] - offset : d.span[0] - offset].strip()
        )
        if prev is not None and joinable:
            s, e = prev.span[0], d.span[1]
            out[-1] = Directive(K.GO_STRAIGHT, text[s - offset : e - offset], (s, e), d.landmark, d.room, d.qualifier)
        else:
            out.append(d)
    return out


def looks_english(text: str) -> bool:
    """False when most letters are outside the Latin script (e.g. Hindi or Telugu RxR text)."""
    letters = [c for c in text if c.isalpha()]
    if not letters:
        return True
    latin = sum(1 for c in letters if c.isascii())
    return latin / len(letters) >= 0.8
