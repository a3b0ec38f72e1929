"""A full disk and a failing disk under every writer (part of #17): ENOSPC and EIO injected by
monkeypatching the file layer (no mount needed), at the two places a write can fail — while the
bytes go out (``write``) and when the finished file is renamed into place (``rename``).

Every case must end in exit code 3 (never 1, which means "no tea", never a traceback), one
line on stderr naming the file the user asked for, and nothing half-written: no target file
that is not whole, no temporary left behind.
"""

from __future__ import annotations

import builtins
import errno
import io
import os
import sys
import threading
import time
from pathlib import Path
from typing import Any

import pytest

from teabot.cli import EXIT_IO, main

ERRNOS = {"ENOSPC": errno.ENOSPC, "EIO": errno.EIO}


class _FailingFile:
    """A file opened for writing whose every write fails with ``code``, as on a full or broken disk."""

    def __init__(self, handle: Any, code: int) -> None:
        self._handle, self._code = handle, code

    def write(self, *args: Any, **kwargs: Any) -> int:
        raise OSError(self._code, os.strerror(self._code))

    writelines = write

    def __getattr__(self, name: str) -> Any:
        return getattr(self._handle, name)

    def __enter__(self) -> _FailingFile:
        return self

    def __exit__(self, *exc: object) -> None:
        self._handle.close()


def inject(monkeypatch: pytest.MonkeyPatch, root: Path, stage: str, code: int) -> None:
    """From now on, files under ``root`` fail with ``code`` at ``stage`` (``write`` or ``rename``)."""
    root = root.resolve()

    def under_root(target: Any) -> bool:
        if isinstance(target, int):
            target = os.readlink(f"/proc/self/fd/{target}")
        try:
            return Path(os.fsdecode(target)).resolve().is_relative_to(root)
        except (TypeError, ValueError):
            return False

    if stage == "write":
        real_open = io.open

        def failing_open(file: Any, mode: str = "r", *args: Any, **kwargs: Any) -> Any:
            handle = real_open(file, mode, *args, **kwargs)
            if any(flag in mode for flag in "wax+") and under_root(file):
                return _FailingFile(handle, code)
            return handle

        monkeypatch.setattr(io, "open", failing_open)
        monkeypatch.setattr(builtins, "open", failing_open)
    else:
        real_replace = os.replace

        def failing_replace(source: Any, target: Any, *args: Any, **kwargs: Any) -> None:
            if under_root(Path(os.fsdecode(target)).parent):
                raise OSError(code, os.strerror(code), os.fsdecode(source))
            real_replace(source, target, *args, **kwargs)

        monkeypatch.setattr(os, "replace", failing_replace)


# command -> (argv before --out, the --out value under the folder, the file the message must name)
COMMANDS: dict[str, tuple[list[str], str, str]] = {
    "demos": (["demos", "--participants", "2", "--trials", "2"], "study.jsonl", "study.jsonl"),
    "render": (["render", "--width", "64", "--height", "48", "--settle", "0"], "scene.png", "scene.png"),
    "run": (["run", "--no-record", "--max-attempts", "1"], "run", "run/report.json"),
    "execute": (["execute", "--actions", "do_nothing"], "exe", "exe/report.json"),
    "detection": (["experiment", "detection", "--seeds", "1", "--k", "0", "--workers", "1"], "det", "det/results.csv"),
    "adversarial": (["experiment", "adversarial", "--seeds", "1", "--k-step", "36", "--workers", "1"], "adv",
                    "adv/results.csv"),
}
SWEEPS = ("detection", "adversarial")
FAST = [  # every command, both errors and both stages among them; the rest is the slow sweep
    ("demos", "write", "ENOSPC"), ("demos", "rename", "EIO"), ("render", "write", "ENOSPC"),
    ("render", "rename", "EIO"), ("run", "write", "ENOSPC"), ("execute", "rename", "EIO"),
    ("execute", "write", "ENOSPC"), ("detection", "write", "EIO"), ("adversarial", "rename", "ENOSPC"),
]
ALL = [(c, s, e) for c in COMMANDS for s in ("write", "rename") for e in ERRNOS]
SLOW = [case for case in ALL if case not in FAST]


def _check_io_failure(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str],
                      command: str, stage: str, error: str) -> None:
    argv, out_name, named = COMMANDS[command]
    folder = tmp_path / "disk"
    folder.mkdir()
    inject(monkeypatch, folder, stage, ERRNOS[error])
    code = main([*argv, "--out", str(folder / out_name)])
    monkeypatch.undo()
    err = capsys.readouterr().err
    assert code == EXIT_IO, err
    # one line of error; a sweep's progress lines ("detection: 3/4 cells ...") may come before it
    *progress, last = err.splitlines()
    assert "Traceback" not in err and all(line.startswith(f"{command}: ") for line in progress), err
    # a sweep writes its journal first: a failing write names it, a failing rename results.csv
    names = [named, str(Path(named).with_name("journal.jsonl"))] if command in SWEEPS and stage == "write" else [named]
    assert any(f"I/O error: {folder / name}: {os.strerror(ERRNOS[error])} [{error}]" in last for name in names), err
    left = sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file())
    # nothing half-written, no temporary: a run or an execution keeps only its recording (whole,
    # or kept as .partial when its own rename failed); a sweep keeps the journal of its finished
    # cells, so that --resume finishes it without redoing them
    assert all(Path(name).name in ("episode.rrd", "episode.rrd.partial", "journal.jsonl") for name in left), left


@pytest.mark.parametrize("command, stage, error", FAST)
def test_a_failing_disk_is_exit_3_naming_the_file_with_nothing_half_written(
    command: str, stage: str, error: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys
) -> None:
    _check_io_failure(tmp_path, monkeypatch, capsys, command, stage, error)


@pytest.mark.slow
@pytest.mark.parametrize("command, stage, error", SLOW)
def test_a_failing_disk_sweep(command: str, stage: str, error: str, tmp_path: Path, monkeypatch, capsys) -> None:
    _check_io_failure(tmp_path, monkeypatch, capsys, command, stage, error)


# -- the recording: Rerun's file writer dies, or hangs ----------------------------------

# Rerun's two ways of saying that the file writer stopped: its thread died, or its flush stalled.
RERUN_WRITER_ERRORS = ("File-writer thread shut down prematurely", "Flush timed out - not all log messages were sent")


def _writer(monkeypatch: pytest.MonkeyPatch, prelude: str) -> None:
    """Run the recording's writer process (teabot.recording.writer) after ``prelude``."""
    from teabot.recording import remote

    monkeypatch.setattr(remote, "WRITER_COMMAND", (sys.executable, "-P", "-c", f"{prelude}; {remote.WRITER_BOOTSTRAP}"))


def _small_disk(monkeypatch: pytest.MonkeyPatch, limit: int = 200_000) -> None:
    """The writer's files may not grow past ``limit`` bytes (RLIMIT_FSIZE): past it every write
    fails (EFBIG) as on a full disk, and Rerun's file writer stalls or dies, for real."""
    _writer(monkeypatch, "import resource, signal; signal.signal(signal.SIGXFSZ, signal.SIG_IGN); "
                         f"resource.setrlimit(resource.RLIMIT_FSIZE, ({limit}, {limit}))")


@pytest.mark.parametrize("argv", [["execute", "--actions", "do_nothing"], ["run", "--max-attempts", "1"]])
def test_a_recording_that_fails_keeps_its_partial_file_and_the_report_says_so(
    argv: list[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys
) -> None:
    import json

    from teabot.recording.closing import ABANDON_WAIT_S, FLUSH_TIMEOUT_S

    _small_disk(monkeypatch)
    out = tmp_path / "out"
    started = time.perf_counter()
    code = main([*argv, "--out", str(out)])
    elapsed = time.perf_counter() - started
    err = capsys.readouterr().err
    assert code == EXIT_IO and err.count("\n") == 1, err
    assert any(f"the recording could not be written whole ({reason}" in err for reason in RERUN_WRITER_ERRORS), err
    assert str(out / "episode.rrd.partial") in err and str(out / "report.json") in err
    assert elapsed < 60 + FLUSH_TIMEOUT_S + ABANDON_WAIT_S  # never an unbounded wait
    assert sorted(p.name for p in out.iterdir()) == ["episode.rrd.partial", "report.json"]
    report = json.loads((out / "report.json").read_text())
    assert report["recording"]["path"] == str(out / "episode.rrd.partial")
    assert report["recording"]["complete"] is False and report["recording"]["error"] in RERUN_WRITER_ERRORS
    assert report["executed"]  # what the physics did is all there


@pytest.mark.parametrize("prelude, reason", [
    ("import sys; sys.exit(5)", "the recording's writer stopped"),
    ("import time; time.sleep(60)", "the recording's writer did not finish within 1 s"),
])
def test_a_writer_process_that_dies_or_hangs_costs_the_recording_not_the_run(
    prelude: str, reason: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys
) -> None:
    import json

    from teabot.recording import remote

    _writer(monkeypatch, prelude)
    monkeypatch.setattr(remote, "WRITER_GRACE_S", 1.0)
    out = tmp_path / "out"
    code = main(["execute", "--actions", "add_water", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == EXIT_IO and err.count("\n") == 1 and reason in err, err
    report = json.loads((out / "report.json").read_text())
    assert report["recording"]["complete"] is False and reason in report["recording"]["error"]
    assert report["executed"][0]["ok"]  # the water was poured all the same


def test_closing_a_stream_that_hangs_is_bounded() -> None:
    """A file writer stuck for ever (8 of 10 tries on a nearly full disk in the audit) costs
    the flush's timeout and a second, never a hang."""
    from teabot.recording.closing import ABANDON_WAIT_S, finish_stream

    stuck = threading.Event()

    class Hung:
        def flush(self, *, timeout_sec: float) -> None:
            assert timeout_sec < 60
            raise RuntimeError("Flush timed out - not all log messages were sent")

        def disconnect(self) -> None:
            stuck.wait()  # for ever (until the test ends)

    started = time.perf_counter()
    error = finish_stream(Hung(), Path("."), timeout_s=0.5)
    assert time.perf_counter() - started < 0.5 + ABANDON_WAIT_S + 0.5
    assert error is not None and error.startswith("Flush timed out")
    stuck.set()


def test_a_disk_already_full_is_reported_before_the_episode(tmp_path: Path, monkeypatch, capsys) -> None:
    """No room for even the report's reserve: exit 3 at once, naming the report, nothing left."""
    out = tmp_path / "out"
    out.mkdir()
    inject(monkeypatch, out, "write", errno.ENOSPC)
    started = time.perf_counter()
    code = main(["execute", "--actions", "add_water", "--out", str(out)])
    monkeypatch.undo()
    err = capsys.readouterr().err
    assert code == EXIT_IO and f"{out / 'report.json'}: No space left on device" in err, err
    assert list(out.iterdir()) == [] and time.perf_counter() - started < 20  # add_water never ran


def test_sim_demonstrations_whose_recordings_fail_keep_the_study_and_say_so(tmp_path: Path, monkeypatch,
                                                                             capsys) -> None:
    _small_disk(monkeypatch)
    study, record = tmp_path / "study.jsonl", tmp_path / "rec"
    code = main(["demos", "--source", "sim", "--participants", "1", "--trials", "1", "--noise", "0",
                 "--out", str(study), "--record", str(record)])
    err = capsys.readouterr().err
    assert code == EXIT_IO and err.count("\n") == 1 and "1 recordings could not be written whole" in err, err
    assert study.is_file() and [p.name for p in record.iterdir()] == ["p1-t01.rrd.partial"]
    # why, not only which: the writer's own reason, as `teabot run` reports it
    assert any(f"{record / 'p1-t01.rrd.partial'} ({reason}" in err for reason in RERUN_WRITER_ERRORS), err
