"""Grounding an instruction's landmarks as one ordered chain (world frame, metres).

A route instruction names its landmarks in the order the route meets them ("pass the
cabinet, then the green plant, stop near the cabinet"). Grounding each one greedily to the
nearest instance goes wrong as soon as a category repeats or the first guess is off;
grounding them together does not: a dynamic programme (Viterbi over the landmark sequence)
picks, among the mapped instances, the assignment whose chain start -> landmark 1 -> ... ->
final landmark is shortest, where a landmark may stay unassigned (not yet seen, or missed by
the segmenter) for a fixed cost. The final landmark's instance in the best chain is the goal.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from hsgm.mapping.layers import SemanticInstance
from hsgm.planning.grounding import colour_matches
from hsgm.planning.subtasks import Directive, DirectiveKind, Subtask
from hsgm.scenes.categories import STRUCTURE
from hsgm.types import FloatArray

_STAIRS = frozenset({DirectiveKind.GO_UP_STAIRS, DirectiveKind.GO_DOWN_STAIRS})


@dataclass(frozen=True)
class ChainLink:
    """One landmark of the chain: its category, colour name (or None), and whether a stairs
    directive comes before it (then it lies on another floor than the start)."""

    category: str
    colour: str | None
    after_stairs: bool
    subtask_index: int


@dataclass(frozen=True)
class ChainMatch:
    """The best chain: one instance (or None: unassigned) per link, its cost (m) and skips."""

    instances: tuple[SemanticInstance | None, ...]
    cost: float
    skips: int

    @property
    def final(self) -> SemanticInstance | None:
        return self.instances[-1] if self.instances else None


def chain_links(subtasks: tuple[Subtask, ...], final: Directive) -> tuple[ChainLink, ...]:
    """The object landmarks of the instruction up to and including `final`, in order.

    Rooms and structural categories (doors, stairs, windows) are left out: they are too
    ambiguous to order a chain.
    """
    links: list[ChainLink] = []
    stairs = False
    for i, sub in enumerate(subtasks):
        for d in sub.directives:
            stairs = stairs or d.kind in _STAIRS or d.landmark == "stairs"
            if d.landmark is not None and d.landmark not in STRUCTURE:
                links.append(ChainLink(d.landmark, d.qualifier, stairs, i))
            if d is final:
                return tuple(links)
    return tuple(links)


def _candidates(
    link: ChainLink, instances: tuple[SemanticInstance, ...], start_floor: int, exclude: frozenset[int]
) -> list[int]:
    """Indices of the instances that may stand for `link` (category, colour, floor)."""
    return [
        k
        for k, inst in enumerate(instances)
        if inst.label == link.category
        and colour_matches(inst.color, link.colour)
        and (inst.floor_index != start_floor) == link.after_stairs
        and inst.id not in exclude
    ]


def match_chain(
    links: tuple[ChainLink, ...],
    instances: tuple[SemanticInstance, ...],
    start: FloatArray,
    start_floor: int,
    skip_cost_m: float = 6.0,
    final_exclude: frozenset[int] = frozenset(),
    final_penalty: Mapping[int, float] | None = None,
) -> ChainMatch | None:
    """The shortest chain start -> links (in order) over `instances`; None when the final
    link has no candidate.

    Cost: the horizontal distances between consecutive assigned instances' centres (from
    `start`), plus `skip_cost_m` per unassigned link, plus `final_penalty[id]` (m) for the
    instance the final link takes (e.g. one outside the room the instruction names); the
    final link is always assigned, never to an instance id in `final_exclude` nor to one the
    chain met earlier. Consecutive links never share an instance.
    """
    best: ChainMatch | None = None
    todo = [(frozenset(final_exclude), frozenset[int]())]
    for _ in range(4 * len(links)):  # a few branches: the final or the earlier link gives way
        if not todo:
            break
        not_final, not_earlier = todo.pop()
        match = _viterbi(links, instances, start, start_floor, skip_cost_m, not_final, not_earlier, final_penalty or {})
        if match is None or match.final is None or (best is not None and match.cost >= best.cost):
            continue
        reused = match.final.id in {i.id for i in match.instances[:-1] if i is not None}
        if not reused:
            best = match
            continue
        todo.append((not_final | {match.final.id}, not_earlier))
        todo.append((not_final, not_earlier | {match.final.id}))
    return best


def _viterbi(
    links: tuple[ChainLink, ...],
    instances: tuple[SemanticInstance, ...],
    start: FloatArray,
    start_floor: int,
    skip_cost_m: float,
    final_exclude: frozenset[int],
    earlier_exclude: frozenset[int],
    final_penalty: Mapping[int, float],
) -> ChainMatch | None:
    """One pass of the dynamic programme (see `match_chain`); states: the start or the last
    assigned instance."""
    if not links:
        return None
    centres = np.array([i.center[:2] for i in instances], dtype=np.float64).reshape(-1, 2)
    points = np.vstack([np.asarray(start, dtype=np.float64)[None, :2], centres])  # state 0: the start
    dist = np.linalg.norm(points[:, None, :] - points[None, :, :], axis=2)
    n_states = len(points)
    cost = np.full(n_states, np.inf)
    cost[0] = 0.0
    back: list[tuple[np.ndarray, np.ndarray]] = []  # per link: (chosen previous state, assigned?)
    for j, link in enumerate(links):
        last = j == len(links) - 1
        cands = np.array(
            [k + 1 for k in _candidates(link, instances, start_floor, final_exclude if last else earlier_exclude)],
            dtype=np.int64,
        )
        if last and len(cands) == 0:
            return None
        new = np.full(n_states, np.inf) if last else cost + skip_cost_m  # skip: stay in the same state
        prev = np.arange(n_states)
        assigned = np.zeros(n_states, dtype=bool)
        if len(cands):
            via = cost[:, None] + dist[:, cands]  # (states, cands)
            if last and final_penalty:
                via += np.array([final_penalty.get(instances[k - 1].id, 0.0) for k in cands])[None, :]
            via[cands, np.arange(len(cands))] = np.inf  # never the same instance twice in a row
            best_prev = np.argmin(via, axis=0)
            best = via[best_prev, np.arange(len(cands))]
            better = best < new[cands]
            new[cands[better]] = best[better]
            prev[cands[better]] = best_prev[better]
            assigned[cands[better]] = True
        back.append((prev, assigned))
        cost = new
    end = int(np.argmin(cost))
    if not np.isfinite(cost[end]):
        return None
    chosen: list[SemanticInstance | None] = []
    state = end
    for prev, assigned in reversed(back):
        chosen.append(instances[state - 1] if assigned[state] else None)
        state = int(prev[state])
    chosen.reverse()
    skips = sum(1 for c in chosen if c is None)
    return ChainMatch(tuple(chosen), float(cost[end]), skips)
