"""HSGMAgent: perception -> mapping -> decision -> control, one `act` per environment step.

Each step segments the views (IS) and updates the map (PU). While an A* path or a
queued turn is being followed the planner is not called ("follow" steps); otherwise
the agent updates the waypoint graph and the local waypoints (WG), draws the BEV and
the front overlay (BR), asks the planner (VQ) and plans the path to the chosen
waypoint (PP) ("decision" steps). The agent knows nothing about the simulator: it
reads `Observation`s (images, camera poses, the base pose), so the same code runs
on habitat-sim or a robot. World frame z-up, metres, radians.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import replace

import numpy as np

from hsgm.agent.config import AgentConfig
from hsgm.agent.records import DecisionRecord, StepRecord
from hsgm.agent.views import nav_points_in_views
from hsgm.control.follower import FollowStatus, PathFollower
from hsgm.control.straight import StraightLineController
from hsgm.control.stuck import StuckDetector
from hsgm.errors import PlannerError
from hsgm.mapping.bev import rasterize_bev
from hsgm.mapping.history import History
from hsgm.mapping.hsgm_map import HSGMMap
from hsgm.mapping.layers import GeometricLayer, Waypoint
from hsgm.mapping.local_waypoints import local_waypoints
from hsgm.mapping.overlay import overlay_view
from hsgm.mapping.waypoint_graph import WaypointGraph
from hsgm.perception.base import Segmenter
from hsgm.planning.context import (
    AROUND,
    LEFT,
    RIGHT,
    STOP,
    ActionKind,
    AgentTask,
    Decision,
    DecisionContext,
    DecisionImages,
    HistoryEntry,
    Planner,
    PlannerAction,
)
from hsgm.planning.subtasks import StopOutcome, Subtask, SubtaskTracker
from hsgm.types import Action, FloatArray, InstanceMask, Observation, PolarAction, Pose, VlnceAction


class HSGMAgent:
    """The paper's agent. `reset(task)` once per episode, then `act(observation)` every step."""

    def __init__(self, config: AgentConfig, planner: Planner, segmenter: Segmenter) -> None:
        self.config = config
        self.planner = planner
        self.segmenter = segmenter
        self.task = AgentTask("")
        self.records: list[StepRecord] = []
        self.subtasks: tuple[Subtask, ...] = ()
        self.done = False
        self.tracker: SubtaskTracker | None = None
        self._last_forward = False
        self._reset_state()

    # ----------------------------------------------------------------------------- episode API
    def reset(self, task: AgentTask | str) -> None:
        """Start an episode: fresh map, graph and history; decompose the instruction (ID)."""
        self.task = task if isinstance(task, AgentTask) else AgentTask(task)
        self._reset_state()
        self.planner.reset(self.task)
        t0 = time.perf_counter()
        if self.config.subtasks and self.task.kind == "vln":
            self.subtasks = tuple(self.planner.decompose(self.task.instruction))
        else:
            self.subtasks = (self._whole_instruction(),)
        if not self.subtasks:
            self.subtasks = (self._whole_instruction(),)
        self._id_ms = (time.perf_counter() - t0) * 1e3

    def act(self, observation: Observation) -> Action:
        """The next primitive action for the environment's action space."""
        if self.done:
            return self._stop_action()
        timings: dict[str, float] = {}
        if not self.records:
            timings["ID"] = self._id_ms
        step_t0 = time.perf_counter()
        pose = observation.pose
        collided = self._collided_since_last(pose)
        with _timed(timings, "IS"):
            masks = self._segment(observation)
        with _timed(timings, "PU"):
            self.map.update(observation, masks)
            self._collect_dirty()
        self.history.record(pose)
        stuck = self.stuck.update(pose.position, moved_forward=self._last_forward)
        if self.tracker is None:
            self.tracker = SubtaskTracker(self.subtasks, pose, self.config.tracker)
        self._maybe_backtrack(pose, timings)
        decisions: list[DecisionRecord] = []
        action = self._follow(pose, collided)
        kind = "follow"
        if action is None:
            kind = "decision"
            action = self._decide(observation, timings, decisions)
        timings["decision_step" if kind == "decision" else "follow_step"] = (time.perf_counter() - step_t0) * 1e3
        self._remember(pose, action)
        self.records.append(StepRecord(
            step=len(self.records), position=pose.position.copy(), yaw=pose.yaw, action=_label(action), kind=kind,
            floor=self.map.active_floor, subtask_index=self.tracker.index, timings_ms=timings,
            decisions=tuple(decisions), tokens=sum(d.decision.prompt_tokens + d.decision.completion_tokens
                                                   for d in decisions), stuck=stuck,
        ))
        return action

    # ----------------------------------------------------------------------------- statistics
    @property
    def backtrack_triggers(self) -> int:
        return self.tracker.triggers if self.tracker else 0

    @property
    def backtrack_recoveries(self) -> int:
        return self.tracker.recoveries if self.tracker else 0

    def subtask_statuses(self) -> list[str]:
        if self.tracker is None:
            return ["pending"] * len(self.subtasks)
        return [s.value for s in self.tracker.statuses()]

    def subtask_ends(self) -> list[FloatArray]:
        return [] if self.tracker is None else [p.copy() for p in self.tracker.end_positions]

    # ----------------------------------------------------------------------------- internals
    def _reset_state(self) -> None:
        cfg = self.config
        self.map = HSGMMap(cfg.map)
        self.graph = WaypointGraph(cfg.decision.graph)
        self.history = History(cfg.decision.history)
        self.stuck = StuckDetector(cfg.control.stuck)
        self.follower: PathFollower | StraightLineController
        if cfg.control.controller == "straight":
            self.follower = StraightLineController(cfg.control.follower)
        else:
            self.follower = PathFollower(self.graph, cfg.control.follower, cfg.control.astar)
        self.tracker = None
        self.records = []
        self.done = False
        self._queue: list[Action] = []
        self._dirty: list[FloatArray] = []
        self._decision_history: list[HistoryEntry] = []
        self._last_pose: Pose | None = None
        self._last_forward = False
        self._last_forward_m = 0.0
        self._backtracking = False
        self._waypoints: tuple[Waypoint, ...] = ()
        self._id_ms = 0.0

    def _whole_instruction(self) -> Subtask:
        from hsgm.planning.parse import parse_directives

        text = self.task.instruction
        return Subtask(text=text, directives=tuple(parse_directives(text)), span=(0, len(text)))

    def _segment(self, observation: Observation) -> list[InstanceMask]:
        masks: list[InstanceMask] = []
        for view in observation.views.values():
            masks.extend(self.segmenter.segment(view))
        return masks

    def _collect_dirty(self) -> None:
        dirty = self.map.geometric().dirty_points
        if len(dirty):
            self._dirty.append(dirty)

    def _graph_layer(self) -> GeometricLayer:
        """The active floor's layer, with every voxel dirtied since the last graph update."""
        layer = self.map.geometric()
        if self._dirty:
            layer = replace(layer, dirty_points=np.concatenate(self._dirty))
        self._dirty = []
        return layer

    def _update_graph(self) -> GeometricLayer:
        layer = self._graph_layer()
        self.graph.update(layer)
        return layer

    def _collided_since_last(self, pose: Pose) -> bool:
        """A forward move that covered less than `collision_ratio` of its length hit something."""
        if self._last_pose is None or not self._last_forward:
            return False
        moved = float(np.linalg.norm(pose.position[:2] - self._last_pose.position[:2]))
        return moved < self.config.collision_ratio * self._last_forward_m

    def _remember(self, pose: Pose, action: Action) -> None:
        self._last_pose = pose
        motion = self.config.control.follower.motion
        if isinstance(action, PolarAction):
            self._last_forward, self._last_forward_m = action.forward_m > 0 and not action.stop, action.forward_m
        else:
            self._last_forward = action is VlnceAction.MOVE_FORWARD
            self._last_forward_m = motion.forward_step_m
        if (isinstance(action, PolarAction) and action.stop) or action is VlnceAction.STOP:
            self.done = True

    def _maybe_backtrack(self, pose: Pose, timings: dict[str, float]) -> None:
        assert self.tracker is not None
        request = self.tracker.on_step()
        if request is None:
            return
        with _timed(timings, "WG"):
            self._update_graph()
        with _timed(timings, "PP"):
            self._queue.clear()
            self.follower.set_goal(request.target, pose)
        self._backtracking = True

    def _follow(self, pose: Pose, collided: bool) -> Action | None:
        if self._queue:
            return self._queue.pop(0)
        if self.follower.goal is None:
            return None
        action = self.follower.next_action(pose, collided)
        if action is None:
            self.follower.cancel()
            self._backtracking = False
        return action

    # ----------------------------------------------------------------------------- decisions
    def _decide(self, observation: Observation, timings: dict[str, float], out: list[DecisionRecord]) -> Action:
        assert self.tracker is not None
        pose = observation.pose
        with _timed(timings, "WG"):
            layer = self._update_graph()
            self._waypoints = self._local_waypoints(observation, layer)
        with _timed(timings, "BR"):
            images = self._images(observation, layer)
        for _ in range(self.config.max_decisions_per_step):
            if self.tracker.finished:
                return self._finish()
            ctx = self._context(observation, images, layer)
            with _timed(timings, "VQ"):
                decision = self._ask(ctx)
            out.append(DecisionRecord(decision, self.tracker.index, ctx.subtask.text,
                                      np.array([w.position for w in self._waypoints]).reshape(-1, 3),
                                      _kept(images) if self.config.record_images else DecisionImages(),
                                      self._backtracking))
            self._decision_history.append(HistoryEntry(self.tracker.index, decision.summary, decision.action,
                                                       pose.position.copy()))
            action = self._execute(decision.action, pose, timings)
            if action is not None:
                return action
        return self._turn_actions(LEFT)  # nothing moved within the bound: look elsewhere

    def _ask(self, ctx: DecisionContext) -> Decision:
        try:
            return self.planner.decide(ctx)
        except PlannerError:
            raise
        except Exception as exc:  # a planner bug must not look like a navigation failure
            raise PlannerError(f"episode {self.task.episode_id}: planner failed: {type(exc).__name__}: {exc}") from exc

    def _execute(self, chosen: PlannerAction, pose: Pose, timings: dict[str, float]) -> Action | None:
        """Turn a planner action into the first primitive action; None asks the planner again."""
        assert self.tracker is not None
        if chosen.kind is ActionKind.STOP:
            outcome = self.tracker.on_stop(pose)
            if outcome is StopOutcome.EPISODE_DONE:
                return self._finish()
            if outcome is StopOutcome.SUBTASK_DONE:
                self.history.end_subtask(pose)
            return None
        self.tracker.on_action()
        if chosen.kind is ActionKind.WAYPOINT:
            target = next((w for w in self._waypoints if w.id == chosen.waypoint), None)
            if target is None:
                return self._turn_actions(AROUND)
            with _timed(timings, "PP"):
                self.follower.set_goal(target.position, pose)
            action = self.follower.next_action(pose)
            if action is None:
                status = getattr(self.follower, "status", None)
                self.follower.cancel()
                return None if status is FollowStatus.ARRIVED else self._turn_actions(LEFT)
            return action
        return self._turn_actions(chosen)

    def _finish(self) -> Action:
        self.done = True
        self._queue.clear()
        return self._stop_action()

    def _stop_action(self) -> Action:
        return PolarAction(stop=True) if self.config.action_space == "polar" else VlnceAction.STOP

    def _turn_actions(self, turn: PlannerAction) -> Action:
        """Queue the primitive turns of LEFT / RIGHT (turn_deg) or AROUND (2 x turn_deg)."""
        angle = {ActionKind.LEFT: 1.0, ActionKind.RIGHT: -1.0, ActionKind.AROUND: 2.0}[turn.kind] * self.config.turn_deg
        if self.config.action_space == "polar":
            return PolarAction(turn_rad=float(np.deg2rad(angle)), forward_m=0.0)
        step = self.config.control.follower.motion.turn_step_deg
        n = max(1, round(abs(angle) / step))
        prim = VlnceAction.TURN_LEFT if angle > 0 else VlnceAction.TURN_RIGHT
        self._queue = [prim] * (n - 1)
        return prim

    def _local_waypoints(self, observation: Observation, layer: GeometricLayer) -> tuple[Waypoint, ...]:
        reach = self.config.decision.local.max_agent_m + 0.5
        view_nav = nav_points_in_views(layer.nav_points, observation.views.values(), observation.pose.position, reach)
        wps = local_waypoints(view_nav, layer, observation.pose, self.graph, self.map.semantic(self.map.active_floor),
                              self.config.decision.local)
        return self.history.mark_visited(wps)

    def _images(self, observation: Observation, layer: GeometricLayer) -> DecisionImages:
        wanted = set(self.config.decision_images)
        views = observation.views
        front = overlay_view(views["front"], self._waypoints, self.config.overlay) if "front" in views and "front" in wanted else None
        bev = None
        if "bev" in wanted:
            dec = self.history.snapshot(self._waypoints, observation.pose)
            bev = rasterize_bev(layer, self.map.semantic(self.map.active_floor), dec, self.config.bev,
                                observation.pose).image
        side = {n: views[n].rgb for n in ("left", "right") if n in views and n in wanted}
        return DecisionImages(front=front, left=side.get("left"), right=side.get("right"), bev=bev)

    def _context(
        self, observation: Observation, images: DecisionImages, layer: GeometricLayer | None = None
    ) -> DecisionContext:
        assert self.tracker is not None and self.tracker.current is not None
        task = self.task
        legal = (*tuple(PlannerAction.to_waypoint(w.id) for w in self._waypoints), LEFT, RIGHT, AROUND, STOP)
        return DecisionContext(
            instruction=task.instruction, pose=observation.pose, subtask=self.tracker.current,
            subtask_index=self.tracker.index, subtask_count=len(self.subtasks), subtasks=self.subtasks,
            history=tuple(self._decision_history), waypoints=self._waypoints,
            semantic=self.map.semantic(), floor_index=self.map.active_floor, geometric=layer, images=images,
            task=task.kind,
            object_goal=task.object_goal, language=task.language, trajectory=self.history.trajectory,
            subtask_start=self.tracker.anchor(), subtask_steps=self.tracker.steps_in_subtask,
            stop_pending=self.tracker.stop_pending, legal=legal, goal_radius=task.goal_radius,
            episode_id=task.episode_id,
            step=len(self.records), max_steps=task.max_steps,
        )


def _kept(images: DecisionImages) -> DecisionImages:
    """What a step record keeps of a decision's images: the front overlay and the BEV (reports)."""
    return DecisionImages(front=images.front, bev=images.bev)


def _label(action: Action) -> str:
    if isinstance(action, PolarAction):
        return "STOP" if action.stop else f"polar({action.turn_rad:.2f},{action.forward_m:.2f})"
    return VlnceAction(action).name


@contextmanager
def _timed(timings: dict[str, float], key: str) -> Iterator[None]:
    t0 = time.perf_counter()
    try:
        yield
    finally:
        timings[key] = timings.get(key, 0.0) + (time.perf_counter() - t0) * 1e3
