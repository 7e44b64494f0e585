"""A reusable contract check for navigation backends, in the spirit of gymnasium's `check_env`.

Any backend that claims to be an hsgm simulator (ours, a habitat-sim adapter, a
robot bridge) must pass `check_navigation_env(env)`: gymnasium's own checker plus
the motion semantics the agent and the metrics rely on.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hsgm.types import VlnceAction


class ContractError(AssertionError):
    """A backend broke the navigation-environment contract."""


def _require(condition: bool, message: str) -> None:
    if not condition:
        raise ContractError(message)


def check_navigation_env(env: Any, open_space_options: dict[str, Any] | None = None,
                         forward_m: float = 0.25, turn_deg: float = 15.0) -> None:
    """Raise `ContractError` unless `env` behaves as a VLN-CE navigation environment.

    `open_space_options` are reset options that put the agent where 4 forward steps
    are free of obstacles (e.g. {"pose": Pose(...)}).
    """
    from gymnasium.utils.env_checker import check_env

    check_env(env, skip_render_check=True)
    obs, info = env.reset(seed=3, options=open_space_options)
    _require(env.observation_space.contains(obs), "reset() observation is outside observation_space")
    for key in ("collided", "position", "yaw", "steps"):
        _require(key in info, f"info lacks '{key}'")
    start, yaw0 = np.asarray(info["position"], float), float(info["yaw"])
    for _ in range(4):
        obs, _, terminated, truncated, info = env.step(VlnceAction.MOVE_FORWARD)
        _require(not terminated and not truncated, "MOVE_FORWARD ended the episode")
    moved = float(np.linalg.norm(np.asarray(info["position"], float) - start))
    _require(abs(moved - 4 * forward_m) < 1e-3, f"4 x MOVE_FORWARD moved {moved:.4f} m, expected {4 * forward_m:.2f} m")
    for _ in range(round(360 / turn_deg)):
        obs, *_ , info = env.step(VlnceAction.TURN_LEFT)
    dyaw = (float(info["yaw"]) - yaw0 + np.pi) % (2 * np.pi) - np.pi
    _require(abs(dyaw) < 1e-6, f"a full turn of TURN_LEFT changed the heading by {dyaw:.2e} rad")
    _require(info["steps"] == 4 + round(360 / turn_deg), "info['steps'] does not count the steps taken")
    _, _, terminated, _, info = env.step(VlnceAction.STOP)
    _require(bool(terminated), "STOP did not terminate the episode")
