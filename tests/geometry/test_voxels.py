"""VoxelHash: keys, counts, colours, flags, growth -- values known by construction."""

from __future__ import annotations

import numpy as np
import pytest

from hsgm.errors import ConfigError
from hsgm.geometry.voxels import VoxelHash, pack_keys, unpack_keys, voxel_coords


def test_pack_unpack_roundtrip_with_negative_indices() -> None:
    ijk = np.array([[0, 0, 0], [-1, 2, -3], [1000, -1000, 7], [-(2**20), 2**20 - 1, 0]])
    keys = pack_keys(ijk)
    assert len(np.unique(keys)) == 4
    np.testing.assert_array_equal(unpack_keys(keys), ijk)


def test_pack_out_of_range_raises() -> None:
    with pytest.raises(ConfigError, match="out of range"):
        pack_keys(np.array([[2**20, 0, 0]]))


def test_voxel_coords_and_centres() -> None:
    h = VoxelHash(0.05)
    pts = np.array([[0.01, -0.01, 0.26], [0.049, 0.0, 0.0], [-0.05, -0.051, 1.0]])
    np.testing.assert_array_equal(voxel_coords(pts, 0.05), [[0, -1, 5], [0, 0, 0], [-1, -2, 20]])
    upd = h.insert(pts)
    centres = h.centers(upd.slots)
    expected = np.array([[-0.025, -0.075, 1.025], [0.025, -0.025, 0.275], [0.025, 0.025, 0.025]])
    order = np.lexsort(centres.T[::-1])
    np.testing.assert_allclose(centres[order], expected[np.lexsort(expected.T[::-1])], atol=1e-12)


def test_counts_colours_and_flags_accumulate() -> None:
    h = VoxelHash(0.1)
    pts = np.array([[0.01, 0.01, 0.01], [0.02, 0.03, 0.04], [0.5, 0.5, 0.5]])
    rgb = np.array([[10, 20, 30], [30, 40, 50], [255, 0, 0]], dtype=np.uint8)
    flags = np.array([1, 2, 0], dtype=np.uint8)
    first = h.insert(pts, rgb, flags)
    assert len(h) == 2 and first.is_new.all() and not first.count_before.any()
    second = h.insert(np.array([[0.05, 0.05, 0.05]]), np.array([[50, 60, 70]], dtype=np.uint8), np.array([4], np.uint8))
    assert not second.is_new.any() and second.count_before.tolist() == [2]
    assert second.flags_before.tolist() == [3]
    s = int(h.lookup_points(np.array([[0.0, 0.0, 0.0]]))[0])
    assert h.counts[s] == 3
    assert h.flags[s] == 7
    np.testing.assert_array_equal(h.colors(np.array([s]))[0], [30, 40, 50])  # mean of the three


def test_lookup_missing_is_minus_one() -> None:
    h = VoxelHash(0.05)
    h.insert(np.array([[0.0, 0.0, 0.0]]))
    slots = h.lookup_points(np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]]))
    assert slots[0] >= 0 and slots[1] == -1


def test_growth_and_rehash_keep_every_voxel() -> None:
    h = VoxelHash(0.05, initial_capacity=16)
    rng = np.random.default_rng(1)
    ijk = np.unique(rng.integers(-500, 500, size=(30000, 3)), axis=0)
    pts = (ijk + 0.5) * 0.05
    for chunk in np.array_split(pts, 7):
        h.insert(chunk)
    assert len(h) == len(ijk)
    slots = h.lookup_points(pts)
    assert (slots >= 0).all() and len(np.unique(slots)) == len(ijk)
    assert (h.counts == 1).all()
    np.testing.assert_allclose(h.centers(slots), pts, atol=1e-9)


def test_memory_is_flat_when_nothing_new_is_seen() -> None:
    h = VoxelHash(0.05)
    rng = np.random.default_rng(2)
    pts = rng.uniform(-2, 2, size=(20000, 3))
    h.insert(pts)
    n, nbytes = len(h), h.nbytes
    for _ in range(5):
        h.insert(pts)
    assert len(h) == n and h.nbytes == nbytes
    assert int(h.counts.sum()) == 6 * len(pts)


def test_float32_points_are_accepted() -> None:
    h = VoxelHash(0.05)
    upd = h.insert(np.array([[0.123, 0.456, 0.789]], dtype=np.float32))
    np.testing.assert_array_equal(unpack_keys(h.keys[upd.slots]), [[2, 9, 15]])


def test_bad_voxel_size_raises() -> None:
    with pytest.raises(ConfigError):
        VoxelHash(0.0)


def test_mean_colour_is_exact_for_many_points_in_one_voxel() -> None:
    h = VoxelHash(0.05)
    n = 9000  # beyond the packed-sum fast path
    rgb = np.zeros((n, 3), dtype=np.uint8)
    rgb[: n // 2] = [255, 255, 0]
    rgb[n // 2 :] = [1, 255, 254]
    upd = h.insert(np.full((n, 3), 0.01), rgb)
    np.testing.assert_array_equal(h.colors(upd.slots), [[128, 255, 127]])
    assert h.counts[upd.slots[0]] == n
