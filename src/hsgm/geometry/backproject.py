"""Depth images -> world points (vectorised)."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from hsgm.geometry.camera import pixel_rays_optical
from hsgm.types import CameraSpec, FloatArray


def backproject_depth(
    depth: npt.NDArray[np.float32],
    spec: CameraSpec,
    T_world_cam: FloatArray,
    stride: int = 1,
    min_depth: float = 0.0,
    max_depth: float = np.inf,
) -> tuple[FloatArray, npt.NDArray[np.bool_]]:
    """Back-project a z-depth image (m) into world points.

    Returns the points (N, 3) of the valid pixels (depth in (min_depth, max_depth])
    and the boolean mask (H/stride, W/stride) of those pixels, so per-pixel
    attributes (colour, instance) can be selected with the same mask.
    """
    d = np.asarray(depth, dtype=np.float64)[::stride, ::stride]
    valid = (d > max(min_depth, 0.0)) & (d <= max_depth)
    rays = pixel_rays_optical(spec, stride)
    p_cam = rays[valid] * d[valid][:, None]
    points = p_cam @ T_world_cam[:3, :3].T + T_world_cam[:3, 3]
    return points, valid
