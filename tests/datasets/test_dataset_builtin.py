"""The built-in splits meet the issue's statistics (generated once into a temporary HSGM_DATA).

Generating all three splits, houses included, takes about 20 s on 2 cores.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from hsgm.cli.dataset import app
from hsgm.datasets.splits import house_scene_id, load_named, scene_path
from hsgm.datasets.stats import is_multi_floor
from hsgm.eval.metrics import episode_metrics
from hsgm.scenes.builtin import BUILTIN_HOUSES
from hsgm.scenes.io import load_scene
from hsgm.sim.navmesh import NavMesh

runner = CliRunner()
pytestmark = pytest.mark.slow  # generates the full built-in splits (see the module docstring)


@pytest.fixture(scope="module")
def builtin_data(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    root = tmp_path_factory.mktemp("hsgm_data")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("HSGM_DATA", str(root))
        res = runner.invoke(app, ["generate", "--builtin", "all"])
        assert res.exit_code == 0, res.output
        yield root


def stats(name: str) -> dict[str, Any]:
    res = runner.invoke(app, ["stats", name, "--json"])
    assert res.exit_code == 0, res.output
    out: dict[str, Any] = json.loads(res.stdout)
    return out


def two_floor_scene_ids() -> set[str]:
    return {house_scene_id(i) for i, (_, floors) in enumerate(BUILTIN_HOUSES) if floors == 2}


def crossing_share_per_two_floor_house(name: str) -> list[float]:
    ds = load_named(name)
    shares = []
    for sid in two_floor_scene_ids():
        eps = [e for e in ds.episodes if e.scene_id == sid]
        if eps:
            shares.append(sum(is_multi_floor(e, ds) for e in eps) / len(eps))
    return shares


def test_r2r_split_statistics(builtin_data: Path) -> None:
    s = stats("synth-r2r/val_unseen")
    assert s["episodes"] >= 200 and s["scenes"] >= 10
    assert s["geodesic_min"] >= 5.0 and s["geodesic_max"] <= 20.0
    assert 8.5 <= s["geodesic_mean"] <= 10.5
    assert s["instruction_words_min"] >= 15 and s["instruction_words_max"] <= 60
    assert 4.0 <= s["reference_points_mean"] <= 7.0
    shares = crossing_share_per_two_floor_house("synth-r2r/val_unseen")
    assert len(shares) >= 3 and min(shares) >= 0.2
    ds = load_named("synth-r2r/val_unseen")
    assert all(e.reference_path is not None and 4 <= len(e.reference_path) <= 7 for e in ds.episodes)
    assert all(e.goals[0].radius == 3.0 for e in ds.episodes)


def test_rxr_and_objectnav_split_statistics(builtin_data: Path) -> None:
    r = stats("synth-rxr/val_unseen")
    assert r["episodes"] >= 100 and r["instruction_words_min"] >= 60 and r["instruction_words_max"] <= 150
    assert min(crossing_share_per_two_floor_house("synth-rxr/val_unseen")) >= 0.2
    assert all(e.instruction and e.instruction.language == "en-US" for e in load_named("synth-rxr/val_unseen").episodes)
    o = stats("synth-objectnav/val")
    assert o["episodes"] >= 100 and o["scenes"] >= 10
    assert min(crossing_share_per_two_floor_house("synth-objectnav/val")) >= 0.2


def test_builtin_episodes_resolve_to_scenes_and_gt_scores_perfectly(builtin_data: Path) -> None:
    ds = load_named("synth-r2r/val_unseen")
    res = runner.invoke(app, ["validate", "synth-r2r/val_unseen"])
    assert res.exit_code == 0 and res.stdout.strip() == f"{len(ds)} episodes, {len(ds.scene_ids)} scenes"
    sid = next(iter(two_floor_scene_ids()))
    navmesh = NavMesh.from_scene(load_scene(scene_path(sid)))
    eps = [e for e in ds.episodes if e.scene_id == sid]
    for ep in eps:
        gt = ds.gt[ep.episode_id]
        assert gt.actions[-1] == 0
        m = episode_metrics(
            gt.locations, ep.goals[0].position, navmesh.geodesic_distance, stopped=True, reference=ep.gt_locations
        )
        assert m["success"] == 1.0 and m["ndtw"] == 1.0
        assert navmesh.geodesic_distance(ep.start_position, ep.goals[0].position) == pytest.approx(
            ep.geodesic_distance, rel=1e-3
        )
    objnav = load_named("synth-objectnav/val")
    scene = load_scene(scene_path(objnav.episodes[0].scene_id))
    present = {i.category for i in scene.instances.values()}
    for ep in objnav.episodes:
        if ep.scene_id == objnav.episodes[0].scene_id:
            assert ep.object_category in present and ep.goals
            assert all(g.view_points is not None and len(g.view_points) for g in ep.goals)
    assert all(e.geodesic_distance is not None and np.isfinite(e.geodesic_distance) for e in objnav.episodes)
