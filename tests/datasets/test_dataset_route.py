"""Reading routes (rooms, turns, landmarks, stairs) and wording them as instructions."""

from __future__ import annotations

import numpy as np
import pytest

from hsgm.datasets.instructions import STYLES, describe, word_count
from hsgm.datasets.route import Route, RouteConfig, read_route, turn_events
from hsgm.scenes.samples import staircase, two_room_house

# living room (0, 2) -> along y = 2 through the doorway at x = 4 -> turn right at (6, 2)
LIVING_TO_KITCHEN = np.array([[0.5, 2.0, 0.0], [6.0, 2.0, 0.0], [6.0, 0.8, 0.0]])


def kinds(route: Route) -> list[str]:
    return [e.kind for e in route.events]


def test_rooms_turns_and_landmarks_of_a_known_route() -> None:
    route = read_route(two_room_house(), LIVING_TO_KITCHEN, start_yaw=0.0)
    ev = route.events
    assert ev[0].kind == "start" and ev[0].room == "living room" and ev[0].direction == "straight"
    exits = [e for e in ev if e.kind == "exit"]
    enters = [e for e in ev if e.kind == "enter"]
    assert [e.room for e in exits] == ["living room"] and [e.room for e in enters] == ["kitchen"]
    assert exits[0].s == pytest.approx(3.45, abs=0.25)  # the wall at x = 3.95
    (turn,) = [e for e in ev if e.kind == "turn"]
    assert turn.direction == "right" and not turn.slight and turn.s == pytest.approx(5.5, abs=0.05)
    passed = {e.landmark.category: e.direction for e in ev if e.kind == "pass" and e.landmark}
    assert passed.get("table") == "right"  # the table (y 0.85..1.55) is right of a +x walk
    assert route.goal_room == "kitchen" and route.floor_change == 0
    assert route.goal_landmark is not None and route.goal_landmark.category == "appliances"
    assert kinds(route)[-1] == "goal"


def test_a_landmark_behind_a_wall_is_neither_passed_nor_the_goals() -> None:
    # up the living room beside the partition wall, then west: the kitchen's plant (x 4.2..4.7,
    # y 3.4..3.9) is 0.7 m from the walk, but on the other side of the wall
    path = np.array([[3.5, 0.5, 0.0], [3.5, 3.6, 0.0], [1.0, 2.6, 0.0]])
    route = read_route(two_room_house(), path)
    named = [e.landmark.category for e in route.events if e.landmark is not None]
    assert "plant" not in named and "sofa" in named
    assert route.goal_landmark is not None and route.goal_landmark.category == "sofa"
    near_wall = read_route(two_room_house(), np.array([[1.0, 0.5, 0.0], [3.5, 3.4, 0.0]]))
    assert near_wall.goal_landmark is not None and near_wall.goal_landmark.category == "sofa"  # not the plant


def test_start_turn_follows_the_start_heading() -> None:
    scene = two_room_house()
    assert read_route(scene, LIVING_TO_KITCHEN, start_yaw=np.pi).events[0].direction == "around"
    assert read_route(scene, LIVING_TO_KITCHEN, start_yaw=-np.pi / 2).events[0].direction == "left"
    assert read_route(scene, LIVING_TO_KITCHEN, start_yaw=np.pi / 2).events[0].direction == "right"


def test_stairs_up_are_found() -> None:
    scene = staircase()
    top = scene.metadata["stairs"]["top"]
    path = np.array([[1.0, 1.5, 0.0], [4.0, 1.5, 0.0], [8.48, 1.5, top], [10.0, 1.5, top]])
    route = read_route(scene, path)
    stairs = [e for e in route.events if e.kind == "stairs"]
    assert [e.direction for e in stairs] == ["up"] and route.floor_change == 1
    assert stairs[0].s == pytest.approx(3.0, abs=0.3)
    down = read_route(scene, path[::-1].copy())
    assert [e.direction for e in down.events if e.kind == "stairs"] == ["down"]


def test_turn_events_sign_and_merging() -> None:
    ((s, angle),) = turn_events(LIVING_TO_KITCHEN, RouteConfig())
    assert s == pytest.approx(5.5) and angle == pytest.approx(-90.0)  # right = negative
    # two 45 deg corners 0.5 m apart merge into one left turn of 90 deg
    zig = np.array([[0, 0, 0], [3, 0, 0], [3.35, 0.35, 0], [3.35, 3, 0]], dtype=float)
    ((_, merged),) = turn_events(zig, RouteConfig())
    assert merged == pytest.approx(90.0)


@pytest.mark.parametrize("style", ["r2r", "rxr"])
def test_instructions_fit_the_word_range_and_vary(style: str) -> None:
    route = read_route(two_room_house(), LIVING_TO_KITCHEN, start_yaw=0.0)
    lo, hi = STYLES[style]
    texts = [describe(route, np.random.default_rng(seed), style) for seed in range(60)]
    counts = [word_count(t) for t in texts]
    assert min(counts) >= lo and max(counts) <= hi
    assert len(set(texts)) >= 55  # practically every seed words it differently
    assert len({" ".join(t.split()[:2]) for t in texts}) >= 8  # many different openings
    joined = " ".join(texts).lower()
    assert "kitchen" in joined and "right" in joined
    assert "table" in joined and ("fridge" in joined or "refrigerator" in joined)
    assert "brown" in joined  # colours are named
    assert all(t[0].isupper() and t.rstrip()[-1] in ".!" for t in texts)
    assert not any(" a a" in t.lower() or " a e" in t.lower() or " a o" in t.lower() for t in texts)


def test_a_start_facing_away_says_turn_around() -> None:
    route = read_route(two_room_house(), LIVING_TO_KITCHEN, start_yaw=np.pi)
    texts = [describe(route, np.random.default_rng(s), "r2r").lower() for s in range(20)]
    assert all(any(w in t.split(".")[0] for w in ("around", "opposite", "other way")) for t in texts)


def test_instructions_are_deterministic_for_a_seed() -> None:
    route = read_route(two_room_house(), LIVING_TO_KITCHEN, start_yaw=0.0)
    a = describe(route, np.random.default_rng(7), "r2r")
    assert a == describe(route, np.random.default_rng(7), "r2r")


def test_stairs_are_mentioned() -> None:
    scene = staircase()
    top = scene.metadata["stairs"]["top"]
    path = np.array([[1.0, 1.5, 0.0], [4.0, 1.5, 0.0], [8.48, 1.5, top], [10.0, 1.5, top]])
    route = read_route(scene, path, start_yaw=0.0)
    texts = [describe(route, np.random.default_rng(s), "r2r").lower() for s in range(20)]
    assert all("stair" in t or "upstairs" in t for t in texts)
