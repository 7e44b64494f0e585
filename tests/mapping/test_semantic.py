"""SemanticMap: instances from ground-truth masks, merging by IoU and by the overlap fallback."""

from __future__ import annotations

import numpy as np
import pytest
from map_scenes import observe, renderer

from hsgm.errors import PerceptionError
from hsgm.mapping.config import MapConfig, SemanticConfig
from hsgm.mapping.hsgm_map import HSGMMap
from hsgm.mapping.semantic import SemanticMap
from hsgm.types import InstanceMask, Observation, Pose

HOUSE = "two_room_house"
POSE_A = Pose(np.array([2.5, 0.6, 0.0]), np.pi)  # east of the chair, facing west
POSE_B = Pose(np.array([0.3, 1.8, 0.0]), -1.2)  # north-west of the chair, facing south-east


def _id(category: str) -> int:
    return renderer(HOUSE).scene.instances_of(category)[0].id


def _masks(obs: Observation, iid: int, label: str) -> list[InstanceMask]:
    out = []
    for name, v in obs.views.items():
        assert v.instance is not None
        m = v.instance == iid
        if m.sum() > 500:
            out.append(InstanceMask(label, m, 1.0, name, iid))
    return out


def test_the_same_chair_seen_from_two_poses_is_one_instance() -> None:
    sm = SemanticMap()
    a, b = observe(HOUSE, POSE_A), observe(HOUSE, POSE_B)
    ma, mb = _masks(a, _id("chair"), "chair"), _masks(b, _id("chair"), "chair")
    assert ma and mb
    ids = sm.update(a, ma) + sm.update(b, mb)
    assert set(ids) == {0}
    (chair,) = sm.snapshot().instances
    assert chair.label == "chair" and chair.n_observations == len(ma) + len(mb)
    np.testing.assert_allclose(chair.center, [1.3, 0.35, 0.475], atol=0.05)  # the chair spans 0.45 x 0.45 x 0.95 m
    assert np.all(chair.extent <= [0.45 + 0.1, 0.45 + 0.1, 0.95 + 0.1])
    assert chair.n_points == len(sm.instance_points(0))


def test_identical_views_merge_by_iou_without_the_fallback() -> None:
    sm = SemanticMap(SemanticConfig(use_overlap_fallback=False))
    a = observe(HOUSE, POSE_A)
    front = [m for m in _masks(a, _id("chair"), "chair") if m.view == "front"]
    assert sm.update(a, front) == [0] and sm.update(a, front) == [0]
    assert len(sm) == 1 and sm.snapshot().instances[0].n_observations == 2


def _partial(mask: InstanceMask, share: float) -> InstanceMask:
    cols = np.nonzero(mask.mask.any(axis=0))[0]
    cut = cols[0] + int(share * (cols[-1] - cols[0]))
    m = mask.mask.copy()
    m[:, cut:] = False
    return InstanceMask(mask.category, m, mask.score, mask.view, mask.source_id)


@pytest.mark.parametrize(("fallback", "n_instances"), [(True, 1), (False, 2)])
def test_a_partial_view_merges_through_the_overlap_fallback(fallback: bool, n_instances: int) -> None:
    sm = SemanticMap(SemanticConfig(use_overlap_fallback=fallback))
    a = observe(HOUSE, POSE_A)
    (full,) = [m for m in _masks(a, _id("chair"), "chair") if m.view == "left"]
    sm.update(a, [full])
    sm.update(a, [_partial(full, 0.3)])  # a subset: IoU < 0.5, overlap ratio 1.0
    assert len(sm) == n_instances


def test_labels_must_agree_and_far_instances_stay_apart() -> None:
    sm = SemanticMap()
    a = observe(HOUSE, POSE_A)
    chair = _masks(a, _id("chair"), "chair")[0]
    table_named = InstanceMask("table", chair.mask, 1.0, chair.view)
    sm.update(a, [chair, table_named])
    assert sorted(i.label for i in sm.snapshot().instances) == ["chair", "table"]
    b = observe(HOUSE, Pose(np.array([2.0, 2.0, 0.0]), np.pi / 2))  # facing the sofa at y in [3.1, 3.95]
    sofa_as_chair = [InstanceMask("chair", m.mask, 1.0, m.view) for m in _masks(b, _id("sofa"), "sofa")]
    assert sofa_as_chair
    sm.update(b, sofa_as_chair)
    assert sum(i.label == "chair" for i in sm.snapshot().instances) == 2


def test_masks_with_too_few_points_are_dropped() -> None:
    sm = SemanticMap(SemanticConfig(min_points=20))
    a = observe(HOUSE, POSE_A)
    chair = _masks(a, _id("chair"), "chair")[0]
    rows, cols = np.nonzero(chair.mask)
    tiny = np.zeros_like(chair.mask)
    tiny[rows[:30], cols[:30]] = True  # 30 pixels: at most ~8 points at stride 2
    assert sm.update(a, [InstanceMask("chair", tiny, 1.0, chair.view)]) == [-1]
    assert len(sm) == 0 and sm.snapshot().instances == ()


def test_instance_colour_is_the_mean_of_its_pixels() -> None:
    cfg = SemanticConfig()
    sm = SemanticMap(cfg)
    a = observe(HOUSE, POSE_A)
    m = _masks(a, _id("chair"), "chair")[0]
    sm.update(a, [m])
    v, s = a.views[m.view], cfg.pixel_stride
    d = v.depth[::s, ::s]
    sel = m.mask[::s, ::s] & (d > cfg.min_depth_m) & (d <= cfg.max_depth_m)
    expected = np.rint(v.rgb[::s, ::s][sel].astype(np.float64).mean(axis=0)).astype(int)
    assert sm.snapshot().instances[0].color == tuple(int(c) for c in expected)


def test_bad_masks_raise_perception_errors() -> None:
    sm = SemanticMap()
    a = observe(HOUSE, POSE_A)
    with pytest.raises(PerceptionError, match="does not match"):
        sm.update(a, [InstanceMask("chair", np.ones((10, 10), bool), 1.0, "front")])
    with pytest.raises(PerceptionError, match="names view 'back'"):
        sm.update(a, [InstanceMask("chair", np.ones((480, 640), bool), 1.0, "back")])


def test_hsgm_map_routes_masks_to_the_active_floor() -> None:
    hsgm = HSGMMap(MapConfig())
    a = observe(HOUSE, POSE_A)
    hsgm.update(a, _masks(a, _id("chair"), "chair"))
    assert [i.label for i in hsgm.semantic().instances] == ["chair"]
    assert hsgm.semantic(floor=0).instances and not hsgm.semantic(floor=1).instances
    assert len(hsgm.geometric().nav_points) > 1000
    assert set(hsgm.last_timings_ms) == {"geometric", "semantic"}


def _overlap_ratio_reference(a: np.ndarray, b: np.ndarray, voxel_size: float, distance: float) -> float:
    """The KD-tree over all of the larger set (the implementation before the box crop)."""
    from scipy.spatial import cKDTree

    from hsgm.geometry.voxels import unpack_keys

    small, large = (a, b) if len(a) <= len(b) else (b, a)
    tree = cKDTree(unpack_keys(large).astype(np.float64) * voxel_size)
    d, _ = tree.query(unpack_keys(small).astype(np.float64) * voxel_size, k=1, distance_upper_bound=distance + 1e-9)
    return float(np.mean(np.isfinite(d)))


def test_the_cropped_overlap_ratio_equals_the_full_kd_tree_on_random_sets() -> None:
    from hsgm.geometry.voxels import pack_keys
    from hsgm.mapping.semantic import _overlap_ratio

    rng = np.random.default_rng(3)
    for trial in range(200):
        n_a, n_b = rng.integers(1, 300, 2)
        spread = rng.integers(2, 30)
        a = np.unique(pack_keys(rng.integers(-spread, spread, (n_a, 3))))
        shift = rng.integers(-2 * spread, 2 * spread, 3) * (trial % 3 != 0)
        b = np.unique(pack_keys(rng.integers(-spread, spread, (n_b, 3)) + shift))
        for distance in (0.05, 0.1, 0.12):
            assert _overlap_ratio(a, b, 0.05, distance) == _overlap_ratio_reference(a, b, 0.05, distance)


def test_mask_pixels_read_from_the_mask_rows_equal_the_whole_strided_mask() -> None:
    from hsgm.mapping.semantic import _ViewPixels

    cfg = SemanticConfig()
    a = observe(HOUSE, POSE_A)
    rng = np.random.default_rng(5)
    for name, view in a.views.items():
        pixels = _ViewPixels(view, cfg)
        for _ in range(20):
            m = np.zeros(view.depth.shape, dtype=bool)
            r0, c0 = rng.integers(0, 470), rng.integers(0, 630)
            m[r0 : r0 + rng.integers(1, 200), c0 : c0 + rng.integers(1, 200)] = rng.random() < 0.9
            m &= rng.random(m.shape) < 0.7
            s = cfg.pixel_stride
            expected = np.flatnonzero(m[::s, ::s] & pixels.valid)
            assert np.array_equal(pixels._strided_pixels(m), expected), name
        assert len(pixels._strided_pixels(np.zeros(view.depth.shape, dtype=bool))) == 0


def test_key_set_union_and_shared_count_equal_numpy_set_ops_on_random_sets() -> None:
    from hsgm.mapping.semantic import _n_shared, _union

    rng = np.random.default_rng(7)
    for _ in range(200):
        a = np.unique(rng.integers(0, rng.integers(1, 500), rng.integers(0, 300)))
        b = np.unique(rng.integers(0, rng.integers(1, 500), rng.integers(0, 300)))
        assert np.array_equal(_union(a, b), np.union1d(a, b))
        assert _n_shared(a, b) == len(np.intersect1d(a, b, assume_unique=True))
