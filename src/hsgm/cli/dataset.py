"""`hsgm dataset`: validate, summarise and generate VLN-CE episode files."""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from hsgm.errors import DatasetError

if TYPE_CHECKING:
    from hsgm.datasets.dataset import Dataset
    from hsgm.datasets.generate import SceneSource

app = typer.Typer(no_args_is_help=True, add_completion=False, pretty_exceptions_enable=False)

KIND_FILES = {"r2r": "{split}.json.gz", "rxr": "{split}_guide.json.gz", "objectnav": "{split}.json.gz"}


@app.command()
def validate(
    path: Annotated[str, typer.Argument(help="VLN-CE .json(.gz), split folder or built-in name")],
    max_errors: Annotated[int, typer.Option(help="how many errors to list at most")] = 5,
) -> None:
    """Check every episode; print 'N episodes, M scenes' (exit 0) or the first errors (exit 2)."""
    from hsgm.datasets.formats import check_file
    from hsgm.datasets.splits import resolve_dataset

    dataset, errors = check_file(resolve_dataset(path), max_errors)
    if dataset is None:
        for line in errors:
            print(f"hsgm: error: {line}", file=sys.stderr)
        raise typer.Exit(2)
    print(f"{len(dataset)} episodes, {len(dataset.scene_ids)} scenes")


@app.command()
def stats(
    path: Annotated[str, typer.Argument(help="built-in split name (synth-r2r/val_unseen) or path")],
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
) -> None:
    """Episodes, scenes, geodesic distances, instruction length and sentences, multi-floor share,
    and (for scenes found under the scenes directory) rooms, open-plan share and triangles."""
    from hsgm.datasets.splits import dataset_scenes, load_named
    from hsgm.datasets.stats import dataset_stats

    dataset = load_named(path)
    result = dataset_stats(dataset, dataset_scenes(dataset))
    if as_json:
        print(json.dumps(result))
        return
    for key, value in result.items():
        shown = f"{value:.3f}" if isinstance(value, float) else str(value)
        print(f"{key:24s} {shown}")


@app.command()
def generate(
    kind: Annotated[str, typer.Option(help="r2r, rxr or objectnav")] = "r2r",
    out: Annotated[Path | None, typer.Option(help="episode file to write (split/split.json.gz)")] = None,
    houses: Annotated[str, typer.Option(help="built-in house indices: '0,3,5' or '0-9'")] = "0",
    open_houses: Annotated[bool, typer.Option("--open", help="the open-style built-in houses (0-19)")] = False,
    instruction_style: Annotated[
        str | None, typer.Option(help="r2r (phrase bank), rxr, or human (R2R-CE train's style); default: the kind's")
    ] = None,
    by_name: Annotated[float, typer.Option(help="objectnav: share of targets by fine-grained name")] = 0.0,
    scene: Annotated[list[Path] | None, typer.Option(help="scene .glb files instead of houses")] = None,
    scenes_dir: Annotated[Path | None, typer.Option(help="root that scene ids are relative to")] = None,
    episodes_per_scene: Annotated[int, typer.Option(help="episodes per scene")] = 20,
    seed: Annotated[int, typer.Option(help="random seed (same seed, same episodes)")] = 0,
    builtin: Annotated[
        str | None,
        typer.Option(help="generate a built-in split; 'all': the spine-house ones, 'open': the -open ones, 'every'"),
    ] = None,
    force: Annotated[bool, typer.Option(help="with --builtin: regenerate even when cached")] = False,
) -> None:
    """Generate R2R-, RxR- or ObjectNav-style episodes (with `_gt` files) on our scenes.

    `--kind r2r --instruction-style human` words R2R-CE episodes as people write them.
    """
    from hsgm.datasets.splits import ensure_split, split_group

    start = time.perf_counter()
    if builtin is not None:
        names = split_group(builtin)
        for name in names:
            print(f"{name}: {ensure_split(name, force=force)}")
        print(f"done in {time.perf_counter() - start:.1f} s")
        return
    if kind not in KIND_FILES:
        raise DatasetError(f"--kind must be r2r, rxr or objectnav, got '{kind}'")
    style = _style(kind, instruction_style)
    if out is None:
        raise DatasetError("give --out PATH for the episode file (e.g. out/val_unseen/val_unseen.json.gz)")
    sources = _sources(houses, scene or [], scenes_dir, open_houses)
    dataset = _generate(kind, sources, episodes_per_scene, seed, style, by_name)
    from hsgm.datasets.formats import save_dataset

    path = save_dataset(dataset, out)
    took = time.perf_counter() - start
    print(f"{path}: {len(dataset)} episodes, {len(dataset.scene_ids)} scenes in {took:.1f} s")


def _style(kind: str, style: str | None) -> str:
    """The instruction style: the kind's own, or 'human' for R2R-CE files worded as people write."""
    if style is None or style == kind:
        return kind
    if kind == "r2r" and style == "human":
        return style
    raise DatasetError(f"--instruction-style '{style}' does not fit --kind {kind}; use human with --kind r2r")


def _generate(kind: str, sources: list[SceneSource], per_scene: int, seed: int, style: str, by_name: float) -> Dataset:
    from hsgm.datasets.generate import VlnGenConfig, generate_vln
    from hsgm.datasets.objectnav_gen import ObjectNavGenConfig, generate_objectnav

    if kind == "objectnav":
        cfg = ObjectNavGenConfig(episodes_per_scene=per_scene, seed=seed, by_name_fraction=by_name)
        return generate_objectnav(sources, cfg)
    return generate_vln(sources, VlnGenConfig(style=style, episodes_per_scene=per_scene, seed=seed))


def _sources(houses: str, scenes: list[Path], root: Path | None, open_style: bool = False) -> list[SceneSource]:
    from hsgm.datasets.splits import builtin_house_source, open_house_source, scene_source

    if not scenes:
        make = open_house_source if open_style else builtin_house_source
        return [make(i) for i in parse_indices(houses)]
    from hsgm.scenes.io import load_scene

    out = []
    for path in scenes:
        base = (root or path.parent.parent).resolve()
        try:
            scene_id = path.resolve().relative_to(base).as_posix()
        except ValueError as exc:
            raise DatasetError(f"{path}: scene is not inside the scenes directory {base}; pass --scenes-dir") from exc
        out.append(scene_source(load_scene(path), scene_id, base))
    return out


def parse_indices(text: str) -> list[int]:
    """'0,3,5-7' -> [0, 3, 5, 6, 7]."""
    out: list[int] = []
    try:
        for part in filter(None, (p.strip() for p in text.split(","))):
            if "-" in part:
                a, b = part.split("-", 1)
                out.extend(range(int(a), int(b) + 1))
            else:
                out.append(int(part))
    except ValueError as exc:
        raise DatasetError(f"--houses: '{text}' is not a list of indices like '0,3,5-7'") from exc
    return out
