"""decompose(): exact spans, nothing left out, at most three directives per subtask."""

from __future__ import annotations

import re

import pytest

from hsgm.errors import PlannerError
from hsgm.planning import decompose
from hsgm.planning.lexicon import CONNECTIVES

INSTRUCTIONS = [
    "Walk past the couch and turn left into the kitchen, then stop at the fridge",
    "Exit the bedroom, walk past the gray sofa and stop at the dining table.",
    "Go up the stairs and turn right. Wait by the plant.",
    "Turn around and walk out of the bathroom. Take a left and go down the hallway until you reach the kitchen.",
    "You are in a bedroom. There is a bed on your left. Go forward 3.5 meters and then turn "
    "left and go past the couch, past the tv, past the table into the kitchen and stop.",
    "Walk between the table and the chairs; after that, stop near the window.",
    "Leave the room through the door on your right, turn left, turn right, go down the "
    "stairs, walk past the piano and the painting and wait at the bottom.",
]


@pytest.mark.parametrize("text", INSTRUCTIONS)
def test_spans_are_exact_ordered_and_cover_the_instruction(text: str) -> None:
    subtasks = decompose(text)
    covered = [False] * len(text)
    last_end = 0
    for s in subtasks:
        a, b = s.span
        assert text[a:b] == s.text and a >= last_end
        last_end = b
        covered[a:b] = [True] * (b - a)
        for d in s.directives:
            assert text[d.span[0] : d.span[1]] == d.text
            assert a <= d.span[0] < d.span[1] <= b
    left_out = [
        m.group(0).lower() for m in re.finditer(r"[A-Za-z0-9']+", text) if not all(covered[m.start() : m.end()])
    ]
    assert set(left_out) <= CONNECTIVES, left_out


@pytest.mark.parametrize("text", INSTRUCTIONS)
def test_at_most_three_directives(text: str) -> None:
    assert all(len(s.directives) <= 3 for s in decompose(text))


def test_long_clause_is_cut_after_three_directives() -> None:
    text = "walk past the sofa past the table past the tv past the bed"
    subtasks = decompose(text)
    assert [len(s.directives) for s in subtasks] == [3, 1]
    assert subtasks[0].text == "walk past the sofa past the table past the tv"
    assert subtasks[1].text == "past the bed" and subtasks[1].span == (len(text) - 12, len(text))


def test_clause_without_directive_joins_its_neighbour() -> None:
    subtasks = decompose("There is a bed on your left. Stop at the door.")
    assert len(subtasks) == 1
    assert subtasks[0].text == "There is a bed on your left. Stop at the door"


def test_no_directive_at_all_keeps_the_whole_text() -> None:
    (s,) = decompose("Hello there robot.")
    assert s.text == "Hello there robot" and s.directives == ()


def test_objectnav_template_is_one_subtask() -> None:
    (s,) = decompose("Navigate to the target object sofa and get as close to it as possible.")
    assert [(d.kind.value, d.landmark) for d in s.directives] == [("go_to", "sofa")]


@pytest.mark.parametrize("text", ["", "   ", "सोफे के पास से चलो और रसोई में बाएं मुड़ो"])
def test_empty_or_non_english_is_refused(text: str) -> None:
    with pytest.raises(PlannerError, match=r"empty|English only"):
        decompose(text)


def test_line_breaks_separate_clauses_and_punctuation_alone_is_one_subtask() -> None:
    assert [s.text for s in decompose("\n\nturn left\n\nstop")] == ["turn left", "stop"]
    (s,) = decompose("  ... ")
    assert (s.text, s.span, s.directives) == ("...", (2, 5), ())
