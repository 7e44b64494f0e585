"""Stuck detection over a window of forward-moving steps."""

from __future__ import annotations

import numpy as np
import pytest

from hsgm.control.config import StuckConfig
from hsgm.control.stuck import StuckDetector


def test_triggers_after_eight_steps_of_little_movement_and_clears() -> None:
    s = StuckDetector()  # < 0.2 m in 8 steps
    p = np.zeros(3)
    for k in range(8):
        assert not s.update(p + np.array([0.01 * k, 0.0, 0.0]))  # window not full yet
    assert s.update(p + np.array([0.08, 0.0, 0.0]))  # 9 positions = 8 steps, 0.08 m net
    assert s.displacement == pytest.approx(0.08)
    for k in range(1, 4):
        s.update(p + np.array([0.08 + 0.1 * k, 0.0, 0.0]))
    assert not s.is_stuck  # the last 8 steps now span 0.33 m


def test_oscillating_is_stuck_and_turning_is_ignored() -> None:
    s = StuckDetector(StuckConfig(window_steps=4, min_displacement_m=0.2))
    for k in range(5):
        s.update(np.array([0.5 * (k % 2), 0.0, 0.0]))  # back and forth 0.5 m
    assert s.is_stuck
    t = StuckDetector()
    t.update(np.zeros(3))
    for _ in range(24):
        assert not t.update(np.zeros(3), moved_forward=False)  # turning on the spot
    t.reset()
    assert t.displacement == float("inf")


def test_stuck_config_is_checked() -> None:
    from hsgm.errors import ConfigError

    with pytest.raises(ConfigError):
        StuckConfig(window_steps=1)
