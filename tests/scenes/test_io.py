"""Scene files: glb + sidecar round trip, third-party meshes, bad files."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import trimesh

from hsgm.errors import SceneError
from hsgm.scenes import load_scene, samples, save_scene
from hsgm.scenes.io import sidecar_path
from hsgm.scenes.model import Scene
from hsgm.sim.renderer import Renderer
from hsgm.types import Pose


@pytest.mark.parametrize("name", sorted(samples.SAMPLES))
def test_glb_round_trip_is_the_same_scene(tmp_path: Path, name: str) -> None:
    scene = samples.sample(name)
    path = save_scene(scene, tmp_path / f"{name}.glb")
    back = load_scene(path)
    assert back.content_hash() == scene.content_hash()
    assert back.instances == scene.instances
    assert [r.type for r in back.rooms] == [r.type for r in scene.rooms]
    np.testing.assert_allclose(back.rooms[0].polygon, scene.rooms[0].polygon, atol=1e-6)
    assert back.floors == scene.floors
    assert len(back.doorways) == len(scene.doorways)


def _third_party_glb(path: Path) -> Path:
    """A y-up glTF with a 6 x 4 m floor and a box, textured by plain colours, no sidecar."""
    floor = trimesh.creation.box(extents=[6.0, 0.1, 4.0])
    floor.apply_translation([0.0, -0.05, 0.0])
    box = trimesh.creation.box(extents=[1.0, 1.0, 1.0])
    box.apply_translation([2.0, 0.5, 0.0])
    box.visual.face_colors = [200, 30, 30, 255]
    scene = trimesh.Scene()
    scene.add_geometry(floor, node_name="floor_slab")
    scene.add_geometry(box, node_name="red_box")
    scene.export(path)
    return path


def test_third_party_glb_loads_and_renders(tmp_path: Path) -> None:
    scene = load_scene(_third_party_glb(tmp_path / "scan.glb"))
    assert len(scene.faces) == 24 and len(scene.instances) == 2
    assert [f.height for f in scene.floors] == pytest.approx([0.0], abs=0.03)
    # habitat +x stays +x; the box (habitat x = 2) is ahead of an agent at the origin facing +x
    views = Renderer(scene).render(Pose([0.0, 0.0, 0.0], 0.0))
    front = views["front"]
    assert (front.depth > 0).mean() > 0.3
    red = (front.rgb[..., 0] > 120) & (front.rgb[..., 1] < 60)
    assert red.sum() > 100


def test_mesh_without_floor_is_refused(tmp_path: Path) -> None:
    wall = trimesh.creation.box(extents=[4.0, 2.5, 0.1])  # vertical slab only
    wall.export(tmp_path / "wall.glb")
    with pytest.raises(SceneError, match="no floor"):
        load_scene(tmp_path / "wall.glb")


def test_missing_and_corrupt_files(tmp_path: Path) -> None:
    with pytest.raises(SceneError, match="not found"):
        load_scene(tmp_path / "nope.glb")
    bad = tmp_path / "bad.glb"
    bad.write_bytes(b"not a glb at all")
    with pytest.raises(SceneError, match=r"bad\.glb"):
        load_scene(bad)
    (tmp_path / "x.fbx").write_text("x")
    with pytest.raises(SceneError, match="unsupported"):
        load_scene(tmp_path / "x.fbx")


def test_malformed_sidecar_names_the_field(tmp_path: Path) -> None:
    path = save_scene(samples.box_room(), tmp_path / "room.glb")
    side = sidecar_path(path)
    data = json.loads(side.read_text())
    del data["floors"][0]["height"]
    side.write_text(json.dumps(data))
    with pytest.raises(SceneError, match="'floors'"):
        load_scene(path)


def _named_scene() -> Scene:
    """The box room with fine-grained names on two of its instances."""
    from dataclasses import replace

    scene = samples.sample(sorted(samples.SAMPLES)[0])
    ids = sorted(scene.instances)[:2]
    named = {i: replace(scene.instances[i], name=f"fine name {i}") if i in ids else scene.instances[i] for i in scene.instances}
    return replace(scene, instances=named)


def test_fine_grained_names_round_trip_in_sidecar_v2(tmp_path: Path) -> None:
    scene = _named_scene()
    path = save_scene(scene, tmp_path / "named.glb")
    raw = json.loads(sidecar_path(path).read_text())
    assert raw["format"] == "hsgm-semantic/2"
    back = load_scene(path)
    assert back.instances == scene.instances
    first = sorted(scene.instances)[0]
    assert back.instances[first].label == f"fine name {first}"
    assert back.content_hash() == scene.content_hash() != samples.sample(sorted(samples.SAMPLES)[0]).content_hash()


def test_sidecar_v1_without_names_still_loads(tmp_path: Path) -> None:
    scene = samples.sample(sorted(samples.SAMPLES)[0])
    path = save_scene(scene, tmp_path / "old.glb")
    side = sidecar_path(path)
    raw = json.loads(side.read_text())
    raw["format"] = "hsgm-semantic/1"
    side.write_text(json.dumps(raw))
    back = load_scene(path)
    assert all(i.name is None and i.label == i.category for i in back.instances.values())
    assert back.content_hash() == scene.content_hash()
