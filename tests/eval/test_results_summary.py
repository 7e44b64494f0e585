"""The results log (durable, exactly once) and the run summary (hand-made records)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from hsgm.errors import HsgmError
from hsgm.eval.results import ResultsLog
from hsgm.eval.summary import summarize, summary_markdown


def _rec(i: int, success: float, tokens: int = 0, error: str | None = None, **kw: object) -> dict[str, object]:
    metrics = {} if error else {"success": success, "spl": 0.5 * success, "ne": 1.0 if success else 6.0,
                                "osr": 1.0, "ndtw": 0.8, "sdtw": 0.8 * success, "path_length": 9.0,
                                "steps": 40.0, "collisions": 1.0, "oracle_ne": 0.5}
    return {"episode_id": str(i), "metrics": metrics, "error": error, "steps": 40, "decisions": 4,
            "tokens": {"prompt": tokens, "completion": 0}, "timings_ms": {"PU": [100.0, 4], "VQ": [40.0, 2]},
            "wall_s": 10.0, **kw}


def test_log_writes_each_episode_once_and_survives_a_torn_line(tmp_path: Path) -> None:
    log = ResultsLog(tmp_path)
    assert log.append(_rec(1, 1.0)) and not log.append(_rec(1, 0.0))
    with open(log.path, "a") as fh:  # a kill -9 in the middle of a write
        fh.write('{"episode_id": "2", "metr')
    again = ResultsLog(tmp_path, resume=True)
    assert again.done_ids == {"1"}
    assert again.append(_rec(2, 0.0))
    lines = log.path.read_text().splitlines()
    assert [json.loads(x)["episode_id"] for x in lines] == ["1", "2"]


def test_log_refuses_to_mix_runs_without_resume(tmp_path: Path) -> None:
    ResultsLog(tmp_path).append(_rec(1, 1.0))
    with pytest.raises(HsgmError, match="--resume"):
        ResultsLog(tmp_path)


def test_summary_counts_errors_as_failures_and_averages_exactly() -> None:
    records = [_rec(1, 1.0, tokens=300, instruction_tokens=25, multi_floor=True),
               _rec(2, 0.0, tokens=100, instruction_tokens=35),
               _rec(3, 0.0, error="scene missing", instruction_tokens=50,
                    backtrack={"triggers": 1, "recoveries": 0})]
    s = summarize(records)
    assert s["episodes"] == 3 and s["failures"] == 1
    assert s["success"] == pytest.approx(1 / 3) and s["spl"] == pytest.approx(0.5 / 3)
    assert s["ne"] == pytest.approx((1.0 + 6.0 + 30.0) / 3)  # the errored one counts as the 30 m stand-in
    assert s["unreachable_final"] == 1
    assert s["tokens_per_episode"] == pytest.approx(400 / 3) and s["tokens_per_decision"] == pytest.approx(400 / 12)
    assert s["latency_ms"]["PU"] == pytest.approx(25.0) and s["latency_ms"]["VQ"] == pytest.approx(20.0)
    assert math.isnan(s["latency_ms"]["WG"])
    bins = s["by_instruction_length"]
    assert [bins[k]["episodes"] for k in ("0-29", "30-39", ">=40")] == [1, 1, 1]
    assert bins["0-29"]["success"] == 1.0 and bins[">=40"]["success"] == 0.0
    assert s["by_floors"]["multi"]["episodes"] == 1
    assert s["backtracking"]["trigger_rate"] == pytest.approx(1 / 3) and s["backtracking"]["recovery_sr"] == 0.0
    md = summary_markdown(s)
    assert "| 3 | 33.3 | 16.7 | 12.33 |" in md


def test_a_failed_episodes_own_ndtw_is_undefined_and_counts_zero_over_a_run_with_references() -> None:
    from hsgm.eval.summary import episode_row
    from hsgm.viz.report import episode_values

    broken = _rec(2, 0.0, error="boom")
    assert math.isnan(episode_row(broken)["ndtw"]) and math.isnan(episode_values(broken)["ndtw"])
    with_refs = summarize([_rec(1, 1.0), broken])
    assert with_refs["ndtw"] == pytest.approx(0.4)  # (0.8 + 0) / 2: VLN-CE counts the failure as 0
    no_refs = _rec(3, 1.0)
    no_refs["metrics"] = {**no_refs["metrics"], "ndtw": None, "sdtw": None}  # type: ignore[dict-item]
    without = summarize([no_refs, broken])
    assert without["ndtw"] is None or math.isnan(without["ndtw"])
