"""`hsgm demo`: the heuristic agent on a few built-in episodes, with the HTML report."""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Annotated

import typer


def demo_command(
    episodes: Annotated[int, typer.Option(min=1, help="how many synth-r2r/val_unseen episodes")] = 4,
    out: Annotated[Path, typer.Option(help="run directory (replaced)")] = Path("runs/demo"),
    dataset: Annotated[str, typer.Option(help="dataset name or file")] = "synth-r2r/val_unseen",
    planner: Annotated[str, typer.Option(help="heuristic | oracle")] = "heuristic",
    max_steps: Annotated[int, typer.Option(min=10, help="step cap per episode (the paper's 200)")] = 200,
) -> None:
    """Run the embedded planner on a handful of episodes and write RUN_DIR/index.html."""
    from rich.console import Console
    from rich.markdown import Markdown

    from hsgm.eval.episode import EpisodeConfig
    from hsgm.eval.runner import RunConfig, run_evaluation
    from hsgm.sim.env import EnvConfig
    from hsgm.viz.report import write_report

    console = Console()
    if out.exists():
        shutil.rmtree(out)
    console.print(f"[bold]hsgm demo[/bold]: {planner} planner on the first {episodes} episodes of {dataset} "
                  "(the built-in houses and episodes are generated on first use)")
    settings = EpisodeConfig(planner=planner, env=EnvConfig(max_steps=max_steps))
    run_evaluation(dataset, settings, RunConfig(limit=episodes), out)
    console.print(Markdown((out / "summary.md").read_text()))
    index = write_report(out)
    console.print(f"report: {index.resolve()}")
