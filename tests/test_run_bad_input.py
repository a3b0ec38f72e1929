"""``teabot run`` rejects bad input in one line with exit code 2, before doing any work."""

from __future__ import annotations

from pathlib import Path

import pytest

from teabot.cli import EXIT_USAGE, main


def run_cli(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    try:
        code = main(["run", *argv])
    except SystemExit as exc:  # argparse's own errors (unknown choice)
        code = int(exc.code)
    return code, capsys.readouterr().err


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--adversarial", "37"], "K must be in 0..36"),
        (["--participants", "2", "--trials", "5", "--adversarial", "11"], "K must be in 0..10"),
        (["--adversarial", "-1"], "K must be in 0..36"),
        (["--learner", "dagger"], "--learner must be one of rmaxent"),
        (["--learner", "no_such_module_here:make"], "cannot import 'no_such_module_here'"),
        (["--trusted", "0"], "--trusted 0: must be in 1..36"),
        (["--trusted", "37"], "--trusted 37: must be in 1..36"),
        (["--trusted", "many"], "--trusted must be an integer or 'auto'"),
        (["--learner", "bc", "--trusted", "20"], "--trusted is for the learners given M"),
        (["--trials", "0"], "--trials must be >= 1"),
        (["--max-attempts", "0"], "--max-attempts must be >= 1"),
        (["--seed", "-3"], "--seed must be >= 0"),
    ],
)
def test_bad_arguments_fail_in_one_line_and_write_nothing(
    argv: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    code, err = run_cli([*argv, "--out", str(out)], capsys)
    assert code == EXIT_USAGE
    assert message in err and err.count("\n") == 1
    assert not out.exists()


def test_an_out_path_that_is_a_file_is_rejected(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    blocker = tmp_path / "report.txt"
    blocker.write_text("not a folder")
    for out in (blocker, blocker / "run"):
        code, err = run_cli(["--out", str(out)], capsys)
        assert code == EXIT_USAGE and "not a folder" in err and err.count("\n") == 1
    assert blocker.read_text() == "not a folder"


def test_an_out_folder_that_cannot_be_written_is_rejected(capsys: pytest.CaptureFixture[str]) -> None:
    # /proc refuses new files even to root, unlike a folder with its write bits cleared.
    code, err = run_cli(["--out", "/proc/teabot-run"], capsys)
    assert code == EXIT_USAGE and "cannot write into /proc" in err and err.count("\n") == 1


def test_a_library_error_past_validation_is_a_bug_not_bad_input(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """Only argument validation maps a ValueError to exit 2: one raised by the pipeline itself is
    a bug, exit 4 (never 1, which means "no tea"), one line naming the log file that holds its
    traceback; with --debug the traceback is printed instead."""
    import teabot.run.pipeline
    from teabot.cli import EXIT_BUG

    def broken(config: object, echo: object = None) -> None:
        raise ValueError("a bug in the library")

    monkeypatch.setattr(teabot.run.pipeline, "run_tea", broken)
    monkeypatch.setenv("TEABOT_LOG_DIR", str(tmp_path))
    assert main(["run", "--out", str(tmp_path / "run"), "--no-record"]) == EXIT_BUG
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "internal error (a bug): ValueError: a bug in the library" in err
    log = Path(err.split("traceback in ")[1].strip())
    assert log.parent == tmp_path and "Traceback" in log.read_text() and "def broken" not in err
    assert main(["--debug", "run", "--out", str(tmp_path / "run"), "--no-record"]) == EXIT_BUG
    err = capsys.readouterr().err
    assert "Traceback (most recent call last)" in err and 'raise ValueError("a bug in the library")' in err


def test_the_pipeline_is_a_function_with_its_own_errors() -> None:
    from teabot.run.pipeline import ConfigError, RunConfig

    config = RunConfig(participants=2, trials=6)
    assert (config.adversarial, config.trusted) == (4, 8)  # a third adversarial, M = D - K
    with pytest.raises(ConfigError, match="trusted 13: must be in 1..12"):
        RunConfig(participants=2, trials=6, trusted=13)
    with pytest.raises(ValueError, match="learner must be one of"):
        RunConfig(learner="dagger")
