"""`hsgm eval` from the command line: set-up errors are one line and exit 2; Ctrl-C says so and exits 130."""

from __future__ import annotations

import json
import signal
import socket
import subprocess
from pathlib import Path

import pytest

from hsgm.eval.run_dir import LOCK_FILE
from tests.cli.gated_vlm import child_env, eval_command, gated_server, vlm_flags
from tests.cli.in_process import run_hsgm
from tests.eval.tiny_dataset import ROUTES, write_tiny_dataset


def _cli(args: list[str], capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> tuple[int, str]:
    """Run `hsgm ARGS` in this process: exit status and stderr."""
    code, _, err = run_hsgm(args, capsys, monkeypatch)
    return code, err


@pytest.fixture()
def tiny(tmp_path: Path) -> list[str]:
    scenes, data = write_tiny_dataset(tmp_path, n=1)
    return ["eval", "--dataset", str(data), "--scenes-dir", str(scenes), "--no-images", "--json"]


def _closed_port() -> int:
    with socket.socket() as sock:  # bound, never listening; closed again: nothing answers there
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


@pytest.mark.parametrize(("flags", "message"), [
    (["--planner", "astar"], "--planner 'astar' is unknown"),
    (["--segmenter", "sam"], "--segmenter 'sam' is unknown"),
    (["--episode-time-limit", "-1"], "--episode-time-limit must be > 0 seconds, got -1.0"),
    (["--vlm-timeout", "0"], "--vlm-timeout must be > 0 seconds, got 0.0"),
    (["--retry-failed"], "--retry-failed continues a run: pass --resume too"),
    (["--planner", "vlm", "--vlm-base-url", "http://127.0.0.1:{port}/v1"], "VLM server at http://127.0.0.1:{port}/v1 "
                                                                           "is unreachable"),
])
def test_a_set_up_error_is_one_line_and_exit_2_before_any_episode(
        tmp_path: Path, tiny: list[str], flags: list[str], message: str, capsys: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch) -> None:
    port = str(_closed_port())
    flags, message = [f.replace("{port}", port) for f in flags], message.replace("{port}", port)
    code, err = _cli([*tiny, "--out", str(tmp_path / "run"), *flags], capsys, monkeypatch)
    assert code == 2 and err.splitlines() == [f"hsgm: error: {err.split('hsgm: error: ', 1)[-1].strip()}"]
    assert message in err and "Traceback" not in err
    assert not (tmp_path / "run").exists()


def test_a_missing_scenes_dir_and_an_out_that_is_a_file(tmp_path: Path, tiny: list[str],
                                                        capsys: pytest.CaptureFixture[str],
                                                        monkeypatch: pytest.MonkeyPatch) -> None:
    missing = [*tiny[:3], "--scenes-dir", str(tmp_path / "nope"), *tiny[5:]]
    code, err = _cli([*missing, "--out", str(tmp_path / "run")], capsys, monkeypatch)
    assert code == 2 and len(err.splitlines()) == 1 and f"--scenes-dir {tmp_path / 'nope'}: no such directory" in err
    (tmp_path / "file").write_text("")
    code, err = _cli([*tiny, "--out", str(tmp_path / "file")], capsys, monkeypatch)
    assert code == 2 and len(err.splitlines()) == 1 and "is a file, not a directory" in err


def test_ctrl_c_says_interrupted_exits_130_and_releases_the_run_dir(tmp_path: Path) -> None:
    scenes, data = write_tiny_dataset(tmp_path, n=2)
    out = tmp_path / "run"
    with gated_server(ROUTES[1][2]) as (server, gate), open(tmp_path / "err", "wb") as err:
        proc = subprocess.Popen(eval_command(data, scenes, out, *vlm_flags(server)), env=child_env(),
                                stdout=subprocess.DEVNULL, stderr=err)
        try:
            assert gate.reached.wait(300), (tmp_path / "err").read_text()[-2000:]
            assert (out / LOCK_FILE).exists()  # held while it runs
            proc.send_signal(signal.SIGINT)
            proc.wait(timeout=120)
        finally:
            if proc.poll() is None:
                proc.kill()
    stderr = (tmp_path / "err").read_text()
    assert proc.returncode == 130 and stderr.splitlines()[-1] == "hsgm: interrupted", stderr[-2000:]
    assert "Traceback" not in stderr and not (out / LOCK_FILE).exists()
    assert [json.loads(x)["episode_id"] for x in (out / "episodes.jsonl").read_text().splitlines()] == ["0"]
