"""Set-up errors stop a run before its first episode: nothing is written, the error names the setting."""

from __future__ import annotations

import socket
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path

import pytest

from hsgm.errors import ConfigError, PlannerError
from hsgm.eval.episode import EpisodeConfig, run_episode
from hsgm.eval.runner import RunConfig, run_evaluation
from hsgm.eval.scenes import SceneCache
from hsgm.planning.vlm import VLMConfig
from hsgm.testing.mock_server import MockVLMServer
from tests.eval.tiny_dataset import write_tiny_dataset


@pytest.fixture()
def closed_port() -> Iterator[int]:
    """A local port bound to a socket that never listens: connecting to it is refused."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        yield sock.getsockname()[1]


@pytest.mark.parametrize(("change", "message"), [
    ({"planner": "astar"}, r"--planner 'astar' is unknown: choose one of heuristic, oracle, vlm"),
    ({"segmenter": "sam"}, r"--segmenter 'sam' is unknown: choose one of gt, yoloe"),
    ({"scenes_dir": Path("no/such/dir")}, r"--scenes-dir no/such/dir: no such directory"),
])
def test_a_bad_setting_stops_the_run_before_any_episode(tmp_path: Path, change: dict[str, object],
                                                        message: str) -> None:
    scenes, data = write_tiny_dataset(tmp_path, n=1)
    settings = replace(EpisodeConfig(scenes_dir=scenes, save_images=False), **change)  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match=message):
        run_evaluation(str(data), settings, RunConfig(progress=False), tmp_path / "run")
    assert not (tmp_path / "run").exists()  # before the first episode: not even the run directory


def test_an_unreachable_vlm_server_stops_the_run_after_one_request(tmp_path: Path, closed_port: int) -> None:
    scenes, data = write_tiny_dataset(tmp_path, n=1)
    url = f"http://127.0.0.1:{closed_port}/v1"
    vlm = VLMConfig(base_url=url, retries=3, backoff_s=10.0)  # the episodes' retries would wait 70 s
    settings = EpisodeConfig(planner="vlm", scenes_dir=scenes, save_images=False, vlm=vlm)
    with pytest.raises(PlannerError, match=f"VLM server at {url} is unreachable .*: start it, or point --vlm-base-url"):
        run_evaluation(str(data), settings, RunConfig(progress=False), tmp_path / "run")
    assert not (tmp_path / "run").exists()


def test_a_reachable_vlm_server_gets_one_preflight_request_and_no_completion(tmp_path: Path) -> None:
    from hsgm.planning.vlm import check_server

    with MockVLMServer() as server:
        check_server(VLMConfig(base_url=server.base_url))
        assert [r.path for r in server.requests] == ["/v1/models"] and server.completions() == []


def test_out_naming_a_file_is_refused(tmp_path: Path) -> None:
    scenes, data = write_tiny_dataset(tmp_path, n=1)
    (tmp_path / "taken").write_text("not a run")
    with pytest.raises(ConfigError, match=r"--out .*taken: is a file, not a directory"):
        run_evaluation(str(data), EpisodeConfig(planner="oracle", scenes_dir=scenes), RunConfig(progress=False),
                       tmp_path / "taken")
    with pytest.raises(ConfigError, match=r"--out .*taken/run: cannot create the run directory"):
        run_evaluation(str(data), EpisodeConfig(planner="oracle", scenes_dir=scenes), RunConfig(progress=False),
                       tmp_path / "taken" / "run")
    assert (tmp_path / "taken").read_text() == "not a run"


@pytest.mark.parametrize("limit", [-1.0, 0.0, float("nan")])
def test_a_time_limit_that_is_not_positive_is_refused_naming_the_flag(limit: float) -> None:
    with pytest.raises(ConfigError, match="--episode-time-limit must be > 0 seconds"):
        EpisodeConfig(episode_time_limit_s=limit)


def test_a_time_limit_shorter_than_a_step_still_runs_one_step(tmp_path: Path) -> None:
    from hsgm.datasets.formats import load_dataset

    scenes, data = write_tiny_dataset(tmp_path, n=1)
    dataset = load_dataset(data)
    settings = EpisodeConfig(planner="oracle", scenes_dir=scenes, save_images=False, episode_time_limit_s=1e-9)
    record = run_episode(dataset.episodes[0], dataset, settings, SceneCache())
    assert record["error"] is None and record["timed_out"] and record["steps"] == 1  # was "no floor 0 in the map"

