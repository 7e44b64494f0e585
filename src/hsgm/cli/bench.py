"""`hsgm bench ...`: benchmarks that print one JSON object."""

from __future__ import annotations

from typing import Annotated

import typer

from hsgm.cli.common import print_json, resolve_scene

app = typer.Typer(no_args_is_help=True)


def default_bench_scene() -> str:
    """The largest built-in two-floor house when the generator is available, else a sample."""
    try:
        from hsgm.scenes.builtin import largest_two_floor_house_index
    except ImportError:
        return "sample:two_room_house"
    return f"house:{largest_two_floor_house_index()}"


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
