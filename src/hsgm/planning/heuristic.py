"""The embedded rule-based planner: no network, no weights (world frame, metres, radians).

VLN: the instruction's landmarks are grounded together as one ordered chain (`chain.py`;
a final instance outside the room the instruction names costs extra, `rooms.py`); once the
chain reaches the final landmark (every landmark still ahead assigned), the agent walks to
that instance and STOPs every remaining subtask within ~1 m of it, where it sees its box.
An instruction that takes the stairs is driven to the flight as soon as it is mapped, and
up (down) it (`_stairs_plan`). Otherwise the agent follows the parsed directives of the
in-progress subtask as direction hints under tight budgets (decisions per directive and per
subtask, steps per subtask); landmarks are grounded to semantic instances (rooms through
their typical objects); a local waypoint is chosen by direction, landmark proximity, novelty
and the walk to the nearest frontier (`frontier.py`); waypoints the follower failed to reach
are not offered again (`stall.FailedChoices`).
ObjectNav: explores the same way until the target category is mapped on this floor (else,
after a budget, takes the mapped stairs, `floors.py`), then goes to it and stops close to it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np

from hsgm.errors import PlannerError
from hsgm.mapping.layers import SemanticInstance
from hsgm.planning.chain import chain_links, match_chain
from hsgm.planning.context import (
    AROUND,
    LEFT,
    RIGHT,
    STOP,
    AgentTask,
    Decision,
    DecisionContext,
    PlannerAction,
)
from hsgm.planning.decompose import decompose
from hsgm.planning.floors import MIN_RISE_M, first_stairs, stair_points_toward, stairs_direction
from hsgm.planning.frontier import FEET_M, FrontierMap, frontier_map, without_visited
from hsgm.planning.goal import FinalGoal, final_goal
from hsgm.planning.grounding import box_distance, box_distances, distances_to_boxes, ground
from hsgm.planning.lexicon import ROOM_OBJECTS
from hsgm.planning.parse import ground_word, looks_english
from hsgm.planning.rooms import instance_room_types, room_map
from hsgm.planning.scoring import ScoreWeights, bearings, explore_scores, novelty, waypoint_scores
from hsgm.planning.stall import FailedChoices, StallWatch
from hsgm.planning.subtasks import STOP_KINDS, TURN_KINDS, Directive, DirectiveKind, Subtask
from hsgm.scenes.categories import STRUCTURE
from hsgm.types import FloatArray

K = DirectiveKind
_TURN_BEARING = {K.TURN_LEFT: np.pi / 2, K.TURN_RIGHT: -np.pi / 2, K.TURN_AROUND: np.pi}
_TURN_ACTION = {K.TURN_LEFT: LEFT, K.TURN_RIGHT: RIGHT, K.TURN_AROUND: AROUND}


@dataclass(frozen=True)
class HeuristicConfig:
    """Thresholds (m, deg) and waypoint-score weights of the rule-based planner."""

    stop_distance_m: float = 1.0  # STOP when the final landmark's box is this close
    reach_distance_m: float = 1.5  # an intermediate landmark counts as reached / passed
    room_distance_m: float = 2.0  # "in the room": this close to one of its typical objects
    straight_distance_m: float = 3.0  # "go straight" / "exit the room" done after this displacement
    give_up_distance_m: float = 8.0  # an ungrounded landmark directive is dropped after this
    lookahead_m: float = 4.0  # an ungrounded directive is done once the next target is this close
    floor_change_m: float = 2.4  # a height change that counts as having taken the stairs (storey ~2.8 m)
    stair_foot_m: float = 0.7  # the first treads of a flight (this far from the floor) are walked to
    back_down_m: float = 0.3  # once up (down) a storey, waypoints this far below (above) lead back
    stairs_end_m: float = 3.0  # a room entered this close to where the stairs were left is the one there
    side_min_deg: float = 30.0  # a waypoint is on the left / right between these bearings
    side_max_deg: float = 150.0
    improve_m: float = 0.25  # a waypoint must bring the target this much closer to be worth it
    max_decisions_per_subtask: int = 4  # a non-final subtask is closed (STOP) after this many
    subtask_step_budget: int = 50  # a non-final subtask is closed after this many agent steps (before backtracking)
    max_ungrounded_decisions: int = 2  # an unseen intermediate landmark / room is dropped after this many
    final_search_steps: int = 420  # an unseen final landmark is searched for until this episode step, then STOP
    final_search_fraction: float = 0.84  # ...or until this fraction of the episode's step cap, when earlier
    stop_margin_steps: int = 15  # heading for the goal: STOP this many steps before the episode's cap
    late_commit_fraction: float = 0.7  # past this fraction of the search, any chain reaching the goal will do
    goal_patience: int = 3  # decisions without getting closer to the goal before settling (STOP)
    final_stop_m: float = 1.0  # STOP this close to the box of the instruction's final landmark
    final_settle_m: float = 2.0  # ...or this close when no waypoint gets closer (success radius: 3 m)
    final_give_up_m: float = 2.0  # ...or this close after `goal_patience` decisions without progress
    stand_consider_m: float = 3.0  # this close to the final landmark, head for its stand point (`_to_stand_point`)
    goal_ring_m: float = 1.6  # the goal may lie this far round the final landmark's box
    stand_cover_m: float = 2.5  # the stand point covers the ring's cells within this walk (success radius: 3 m)
    stand_tolerance_m: float = 0.5  # STOP this close to the stand point
    skip_cost_m: float = 6.0  # the chain's cost (m) of leaving one landmark unassigned
    room_penalty_m: float = 6.0  # the chain's cost (m) of a final landmark outside the room the instruction names
    start_exclude_m: float = 2.5  # an instance this close to the episode start is not the goal (goals lie >= 5 m away)
    objectnav_stop_m: float = 0.7  # ObjectNav: STOP this close to the target's box
    objectnav_settle_m: float = 0.8  # ...or this close when no waypoint gets closer (view points: <= 1 m)
    objectnav_give_up_m: float = 1.0  # ...or this close after `goal_patience` decisions without progress
    objectnav_floor_decisions: int = 10  # ObjectNav: target unseen after this many decisions on a floor: take the stairs
    weights: ScoreWeights = field(default_factory=ScoreWeights)  # of the waypoint score (`scoring.py`)


@dataclass
class _Progress:
    """Where the planner is inside the in-progress subtask of one episode."""

    key: tuple[object, ...]
    directive: int = 0
    start: FloatArray = field(default_factory=lambda: np.zeros(3))
    start_floor: int = 0
    turned: bool = False
    decisions: int = 0
    directive_decisions: int = 0  # decisions spent on the current directive
    reached: bool = False
    steps: int = 0  # the tracker's step count at the last decision (a drop means a backtrack)


@dataclass
class _EpisodeState:
    """What the planner remembers within one episode (world frame, m); `reset` starts afresh."""

    goal_watch: StallWatch  # decisions without getting closer to the final landmark (keyed by its id)
    started: bool = False  # the episode's first VLN decision has set `start`
    start: FloatArray = field(default_factory=lambda: np.zeros(3))  # where the episode began
    start_floor: int = 0  # the active floor index at the episode's first decision
    progress: _Progress | None = None  # within the in-progress subtask
    floor_decisions: dict[int, int] = field(default_factory=dict)  # ObjectNav: decisions per floor index
    faced: int = -1  # the goal id the agent last turned to face
    feet: dict[tuple[int, float], FloatArray] = field(default_factory=dict)  # (floor, sign): a flight's first treads
    failed: FailedChoices = field(default_factory=FailedChoices)  # waypoints the follower could not reach
    arrival: FloatArray | None = None  # where the agent first stood off the start floor (VLN)


class HeuristicPlanner:
    """Rule-based planner implementing the `Planner` protocol (English instructions only)."""

    name = "heuristic"

    def __init__(self, config: HeuristicConfig | None = None) -> None:
        self.config = config or HeuristicConfig()
        self._ep = self._new_episode()
        # read afresh at every decision
        self._frontier_map: FrontierMap | None = None
        self._goal: FinalGoal | None = None  # the instruction's final landmark
        self._stairs_at: tuple[int, float] | None = None  # its first stairs directive (`first_stairs`)

    def _new_episode(self) -> _EpisodeState:
        return _EpisodeState(goal_watch=StallWatch(self.config.improve_m, self.config.goal_patience))

    def reset(self, task: AgentTask) -> None:
        """Forget the previous episode: a new one begins (its first decision sets the start)."""
        self._ep = self._new_episode()

    def decompose(self, instruction: str) -> list[Subtask]:
        self._ep.progress = None
        return decompose(instruction)

    def decide(self, ctx: DecisionContext) -> Decision:
        t0 = time.perf_counter()
        if not ctx.language.lower().startswith("en") or not looks_english(ctx.instruction):
            raise PlannerError(
                f"episode {ctx.episode_id}: the heuristic planner handles English only "
                f"(language {ctx.language!r}); use --planner vlm for this episode"
            )
        fm = frontier_map(ctx.geometric) if ctx.geometric is not None else None
        self._frontier_map = None if fm is None else without_visited(fm, ctx.trajectory)
        subtasks = ctx.subtasks or (ctx.subtask,)
        self._goal = final_goal(subtasks) if ctx.task == "vln" else None
        self._stairs_at = first_stairs(subtasks) if ctx.task == "vln" else None
        self._ep.failed.observe((ctx.episode_id, ctx.instruction), ctx.trajectory)
        ctx = self._usable(ctx)
        if ctx.task == "objectnav":
            action, thought = self._objectnav(ctx)
        else:
            action, thought = self._vln(ctx)
        chosen = ctx.waypoint(action.waypoint) if action.waypoint is not None else None
        self._ep.failed.chose(ctx.trajectory, None if chosen is None else chosen.position)
        return Decision(
            action=action,
            thought=thought,
            plan=f"action {action.label}",
            raw_text=thought,
            latency_s=time.perf_counter() - t0,
        )

    def _usable(self, ctx: DecisionContext) -> DecisionContext:
        """`ctx` without the waypoints the follower failed to reach this episode and, once the
        agent has climbed (descended) a storey's worth of the instruction's stairs, without those
        that lead back down (up); unchanged when that would leave none."""
        pos = ctx.waypoint_positions()
        if len(pos) == 0:
            return ctx
        keep = self._ep.failed.usable(pos)
        if self._stairs_at is not None and self._ep.started:
            sign = self._stairs_at[1]
            if sign * (ctx.pose.position[2] - self._ep.start[2]) >= 0.5 * self.config.floor_change_m:
                keep &= sign * (pos[:, 2] - ctx.pose.position[2]) > -self.config.back_down_m
        if keep.all() or not keep.any():
            return ctx
        return replace(ctx, waypoints=tuple(w for w, k in zip(ctx.waypoints, keep, strict=True) if k))

    # ------------------------------------------------------------------ VLN
    def _state(self, ctx: DecisionContext) -> _Progress:
        key = (ctx.episode_id, ctx.instruction, ctx.subtask_index, ctx.subtask.text)
        p = self._ep.progress
        if p is None or p.key != key or ctx.subtask_steps < p.steps:
            start = ctx.subtask_start if ctx.subtask_start is not None else ctx.pose.position
            p = _Progress(key, 0, np.asarray(start, dtype=np.float64).copy(), ctx.floor_index)
            self._ep.progress = p
        p.steps = ctx.subtask_steps
        return p

    def _remember_start(self, ctx: DecisionContext) -> None:
        """Keep where (and on which floor) the episode began, for the chain and its exclusions."""
        ep = self._ep
        if not ep.started:
            traj = np.asarray(ctx.trajectory, dtype=np.float64).reshape(-1, 3)
            first = ctx.subtask_start if ctx.subtask_index == 0 and ctx.subtask_start is not None else None
            start = first if first is not None else (traj[0] if len(traj) else ctx.pose.position)
            ep.started = True
            ep.start = np.asarray(start, dtype=np.float64).copy()
            ep.start_floor = ctx.floor_index

    def _final_instance(self, ctx: DecisionContext) -> tuple[FinalGoal, SemanticInstance] | None:
        """The instruction's final landmark, once the chain of its landmarks is grounded (`chain.py`).

        The best chain must assign every landmark, except those of subtasks the directives
        have already left behind (not seen there: missed, or named loosely) whose category
        differs from the goal's, and its final instance must lie in the room the goal lies in
        (`FinalGoal.room`), when that room is known by its objects; late in the episode the
        best chain is taken as it is.
        """
        goal = self._goal
        if goal is None:
            return None
        if goal.stairs_until >= 0 and ctx.floor_index == self._ep.start_floor:
            return None  # the instruction takes the stairs: the goal is not on the start floor
        links = chain_links(ctx.subtasks or (ctx.subtask,), goal.directive)
        instances = ctx.semantic.instances
        near_start = distances_to_boxes(self._ep.start, instances) < self.config.start_exclude_m
        not_goal = frozenset(
            i.id for i, near in zip(instances, near_start, strict=True) if near or not self._on_this_floor(ctx, i)
        )
        elsewhere = self._outside_goal_room(ctx, goal)
        match = match_chain(
            links, instances, self._ep.start, self._ep.start_floor, self.config.skip_cost_m, not_goal, elsewhere
        )
        late = ctx.step >= self.config.late_commit_fraction * self._search_end(ctx)
        if match is None and late:  # a colour name the segmenter's mean colour never matched ("silver" fridge)
            links = tuple(replace(link, colour=None) for link in links)
            match = match_chain(
                links, instances, self._ep.start, self._ep.start_floor, self.config.skip_cost_m, not_goal, elsewhere
            )
        if match is None or match.final is None:
            return None
        blocking = [
            link
            for link, inst in zip(links, match.instances, strict=True)
            if inst is None and (link.subtask_index >= ctx.subtask_index or link.category == links[-1].category)
        ]
        if (blocking or match.final.id in elsewhere) and not late:
            return None  # a landmark still ahead is unseen, or the goal's room is not mapped yet
        return goal, match.final

    def _outside_goal_room(self, ctx: DecisionContext, goal: FinalGoal) -> dict[int, float]:
        """Instance id -> `room_penalty_m` for the mapped instances of the goal's landmark that do
        not share a room (`rooms.py`) with the typical objects of the room the goal lies in ("the
        cabinet in the bedroom"); empty when that is unknown, or a room without typical objects
        (a hallway)."""
        fm = self._frontier_map
        room, d = goal.room, goal.directive
        here = [i for i in ctx.semantic.instances if i.floor_index == ctx.floor_index]
        if room is None or not ROOM_OBJECTS.get(room) or fm is None or all(i.label != d.landmark for i in here):
            return {}
        rooms = room_map(fm)
        if rooms is None:
            return {}
        types = instance_room_types(rooms, here)
        cfg = self.config
        return {i.id: cfg.room_penalty_m for i in here if i.label == d.landmark and room not in types[i.id]}

    def _head_for_goal(self, ctx: DecisionContext, inst: SemanticInstance) -> tuple[PlannerAction, str]:
        """Go to the waypoint nearest the final landmark; STOP (every subtask left) once close,
        or once `goal_patience` decisions brought it no closer."""
        cfg = self.config
        here = box_distance(ctx.pose.position, inst)
        where = f"final landmark {inst.label} #{inst.id} at {here:.1f} m"
        fm = self._frontier_map
        seen = fm is None or bool(fm.sees_box(ctx.pose.position, inst.center, inst.extent, FEET_M)[0])
        if not seen:
            where += " behind a wall"
        if self._ep.goal_watch.update(inst.id, here) and here <= cfg.final_give_up_m:
            return STOP, f"{where}: no closer for {cfg.goal_patience} decisions, stopping"
        if ctx.max_steps is not None and ctx.step >= ctx.max_steps - cfg.stop_margin_steps:
            return STOP, f"{where}: the episode's steps run out, stopping here"
        if seen and here <= cfg.stand_consider_m:
            stand = self._to_stand_point(ctx, inst)
            if stand is not None:
                return stand[0], f"{where}; {stand[1]}"
        if here <= cfg.final_stop_m and seen:
            return STOP, f"{where}: stopping"
        pos = ctx.waypoint_positions()
        if len(pos) == 0:
            return (STOP if here <= cfg.final_settle_m else LEFT), f"{where}, no waypoints"
        best, walk, own = self._closer_by_walking(ctx, inst, cfg.final_stop_m)
        if best is not None:
            k = ctx.waypoints[best].id
            return PlannerAction.to_waypoint(k), f"{where}; waypoint {k} is {walk:.1f} m walk from it"
        if seen and here <= cfg.final_settle_m and own <= cfg.improve_m:
            return STOP, f"{where}: no walk gets nearer, stopping"  # not round it to its far side
        dist = box_distances(pos, inst)
        i = int(np.argmin(dist - 0.05 * novelty(ctx, pos)))
        if dist[i] > here - cfg.improve_m:
            turn = self._face_once(ctx, inst)
            if turn is not None:
                return turn, f"{where}: no waypoint gets closer, turning to face it"
            if here <= cfg.final_settle_m:
                return STOP, f"{where}: no waypoint gets closer, stopping"
            score = self._scores(ctx, None) - np.minimum(dist, 8.0)
            i = int(np.argmax(score))
        k = ctx.waypoints[i].id
        return PlannerAction.to_waypoint(k), f"{where}; waypoint {k} is {dist[i]:.1f} m from it"

    def _to_stand_point(self, ctx: DecisionContext, inst: SemanticInstance) -> tuple[PlannerAction, str] | None:
        """STOP at, or walk to, the point beside the final landmark that best covers where the goal
        may lie round it (`FrontierMap.stand_point`); None when that is unknown, or when no
        waypoint's walk to it is shorter than the agent's own (the caller's rules decide)."""
        cfg, fm = self.config, self._frontier_map
        if fm is None:
            return None
        xy = fm.stand_point(inst.center, inst.extent, cfg.goal_ring_m, cfg.stand_cover_m, cfg.final_stop_m)
        if xy is None:
            return None
        off = float(np.linalg.norm(xy - ctx.pose.position[:2]))
        if off <= cfg.stand_tolerance_m:
            return STOP, f"at its stand point ({off:.1f} m off): stopping"
        walk_to = fm.walk_to_points(np.array([[xy[0], xy[1], ctx.pose.position[2]]]))
        if walk_to is None or not ctx.waypoints:
            return None
        here = float(fm.lookup(walk_to, ctx.pose.position)[0])
        if not np.isfinite(here):  # the floor under the agent is unmapped
            here = off
        walk = fm.lookup(walk_to, ctx.waypoint_positions())
        i = int(np.argmin(walk))
        if not np.isfinite(walk[i]) or walk[i] >= here - cfg.improve_m:
            return None
        k = ctx.waypoints[i].id
        return PlannerAction.to_waypoint(k), f"waypoint {k} is {walk[i]:.1f} m walk from its stand point"

    def _face_once(self, ctx: DecisionContext, inst: SemanticInstance) -> PlannerAction | None:
        """LEFT / RIGHT / AROUND toward `inst` when it lies off the front view (the local waypoints
        come from the views: facing it offers waypoints beside it), once per goal; else None."""
        rel = inst.center[:2] - ctx.pose.position[:2]
        bearing = (np.arctan2(rel[1], rel[0]) - ctx.pose.yaw + np.pi) % (2 * np.pi) - np.pi
        if self._ep.faced == inst.id or abs(bearing) <= np.pi / 4:
            return None
        self._ep.faced = inst.id
        if abs(bearing) > 3 * np.pi / 4:
            return AROUND
        return LEFT if bearing > 0 else RIGHT

    def _closer_by_walking(
        self, ctx: DecisionContext, inst: SemanticInstance, reach_m: float
    ) -> tuple[int | None, float, float]:
        """Over the mapped floor, to within `reach_m` of `inst` (where it is in sight): (index of
        the waypoint with the shortest walk, when that is shorter than the agent's own, else None;
        that walk in m; the agent's own walk in m, inf when unknown)."""
        fm = self._frontier_map
        if fm is None or not ctx.waypoints:
            return None, np.inf, np.inf
        to_box = fm.walk_to_box(inst.center, inst.extent, reach_m, in_sight=True)
        if to_box is None:
            to_box = fm.walk_to_box(inst.center, inst.extent, reach_m)
        if to_box is None:
            return None, np.inf, np.inf
        here = float(fm.lookup(to_box, ctx.pose.position)[0])
        walk = fm.lookup(to_box, ctx.waypoint_positions())
        if not np.isfinite(here) or not np.any(np.isfinite(walk)):
            return None, np.inf, here
        i = int(np.argmin(walk))
        return (i if walk[i] < here - self.config.improve_m else None), float(walk[i]), here

    def _vln(self, ctx: DecisionContext) -> tuple[PlannerAction, str]:
        self._remember_start(ctx)
        final = self._final_instance(ctx)
        if final is not None:
            return self._head_for_goal(ctx, final[1])
        stairs = self._stairs_plan(ctx)
        if stairs is not None:
            return stairs
        if self._ep.arrival is None and self._stairs_at is not None and self._left_start_floor(ctx):
            self._ep.arrival = ctx.pose.position.copy()
        p = self._state(ctx)
        p.decisions += 1
        directives = ctx.subtask.directives
        too_long = p.decisions > self.config.max_decisions_per_subtask or ctx.subtask_steps >= self.config.subtask_step_budget
        if not self._is_last_leg(ctx) and too_long:
            return STOP, f"subtask {ctx.subtask_index + 1} took too long: closing it"
        for _ in range(len(directives) + 1):
            while p.directive < len(directives) and self._done(ctx, p, directives[p.directive]):
                self._advance(ctx, p)
            if p.directive >= len(directives):
                break
            d = directives[p.directive]
            acted = self._act(ctx, p, d)
            if acted is not None:
                p.directive_decisions += 1
                return acted[0], f"{d.kind.value} {d.target or ''}: {acted[1]}".strip()
            self._advance(ctx, p)  # reached where it stands
        return STOP, f"subtask {ctx.subtask_index + 1} ({ctx.subtask.text!r}) is done"

    def _stairs_plan(self, ctx: DecisionContext) -> tuple[PlannerAction, str] | None:
        """Take the instruction's stairs while the agent is still on the floor it started on.

        The route of an instruction that takes the stairs leads over the flight, whatever the
        subtasks before it say: once this floor's flight toward the other floor is mapped, those
        subtasks are closed (STOP) and the agent walks to the flight and along it. From the
        stairs subtask on, every decision goes to the stairs (exploring while none are mapped),
        and a subtask is closed before its step budget runs out (backtracking would walk back).
        None: no stairs in the instruction, the floor already changed, or the search is over.
        """
        if self._stairs_at is None or self._left_start_floor(ctx) or ctx.step >= self._search_end(ctx):
            return None
        index, sign = self._stairs_at
        way = "up" if sign > 0 else "down"
        foot = self._flight_foot(ctx, sign)
        if ctx.subtask_index < index:
            if len(foot) == 0:
                return None  # the directives lead toward the stairs
            return STOP, f"the stairs {way} are mapped: closing subtask {ctx.subtask_index + 1} to take them"
        if not ctx.is_final_subtask and ctx.subtask_steps >= self.config.subtask_step_budget:
            return STOP, f"still on the way {way} the stairs: closing subtask {ctx.subtask_index + 1}"
        return self._to_stairs(ctx, foot, sign)

    def _flight_foot(self, ctx: DecisionContext, sign: float) -> FloatArray:
        """(M, 3) the first treads (up to `stair_foot_m` from the floor) of this floor's flight
        toward `sign`, as last mapped on this floor in this episode (stair labels flicker)."""
        key = (ctx.floor_index, sign)
        geo = ctx.geometric
        foot = np.zeros((0, 3)) if geo is None else stair_points_toward(geo, sign, self.config.stair_foot_m)
        if len(foot):
            self._ep.feet[key] = foot
        return self._ep.feet.get(key, foot)

    def _at_stairs_end(self, ctx: DecisionContext) -> bool:
        """The agent took the instruction's stairs and stands within `stairs_end_m` of where it
        stepped off them."""
        if self._ep.arrival is None or not self._left_start_floor(ctx):
            return False
        return float(np.linalg.norm((ctx.pose.position - self._ep.arrival)[:2])) <= self.config.stairs_end_m

    def _left_start_floor(self, ctx: DecisionContext) -> bool:
        """The agent is on another floor (or a storey's height away) than where the episode began."""
        dz = abs(float(ctx.pose.position[2] - self._ep.start[2]))
        return ctx.floor_index != self._ep.start_floor or dz >= self.config.floor_change_m

    def _to_stairs(self, ctx: DecisionContext, foot: FloatArray, sign: float) -> tuple[PlannerAction, str]:
        """Along the flight toward `sign` (+1 up, -1 down): on it, the waypoint that rises most;
        before it, the one with the shortest walk (over the mapped floor) to its `foot` and the
        most rise; exploring (with the rise) while the flight is not mapped."""
        pos = ctx.waypoint_positions()
        way = "up" if sign > 0 else "down"
        if len(pos) == 0:
            return LEFT, f"no waypoints: looking around for the stairs {way}"
        rise = 4.0 * np.clip(sign * (pos[:, 2] - ctx.pose.position[2]), -0.5, 1.0)
        fresh = 0.5 * novelty(ctx, pos)
        geo = ctx.geometric
        if geo is not None and sign * (ctx.pose.position[2] - geo.floor_height) >= MIN_RISE_M:
            k = ctx.waypoints[int(np.argmax(rise + fresh))].id
            return PlannerAction.to_waypoint(k), f"on the stairs {way}: waypoint {k}"
        fm = self._frontier_map
        to_foot = None if fm is None or len(foot) == 0 else fm.walk_to_points(foot)
        if fm is None or to_foot is None:
            k = ctx.waypoints[int(np.argmax(self._explore_scores(ctx, None) + rise))].id
            return PlannerAction.to_waypoint(k), f"the stairs {way} are not mapped: exploring, waypoint {k}"
        walk = np.minimum(fm.lookup(to_foot, pos), 20.0)
        i = int(np.argmax(rise - walk + fresh))
        k = ctx.waypoints[i].id
        return PlannerAction.to_waypoint(k), f"to the stairs {way}: waypoint {k} is {walk[i]:.1f} m walk from the flight"

    @staticmethod
    def _advance(ctx: DecisionContext, p: _Progress) -> None:
        p.directive += 1
        p.start, p.start_floor = ctx.pose.position.copy(), ctx.floor_index
        p.turned, p.reached, p.directive_decisions = False, False, 0

    def _search_end(self, ctx: DecisionContext) -> int:
        """The episode step at which an unseen final landmark is given up (STOP where it stands)."""
        cfg = self.config
        if ctx.max_steps is None:
            return cfg.final_search_steps
        return min(cfg.final_search_steps, int(cfg.final_search_fraction * ctx.max_steps))

    @staticmethod
    def _is_last_leg(ctx: DecisionContext) -> bool:
        """No later subtask names a landmark or a room ("That's where you stop" adds nothing):
        the in-progress subtask is the last that can be searched for, never closed early."""
        return all(d.target is None for sub in ctx.subtasks[ctx.subtask_index + 1 :] for d in sub.directives)

    def _is_goal(self, d: Directive) -> bool:
        """`d` names the instruction's final landmark (which only the chain grounds)."""
        return self._goal is not None and self._goal.directive is d

    def _target(self, ctx: DecisionContext, d: Directive) -> SemanticInstance | None:
        """The instance `d` points at; never for the final landmark (see `_is_goal`)."""
        if self._is_goal(d):
            return None
        landmark = d.landmark
        if d.kind in (K.GO_UP_STAIRS, K.GO_DOWN_STAIRS):
            landmark = "stairs"
        return ground(ctx.semantic, ctx.pose.position, ctx.floor_index, landmark, d.room, d.qualifier)

    def _done(self, ctx: DecisionContext, p: _Progress, d: Directive) -> bool:
        cfg = self.config
        moved = float(np.linalg.norm((ctx.pose.position - p.start)[:2]))
        if d.kind in TURN_KINDS:
            return p.turned
        if d.kind in (K.GO_UP_STAIRS, K.GO_DOWN_STAIRS):
            dz = ctx.pose.position[2] - p.start[2]
            moved_floor = ctx.floor_index != p.start_floor or abs(dz) >= cfg.floor_change_m
            return moved_floor or self._left_start_floor(ctx)
        if d.target is None:
            return d.kind in STOP_KINDS or moved >= cfg.straight_distance_m or p.turned
        if d.kind is K.ENTER_ROOM and self._at_stairs_end(ctx):
            return True  # the room at the head (foot) of the instruction's stairs is entered off the flight
        if self._is_goal(d):
            return ctx.step >= self._search_end(ctx)  # the chain commits to the goal; until then search
        inst = self._target(ctx, d)
        if inst is None:
            if d.kind in STOP_KINDS and (d.landmark is None or d.landmark in STRUCTURE):
                return True  # "wait inside the landing", "wait just past the door": the directives led here
            if d.kind in STOP_KINDS and ctx.step >= self._search_end(ctx):
                return True  # the final landmark stays unseen: stop rather than run out of steps
            if d.kind not in STOP_KINDS and self._upcoming_in_sight(ctx, p):
                return True
            gave_up = p.directive_decisions >= cfg.max_ungrounded_decisions and not self._is_last_leg(ctx)
            if d.kind in (K.EXIT_ROOM, K.GO_STRAIGHT) or (d.kind is K.ENTER_ROOM and d.landmark is None):
                return moved >= cfg.straight_distance_m or gave_up
            return gave_up or (not self._is_last_leg(ctx) and moved >= cfg.give_up_distance_m)
        dist = box_distance(ctx.pose.position, inst)
        if d.kind is K.EXIT_ROOM:
            out = moved >= cfg.straight_distance_m and dist > cfg.room_distance_m
            return out or (p.directive_decisions >= cfg.max_ungrounded_decisions and not self._is_last_leg(ctx))
        if d.kind in STOP_KINDS and d.landmark is None:
            return dist <= cfg.room_distance_m or p.reached
        if d.kind in STOP_KINDS or self._is_last_target(ctx, p):
            return dist <= cfg.stop_distance_m or (p.reached and dist <= cfg.reach_distance_m)
        radius = cfg.room_distance_m if d.landmark is None else cfg.reach_distance_m
        return dist <= radius or p.reached

    @staticmethod
    def _is_last_target(ctx: DecisionContext, p: _Progress) -> bool:
        """No later directive of the instruction names a target: this one is the goal."""
        rest = [*ctx.subtask.directives[p.directive + 1 :]]
        for sub in ctx.subtasks[ctx.subtask_index + 1 :]:
            rest.extend(sub.directives)
        return all(d.target is None for d in rest)

    def _upcoming_in_sight(self, ctx: DecisionContext, p: _Progress) -> bool:
        """The next directive that names a target (here or in a later subtask) is grounded nearby."""
        later = [d for d in ctx.subtask.directives[p.directive + 1 :] if d.target is not None]
        for sub in ctx.subtasks[ctx.subtask_index + 1 :]:
            later.extend(d for d in sub.directives if d.target is not None)
        if not later:
            return False
        inst = self._target(ctx, later[0])
        return inst is not None and box_distance(ctx.pose.position, inst) <= self.config.lookahead_m

    def _act(self, ctx: DecisionContext, p: _Progress, d: Directive) -> tuple[PlannerAction, str] | None:
        """The action for directive `d`, or None when it is complete where the agent stands."""
        if d.kind in TURN_KINDS:
            return self._turn(ctx, p, d)
        if d.kind in (K.GO_UP_STAIRS, K.GO_DOWN_STAIRS):
            return self._stairs(ctx, d)
        inst = self._target(ctx, d)
        if d.kind is K.EXIT_ROOM or inst is None:
            bearing = 0.0 if d.kind in (K.GO_STRAIGHT, K.GO_THROUGH) else None
            return self._explore(ctx, bearing, away_from=inst)
        return self._approach(ctx, p, d, inst)

    def _turn(self, ctx: DecisionContext, p: _Progress, d: Directive) -> tuple[PlannerAction, str]:
        cfg = self.config
        inst = self._target(ctx, d)
        if inst is not None and box_distance(ctx.pose.position, inst) > cfg.reach_distance_m:
            approached = self._approach(ctx, p, d, inst, complete=False)
            if approached is not None:
                return approached
        p.turned = True
        off = bearings(ctx)
        if d.kind is K.TURN_AROUND:
            side = np.abs(off) >= np.deg2rad(cfg.side_max_deg)
        else:
            sign = 1.0 if d.kind is K.TURN_LEFT else -1.0
            b = sign * off
            side = (b >= np.deg2rad(cfg.side_min_deg)) & (b <= np.deg2rad(cfg.side_max_deg))
        if not np.any(side):
            return _TURN_ACTION[d.kind], "no waypoint on that side: turning in place"
        score = self._scores(ctx, _TURN_BEARING[d.kind])
        score[~side] = -np.inf
        k = ctx.waypoints[int(np.argmax(score))].id
        return PlannerAction.to_waypoint(k), f"waypoint {k} lies on that side"

    def _stairs(self, ctx: DecisionContext, d: Directive) -> tuple[PlannerAction, str]:
        """A stairs directive after the first (`_stairs_plan` takes the first): along the flight."""
        sign = 1.0 if d.kind is K.GO_UP_STAIRS else -1.0
        return self._to_stairs(ctx, self._flight_foot(ctx, sign), sign)

    def _approach(
        self,
        ctx: DecisionContext,
        p: _Progress,
        d: Directive,
        inst: SemanticInstance,
        complete: bool = True,
    ) -> tuple[PlannerAction, str] | None:
        """Go to the waypoint nearest the instance; None when none gets closer (reached)."""
        cfg = self.config
        here = box_distance(ctx.pose.position, inst)
        pos = ctx.waypoint_positions()
        where = f"{inst.label} #{inst.id} at {here:.1f} m"
        if len(pos) == 0:
            return LEFT, f"{where}, no waypoints: turning"
        dist = box_distances(pos, inst)
        order = dist - 0.05 * novelty(ctx, pos)
        i = int(np.argmin(order))
        if dist[i] > here - cfg.improve_m:
            if complete and here <= cfg.reach_distance_m + cfg.room_distance_m:
                p.reached = True
                return None
            if not complete:
                p.turned = True
                return _TURN_ACTION.get(d.kind, LEFT), f"{where}: turning here"
        k = ctx.waypoints[i].id
        return PlannerAction.to_waypoint(k), f"{where}; waypoint {k} is {dist[i]:.1f} m from it"

    # ------------------------------------------------------------ ObjectNav
    def _objectnav(self, ctx: DecisionContext) -> tuple[PlannerAction, str]:
        if not ctx.object_goal:
            raise PlannerError(f"episode {ctx.episode_id}: an ObjectNav context needs object_goal")
        goal = ctx.object_goal.strip().lower().replace(" ", "_")
        category = ground_word(goal.replace("_", " "))[0] or goal
        inst = ground(ctx.semantic, ctx.pose.position, ctx.floor_index, landmark=category)
        key = ctx.floor_index
        self._ep.floor_decisions[key] = self._ep.floor_decisions.get(key, 0) + 1
        if inst is None or not self._on_this_floor(ctx, inst):
            if inst is not None or self._ep.floor_decisions[key] > self.config.objectnav_floor_decisions:
                switched = self._take_stairs(ctx)
                if switched is not None:
                    return switched[0], f"{category} not on this floor: {switched[1]}"
            return self._explore(ctx, None)[0], f"{category} not seen yet: exploring"
        here = box_distance(ctx.pose.position, inst)
        if here <= self.config.objectnav_stop_m:
            return STOP, f"{category} #{inst.id} is {here:.2f} m away: stopping"
        if self._ep.goal_watch.update(inst.id, here) and here <= self.config.objectnav_give_up_m:
            return STOP, f"{category} #{inst.id} at {here:.2f} m: no closer for a while, stopping"
        pos = ctx.waypoint_positions()
        if len(pos) == 0:
            return LEFT, f"{category} at {here:.1f} m but no waypoints: turning"
        best, walk, _ = self._closer_by_walking(ctx, inst, self.config.objectnav_stop_m)
        if best is not None:
            k = ctx.waypoints[best].id
            return PlannerAction.to_waypoint(k), f"{category} seen; waypoint {k} is {walk:.1f} m walk from it"
        dist = box_distances(pos, inst)
        i = int(np.argmin(dist))
        if dist[i] > here - self.config.improve_m:
            if here <= self.config.objectnav_settle_m:
                return STOP, f"{category} at {here:.2f} m: no waypoint gets closer, stopping"
            i = int(np.argmax(self._scores(ctx, None) - np.minimum(dist, 8.0)))  # look around it
        k = ctx.waypoints[i].id
        return PlannerAction.to_waypoint(k), f"{category} seen; waypoint {k} is {dist[i]:.1f} m from it"

    @staticmethod
    def _on_this_floor(ctx: DecisionContext, inst: SemanticInstance) -> bool:
        """The instance was mapped on the active floor and its bottom lies within this storey's height."""
        if inst.floor_index != ctx.floor_index:
            return False
        if ctx.geometric is None:
            return True
        bottom = float(inst.center[2] - 0.5 * inst.extent[2]) - ctx.geometric.floor_height
        return -0.5 <= bottom <= 2.0

    def _take_stairs(self, ctx: DecisionContext) -> tuple[PlannerAction, str] | None:
        """Along the mapped flight toward the other floor (`_to_stairs`); None when no flight is
        mapped or there are no waypoints."""
        geo = ctx.geometric
        sign = None if geo is None else stairs_direction(geo)
        if sign is None or not ctx.waypoints:
            return None
        foot = self._flight_foot(ctx, sign)
        if len(foot) == 0:
            return None
        return self._to_stairs(ctx, foot, sign)

    # -------------------------------------------------------------- scoring
    def _scores(self, ctx: DecisionContext, bearing: float | None) -> FloatArray:
        """(K,) `scoring.waypoint_scores` with this planner's weights and frontier."""
        return waypoint_scores(ctx, self.config.weights, self._frontier_map, bearing)

    def _explore_scores(self, ctx: DecisionContext, bearing: float | None) -> FloatArray:
        """(K,) `scoring.explore_scores` with this planner's weights and frontier."""
        return explore_scores(ctx, self.config.weights, self._frontier_map, bearing)

    def _explore(
        self, ctx: DecisionContext, bearing: float | None, away_from: SemanticInstance | None = None
    ) -> tuple[PlannerAction, str]:
        if not ctx.waypoints:
            turned = sum(1 for h in ctx.history[-4:] if h.action.kind is not STOP.kind and h.action.waypoint is None)
            return (AROUND if turned >= 3 else LEFT), "no waypoints: turning to look around"
        score = self._explore_scores(ctx, bearing)
        if away_from is not None:
            score += 0.5 * np.minimum(box_distances(ctx.waypoint_positions(), away_from), 4.0)
        k = ctx.waypoints[int(np.argmax(score))].id
        return PlannerAction.to_waypoint(k), f"exploring: waypoint {k}"
