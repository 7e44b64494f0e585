"""`hsgm config`: the resolved experiment tree of a preset and `--set` overrides."""

from __future__ import annotations

from typing import Annotated

import typer

app = typer.Typer(no_args_is_help=True)

PresetOption = Annotated[str, typer.Option(
    help="a base (paper, vlnce-standard, ours), optionally with ablations: paper,no-cot")]
SetOption = Annotated[list[str] | None, typer.Option(
    "--set", help="PATH=VALUE, e.g. planner.history_length=16 or agent.bev.channels=geo,sem (repeatable)")]


@app.command("show")
def show_command(
    preset: PresetOption = "ours",
    set_: SetOption = None,
    planner: Annotated[str | None, typer.Option(help="heuristic | oracle | vlm (the planner's default config)")] = None,
    fmt: Annotated[str, typer.Option("--format", help="toml (with each field's doc line) or json")] = "toml",
) -> None:
    """Print the resolved tree: the preset, then --planner, then each --set in order."""
    from hsgm.errors import ConfigError
    from hsgm.presets import preset as build

    if fmt not in ("toml", "json"):
        raise ConfigError(f"--format {fmt!r}: choose toml or json")
    tree = build(preset)
    if planner is not None:
        tree = tree.with_planner(planner)
    tree = tree.with_overrides(set_ or [])
    print(tree.to_toml() if fmt == "toml" else tree.to_json(), end="" if fmt == "toml" else "\n")


@app.command("presets")
def presets_command() -> None:
    """List the preset names: the bases, then the ablations."""
    from hsgm.presets import BASES, preset_names

    for name in preset_names():
        print(f"{name}\t{'base' if name in BASES else 'ablation'}")
