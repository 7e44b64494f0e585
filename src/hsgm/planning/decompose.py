"""Rule-based decomposition of an instruction into ordered subtasks (English only).

Clauses are cut at sentence ends, ';', ',' and connectives ("then", "and", "after that", ...);
a clause without a directive joins its neighbour; a clause with more than three directives is cut.
Each subtask and directive text is an exact span of the instruction, and every word outside the
subtasks is a connective or punctuation.
"""

from __future__ import annotations

import itertools
import re
from dataclasses import dataclass

from hsgm.errors import PlannerError
from hsgm.planning.parse import looks_english, parse_directives
from hsgm.planning.subtasks import Directive, Subtask

MAX_DIRECTIVES = 3  # paper: at most three motion directives per subtask

_SEPARATOR = re.compile(
    r"(?:(?<!\d)[.!?]+(?:\s+|$)|\s*[;:,\n]\s*|\s+)"
    r"(?:(?:and\s+then|and\s+after\s+that|after\s+that|afterwards?|then|and|next(?=,)|finally|now|"
    r"once\s+there)\b,?\s*)*",
    re.IGNORECASE,
)
_HARD = re.compile(r"[.!?;:,\n]|\b(?:then|after|afterwards?|next|finally|and|now|once)\b", re.I)


@dataclass(frozen=True)
class _Piece:
    start: int
    end: int
    directives: tuple[Directive, ...]


def _clause_bounds(text: str) -> list[tuple[int, int]]:
    """(start, end) of the clauses between separators that contain punctuation or a connective."""
    cuts = [(0, 0)]
    for m in _SEPARATOR.finditer(text):
        if m.end() > m.start() and _HARD.search(m.group(0)):
            cuts.append((m.start(), m.end()))
    cuts.append((len(text), len(text)))
    bounds = []
    for (_, a), (b, _) in itertools.pairwise(cuts):
        s, e = _strip(text, a, b)
        if e > s:
            bounds.append((s, e))
    return bounds


def _strip(text: str, s: int, e: int) -> tuple[int, int]:
    """Trim whitespace and trailing punctuation from text[s:e]."""
    while s < e and (text[s].isspace() or text[s] in ",;:"):
        s += 1
    while e > s and (text[e - 1].isspace() or text[e - 1] in ",;:.!?"):
        e -= 1
    return s, e


def _pieces(text: str) -> list[_Piece]:
    out = []
    for s, e in _clause_bounds(text):
        out.append(_Piece(s, e, tuple(parse_directives(text[s:e], offset=s))))
    return out


def _merge_empty(text: str, pieces: list[_Piece]) -> list[_Piece]:
    """Clauses without a directive join the previous clause (the first joins the next).

    The joined span is parsed again, so "Stop right there, next to the sofa" keeps its landmark.
    """

    def joined(start: int, end: int) -> _Piece:
        return _Piece(start, end, tuple(parse_directives(text[start:end], offset=start)))

    out: list[_Piece] = []
    carry: _Piece | None = None
    for p in pieces:
        if carry is not None:
            p = joined(carry.start, p.end)
            carry = None
        if p.directives:
            out.append(p)
        elif out:
            out[-1] = joined(out[-1].start, p.end)
        else:
            carry = p
    if carry is not None:
        out.append(carry)
    return out


def _cap(text: str, p: _Piece) -> list[_Piece]:
    """Cut a clause with more than MAX_DIRECTIVES directives before the (MAX + 1)-th one."""
    out = []
    while len(p.directives) > MAX_DIRECTIVES:
        head, tail = p.directives[:MAX_DIRECTIVES], p.directives[MAX_DIRECTIVES:]
        s, e = _strip(text, p.start, tail[0].span[0])
        out.append(_Piece(s, e, head))
        p = _Piece(tail[0].span[0], p.end, tail)
    out.append(p)
    return out


def decompose(instruction: str) -> list[Subtask]:
    """Ordered subtasks of an English instruction, each with at most three directives.

    Raises `PlannerError` for an empty or non-English instruction (the VLM planner handles those).
    """
    if not instruction or not instruction.strip():
        raise PlannerError("decompose: the instruction is empty; give the route text to follow")
    if not looks_english(instruction):
        raise PlannerError(
            "decompose: the rule-based parser understands English only; this instruction is in "
            "another script: use the VLM planner (--planner vlm) for non-English RxR episodes"
        )
    pieces = [q for p in _merge_empty(instruction, _pieces(instruction)) for q in _cap(instruction, p)]
    if not pieces:  # punctuation only: one subtask, the stripped text
        s, e = len(instruction) - len(instruction.lstrip()), len(instruction.rstrip())
        return [Subtask(instruction[s:e], (), (s, e))]
    return [Subtask(instruction[p.start : p.end], p.directives, (p.start, p.end)) for p in pieces]
