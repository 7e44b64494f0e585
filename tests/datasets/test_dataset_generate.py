"""Episode generation on sample scenes: ranges, formats, ground truth, determinism."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from hsgm.datasets.formats import dataset_to_json, load_dataset, save_dataset
from hsgm.datasets.generate import SceneSource, VlnGenConfig, generate_vln, reference_points
from hsgm.datasets.gt import GtFollowerConfig, follow
from hsgm.datasets.instructions import word_count
from hsgm.datasets.objectnav_gen import ObjectNavGenConfig, generate_objectnav
from hsgm.datasets.stats import dataset_stats
from hsgm.eval.metrics import episode_metrics, objectnav_metrics
from hsgm.geometry.frames import habitat_quaternion_to_yaw
from hsgm.scenes.samples import l_corridor, staircase, two_room_house
from hsgm.sim.env import EnvConfig
from hsgm.sim.navmesh import NavMesh
from hsgm.types import Pose, VlnceAction

SMALL: dict[str, Any] = {"min_geodesic_m": 3.0, "target_mean_m": 6.0, "max_geodesic_m": 12.0}


@pytest.fixture(scope="module")
def stairs_source() -> SceneSource:
    scene = staircase()
    return SceneSource(scene, "synth/staircase/staircase.glb", NavMesh.from_scene(scene))


@pytest.fixture(scope="module")
def house_source() -> SceneSource:
    scene = two_room_house()
    return SceneSource(scene, "synth/two_room/two_room.glb", NavMesh.from_scene(scene))


def test_follower_turns_then_walks_down_a_corridor() -> None:
    nm = NavMesh.from_scene(l_corridor())
    start, goal = np.array([0.6, 0.6, 0.0]), np.array([5.4, 5.0, 0.0])
    gt = follow(nm, Pose(nm.snap_point(start), np.pi), nm.snap_point(goal))
    assert gt is not None and gt.actions[-1] == VlnceAction.STOP
    assert gt.actions[:12] == (2,) * 12 or gt.actions[:12] == (3,) * 12  # 180 deg in 15 deg turns
    assert gt.forward_steps == gt.actions.count(1) == len(gt.locations) - 1
    steps = np.linalg.norm(np.diff(gt.locations, axis=0), axis=1)
    assert np.all(steps <= 0.25 + 1e-3) and np.median(steps) == pytest.approx(0.25, abs=1e-3)
    assert nm.geodesic_distance(gt.locations[-1], goal) < 0.25
    assert len(gt.actions) < 80  # about 9.2 m / 0.25 m forward + a few turns


def test_follower_gives_up_on_an_unreachable_goal() -> None:
    nm = NavMesh.from_scene(l_corridor())
    gt = follow(
        nm, Pose(nm.snap_point([0.6, 0.6, 0.0]), 0.0), np.array([50.0, 50.0, 0.0]), GtFollowerConfig(EnvConfig(max_steps=50))
    )
    assert gt is None


@pytest.mark.parametrize("style", ["r2r", "rxr"])
def test_generated_vln_episodes_meet_the_spec(stairs_source: SceneSource, style: str) -> None:
    cfg = VlnGenConfig(style=style, episodes_per_scene=10, seed=3, **SMALL)
    ds = generate_vln([stairs_source], cfg)
    assert len(ds) == 10 and ds.kind == style
    lo, hi = (15, 60) if style == "r2r" else (60, 150)
    nm = stairs_source.navmesh
    for ep in ds.episodes:
        assert ep.geodesic_distance is not None and 3.0 <= ep.geodesic_distance <= 12.0
        assert ep.reference_path is not None and 4 <= len(ep.reference_path) <= 7
        np.testing.assert_allclose(ep.reference_path[0], ep.start_position)
        np.testing.assert_allclose(ep.reference_path[-1], ep.goals[0].position)
        assert ep.goals[0].radius == 3.0
        assert ep.instruction is not None and lo <= word_count(ep.instruction.text) <= hi
        # the ground-truth locations score success 1 and nDTW 1
        gt = ds.gt[ep.episode_id]
        m = episode_metrics(
            gt.locations,
            ep.goals[0].position,
            nm.geodesic_distance,
            stopped=True,
            reference=gt.locations,
            steps=len(gt.actions),
        )
        assert m["success"] == 1.0 and m["ndtw"] == 1.0 and m["sdtw"] == 1.0
        assert m["spl"] > 0.8
        np.testing.assert_allclose(gt.locations[0], ep.start_position)
    assert dataset_stats(ds)["multi_floor_fraction"] >= 0.2
    if style == "rxr":
        inst = ds.episodes[0].instruction
        assert inst is not None and inst.language == "en-US" and inst.instruction_id is not None
        assert all(isinstance(t, str) for t in inst.tokens)
    else:
        assert ds.vocab is not None
        words = ds.vocab["word_list"]
        inst = ds.episodes[0].instruction
        assert inst is not None
        assert " ".join(words[t] for t in inst.tokens).replace(" .", ".").replace(" ,", ",") == (inst.text.lower())


def test_generated_files_round_trip_and_are_deterministic(stairs_source: SceneSource, tmp_path: Path) -> None:
    cfg = VlnGenConfig(episodes_per_scene=6, seed=5, **SMALL)
    a = generate_vln([stairs_source], cfg)
    b = generate_vln([stairs_source], cfg)
    assert json.dumps(dataset_to_json(a)) == json.dumps(dataset_to_json(b))
    path = save_dataset(a, tmp_path / "val_unseen" / "val_unseen.json.gz")
    assert (tmp_path / "val_unseen" / "val_unseen_gt.json.gz").is_file()
    back = load_dataset(path)
    assert dataset_to_json(back) == json.loads(json.dumps(dataset_to_json(a)))
    for ep, orig in zip(back.episodes, a.episodes, strict=True):
        rec_yaw = habitat_quaternion_to_yaw(ep.extra["start_rotation"])
        assert rec_yaw == pytest.approx(orig.start_yaw, abs=1e-9)
        assert ep.gt_locations is not None and len(ep.gt_locations) == len(a.gt[ep.episode_id].locations)
    other = generate_vln([stairs_source], VlnGenConfig(episodes_per_scene=6, seed=6, **SMALL))
    assert json.dumps(dataset_to_json(other)) != json.dumps(dataset_to_json(a))


def test_reference_points_keep_decision_points() -> None:
    path = np.array(
        [[0, 0, 0], [5, 0, 0], [5, 5, 0], [6, 5, 0], [6, 6, 0], [9, 6, 0], [9, 9, 0], [12, 9, 0], [12, 12, 0]],
        dtype=float,
    )
    ref = reference_points(path, 4, 7)
    assert len(ref) == 7 and np.all(ref[0] == path[0]) and np.all(ref[-1] == path[-1])
    straight = reference_points(np.array([[0, 0, 0], [10, 0, 0]], dtype=float), 4, 7)
    assert len(straight) == 4 and np.allclose(straight[:, 0], [0, 2.5, 5, 10])


def test_objectnav_goals_have_visible_navigable_view_points(house_source: SceneSource, tmp_path: Path) -> None:
    ds = generate_objectnav([house_source], ObjectNavGenConfig(episodes_per_scene=8, seed=1))
    assert len(ds) == 8 and ds.kind == "objectnav"
    scene, nm = house_source.scene, house_source.navmesh
    bounds = scene.instance_bounds()
    present = {i.category for i in scene.instances.values()}
    assert set(k.split("_", 2)[-1] for k in ds.goals_by_category) <= present
    for key, goals in ds.goals_by_category.items():
        assert key.startswith("two_room.glb_")
        for g in goals:
            box = bounds[int(g.object_id)]
            assert g.view_points
            for vp in g.view_points:
                gap = np.maximum(np.maximum(box[0, :2] - vp.position[:2], vp.position[:2] - box[1, :2]), 0)
                assert np.linalg.norm(gap) <= 1.0 + 1e-6 and 0 < vp.iou <= 1
                assert nm.is_navigable(vp.position)
    for ep in ds.episodes:
        assert ep.object_category in present and ep.goals
        vps = np.concatenate([g.view_points for g in ep.goals if g.view_points is not None])
        d0 = min(nm.geodesic_distance(ep.start_position, v) for v in vps)
        assert d0 == pytest.approx(ep.geodesic_distance)
        # walking the shortest path to the nearest view point and stopping succeeds
        path = nm.shortest_path(
            ep.start_position, vps[np.argmin([nm.geodesic_distance(ep.start_position, v) for v in vps])]
        )
        m = objectnav_metrics(path, vps, nm.geodesic_distance, stopped=True)
        assert m["success"] == 1.0 and m["spl"] == pytest.approx(1.0, abs=1e-3)
    path = save_dataset(ds, tmp_path / "val" / "val.json.gz")
    back = load_dataset(path)
    assert dataset_to_json(back) == json.loads(json.dumps(dataset_to_json(ds)))
