"""`hsgm bench ...`: benchmarks that print one JSON object."""

from __future__ import annotations

from typing import Annotated

import typer

from hsgm.cli.common import print_json, resolve_scene
from hsgm.errors import ConfigError

app = typer.Typer(no_args_is_help=True)


def default_bench_scene() -> str:
    """The built-in two-floor house with the most triangles (houses are generated on first use)."""
    from hsgm.scenes.builtin import BUILTIN_HOUSES, builtin_house

    two_floor = [i for i, (_, floors) in enumerate(BUILTIN_HOUSES) if floors == 2]
    return f"house:{max(two_floor, key=lambda i: len(builtin_house(i).faces))}"


@app.command("sim")
def sim(
    scene: Annotated[str | None, typer.Option(help="scene (file, sample:<name>, house:<index>); default: largest built-in two-floor house")] = None,
    repeats: Annotated[int, typer.Option(min=5, help="timed repeats per measurement")] = 20,
    json_out: Annotated[bool, typer.Option("--json", help="print JSON (always on)")] = True,
) -> None:
    """Render / navmesh / step timings; medians over the repeats."""
    from hsgm.sim.bench import bench_sim
    from hsgm.sim.renderer import limit_blas_threads

    limit_blas_threads()
    print_json(bench_sim(resolve_scene(scene or default_bench_scene()), repeats=repeats))


@app.command("map")
def map_(
    scene: Annotated[str | None, typer.Option(help="scene; default: largest built-in two-floor house")] = None,
    steps: Annotated[int, typer.Option(min=20, help="timed steps")] = 120,
    memory_steps: Annotated[int, typer.Option(min=50, help="steps mapped before measuring memory")] = 500,
    json_out: Annotated[bool, typer.Option("--json", help="print JSON (always on)")] = True,
) -> None:
    """Map-stack latency per module (IS, PU, WG, BR, PP) on a replayed trajectory; map memory."""
    from hsgm.eval.bench_map import bench_map
    from hsgm.sim.renderer import limit_blas_threads

    limit_blas_threads()
    print_json(bench_map(resolve_scene(scene or default_bench_scene()), steps=steps, memory_steps=memory_steps))


@app.command("eval")
def eval_(
    dataset: Annotated[str, typer.Option(help="dataset name or file")] = "synth-r2r/val_unseen",
    latency: Annotated[float, typer.Option(help="simulated VLM seconds per call")] = 2.0,
    concurrency: Annotated[int, typer.Option(min=2, help="episodes in flight for the parallel measurement")] = 16,
    episodes_c1: Annotated[int, typer.Option(min=1, help="episodes run at concurrency 1")] = 2,
    episodes_cn: Annotated[int, typer.Option(min=1, help="episodes run at the higher concurrency")] = 16,
    max_steps: Annotated[int, typer.Option(min=10, help="step cap per episode")] = 60,
    workers: Annotated[int, typer.Option(min=0, help="worker processes (Ray) for the parallel measurement; "
                                                     "0: one per core")] = 0,
    action_space: Annotated[str, typer.Option(help="vlnce (standard) or polar (reported as non-standard)")] = "vlnce",
    json_out: Annotated[bool, typer.Option("--json", help="print JSON (always on)")] = True,
) -> None:
    """Episodes per hour at concurrency 1 and C against a local simulated VLM server."""
    from hsgm.eval.bench_eval import bench_eval
    from hsgm.sim.renderer import limit_blas_threads

    if action_space not in ("vlnce", "polar"):
        raise ConfigError(f"--action-space must be vlnce or polar, got {action_space!r}")
    limit_blas_threads()
    print_json(bench_eval(dataset, latency, concurrency, episodes_c1, episodes_cn, max_steps, workers,
                          action_space=action_space))  # type: ignore[arg-type]
