"""`hsgm eval`: run a planner over a dataset and print VLN-CE metrics."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path
from typing import Annotated, Any

import typer

from hsgm.cli.common import print_json, to_jsonable
from hsgm.errors import ConfigError

PlannerName = Annotated[str | None, typer.Option(help="heuristic | oracle | vlm (default: the preset's)")]
# each shortcut flag sets one path of the experiment tree (`hsgm config show` prints the tree)
SHORTCUTS: dict[str, str] = {
    "dataset": "run.dataset", "scenes_dir": "run.scenes_dir", "action_space": "env.action_space",
    "max_steps": "env.max_steps", "limit": "run.limit", "every": "run.every", "resume": "run.resume",
    "retry_failed": "run.retry_failed", "workers": "run.workers", "concurrency": "run.concurrency",
    "ray_address": "run.ray_address", "episode_time_limit": "run.episode_time_limit_s",
    "segmenter": "segmenter.kind", "yoloe_weights": "segmenter.yoloe.weights",
    "objectnav_success": "run.objectnav_success_m", "images": "run.save_images",
}
VLM_SHORTCUTS: dict[str, str] = {  # applied when the planner is the VLM
    "vlm_base_url": "planner.base_url", "vlm_model": "planner.model", "vlm_api_key_env": "planner.api_key_env",
    "vlm_cache": "planner.cache_dir", "vlm_timeout": "planner.timeout_s",
}


def eval_command(
    preset: Annotated[str, typer.Option(help="settings preset: paper, vlnce-standard, ours, optionally with "
                                              "ablations (paper,no-cot); `hsgm config show` prints it")] = "ours",
    set_: Annotated[list[str] | None, typer.Option("--set", help="PATH=VALUE into the settings tree, e.g. "
                                                                  "planner.history_length=16 (repeatable)")] = None,
    dataset: Annotated[str | None, typer.Option(help="built-in split name (e.g. synth-r2r/val_unseen) or a VLN-CE file")] = None,
    planner: PlannerName = None,
    scenes_dir: Annotated[Path | None, typer.Option(help="where episode scene_ids resolve (default: built-in data dir)")] = None,
    action_space: Annotated[str | None, typer.Option(help="vlnce (15 deg / 0.25 m) or polar (turn, then <= 1 m)")] = None,
    max_steps: Annotated[int | None, typer.Option(min=1, help="steps per episode before it is cut off")] = None,
    limit: Annotated[int | None, typer.Option(min=1, help="only the first N episodes")] = None,
    every: Annotated[int | None, typer.Option(min=1, help="every K-th episode (a sample over all scenes)")] = None,
    out: Annotated[Path, typer.Option(help="run directory")] = Path("runs/eval"),
    json_out: Annotated[bool, typer.Option("--json", help="print the summary JSON as the last line")] = False,
    resume: Annotated[bool | None, typer.Option("--resume", help="continue a run: skip episodes already in "
                                                "OUT/episodes.jsonl (refused when the settings differ from OUT/run.json)")] = None,
    retry_failed: Annotated[bool | None, typer.Option("--retry-failed", help="with --resume: run the failed episodes "
                                                      "again (their old errors stay in the record's history)")] = None,
    workers: Annotated[int | None, typer.Option(min=1, help="worker processes (Ray on this machine when > 1)")] = None,
    concurrency: Annotated[int | None, typer.Option(min=1, help="episodes in flight per worker (for network-bound planners)")] = None,
    ray_address: Annotated[str | None, typer.Option(help="join this Ray cluster (e.g. auto or host:port)")] = None,
    episode_time_limit: Annotated[float | None, typer.Option(help="wall-clock seconds per episode")] = None,
    segmenter: Annotated[str | None, typer.Option(help="gt (simulator instances) or yoloe")] = None,
    yoloe_weights: Annotated[Path | None, typer.Option(help="YOLO-E weights (.pt) for --segmenter yoloe")] = None,
    ablations: Annotated[str | None, typer.Option(help="run presets on the same episodes: all, bev, modules or a list")] = None,
    objectnav_success: Annotated[float | None, typer.Option(help="ObjectNav success distance (m): habitat 0.1, paper 0.3")] = None,
    images: Annotated[bool | None, typer.Option("--images/--no-images", help="save decision images and video frames for reports")] = None,
    vlm_base_url: Annotated[str | None, typer.Option(help="OpenAI-compatible server, e.g. http://127.0.0.1:8000/v1")] = None,
    vlm_model: Annotated[str | None, typer.Option(help="model name as the server knows it")] = None,
    vlm_api_key_env: Annotated[str | None, typer.Option(help="environment variable that holds the API key")] = None,
    vlm_cache: Annotated[Path | None, typer.Option(help="completion cache directory (default OUT/vlm_cache); keyed "
                                                         "by server URL, model and request, so it may be shared")] = None,
    vlm_timeout: Annotated[float | None, typer.Option(help="seconds per VLM request (> 0)")] = None,
) -> None:
    """Evaluate a planner; writes OUT/episodes.jsonl, summary.json and summary.md (run.json: the settings tree)."""
    if vlm_timeout is not None and not vlm_timeout > 0:
        raise ConfigError(f"--vlm-timeout must be > 0 seconds, got {vlm_timeout}")
    given = locals()
    tree = _tree(preset, planner, set_ or [], {path: given[flag] for flag, path in SHORTCUTS.items()},
                 {path: given[flag] for flag, path in VLM_SHORTCUTS.items()}, out, json_out)
    settings, run = tree.episode_settings(), tree.run
    if ablations:
        summary = _run_ablations(run.dataset, run, out, ablations, tree)
    else:
        summary = _run_one(run.dataset, settings, run, out, tree)
    if json_out:
        keys = ("episodes", "success", "spl", "ne", "osr", "ndtw", "sdtw", "tokens_per_episode", "failures",
                "mean_steps")
        print_json({k: summary[k] for k in keys if k in summary} | {"out": str(out)})


def _tree(preset: str, planner: str | None, assignments: list[str], shortcuts: dict[str, Any],
          vlm_shortcuts: dict[str, Any], out: Path, json_out: bool) -> Any:
    """The resolved experiment tree: the preset, --planner, the shortcut flags given, then each --set."""
    from hsgm.planning.vlm import VLMConfig
    from hsgm.presets import preset as build

    tree = build(preset)
    if planner is not None:
        tree = tree.with_planner(planner)
    tree = tree.with_values(shortcuts | {"run.progress": not json_out})
    if isinstance(tree.planner, VLMConfig):
        tree = tree.with_values({k: str(v) if k == "planner.cache_dir" and v is not None else v
                                 for k, v in vlm_shortcuts.items()})
    tree = tree.with_overrides(assignments)
    if isinstance(tree.planner, VLMConfig) and tree.planner.cache_dir is None:
        tree = tree.with_values({"planner.cache_dir": str(out / "vlm_cache")})
    return tree


def _run_one(dataset: str, settings: Any, run: Any, out: Path, tree: Any) -> dict[str, Any]:
    from rich.console import Console
    from rich.markdown import Markdown

    from hsgm.eval.runner import run_evaluation

    summary = run_evaluation(dataset, settings, run, out, config=tree.to_data())
    if run.progress:
        Console().print(Markdown((out / "summary.md").read_text()))
        print(f"results: {out / 'episodes.jsonl'}\nsummary: {out / 'summary.md'}")
    return summary


def _run_ablations(dataset: str, run: Any, out: Path, spec: str, tree: Any) -> dict[str, Any]:
    from hsgm.eval.ablations import write_ablation_tables
    from hsgm.eval.run_dir import RunLock, prepare_run_dir
    from hsgm.presets import ablation, expand_ablations

    results: dict[str, dict[str, Any]] = {}
    names = expand_ablations(spec)
    with RunLock(prepare_run_dir(out)):  # each preset's run also holds its own OUT/<preset>
        for name in names:
            ablated = replace(tree, agent=ablation(name)(tree.agent))
            results[name] = _run_one(dataset, ablated.episode_settings(), run, out / name, ablated)
        write_ablation_tables(out, results)
        (out / "ablations.json").write_text(json.dumps(to_jsonable(results), indent=1))
    return results.get("full", next(iter(results.values())))
