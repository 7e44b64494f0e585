"""A gymnasium `Env` over a scene: Embree rendering, Recast/Detour motion and geodesics.

Observations are gymnasium-style dicts of arrays (`rgb`, `depth`, `instance` per
camera, plus `position` and `yaw` in the internal z-up frame); `typed_observation()`
gives the same step as an `hsgm.types.Observation` with camera poses, the form the
agent consumes. Actions: `vlnce` (Discrete(4): STOP, MOVE_FORWARD 0.25 m,
TURN_LEFT 15 deg, TURN_RIGHT 15 deg) or `polar` (turn by any angle, then move up
to 1 m in sliding sub-steps; a `PolarAction` or an array [turn_rad, forward_m, stop]).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from hsgm.errors import ConfigError, SimulatorError
from hsgm.geometry.frames import internal_to_habitat
from hsgm.scenes.model import Scene
from hsgm.sim.motion import apply_polar, apply_vlnce
from hsgm.sim.navmesh import NavMesh
from hsgm.sim.renderer import Renderer
from hsgm.sim.rig import CameraRig
from hsgm.types import Episode, Observation, PolarAction, Pose, View, VlnceAction


@dataclass(frozen=True)
class EnvConfig:
    """Simulator settings; defaults are VLN-CE's standard with the paper's camera rig."""

    action_space: Literal["vlnce", "polar"] = "vlnce"  # VLN-CE discrete, or the authors' turn-then-move
    forward_step_m: float = 0.25  # MOVE_FORWARD distance
    turn_angle_deg: float = 15.0  # TURN_LEFT / TURN_RIGHT angle
    polar_max_forward_m: float = 1.0  # longest polar move
    polar_substep_m: float = 0.25  # sliding sub-step of a polar move
    max_steps: int = 500  # truncation (VLN-CE: 500)
    start_tolerance_m: float = 0.5  # how far off the navmesh an episode start may be before it is refused
    rig: CameraRig = field(default_factory=CameraRig.paper)

    def __post_init__(self) -> None:
        if self.action_space not in ("vlnce", "polar"):
            raise ConfigError(f"action_space must be 'vlnce' or 'polar', got '{self.action_space}'")
        if self.max_steps <= 0 or self.forward_step_m <= 0 or self.turn_angle_deg <= 0:
            raise ConfigError("max_steps, forward_step_m and turn_angle_deg must be positive")


class NavEnv(gym.Env):
    """Navigation in one scene. `reset(options={"episode": Episode})` or `{"pose": Pose}`."""

    metadata = {"render_modes": ["rgb_array"]}  # noqa: RUF012 (gymnasium declares it mutable)

    def __init__(self, scene: Scene, navmesh: NavMesh | None = None, config: EnvConfig | None = None) -> None:
        self.config = config or EnvConfig()
        self.scene = scene
        self.navmesh = navmesh or NavMesh.from_scene(scene)
        self.renderer = Renderer(scene, self.config.rig)
        self.observation_space = _observation_space(self.config.rig, scene.bounds)
        if self.config.action_space == "vlnce":
            self.action_space = spaces.Discrete(4)
        else:
            self.action_space = spaces.Box(
                low=np.array([-np.pi, 0.0, 0.0], np.float32),
                high=np.array([np.pi, self.config.polar_max_forward_m, 1.0], np.float32),
            )
        self.episode: Episode | None = None
        self.pose = Pose(np.zeros(3), 0.0)
        self.steps = 0
        self.collisions = 0
        self.stopped = False
        self._views: dict[str, View] = {}

    # gymnasium API ---------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[dict[str, Any], dict[str, Any]]:
        super().reset(seed=seed)
        options = options or {}
        self.episode = options.get("episode")
        if self.episode is not None:
            self.pose = self._checked_start(self.episode)
        elif "pose" in options:
            self.pose = self._checked_pose(options["pose"], "options['pose']")
        else:
            start = self.navmesh.sample_navigable_point(self.np_random)
            self.pose = Pose(start, float(self.np_random.uniform(-np.pi, np.pi)))
        self.steps = 0
        self.collisions = 0
        self.stopped = False
        return self._observe(), self._info(collided=False)

    def step(self, action: Any) -> tuple[dict[str, Any], float, bool, bool, dict[str, Any]]:
        if self.stopped:
            raise SimulatorError("step() after STOP: call reset() to start a new episode")
        before = self.distance_to_goal()
        if self.config.action_space == "vlnce":
            act = _as_vlnce(action)
            self.stopped = act is VlnceAction.STOP
            self.pose, collided = apply_vlnce(self.navmesh, self.pose, act, self.config.forward_step_m,
                                              self.config.turn_angle_deg)
        else:
            polar = _as_polar(action)
            self.stopped = polar.stop
            self.pose, collided = apply_polar(self.navmesh, self.pose, polar, self.config.polar_max_forward_m,
                                              self.config.polar_substep_m)
        self.steps += 1
        self.collisions += int(collided)
        after = self.distance_to_goal()
        reward = float(before - after) if np.isfinite(before) and np.isfinite(after) else 0.0
        truncated = not self.stopped and self.steps >= self.config.max_steps
        return self._observe(), reward, self.stopped, truncated, self._info(collided)

    def render(self) -> np.ndarray:
        """The front (first) camera's RGB of the current step."""
        return self._views[self.config.rig.cameras[0].name].rgb

    # typed access -------------------------------------------------------------------------------
    def typed_observation(self) -> Observation:
        """The current step as an `Observation` (views with camera poses, agent pose)."""
        return Observation(views=dict(self._views), pose=self.pose, step=self.steps)

    def distance_to_goal(self) -> float:
        """Geodesic distance (m) from the agent to the nearest goal; inf without goals."""
        if self.episode is None or not self.episode.goals:
            return float("inf")
        return min(self.navmesh.geodesic_distance(self.pose.position, g.position) for g in self.episode.goals)

    # internals ----------------------------------------------------------------------------------
    def _observe(self) -> dict[str, Any]:
        self._views = self.renderer.render(self.pose)
        return {
            "rgb": {k: v.rgb for k, v in self._views.items()},
            "depth": {k: v.depth[..., None] for k, v in self._views.items()},
            "instance": {k: v.instance[..., None] for k, v in self._views.items() if v.instance is not None},
            "position": self.pose.position.astype(np.float32),
            "yaw": np.array([self.pose.yaw], dtype=np.float32),
        }

    def _info(self, collided: bool) -> dict[str, Any]:
        return {
            "collided": bool(collided),
            "collisions": self.collisions,
            "steps": self.steps,
            "position": self.pose.position.copy(),
            "yaw": self.pose.yaw,
            "stopped": self.stopped,
            "distance_to_goal": self.distance_to_goal(),
        }

    def _checked_pose(self, pose: Any, where: str, file_frame: bool = False) -> Pose:
        """`pose` snapped onto the navmesh; an error names it in the frame it was given in (an
        episode file's: habitat's y-up; the Python API's: internal z-up)."""
        if not isinstance(pose, Pose):
            raise SimulatorError(f"{where} must be an hsgm.types.Pose, got {type(pose).__name__}")
        if not (np.all(np.isfinite(pose.position)) and np.isfinite(pose.yaw)):
            raise SimulatorError(f"{where} is not finite: position {pose.position.tolist()}, yaw {pose.yaw}")
        if not self.navmesh.is_navigable(pose.position, self.config.start_tolerance_m):
            shown = internal_to_habitat(pose.position) if file_frame else pose.position
            frame = "habitat frame, y up" if file_frame else "internal frame, z up"
            raise SimulatorError(
                f"{where} {(np.round(shown, 3) + 0.0).tolist()} ({frame}) is off the navigable surface of scene "
                f"'{self.scene.name}'; pick a point on the floor (hsgm scene info shows the navigable area)"
            )
        return Pose(self.navmesh.snap_point(pose.position), pose.yaw)

    def _checked_start(self, episode: Episode) -> Pose:
        where = f"episode {episode.episode_id}: field 'start_position'"
        return self._checked_pose(episode.start_pose, where, file_frame=True)


def _observation_space(rig: CameraRig, bounds: np.ndarray) -> spaces.Dict:
    def per_camera(make: Any) -> spaces.Dict:
        return spaces.Dict({c.name: make(c) for c in rig.cameras})

    return spaces.Dict({
        "rgb": per_camera(lambda c: spaces.Box(0, 255, (c.height, c.width, 3), np.uint8)),
        "depth": per_camera(lambda c: spaces.Box(0.0, c.max_depth_m, (c.height, c.width, 1), np.float32)),
        "instance": per_camera(lambda c: spaces.Box(-1, np.iinfo(np.int32).max, (c.height, c.width, 1), np.int32)),
        "position": spaces.Box((bounds[0] - 1.0).astype(np.float32), (bounds[1] + 1.0).astype(np.float32), (3,), np.float32),
        "yaw": spaces.Box(-np.pi, np.pi, (1,), np.float32),
    })


def _as_vlnce(action: Any) -> VlnceAction:
    try:
        return VlnceAction(int(np.asarray(action).reshape(())))
    except (ValueError, TypeError) as exc:
        raise SimulatorError(
            f"unknown action {action!r} for the 'vlnce' action space; use 0 STOP, 1 MOVE_FORWARD, 2 TURN_LEFT, 3 TURN_RIGHT"
        ) from exc


def _as_polar(action: Any) -> PolarAction:
    if isinstance(action, PolarAction):
        return action
    try:
        a = np.asarray(action, dtype=np.float64).reshape(3)
    except (ValueError, TypeError) as exc:
        raise SimulatorError(
            f"unknown action {action!r} for the 'polar' action space; give a PolarAction or [turn_rad, forward_m, stop]"
        ) from exc
    return PolarAction(turn_rad=float(a[0]), forward_m=float(a[1]), stop=bool(a[2] >= 0.5))
