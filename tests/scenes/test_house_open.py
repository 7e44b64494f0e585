"""Open-style houses: determinism, names, open-plan zones, outdoor rooms, stairs, and the navmesh."""

from __future__ import annotations

from functools import cache
from pathlib import Path

import numpy as np
import pytest
from tests.scenes.house_checks import boxes, overlaps

from hsgm.errors import ConfigError
from hsgm.scenes.categories import COLOR_NAMES, MPCAT40, OUTDOOR_ROOM_TYPES, ROOM_TYPES
from hsgm.scenes.house import HouseConfig, generate_house
from hsgm.scenes.house_open import OpenHouse, build_open_house
from hsgm.scenes.model import TEXTURES, Room, Scene
from hsgm.scenes.names import OBJECT_NAMES, ROOM_WORDS, category_of, words_for
from hsgm.sim.navmesh import NavMesh

# (seed, floors) chosen to cover every footprint and stair shape (see test_shapes_and_stairs_are_covered)
HOUSES = ((115, 2), (106, 2), (113, 2), (110, 2), (112, 1), (104, 1))
AGENT_RADIUS = 0.2


@cache
def house(seed: int, floors: int) -> OpenHouse:
    return build_open_house(seed, floors)


@cache
def navmesh(seed: int, floors: int) -> NavMesh:
    return NavMesh.from_scene(house(seed, floors).scene)


def _room_points(nm: NavMesh, scene: Scene, room: Room) -> np.ndarray:
    """Navigable points (N, 3) on a 0.2 m grid inside a room's polygon, on its floor."""
    z = scene.floors[room.floor].height
    lo, hi = room.polygon.min(axis=0), room.polygon.max(axis=0)
    xs, ys = np.meshgrid(np.arange(lo[0] + 0.1, hi[0], 0.2), np.arange(lo[1] + 0.1, hi[1], 0.2))
    cand = np.stack([xs.ravel(), ys.ravel()], axis=1)
    cand = cand[room.contains(cand)]
    pts = [np.array([c[0], c[1], z]) for c in cand]
    return np.array([p for p in pts if nm.is_navigable(p)])


def test_same_seed_same_house_other_seed_or_style_differs() -> None:
    a, b = generate_house(105, 2, style="open"), generate_house(105, 2, style="open")
    assert a.content_hash() == b.content_hash()
    assert generate_house(106, 2, style="open").content_hash() != a.content_hash()
    assert generate_house(105, 2).content_hash() != a.content_hash()  # the spine style
    with pytest.raises(ConfigError, match="unknown style 'loft'"):
        generate_house(1, 1, style="loft")


def test_shapes_and_stairs_are_covered() -> None:
    shapes = {house(s, f).plan.shape for s, f in HOUSES}
    stairs = {house(s, f).plan.stairs.shape for s, f in HOUSES if f == 2}  # type: ignore[union-attr]
    assert shapes == {"rect", "L", "U"}
    assert stairs == {"straight", "L", "U"}


@pytest.mark.parametrize(("seed", "floors"), HOUSES)
def test_every_instance_is_named_and_its_name_knows_its_category(seed: int, floors: int) -> None:
    scene = house(seed, floors).scene
    room_ids = {r.id for r in scene.rooms}
    for inst in scene.instances.values():
        assert inst.name is not None and inst.label == inst.name
        assert category_of(inst.name) == inst.category, inst
        assert inst.category in MPCAT40 and inst.color_name in COLOR_NAMES and inst.texture in TEXTURES
        if inst.category != "wall":
            assert inst.room_id in room_ids, inst
    names = {i.name for i in scene.instances.values()}
    assert {"kitchen counter", "sofa", "refrigerator", "bed", "toilet", "front door", "door frame"} <= names
    assert len(names & {"rug", "potted plant", "trash can", "clock", "floor lamp", "table lamp", "picture"}) >= 5
    assert len(names) >= 35


def test_name_table_has_synonyms_and_room_words() -> None:
    assert OBJECT_NAMES["sofa"].category == "sofa" and "couch" in words_for("sofa")
    assert category_of("treadmill") == "gym_equipment" and category_of("pool table") == "table"
    assert category_of("piano") == "furniture" and category_of("clock") == "objects"
    assert category_of("dumbbell rack") == "gym_equipment" and category_of("shoe rack") == "shelving"
    assert set(ROOM_WORDS) == set(ROOM_TYPES)
    assert "exercise room" in ROOM_WORDS["gym"] and "foyer" in ROOM_WORDS["entryway"]


@pytest.mark.parametrize(("seed", "floors"), HOUSES)
def test_rooms_types_floors_and_outdoor_rooms(seed: int, floors: int) -> None:
    h = house(seed, floors)
    scene = h.scene
    assert len(scene.floors) == floors
    types = [r.type for r in scene.rooms]
    assert set(types) <= set(ROOM_TYPES)
    assert {"kitchen", "living room", "entryway", "bedroom", "bathroom"} <= set(types)
    assert len(set(types) - set(ROOM_TYPES[:10])) >= 2  # at least two of the open style's own types
    for f in scene.floors:
        indoor = [r for r in scene.rooms if r.floor == f.index and r.type not in OUTDOOR_ROOM_TYPES]
        assert 6 <= len(indoor) <= 12
    outdoor = [r for r in scene.rooms if r.type in OUTDOOR_ROOM_TYPES]
    for r in outdoor:  # an outdoor room has a floor but no ceiling and no walls of its own
        cats = {i.category for i in scene.instances.values() if i.room_id == r.id}
        assert "floor" in cats and "ceiling" not in cats and "wall" not in cats


@pytest.mark.parametrize(("seed", "floors"), HOUSES)
def test_great_room_zones_have_no_wall_between_them(seed: int, floors: int) -> None:
    """Each zone join is a Doorway with no structure along its whole clear stretch (below 2 m)."""
    h = house(seed, floors)
    scene = h.scene
    joins = scene.metadata["open_plan"]["joins"]
    ground = {scene.rooms[i].type for j in joins if j["floor"] == 0 for i in j["rooms"]}
    assert {"kitchen", "living room"} <= ground
    slo, shi, _ = boxes(h, {"structure"})
    for j in joins:
        d = scene.doorways[j["doorway"]]
        assert tuple(j["rooms"]) == d.rooms
        z0 = scene.floors[d.floor].height
        along = 0 if d.axis == "x" else 1
        lo, hi = np.r_[d.center, z0 + 0.02], np.r_[d.center, z0 + 2.0]
        lo[along] -= d.width / 2 - 0.005
        hi[along] += d.width / 2 - 0.005
        lo[1 - along] -= 0.05
        hi[1 - along] += 0.05
        assert len(overlaps(lo[None], hi[None], slo, shi)) == 0, j
        ends = np.array(j["ends"])
        length = float(np.linalg.norm(ends[1] - ends[0]))
        assert d.width <= length + 1e-6
        if not j["low_wall"]:
            assert d.width == pytest.approx(length - 0.16, abs=0.02)  # door-frame face to door-frame face


@pytest.mark.parametrize(("seed", "floors"), HOUSES)
def test_furniture_intersects_neither_walls_nor_other_furniture(seed: int, floors: int) -> None:
    """Contact is allowed; shared volume > 1 mm is not. Rugs lie under furniture by design."""
    h = house(seed, floors)
    flo, fhi, fid = boxes(h, {"furniture", "mount"})
    slo, shi, _ = boxes(h, {"structure"})
    assert len(flo) > 500
    assert len(overlaps(flo, fhi, slo, shi)) == 0
    pairs = overlaps(flo, fhi, flo, fhi)
    assert not [(i, j) for i, j in pairs if fid[i] != fid[j]]


@pytest.mark.parametrize(("seed", "floors"), HOUSES)
def test_doorways_clear_for_furniture_and_join_every_room(seed: int, floors: int) -> None:
    h = house(seed, floors)
    scene = h.scene
    blo, bhi, _ = boxes(h, {"structure", "furniture", "mount"})
    joined = set()
    for d in scene.doorways:
        assert d.width >= 2 * AGENT_RADIUS + 0.4
        z0 = scene.floors[d.floor].height
        along = 0 if d.axis == "x" else 1
        lo, hi = np.r_[d.center, z0 + 0.02], np.r_[d.center, z0 + 2.0]
        lo[along] -= d.width / 2 - 0.005
        hi[along] += d.width / 2 - 0.005
        lo[1 - along] -= 0.3
        hi[1 - along] += 0.3
        assert len(overlaps(lo[None], hi[None], blo, bhi)) == 0, d
        joined |= set(d.rooms)
    assert joined == {r.id for r in scene.rooms}


@pytest.mark.parametrize(("seed", "floors"), HOUSES)
def test_one_floor_level_island_reaches_every_room(seed: int, floors: int) -> None:
    """All navmesh at floor level is one island (the stairs join the floors); every room is on it."""
    scene, nm = house(seed, floors).scene, navmesh(seed, floors)
    v, f = nm.triangles()
    centre = v[f].mean(axis=1)
    heights = np.array([fl.height for fl in scene.floors])
    at_floor = np.min(np.abs(centre[:, 2][:, None] - heights[None]), axis=1) < 0.05
    sample = centre[at_floor][:: max(1, int(at_floor.sum()) // 400)]
    assert len({nm.island(p) for p in sample}) == 1
    main = nm.island(sample[0])
    for room in scene.rooms:
        pts = _room_points(nm, scene, room)
        assert len(pts) > 0, room.type
        assert any(nm.island(p) == main for p in pts[:: max(1, len(pts) // 8)]), room.type


@pytest.mark.parametrize(("seed", "floors"), HOUSES)
def test_each_doorway_is_passable_straight_through(seed: int, floors: int) -> None:
    scene, nm = house(seed, floors).scene, navmesh(seed, floors)
    for d in scene.doorways:
        z = scene.floors[d.floor].height
        normal = np.array([0.0, 1.0]) if d.axis == "x" else np.array([1.0, 0.0])
        along = normal[::-1]
        ok = False
        for s in np.linspace(-(d.width / 2 - 0.3), d.width / 2 - 0.3, max(1, int(d.width / 0.5)) | 1):
            a = np.r_[d.center + s * along - 0.5 * normal, z]
            b = np.r_[d.center + s * along + 0.5 * normal, z]
            if nm.is_navigable(a) and nm.is_navigable(b) and nm.geodesic_distance(a, b) < 1.3:
                ok = True
                break
        assert ok, d


@pytest.mark.parametrize(("seed", "floors"), [(s, f) for s, f in HOUSES if f == 2])
def test_stairs_climb_by_equal_risers_and_join_the_floors(seed: int, floors: int) -> None:
    h = house(seed, floors)
    scene, nm = h.scene, navmesh(seed, floors)
    (st,) = scene.metadata["stairs"]
    assert st["rise"] <= 0.18 and st["run"] >= 0.25
    rise_total = scene.floors[1].height - scene.floors[0].height
    assert st["risers"] * st["rise"] == pytest.approx(rise_total)
    steps = [p for p in h.parts if scene.instances[p.instance].category == "stairs"]
    tops = np.unique(np.round([p.hi[2] for p in steps], 6))
    assert np.allclose(np.diff(np.r_[0.0, tops, rise_total]), st["rise"])  # every riser equal, none missing
    assert len(st["flights"]) == {"straight": 1, "L": 2, "U": 2}[st["shape"]]
    bottom, top = np.array(st["bottom"]), np.array(st["top"])
    assert nm.is_navigable(bottom) and nm.is_navigable(top)
    walked = nm.geodesic_distance(bottom, top)
    treads = sum(fl["steps"] for fl in st["flights"]) * st["run"]
    assert treads <= walked < treads + 2 * st["width"] + 3.0


def test_density_zero_leaves_the_building_only() -> None:
    scene = build_open_house(104, 1, HouseConfig(furniture_density=0.0)).scene
    names = {i.name for i in scene.instances.values()}
    assert names <= {"wall", "low wall", "floor", "ceiling", "door frame", "glass door", "front door",
                     "patio floor", "balcony floor", "balcony railing", "stairs", "railing"}


def test_spine_houses_stay_unnamed() -> None:
    """The spine style keeps its output (and so its content hashes and splits): no names."""
    assert all(i.name is None for i in generate_house(2, 1).instances.values())


def test_builtin_open_houses_are_listed_cached_and_named_apart(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from hsgm.errors import SceneError
    from hsgm.scenes import builtin

    monkeypatch.setenv("HSGM_DATA", str(tmp_path))
    houses = builtin.BUILTIN_OPEN_HOUSES
    floors = [f for _, f in houses]
    assert len(houses) == 20 and len(set(houses)) == 20
    assert floors.count(2) >= 8 and floors[:12].count(2) >= 6
    assert not {s for s, _ in houses} & {s for s, _ in builtin.BUILTIN_HOUSES}
    index = floors.index(1)
    seed = houses[index][0]
    assert builtin.builtin_open_name(index) == f"house_open_v{builtin.OPEN_GENERATOR_VERSION}_s{seed}_1f"
    first = builtin.builtin_open_house(index)
    path = builtin.builtin_open_path(index)
    assert path.is_file() and path.with_name(path.stem + ".semantic.json").is_file()
    again = builtin.builtin_open_house(index)  # loaded from the cache, names and all
    assert again.content_hash() == first.content_hash()
    assert again.metadata["style"] == "open" and again.metadata["seed"] == seed
    assert {i.name for i in again.instances.values()} == {i.name for i in first.instances.values()}
    with pytest.raises(SceneError, match="open house index 20 is out of range"):
        builtin.builtin_open_house(20)


def test_cli_generates_an_open_house_and_refuses_an_unknown_style(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from hsgm.cli.scene import app
    from hsgm.scenes.io import load_scene

    runner = CliRunner()
    res = runner.invoke(app, ["generate", "--style", "open", "--seed", "104", "--out", str(tmp_path), "--no-navmesh"])
    assert res.exit_code == 0, res.output
    scene = load_scene(tmp_path / "house_open_104_1f.glb")
    assert scene.content_hash() == house(104, 1).scene.content_hash()
    assert (tmp_path / "house_open_104_1f.topdown.png").is_file()
    bad = runner.invoke(app, ["generate", "--style", "loft", "--out", str(tmp_path)])
    assert bad.exit_code != 0 and isinstance(bad.exception, ConfigError)


def test_builders_racing_for_one_cached_house_all_succeed(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Several threads (as several processes would) build the same uncached house at once."""
    import threading

    from hsgm.scenes import builtin, samples

    start = threading.Barrier(4)

    def generate(seed: int, floors: int, style: str = "spine") -> Scene:
        start.wait(timeout=30)  # all four are past the cache check before any writes
        return samples.two_room_house()

    monkeypatch.setattr(builtin, "generate_house", generate)
    path = tmp_path / "house.glb"
    errors: list[BaseException] = []

    def build() -> None:
        try:
            builtin._cached(path, 1, 1, "open")
        except BaseException as exc:  # recorded for the assertion below
            errors.append(exc)

    threads = [threading.Thread(target=build) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    assert builtin.load_scene(path).content_hash() == samples.two_room_house().content_hash()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["house.glb", "house.semantic.json"]
