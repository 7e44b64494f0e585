"""Reading and writing R2R-CE, RxR-CE, ObjectNav and `_gt` files."""

from __future__ import annotations

import gzip
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from hsgm.datasets.dataset import Dataset, GroundTruth
from hsgm.datasets.formats import (
    check_file,
    dataset_to_json,
    gt_path_for,
    load_dataset,
    load_gt,
    object_goals,
    read_json,
    rxr_file,
    save_dataset,
    write_gt,
)
from hsgm.datasets.validate import Where, resolve_scene_path
from hsgm.errors import DatasetError
from hsgm.geometry.frames import habitat_to_internal
from hsgm.types import Episode, Goal, Instruction

R2R = "r2r/val_unseen/val_unseen.json.gz"
R2R_GT = "r2r/val_unseen/val_unseen_gt.json.gz"
R2R_TEST = "r2r/test/test.json.gz"
RXR = "rxr/val_unseen/val_unseen_guide.json.gz"
OBJNAV = "objectnav/val/val.json.gz"
EPISODE_FILES = [R2R, R2R_TEST, RXR, OBJNAV]


@pytest.mark.parametrize("name", EPISODE_FILES)
def test_fixture_files_round_trip_to_identical_json(vlnce_dir: Path, name: str, tmp_path: Path) -> None:
    src = vlnce_dir / name
    ds = load_dataset(src)
    out = save_dataset(ds, tmp_path / Path(name).name)
    assert read_json(out) == read_json(src)
    # the _gt file beside it is written back identically too (none for the test split or ObjectNav)
    assert gt_path_for(out).is_file() == gt_path_for(src).is_file()
    if gt_path_for(src).is_file():
        assert read_json(gt_path_for(out)) == read_json(gt_path_for(src))
    again = load_dataset(out)
    assert [e.episode_id for e in again.episodes] == [e.episode_id for e in ds.episodes]


def test_r2r_fields_are_converted_to_the_internal_frame(vlnce_dir: Path) -> None:
    ds = load_dataset(vlnce_dir / R2R)
    assert ds.kind == "r2r" and len(ds) == 2 and ds.scene_ids == ("mp3d/FixtureFlat/FixtureFlat.glb",)
    ep = ds.episode("3")
    np.testing.assert_allclose(ep.start_position, [1.0, 2.0, 0.25])  # habitat (x, y, z) -> (x, -z, y)
    # quaternion (-0, 1, 0, 0) turns habitat's -z forward by 180 deg to +z: internal -y
    assert ep.start_yaw == pytest.approx(-np.pi / 2)
    assert ds.episode("4").start_yaw == pytest.approx(np.pi / 2)  # identity: habitat -z, internal +y
    assert ep.goals[0].radius == 3.0
    np.testing.assert_allclose(ep.goals[0].position, [-3.0, -2.0, 0.25])
    assert ep.reference_path is not None and ep.reference_path.shape == (4, 3)
    np.testing.assert_allclose(ep.reference_path[1], [1.0, -1.0, 0.25])
    assert ep.geodesic_distance == pytest.approx(8.0)
    assert ep.trajectory_id == 17
    assert ep.instruction is not None and ep.instruction.tokens[:3] == (20, 6, 17)
    assert ds.vocab is not None and ds.vocab["num_vocab"] == len(ds.vocab["word_list"]) == 22
    assert [ds.vocab["word_list"][t] for t in ep.instruction.tokens[:3]] == ["walk", "down", "the"]
    # the _gt file beside it is attached
    gt = ds.gt["3"]
    assert gt.actions[-1] == 0 and gt.forward_steps == 5 == gt.actions.count(1)
    assert ep.gt_locations is not None and ep.gt_locations.shape == (6, 3)
    np.testing.assert_allclose(ep.gt_locations[0], ep.start_position)
    # four steps along -y, a right turn (6 x 15 deg), one step along -x
    np.testing.assert_allclose(ep.gt_locations[-1], [0.75, 1.0, 0.25])


def test_test_split_without_goals_loads(vlnce_dir: Path) -> None:
    ds = load_dataset(vlnce_dir / R2R_TEST)
    (ep,) = ds.episodes
    assert ep.goals == () and ep.reference_path is None and ep.geodesic_distance is None and ep.gt_locations is None
    assert ds.gt == {}
    assert ep.instruction is not None and ep.instruction.text.startswith("Leave the bedroom")


def test_rxr_keeps_language_role_and_timed_words(vlnce_dir: Path) -> None:
    assert rxr_file(vlnce_dir / "rxr" / "val_unseen", "guide") == vlnce_dir / RXR
    ds = load_dataset(vlnce_dir / RXR)
    assert ds.kind == "rxr" and ds.vocab is None and len(ds) == 2
    inst = ds.episodes[0].instruction
    assert inst is not None and inst.language == "en-US" and inst.instruction_id == "250"
    assert inst.tokens[:2] == ("Turn", "around") and inst.tokens[-1] == "."
    timed = ds.episodes[0].extra["instruction"]["timed_instruction"]
    assert [w["word"] for w in timed] == inst.text.split()
    assert timed[0] == {"word": "Turn", "start_time": 0.4, "end_time": 0.7}
    assert ds.episodes[0].extra["instruction"]["annotator_id"] == "31"
    # the role's _gt file (val_unseen_guide_gt) is attached
    assert ds.gt["250"].forward_steps == 2 and ds.gt["250"].actions.count(2) == 12
    english = ds.filter(("en-US",))
    assert [e.episode_id for e in english.episodes] == ["250"] and set(english.gt) == {"250"}
    indic = ds.filter(("hi-IN", "te-IN"))
    assert [e.episode_id for e in indic.episodes] == ["251"] and set(indic.gt) == {"251"}
    assert len(ds.filter(("te-IN",))) == 0
    with pytest.raises(DatasetError, match="role"):
        rxr_file(vlnce_dir, "narrator")


def test_objectnav_goals_come_from_goals_by_category(vlnce_dir: Path) -> None:
    ds = load_dataset(vlnce_dir / OBJNAV)
    bed_ep, chair_ep = ds.episodes
    assert ds.kind == "objectnav" and bed_ep.object_category == "bed" and chair_ep.object_category == "chair"
    (bed,) = ds.goals_by_category["FixtureHome.basis.glb_bed"]
    assert bed.object_id == 7 and [v.iou for v in bed.view_points] == pytest.approx([0.55, 0.3])
    np.testing.assert_allclose(bed.view_points[0].position, habitat_to_internal([-3.0, 0.1, 5.5]))
    np.testing.assert_allclose(bed.position, [-4.0, -6.5, 0.55])
    assert bed.extra["object_name"] == "bed_7" and bed.extra["room_id"] is None
    # each view point faces its object: yaw is the direction from the view point to the goal
    for goal in (bed, *ds.goals_by_category["FixtureHome.basis.glb_chair"]):
        for vp in goal.view_points:
            dx, dy = goal.position[:2] - vp.position[:2]
            assert abs(np.angle(np.exp(1j * (np.arctan2(dy, dx) - vp.yaw)))) < 1e-5
    assert bed_ep.goals[0].object_id == "7" and bed_ep.goals[0].view_points is not None
    assert bed_ep.goals[0].view_points.shape == (2, 3)
    assert [g.object_id for g in chair_ep.goals] == ["12", "13"]
    assert [g.object_id for g in object_goals(ds, chair_ep)] == [12, 13]
    assert bed_ep.extra["info"]["closest_goal_object_id"] == 7 and bed_ep.geodesic_distance == pytest.approx(6.2)
    assert ds.extra["category_to_task_category_id"] == {"chair": 0, "bed": 1, "toilet": 3}


def _field_paths(value: object, prefix: str = "", wildcard_keys: bool = False) -> set[str]:
    """Every field path in a JSON value (`episodes[].instruction.instruction_text`); `*` for data keys."""
    paths: set[str] = set()
    if isinstance(value, dict):
        for key, item in value.items():
            name = "*" if wildcard_keys else key
            path = f"{prefix}.{name}" if prefix else name
            paths.add(path)
            paths |= _field_paths(item, path, wildcard_keys=key == "goals_by_category")
    elif isinstance(value, list):
        for item in value:
            paths |= _field_paths(item, prefix + "[]")
    return paths


@pytest.mark.shared_examples
@pytest.mark.parametrize("name", [*EPISODE_FILES, R2R_GT])
def test_shared_example_files_load_round_trip_and_match_the_fixtures_schema(
    shared_examples_dir: Path, vlnce_dir: Path, name: str, tmp_path: Path
) -> None:
    """Optional: the reference files in ../shared/examples (absent in a user's clone)."""
    src = shared_examples_dir / name
    if name == R2R_GT:  # keyed by episode id: the keys are data, not fields
        assert read_json(write_gt(load_gt(src), tmp_path / src.name)) == read_json(src)
    else:
        out = save_dataset(load_dataset(src), tmp_path / src.name, with_gt=False)
        assert read_json(out) == read_json(src)
    # our fixtures carry every field the reference file has (values differ, the schema does not)
    by_id = name == R2R_GT
    missing = _field_paths(read_json(src), wildcard_keys=by_id) - _field_paths(
        read_json(vlnce_dir / name), wildcard_keys=by_id
    )
    assert not missing, f"tests/datasets/fixtures/{name[:-3]} lacks fields {sorted(missing)}"


def test_unknown_fields_are_kept(tmp_path: Path, vlnce_dir: Path) -> None:
    data = read_json(vlnce_dir / R2R)
    data["episodes"][0]["my_field"] = {"a": 1}
    data["episodes"][0]["instruction"]["my_note"] = "x"
    data["my_top"] = [1, 2]
    src = tmp_path / "val.json"
    src.write_text(json.dumps(data))
    ds = load_dataset(src)
    out = dataset_to_json(ds)
    assert out["episodes"][0]["my_field"] == {"a": 1}
    assert out["episodes"][0]["instruction"]["my_note"] == "x"
    assert out["my_top"] == [1, 2]


def test_new_episode_writes_int_id_and_a_valid_quaternion(tmp_path: Path) -> None:
    yaw = 0.3
    ep = Episode(
        episode_id="12",
        scene_id="synth/h/h.glb",
        start_position=np.array([1.0, 2.0, 0.0]),
        start_yaw=yaw,
        instruction=Instruction("walk ahead", (2, 3)),
        goals=(Goal(np.array([4.0, 2.0, 0.0]), 3.0),),
        reference_path=np.array([[1.0, 2.0, 0.0], [4.0, 2.0, 0.0]]),
        geodesic_distance=3.0,
        trajectory_id=5,
    )
    gt = {"12": GroundTruth((1, 1, 0), 2, np.array([[1.0, 2, 0], [1.25, 2, 0], [1.5, 2, 0]]))}
    path = save_dataset(Dataset("r2r", (ep,), vocab={"word_list": ["<PAD>", "<UNK>"]}, gt=gt), tmp_path / "s.json.gz")
    raw = json.loads(gzip.decompress(path.read_bytes()))
    rec = raw["episodes"][0]
    assert rec["episode_id"] == 12 and rec["trajectory_id"] == 5
    q = np.array(rec["start_rotation"])
    assert np.linalg.norm(q) == pytest.approx(1.0)
    back = load_dataset(path)
    assert back.episodes[0].start_yaw == pytest.approx(yaw)
    np.testing.assert_allclose(back.episodes[0].start_position, ep.start_position)
    assert gt_path_for(path).name == "s_gt.json.gz"
    loaded_gt = load_gt(gt_path_for(path))
    assert loaded_gt["12"].actions == (1, 1, 0)
    np.testing.assert_allclose(loaded_gt["12"].locations, gt["12"].locations)


def _broken(tmp_path: Path, vlnce_dir: Path, edit: Callable[[dict[str, Any]], object]) -> Path:
    data = read_json(vlnce_dir / R2R)
    edit(data["episodes"][1])
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    return path


@pytest.mark.parametrize(
    ("edit", "field", "problem"),
    [
        (lambda e: e.pop("scene_id"), "scene_id", "missing"),
        (lambda e: e.update(start_position=[1.0, "a", 2.0]), "start_position[1]", "number"),
        (lambda e: e.update(start_position=[1.0, float("nan"), 2.0]), "start_position[1]", "finite"),
        (lambda e: e["info"].update(geodesic_distance=float("inf")), "info.geodesic_distance", "finite"),
        (lambda e: e.update(trajectory_id="x"), "trajectory_id", "integer"),
        (lambda e: e["instruction"].pop("instruction_text"), "instruction.instruction_text", "missing"),
        (lambda e: e["goals"][0].update(radius=None), "goals[0].radius", "number"),
        (lambda e: e.update(reference_path=[[0, 0]]), "reference_path[0]", "3 numbers"),
    ],
)
def test_validation_error_names_file_episode_and_field(
    tmp_path: Path,
    vlnce_dir: Path,
    edit: Callable[[dict[str, Any]], object],
    field: str,
    problem: str,
) -> None:
    path = _broken(tmp_path, vlnce_dir, edit)
    with pytest.raises(DatasetError) as info:
        load_dataset(path)
    msg = str(info.value)
    assert str(path) in msg and "episode 4" in msg and f"'{field}'" in msg and problem in msg
    ds, errors = check_file(path)
    assert ds is None and len(errors) == 1 and f"'{field}'" in errors[0]


@pytest.mark.parametrize("scene_id", ["../outside.glb", "mp3d/../../x.glb", "/etc/passwd"])
def test_scene_id_escaping_the_scenes_dir_is_refused(tmp_path: Path, vlnce_dir: Path, scene_id: str) -> None:
    path = _broken(tmp_path, vlnce_dir, lambda e: e.update(scene_id=scene_id))
    with pytest.raises(DatasetError, match="scene_id"):
        load_dataset(path)
    with pytest.raises(DatasetError, match=r"outside|absolute"):
        resolve_scene_path(scene_id, tmp_path / "scenes")


def test_scene_id_resolves_inside_and_symlink_escape_is_refused(tmp_path: Path) -> None:
    scenes = tmp_path / "scenes"
    (scenes / "a").mkdir(parents=True)
    assert resolve_scene_path("a/b.glb", scenes) == (scenes / "a" / "b.glb").resolve()
    (tmp_path / "elsewhere").mkdir()
    (scenes / "link").symlink_to(tmp_path / "elsewhere")
    with pytest.raises(DatasetError, match="outside"):
        resolve_scene_path("link/x.glb", scenes, Where("f.json", "3"))


def test_duplicate_ids_and_bad_json_are_refused(tmp_path: Path, vlnce_dir: Path) -> None:
    path = _broken(tmp_path, vlnce_dir, lambda e: e.update(episode_id=3))
    with pytest.raises(DatasetError, match="twice"):
        load_dataset(path)
    bad = tmp_path / "x.json"
    bad.write_text("{not json")
    with pytest.raises(DatasetError, match="JSON"):
        load_dataset(bad)
    with pytest.raises(DatasetError, match="not found"):
        load_dataset(tmp_path / "missing.json.gz")


def test_check_file_collects_several_errors(tmp_path: Path, vlnce_dir: Path) -> None:
    data = read_json(vlnce_dir / R2R)
    data["episodes"][0].pop("start_rotation")
    data["episodes"][1]["scene_id"] = 3
    path = tmp_path / "two_bad.json"
    path.write_text(json.dumps(data))
    ds, errors = check_file(path)
    assert ds is None and len(errors) == 2
    assert "episode 3" in errors[0] and "start_rotation" in errors[0]
    assert "episode 4" in errors[1] and "scene_id" in errors[1]
