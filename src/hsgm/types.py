"""Data that crosses layers: small, typed, frozen.

Internal frame: z up, right-handed, metres, radians. The agent base frame has
x forward, y left, z up; yaw 0 faces world +x. Files use habitat's y-up frame;
`hsgm.geometry.frames` is the one place that converts.
"""

from __future__ import annotations

import enum
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
Float32Array = npt.NDArray[np.float32]
IntArray = npt.NDArray[np.int32]


@dataclass(frozen=True)
class Pose:
    """Agent base pose in the internal world frame: feet position (m) and yaw (rad)."""

    position: FloatArray
    yaw: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", np.asarray(self.position, dtype=np.float64).reshape(3))

    @property
    def heading(self) -> FloatArray:
        """Unit forward vector in the world xy-plane."""
        return np.array([np.cos(self.yaw), np.sin(self.yaw), 0.0])

    def matrix(self) -> FloatArray:
        """T_world_base as a 4x4 homogeneous matrix."""
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        T = np.eye(4)
        T[:3, :3] = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
        T[:3, 3] = self.position
        return T


@dataclass(frozen=True)
class CameraSpec:
    """A pinhole camera on the agent. Pose is T_base_camera (z-up base frame, metres)."""

    name: str = "front"
    width: int = 640
    height: int = 480
    hfov_deg: float = 135.0
    pitch_deg: float = -35.0  # negative looks down
    yaw_deg: float = 0.0  # 0 front, +90 left, -90 right
    height_m: float = 1.2  # above the floor
    max_depth_m: float = 10.0  # depth beyond this reads 0 (no return)


@dataclass(frozen=True)
class View:
    """One camera image set. T_world_camera uses the optical frame (x right, y down, z forward)."""

    camera: CameraSpec
    rgb: npt.NDArray[np.uint8]  # H x W x 3
    depth: Float32Array  # H x W, z-depth in metres, 0 = no return
    T_world_camera: FloatArray  # 4 x 4
    instance: IntArray | None = None  # H x W instance ids, -1 = none (ground truth only)


@dataclass(frozen=True)
class Observation:
    """What the agent perceives at one step: views by camera name and the base pose."""

    views: Mapping[str, View]
    pose: Pose
    step: int = 0


class VlnceAction(enum.IntEnum):
    """VLN-CE's discrete action space (ids as in the `_gt` files)."""

    STOP = 0
    MOVE_FORWARD = 1
    TURN_LEFT = 2
    TURN_RIGHT = 3


@dataclass(frozen=True)
class PolarAction:
    """The authors' motion: turn by `turn_rad` (+ left), then move up to `forward_m` (<= 1 m)."""

    turn_rad: float = 0.0
    forward_m: float = 0.0
    stop: bool = False


Action = VlnceAction | PolarAction


@dataclass(frozen=True)
class Goal:
    """A navigation goal: internal-frame position (m) and success radius (m)."""

    position: FloatArray
    radius: float = 3.0
    object_id: str | None = None
    view_points: FloatArray | None = None  # N x 3, ObjectNav only


@dataclass(frozen=True)
class Instruction:
    """A route instruction as given in the episode file."""

    text: str
    tokens: tuple[int | str, ...] = ()
    language: str = "en-US"
    instruction_id: str | None = None


@dataclass(frozen=True)
class Episode:
    """One navigation episode, converted to the internal frame.

    `extra` keeps every field of the source record this type does not model, so a
    written file keeps them too.
    """

    episode_id: str
    scene_id: str
    start_position: FloatArray  # internal frame, m
    start_yaw: float  # internal frame, rad
    instruction: Instruction | None = None
    goals: tuple[Goal, ...] = ()
    reference_path: FloatArray | None = None  # N x 3, internal frame
    geodesic_distance: float | None = None
    trajectory_id: int | None = None
    object_category: str | None = None
    gt_locations: FloatArray | None = None  # dense ground-truth path, N x 3
    extra: Mapping[str, Any] = field(default_factory=dict)

    @property
    def start_pose(self) -> Pose:
        return Pose(self.start_position, self.start_yaw)


@dataclass(frozen=True)
class InstanceMask:
    """One 2D instance found in one view by a segmenter."""

    category: str  # an mpcat40 name (hsgm.scenes.categories.MPCAT40)
    mask: npt.NDArray[np.bool_]  # H x W
    score: float = 1.0
    view: str = "front"  # camera name of the view it was found in
    source_id: int | None = None  # simulator instance id (ground truth only)
