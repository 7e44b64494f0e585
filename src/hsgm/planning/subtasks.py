"""Subtasks, their motion directives, and the progress state machine (pending / in_progress / done).

Positions are internal world frame (z up, metres). A `Directive` and a `Subtask` keep the exact
span of the instruction they came from (`text == instruction[span[0]:span[1]]`).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np

from hsgm.errors import ConfigError
from hsgm.types import FloatArray, Pose


class DirectiveKind(str, enum.Enum):
    """What one motion directive asks for."""

    TURN_LEFT = "turn_left"
    TURN_RIGHT = "turn_right"
    TURN_AROUND = "turn_around"
    GO_STRAIGHT = "go_straight"
    GO_UP_STAIRS = "go_up_stairs"
    GO_DOWN_STAIRS = "go_down_stairs"
    ENTER_ROOM = "enter_room"
    EXIT_ROOM = "exit_room"
    GO_THROUGH = "go_through"
    PASS = "pass"
    GO_TO = "go_to"
    STOP_AT = "stop_at"
    STOP_NEAR = "stop_near"


TURN_KINDS = frozenset({DirectiveKind.TURN_LEFT, DirectiveKind.TURN_RIGHT, DirectiveKind.TURN_AROUND})
STOP_KINDS = frozenset({DirectiveKind.STOP_AT, DirectiveKind.STOP_NEAR})


@dataclass(frozen=True)
class Directive:
    """One motion directive: its kind, the grounded landmark / room, and its instruction span.

    `landmark` is an mpcat40 category (e.g. "sofa"), `room` a room type (e.g. "kitchen"),
    `qualifier` a colour name or other modifier ("gray"); `span` are character offsets into the
    instruction the directive was parsed from.
    """

    kind: DirectiveKind
    text: str
    span: tuple[int, int]
    landmark: str | None = None
    room: str | None = None
    qualifier: str | None = None

    @property
    def target(self) -> str | None:
        """The landmark category, else the room type, else None."""
        return self.landmark or self.room


@dataclass(frozen=True)
class Subtask:
    """One ordered subtask: an exact span of the instruction and its (<= 3) directives."""

    text: str
    directives: tuple[Directive, ...] = ()
    span: tuple[int, int] = (0, 0)
    end_state: str = ""  # a verifiable end state in words (VLM decomposition), may be empty

    @property
    def final_target(self) -> Directive | None:
        """The last directive that names a landmark or a room (the subtask's end state)."""
        for d in reversed(self.directives):
            if d.target is not None:
                return d
        return None


class SubtaskStatus(str, enum.Enum):
    PENDING = "pending"
    IN_PROGRESS = "in_progress"
    DONE = "done"


class StopOutcome(str, enum.Enum):
    """What a STOP from the planner did."""

    SUBTASK_DONE = "subtask_done"  # a non-final subtask completed; the next one is in progress
    CONFIRM = "confirm"  # first STOP on the final subtask: one more is needed
    EPISODE_DONE = "episode_done"  # the final subtask confirmed: the agent stops


@dataclass(frozen=True)
class TrackerConfig:
    """Subtask manager settings (paper: double STOP on the last subtask; authors: 70-step limit)."""

    step_limit: int = 70  # agent steps in one subtask before backtracking
    retries: int = 1  # backtracking attempts per subtask
    final_stops: int = 2  # consecutive STOPs that end the final subtask


@dataclass(frozen=True)
class BacktrackRequest:
    """Ask the agent to return to `target` (previous subtask's end P_{k-1}, or the start)."""

    subtask_index: int
    target: FloatArray
    attempt: int


@dataclass
class SubtaskTracker:
    """Finite-state progress manager over ordered subtasks.

    Call `on_step()` once per agent step, `on_stop(pose)` when the planner says STOP and
    `on_action()` for any other planner decision (it resets the final-STOP confirmation).
    """

    subtasks: tuple[Subtask, ...]
    start: Pose
    config: TrackerConfig = field(default_factory=TrackerConfig)
    index: int = 0
    steps_in_subtask: int = 0
    end_positions: list[FloatArray] = field(default_factory=list)
    triggers: int = 0
    recoveries: int = 0
    skipped: int = 0
    _stops: int = 0
    _attempts: dict[int, int] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.subtasks:
            raise ConfigError("SubtaskTracker needs at least one subtask: decompose() returned none")
        if self.config.step_limit < 1 or self.config.final_stops < 1 or self.config.retries < 0:
            raise ConfigError(f"TrackerConfig out of range: {self.config}")
        self.subtasks = tuple(self.subtasks)

    @property
    def finished(self) -> bool:
        return self.index >= len(self.subtasks)

    @property
    def current(self) -> Subtask | None:
        """The in-progress subtask, or None once all are done."""
        return None if self.finished else self.subtasks[self.index]

    @property
    def is_final(self) -> bool:
        return self.index == len(self.subtasks) - 1

    @property
    def stop_pending(self) -> bool:
        """True when the final subtask already got a STOP that awaits confirmation."""
        return self._stops > 0

    def statuses(self) -> list[SubtaskStatus]:
        out = []
        for i in range(len(self.subtasks)):
            if i < self.index:
                out.append(SubtaskStatus.DONE)
            elif i == self.index:
                out.append(SubtaskStatus.IN_PROGRESS)
            else:
                out.append(SubtaskStatus.PENDING)
        return out

    def on_stop(self, pose: Pose) -> StopOutcome:
        """Record a planner STOP at `pose`; completes the current subtask (final: when confirmed)."""
        if self.finished:
            return StopOutcome.EPISODE_DONE
        if self.is_final:
            self._stops += 1
            if self._stops < self.config.final_stops:
                return StopOutcome.CONFIRM
        self._complete(pose.position)
        return StopOutcome.EPISODE_DONE if self.finished else StopOutcome.SUBTASK_DONE

    def on_action(self) -> None:
        """A non-STOP decision: a pending final STOP is no longer consecutive."""
        self._stops = 0

    def on_step(self) -> BacktrackRequest | None:
        """Count one agent step; past the step limit return a backtrack request (once per retry).

        When the retries of a non-final subtask are used up it is given up (marked done with the
        previous end point as its end) and counted in `skipped`; the final subtask is never skipped.
        """
        if self.finished:
            return None
        self.steps_in_subtask += 1
        if self.steps_in_subtask <= self.config.step_limit:
            return None
        attempt = self._attempts.get(self.index, 0)
        if attempt < self.config.retries:
            self._attempts[self.index] = attempt + 1
            self.triggers += 1
            self.steps_in_subtask = 0
            self._stops = 0
            return BacktrackRequest(self.index, self.anchor(), attempt + 1)
        if not self.is_final:
            self.skipped += 1
            self._complete(self.anchor(), recovered=False)
        return None

    def anchor(self) -> FloatArray:
        """Where the current subtask began: P_{k-1}, or the episode start."""
        return self.end_positions[-1].copy() if self.end_positions else self.start.position.copy()

    def _complete(self, position: FloatArray, recovered: bool = True) -> None:
        if recovered and self._attempts.get(self.index, 0) > 0:
            self.recoveries += 1
        self.end_positions.append(np.asarray(position, dtype=np.float64).reshape(3).copy())
        self.index += 1
        self.steps_in_subtask = 0
        self._stops = 0
