"""The `hsgm` command: sub-commands per layer; user errors print one line and exit 2."""

from __future__ import annotations

import sys

import typer

from hsgm.errors import HsgmError

app = typer.Typer(
    name="hsgm",
    help="Hierarchical Semantic-Geometric Map for zero-shot VLN-CE.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)


def _register() -> None:
    from hsgm.cli import bench, dataset, scene
    from hsgm.cli.demo import demo_command
    from hsgm.cli.eval import eval_command
    from hsgm.cli.report import report_command

    app.add_typer(scene.app, name="scene", help="Inspect, render and generate scenes.")
    app.add_typer(dataset.app, name="dataset", help="Validate, inspect and generate VLN-CE datasets.")
    app.add_typer(bench.app, name="bench", help="Benchmarks that print one JSON object.")
    app.command("eval")(eval_command)
    app.command("demo")(demo_command)
    app.command("report")(report_command)


def main() -> None:
    """Console entry point."""
    _register()
    try:
        app()
    except HsgmError as exc:
        print(f"hsgm: error: {exc}", file=sys.stderr)
        sys.exit(2)
    except KeyboardInterrupt:
        print("hsgm: interrupted", file=sys.stderr)
        sys.exit(130)


if __name__ == "__main__":
    main()
