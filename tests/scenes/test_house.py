"""Procedural houses: determinism, limits, geometry checks on part records, reachability."""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest
from PIL import Image
from tests.scenes.house_checks import boxes, overlaps

from hsgm.errors import ConfigError, SceneError
from hsgm.scenes.builder import SceneBuilder
from hsgm.scenes.categories import COLOR_NAMES, MPCAT40, ROOM_TYPES, STRUCTURE
from hsgm.scenes.house import GeneratedHouse, HouseConfig, build_house, generate_house
from hsgm.scenes.house.furniture import Furnisher, RoomSpace
from hsgm.scenes.house.parts import Canvas, PlanTransform, Rect
from hsgm.scenes.model import TEXTURES
from hsgm.scenes.topdown import ROOM_FILL, WALL_RGB, render_topdown
from hsgm.sim.navmesh import NavMesh

HOUSES = ((0, 1), (1, 1), (8, 1), (0, 2), (1, 2))  # (8, 1): bedroom wings both sides
# Independent sanity bounds on room interiors (m2): nobody has a 15 m2 closet or a 4 m2 bedroom.
INTERIOR_AREA = {
    "bedroom": (6.0, 30.0), "bathroom": (2.5, 12.0), "kitchen": (5.0, 32.0), "living room": (10.0, 52.0),
    "dining room": (6.0, 32.0), "hallway": (2.0, 70.0), "landing": (2.0, 70.0), "office": (4.5, 20.0),
    "laundry room": (2.5, 11.0), "closet": (1.2, 9.0),
}


@cache
def house(seed: int, floors: int) -> GeneratedHouse:
    return build_house(seed, floors)


@cache
def navmesh(seed: int, floors: int) -> NavMesh:
    return NavMesh.from_scene(house(seed, floors).scene)


def test_same_seed_same_scene_and_different_seed_differs() -> None:
    a, b = generate_house(7, 2), generate_house(7, 2)
    assert a.content_hash() == b.content_hash()
    assert generate_house(8, 2).content_hash() != a.content_hash()
    assert generate_house(7, 1).content_hash() != a.content_hash()


@pytest.mark.parametrize(("seed", "floors"), HOUSES)
def test_default_limits_rooms_and_area_per_floor(seed: int, floors: int) -> None:
    h = house(seed, floors)
    assert len(h.scene.floors) == floors
    for fp in h.plan.floors:
        assert 6 <= len(fp.rooms) <= 12
        assert 80.0 <= fp.area <= 300.0
    for f in h.scene.floors:
        rooms = [r for r in h.scene.rooms if r.floor == f.index]
        assert 6 <= len(rooms) <= 12
        assert sum(r.area for r in rooms) >= 0.8 * 80.0
    types = [r.type for r in h.scene.rooms]
    assert "kitchen" in types and "living room" in types and "bedroom" in types and "bathroom" in types


@pytest.mark.parametrize(("seed", "floors"), HOUSES)
def test_room_interiors_have_sensible_areas(seed: int, floors: int) -> None:
    for r in house(seed, floors).scene.rooms:
        assert r.type in ROOM_TYPES
        lo, hi = INTERIOR_AREA[r.type]
        assert lo <= r.area <= hi, (r.type, r.area)


@pytest.mark.parametrize(("seed", "floors"), HOUSES)
def test_category_colour_and_texture_tables_are_complete(seed: int, floors: int) -> None:
    scene = house(seed, floors).scene
    room_ids = {r.id for r in scene.rooms}
    for inst in scene.instances.values():
        assert inst.category in MPCAT40 and inst.category != "void"
        assert inst.color_name in COLOR_NAMES
        assert inst.texture in TEXTURES
        if inst.category != "wall":  # only the exterior leaf belongs to no room
            assert inst.room_id in room_ids, inst
    cats = {i.category for i in scene.instances.values()}
    assert {"bed", "sofa", "toilet", "table", "counter", "picture", "door", "window"} <= cats
    assert len(cats) >= 20
    assert (floors == 2) == ("stairs" in cats)


def test_configurable_size_and_bad_config() -> None:
    small = build_house(3, 1, HouseConfig(rooms_min=4, rooms_max=7, area_min=50.0, area_max=110.0))
    assert 4 <= len(small.scene.rooms) <= 7
    assert 50.0 <= small.plan.floors[0].area <= 110.0
    empty = build_house(3, 1, HouseConfig(furniture_density=0.0)).scene
    assert {i.category for i in empty.instances.values()} <= STRUCTURE
    with pytest.raises(ConfigError, match="door_width"):
        HouseConfig(door_width=0.7)
    with pytest.raises(ConfigError, match="stair"):
        HouseConfig(stair_max_rise=0.2)
    with pytest.raises(SceneError, match="floors must be 1 or 2"):
        generate_house(0, 3)


@pytest.mark.parametrize(("seed", "floors"), HOUSES)
def test_furniture_intersects_neither_walls_nor_other_furniture(seed: int, floors: int) -> None:
    """Contact is allowed (cushion on a sofa, picture on a wall); shared volume > 1 mm is not."""
    h = house(seed, floors)
    flo, fhi, fid = boxes(h, {"furniture", "mount"})
    slo, shi, _ = boxes(h, {"structure"})
    assert len(flo) > 100
    assert len(overlaps(flo, fhi, slo, shi)) == 0
    pairs = overlaps(flo, fhi, flo, fhi)
    assert not [(i, j) for i, j in pairs if fid[i] != fid[j]]


@pytest.mark.parametrize(("seed", "floors"), HOUSES)
def test_doorways_are_wide_open_and_join_every_room(seed: int, floors: int) -> None:
    h = house(seed, floors)
    scene = h.scene
    blo, bhi, _ = boxes(h, {"structure", "furniture", "mount"})
    joined = set()
    for d in scene.doorways:
        assert d.width >= 0.8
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


@pytest.mark.parametrize("seed", [0, 1])
def test_stairs_have_real_steps_and_headroom(seed: int) -> None:
    h = house(seed, 2)
    scene = h.scene
    (st,) = scene.metadata["stairs"]
    assert st["floors"] == [0, 1]
    assert st["rise"] <= 0.18 and st["run"] >= 0.25
    assert st["risers"] * st["rise"] == pytest.approx(scene.floors[1].height - scene.floors[0].height)
    steps = [p for p in h.parts if scene.instances[p.instance].category == "stairs"]
    tops = np.array(sorted(p.hi[2] for p in steps))
    assert np.diff(np.r_[0.0, tops, scene.floors[1].height]).max() <= 0.18 + 1e-9
    along = 0 if abs(st["direction"][0]) > 0.5 else 1
    depths = [p.hi[along] - p.lo[along] for p in steps]
    assert min(depths) >= 0.25 - 1e-9
    slo, shi, _ = boxes(h, {"structure"})
    for p in steps:  # 1.3 m of headroom over every tread, inside the handrail
        lo, hi = np.array(p.lo, float), np.array(p.hi, float)
        lo[1 - along] += 0.06
        hi[1 - along] -= 0.06
        lo[2], hi[2] = p.hi[2] + 0.01, p.hi[2] + 1.3
        assert len(overlaps(lo[None], hi[None], slo, shi)) == 0


def _room_point(nm: NavMesh, scene, room) -> np.ndarray | None:  # type: ignore[no-untyped-def]
    z = scene.floors[room.floor].height
    lo, hi = room.polygon.min(axis=0), room.polygon.max(axis=0)
    xs, ys = np.meshgrid(np.arange(lo[0] + 0.25, hi[0] - 0.2, 0.2), np.arange(lo[1] + 0.25, hi[1] - 0.2, 0.2))
    cand = np.stack([xs.ravel(), ys.ravel()], axis=1)
    cand = cand[room.contains(cand)]
    for c in cand[np.argsort(np.linalg.norm(cand - cand.mean(axis=0), axis=1))]:
        p = np.array([c[0], c[1], z])
        if nm.is_navigable(p):
            return p
    return None


@pytest.mark.parametrize(("seed", "floors"), [(0, 1), (8, 1), (0, 2), (1, 2)])
def test_every_room_reachable_from_every_other(seed: int, floors: int) -> None:
    scene, nm = house(seed, floors).scene, navmesh(seed, floors)
    pts = [_room_point(nm, scene, r) for r in scene.rooms]
    assert all(p is not None for p in pts), [r.type for r, p in zip(scene.rooms, pts, strict=True) if p is None]
    for i in range(1, len(pts)):
        d = nm.geodesic_distance(pts[0], pts[i])
        assert np.isfinite(d), (scene.rooms[0].type, scene.rooms[i].type)
        assert d >= np.linalg.norm(pts[0][:2] - pts[i][:2]) - 1e-3


@pytest.mark.parametrize(("seed", "floors"), [(0, 1), (1, 2)])
def test_each_doorway_is_passable_for_the_agent(seed: int, floors: int) -> None:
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
                ok = True  # straight through the opening, not around
                break
        assert ok, d


@pytest.mark.parametrize("seed", [0, 1])
def test_stairs_join_the_floors_on_the_navmesh(seed: int) -> None:
    scene, nm = house(seed, 2).scene, navmesh(seed, 2)
    (st,) = scene.metadata["stairs"]
    bottom, top = np.array(st["bottom"]), np.array(st["top"])
    assert nm.is_navigable(bottom) and nm.is_navigable(top)
    d = nm.geodesic_distance(bottom, top)
    flight = (st["risers"] - 1) * st["run"]
    assert flight <= d < flight + 3.0


@pytest.mark.parametrize(("seed", "floors"), HOUSES)
def test_mesh_has_a_reasonable_triangle_count_and_no_waste(seed: int, floors: int) -> None:
    """Generation speed is `hsgm bench`'s; here: every triangle and vertex the house makes is needed."""
    scene = house(seed, floors).scene
    v, f = np.asarray(scene.vertices), np.asarray(scene.faces)
    assert 2_000 * floors <= len(f) <= 200_000 * floors
    area = 0.5 * np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), axis=1)
    assert area.min() > 1e-8  # no degenerate triangles
    assert len(np.unique(np.sort(f, axis=1), axis=0)) == len(f)  # no triangle twice
    assert np.unique(f).size == len(v)  # no vertex left unused


def test_furnisher_keeps_a_clear_walkway() -> None:
    """Two 0.8 m deep pieces on opposite walls of a 2 m wide room would leave 0.4 m: refused."""
    canvas = Canvas(SceneBuilder("t"), PlanTransform())
    room = canvas.instance("floor", None, "white")
    space = RoomSpace(Rect(0.0, 0.0, 2.0, 3.0), keepouts=[], probes=[Rect(0.8, 0.35, 1.2, 0.6)])
    f = Furnisher(canvas, np.random.default_rng(0), space, 0.0, room, 1.0)
    assert f.on_wall(1.0, 0.8, 0.9, sides=("W",)) is not None
    assert f.on_wall(1.0, 0.8, 0.9, sides=("E",)) is None
    assert f.on_wall(1.0, 0.5, 0.9, sides=("E",), front=0.0) is not None  # 0.7 m left: fits


def test_topdown_png_has_two_panels_rooms_and_walls(tmp_path) -> None:  # type: ignore[no-untyped-def]
    scene = house(1, 2).scene
    out = render_topdown(scene, tmp_path / "plan.png")
    img = np.asarray(Image.open(out).convert("RGB"))
    assert 1300 <= img.shape[1] <= 1600
    left, right = img[:, : img.shape[1] // 2], img[:, img.shape[1] // 2:]
    for half in (left, right):
        colours = {tuple(c) for c in half.reshape(-1, 3)[::7].tolist()}
        assert WALL_RGB in colours and ROOM_FILL["bedroom"] in colours
    one = np.asarray(Image.open(render_topdown(scene, tmp_path / "f1.png", floor=1)))
    assert one.shape[0] > img.shape[0]  # one floor alone is drawn at a larger scale
    with pytest.raises(SceneError, match="no floor 5"):
        render_topdown(scene, tmp_path / "x.png", floor=5)


def test_builtin_houses_are_cached_and_a_third_have_two_floors(tmp_path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    from hsgm.scenes import builtin

    monkeypatch.setenv("HSGM_DATA", str(tmp_path))
    floors = [f for _, f in builtin.BUILTIN_HOUSES]
    assert floors.count(2) * 3 >= len(floors)
    assert len(set(builtin.BUILTIN_HOUSES)) == len(builtin.BUILTIN_HOUSES)
    index = floors.index(1)
    first = builtin.builtin_house(index)
    path = builtin.builtin_path(index)
    assert path.is_file() and path.with_name(path.stem + ".semantic.json").is_file()
    assert path.parent == tmp_path / "scenes"
    again = builtin.builtin_house(index)  # loaded from the cache
    assert again.content_hash() == first.content_hash()
    assert again.metadata["seed"] == builtin.BUILTIN_HOUSES[index][0]
    with pytest.raises(SceneError, match="out of range"):
        builtin.builtin_house(len(floors))
