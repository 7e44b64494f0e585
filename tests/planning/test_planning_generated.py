"""The parser on instructions from the project's own generator (hsgm.datasets.instructions).

Routes are made up in code (events in order); every generated wording of the goal must ground
to the goal landmark's category, and turns and stairs must not be lost.
"""

from __future__ import annotations

import numpy as np
import pytest

from hsgm.datasets.instructions import describe
from hsgm.datasets.route import Landmark, Route, RouteEvent
from hsgm.planning import decompose

CATEGORIES = ("sofa", "table", "bed", "chair", "plant", "tv_monitor", "appliances", "counter", "sink",
              "toilet", "shelving", "chest_of_drawers", "picture", "fireplace", "bathtub", "cabinet")  # fmt: skip
ROOMS = ("bedroom", "bathroom", "kitchen", "living room", "dining room", "hallway", "office")
COLOURS = (None, "gray", "brown", "white", "red", "blue")


def _landmark(rng: np.random.Generator) -> Landmark:
    return Landmark(1, str(rng.choice(CATEGORIES)), COLOURS[int(rng.integers(len(COLOURS)))], None, 1.0)


def _route(rng: np.random.Generator) -> Route:
    start = str(rng.choice(["left", "right", "around", "straight"]))
    events = [RouteEvent("start", 0.0, room=str(rng.choice(ROOMS)), direction=start)]
    s = 1.0
    for _ in range(int(rng.integers(2, 6))):
        kind = str(rng.choice(["exit", "enter", "turn", "pass", "stairs"]))
        if kind == "turn":
            e = RouteEvent(
                "turn",
                s,
                direction=str(rng.choice(["left", "right"])),
                slight=bool(rng.random() < 0.2),
                near_door=bool(rng.random() < 0.3),
            )
        elif kind == "pass":
            e = RouteEvent("pass", s, direction=str(rng.choice(["left", "right"])), landmark=_landmark(rng))
        elif kind == "stairs":
            e = RouteEvent("stairs", s, direction=str(rng.choice(["up", "down"])))
        else:
            e = RouteEvent(kind, s, room=str(rng.choice(ROOMS)))
        events.append(e)
        s += 2.0
    goal = _landmark(rng)
    events.append(RouteEvent("goal", s, room=str(rng.choice(ROOMS)), landmark=goal))
    return Route(tuple(events), s, events[0].room, events[-1].room, 0, (_landmark(rng),), goal)


@pytest.mark.parametrize("style", ["r2r", "rxr"])
def test_goal_landmark_turns_and_stairs_survive_the_wording(style: str) -> None:
    rng = np.random.default_rng(7)
    turns = stairs = want_turns = want_stairs = 0
    for _ in range(120 if style == "r2r" else 60):
        route = _route(rng)
        text = describe(route, rng, style)
        directives = [d for s in decompose(text) for d in s.directives]
        final = next(d.target for d in reversed(directives) if d.target is not None)
        assert route.goal_landmark is not None and final == route.goal_landmark.category, text
        want_turns += sum(e.kind == "turn" for e in route.events) + (route.events[0].direction != "straight")
        want_stairs += sum(e.kind == "stairs" for e in route.events)
        turns += sum(d.kind.value.startswith("turn") for d in directives)
        stairs += sum("stairs" in d.kind.value for d in directives)
    assert turns >= 0.95 * want_turns and stairs >= 0.95 * want_stairs
