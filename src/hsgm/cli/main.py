"""The `hsgm` command: sub-commands per layer; user errors print one line and exit 2."""

from __future__ import annotations

import os
import signal
import sys
import threading
from types import FrameType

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
    if app.registered_commands:  # main() called again in one process (tests)
        return
    from hsgm.cli import bench, config, dataset, scene
    from hsgm.cli.demo import demo_command
    from hsgm.cli.eval import eval_command
    from hsgm.cli.report import report_command

    app.add_typer(scene.app, name="scene", help="Inspect, render and generate scenes.")
    app.add_typer(dataset.app, name="dataset", help="Validate, inspect and generate VLN-CE datasets.")
    app.add_typer(bench.app, name="bench", help="Benchmarks that print one JSON object.")
    app.add_typer(config.app, name="config", help="Show the resolved experiment tree of a preset and --set overrides.")
    app.command("eval")(eval_command)
    app.command("demo")(demo_command)
    app.command("report")(report_command)


class Interrupted(BaseException):
    """Ctrl-C (SIGINT). Not a KeyboardInterrupt: typer turns those into a silent exit 130."""


def _on_sigint(signum: int, frame: FrameType | None) -> None:
    raise Interrupted


def main() -> None:
    """Console entry point."""
    _register()
    signal.signal(signal.SIGINT, _on_sigint)
    try:
        app()
    except HsgmError as exc:
        print(f"hsgm: error: {exc}", file=sys.stderr)
        sys.exit(2)
    except (Interrupted, KeyboardInterrupt):
        _exit_interrupted()


def _exit_interrupted() -> None:
    """Say so and exit 130; episodes still running on threads are not waited for (every finished
    one is already on disk, and the run's `with` blocks have released what they held)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    print("hsgm: interrupted", file=sys.stderr)
    if any(t.is_alive() and not t.daemon for t in threading.enumerate() if t is not threading.main_thread()):
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(130)
    sys.exit(130)


if __name__ == "__main__":
    main()
