"""Built-in named splits, generated on first use and cached in VLN-CE's directory layout.

`data_dir()/datasets/<name>/...`: `synth-r2r/val_unseen/val_unseen.json.gz` (+ `_gt`),
`synth-rxr/val_unseen/val_unseen_guide.json.gz` (+ `_gt`), `synth-objectnav/val/val.json.gz`.
Their `scene_id`s (e.g. `house_v1_s1_2f.glb`) resolve against `data_dir()/scenes`, where
`hsgm.scenes.builtin` caches the built-in houses. Every command takes a split name
or a path to a VLN-CE file (`resolve_dataset`).

The `-open` splits use the open-style houses (open-plan zones, named objects, more
room types): `synth-r2r-open/val_unseen` (houses 0-11, human-style instructions),
`synth-r2r-open/train` (houses 12-19, for development) and `synth-objectnav-open/val`
(targets by fine-grained name where a category has several names, else by category).
They carry their own generator version, so changing them never rebuilds (or changes)
the splits above.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from hsgm.datasets.dataset import Dataset
from hsgm.datasets.formats import load_dataset, save_dataset
from hsgm.datasets.generate import SceneSource, VlnGenConfig, generate_vln
from hsgm.datasets.objectnav_gen import ObjectNavGenConfig, generate_objectnav
from hsgm.datasets.validate import Where, resolve_scene_path
from hsgm.errors import DatasetError
from hsgm.paths import data_dir
from hsgm.scenes.model import Scene

GENERATOR_VERSION = "5"  # bump when generation changes: cached splits are then rebuilt
OPEN_GENERATOR_VERSION = "1"  # the same for the -open splits (human style, named targets)
STAMP = "hsgm_generator.json"


@dataclass(frozen=True)
class BuiltinSplit:
    """A named split: kind, the built-in houses it uses, episodes per house, seed, file name.

    `family` picks the houses ("spine": `builtin_house`, "open": `builtin_open_house`);
    `style` the instruction style ("" = the kind's own); `by_name` the share of ObjectNav
    targets given by fine-grained name.
    """

    name: str
    kind: str
    houses: tuple[int, ...]
    episodes_per_house: int
    seed: int
    file_name: str
    family: str = "spine"
    style: str = ""
    by_name: float = 0.0
    cross_floor: float = 0.3  # share of episodes on another floor, in two-floor houses

    @property
    def folder(self) -> Path:
        return Path(*self.name.split("/"))

    @property
    def version(self) -> str:
        """The stamp of a generated split: the generator's version and the houses' (either rebuilds it)."""
        from hsgm.scenes import builtin

        if self.family == "open":
            return f"open{OPEN_GENERATOR_VERSION}+houses{builtin.OPEN_GENERATOR_VERSION}"
        return f"{GENERATOR_VERSION}+houses{builtin.GENERATOR_VERSION}"


BUILTIN_SPLITS: dict[str, BuiltinSplit] = {
    s.name: s
    for s in (
        BuiltinSplit("synth-r2r/val_unseen", "r2r", tuple(range(12)), 20, 11, "val_unseen.json.gz"),
        BuiltinSplit("synth-rxr/val_unseen", "rxr", tuple(range(12)), 10, 12, "val_unseen_guide.json.gz"),
        BuiltinSplit("synth-objectnav/val", "objectnav", tuple(range(12)), 10, 13, "val.json.gz"),
        BuiltinSplit("synth-r2r-open/val_unseen", "r2r", tuple(range(12)), 20, 21, "val_unseen.json.gz",
                     family="open", style="human", cross_floor=0.35),
        BuiltinSplit("synth-r2r-open/train", "r2r", tuple(range(12, 20)), 40, 22, "train.json.gz",
                     family="open", style="human", cross_floor=0.35),
        BuiltinSplit("synth-objectnav-open/val", "objectnav", tuple(range(12)), 10, 23, "val.json.gz",
                     family="open", by_name=0.7),
    )
}  # fmt: skip


def scenes_dir() -> Path:
    """Where built-in scenes live and `scene_id`s resolve: `data_dir()/scenes`."""
    return data_dir() / "scenes"


def datasets_dir() -> Path:
    return data_dir() / "datasets"


def house_scene_id(index: int) -> str:
    """The `scene_id` of built-in house `index`: its cache path relative to the scenes dir."""
    from hsgm.scenes.builtin import builtin_path

    return builtin_path(index).relative_to(data_dir() / "scenes").as_posix()


def scene_path(scene_id: str, root: Path | None = None, where: Where | None = None) -> Path:
    """The scene file of a `scene_id` (refused if it would leave the scenes directory)."""
    return resolve_scene_path(scene_id, root or scenes_dir(), where)


def builtin_house_source(index: int, root: Path | None = None) -> SceneSource:
    """Built-in house `index`, written under the scenes directory if missing, with its navmesh."""
    from hsgm.scenes.builtin import builtin_house

    scene = builtin_house(index)
    return scene_source(scene, house_scene_id(index), root)


def open_house_source(index: int, root: Path | None = None) -> SceneSource:
    """Built-in open-style house `index` (`hsgm.scenes.builtin.builtin_open_house`) with its navmesh."""
    from hsgm.scenes.builtin import builtin_open_house, builtin_open_path

    scene_id = builtin_open_path(index).relative_to(data_dir() / "scenes").as_posix()
    return scene_source(builtin_open_house(index), scene_id, root)


def scene_source(scene: Scene, scene_id: str, root: Path | None = None) -> SceneSource:
    """Save `scene` as `scene_id` under `root` (if not there yet) and build its navmesh."""
    from hsgm.scenes.io import save_scene
    from hsgm.sim.navmesh import NavMesh

    path = scene_path(scene_id, root)
    if not path.is_file():
        save_scene(scene, path)
    return SceneSource(scene, scene_id, NavMesh.from_scene(scene))


def generate_split(split: BuiltinSplit, sources: Sequence[SceneSource]) -> Dataset:
    """The episodes of a named split over `sources` (deterministic)."""
    if split.kind == "objectnav":
        cfg = ObjectNavGenConfig(
            episodes_per_scene=split.episodes_per_house, seed=split.seed, by_name_fraction=split.by_name
        )
        return generate_objectnav(sources, cfg)
    vcfg = VlnGenConfig(
        style=split.style or split.kind,
        episodes_per_scene=split.episodes_per_house,
        seed=split.seed,
        cross_floor_fraction=split.cross_floor,
    )
    return generate_vln(sources, vcfg)


def split_file(split: BuiltinSplit, root: Path | None = None) -> Path:
    return (root or datasets_dir()) / split.folder / split.file_name


def ensure_split(
    name: str,
    force: bool = False,
    make_sources: Callable[[BuiltinSplit], Sequence[SceneSource]] | None = None,
) -> Path:
    """Path of a built-in split's episode file, generating and caching it when missing or stale.

    `make_sources` overrides the scenes (tests); by default the split's built-in houses.
    The split is written to a temporary folder and moved into place, so a reader never
    sees half a split.
    """
    split = builtin_split(name)
    target = split_file(split)
    if not force and _stamp_ok(target.parent, split):
        return target
    sources = (make_sources or _house_sources)(split)
    dataset = generate_split(split, sources)
    datasets_dir().mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=".tmp-", dir=datasets_dir()))
    save_dataset(dataset, tmp / split.file_name)
    stamp = {"name": split.name, "version": split.version, "episodes": len(dataset)}
    (tmp / STAMP).write_text(json.dumps(stamp))
    target.parent.parent.mkdir(parents=True, exist_ok=True)
    if not force and _stamp_ok(target.parent, split):  # another process finished first: keep theirs
        shutil.rmtree(tmp, ignore_errors=True)
        return target
    if target.parent.exists():
        shutil.rmtree(target.parent, ignore_errors=True)
    try:
        os.replace(tmp, target.parent)
    except OSError:  # another process put it there first
        shutil.rmtree(tmp, ignore_errors=True)
    return target


def _house_sources(split: BuiltinSplit) -> list[SceneSource]:
    make = open_house_source if split.family == "open" else builtin_house_source
    return [make(i) for i in split.houses]


def _stamp_ok(folder: Path, split: BuiltinSplit) -> bool:
    try:
        stamp = json.loads((folder / STAMP).read_text())
    except (OSError, ValueError):
        return False
    return bool(stamp.get("version") == split.version)


def split_group(name: str) -> list[str]:
    """Split names for `generate --builtin`: 'all' (the spine-house splits), 'open', 'every', or one name."""
    groups = {
        "all": [s.name for s in BUILTIN_SPLITS.values() if s.family == "spine"],
        "open": [s.name for s in BUILTIN_SPLITS.values() if s.family == "open"],
        "every": list(BUILTIN_SPLITS),
    }
    return groups.get(name) or [builtin_split(name).name]


def builtin_split(name: str) -> BuiltinSplit:
    if name not in BUILTIN_SPLITS:
        raise DatasetError(f"unknown dataset '{name}'; built-in splits: {', '.join(BUILTIN_SPLITS)}")
    return BUILTIN_SPLITS[name]


def resolve_dataset(name_or_path: str | Path) -> Path:
    """A built-in split name (generated on first use) or an existing file / split folder."""
    if str(name_or_path) in BUILTIN_SPLITS:
        return ensure_split(str(name_or_path))
    path = Path(name_or_path).expanduser()
    if path.exists():
        return path
    raise DatasetError(
        f"'{name_or_path}' is neither a file nor a built-in split; "
        f"give a path to a VLN-CE .json.gz or one of {', '.join(BUILTIN_SPLITS)}"
    )


def dataset_scenes(dataset: Dataset, root: Path | None = None) -> dict[str, Scene]:
    """The scenes of `dataset` found under the scenes directory (or `root`), by `scene_id`."""
    from hsgm.scenes.io import load_scene

    out: dict[str, Scene] = {}
    for scene_id in dataset.scene_ids:
        try:
            path = scene_path(scene_id, root)
        except DatasetError:
            continue
        if path.is_file():
            out[scene_id] = load_scene(path)
    return out


def load_named(name_or_path: str | Path) -> Dataset:
    """Load a built-in split by name, or a VLN-CE file / split folder by path."""
    return load_dataset(resolve_dataset(name_or_path))
