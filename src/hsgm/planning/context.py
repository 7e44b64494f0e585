"""What a planner is asked (`AgentTask`), sees at a decision (`DecisionContext`) and answers (`Decision`).

Only what a robot could know: the instruction, its observations and its own map. Nothing
from the simulator (reference path, goal, geodesic distance) passes through here; the
oracle gets those from the evaluator through its factory (`hsgm.planning.oracle.PrivilegedInfo`).
Positions are internal world frame (z up, metres); images are H x W x 3 uint8 sRGB arrays.
"""

from __future__ import annotations

import enum
import re
from dataclasses import dataclass, field
from typing import Literal, Protocol

import numpy as np
import numpy.typing as npt

from hsgm.errors import PlannerError
from hsgm.mapping.layers import GeometricLayer, SemanticLayer, Waypoint
from hsgm.planning.subtasks import Subtask
from hsgm.types import FloatArray, Pose

TaskKind = Literal["vln", "objectnav"]
Image = npt.NDArray[np.uint8]
OBJECTNAV_TEMPLATE = "Navigate to the target object {object} and get as close to it as possible."  # the paper's


@dataclass(frozen=True)
class AgentTask:
    """What an episode asks the agent and its planner."""

    instruction: str
    kind: TaskKind = "vln"
    object_goal: str | None = None  # ObjectNav target category (mpcat40 name)
    language: str = "en-US"
    episode_id: str = ""
    goal_radius: float = 3.0  # success radius of the task (m): VLN-CE 3 m; ObjectNav its success distance
    max_steps: int | None = None  # the episode's step cap, when the evaluator has one (planners may budget by it)

    @staticmethod
    def objectnav(category: str, **kwargs: object) -> AgentTask:
        """The paper's ObjectNav template instruction for `category`."""
        text = OBJECTNAV_TEMPLATE.format(object=category.replace("_", " "))
        return AgentTask(text, kind="objectnav", object_goal=category, **kwargs)  # type: ignore[arg-type]


class ActionKind(str, enum.Enum):
    """The planner's high-level action space: a waypoint id, a turn (90/90/180 deg) or STOP."""

    WAYPOINT = "waypoint"
    LEFT = "LEFT"
    RIGHT = "RIGHT"
    AROUND = "AROUND"
    STOP = "STOP"


_WORDS = {
    "left": ActionKind.LEFT, "turn_left": ActionKind.LEFT, "turn left": ActionKind.LEFT,
    "right": ActionKind.RIGHT, "turn_right": ActionKind.RIGHT, "turn right": ActionKind.RIGHT,
    "around": ActionKind.AROUND, "turn_around": ActionKind.AROUND, "turn around": ActionKind.AROUND,
    "stop": ActionKind.STOP,
}  # fmt: skip


@dataclass(frozen=True)
class PlannerAction:
    """One high-level action; `waypoint` is the local waypoint id (1..K) for WAYPOINT."""

    kind: ActionKind
    waypoint: int | None = None

    def __post_init__(self) -> None:
        if (self.kind is ActionKind.WAYPOINT) != (self.waypoint is not None):
            raise PlannerError(f"PlannerAction {self.kind}: a waypoint id goes with WAYPOINT only")

    @classmethod
    def to_waypoint(cls, k: int) -> PlannerAction:
        return cls(ActionKind.WAYPOINT, int(k))

    @classmethod
    def of(cls, kind: ActionKind) -> PlannerAction:
        return cls(kind)

    @property
    def label(self) -> str:
        """The action as the planner writes it: "3", "LEFT", "RIGHT", "AROUND" or "STOP"."""
        return str(self.waypoint) if self.kind is ActionKind.WAYPOINT else self.kind.value

    @classmethod
    def parse(cls, value: object) -> PlannerAction | None:
        """Read "3", 3, "waypoint 3", "LEFT", "turn left", "STOP" ...; None when unreadable."""
        if isinstance(value, bool):
            return None
        if isinstance(value, int):
            return cls.to_waypoint(value)
        if not isinstance(value, str):
            return None
        text = value.strip().strip("\"'`.*[]()").strip().lower()
        if text in _WORDS:
            return cls(_WORDS[text])
        m = re.fullmatch(r"(?:waypoint|wp|point|node|id)?\s*#?\s*(\d+)", text)
        if m:
            return cls.to_waypoint(int(m.group(1)))
        return None


STOP = PlannerAction(ActionKind.STOP)
LEFT = PlannerAction(ActionKind.LEFT)
RIGHT = PlannerAction(ActionKind.RIGHT)
AROUND = PlannerAction(ActionKind.AROUND)
TURNS = (LEFT, RIGHT, AROUND)


@dataclass(frozen=True)
class HistoryEntry:
    """One earlier decision: the subtask it served, a short text (plan / thought) and its action."""

    subtask_index: int
    text: str
    action: PlannerAction
    position: FloatArray | None = None  # agent position when it was decided (world, m)


@dataclass(frozen=True)
class DecisionImages:
    """The visual prompts: front view with waypoint ids drawn, left / right views, the BEV."""

    front: Image | None = None
    left: Image | None = None
    right: Image | None = None
    bev: Image | None = None

    def named(self) -> list[tuple[str, Image]]:
        """The present images in prompt order (front, left, right, bev)."""
        pairs = [("front", self.front), ("left", self.left), ("right", self.right), ("bev", self.bev)]
        return [(n, im) for n, im in pairs if im is not None]


def _empty3() -> FloatArray:
    return np.zeros((0, 3))


@dataclass(frozen=True)
class DecisionContext:
    """Everything a planner may use at one decision (world frame, m, rad): the task, the
    agent's observations and map, its history; nothing from the simulator.
    `legal_actions` defaults to the waypoint ids plus LEFT, RIGHT, AROUND and STOP.
    """

    instruction: str
    pose: Pose
    subtask: Subtask
    subtask_index: int = 0
    subtask_count: int = 1
    subtasks: tuple[Subtask, ...] = ()  # all subtasks in order (for look-ahead)
    history: tuple[HistoryEntry, ...] = ()
    waypoints: tuple[Waypoint, ...] = ()
    semantic: SemanticLayer = field(default_factory=SemanticLayer)
    floor_index: int = 0
    geometric: GeometricLayer | None = None  # the active floor's geometric layer (frontiers), when known
    images: DecisionImages = field(default_factory=DecisionImages)
    task: TaskKind = "vln"
    object_goal: str | None = None  # ObjectNav target category (mpcat40 name)
    language: str = "en-US"
    trajectory: FloatArray = field(default_factory=_empty3)  # past agent positions (N, 3)
    subtask_start: FloatArray | None = None  # where the current subtask began (P_{k-1} or start)
    subtask_steps: int = 0  # agent steps spent in the current subtask
    stop_pending: bool = False  # the final subtask got one STOP that awaits confirmation
    legal: tuple[PlannerAction, ...] = ()
    goal_radius: float = 3.0  # the task's success radius (m)
    episode_id: str | None = None
    step: int = 0  # agent steps taken so far in the episode
    max_steps: int | None = None  # the episode's step cap, when known

    @property
    def legal_actions(self) -> tuple[PlannerAction, ...]:
        if self.legal:
            return self.legal
        return (*(PlannerAction.to_waypoint(w.id) for w in self.waypoints), *TURNS, STOP)

    @property
    def is_final_subtask(self) -> bool:
        return self.subtask_index >= self.subtask_count - 1

    def waypoint(self, k: int) -> Waypoint | None:
        return next((w for w in self.waypoints if w.id == k), None)

    def waypoint_positions(self) -> FloatArray:
        """(K, 3) positions of the local waypoints, in `waypoints` order."""
        if not self.waypoints:
            return np.zeros((0, 3))
        return np.stack([np.asarray(w.position, dtype=np.float64) for w in self.waypoints])


@dataclass(frozen=True)
class Decision:
    """A planner's answer: the action, its structured chain of thought and its accounting."""

    action: PlannerAction
    movement: str = ""
    observation: str = ""
    thought: str = ""
    plan: str = ""
    raw_text: str = ""
    prompt_tokens: int = 0
    completion_tokens: int = 0
    cost_usd: float = 0.0
    fallback: bool = False
    fallback_reason: str | None = None
    latency_s: float = 0.0
    requests: int = 0  # HTTP requests sent for this decision (0 when cached or local)
    cached: bool = False

    @property
    def summary(self) -> str:
        """A short text for the next decisions' history: plan, else thought, else the action."""
        return self.plan or self.thought or f"action {self.action.label}"


class Planner(Protocol):
    """A high-level planner: reset per episode, decomposes the instruction once, then decides at each
    decision step. Per-episode state lives in the planner's own state object, renewed by `reset`."""

    def reset(self, task: AgentTask) -> None: ...

    def decompose(self, instruction: str) -> list[Subtask]: ...

    def decide(self, ctx: DecisionContext) -> Decision: ...
