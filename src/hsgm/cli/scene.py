"""`hsgm scene info | render | generate`."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer

from hsgm.cli.common import print_json, resolve_scene
from hsgm.scenes.model import Scene

app = typer.Typer(no_args_is_help=True)

SceneArg = Annotated[str, typer.Argument(help="scene file (.glb/.gltf/.ply/.obj), sample:<name>, house:<index> (spine) or open:<index>")]
UpAxis = Annotated[str | None, typer.Option(help="up axis of a mesh without sidecar: y or z")]


def scene_info(scene: Scene) -> dict[str, Any]:
    """Counts, bounds (internal z-up frame, m) and navigable area per floor (m^2)."""
    from hsgm.sim.navmesh import NavMesh

    nav = NavMesh.from_scene(scene)
    categories: dict[str, int] = {}
    for inst in scene.instances.values():
        categories[inst.category] = categories.get(inst.category, 0) + 1
    floors = scene.floors or ()
    return {
        "name": scene.name,
        "triangles": len(scene.faces),
        "vertices": len(scene.vertices),
        "instances": len(scene.instances),
        "categories": dict(sorted(categories.items())),
        "rooms": len(scene.rooms),
        "room_types": sorted({r.type for r in scene.rooms}),
        "floors": [{"index": f.index, "height": f.height, "rooms": sum(r.floor == f.index for r in scene.rooms),
                    "navigable_area_m2": nav.navigable_area(f.index)} for f in floors],
        "bounds": scene.bounds.tolist(),
        "navigable_area_m2": nav.navigable_area(),
        "navmesh_islands": nav.islands(),
    }


@app.command("info")
def info(scene: SceneArg, json_out: Annotated[bool, typer.Option("--json", help="print JSON")] = False,
         up_axis: UpAxis = None) -> None:
    """Triangles, instances, rooms, floors, bounds and navigable area per floor."""
    data = scene_info(resolve_scene(scene, up_axis))
    if json_out:
        print_json(data)
        return
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"scene {data['name']}", show_header=False)
    for key in ("triangles", "instances", "rooms", "navigable_area_m2", "navmesh_islands"):
        table.add_row(key, str(round(data[key], 2) if isinstance(data[key], float) else data[key]))
    for f in data["floors"]:
        table.add_row(f"floor {f['index']}", f"z={f['height']:.2f} m, {f['rooms']} rooms, {f['navigable_area_m2']:.1f} m2 navigable")
    Console().print(table)


@app.command("render")
def render(
    scene: SceneArg,
    out: Annotated[Path, typer.Option(help="output directory")] = Path("runs/render"),
    position: Annotated[str | None, typer.Option(help="agent feet x,y,z in habitat's frame (default: a navigable point)")] = None,
    yaw_deg: Annotated[float, typer.Option(help="agent heading (deg, habitat yaw about +y)")] = 0.0,
    seed: Annotated[int, typer.Option(help="seed for the default start point")] = 0,
    up_axis: UpAxis = None,
) -> None:
    """Render the rig's views, depth, instance colouring and a top-down navigability map."""
    from hsgm.sim.snapshots import write_scene_snapshots

    start = _parse_xyz(position) if position else None
    paths = write_scene_snapshots(resolve_scene(scene, up_axis), out, start, yaw_deg, seed)
    for p in paths:
        print(p)


def _parse_xyz(text: str) -> np.ndarray:
    from hsgm.errors import ConfigError

    try:
        values = [float(v) for v in text.split(",")]
    except ValueError as exc:
        raise ConfigError(f"--position must be three numbers x,y,z, got '{text}'") from exc
    if len(values) != 3 or not np.all(np.isfinite(values)):
        raise ConfigError(f"--position must be three finite numbers x,y,z, got '{text}'")
    return np.array(values)


@app.command("generate")
def generate(
    seed: Annotated[int, typer.Option(help="house seed (same seed -> identical house)")] = 0,
    floors: Annotated[int, typer.Option(min=1, max=2, help="1 or 2 floors")] = 1,
    out: Annotated[Path, typer.Option(help="output directory")] = Path("runs/scenes"),
    navmesh: Annotated[bool, typer.Option(help="tint the navigable area on the top-down PNG")] = True,
    style: Annotated[str, typer.Option(help="house family: spine (a corridor with rooms off it) or open "
                                            "(an open-plan great room, wings, patio)")] = "spine",
) -> None:
    """Generate a procedural house: .glb + semantic sidecar + a labelled top-down PNG."""
    from hsgm.scenes.house import generate_house
    from hsgm.scenes.io import save_scene
    from hsgm.scenes.topdown import render_topdown

    scene = generate_house(seed, floors=floors, style=style)
    glb = save_scene(scene, out / f"{scene.name}.glb")
    nav = None
    if navmesh:
        from hsgm.sim.navmesh import NavMesh

        nav = NavMesh.from_scene(scene)
    png = render_topdown(scene, out / f"{scene.name}.topdown.png", navmesh=nav)
    for p in (glb, glb.with_name(scene.name + ".semantic.json"), png):
        print(p)
