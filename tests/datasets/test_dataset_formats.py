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
    read_json,
    rxr_file,
    save_dataset,
)
from hsgm.datasets.validate import Where, resolve_scene_path
from hsgm.errors import DatasetError
from hsgm.geometry.frames import habitat_to_internal
from hsgm.types import Episode, Goal, Instruction

R2R = "r2r/val_unseen/val_unseen.json.gz"
R2R_TEST = "r2r/test/test.json.gz"
RXR = "rxr/val_unseen/val_unseen_guide.json.gz"
OBJNAV = "objectnav/val/val.json.gz"


@pytest.mark.parametrize("name", [R2R, R2R_TEST, RXR, OBJNAV])
def test_example_files_round_trip_to_identical_json(examples_dir: Path, name: str, tmp_path: Path) -> None:
    src = examples_dir / name
    ds = load_dataset(src)
    out = save_dataset(ds, tmp_path / Path(name).name)
    assert read_json(out) == read_json(src)
    again = load_dataset(out)
    assert [e.episode_id for e in again.episodes] == [e.episode_id for e in ds.episodes]


def test_r2r_fields_are_converted_to_the_internal_frame(examples_dir: Path) -> None:
    ds = load_dataset(examples_dir / R2R)
    assert ds.kind == "r2r" and len(ds) == 2 and ds.scene_ids == ("mp3d/EXAMPLE00/EXAMPLE00.glb",)
    ep = ds.episode("7")
    np.testing.assert_allclose(ep.start_position, [2.5, 1.0, 0.12])  # habitat (x, y, z) -> (x, -z, y)
    # quaternion (0, sin 45, 0, cos 45) turns habitat 90 deg left of -z: facing -x
    assert abs(abs(ep.start_yaw) - np.pi) < 1e-9
    assert ep.goals[0].radius == 3.0
    np.testing.assert_allclose(ep.goals[0].position, [-2.75, 4.5, 0.12])
    assert ep.reference_path is not None and ep.reference_path.shape == (4, 3)
    assert ep.geodesic_distance == pytest.approx(6.42)
    assert ep.trajectory_id == 41
    assert ep.instruction is not None and ep.instruction.tokens[:3] == (12, 30, 5)
    assert ds.vocab is not None and ds.vocab["num_vocab"] == 3
    # the _gt file beside it is attached
    assert ds.gt["7"].actions[-1] == 0 and ds.gt["7"].forward_steps == 5
    assert ep.gt_locations is not None and ep.gt_locations.shape == (6, 3)
    np.testing.assert_allclose(ep.gt_locations[0], ep.start_position)


def test_test_split_without_goals_loads(examples_dir: Path) -> None:
    ds = load_dataset(examples_dir / R2R_TEST)
    ep = ds.episodes[0]
    assert ep.goals == () and ep.reference_path is None and ep.geodesic_distance is None
    assert ep.instruction is not None and ep.instruction.text.startswith("Leave the room")


def test_rxr_keeps_language_role_and_timed_words(examples_dir: Path) -> None:
    assert rxr_file(examples_dir / "rxr" / "val_unseen", "guide") == examples_dir / RXR
    ds = load_dataset(examples_dir / RXR)
    assert ds.kind == "rxr" and ds.vocab is None
    inst = ds.episodes[0].instruction
    assert inst is not None and inst.language == "en-US" and inst.instruction_id == "100"
    assert inst.tokens[:2] == ("You", "are")
    assert ds.episodes[0].extra["instruction"]["timed_instruction"][0]["word"] == "You"
    assert len(ds.filter(("en-US",))) == 1 and len(ds.filter(("hi-IN", "te-IN"))) == 0
    with pytest.raises(DatasetError, match="role"):
        rxr_file(examples_dir, "narrator")


def test_objectnav_goals_come_from_goals_by_category(examples_dir: Path) -> None:
    ds = load_dataset(examples_dir / OBJNAV)
    ep = ds.episodes[0]
    assert ds.kind == "objectnav" and ep.object_category == "chair"
    (goal,) = ds.goals_by_category["EXAMPLE.basis.glb_chair"]
    assert goal.object_id == 42 and goal.view_points[0].iou == pytest.approx(0.4)
    np.testing.assert_allclose(goal.view_points[0].position, habitat_to_internal([3.2, 0.05, 1.1]))
    assert ep.goals[0].object_id == "42" and ep.goals[0].view_points is not None
    assert ep.extra["info"]["closest_goal_object_id"] == 42
    assert "category_to_task_category_id" in ds.extra


def test_unknown_fields_are_kept(tmp_path: Path, examples_dir: Path) -> None:
    data = read_json(examples_dir / R2R)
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


def _broken(tmp_path: Path, examples_dir: Path, edit: Callable[[dict[str, Any]], object]) -> Path:
    data = read_json(examples_dir / R2R)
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
    examples_dir: Path,
    edit: Callable[[dict[str, Any]], object],
    field: str,
    problem: str,
) -> None:
    path = _broken(tmp_path, examples_dir, edit)
    with pytest.raises(DatasetError) as info:
        load_dataset(path)
    msg = str(info.value)
    assert str(path) in msg and "episode 8" in msg and f"'{field}'" in msg and problem in msg
    ds, errors = check_file(path)
    assert ds is None and len(errors) == 1 and f"'{field}'" in errors[0]


@pytest.mark.parametrize("scene_id", ["../outside.glb", "mp3d/../../x.glb", "/etc/passwd"])
def test_scene_id_escaping_the_scenes_dir_is_refused(tmp_path: Path, examples_dir: Path, scene_id: str) -> None:
    path = _broken(tmp_path, examples_dir, lambda e: e.update(scene_id=scene_id))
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


def test_duplicate_ids_and_bad_json_are_refused(tmp_path: Path, examples_dir: Path) -> None:
    path = _broken(tmp_path, examples_dir, lambda e: e.update(episode_id=7))
    with pytest.raises(DatasetError, match="twice"):
        load_dataset(path)
    bad = tmp_path / "x.json"
    bad.write_text("{not json")
    with pytest.raises(DatasetError, match="JSON"):
        load_dataset(bad)
    with pytest.raises(DatasetError, match="not found"):
        load_dataset(tmp_path / "missing.json.gz")


def test_check_file_collects_several_errors(tmp_path: Path, examples_dir: Path) -> None:
    data = read_json(examples_dir / R2R)
    data["episodes"][0].pop("start_rotation")
    data["episodes"][1]["scene_id"] = 3
    path = tmp_path / "two_bad.json"
    path.write_text(json.dumps(data))
    ds, errors = check_file(path)
    assert ds is None and len(errors) == 2
    assert "episode 7" in errors[0] and "start_rotation" in errors[0]
    assert "episode 8" in errors[1] and "scene_id" in errors[1]
