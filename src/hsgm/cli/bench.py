"""`hsgm bench ...`: benchmarks that print one JSON object."""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated

import typer

from hsgm.cli.common import print_json, resolve_scene
from hsgm.errors import ConfigError, SceneError

if TYPE_CHECKING:
    from hsgm.scenes.model import Scene

app = typer.Typer(no_args_is_help=True)


@app.command("sim")
def sim(
    scene: Annotated[str | None, typer.Option(help="scene file, sample:<name>, house:<i>, open:<i> (built-in open-style "
                                                   "house), spine / open (largest two-floor house of the style, as "
                                                   "bench map); default: spine")] = None,
    repeats: Annotated[int, typer.Option(min=5, help="timed repeats per measurement")] = 20,
    json_out: Annotated[bool, typer.Option("--json", help="print JSON (always on)")] = True,
) -> None:
    """Render (Embree against the Open3D path, 1 and 2 threads) / navmesh / step timings; medians over the repeats."""
    from hsgm.sim.bench import bench_sim
    from hsgm.sim.renderer import limit_blas_threads

    limit_blas_threads()
    print_json(bench_sim(bench_scene(scene or "spine"), repeats=repeats))


def bench_scene(spec: str) -> Scene:
    """The scene of a `bench map --scene` value: spine / open (largest two-floor house of the
    style), open:<i> (built-in open-style house i), or what `resolve_scene` takes."""
    from hsgm.eval.bench_map import STYLES, largest_two_floor

    if spec in STYLES:
        spec = largest_two_floor(spec)
    if not spec.startswith("open:"):
        return resolve_scene(spec)
    from hsgm.scenes.builtin import builtin_open_house

    try:
        index = int(spec.split(":", 1)[1])
    except ValueError as exc:
        raise SceneError(f"'{spec}': give a built-in open-style house index, e.g. open:0") from exc
    return builtin_open_house(index)


@app.command("map")
def map_(
    scene: Annotated[str | None, typer.Option(help="scene file, sample:<name>, house:<i>, open:<i> (built-in open-style "
                                                   "house), spine / open (largest two-floor house of the style); "
                                                   "default: spine")] = None,
    steps: Annotated[int, typer.Option(min=20, help="timed steps")] = 120,
    memory_steps: Annotated[int, typer.Option(min=50, help="steps mapped before measuring memory")] = 500,
    compare: Annotated[bool, typer.Option("--compare", help="bench the largest two-floor spine and open houses "
                                                            "(or --scene and the other style's) in one run, one JSON")] = False,
    json_out: Annotated[bool, typer.Option("--json", help="print JSON (always on)")] = True,
) -> None:
    """Map-stack latency per module (IS, PU, WG, BR, PP) on a replayed trajectory; map memory."""
    from hsgm.eval import bench_map as bm
    from hsgm.sim.renderer import limit_blas_threads

    limit_blas_threads()
    if not compare:
        print_json(bm.bench_map(bench_scene(scene or "spine"), steps=steps, memory_steps=memory_steps))
        return
    first = scene or "spine"
    other = "spine" if first == "open" else "open"
    specs = {first: bench_scene(first), other: bench_scene(other)}
    print_json(bm.compare(specs, steps=steps, memory_steps=memory_steps))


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
