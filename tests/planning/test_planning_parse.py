"""The rule-based directive parser on the issue's sentence and on R2R-style human instructions."""

from __future__ import annotations

import pytest

from hsgm.planning import DirectiveKind as K
from hsgm.planning import decompose
from hsgm.planning.parse import find_mentions, ground_word, looks_english, parse_directives


def kinds(text: str) -> list[tuple[str, str | None]]:
    return [(d.kind.value, d.target) for d in parse_directives(text)]


def test_issue_sentence_directives_and_landmarks() -> None:
    text = "Walk past the couch and turn left into the kitchen, then stop at the fridge"
    subtasks = decompose(text)
    got = [[(d.kind, d.landmark, d.room) for d in s.directives] for s in subtasks]
    assert got == [
        [(K.PASS, "sofa", None)],
        [(K.TURN_LEFT, None, None), (K.ENTER_ROOM, None, "kitchen")],
        [(K.STOP_AT, "appliances", None)],
    ]
    assert [s.text for s in subtasks] == ["Walk past the couch", "turn left into the kitchen", "stop at the fridge"]


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        (
            "Exit the bedroom, walk past the gray sofa and stop at the dining table.",
            [("exit_room", "bedroom"), ("pass", "sofa"), ("stop_at", "table")],
        ),
        (
            "Go up the stairs and turn right. Wait by the plant.",
            [("go_up_stairs", None), ("turn_right", None), ("stop_near", "plant")],
        ),
        (
            "Turn around and walk out of the bathroom. Take a left and go down the hallway "
            "until you reach the kitchen.",
            [
                ("turn_around", None),
                ("exit_room", "bathroom"),
                ("turn_left", None),
                ("go_straight", "hallway"),
                ("go_to", "kitchen"),
            ],
        ),
        (
            "Head downstairs, then walk towards the brown leather couches and wait next to the TV.",
            [("go_down_stairs", None), ("go_to", "sofa"), ("stop_near", "tv_monitor")],
        ),
        (
            "Walk straight ahead through the doorway into the living room. Stop in front of the fireplace.",
            [("go_straight", None), ("go_through", "door"), ("enter_room", "living room"), ("stop_near", "fireplace")],
        ),
        (
            "Leave the office and make a right turn. Continue past the bookshelf and stop once you "
            "reach the laundry room.",
            [("exit_room", "office"), ("turn_right", None), ("pass", "shelving"), ("stop_at", "laundry room")],
        ),
    ],
)
def test_r2r_style_instructions(text: str, expected: list[tuple[str, str | None]]) -> None:
    got = [(d.kind.value, d.target) for s in decompose(text) for d in s.directives]
    assert got == expected


def test_walk_around_an_object_is_not_a_turn_around() -> None:
    assert kinds("walk around the table") == []
    assert kinds("turn around") == [("turn_around", None)]


def test_colour_qualifier_and_compound_room_object() -> None:
    (d,) = parse_directives("turn slightly to the left at the white bathroom sink")
    assert (d.kind, d.landmark, d.room, d.qualifier) == (K.TURN_LEFT, "sink", "bathroom", "white")
    (m,) = find_mentions("the grey couch")
    assert (m.landmark, m.qualifier) == ("sofa", "gray")
    (d,) = parse_directives("stop near the tan cabinet in the bedroom")
    assert (d.kind, d.landmark, d.room, d.qualifier) == (K.STOP_NEAR, "cabinet", "bedroom", "tan")
    assert d.text == "stop near the tan cabinet in the bedroom"
    walk, into = parse_directives("walk past the sofa into the kitchen")  # a room entered, not the sofa's room
    assert (walk.landmark, walk.room, into.kind, into.room) == ("sofa", None, K.ENTER_ROOM, "kitchen")


def test_directive_spans_are_exact() -> None:
    text = "Once out of the bedroom, head left and go up the staircase to the landing."
    for s in decompose(text):
        assert text[s.span[0] : s.span[1]] == s.text
        for d in s.directives:
            assert text[d.span[0] : d.span[1]] == d.text


@pytest.mark.parametrize(
    ("word", "grounded"),
    [
        ("couch", ("sofa", None)),
        ("refrigerator", ("appliances", None)),
        ("microwave", ("appliances", None)),
        ("washer", ("appliances", None)),
        ("television", ("tv_monitor", None)),
        ("dresser", ("chest_of_drawers", None)),
        ("bookshelf", ("shelving", None)),
        ("painting", ("picture", None)),
        ("rugs", ("objects", None)),
        ("corridor", (None, "hallway")),
        ("room", (None, None)),
        ("banana", (None, None)),
    ],
)
def test_synonym_table(word: str, grounded: tuple[str | None, str | None]) -> None:
    assert ground_word(word) == grounded


def test_english_detection() -> None:
    assert looks_english("Walk past the sofa.")
    assert not looks_english("सोफे के पास से चलो और रसोई में बाएं मुड़ो")
