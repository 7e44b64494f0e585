"""GroundTruthSegmenter: masks from the simulator's instance image, known by construction."""

from __future__ import annotations

import numpy as np
import pytest

from hsgm.errors import ConfigError, PerceptionError
from hsgm.perception import GroundTruthSegmenter, Segmenter, make_segmenter
from hsgm.scenes.categories import STRUCTURE
from hsgm.scenes.model import Instance
from hsgm.scenes.samples import two_room_house
from hsgm.sim.renderer import Renderer
from hsgm.sim.rig import CameraRig
from hsgm.types import CameraSpec, InstanceMask, Observation, Pose, View

H, W = 480, 640

TABLE = {
    0: Instance(0, "floor"),
    1: Instance(1, "wall"),
    2: Instance(2, "chair", room_id=0),
    3: "table",  # a bare category name works too
    4: Instance(4, "sofa"),
    7: Instance(7, "plant"),  # in the table, never in the image
}


def synthetic_view(name: str = "left") -> View:
    """Floor below row 300, a wall above; a 10x20 chair, a 3x3 table, a 30x40 sofa."""
    ids = np.full((H, W), -1, dtype=np.int32)
    ids[:200] = 1
    ids[300:] = 0
    ids[100:110, 50:70] = 2  # chair: 200 px (on the wall region)
    ids[400:403, 10:13] = 3  # table: 9 px
    ids[310:340, 500:540] = 4  # sofa: 1200 px
    return View(
        camera=CameraSpec(name=name),
        rgb=np.zeros((H, W, 3), np.uint8),
        depth=np.ones((H, W), np.float32),
        T_world_camera=np.eye(4),
        instance=ids,
    )


def with_ids(ids: np.ndarray | None) -> View:
    view = synthetic_view()
    return View(view.camera, view.rgb, view.depth, view.T_world_camera, ids)


def test_masks_have_exact_pixel_counts_and_categories() -> None:
    view = synthetic_view()
    masks = GroundTruthSegmenter(TABLE, min_pixels=50).segment(view)
    assert [(m.source_id, m.category, int(m.mask.sum())) for m in masks] == [
        (2, "chair", 200),
        (4, "sofa", 1200),
    ]
    for m in masks:
        assert isinstance(m, InstanceMask)
        assert m.mask.shape == (H, W) and m.mask.dtype == np.bool_
        assert m.view == "left" and m.score == 1.0
        assert np.array_equal(m.mask, view.instance == m.source_id)


def test_structure_is_kept_when_not_ignored_and_tiny_kept_at_min_one() -> None:
    masks = GroundTruthSegmenter(TABLE, ignore=(), min_pixels=1).segment(synthetic_view())
    counts = {m.category: int(m.mask.sum()) for m in masks}
    wall = 200 * W - 200
    floor = 180 * W - 9 - 1200
    assert counts == {"floor": floor, "wall": wall, "chair": 200, "table": 9, "sofa": 1200}


def categories(seg: GroundTruthSegmenter, view: View) -> list[str]:
    return [m.category for m in seg.segment(view)]


def test_min_pixels_threshold_is_inclusive() -> None:
    assert categories(GroundTruthSegmenter(TABLE, min_pixels=200), synthetic_view()) == [
        "chair",
        "sofa",
    ]
    assert categories(GroundTruthSegmenter(TABLE, min_pixels=201), synthetic_view()) == ["sofa"]


def test_empty_and_all_background_views_give_no_masks() -> None:
    assert GroundTruthSegmenter(TABLE).segment(with_ids(np.full((H, W), -1, np.int32))) == []
    assert GroundTruthSegmenter(TABLE).segment(with_ids(np.zeros((H, W), np.int32))) == []


def test_huge_instance_ids_take_the_sorting_path() -> None:
    view = synthetic_view()
    ids = np.where(view.instance == 4, 50_000_000, view.instance).astype(np.int32)
    table = {**TABLE, 50_000_000: "bed"}
    masks = GroundTruthSegmenter(table).segment(with_ids(ids))
    assert [(m.source_id, m.category, int(m.mask.sum())) for m in masks] == [
        (2, "chair", 200),
        (50_000_000, "bed", 1200),
    ]


def test_unknown_id_missing_instance_image_and_bad_shape_raise() -> None:
    view = synthetic_view()
    table = {k: v for k, v in TABLE.items() if k != 4}
    with pytest.raises(PerceptionError, match=r"view 'left' shows instance ids \[4\]"):
        GroundTruthSegmenter(table).segment(view)
    with pytest.raises(PerceptionError, match="no instance image"):
        GroundTruthSegmenter(TABLE).segment(with_ids(None))
    with pytest.raises(PerceptionError, match=r"shape \(10, 640\)"):
        GroundTruthSegmenter(TABLE).segment(with_ids(view.instance[:10]))
    with pytest.raises(PerceptionError, match="instance id -2"):
        GroundTruthSegmenter(TABLE).segment(with_ids(view.instance - 1))
    with pytest.raises(PerceptionError, match="min_pixels"):
        GroundTruthSegmenter(TABLE, min_pixels=0)


def test_factory_builds_ground_truth_and_rejects_unknown_names() -> None:
    seg = make_segmenter("gt", instance_table=TABLE, min_pixels=10)
    assert isinstance(seg, GroundTruthSegmenter) and isinstance(seg, Segmenter)
    assert [m.category for m in seg.segment(synthetic_view())] == ["chair", "sofa"]
    with pytest.raises(ConfigError, match="unknown segmenter 'sam'"):
        make_segmenter("sam")
    with pytest.raises(ConfigError, match="segmenter 'gt'"):
        make_segmenter("gt", instance_table=TABLE, min_pix=3)


def test_rendered_two_room_house_views() -> None:
    """Masks of rendered views equal an independent per-id count of the instance image."""
    scene = two_room_house()
    views = Renderer(scene, CameraRig.paper()).render(Pose([2.0, 1.5, 0.0], np.pi / 2))
    seg = GroundTruthSegmenter(scene.instances, min_pixels=50)
    found: dict[str, set[str]] = {}
    for name, view in views.items():
        masks = seg.segment(view)
        ids, counts = np.unique(view.instance[view.instance >= 0], return_counts=True)
        expected = {
            int(i): int(n)
            for i, n in zip(ids, counts, strict=True)
            if scene.instances[int(i)].category not in STRUCTURE and n >= 50
        }
        assert {m.source_id: int(m.mask.sum()) for m in masks} == expected
        for m in masks:
            assert m.mask.shape == (480, 640) and m.view == name
            assert m.category == scene.instances[m.source_id].category
        found[name] = {m.category for m in masks}
    # facing +y from (2, 1.5): the sofa (y 3.1-3.95) is ahead, the table below-left
    assert "sofa" in found["front"]
    assert not set().union(*found.values()) & STRUCTURE


def test_masks_become_instances_of_the_semantic_map() -> None:
    """GT masks of three rendered views -> one SemanticMap instance per object, in its true box."""
    from hsgm.mapping.semantic import SemanticMap

    scene = two_room_house()
    pose = Pose([2.0, 1.5, 0.0], np.pi / 2)
    views = Renderer(scene, CameraRig.paper()).render(pose)
    seg = GroundTruthSegmenter(scene.instances)
    masks = [m for v in views.values() for m in seg.segment(v)]
    assert {m.category for m in masks} >= {"sofa", "table"}
    semantic = SemanticMap()
    ids = semantic.update(Observation(views, pose), masks)
    # the same object seen in several views becomes one instance, distinct objects stay apart
    instance_of = {m.source_id: i for m, i in zip(masks, ids, strict=True)}
    assert all(instance_of[m.source_id] == i for m, i in zip(masks, ids, strict=True))
    assert len(set(instance_of.values())) == len(instance_of) == len(semantic) and min(ids) >= 0
    true_boxes = scene.instance_bounds()
    for inst in semantic.snapshot().instances:
        (source,) = [s for s, i in instance_of.items() if i == inst.id]
        assert inst.label == scene.instances[source].category
        lo, hi = true_boxes[source]
        assert np.all(inst.center >= lo - 0.05) and np.all(inst.center <= hi + 0.05), inst
