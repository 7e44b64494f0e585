"""Set-up checks before the first episode: a setting that would fail every episode stops the run.

An unknown planner or segmenter, a missing scenes directory or a VLM server that cannot be
reached (one short preflight request) raise `HsgmError` here, so the CLI prints one line and
exits 2 instead of recording the same error for every episode.
"""

from __future__ import annotations

from hsgm.errors import ConfigError
from hsgm.eval.episode import EpisodeConfig


def check_settings(settings: EpisodeConfig) -> None:
    """Names and paths of `settings` (no network); `ConfigError` naming the flag."""
    from hsgm.perception.factory import SEGMENTERS
    from hsgm.planning.factory import PLANNER_FACTORIES

    if settings.planner not in PLANNER_FACTORIES:
        raise ConfigError(f"--planner {settings.planner!r} is unknown: choose one of {', '.join(sorted(PLANNER_FACTORIES))}")
    if settings.segmenter not in SEGMENTERS:
        raise ConfigError(f"--segmenter {settings.segmenter!r} is unknown: choose one of {', '.join(sorted(SEGMENTERS))}")
    if settings.scenes_dir is not None and not settings.scenes_dir.is_dir():
        raise ConfigError(f"--scenes-dir {settings.scenes_dir}: no such directory; give the folder the episodes' "
                          "scene_ids resolve in")


def preflight(settings: EpisodeConfig) -> None:
    """One short request to the VLM server when the planner uses one; `PlannerError` if unreachable."""
    if settings.planner == "vlm":
        from hsgm.planning.vlm import check_server

        check_server(settings.vlm)
