"""Built-in named splits (cached, VLN-CE layout), name-or-path resolution and the CLI."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from hsgm.cli.dataset import app, parse_indices
from hsgm.datasets.formats import load_dataset, read_json
from hsgm.datasets.generate import SceneSource
from hsgm.datasets.splits import (
    BUILTIN_SPLITS,
    STAMP,
    BuiltinSplit,
    ensure_split,
    resolve_dataset,
    scene_path,
    scene_source,
)
from hsgm.errors import DatasetError
from hsgm.scenes.io import load_scene
from hsgm.scenes.samples import l_corridor, staircase, two_room_house

runner = CliRunner()
R2R = "r2r/val_unseen/val_unseen.json.gz"  # in the vlnce_dir fixture (tests/datasets/conftest.py)


@pytest.fixture()
def data(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setenv("HSGM_DATA", str(tmp_path / "data"))
    return tmp_path / "data"


def _stairs(split: BuiltinSplit) -> list[SceneSource]:
    return [scene_source(staircase(), "synth/staircase/staircase.glb")]


def _house(split: BuiltinSplit) -> list[SceneSource]:
    return [scene_source(two_room_house(), "synth/two_room/two_room.glb")]


def test_split_is_generated_once_in_the_vlnce_layout(data: Path) -> None:
    path = ensure_split("synth-r2r/val_unseen", make_sources=_stairs)
    assert path == data / "datasets" / "synth-r2r" / "val_unseen" / "val_unseen.json.gz"
    assert (path.parent / "val_unseen_gt.json.gz").is_file() and (path.parent / STAMP).is_file()
    ds = load_dataset(path)
    assert len(ds) > 0 and ds.kind == "r2r" and ds.gt
    # the scene file is written under the scenes dir, and scene_id resolves to it
    glb = scene_path(ds.episodes[0].scene_id)
    assert glb == (data / "scenes" / "synth" / "staircase" / "staircase.glb").resolve()
    assert load_scene(glb).content_hash() == staircase().content_hash()
    stamp_time = (path.parent / STAMP).stat().st_mtime_ns

    def boom(split: BuiltinSplit) -> list[SceneSource]:
        raise AssertionError("cached split must not be regenerated")

    assert ensure_split("synth-r2r/val_unseen", make_sources=boom) == path
    assert (path.parent / STAMP).stat().st_mtime_ns == stamp_time
    assert resolve_dataset("synth-r2r/val_unseen") == path


def test_rxr_and_objectnav_file_names(data: Path) -> None:
    rxr = ensure_split("synth-rxr/val_unseen", make_sources=_stairs)
    assert rxr.name == "val_unseen_guide.json.gz" and load_dataset(rxr).kind == "rxr"
    on = ensure_split("synth-objectnav/val", make_sources=_house)
    assert on == data / "datasets" / "synth-objectnav" / "val" / "val.json.gz"
    raw = read_json(on)
    assert raw["goals_by_category"] and all(e["goals"] == [] for e in raw["episodes"])


def test_names_and_paths_resolve_and_unknown_ones_are_refused(data: Path, vlnce_dir: Path) -> None:
    f = vlnce_dir / R2R
    assert resolve_dataset(str(f)) == f
    with pytest.raises(DatasetError, match="built-in split"):
        resolve_dataset("synth-r2r/nope")
    assert {"synth-r2r/val_unseen", "synth-rxr/val_unseen", "synth-objectnav/val"} <= set(BUILTIN_SPLITS)
    with pytest.raises(DatasetError, match="outside"):
        scene_path("../../etc/passwd")


def test_cli_validate_ok_and_error(vlnce_dir: Path, tmp_path: Path) -> None:
    ok = runner.invoke(app, ["validate", str(vlnce_dir / R2R)])
    assert ok.exit_code == 0 and ok.stdout.strip() == "2 episodes, 1 scenes"
    data = read_json(vlnce_dir / R2R)
    data["episodes"][1]["start_rotation"] = [0, 0, "x", 1]
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(data))
    res = runner.invoke(app, ["validate", str(bad)])
    assert res.exit_code == 2
    assert str(bad) in res.stderr and "episode 4" in res.stderr and "start_rotation[2]" in res.stderr


def test_cli_stats_json(vlnce_dir: Path) -> None:
    res = runner.invoke(app, ["stats", str(vlnce_dir / R2R), "--json"])
    assert res.exit_code == 0
    stats = json.loads(res.stdout)
    assert stats["episodes"] == 2 and stats["scenes"] == 1
    assert stats["geodesic_mean"] == pytest.approx((8.0 + 4.0) / 2) and stats["geodesic_median"] == pytest.approx(6.0)
    assert stats["geodesic_min"] == pytest.approx(4.0) and stats["geodesic_max"] == pytest.approx(8.0)
    assert stats["reference_points_mean"] == pytest.approx(3.0)  # 4 and 2 points
    assert stats["multi_floor_fraction"] == 0.0
    assert stats["instruction_words_mean"] == pytest.approx((19 + 4) / 2)  # words split at spaces


def test_cli_generate_on_a_scene_file(tmp_path: Path, data: Path) -> None:
    from hsgm.scenes.io import save_scene

    glb = save_scene(l_corridor(leg=9.0), tmp_path / "scenes" / "synth" / "st" / "st.glb")
    out = tmp_path / "out" / "val_unseen" / "val_unseen.json.gz"
    res = runner.invoke(
        app,
        [
            "generate",
            "--kind",
            "r2r",
            "--scene",
            str(glb),
            "--scenes-dir",
            str(tmp_path / "scenes"),
            "--episodes-per-scene",
            "4",
            "--out",
            str(out),
        ],
    )
    assert res.exit_code == 0, res.output
    ds = load_dataset(out)
    assert len(ds) == 4 and ds.scene_ids == ("synth/st/st.glb",) and len(ds.gt) == 4


def test_parse_indices() -> None:
    assert parse_indices("0,3,5-7") == [0, 3, 5, 6, 7]
    with pytest.raises(DatasetError):
        parse_indices("a-b")
