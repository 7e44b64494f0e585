"""The -open built-in splits: their definitions, stamps apart from today's, human-style VLN and
ObjectNav targets by fine-grained name (written, read back, and read as before without names).

Generation runs on small scenes built in code (`make_sources`), not on the open houses.
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Sequence
from pathlib import Path

import pytest

from hsgm.datasets.formats import load_dataset, object_goals, read_json, save_dataset, write_json
from hsgm.datasets.generate import SceneSource
from hsgm.datasets.objectnav_gen import ObjectNavGenConfig, generate_objectnav
from hsgm.datasets.splits import (
    BUILTIN_SPLITS,
    GENERATOR_VERSION,
    STAMP,
    BuiltinSplit,
    builtin_split,
    ensure_split,
    split_group,
)
from hsgm.errors import DatasetError
from hsgm.scenes.builder import SceneBuilder
from hsgm.scenes.builtin import BUILTIN_OPEN_HOUSES
from hsgm.scenes.model import Scene
from hsgm.scenes.samples import WALL_H, _slab, _walls_around, l_corridor, two_room_house
from hsgm.sim.navmesh import NavMesh


def named_room() -> Scene:
    """A 6 x 4 m living room with two armchairs (west), two dining chairs (east) and a sofa."""
    b = SceneBuilder("named_room")
    b.add_floor(0.0, WALL_H)
    room = b.add_room("living room", 0, [[0.0, 0.0], [6.0, 0.0], [6.0, 4.0], [0.0, 4.0]])
    floor = b.new_instance("floor", room, "beige", "wood")
    wall = b.new_instance("wall", room, "white")
    _slab(b, floor, -0.1, -0.1, 6.1, 4.1, 0.0)
    _walls_around(b, wall, 0.0, 0.0, 6.0, 4.0)
    for x, y, name in ((0.8, 1.0, "armchair"), (0.8, 3.0, "armchair"), (5.2, 1.0, "dining chair"),
                       (5.2, 3.0, "dining chair")):  # fmt: skip
        iid = b.new_instance("chair", room, "black", name=name)
        b.add_box(iid, (x - 0.3, y - 0.3, 0.0), (x + 0.3, y + 0.3, 0.9))
    sofa = b.new_instance("sofa", room, "gray", name="sofa")
    b.add_box(sofa, (2.2, 3.1, 0.0), (3.8, 3.9, 0.8))
    return b.build()


@pytest.fixture(scope="module")
def named() -> SceneSource:
    scene = named_room()
    return SceneSource(scene, "synth/named/named_room.glb", NavMesh.from_scene(scene))


@pytest.fixture
def data(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    monkeypatch.setenv("HSGM_DATA", str(tmp_path))
    yield tmp_path


def test_the_open_splits_are_defined_as_the_issue_asks() -> None:
    val, train, on = (builtin_split(n) for n in ("synth-r2r-open/val_unseen", "synth-r2r-open/train",
                                                 "synth-objectnav-open/val"))  # fmt: skip
    assert val.houses == tuple(range(12)) and val.style == "human" and val.family == "open"
    assert len(val.houses) * val.episodes_per_house >= 240 and val.cross_floor >= 0.3
    assert sum(BUILTIN_OPEN_HOUSES[i][1] == 2 for i in val.houses) >= 6
    assert set(train.houses) == set(range(12, 20)) and not set(train.houses) & set(val.houses)
    assert train.seed != val.seed and train.style == "human"
    assert on.kind == "objectnav" and len(on.houses) * on.episodes_per_house >= 120 and 0 < on.by_name < 1
    assert split_group("open") == ["synth-r2r-open/val_unseen", "synth-r2r-open/train", "synth-objectnav-open/val"]
    assert split_group("all") == ["synth-r2r/val_unseen", "synth-rxr/val_unseen", "synth-objectnav/val"]
    assert split_group("every") == list(BUILTIN_SPLITS)
    with pytest.raises(DatasetError, match="unknown dataset"):
        split_group("synth-r2r-open/test")


def test_todays_splits_keep_their_definitions_and_stamps() -> None:
    from hsgm.scenes.builtin import GENERATOR_VERSION as HOUSES

    old = [BUILTIN_SPLITS[n] for n in split_group("all")]
    assert [(s.kind, s.houses, s.episodes_per_house, s.seed, s.style, s.by_name, s.cross_floor) for s in old] == [
        ("r2r", tuple(range(12)), 20, 11, "", 0.0, 0.3),
        ("rxr", tuple(range(12)), 10, 12, "", 0.0, 0.3),
        ("objectnav", tuple(range(12)), 10, 13, "", 0.0, 0.3),
    ]
    assert all(s.version == f"{GENERATOR_VERSION}+houses{HOUSES}" for s in old)
    assert builtin_split("synth-r2r-open/val_unseen").version.startswith("open")


def test_the_human_split_is_r2r_ce_in_human_style(data: Path) -> None:
    corridor = l_corridor()
    src = SceneSource(corridor, "synth/l_corridor/l_corridor.glb", NavMesh.from_scene(corridor))

    def sources(split: BuiltinSplit) -> Sequence[SceneSource]:
        assert split.name == "synth-r2r-open/val_unseen"
        return [src]

    path = ensure_split("synth-r2r-open/val_unseen", make_sources=sources)
    assert path == data / "datasets" / "synth-r2r-open" / "val_unseen" / "val_unseen.json.gz"
    ds = load_dataset(path)
    assert ds.kind == "r2r" and len(ds) == 20 and ds.vocab is not None and len(ds.gt) == 20
    stamp = json.loads((path.parent / STAMP).read_text())
    assert stamp["version"] == builtin_split("synth-r2r-open/val_unseen").version
    texts = [e.instruction.text for e in ds.episodes if e.instruction is not None]
    assert all(t[0].isupper() and t.endswith(".") for t in texts)
    assert any(" left" in t or " right" in t for t in texts)  # the corridor's corner
    assert not any("That is your goal" in t or "You have arrived" in t for t in texts)  # the r2r bank's


def test_objectnav_targets_by_name_round_trip(named: SceneSource, tmp_path: Path) -> None:
    cfg = ObjectNavGenConfig(episodes_per_scene=16, seed=3, categories=("chair", "sofa"), by_name_fraction=0.5,
                             min_geodesic_m=0.5)  # fmt: skip
    ds = generate_objectnav([named], cfg)
    by_name = [e for e in ds.episodes if "object_name" in e.extra]
    assert 0 < len(by_name) < len(ds)
    names = {str(g.object_id): g.extra["name"] for goals in ds.goals_by_category.values() for g in goals}
    chairs = [g.extra["name"] for g in ds.goals_by_category["named_room.glb_chair"]]
    assert sorted(chairs) == ["armchair", "armchair", "dining chair", "dining chair"]
    for e in by_name:
        assert e.object_category == "chair"  # the sofa goes by one name: a name would not narrow it
        assert e.goals and all(names[str(g.object_id)] == e.extra["object_name"] for g in e.goals)
    path = save_dataset(ds, tmp_path / "val" / "val.json.gz")
    back = load_dataset(path)
    for a, b in zip(ds.episodes, back.episodes, strict=True):
        assert a.extra.get("object_name") == b.extra.get("object_name")
        assert {g.object_id for g in a.goals} == {g.object_id for g in b.goals}
        assert len(object_goals(back, b)) == len(b.goals)
    raw = read_json(path)
    named_rec = next(r for r in raw["episodes"] if "object_name" in r)
    assert named_rec["object_category"] in ("chair", "sofa")  # the category a category-only reader sees


def test_a_file_without_names_reads_as_before_and_a_bad_name_is_refused(named: SceneSource, tmp_path: Path) -> None:
    cfg = ObjectNavGenConfig(episodes_per_scene=6, seed=1, categories=("chair",), min_geodesic_m=0.5)
    ds = generate_objectnav([named], cfg)
    assert not any("object_name" in e.extra for e in ds.episodes)
    path = save_dataset(ds, tmp_path / "a" / "a.json.gz")
    back = load_dataset(path)
    assert all(len(e.goals) == 4 for e in back.episodes)  # every chair, whatever its name
    raw = read_json(path)
    raw["episodes"][0]["object_name"] = "throne"
    write_json(raw, tmp_path / "b" / "b.json.gz")
    with pytest.raises(DatasetError, match="object_name"):
        load_dataset(tmp_path / "b" / "b.json.gz")


def test_an_unnamed_scene_has_no_names_to_target() -> None:
    scene = two_room_house()
    src = SceneSource(scene, "synth/two_room/two_room.glb", NavMesh.from_scene(scene))
    ds = generate_objectnav([src], ObjectNavGenConfig(episodes_per_scene=5, seed=2, by_name_fraction=0.5))
    assert len(ds) == 5 and not any("object_name" in e.extra for e in ds.episodes)
    assert not any("name" in g.extra for goals in ds.goals_by_category.values() for g in goals)


def test_cli_generates_the_human_style(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from hsgm.cli.dataset import app
    from hsgm.scenes.io import save_scene

    glb = tmp_path / "scenes" / "synth" / "l_corridor.glb"
    save_scene(l_corridor(), glb)
    out = tmp_path / "out" / "val" / "val.json.gz"
    args = ["generate", "--kind", "r2r", "--instruction-style", "human", "--scene", str(glb),
            "--scenes-dir", str(tmp_path / "scenes"), "--episodes-per-scene", "3", "--out", str(out)]  # fmt: skip
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 0, res.output
    ds = load_dataset(out)
    assert ds.kind == "r2r" and len(ds) == 3 and ds.episodes[0].scene_id == "synth/l_corridor.glb"
    bad = CliRunner().invoke(app, ["generate", "--kind", "rxr", "--instruction-style", "human", "--out", str(out)])
    assert isinstance(bad.exception, DatasetError) and "instruction-style" in str(bad.exception)
