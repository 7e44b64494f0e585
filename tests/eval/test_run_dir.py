"""A run directory belongs to one run: the lock, the settings fingerprint on resume, --retry-failed,
and episode ids that are no file names."""

from __future__ import annotations

import json
import logging
import os
import socket
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from hsgm.datasets.formats import load_dataset, save_dataset
from hsgm.errors import ConfigError
from hsgm.eval.episode import EpisodeConfig, safe_episode_dir
from hsgm.eval.run_dir import LOCK_FILE, RunDirBusyError, RunLock, fingerprint, resolved_settings
from hsgm.eval.runner import RunConfig, run_evaluation
from hsgm.planning.vlm import VLMConfig
from hsgm.sim.env import EnvConfig
from hsgm.testing.mock_server import MockReply, MockVLMServer, simulated_vlm_responder
from tests.cli.gated_vlm import KEY_ENV, child_env, eval_command, gated_server, vlm_flags
from tests.eval.tiny_dataset import ROUTES, write_tiny_dataset


def _dead_pid() -> int:
    """The PID of a process that has ended (and been reaped)."""
    proc = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True,
                          check=True)
    return int(proc.stdout)


def _write_lock(run_dir: Path, pid: int, host: str) -> None:
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / LOCK_FILE).write_text(json.dumps({"pid": pid, "host": host, "started": "2026-01-01T00:00:00"}))


# ------------------------------------------------------------------ the lock
def test_a_held_run_dir_refuses_a_second_lock_naming_the_holder(tmp_path: Path) -> None:
    with RunLock(tmp_path) as lock:
        holder = json.loads(lock.path.read_text())
        assert holder["pid"] == os.getpid() and holder["host"] == socket.gethostname() and holder["started"]
        with pytest.raises(RunDirBusyError, match=f"in use by another run \\(PID {os.getpid()} on host "):
            RunLock(tmp_path).acquire()
    assert not (tmp_path / LOCK_FILE).exists()
    with RunLock(tmp_path):  # free again
        pass


def test_the_lock_is_released_when_the_run_raises(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="boom"), RunLock(tmp_path):
        raise ValueError("boom")
    assert not (tmp_path / LOCK_FILE).exists()


def test_a_stale_lock_of_a_dead_pid_is_taken_over_with_a_warning(tmp_path: Path,
                                                               caplog: pytest.LogCaptureFixture) -> None:
    pid = _dead_pid()
    _write_lock(tmp_path, pid, socket.gethostname())
    with caplog.at_level(logging.WARNING, logger="hsgm"), RunLock(tmp_path) as lock:
        assert json.loads(lock.path.read_text())["pid"] == os.getpid()
    assert f"taking over the stale lock of PID {pid}" in caplog.text
    (tmp_path / LOCK_FILE).write_text('{"pid": 12')  # its writer died mid-write
    with caplog.at_level(logging.WARNING, logger="hsgm"), RunLock(tmp_path):
        pass
    assert "taking over an unreadable lock file" in caplog.text and not (tmp_path / LOCK_FILE).exists()


def test_a_lock_of_a_live_pid_or_of_another_host_is_not_taken_over(tmp_path: Path) -> None:
    parent = os.getppid()  # alive (it runs this test), not holding the flock
    _write_lock(tmp_path, parent, socket.gethostname())
    with pytest.raises(RunDirBusyError, match=f"PID {parent} on host .* still running"):
        RunLock(tmp_path).acquire()
    _write_lock(tmp_path, _dead_pid(), "another-machine")
    with pytest.raises(RunDirBusyError, match=r"on host another-machine.*on another machine"):
        RunLock(tmp_path).acquire()


def test_two_runs_on_one_out_the_second_refuses_and_the_first_finishes_alone(tmp_path: Path) -> None:
    scenes, data = write_tiny_dataset(tmp_path, n=2)
    out = tmp_path / "run"
    with gated_server(ROUTES[1][2]) as (server, gate), open(tmp_path / "first.err", "wb") as err:
        first = subprocess.Popen(eval_command(data, scenes, out, *vlm_flags(server)), env=child_env(),
                                 stdout=subprocess.PIPE, stderr=err)
        try:
            assert gate.reached.wait(300), (tmp_path / "first.err").read_text()[-2000:]
            second = subprocess.run(eval_command(data, scenes, out, "--planner", "oracle"), capture_output=True,
                                    text=True, timeout=300)
        finally:
            gate.release.set()
        stdout, _ = first.communicate(timeout=600)
    assert second.returncode == 2 and second.stdout == ""
    assert second.stderr.splitlines() == [second.stderr.strip()]  # one line, no traceback
    assert f"is in use by another run (PID {first.pid} on host {socket.gethostname()}" in second.stderr
    assert first.returncode == 0, (tmp_path / "first.err").read_text()[-2000:]
    records = [json.loads(x) for x in (out / "episodes.jsonl").read_text().splitlines()]
    assert sorted(r["episode_id"] for r in records) == ["0", "1"] and {r["planner"] for r in records} == {"vlm"}
    assert (out / "summary.md").read_text().startswith("# hsgm: vlm on ")
    assert json.loads(stdout.splitlines()[-1])["episodes"] == 2 and not (out / LOCK_FILE).exists()


# ------------------------------------------------------------------ resume: same settings only
def test_the_fingerprint_is_canonical_and_leaves_operational_settings_out(tmp_path: Path,
                                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "scenes").mkdir()
    monkeypatch.chdir(tmp_path)
    base = EpisodeConfig(planner="oracle", scenes_dir=Path("scenes"))
    fp = fingerprint(resolved_settings("data.json.gz", base))
    same = replace(base, scenes_dir=tmp_path / "scenes", save_images=False,
                   vlm=replace(base.vlm, timeout_s=3.0, retries=0, cache_dir="elsewhere"))
    assert fingerprint(resolved_settings(str(tmp_path / "data.json.gz"), same)) == fp
    assert fingerprint(resolved_settings("data.json.gz", replace(base, planner="heuristic"))) != fp
    other = replace(base, env=EnvConfig(max_steps=60))
    assert fingerprint(resolved_settings("data.json.gz", other)) != fp
    code = ("from pathlib import Path; from hsgm.eval.episode import EpisodeConfig; "
            "from hsgm.eval.run_dir import fingerprint, resolved_settings; "
            "print(fingerprint(resolved_settings('data.json.gz', EpisodeConfig(planner='oracle', "
            "scenes_dir=Path('scenes')))))")
    again = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=tmp_path)
    assert again.stdout.strip() == fp  # no object ids or hash seeds in it


def test_resume_with_other_settings_is_refused_naming_the_fields(tmp_path: Path) -> None:
    scenes, data = write_tiny_dataset(tmp_path, n=1)
    out = tmp_path / "run"
    settings = EpisodeConfig(planner="oracle", scenes_dir=scenes, save_images=False)
    run_evaluation(str(data), settings, RunConfig(progress=False), out)
    run_file, log = (out / "run.json").read_text(), (out / "episodes.jsonl").read_text()
    resume = RunConfig(progress=False, resume=True)
    with pytest.raises(ConfigError, match=r'--resume: the settings differ .*run\.json: planner "oracle" -> "heuristic"'):
        run_evaluation(str(data), replace(settings, planner="heuristic"), resume, out)
    with pytest.raises(ConfigError, match=r"env\.max_steps 500 -> 60; resume with the run's settings"):
        run_evaluation(str(data), replace(settings, env=EnvConfig(max_steps=60)), resume, out)
    assert (out / "run.json").read_text() == run_file and (out / "episodes.jsonl").read_text() == log
    summary = run_evaluation(str(data), replace(settings, save_images=True), resume, out)  # operational: allowed
    assert summary["episodes"] == 1 and (out / "episodes.jsonl").read_text() == log
    resumed = json.loads((out / "run.json").read_text())
    assert resumed["started"] == json.loads(run_file)["started"] and len(resumed["resumed"]) == 1


# ------------------------------------------------------------------ --retry-failed
def test_retry_failed_runs_failed_episodes_again_keeping_the_old_error(tmp_path: Path,
                                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    scenes, data = write_tiny_dataset(tmp_path, n=1)
    out = tmp_path / "run"
    monkeypatch.setenv(KEY_ENV, "sk-test-not-a-real-key")
    outage = {"on": True}

    def responder(body: dict[str, object]) -> MockReply | str:
        return MockReply(status=503) if outage["on"] else simulated_vlm_responder(body)

    with MockVLMServer(responder=responder, keep_bodies=False) as server:
        vlm = VLMConfig(base_url=server.base_url, model="mock-vlm", api_key_env=KEY_ENV, retries=0, backoff_s=0.01)
        settings = EpisodeConfig(planner="vlm", scenes_dir=scenes, save_images=False, vlm=vlm,
                                   env=EnvConfig(max_steps=6))
        assert run_evaluation(str(data), settings, RunConfig(progress=False), out)["failures"] == 1
        first = json.loads((out / "episodes.jsonl").read_text())
        outage["on"] = False  # the server is back
        sent = len(server.completions())
        assert run_evaluation(str(data), settings, RunConfig(progress=False, resume=True), out)["failures"] == 1
        assert len(server.completions()) == sent  # a plain resume leaves failed episodes alone
        summary = run_evaluation(str(data), settings, RunConfig(progress=False, resume=True, retry_failed=True), out)
        assert len(server.completions()) > sent
    lines = [json.loads(x) for x in (out / "episodes.jsonl").read_text().splitlines()]
    assert [r["episode_id"] for r in lines] == ["0", "0"] and lines[0] == first  # the old line stays
    assert lines[1]["error"] is None and lines[1]["history"] == [{"error": first["error"], "wall_s": first["wall_s"],
                                                                   "planner": "vlm"}]
    assert "503" in first["error"] and summary["episodes"] == 1 and summary["failures"] == 0
    with pytest.raises(ConfigError, match="--retry-failed continues a run: pass --resume too"):
        RunConfig(retry_failed=True)


# ------------------------------------------------------------------ ids that are no file names
def test_episode_ids_that_are_no_file_names_keep_their_frames_inside_their_folders(tmp_path: Path) -> None:
    scenes, data = write_tiny_dataset(tmp_path, n=3)
    ids = ("..", "a/b", "a_b")
    dataset = load_dataset(data)
    episodes = tuple(replace(e, episode_id=i) for e, i in zip(dataset.episodes, ids, strict=True))
    data = save_dataset(replace(dataset, episodes=episodes), tmp_path / "ids/val/val.json.gz", with_gt=False)
    out = tmp_path / "root" / "run"
    settings = EpisodeConfig(planner="oracle", scenes_dir=scenes, env=EnvConfig(max_steps=3))
    run_evaluation(str(data), settings, RunConfig(progress=False), out)
    records = {r["episode_id"]: r for r in map(json.loads, (out / "episodes.jsonl").read_text().splitlines())}
    assert set(records) == set(ids)  # the ids themselves are unchanged
    assert sorted(p.name for p in out.iterdir()) == ["episodes", "episodes.jsonl", "run.json", "summary.json",
                                                     "summary.md"]
    assert [p.name for p in (tmp_path / "root").iterdir()] == ["run"]
    folders = {i: safe_episode_dir(i) for i in ids}
    assert len(set(folders.values())) == 3 and folders["a_b"] == "a_b"
    assert all("/" not in f and f not in (".", "..") for f in folders.values())
    for i, rec in records.items():
        assert rec["frames"] and all(Path(f).parent == Path("episodes", folders[i]) for f in rec["frames"])
        assert all((out / f).is_file() for f in rec["frames"])
