"""``teabot demos``: generate and check, and bad input that writes nothing."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from tasks import read_demos
from teabot.cli import main


def run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's own errors
        code = int(exc.code)
    out, err = capsys.readouterr()
    return code, out, err


def test_generate_writes_a_valid_study_and_summarises_it(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out_file = tmp_path / "study.jsonl"
    code, out, _ = run(["demos", "--adversarial", "6", "--seed", "1", "--out", str(out_file)], capsys)
    assert code == 0
    demos = read_demos(out_file)
    assert len(demos) == 36 and sum(d.label == "adversarial" for d in demos) == 6
    assert "36 symbolic demonstrations" in out
    for person in ("p1", "p2", "p3"):
        assert f"\n{person}: 12 demonstrations" in out


def test_the_same_command_gives_the_same_bytes(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    files = [tmp_path / "a.jsonl", tmp_path / "b.jsonl"]
    for f in files:
        argv = ["demos", "--adversarial", "0.25", "--kind", "cold", "--spread", "systematic",
                "--hesitation", "0.1", "--seed", "7", "--out", str(f)]
        assert run(argv, capsys)[0] == 0
    assert files[0].read_bytes() == files[1].read_bytes()


def test_check_summarises_a_good_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "s.jsonl"
    run(["demos", "--adversarial", "12", "--spread", "systematic", "--seed", "2", "--out", str(path)], capsys)
    code, out, _ = run(["demos", "--check", str(path)], capsys)
    assert code == 0
    assert "valid teabot-demo/1" in out and "24 correct, 12 adversarial" in out
    assert "12 demonstrations, 0 correct, 12 adversarial" in out  # the systematic participant
    assert "orders: " in out and "hesitations " in out and "adversarial: " in out


@pytest.mark.parametrize(
    "content, message",
    [
        (b"", "bad.jsonl:1: empty file"),
        (b'{"format": "teabot-demo/1", "id": ', "bad.jsonl:1: truncated JSON"),
    ],
)
def test_check_reports_a_bad_file_in_one_line_with_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], content: bytes, message: str
) -> None:
    path = tmp_path / "bad.jsonl"
    path.write_bytes(content)
    code, out, err = run(["demos", "--check", str(path)], capsys)
    assert code == 2 and message in err and err.count("\n") == 1 and out == ""


BAD_ARGUMENTS = [
    (["--adversarial", "37"], "only 36"),
    (["--adversarial", "-2"], ">= 0"),
    (["--adversarial", "1.5"], r"in [0, 1]"),
    (["--adversarial", "lots"], "a count or a fraction"),
    (["--kind", "spicy"], "invalid choice"),
    (["--spread", "clumped"], "invalid choice"),
    (["--participants", "0"], "at least one participant"),
    (["--trials", "0"], "trials must be an integer >= 1"),
    (["--hesitation", "2"], "hesitation"),
    (["--noise", "-1"], "noise"),
    (["--missing", "0", "--adversarial", "1"], "leaves out 1 to 4"),
    (["--record", "recs"], "--record needs --source sim"),
    (["--seed", "-3"], "seed"),
]


@pytest.mark.parametrize("extra, message", BAD_ARGUMENTS, ids=[" ".join(b[0]) for b in BAD_ARGUMENTS])
def test_bad_input_is_exit_2_and_writes_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], extra: list[str], message: str
) -> None:
    out_file = tmp_path / "never.jsonl"
    code, _, err = run(["demos", *extra, "--out", str(out_file)], capsys)
    assert code == 2 and message in err and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


def test_an_unusable_out_path_is_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run(["demos", "--out", str(tmp_path)], capsys)
    assert code == 2 and "is a folder" in err
    code, _, err = run(["demos", "--out", str(tmp_path / "nowhere" / "d.jsonl")], capsys)
    assert code == 2 and "does not exist" in err
    code, _, err = run(["demos", "--check", str(tmp_path / "missing.jsonl")], capsys)
    assert code == 2 and "no such file" in err
    code, _, err = run(["demos", "--check", "a", "--out", "b"], capsys)
    assert code == 2 and "not allowed with" in err


def test_the_installed_command_runs(tmp_path: Path) -> None:
    out_file = tmp_path / "d.jsonl"
    done = subprocess.run(
        [sys.executable, "-m", "teabot", "demos", "--trials", "2", "--out", str(out_file)],
        capture_output=True, text=True, timeout=60,
    )
    assert done.returncode == 0, done.stderr
    assert len(read_demos(out_file)) == 6
