"""ObjectNav episodes on our scenes, in habitat's object-nav layout (internal frame inside).

Per scene: every instance of a goal category gets view points (`viewpoints`); an
episode picks a category present with view points, a start on a floor surface whose
geodesic distance to the nearest view point is in range (on multi-floor scenes a
share on another floor), and records `info` {geodesic_distance, euclidean_distance,
closest_goal_object_id}. Goals go to `goals_by_category["<scene file>_<category>"]`.

Targets by fine-grained name (`by_name_fraction`): `object_category` stays the mpcat40
category, so every reader sees a valid ObjectNav episode; the record adds `object_name`
("armchair"), and every goal object carries its `name`. Such an episode's goals are the
objects of its category with that name (`hsgm.datasets.objectnav.parse_episode`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hsgm.datasets.dataset import Dataset, ObjectGoal, goals_key
from hsgm.datasets.generate import SceneSource, floor_index, floor_points
from hsgm.datasets.objectnav import DEFAULT_SUCCESS_DISTANCE
from hsgm.datasets.viewpoints import ViewPointConfig, Visibility, view_points
from hsgm.errors import ConfigError
from hsgm.scenes.categories import category_index
from hsgm.scenes.model import Scene
from hsgm.types import Episode

HM3D_CATEGORIES: tuple[str, ...] = ("chair", "bed", "plant", "toilet", "tv_monitor", "sofa")
MP3D_CATEGORIES: tuple[str, ...] = (
    "chair", "table", "picture", "cabinet", "cushion", "sofa", "bed", "chest_of_drawers", "plant",
    "sink", "toilet", "stool", "towel", "tv_monitor", "shower", "bathtub", "counter", "fireplace",
    "gym_equipment", "seating", "clothes",
)  # fmt: skip


@dataclass(frozen=True)
class ObjectNavGenConfig:
    """ObjectNav episode sampling."""

    episodes_per_scene: int = 10
    categories: tuple[str, ...] = MP3D_CATEGORIES  # goal categories (ObjectNav-MP3D's 21)
    min_geodesic_m: float = 1.0
    max_geodesic_m: float = 30.0
    cross_floor_fraction: float = 0.3  # on multi-floor scenes (>= 0.2 required)
    max_tries_factor: int = 20
    seed: int = 0
    by_name_fraction: float = 0.0  # chance an episode's target is a fine-grained name (its category has two or more)
    view: ViewPointConfig = field(default_factory=ViewPointConfig)

    def validate(self) -> None:
        if not self.categories:
            raise ConfigError("ObjectNav generation needs at least one goal category")
        if not 0 <= self.min_geodesic_m < self.max_geodesic_m:
            raise ConfigError("need 0 <= min_geodesic_m < max_geodesic_m")
        if not 0.0 <= self.by_name_fraction <= 1.0:
            raise ConfigError(f"by_name_fraction must be in [0, 1], got {self.by_name_fraction}")


def scene_goals(src: SceneSource, cfg: ObjectNavGenConfig) -> dict[str, tuple[ObjectGoal, ...]]:
    """Goal objects with at least one view point, by category (present categories only)."""
    scene = src.scene
    bounds = scene.instance_bounds()
    vis = Visibility(scene)
    rooms = {r.id: r for r in scene.rooms}
    out: dict[str, list[ObjectGoal]] = {}
    for iid, inst in sorted(scene.instances.items()):
        if inst.category not in cfg.categories or iid not in bounds:
            continue
        box = bounds[iid]
        floor_z = _floor_height(scene, float(box[0, 2]))
        vps = view_points(src.navmesh, vis, iid, box, floor_z, cfg.view)
        if not vps:
            continue
        room = rooms.get(inst.room_id) if inst.room_id is not None else None
        extra = {
            "object_name": f"{inst.category}_{iid}",
            "room_id": None if room is None else str(room.id),
            "room_name": None if room is None else room.type,
        }
        if inst.name is not None:  # named scenes only, so unnamed scenes' goals are as before
            extra["name"] = inst.name
        goal = ObjectGoal(iid, inst.category, (box[0] + box[1]) / 2, vps, extra)
        out.setdefault(inst.category, []).append(goal)
    return {k: tuple(v) for k, v in out.items()}


def _floor_height(scene: Scene, z: float) -> float:
    index = scene.floor_of_height(z)
    return next((f.height for f in scene.floors if f.index == index), 0.0)


def generate_objectnav(
    sources: Sequence[SceneSource],
    cfg: ObjectNavGenConfig = ObjectNavGenConfig(),
) -> Dataset:
    """ObjectNav episodes over `sources` with their `goals_by_category`."""
    cfg.validate()
    episodes: list[Episode] = []
    table: dict[str, tuple[ObjectGoal, ...]] = {}
    for index, src in enumerate(sources):
        goals = scene_goals(src, cfg)
        for category, objs in goals.items():
            table[goals_key(src.scene_id, category)] = objs
        rng = np.random.default_rng([cfg.seed, index, 2])
        episodes.extend(_scene_episodes(src, goals, rng, cfg, len(episodes)))
    cats = sorted({e.object_category for e in episodes if e.object_category})
    extra: dict[str, Any] = {
        "category_to_task_category_id": {c: i for i, c in enumerate(cats)},
        "category_to_scene_annotation_category_id": {c: category_index(c) for c in cats},
    }
    return Dataset("objectnav", tuple(episodes), goals_by_category=table, extra=extra)


def _scene_episodes(
    src: SceneSource,
    goals: dict[str, tuple[ObjectGoal, ...]],
    rng: np.random.Generator,
    cfg: ObjectNavGenConfig,
    first_id: int,
) -> list[Episode]:
    if not goals:
        return []
    floors = sorted({f.index for f in src.scene.floors}) or [0]
    on_floor = {c: {floor_index(src.scene, v.position) for g in objs for v in g.view_points}
                for c, objs in goals.items()}  # fmt: skip
    same = [(c, f) for c in sorted(goals) for f in sorted(on_floor[c])]
    cross_pairs = [(c, f) for c in sorted(goals) for f in floors if f not in on_floor[c]]
    out: list[Episode] = []
    crossed = tries = 0
    while len(out) < cfg.episodes_per_scene and tries < cfg.episodes_per_scene * cfg.max_tries_factor:
        tries += 1
        cross = bool(cross_pairs) and crossed < math.ceil(cfg.cross_floor_fraction * (len(out) + 1))
        pairs = cross_pairs if cross else same
        category, floor = pairs[int(rng.integers(len(pairs)))]
        objs, name = goals[category], None
        if cfg.by_name_fraction > 0 and rng.random() < cfg.by_name_fraction:
            objs, name = _by_name(objs, rng)
        ep = _try_episode(src, objs, category, floor, rng, cfg, first_id + len(out), name)
        if ep is None:
            continue
        crossed += int(ep.extra.get("_crosses_floor", False))
        out.append(ep)
    return out


def _by_name(objs: tuple[ObjectGoal, ...], rng: np.random.Generator) -> tuple[tuple[ObjectGoal, ...], str | None]:
    """The objects of one fine-grained name drawn among those present, and the name.

    Only where the category's objects go by two names or more does a name narrow the
    target; otherwise (None) the episode stays a category target.
    """
    names = sorted({str(g.extra["name"]) for g in objs if "name" in g.extra})
    if len(names) < 2:
        return objs, None
    name = names[int(rng.integers(len(names)))]
    return tuple(g for g in objs if g.extra.get("name") == name), name


def _try_episode(
    src: SceneSource,
    objs: tuple[ObjectGoal, ...],
    category: str,
    floor: int,
    rng: np.random.Generator,
    cfg: ObjectNavGenConfig,
    number: int,
    name: str | None = None,
) -> Episode | None:
    """An episode for `category` starting on `floor`; None when this draw does not fit."""
    starts = floor_points(src.navmesh, src.scene, rng, floor, 1)
    if not starts:
        return None
    start = starts[0]
    best = (math.inf, objs[0], objs[0].view_points[0])
    for g in objs:
        for v in g.view_points:
            d = float(src.navmesh.geodesic_distance(start, v.position))
            if d < best[0]:
                best = (d, g, v)
    d, goal, vp = best
    if not (math.isfinite(d) and max(cfg.min_geodesic_m, DEFAULT_SUCCESS_DISTANCE) <= d <= cfg.max_geodesic_m):
        return None
    euclid = min(float(np.linalg.norm(g.position - start)) for g in objs)
    crosses = floor_index(src.scene, start) != floor_index(src.scene, vp.position)
    yaw = float(rng.uniform(-math.pi, math.pi))
    extra: dict[str, Any] = {
        "info": {"euclidean_distance": euclid, "closest_goal_object_id": goal.object_id},
        "shortest_paths": None,
        "_episode_id_type": "str",
        "_crosses_floor": crosses,
    }
    if name is not None:
        extra["object_name"] = name
    return Episode(
        episode_id=str(number),
        scene_id=src.scene_id,
        start_position=start,
        start_yaw=yaw,
        goals=tuple(g.as_goal(DEFAULT_SUCCESS_DISTANCE) for g in objs),
        geodesic_distance=d,
        object_category=category,
        extra=extra,
    )
