"""CylinderIndex answers exactly what a brute-force scan over the points answers."""

from __future__ import annotations

import numpy as np

from hsgm.mapping.cylinder_index import CylinderIndex, crop_layer
from hsgm.mapping.layers import GeometricLayer

V = 0.05


def brute_any(points: np.ndarray, q: np.ndarray, r: float, below: float, above: float) -> np.ndarray:
    dxy = np.linalg.norm(points[None, :, :2] - q[:, None, :2], axis=2)
    dz = points[None, :, 2] - q[:, None, 2]
    return np.any((dxy <= r) & (dz >= -below) & (dz <= above), axis=1)


def brute_nearest(points: np.ndarray, q: np.ndarray, r: float, below: float, above: float) -> np.ndarray:
    dxy = np.linalg.norm(points[None, :, :2] - q[:, None, :2], axis=2)
    dz = points[None, :, 2] - q[:, None, 2]
    d = np.where((dxy <= r) & (dz >= -below) & (dz <= above), dxy, np.inf)
    return d.min(axis=1)


def random_voxels(rng: np.random.Generator, n: int) -> np.ndarray:
    ijk = np.unique(rng.integers([0, 0, 0], [60, 40, 30], size=(n, 3)), axis=0)
    return (ijk + 0.5) * V


def test_matches_brute_force_on_random_voxels() -> None:
    rng = np.random.default_rng(7)
    pts = random_voxels(rng, 800)
    index = CylinderIndex(pts, V)
    n = 2500  # enough queries to take the raster shortcut, then the same on a small batch
    q = np.column_stack([rng.uniform(-0.5, 3.5, n), rng.uniform(-0.5, 2.5, n), rng.uniform(-0.2, 1.7, n)])
    q[:300] = pts[:300] + rng.normal(0.0, 0.01, (300, 3))  # right next to points too
    for r, below, above in [(0.2, 0.05, 1.2), (0.1, 0.3, 0.3), (0.5, 0.0, 0.2)]:
        expected = brute_any(pts, q, r, below, above)
        np.testing.assert_array_equal(index.any_in_cylinders(q, r, below, above), expected)
        np.testing.assert_array_equal(index.any_in_cylinders(q[:400], r, below, above), expected[:400])
        np.testing.assert_allclose(index.nearest_in_band(q, r, below, above), brute_nearest(pts, q, r, below, above))


def test_empty_index_finds_nothing() -> None:
    index = CylinderIndex(np.zeros((0, 3)), V)
    q = np.zeros((3, 3))
    assert not index.any_in_cylinders(q, 1.0, 1.0, 1.0).any()
    assert np.isinf(index.nearest_in_band(q, 1.0, 1.0, 1.0)).all()


def test_crop_keeps_every_point_within_the_radius() -> None:
    rng = np.random.default_rng(1)
    pts = random_voxels(rng, 3000)
    layer = GeometricLayer(V, 0, 0.0, nav_points=pts, obstacle_points=pts[::2])
    centres = np.array([[0.5, 0.5], [2.0, 1.5]])
    cropped = crop_layer(layer, centres, 0.6)
    d = np.min(np.linalg.norm(pts[:, None, :2] - centres[None], axis=2), axis=1)
    kept = {tuple(p) for p in cropped.nav_points}
    assert all(tuple(p) in kept for p in pts[d <= 0.6])
    assert len(kept) < len(pts)
    assert len(crop_layer(layer, centres, 0.6, nav=False).nav_points) == 0
