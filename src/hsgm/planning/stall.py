"""A decision-level progress watch shared by the planners (metres)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class StallWatch:
    """Counts consecutive decisions in which the distance (m) toward one target (`key`) did not
    beat its best by `margin_m`; a new key or a real improvement starts the count again."""

    margin_m: float
    patience: int
    key: object = None
    best: float = np.inf
    count: int = 0

    def update(self, key: object, distance: float) -> bool:
        """Record one decision at `distance`; True once `patience` decisions brought no progress."""
        if key != self.key or distance < self.best - self.margin_m:
            self.key, self.best, self.count = key, distance, 0
            return False
        self.count += 1
        return self.count >= self.patience

    def reset(self) -> None:
        self.key, self.best, self.count = None, np.inf, 0
