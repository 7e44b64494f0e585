"""One primitive action toward a point, and a kinematic model to simulate actions.

Internal frame: z up, yaw 0 faces +x, positive turns are to the left (counter-clockwise).
"""

from __future__ import annotations

import math

import numpy as np

from hsgm.control.config import MotionConfig
from hsgm.errors import SimulatorError
from hsgm.types import Action, FloatArray, PolarAction, Pose, VlnceAction


def wrap_angle(a: float) -> float:
    """Angle wrapped to (-pi, pi]."""
    return math.pi - (math.pi - a) % (2.0 * math.pi)


def bearing_error(pose: Pose, target: FloatArray) -> tuple[float, float]:
    """(signed turn to face the target (rad, + left), xy distance to it (m))."""
    d = np.asarray(target, dtype=np.float64).reshape(3)[:2] - pose.position[:2]
    dist = float(math.hypot(d[0], d[1]))
    if dist < 1e-9:
        return 0.0, 0.0
    return wrap_angle(math.atan2(d[1], d[0]) - pose.yaw), dist


def step_toward(pose: Pose, target: FloatArray, motion: MotionConfig) -> Action:
    """The next primitive action that brings the agent to `target`.

    vlnce: turn by one step until the bearing error is within half a turn step, then
    MOVE_FORWARD. polar: one PolarAction turning to face the target and moving
    min(distance, max_forward_m).
    """
    err, dist = bearing_error(pose, target)
    if motion.action_space == "polar":
        return PolarAction(turn_rad=err, forward_m=min(dist, motion.max_forward_m))
    half = 0.5 * math.radians(motion.turn_step_deg)
    if abs(err) <= half + 1e-9:
        return VlnceAction.MOVE_FORWARD
    return VlnceAction.TURN_LEFT if err > 0 else VlnceAction.TURN_RIGHT


def apply_action(pose: Pose, action: Action, motion: MotionConfig) -> Pose:
    """Ideal kinematics (no collisions): the pose after `action`; STOP leaves it unchanged."""
    if isinstance(action, PolarAction):
        if action.stop:
            return pose
        yaw = wrap_angle(pose.yaw + action.turn_rad)
        return Pose(pose.position + action.forward_m * _heading(yaw), yaw)
    if action == VlnceAction.STOP:
        return pose
    if action == VlnceAction.MOVE_FORWARD:
        return Pose(pose.position + motion.forward_step_m * _heading(pose.yaw), pose.yaw)
    if action in (VlnceAction.TURN_LEFT, VlnceAction.TURN_RIGHT):
        sign = 1.0 if action == VlnceAction.TURN_LEFT else -1.0
        return Pose(pose.position, wrap_angle(pose.yaw + sign * math.radians(motion.turn_step_deg)))
    raise SimulatorError(f"apply_action: unknown action {action!r}; use VlnceAction or PolarAction.")


def _heading(yaw: float) -> FloatArray:
    return np.array([math.cos(yaw), math.sin(yaw), 0.0])
