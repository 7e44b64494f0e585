"""`hsgm bench ...`: benchmarks that print one JSON object."""

from __future__ import annotations

from typing import Annotated

import typer

from hsgm.cli.common import print_json, resolve_scene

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
