"""habitat's ObjectNav format <-> `Episode` + `ObjectGoal` (habitat y-up in files, z-up inside).

Episodes carry `object_category` and `info` {`geodesic_distance`,
`euclidean_distance`, `closest_goal_object_id`}; their `goals` are empty and filled
from the top-level `goals_by_category["<scene file>_<category>"]`, whose goals
have `object_id`, `position` and `view_points` [{`agent_state` {`position`,
`rotation`}, `iou`}].

Our extension (absent from public files, which read as before): an episode targeted by
a fine-grained name has `object_name` beside `object_category`, and its goals are the
category's goal objects whose `name` is that name.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from hsgm.datasets.dataset import ObjectGoal, ViewPoint, goals_key
from hsgm.datasets.r2r import read_start, record_head, write_start
from hsgm.datasets.validate import (
    Where,
    check_scene_id,
    read_episode_id,
    read_field,
    read_float,
    read_list,
    read_mapping,
    read_str,
    read_vector,
)
from hsgm.geometry.frames import (
    habitat_quaternion_to_yaw,
    habitat_to_internal,
    internal_to_habitat,
    yaw_to_habitat_quaternion,
)
from hsgm.types import Episode

MODELLED = frozenset(
    {
        "episode_id",
        "scene_id",
        "start_position",
        "start_rotation",
        "info",
        "goals",
        "object_category",
    }
)
_GOAL_MODELLED = frozenset({"object_id", "object_category", "position", "view_points"})
DEFAULT_SUCCESS_DISTANCE = 0.1  # habitat ObjectNav's rule (m); the paper uses 0.3


def parse_view_point(value: object, field: str, where: Where) -> ViewPoint:
    rec = read_mapping(value, field, where)
    state = read_mapping(read_field(rec, "agent_state", where, field + "."), field + ".agent_state", where)
    f = field + ".agent_state."
    pos = read_vector(read_field(state, "position", where, f), 3, f + "position", where)
    quat = read_vector(read_field(state, "rotation", where, f), 4, f + "rotation", where)
    iou = read_float(rec.get("iou", 1.0), field + ".iou", where)
    return ViewPoint(habitat_to_internal(pos), habitat_quaternion_to_yaw(quat), iou, tuple(quat.tolist()))


def write_view_point(vp: ViewPoint) -> dict[str, Any]:
    rot = list(vp.rotation) if vp.rotation is not None else yaw_to_habitat_quaternion(vp.yaw)
    pos = internal_to_habitat(vp.position).tolist()
    return {"agent_state": {"position": pos, "rotation": rot}, "iou": float(vp.iou)}


def parse_goal(value: object, field: str, where: Where) -> ObjectGoal:
    rec = read_mapping(value, field, where)
    oid = read_field(rec, "object_id", where, field + ".")
    if isinstance(oid, bool) or not isinstance(oid, int | str):
        raise where.fail(field + ".object_id", "expected an integer or a string")
    category = read_str(rec.get("object_category", ""), field + ".object_category", where)
    pos = read_vector(read_field(rec, "position", where, field + "."), 3, field + ".position", where)
    vps = read_list(rec.get("view_points", []), field + ".view_points", where)
    views = tuple(parse_view_point(v, f"{field}.view_points[{i}]", where) for i, v in enumerate(vps))
    extra = {k: v for k, v in rec.items() if k not in _GOAL_MODELLED}
    return ObjectGoal(oid, category, habitat_to_internal(pos), views, extra)


def write_goal(goal: ObjectGoal) -> dict[str, Any]:
    out: dict[str, Any] = {"object_id": goal.object_id, "object_category": goal.object_category}
    out.update(goal.extra)
    out["position"] = internal_to_habitat(goal.position).tolist()
    out["view_points"] = [write_view_point(v) for v in goal.view_points]
    return out


def parse_goals_by_category(value: object, file: str) -> dict[str, tuple[ObjectGoal, ...]]:
    where = Where(file)
    table = read_mapping(value, "goals_by_category", where)
    out: dict[str, tuple[ObjectGoal, ...]] = {}
    for key, goals in table.items():
        field = f"goals_by_category[{key!r}]"
        out[key] = tuple(parse_goal(g, f"{field}[{i}]", where) for i, g in enumerate(read_list(goals, field, where)))
    return out


def parse_episode(record: object, file: str, goals_by_category: Mapping[str, tuple[ObjectGoal, ...]]) -> Episode:
    """One ObjectNav record -> `Episode` whose goals come from `goals_by_category`."""
    rec = read_mapping(record, "episodes[]", Where(file))
    where = Where(file, read_episode_id(rec, Where(file)))
    scene_id = check_scene_id(read_str(read_field(rec, "scene_id", where), "scene_id", where), where)
    category = read_str(read_field(rec, "object_category", where), "object_category", where)
    start, yaw, quat = read_start(rec, where)
    extra: dict[str, Any] = {k: v for k, v in rec.items() if k not in MODELLED}
    extra["start_rotation"] = quat
    extra["_episode_id_type"] = type(rec["episode_id"]).__name__
    geodesic = None
    if "info" in rec:
        info = read_mapping(rec["info"], "info", where)
        if "geodesic_distance" in info:
            geodesic = read_float(info["geodesic_distance"], "info.geodesic_distance", where)
        for key in ("euclidean_distance",):
            if key in info:
                read_float(info[key], f"info.{key}", where)
        extra["info"] = {k: v for k, v in info.items() if k != "geodesic_distance"}
    inline = read_list(rec.get("goals", []), "goals", where)
    if inline:
        extra["goals"] = inline
    objs = goals_by_category.get(goals_key(scene_id, category), ())
    if "object_name" in rec:
        objs = named_goals(objs, read_str(rec["object_name"], "object_name", where), where)
    goals = tuple(g.as_goal(DEFAULT_SUCCESS_DISTANCE) for g in objs)
    return Episode(
        episode_id=where.episode_id or "",
        scene_id=scene_id,
        start_position=start,
        start_yaw=yaw,
        goals=goals,
        geodesic_distance=geodesic,
        object_category=category,
        extra=extra,
    )


def named_goals(objs: tuple[ObjectGoal, ...], name: str, where: Where) -> tuple[ObjectGoal, ...]:
    """The goal objects called `name` (an episode's `object_name`); raises when there is none."""
    out = tuple(g for g in objs if g.extra.get("name") == name)
    if objs and not out:
        raise where.fail("object_name", f"no goal object of its category is named '{name}'")
    return out


def write_episode(episode: Episode) -> dict[str, Any]:
    """`Episode` -> an ObjectNav record (goals stay in `goals_by_category`)."""
    extra = episode.extra
    out = record_head(episode, MODELLED, default_id_type="str")
    out["scene_id"] = episode.scene_id
    out.update(write_start(episode))
    info = dict(extra.get("info", {}))
    if episode.geodesic_distance is not None:
        info["geodesic_distance"] = float(episode.geodesic_distance)
    out["info"] = info
    out["goals"] = list(extra.get("goals", []))
    out["object_category"] = episode.object_category
    return out
