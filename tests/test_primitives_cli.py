"""``teabot execute``: validation before anything runs, and the report of a short run."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from teabot.cli import main


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--actions", "brew"], "unknown action"),
        (["--actions", ""], "empty"),
        (["--actions", "stir,,stir"], "empty entry"),
        (["--actions", "stir", "--noise", "-0.5"], "--noise"),
        (["--actions", "stir", "--noise", "nan"], "--noise"),
    ],
)
def test_bad_input_is_one_line_exit_2_and_nothing_written(
    argv: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    assert main(["execute", *argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert not out.exists()


def test_a_run_writes_its_report(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    assert main(["execute", "--actions", "do_nothing,do_nothing", "--seed", "3", "--out", str(out)]) == 0
    report = json.loads((out / "report.json").read_text())
    assert [step["action"] for step in report["executed"]] == ["do_nothing", "do_nothing"]
    for step in report["executed"]:
        assert set(step) == {"action", "ok", "reason", "state_before", "state_after", "sim_time"}
        assert step["ok"] and step["reason"] is None and step["state_after"] == [0, 0, 0, 0, 0, 0]
    assert (out / "episode.rrd").stat().st_size > 0
    assert "do_nothing" in capsys.readouterr().out
