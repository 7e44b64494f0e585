"""Agent motion on the navigable surface: VLN-CE's discrete actions and the authors' polar moves.

Forward motion slides along the navmesh (Detour moveAlongSurface, like habitat's
`try_step`); turning never collides. Internal frame, metres, radians.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from hsgm.errors import SimulatorError
from hsgm.geometry.frames import wrap_angle
from hsgm.types import FloatArray, PolarAction, Pose, VlnceAction


class SlidingSurface(Protocol):
    """What motion needs from a navmesh."""

    def try_step(self, a: FloatArray, b: FloatArray) -> tuple[FloatArray, bool]: ...


def turn(pose: Pose, angle_rad: float) -> Pose:
    """Rotate in place by `angle_rad` (positive = left / counter-clockwise)."""
    return Pose(pose.position, float(wrap_angle(pose.yaw + angle_rad)))


def move_forward(surface: SlidingSurface, pose: Pose, distance_m: float, max_substep_m: float = 0.25) -> tuple[Pose, bool]:
    """Move along the heading by `distance_m` in sliding sub-steps; returns (pose, collided)."""
    if not np.isfinite(distance_m) or distance_m < 0:
        raise SimulatorError(f"forward distance must be finite and >= 0 m, got {distance_m}")
    n = max(1, int(np.ceil(distance_m / max_substep_m - 1e-9)))
    step = pose.heading * (distance_m / n)
    position = pose.position
    collided = False
    for _ in range(n):
        position, hit = surface.try_step(position, position + step)
        collided |= hit
    return Pose(position, pose.yaw), collided


def apply_vlnce(surface: SlidingSurface, pose: Pose, action: VlnceAction | int,
                forward_m: float = 0.25, turn_deg: float = 15.0) -> tuple[Pose, bool]:
    """One VLN-CE action (STOP leaves the pose as it is); returns (pose, collided)."""
    try:
        act = VlnceAction(int(action))
    except (ValueError, TypeError) as exc:
        raise SimulatorError(f"unknown vlnce action {action!r}; use 0 STOP, 1 MOVE_FORWARD, 2 TURN_LEFT, 3 TURN_RIGHT") from exc
    if act is VlnceAction.MOVE_FORWARD:
        return move_forward(surface, pose, forward_m, max_substep_m=forward_m)
    if act is VlnceAction.TURN_LEFT:
        return turn(pose, np.deg2rad(turn_deg)), False
    if act is VlnceAction.TURN_RIGHT:
        return turn(pose, -np.deg2rad(turn_deg)), False
    return pose, False


def apply_polar(surface: SlidingSurface, pose: Pose, action: PolarAction,
                max_forward_m: float = 1.0, substep_m: float = 0.25) -> tuple[Pose, bool]:
    """Turn by `action.turn_rad`, then move up to `max_forward_m` in sliding sub-steps."""
    if not (np.isfinite(action.turn_rad) and np.isfinite(action.forward_m)):
        raise SimulatorError(f"polar action must be finite, got turn {action.turn_rad} rad, forward {action.forward_m} m")
    if action.stop:
        return pose, False
    turned = turn(pose, action.turn_rad)
    distance = float(np.clip(action.forward_m, 0.0, max_forward_m))
    if distance == 0.0:
        return turned, False
    return move_forward(surface, turned, distance, max_substep_m=substep_m)
