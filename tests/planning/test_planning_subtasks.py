"""The subtask state machine: STOP advances, two STOPs end the last subtask, backtracking."""

from __future__ import annotations

import numpy as np
import pytest

from hsgm.errors import ConfigError
from hsgm.planning import (
    StopOutcome,
    Subtask,
    SubtaskStatus,
    SubtaskTracker,
    TrackerConfig,
)
from hsgm.types import Pose

START = Pose(np.array([1.0, 2.0, 0.0]), 0.0)


def tracker(n: int = 3, **cfg: int) -> SubtaskTracker:
    return SubtaskTracker(tuple(Subtask(f"s{i}") for i in range(n)), START, TrackerConfig(**cfg))


def at(x: float) -> Pose:
    return Pose(np.array([x, 0.0, 0.0]), 0.0)


def test_stop_advances_and_records_end_pose() -> None:
    t = tracker(3)
    assert t.statuses() == [SubtaskStatus.IN_PROGRESS, SubtaskStatus.PENDING, SubtaskStatus.PENDING]
    assert t.on_stop(at(4.0)) is StopOutcome.SUBTASK_DONE
    assert t.current is not None and t.current.text == "s1"
    assert t.statuses() == [SubtaskStatus.DONE, SubtaskStatus.IN_PROGRESS, SubtaskStatus.PENDING]
    np.testing.assert_allclose(t.end_positions[0], [4.0, 0.0, 0.0])


def test_final_subtask_needs_two_consecutive_stops() -> None:
    t = tracker(2)
    t.on_stop(at(1.0))
    assert t.on_stop(at(2.0)) is StopOutcome.CONFIRM
    assert t.stop_pending and not t.finished
    t.on_action()  # a move in between: the first STOP no longer counts
    assert not t.stop_pending
    assert t.on_stop(at(3.0)) is StopOutcome.CONFIRM
    assert t.on_stop(at(3.0)) is StopOutcome.EPISODE_DONE
    assert t.finished and t.current is None
    assert t.statuses() == [SubtaskStatus.DONE, SubtaskStatus.DONE]


def test_backtrack_after_step_limit_then_recovery() -> None:
    t = tracker(3, step_limit=5, retries=1)
    t.on_stop(at(4.0))  # P1 = (4, 0, 0)
    assert all(t.on_step() is None for _ in range(5))
    req = t.on_step()
    assert req is not None and req.subtask_index == 1 and req.attempt == 1
    np.testing.assert_allclose(req.target, [4.0, 0.0, 0.0])
    assert t.triggers == 1 and t.steps_in_subtask == 0
    t.on_stop(at(6.0))  # retried subtask completed: a recovery
    assert t.recoveries == 1 and t.index == 2


def test_first_subtask_backtracks_to_start_and_gives_up_after_retries() -> None:
    t = tracker(2, step_limit=2, retries=1)
    for _ in range(2):
        t.on_step()
    req = t.on_step()
    assert req is not None
    np.testing.assert_allclose(req.target, START.position)
    for _ in range(3):
        assert t.on_step() is None
    assert t.index == 1 and t.skipped == 1 and t.recoveries == 0  # given up, not recovered
    for _ in range(10):  # the final subtask is never skipped
        t.on_step()
    assert t.index == 1 and not t.finished


def test_bad_configuration_is_refused() -> None:
    with pytest.raises(ConfigError):
        SubtaskTracker((), START)
    with pytest.raises(ConfigError):
        tracker(2, step_limit=0)
