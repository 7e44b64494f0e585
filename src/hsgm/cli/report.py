"""`hsgm report RUN_DIR`: the HTML report of an evaluation run (and, with --rerun, rerun logs)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer


def report_command(
    run_dir: Annotated[Path, typer.Argument(help="the --out directory of an `hsgm eval` run")],
    rerun: Annotated[bool, typer.Option(help="also write RUN_DIR/rerun/<episode>.rrd for the rerun viewer")] = False,
    scenes_dir: Annotated[Path | None, typer.Option(help="where scene_ids resolve (default: built-in data dir)")] = None,
    video: Annotated[bool, typer.Option(help="write an MP4/GIF per episode from its frames")] = True,
) -> None:
    """Write RUN_DIR/index.html (summary + sortable episode table) and RUN_DIR/episodes/<id>.html."""
    from dataclasses import replace

    from hsgm.viz.report import ReportConfig, write_report
    from hsgm.viz.run import read_records

    read_records(run_dir)  # a missing or empty run fails here, before anything is written
    index = write_report(run_dir, scenes_dir, replace(ReportConfig(), video=video))
    print(f"report: {index.resolve()}")
    if rerun:
        from hsgm.viz.rerun_log import write_run_rrds

        for path in write_run_rrds(run_dir, scenes_dir):
            print(f"rerun log: {path.resolve()}")
