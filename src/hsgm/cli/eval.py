"""`hsgm eval`: run a planner over a dataset and print VLN-CE metrics."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path
from typing import Annotated, Any

import typer

from hsgm.cli.common import print_json, to_jsonable
from hsgm.errors import ConfigError

PlannerName = Annotated[str, typer.Option(help="heuristic | oracle | vlm")]


def eval_command(
    dataset: Annotated[str, typer.Option(help="built-in split name (e.g. synth-r2r/val_unseen) or a VLN-CE file")] = "synth-r2r/val_unseen",
    planner: PlannerName = "heuristic",
    scenes_dir: Annotated[Path | None, typer.Option(help="where episode scene_ids resolve (default: built-in data dir)")] = None,
    action_space: Annotated[str, typer.Option(help="vlnce (15 deg / 0.25 m) or polar (turn, then <= 1 m)")] = "vlnce",
    max_steps: Annotated[int, typer.Option(min=1, help="steps per episode before it is cut off")] = 500,
    limit: Annotated[int | None, typer.Option(min=1, help="only the first N episodes")] = None,
    every: Annotated[int, typer.Option(min=1, help="every K-th episode (a sample over all scenes)")] = 1,
    out: Annotated[Path, typer.Option(help="run directory")] = Path("runs/eval"),
    json_out: Annotated[bool, typer.Option("--json", help="print the summary JSON as the last line")] = False,
    resume: Annotated[bool, typer.Option(help="continue a run: skip episodes already in OUT/episodes.jsonl "
                                               "(refused when the settings differ from OUT/run.json)")] = False,
    retry_failed: Annotated[bool, typer.Option(help="with --resume: run the failed episodes again "
                                                     "(their old errors stay in the record's history)")] = False,
    workers: Annotated[int, typer.Option(min=1, help="worker processes (Ray on this machine when > 1)")] = 1,
    concurrency: Annotated[int, typer.Option(min=1, help="episodes in flight per worker (for network-bound planners)")] = 1,
    ray_address: Annotated[str | None, typer.Option(help="join this Ray cluster (e.g. auto or host:port)")] = None,
    episode_time_limit: Annotated[float, typer.Option(help="wall-clock seconds per episode")] = 1800.0,
    segmenter: Annotated[str, typer.Option(help="gt (simulator instances) or yoloe")] = "gt",
    yoloe_weights: Annotated[Path | None, typer.Option(help="YOLO-E weights (.pt) for --segmenter yoloe")] = None,
    ablations: Annotated[str | None, typer.Option(help="run presets on the same episodes: all, bev, modules or a list")] = None,
    objectnav_success: Annotated[float, typer.Option(help="ObjectNav success distance (m): habitat 0.1, paper 0.3")] = 0.1,
    images: Annotated[bool, typer.Option(help="save decision images and video frames for reports")] = True,
    vlm_base_url: Annotated[str | None, typer.Option(help="OpenAI-compatible server, e.g. http://127.0.0.1:8000/v1")] = None,
    vlm_model: Annotated[str, typer.Option(help="model name as the server knows it")] = "gpt-4o",
    vlm_api_key_env: Annotated[str, typer.Option(help="environment variable that holds the API key")] = "OPENAI_API_KEY",
    vlm_cache: Annotated[Path | None, typer.Option(help="completion cache directory (default OUT/vlm_cache); keyed "
                                                         "by server URL, model and request, so it may be shared")] = None,
    vlm_timeout: Annotated[float, typer.Option(help="seconds per VLM request (> 0)")] = 120.0,
) -> None:
    """Evaluate a planner; writes OUT/episodes.jsonl, summary.json and summary.md."""
    from hsgm.agent.config import agent_config_for
    from hsgm.eval.episode import EpisodeSettings
    from hsgm.eval.runner import RunConfig
    from hsgm.planning.vlm import VLMSettings
    from hsgm.sim.env import EnvConfig

    if not vlm_timeout > 0:
        raise ConfigError(f"--vlm-timeout must be > 0 seconds, got {vlm_timeout}")
    agent = agent_config_for(action_space)  # type: ignore[arg-type]
    vlm = VLMSettings(base_url=vlm_base_url, model=vlm_model, api_key_env=vlm_api_key_env, timeout_s=vlm_timeout,
                      cache_dir=str(vlm_cache or (out / "vlm_cache")))
    seg_kwargs: dict[str, Any] = {"weights": yoloe_weights} if segmenter == "yoloe" else {}
    settings = EpisodeSettings(planner=planner, segmenter=segmenter, segmenter_kwargs=seg_kwargs, agent=agent,
                               env=EnvConfig(action_space=action_space, max_steps=max_steps),  # type: ignore[arg-type]
                               vlm=vlm, scenes_dir=scenes_dir, episode_time_limit_s=episode_time_limit,
                               objectnav_success_m=objectnav_success, save_images=images)
    run = RunConfig(workers=workers, concurrency=concurrency, ray_address=ray_address, resume=resume, retry_failed=retry_failed,
                    limit=limit, every=every, progress=not json_out)
    if ablations:
        summary = _run_ablations(dataset, settings, run, out, ablations)
    else:
        summary = _run_one(dataset, settings, run, out)
    if json_out:
        keys = ("episodes", "success", "spl", "ne", "osr", "ndtw", "sdtw", "tokens_per_episode", "failures",
                "mean_steps")
        print_json({k: summary[k] for k in keys if k in summary} | {"out": str(out)})


def _run_one(dataset: str, settings: Any, run: Any, out: Path) -> dict[str, Any]:
    from rich.console import Console
    from rich.markdown import Markdown

    from hsgm.eval.runner import run_evaluation

    summary = run_evaluation(dataset, settings, run, out)
    if run.progress:
        Console().print(Markdown((out / "summary.md").read_text()))
        print(f"results: {out / 'episodes.jsonl'}\nsummary: {out / 'summary.md'}")
    return summary


def _run_ablations(dataset: str, settings: Any, run: Any, out: Path, spec: str) -> dict[str, Any]:
    from hsgm.eval.ablations import write_ablation_tables
    from hsgm.eval.run_dir import RunLock, prepare_run_dir
    from hsgm.presets import ablation, expand_ablations

    results: dict[str, dict[str, Any]] = {}
    names = expand_ablations(spec)
    with RunLock(prepare_run_dir(out)):  # each preset's run also holds its own OUT/<preset>
        for name in names:
            preset_settings = replace(settings, agent=ablation(name)(settings.agent))
            results[name] = _run_one(dataset, preset_settings, run, out / name)
        write_ablation_tables(out, results)
        (out / "ablations.json").write_text(json.dumps(to_jsonable(results), indent=1))
    return results.get("full", next(iter(results.values())))
