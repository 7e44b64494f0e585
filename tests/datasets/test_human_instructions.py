"""Human-style instructions on a house built in code: relations known by construction, lengths
and last-sentence openings near the R2R-CE train facts.

The house (internal frame, m, floor at z = 0): a hallway x in [0, 10], y in [0, 1.6];
north of it (y in [1.7, 6]) a bedroom (x 0-3.3), a bathroom (3.4-6.6) and a living room
(6.7-10) with doors at x = 1.6, 5.0, 7.2; south of it (y in [-4.4, -0.1]) a kitchen
(x 0-5) and a gym (5.1-10) with doors at x = 2.5, 7.5. Walking the hallway towards +x,
the north doors are on the left (the living room's is the third) and the south doors on
the right (the gym's is the second). The kitchen holds a table with four chairs and one
with two; the living room a coffee table between the sofa and the TV; the gym a treadmill
(and the only exercise equipment). Every room has a few more named things.
"""

from __future__ import annotations

import re
from collections import Counter

import numpy as np
import pytest

from hsgm.datasets import relations as rel
from hsgm.datasets.generate import SceneSource, VlnGenConfig, generate_vln
from hsgm.datasets.human import HumanConfig, Walk, describe_human, draw_words
from hsgm.datasets.route import Landmark, RouteConfig, read_route
from hsgm.datasets.stats import sentence_count
from hsgm.scenes.builder import SceneBuilder
from hsgm.scenes.model import Scene
from hsgm.scenes.names import words_for
from hsgm.sim.navmesh import NavMesh

H = 2.5  # wall height (m)
T = 0.1  # wall thickness (m)
DOOR = 0.9  # door width (m)
NORTH_DOORS = {"bedroom": 1.6, "bathroom": 5.0, "living room": 7.2}
SOUTH_DOORS = {"kitchen": 2.5, "gym": 7.5}
HUMAN = RouteConfig(structure_landmarks=True)

# R2R-CE train (../shared/facts/r2r-train-language.md), last-sentence openings, top 30.
TRAIN_OPENINGS = {
    "stop in the": 352, "stop in front": 322, "wait near the": 307, "stop at the": 270, "wait there": 255,
    "wait at the": 253, "turn left and": 197, "wait by the": 195, "turn right and": 181, "stop once you": 181,
    "walk past the": 178, "wait in the": 175, "walk through the": 172, "walk into the": 168, "go through the": 155,
    "walk down the": 143, "go to the": 142, "stop next to": 142, "stop on the": 135, "go into the": 128,
    "walk to the": 125, "go down the": 112, "go up the": 91, "stop when you": 91, "exit the room": 77,
    "stop near the": 75, "walk towards the": 75, "exit the bathroom": 73, "walk up the": 71, "stop by the": 68,
}  # fmt: skip


def _wall_x(b: SceneBuilder, iid: int, y0: float, x0: float, x1: float, doors: list[float]) -> None:
    """A wall along x (y in [y0, y0 + T]) from x0 to x1 with door gaps centred at `doors`."""
    cuts = sorted(doors)
    a = x0
    for c in cuts:
        b.add_box(iid, (a, y0, 0.0), (c - DOOR / 2, y0 + T, H))
        a = c + DOOR / 2
    b.add_box(iid, (a, y0, 0.0), (x1, y0 + T, H))


def _wall_y(b: SceneBuilder, iid: int, x0: float, y0: float, y1: float) -> None:
    b.add_box(iid, (x0, y0, 0.0), (x0 + T, y1, H))


def _thing(b: SceneBuilder, cat: str, room: int, lo: tuple[float, float, float], hi: tuple[float, float, float],
           name: str | None = None, color: str = "brown") -> int:  # fmt: skip
    iid = b.new_instance(cat, room, color, name=name)
    b.add_box(iid, lo, hi)
    return iid


def _chairs(b: SceneBuilder, room: int, xy: list[tuple[float, float]]) -> None:
    for x, y in xy:
        _thing(b, "chair", room, (x - 0.22, y - 0.22, 0.0), (x + 0.22, y + 0.22, 0.9), color="black")


def human_house() -> Scene:
    """The house of the module docstring."""
    b = SceneBuilder("human_test_house")
    b.add_floor(0.0, H)
    hall = b.add_room("hallway", 0, [[0.0, 0.0], [10.0, 0.0], [10.0, 1.6], [0.0, 1.6]])
    north = {
        n: b.add_room(n, 0, [[x0, 1.7], [x1, 1.7], [x1, 6], [x0, 6]])
        for n, (x0, x1) in {"bedroom": (0.0, 3.3), "bathroom": (3.4, 6.6), "living room": (6.7, 10.0)}.items()
    }
    south = {n: b.add_room(n, 0, [[x0, -4.4], [x1, -4.4], [x1, -0.1], [x0, -0.1]])
             for n, (x0, x1) in {"kitchen": (0, 5), "gym": (5.1, 10)}.items()}  # fmt: skip
    floor = b.new_instance("floor", None, "beige")
    b.add_box(floor, (-T, -4.5, -0.1), (10 + T, 6 + T, 0.0))
    wall = b.new_instance("wall", None, "white")
    _wall_x(b, wall, 1.6, 0, 10, list(NORTH_DOORS.values()))
    _wall_x(b, wall, -0.1, 0, 10, list(SOUTH_DOORS.values()))
    _wall_x(b, wall, 6.0, -T, 10 + T, [])
    _wall_x(b, wall, -4.5, -T, 10 + T, [])
    for x in (-T, 10.0):
        _wall_y(b, wall, x, -4.5, 6.0)
    for x in (3.3, 6.6):
        _wall_y(b, wall, x, 1.7, 6.0)
    _wall_y(b, wall, 5.0, -4.4, -0.1)
    for name, x in NORTH_DOORS.items():
        b.add_doorway((x, 1.65), DOOR, 0, (hall, north[name]), "x")
    for name, x in SOUTH_DOORS.items():
        b.add_doorway((x, -0.05), DOOR, 0, (hall, south[name]), "x")
    bedroom, bathroom = north["bedroom"], north["bathroom"]
    _thing(b, "bed", bedroom, (0.8, 3.9, 0.0), (2.4, 5.9, 0.6), color="blue")
    _thing(b, "cabinet", bedroom, (2.5, 5.4, 0.0), (3.2, 5.9, 0.6), name="nightstand")
    _thing(b, "chest_of_drawers", bedroom, (0.1, 1.8, 0.0), (0.6, 3.0, 1.0), name="dresser", color="white")
    _thing(b, "toilet", bathroom, (3.6, 5.2, 0.0), (4.1, 5.9, 0.8), color="white")
    _thing(b, "sink", bathroom, (5.6, 5.4, 0.5), (6.4, 5.9, 0.9), color="white")
    _thing(b, "bathtub", bathroom, (5.8, 2.0, 0.0), (6.5, 3.8, 0.6), name="bathtub", color="white")
    _thing(b, "plant", hall, (9.5, 0.1, 0.0), (9.9, 0.5, 1.2), name="potted plant", color="green")
    _thing(b, "table", hall, (3.0, 0.1, 0.0), (4.2, 0.45, 0.8), name="console table")
    living = north["living room"]
    _thing(b, "sofa", living, (7.6, 5.05, 0.0), (9.6, 5.95, 0.85), name="sofa", color="gray")
    _thing(b, "tv_monitor", living, (8.1, 1.75, 0.6), (9.1, 1.95, 1.2), name="tv", color="black")
    _thing(b, "table", living, (8.2, 3.4, 0.0), (9.0, 4.0, 0.45), name="coffee table")
    _thing(b, "chair", living, (6.8, 4.6, 0.0), (7.6, 5.4, 0.9), name="armchair", color="red")
    _thing(b, "shelving", living, (9.5, 2.4, 0.0), (9.9, 4.2, 1.8), name="bookshelf")
    kitchen = south["kitchen"]
    _thing(b, "table", kitchen, (0.8, -2.6, 0.0), (2.2, -1.8, 0.75))
    _chairs(b, kitchen, [(1.1, -1.45), (1.9, -1.45), (1.1, -2.95), (1.9, -2.95)])
    _thing(b, "table", kitchen, (3.4, -3.3, 0.0), (4.2, -2.7, 0.75))
    _chairs(b, kitchen, [(3.05, -3.0), (4.55, -3.0)])
    _thing(b, "counter", kitchen, (0.1, -4.35, 0.0), (4.8, -3.75, 0.9), color="white")
    _thing(b, "appliances", kitchen, (4.2, -1.0, 0.0), (4.9, -0.3, 1.8), name="refrigerator", color="silver")
    gym = south["gym"]
    _thing(b, "gym_equipment", gym, (8.0, -3.9, 0.0), (9.8, -3.1, 1.3), name="treadmill", color="black")
    _thing(b, "gym_equipment", gym, (5.4, -3.9, 0.0), (6.4, -3.3, 1.2), name="exercise bike", color="black")
    _thing(b, "seating", gym, (6.2, -1.6, 0.0), (7.6, -1.2, 0.5), name="weight bench", color="black")
    return b.build()


@pytest.fixture(scope="module")
def house() -> SceneSource:
    scene = human_house()
    return SceneSource(scene, "synth/human/human_test_house.glb", NavMesh.from_scene(scene))


@pytest.fixture(scope="module")
def facts(house: SceneSource) -> rel.SceneFacts:
    return rel.SceneFacts.from_scene(house.scene)


def _lm(facts: rel.SceneFacts, category: str, name: str | None = None, room: str | None = None) -> list[Landmark]:
    rooms = {r.id: r.type for r in facts.scene.rooms}
    return [it for it in facts.items if it.category == category and (name is None or it.name == name)
            and (room is None or rooms.get(it.room_id if it.room_id is not None else -1) == room)]  # fmt: skip


def _texts(house: SceneSource, facts: rel.SceneFacts, a: list[float], b: list[float], yaw: float, n: int) -> list[str]:
    nm = house.navmesh
    path = np.asarray(nm.shortest_path(nm.snap_point(a), nm.snap_point(b)))
    route = read_route(house.scene, path, yaw, HUMAN)
    return [describe_human(route, Walk.of(path), facts, np.random.default_rng(k)) for k in range(n)]


def test_relations_hold_by_construction(facts: rel.SceneFacts) -> None:
    tables = sorted(_lm(facts, "table", room="kitchen"), key=lambda t: t.instance_id)
    assert [rel.chairs_around(facts, t) for t in tables] == [4, 2]
    coffee = _lm(facts, "table", "coffee table")[0]
    pairs = rel.pairs_around(facts, facts.centre(coffee), coffee.room_id, exclude=coffee.instance_id)
    assert ("sofa", "tv") in {(a.name, b.name) for a, b in pairs}
    hall = next(r for r in facts.scene.rooms if r.type == "hallway")
    assert rel.at_hallway_end(hall, np.array([9.5, 0.8, 0.0]), np.array([1.0, 0.0]))
    assert not rel.at_hallway_end(hall, np.array([5.0, 0.8, 0.0]), np.array([1.0, 0.0]))
    assert not rel.at_hallway_end(hall, np.array([9.5, 0.8, 0.0]), np.array([-1.0, 0.0]))  # walking away from it
    gym = next(r for r in facts.scene.rooms if r.type == "gym")
    lm = rel.distinctive(facts, gym.id, 0)
    assert lm is not None and lm.name == "treadmill"


def test_doors_are_counted_on_each_side_of_the_walk(facts: rel.SceneFacts) -> None:
    hall = next(r for r in facts.scene.rooms if r.type == "hallway")
    by_x = {round(float(d.center[0]), 1): d for d in facts.doorways}
    west, east = np.array([0.3, 0.8]), np.array([9.7, 0.8])
    assert rel.door_ordinal(facts, hall, west, by_x[7.2]) == (3, "left")
    assert rel.door_ordinal(facts, hall, west, by_x[1.6]) == (1, "left")
    assert rel.door_ordinal(facts, hall, west, by_x[7.5]) == (2, "right")
    assert rel.door_ordinal(facts, hall, np.array([3.3, 0.8]), by_x[7.5]) == (1, "right")  # the kitchen's is behind
    assert rel.door_ordinal(facts, hall, east, by_x[1.6]) == (3, "right")  # walking west the sides swap
    assert rel.door_ordinal(facts, hall, east, by_x[2.5]) == (2, "left")
    assert rel.door_ordinal(facts, hall, np.array([1.6, 0.8]), by_x[1.6]) is None  # the door one came in by


def test_a_door_is_named_by_its_true_place(house: SceneSource, facts: rel.SceneFacts) -> None:
    texts = _texts(house, facts, [1.0, 3.0, 0.0], [8.5, -2.0, 0.0], -np.pi / 2, 80)  # bedroom -> gym
    said = Counter(m for t in texts for m in re.findall(r"(\w+) door on the (left|right)", t.lower()))
    assert said and set(said) == {("second", "right")}
    assert any("exercise equipment" in t or "treadmill" in t or "gym" in t or "exercise room" in t for t in texts)


def test_the_goal_relation_varies_and_holds(house: SceneSource, facts: rel.SceneFacts) -> None:
    # bedroom -> just south of the coffee table, facing it: between it and the TV, in front of it
    texts = _texts(house, facts, [1.0, 3.0, 0.0], [8.6, 3.1, 0.0], 0.0, 120)
    last = [re.split(r"(?<=\.) ", t)[-1].lower() for t in texts]
    living = {w for n in ("sofa", "tv", "coffee table", "armchair", "bookshelf") for w in words_for(n)}
    pairs = [m for s in last for m in re.findall(r"between the ([\w ]+?) and the ([\w ]+?)(?: in the|,|$| with)", s)]
    assert pairs and all(a in living and b in living for a, b in pairs)  # only what stands in the living room
    assert any("coffee table" in s for s in last)
    relations = {r for s in last for r in ("in front of", "next to", "near", "between", "in the") if r in s}
    assert len(relations) >= 3
    assert not any("end of the hall" in s or "stairs" in s for s in last)
    assert all(t.count("the table with") == 0 for t in texts)  # no such table in the living room


def test_the_end_of_the_hallway(house: SceneSource, facts: rel.SceneFacts) -> None:
    texts = _texts(house, facts, [1.0, 3.0, 0.0], [9.6, 0.8, 0.0], -np.pi / 2, 60)  # bedroom -> hallway end
    assert any("end of the hall" in t.split(". ")[-1] for t in texts)


def test_a_table_is_told_apart_by_its_chairs(house: SceneSource, facts: rel.SceneFacts) -> None:
    texts = _texts(house, facts, [1.0, 3.0, 0.0], [1.5, -1.0, 0.0], -np.pi / 2, 120)  # bedroom -> beside the table
    phrases = Counter(m for t in texts for m in re.findall(r"table with (\w+) chairs", t))
    assert phrases and set(phrases) == {"four"}


def test_target_lengths_follow_the_configured_quantiles() -> None:
    rng = np.random.default_rng(0)
    cfg = HumanConfig(words_median=25.0, words_p90=41.0)
    w = np.array([draw_words(rng, cfg) for _ in range(4000)])
    assert np.median(w) == pytest.approx(25, abs=1)
    assert np.percentile(w, 90) == pytest.approx(41, abs=2)
    assert w.mean() == pytest.approx(26.9, abs=1.0)  # a log-normal's mean: median * exp(sigma^2 / 2)


def _many(house: SceneSource, facts: rel.SceneFacts, n: int) -> list[str]:
    rng = np.random.default_rng(7)
    nm = house.navmesh
    out: list[str] = []
    while len(out) < n:
        a, b = nm.sample_navigable_point(rng), nm.sample_navigable_point(rng)
        if not 4.0 <= nm.geodesic_distance(a, b) <= 16.0:
            continue
        path = np.asarray(nm.shortest_path(a, b))
        route = read_route(house.scene, path, float(rng.uniform(-np.pi, np.pi)), HUMAN)
        out.append(describe_human(route, Walk.of(path), facts, rng))
    return out


@pytest.fixture(scope="module")
def many(house: SceneSource, facts: rel.SceneFacts) -> list[str]:
    return _many(house, facts, 300)


def test_lengths_and_sentences_match_the_train_facts(many: list[str]) -> None:
    words = np.array([len(t.split()) for t in many])
    sentences = np.array([sentence_count(t) for t in many])
    assert words.mean() == pytest.approx(26.6, abs=2.0)
    assert np.median(words) == pytest.approx(25, abs=2.0)
    assert np.percentile(words, 90) == pytest.approx(41, abs=4.0)
    assert sentences.mean() == pytest.approx(2.5, abs=0.3)


def test_last_sentences_open_as_in_the_train_table(many: list[str]) -> None:
    last = [re.split(r"(?<=[.!?]) ", t)[-1].lower().rstrip(".") for t in many]
    openings = Counter(" ".join(s.split()[:3]) for s in last)
    in_table = sum(c for o, c in openings.items() if o in TRAIN_OPENINGS)
    assert in_table / len(last) >= 0.4  # train: 45 % of all last sentences open with one of its top 30
    ours = np.array([openings.get(o, 0) for o in TRAIN_OPENINGS], dtype=float)
    train = np.array(list(TRAIN_OPENINGS.values()), dtype=float)
    tv = 0.5 * np.abs(ours / ours.sum() - train / train.sum()).sum()
    assert tv < 0.5  # total variation distance over the table's openings
    stop_wait = sum(c for o, c in openings.items() if o in TRAIN_OPENINGS and o.split()[0] in ("stop", "wait"))
    share = stop_wait / in_table
    train_share = sum(c for o, c in TRAIN_OPENINGS.items() if o.split()[0] in ("stop", "wait")) / train.sum()
    assert share == pytest.approx(train_share, abs=0.15)
    assert openings["wait there"] > 0 and openings["stop once you"] > 0  # bare last sentences too


def test_every_human_instruction_names_only_what_the_house_has(many: list[str]) -> None:
    text = " ".join(many).lower()
    for absent in ("stairs", "fireplace", "piano", "pool table", "shower", "microwave"):
        assert absent not in text
    assert "table with two chairs" not in text or "table with four chairs" in text  # both exist, only the kitchen's


def test_generate_vln_writes_human_style_r2r(house: SceneSource) -> None:
    cfg = VlnGenConfig(style="human", episodes_per_scene=6, seed=4, min_geodesic_m=3.0, target_mean_m=6.0,
                       max_geodesic_m=12.0)  # fmt: skip
    ds = generate_vln([house], cfg)
    assert ds.kind == "r2r" and len(ds) == 6 and ds.vocab is not None
    again = generate_vln([house], cfg)
    assert [e.instruction.text for e in ds.episodes if e.instruction] == [
        e.instruction.text for e in again.episodes if e.instruction
    ]
    assert all(e.instruction is not None and e.instruction.language == "en-US" for e in ds.episodes)


def test_an_open_plan_zone_is_no_door() -> None:
    """A kitchen and a dining area on one 8 x 4 m floor, joined by a 2.4 m opening (no wall)."""
    b = SceneBuilder("open_zones")
    b.add_floor(0.0, H)
    kitchen = b.add_room("kitchen", 0, [[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]])
    dining = b.add_room("dining room", 0, [[4.0, 0.0], [8.0, 0.0], [8.0, 4.0], [4.0, 4.0]])
    floor = b.new_instance("floor", None)
    b.add_box(floor, (0.0, 0.0, -0.1), (8.0, 4.0, 0.0))
    b.add_doorway((4.0, 2.0), 2.4, 0, (kitchen, dining), "y")
    _thing(b, "counter", kitchen, (0.1, 0.1, 0.0), (0.7, 3.9, 0.9), name="kitchen counter")
    _thing(b, "table", dining, (6.5, 1.5, 0.0), (7.5, 2.5, 0.75), name="dining table")
    scene = b.build()
    src = SceneSource(scene, "synth/open/open_zones.glb", NavMesh.from_scene(scene))
    texts = _texts(src, rel.SceneFacts.from_scene(scene), [1.5, 2.0, 0.0], [5.0, 2.2, 0.0], 0.0, 60)
    assert not any("door" in t.lower() for t in texts)
    assert any("dining area" in t for t in texts)
