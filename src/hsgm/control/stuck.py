"""Stuck detection: the agent moved too little over its last few forward-moving steps.

Positions are world metres. Only steps that asked to move forward count, so turning on
the spot (e.g. the 12 turns of a VLN-CE "turn around") is never taken for being stuck.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from hsgm.control.config import StuckConfig
from hsgm.types import FloatArray


class StuckDetector:
    """Stuck when the net displacement over `window_steps` steps is < `min_displacement_m`."""

    def __init__(self, config: StuckConfig | None = None) -> None:
        self.config = config or StuckConfig()
        self._window: deque[FloatArray] = deque(maxlen=self.config.window_steps + 1)

    def reset(self) -> None:
        self._window.clear()

    def update(self, position: FloatArray, moved_forward: bool = True) -> bool:
        """Record the position after a step; returns `is_stuck`. Steps with
        `moved_forward=False` (pure turns) are ignored."""
        if moved_forward:
            self._window.append(np.asarray(position, dtype=np.float64).reshape(3).copy())
        return self.is_stuck

    @property
    def displacement(self) -> float:
        """Net displacement (m) between the oldest and newest position in the window."""
        if len(self._window) < 2:
            return float("inf")
        return float(np.linalg.norm(self._window[-1] - self._window[0]))

    @property
    def is_stuck(self) -> bool:
        full = len(self._window) == self._window.maxlen
        return full and self.displacement < self.config.min_displacement_m
