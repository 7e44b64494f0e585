"""Read and write VLN-CE episode files (`.json.gz` or `.json`): R2R-CE, RxR-CE, ObjectNav, `_gt`.

Layouts: R2R-CE `{split}/{split}.json.gz` (+ `{split}_gt.json.gz`), RxR-CE
`{split}/{split}_{role}.json.gz` (+ `{split}_{role}_gt.json.gz`), ObjectNav
`{split}/{split}.json.gz`. Files are habitat's y-up frame; `Dataset` is internal z-up.
"""

from __future__ import annotations

import gzip
import json
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

from hsgm.datasets import objectnav, r2r
from hsgm.datasets.dataset import KINDS, Dataset, GroundTruth, goals_key
from hsgm.datasets.validate import (
    Where,
    read_field,
    read_int,
    read_int_list,
    read_list,
    read_mapping,
    read_points,
)
from hsgm.errors import DatasetError
from hsgm.geometry.frames import habitat_to_internal, internal_to_habitat
from hsgm.types import Episode

ROLES: tuple[str, ...] = ("guide", "follower")
_SUFFIXES = (".json.gz", ".json")


def read_json(path: str | Path) -> Any:
    """Parse a `.json` or `.json.gz` file (gzip detected by its magic bytes)."""
    path = Path(path)
    if not path.is_file():
        raise DatasetError(f"{path}: episode file not found; check the path or the dataset name")
    raw = path.read_bytes()
    try:
        text = gzip.decompress(raw) if raw[:2] == b"\x1f\x8b" else raw
        return json.loads(text)
    except (OSError, EOFError, ValueError) as exc:
        raise DatasetError(f"{path}: not valid (gzipped) JSON ({exc}); regenerate or re-download it") from exc


def write_json(data: Any, path: str | Path) -> Path:
    """Write JSON, gzipped when the name ends in `.gz`; parent folders are created."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    text = json.dumps(data, separators=(",", ":"), allow_nan=False).encode()
    if path.name.endswith(".gz"):
        path.write_bytes(gzip.compress(text, compresslevel=6, mtime=0))
    else:
        path.write_bytes(text)
    return path


def split_stem(path: Path) -> str:
    """`val_unseen.json.gz` -> `val_unseen`."""
    name = path.name
    for suffix in _SUFFIXES:
        if name.endswith(suffix):
            return name[: -len(suffix)]
    return path.stem


def gt_path_for(path: str | Path) -> Path:
    """The `_gt` file beside an episode file (same compression)."""
    path = Path(path)
    suffix = ".json.gz" if path.name.endswith(".gz") else ".json"
    return path.with_name(split_stem(path) + "_gt" + suffix)


def detect_kind(data: Mapping[str, Any], path: Path) -> str:
    """'objectnav', 'rxr' or 'r2r' from the file's content (and its name for RxR roles)."""
    if "goals_by_category" in data:
        return "objectnav"
    episodes = data.get("episodes")
    first = episodes[0] if isinstance(episodes, list) and episodes and isinstance(episodes[0], dict) else {}
    if "object_category" in first:
        return "objectnav"
    inst = first.get("instruction") if isinstance(first, dict) else None
    if isinstance(inst, dict) and ("timed_instruction" in inst or "annotator_id" in inst):
        return "rxr"
    if "instruction_vocab" not in data and split_stem(path).endswith(tuple("_" + r for r in ROLES)):
        return "rxr"
    return "r2r"


def load_dataset(path: str | Path, kind: str | None = None, with_gt: bool = True) -> Dataset:
    """Load an episode file; the `_gt` file beside it (if any) fills `gt` and `gt_locations`.

    Raises `DatasetError` naming file, episode id and field for the first bad value.
    """
    path = Path(path)
    if path.is_dir():
        path = find_episode_file(path)
    data = read_json(path)
    top = read_mapping(data, "<root>", Where(str(path)))
    episodes_raw = read_list(read_field(top, "episodes", Where(str(path))), "episodes", Where(str(path)))
    kind = kind or detect_kind(top, path)
    if kind not in KINDS:
        raise DatasetError(f"{path}: unknown dataset kind '{kind}'; use one of {', '.join(KINDS)}")
    goals_by_category = {}
    if kind == "objectnav":
        goals_by_category = objectnav.parse_goals_by_category(top.get("goals_by_category", {}), str(path))
        episodes = tuple(objectnav.parse_episode(e, str(path), goals_by_category) for e in episodes_raw)
    else:
        episodes = tuple(r2r.parse_episode(e, str(path)) for e in episodes_raw)
    _check_unique_ids(episodes, path)
    vocab = top.get("instruction_vocab")
    if vocab is not None:
        vocab = read_mapping(vocab, "instruction_vocab", Where(str(path)))
    extra = {k: v for k, v in top.items() if k not in ("episodes", "instruction_vocab", "goals_by_category")}
    dataset = Dataset(kind, episodes, path, vocab, {}, goals_by_category, extra)
    gt_file = gt_path_for(path)
    if with_gt and kind != "objectnav" and gt_file.is_file():
        dataset = attach_gt(dataset, load_gt(gt_file))
    return dataset


def _check_unique_ids(episodes: tuple[Episode, ...], path: Path) -> None:
    seen: set[str] = set()
    for e in episodes:
        if e.episode_id in seen:
            raise Where(str(path), e.episode_id).fail("episode_id", "appears twice; episode ids must be unique")
        seen.add(e.episode_id)


def find_episode_file(directory: Path) -> Path:
    """`split/` -> `split/split.json.gz` (or the one non-`_gt` episode file in it)."""
    for suffix in _SUFFIXES:
        candidate = directory / (directory.name + suffix)
        if candidate.is_file():
            return candidate
    files = sorted(p for p in directory.iterdir() if p.name.endswith(_SUFFIXES) and not split_stem(p).endswith("_gt"))
    if len(files) == 1:
        return files[0]
    names = ", ".join(p.name for p in files) or "none"
    raise DatasetError(f"{directory}: expected one episode file in the folder, found {names}; give the file")


def load_gt(path: str | Path) -> dict[str, GroundTruth]:
    """A `_gt` file -> {episode id: GroundTruth} (locations in the internal frame)."""
    path = Path(path)
    data = read_mapping(read_json(path), "<root>", Where(str(path)))
    out: dict[str, GroundTruth] = {}
    for key, value in data.items():
        where = Where(str(path), str(key))
        rec = read_mapping(value, "gt", where)
        actions = read_int_list(read_field(rec, "actions", where), "actions", where)
        if any(a not in (0, 1, 2, 3) for a in actions):
            raise where.fail("actions", "action ids must be 0 STOP, 1 FORWARD, 2 LEFT or 3 RIGHT")
        steps = read_int(read_field(rec, "forward_steps", where), "forward_steps", where)
        locations = read_points(read_field(rec, "locations", where), "locations", where)
        out[str(key)] = GroundTruth(tuple(actions), steps, habitat_to_internal(locations))
    return out


def write_gt(gt: Mapping[str, GroundTruth], path: str | Path) -> Path:
    data = {
        str(k): {
            "actions": [int(a) for a in v.actions],
            "forward_steps": int(v.forward_steps),
            "locations": internal_to_habitat(v.locations).tolist(),
        }
        for k, v in gt.items()
    }
    return write_json(data, path)


def attach_gt(dataset: Dataset, gt: Mapping[str, GroundTruth]) -> Dataset:
    """Set `gt` and each episode's `gt_locations` from a `_gt` table."""
    episodes = tuple(
        replace(e, gt_locations=gt[e.episode_id].locations) if e.episode_id in gt else e for e in dataset.episodes
    )
    return replace(dataset, episodes=episodes, gt=dict(gt))


def dataset_to_json(dataset: Dataset) -> dict[str, Any]:
    """The file's JSON object for `dataset` (habitat frame)."""
    out: dict[str, Any] = dict(dataset.extra)
    if dataset.kind == "objectnav":
        out["episodes"] = [objectnav.write_episode(e) for e in dataset.episodes]
        out["goals_by_category"] = {
            k: [objectnav.write_goal(g) for g in goals] for k, goals in dataset.goals_by_category.items()
        }
    else:
        out["episodes"] = [r2r.write_episode(e) for e in dataset.episodes]
        if dataset.vocab is not None:
            out["instruction_vocab"] = dict(dataset.vocab)
    return out


def save_dataset(dataset: Dataset, path: str | Path, with_gt: bool = True) -> Path:
    """Write `dataset` to `path` and, when it has ground truth, the `_gt` file beside it."""
    path = Path(path)
    write_json(dataset_to_json(dataset), path)
    if with_gt and dataset.gt:
        write_gt(dataset.gt, gt_path_for(path))
    return path


def rxr_file(split_dir: str | Path, role: str = "guide") -> Path:
    """RxR-CE's `{split}/{split}_{role}.json.gz` for a split folder."""
    if role not in ROLES:
        raise DatasetError(f"unknown RxR role '{role}'; use one of {', '.join(ROLES)}")
    split_dir = Path(split_dir)
    return split_dir / f"{split_dir.name}_{role}.json.gz"


def object_goals(dataset: Dataset, episode: Episode) -> tuple[Any, ...]:
    """The `ObjectGoal`s of an ObjectNav episode (empty when the category has none); of its
    `object_name` only, when it is targeted by a fine-grained name."""
    objs = dataset.goals_by_category.get(goals_key(episode.scene_id, episode.object_category or ""), ())
    name = episode.extra.get("object_name")
    return objs if name is None else tuple(g for g in objs if g.extra.get("name") == name)


def check_file(path: str | Path, max_errors: int = 5) -> tuple[Dataset | None, list[str]]:
    """Load `path`, collecting up to `max_errors` messages (one per bad episode)."""
    try:
        return load_dataset(path), []
    except DatasetError as first:
        errors = [str(first)]
    path = Path(path)
    if path.is_dir():
        path = find_episode_file(path)
    try:
        top = read_mapping(read_json(path), "<root>", Where(str(path)))
        records = read_list(read_field(top, "episodes", Where(str(path))), "episodes", Where(str(path)))
        kind = detect_kind(top, path)
        table = objectnav.parse_goals_by_category(top.get("goals_by_category", {}), str(path))
    except DatasetError:
        return None, errors
    for rec in records:
        try:
            if kind == "objectnav":
                objectnav.parse_episode(rec, str(path), table)
            else:
                r2r.parse_episode(rec, str(path))
        except DatasetError as exc:
            if str(exc) not in errors:
                errors.append(str(exc))
        if len(errors) >= max_errors:
            break
    return None, errors
