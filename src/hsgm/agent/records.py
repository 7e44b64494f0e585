"""What the agent records per step (the report and the metrics read these)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from hsgm.planning.context import Decision, DecisionImages
from hsgm.types import FloatArray

MODULES = ("ID", "IS", "PU", "WG", "BR", "VQ", "PP")


@dataclass(frozen=True)
class DecisionRecord:
    """One planner decision with what the planner saw (images, waypoints) and the subtask it served."""

    decision: Decision
    subtask_index: int
    subtask_text: str
    waypoints: FloatArray  # (K, 3) local waypoint positions offered, world frame
    images: DecisionImages  # front with ids, left, right, BEV
    backtracking: bool = False


@dataclass(frozen=True)
class StepRecord:
    """One agent step: pose before acting, the action, timings (ms) by module, tokens."""

    step: int
    position: FloatArray  # world frame, m
    yaw: float
    action: str  # primitive action label, e.g. "MOVE_FORWARD" or "polar(0.52, 1.00)"
    kind: str  # "decision" (the planner was asked) or "follow" (A* path following)
    floor: int
    subtask_index: int
    timings_ms: Mapping[str, float] = field(default_factory=dict)
    decisions: tuple[DecisionRecord, ...] = ()  # usually 0 or 1; STOP confirmations add more
    tokens: int = 0
    stuck: bool = False
