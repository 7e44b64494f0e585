"""R2R-CE and RxR-CE episode records <-> `Episode` (habitat y-up in files, z-up inside).

R2R-CE: `{split}/{split}.json.gz` with `episodes` and `instruction_vocab`.
RxR-CE: `{split}/{split}_{role}.json.gz`, no vocabulary; the instruction adds
`language`, `instruction_id`, `annotator_id`, `edit_distance`, `timed_instruction`.
A test split has no `goals`, `reference_path` or `info`.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from hsgm.datasets.validate import (
    Where,
    check_scene_id,
    read_episode_id,
    read_field,
    read_float,
    read_int,
    read_list,
    read_mapping,
    read_points,
    read_str,
    read_vector,
)
from hsgm.geometry.frames import (
    habitat_quaternion_to_yaw,
    habitat_to_internal,
    internal_to_habitat,
    yaw_to_habitat_quaternion,
)
from hsgm.types import Episode, Goal, Instruction

MODELLED = frozenset(
    {
        "episode_id",
        "trajectory_id",
        "scene_id",
        "start_position",
        "start_rotation",
        "info",
        "goals",
        "reference_path",
        "instruction",
    }
)
_INSTRUCTION_MODELLED = frozenset({"instruction_text", "instruction_tokens", "language", "instruction_id"})
_WORD = re.compile(r"[a-z0-9']+|[.,!?;]")
_RXR_WORD = re.compile(r"[A-Za-z0-9']+|[^\sA-Za-z0-9']")
PAD, UNK = "<PAD>", "<UNK>"


def read_start(record: Mapping[str, Any], where: Where) -> tuple[np.ndarray, float, list[float]]:
    """Start position (internal), yaw (internal) and the file's quaternion."""
    pos = read_vector(read_field(record, "start_position", where), 3, "start_position", where)
    quat = read_vector(read_field(record, "start_rotation", where), 4, "start_rotation", where)
    if not 0.5 < float(np.linalg.norm(quat)) < 1.5:
        raise where.fail("start_rotation", f"quaternion {quat.tolist()} is not unit length")
    return habitat_to_internal(pos), habitat_quaternion_to_yaw(quat), quat.tolist()


def record_head(episode: Episode, modelled: frozenset[str], default_id_type: str) -> dict[str, Any]:
    """A record's unmodelled fields kept from reading, then `episode_id` as the file had it (int or str)."""
    extra = episode.extra
    out: dict[str, Any] = {k: v for k, v in extra.items() if k not in modelled and not k.startswith("_")}
    eid: int | str = episode.episode_id
    if extra.get("_episode_id_type", default_id_type) == "int" and episode.episode_id.lstrip("-").isdigit():
        eid = int(episode.episode_id)
    out["episode_id"] = eid
    return out


def write_start(episode: Episode) -> dict[str, Any]:
    """Start position and rotation in habitat's frame; the file's quaternion if unchanged."""
    raw = episode.extra.get("start_rotation")
    if raw is not None and abs(_angle_diff(habitat_quaternion_to_yaw(raw), episode.start_yaw)) < 1e-9:
        quat = list(raw)
    else:
        quat = yaw_to_habitat_quaternion(episode.start_yaw)
    return {
        "start_position": internal_to_habitat(episode.start_position).tolist(),
        "start_rotation": quat,
    }


def _angle_diff(a: float, b: float) -> float:
    return float((a - b + np.pi) % (2 * np.pi) - np.pi)


def parse_instruction(value: object, where: Where) -> tuple[Instruction, dict[str, Any]]:
    """The `instruction` object -> `Instruction` and its unmodelled fields."""
    rec = read_mapping(value, "instruction", where)
    text = read_str(
        read_field(rec, "instruction_text", where, "instruction."),
        "instruction.instruction_text",
        where,
    )
    tokens = read_list(rec.get("instruction_tokens", []), "instruction.instruction_tokens", where)
    for i, tok in enumerate(tokens):
        if isinstance(tok, bool) or not isinstance(tok, int | str):
            raise where.fail(f"instruction.instruction_tokens[{i}]", "expected an integer or a word")
    language = read_str(rec.get("language", "en-US"), "instruction.language", where)
    iid = rec.get("instruction_id")
    if iid is not None and (isinstance(iid, bool) or not isinstance(iid, int | str)):
        raise where.fail("instruction.instruction_id", "expected a string or an integer")
    extra = {k: v for k, v in rec.items() if k not in _INSTRUCTION_MODELLED}
    if "instruction_id" in rec:
        extra["_instruction_id_type"] = type(iid).__name__
    if "language" in rec:
        extra["_has_language"] = True
    inst = Instruction(text, tuple(tokens), language, None if iid is None else str(iid))
    return inst, extra


def write_instruction(inst: Instruction, extra: Mapping[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {k: v for k, v in extra.items() if not k.startswith("_")}
    if inst.instruction_id is not None:
        iid: int | str = inst.instruction_id
        if extra.get("_instruction_id_type") == "int" and inst.instruction_id.lstrip("-").isdigit():
            iid = int(inst.instruction_id)
        out["instruction_id"] = iid
    if inst.language != "en-US" or extra.get("_has_language") or inst.instruction_id is not None:
        out["language"] = inst.language
    out["instruction_text"] = inst.text
    out["instruction_tokens"] = list(inst.tokens)
    return out


def parse_goals(value: object, where: Where) -> tuple[Goal, ...]:
    goals = []
    for i, g in enumerate(read_list(value, "goals", where)):
        rec = read_mapping(g, f"goals[{i}]", where)
        pos = read_vector(read_field(rec, "position", where, f"goals[{i}]."), 3, f"goals[{i}].position", where)
        radius = read_float(rec.get("radius", 3.0), f"goals[{i}].radius", where)
        goals.append(Goal(habitat_to_internal(pos), radius))
    return tuple(goals)


def parse_episode(record: object, where_file: str) -> Episode:
    """One R2R-CE / RxR-CE episode record -> `Episode` (raises `DatasetError`)."""
    rec = read_mapping(record, "episodes[]", Where(where_file))
    where = Where(where_file, read_episode_id(rec, Where(where_file)))
    scene_id = check_scene_id(read_str(read_field(rec, "scene_id", where), "scene_id", where), where)
    start, yaw, quat = read_start(rec, where)
    extra: dict[str, Any] = {k: v for k, v in rec.items() if k not in MODELLED}
    extra["start_rotation"] = quat
    extra["_episode_id_type"] = type(rec["episode_id"]).__name__
    inst, inst_extra = parse_instruction(read_field(rec, "instruction", where), where)
    extra["instruction"] = inst_extra
    geodesic = None
    if "info" in rec:
        info = read_mapping(rec["info"], "info", where)
        if "geodesic_distance" in info:
            geodesic = read_float(info["geodesic_distance"], "info.geodesic_distance", where)
        extra["info"] = {k: v for k, v in info.items() if k != "geodesic_distance"}
    goals = parse_goals(rec["goals"], where) if "goals" in rec else ()
    ref = None
    if "reference_path" in rec:
        ref = habitat_to_internal(read_points(rec["reference_path"], "reference_path", where))
    traj = rec.get("trajectory_id")
    if traj is not None:
        traj = read_int(traj, "trajectory_id", where)
    return Episode(
        episode_id=where.episode_id or "",
        scene_id=scene_id,
        start_position=start,
        start_yaw=yaw,
        instruction=inst,
        goals=goals,
        reference_path=ref,
        geodesic_distance=geodesic,
        trajectory_id=traj,
        extra=extra,
    )


def write_episode(episode: Episode) -> dict[str, Any]:
    """`Episode` -> an R2R-CE / RxR-CE record (habitat frame; int ids where the format has them)."""
    extra = episode.extra
    out = record_head(episode, MODELLED, default_id_type="int")
    if episode.trajectory_id is not None:
        out["trajectory_id"] = int(episode.trajectory_id)
    out["scene_id"] = episode.scene_id
    out.update(write_start(episode))
    info_extra = extra.get("info")
    if episode.geodesic_distance is not None or info_extra is not None:
        info = dict(info_extra or {})
        if episode.geodesic_distance is not None:
            info["geodesic_distance"] = float(episode.geodesic_distance)
        out["info"] = info
    if episode.goals or episode.reference_path is not None:
        out["goals"] = [
            {"position": internal_to_habitat(g.position).tolist(), "radius": float(g.radius)} for g in episode.goals
        ]
    if episode.reference_path is not None:
        out["reference_path"] = internal_to_habitat(episode.reference_path).tolist()
    if episode.instruction is not None:
        out["instruction"] = write_instruction(episode.instruction, extra.get("instruction", {}))
    return out


def tokenize(text: str) -> list[str]:
    """Lower-cased words and punctuation marks, as R2R's vocabulary holds them."""
    return _WORD.findall(text.lower())


def tokenize_words(text: str) -> list[str]:
    """RxR-style word tokens: words (case kept) and punctuation marks."""
    return _RXR_WORD.findall(text)


def build_vocab(texts: Iterable[str]) -> dict[str, Any]:
    """An `instruction_vocab` (`word_list`, `word2idx_dict`, ...) over `texts`, PAD 0 and UNK 1."""
    words = sorted({w for t in texts for w in tokenize(t)})
    word_list = [PAD, UNK, *words]
    return {
        "word_list": word_list,
        "word2idx_dict": {w: i for i, w in enumerate(word_list)},
        "num_vocab": len(word_list),
        "UNK_INDEX": 1,
        "PAD_INDEX": 0,
    }


def encode(text: str, vocab: Mapping[str, Any]) -> tuple[int, ...]:
    """Token ids of `text` under `vocab` (unknown words -> UNK_INDEX)."""
    index = vocab.get("word2idx_dict") or {w: i for i, w in enumerate(vocab["word_list"])}
    unk = int(vocab.get("UNK_INDEX", 1))
    return tuple(int(index.get(w, unk)) for w in tokenize(text))
