"""Habitat (y-up) <-> internal (z-up) conversion: the only place that converts.

habitat (x, y, z) -> internal (x, -z, y). The map is a proper rotation, so
yaw about habitat +y equals yaw about internal +z; habitat's identity rotation
faces habitat -z = internal +y, i.e. internal yaw = habitat yaw + pi/2.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

R_INTERNAL_HABITAT = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
R_HABITAT_INTERNAL = R_INTERNAL_HABITAT.T


def habitat_to_internal(points: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Points (..., 3) in habitat's y-up frame -> internal z-up frame."""
    p = np.asarray(points, dtype=np.float64)
    return np.stack([p[..., 0], -p[..., 2], p[..., 1]], axis=-1)


def internal_to_habitat(points: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Points (..., 3) in the internal z-up frame -> habitat's y-up frame."""
    p = np.asarray(points, dtype=np.float64)
    return np.stack([p[..., 0], p[..., 2], -p[..., 1]], axis=-1)


def habitat_quaternion_to_yaw(q_xyzw: npt.ArrayLike) -> float:
    """Habitat rotation quaternion [x, y, z, w] -> internal yaw (rad), heading only."""
    x, y, z, w = (float(v) for v in np.asarray(q_xyzw, dtype=np.float64).reshape(4))
    # forward in habitat is R @ (0, 0, -1); take its horizontal direction.
    fx = -(2.0 * (x * z + w * y))
    fz = -(1.0 - 2.0 * (x * x + y * y))
    forward_internal = habitat_to_internal([fx, 0.0, fz])
    return float(np.arctan2(forward_internal[1], forward_internal[0]))


def yaw_to_habitat_quaternion(yaw: float) -> list[float]:
    """Internal yaw (rad) -> habitat quaternion [x, y, z, w] (rotation about +y)."""
    phi = yaw - np.pi / 2.0
    return [0.0, float(np.sin(phi / 2.0)), 0.0, float(np.cos(phi / 2.0))]


def wrap_angle(angle: float | npt.NDArray[np.float64]) -> npt.NDArray[np.float64] | float:
    """Wrap radians to [-pi, pi)."""
    return (np.asarray(angle) + np.pi) % (2.0 * np.pi) - np.pi
