"""Every study command: bad arguments are one line on stderr, exit 2, before any work, nothing written."""

from __future__ import annotations

from pathlib import Path

import pytest

from teabot.cli import main

BAD_ARGUMENTS = [
    ("adversarial", ["--seeds", "0"], "--seeds must be in 1 ... 1000"),
    ("adversarial", ["--seeds", "100000"], "--seeds must be in 1 ... 1000"),
    ("adversarial", ["--k-step", "0"], "--k-step must be in 1"),
    ("adversarial", ["--hesitation", "1.5"], "probability"),
    ("adversarial", ["--hesitation", "lots"], "comma-separated"),
    ("adversarial", ["--spread", "clustered"], "unknown spread"),
    ("adversarial", ["--learners", "gail"], "unknown learner"),
    ("detection", ["--seeds", "0"], "--seeds must be in 1 ... 1000"),
    ("detection", ["--seeds", "100000"], "--seeds must be in 1 ... 1000"),
    ("detection", ["--kinds", "burnt"], "unknown kind"),
    ("detection", ["--spreads", "clustered"], "unknown spread"),
    ("detection", ["--k", "three"], "comma-separated"),
    ("detection", ["--k", "40"], "nothing to run"),
    ("detection", ["--hesitation", "2"], "probability"),
    ("detection", ["--learners", "gail"], "unknown learner"),
    ("detection", ["--participants", "0"], "--participants must be >= 1"),
    ("detection", ["--workers", "0"], "--workers must be a whole number >= 1"),
    ("procedures", ["--shapes", "4x10"], "n_steps must be an integer in 5 ... 30"),
    ("procedures", ["--shapes", "8by12"], "NxD pairs"),
    ("procedures", ["--k-shares", "1.5"], "fraction of D"),
    ("procedures", ["--methods", "oracle"], "unknown method 'oracle'"),
    ("procedures", ["--mixtures", "cold"], "unknown mixture 'cold'"),
    ("procedures", ["--people", "some"], "unknown people 'some'"),
    ("procedures", ["--workers", "0"], "--workers must be >= 1"),
    ("classic", ["--env", "nowhere"], "unknown environment 'nowhere'"),
    ("classic", ["--env", "mountaincar", "--adversarial", "x"], "--adversarial must be comma-separated integers"),
    ("classic", ["--env", "mountaincar", "--features", "nope"], "unknown features 'nope'"),
    ("classic", ["--env", "mountaincar", "--workers", "0"], "--workers must be a whole number >= 1"),
]


@pytest.mark.parametrize("study, argv, message", BAD_ARGUMENTS)
def test_bad_arguments_exit_2_with_one_line_and_nothing_written(tmp_path: Path, capsys, study: str,
                                                                  argv: list[str], message: str) -> None:
    out = tmp_path / "never"
    assert main(["experiment", study, "--out", str(out), *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err
    assert not out.exists()
