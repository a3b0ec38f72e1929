"""SIGINT and SIGTERM sent at a sweep of delays, from 0 to past the end, to the real ``teabot``
console script (#26 item 1).

A delay is measured from the moment the process has been started (``Popen`` returns after the
``exec``). At every delay the command ends in one of three ways, and no other:

- **interrupted**: exit 130 (SIGINT) or 143 (SIGTERM), the last line on stderr
  ``teabot CMD: interrupted (SIG)``, no traceback; what it wrote says so: a ``report.json``
  marked with the signal (``run`` and ``execute``, once their arguments are checked), a
  recording only as ``episode.rrd.partial``, no study file (``demos``), no final table
  (``experiment``), no temporary file;
- **finished**: the signal came after the work was done (the process had exited, or only the
  interpreter's shutdown was left, where :func:`teabot.launch.script` ignores signals): exit 0 or
  1 and whole output, nothing marked interrupted;
- **before teabot**: the signal landed in the interpreter's own start, before
  :mod:`teabot.launch` ran its first line (site's ``.pth`` files, the console script's
  prelude): the process dies by the signal, or CPython prints its own ``KeyboardInterrupt``; no
  frame of ``teabot/launch.py`` or of the CLI, nothing written. No entry point can reach that
  window; the test holds it to the first second.

Never exit 4, never a bug log. The fast test sweeps ``execute``'s first 1.2 s (the start-up,
where the imports were unhandled before); the slow one sweeps ``run``, ``execute``, ``demos``,
``learn`` and ``experiment detection`` from 0 to past their end.
"""

from __future__ import annotations

import json
import re
import os
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

EXIT_BY_SIGNAL = {"SIGINT": 130, "SIGTERM": 143}
TEABOT = Path(sys.executable).with_name("teabot")  # the console script, as a user starts it
STARTUP_DELAYS = (0.0, 0.02, 0.05, 0.1, 0.15, 0.25, 0.4, 0.6, 0.8, 1.0, 1.2)


def argv_of(command: str, out: Path, demos_file: Path) -> list[str]:
    return {
        "run": ["run", "--max-attempts", "1", "--out", str(out)],
        "execute": ["execute", "--actions", "switch_kettle,add_water,add_milk", "--out", str(out)],
        "demos": ["demos", "--source", "sim", "--participants", "1", "--trials", "2", "--noise", "0",
                  "--out", str(out)],  # here ``out`` is the study's file
        "learn": ["learn", str(demos_file)],
        "experiment": ["experiment", "detection", "--seeds", "1", "--k", "0,3", "--learners", "rmaxent",
                       "--kinds", "missing", "--spreads", "random", "--workers", "1", "--out", str(out)],
    }[command]


@dataclass
class Ending:
    delay: float
    signal_name: str
    sent: bool  # False: the process had already exited
    code: int
    err: str
    out: Path
    command: str

    @property
    def words(self) -> str:
        return f"{self.command} {self.signal_name} at {self.delay:.2f} s: exit {self.code}, stderr {self.err[-800:]!r}"


def start(command: str, out: Path, demos_file: Path) -> subprocess.Popen:
    env = {**os.environ, "MUJOCO_GL": "egl", "PYTHONUNBUFFERED": "1", "TEABOT_LOG_DIR": str(out.parent / "logs")}
    return subprocess.Popen([str(TEABOT), *argv_of(command, out, demos_file)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, env=env, preexec_fn=as_from_a_terminal)


def as_from_a_terminal() -> None:
    """SIGINT handled as a terminal's Ctrl-C would be: a suite run in the background (``cmd &``) has
    SIGINT ignored, and a child inherits that (CPython then keeps it ignored, as POSIX expects)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def interrupt_at(command: str, delay: float, signal_name: str, out: Path, demos_file: Path) -> Ending:
    process = start(command, out, demos_file)
    watchdog = threading.Timer(300, process.kill)  # a hang fails instead of blocking the suite
    watchdog.start()
    try:
        time.sleep(delay)
        sent = process.poll() is None
        if sent:
            process.send_signal(getattr(signal, signal_name))
        _, err = process.communicate(timeout=280)
    finally:
        watchdog.cancel()
    return Ending(delay, signal_name, sent, process.returncode, err, out, command)


def out_of(command: str, folder: Path) -> Path:
    """What ``--out`` names: the study's file for ``demos``, else a folder (not there yet)."""
    return folder / ("study.jsonl" if command == "demos" else "out")


def written(out: Path) -> list[str]:
    return sorted(p.name for p in out.iterdir()) if out.is_dir() else []


def teabot_code_ran(err: str) -> bool:
    """Whether a traceback shows teabot's launcher or CLI at work: a frame of ``teabot/cli``, or of
    ``teabot/launch.py`` past line 0 (a module not yet begun; its signal handlers are its first statements)."""
    frames = re.findall(r'File "[^"]*teabot/(launch\.py|cli/[^"]*)", line (\d+)', err)
    return any(not (path == "launch.py" and line == "0") for path, line in frames)


def judge(ending: Ending) -> str:
    """Which of the three endings this is ("interrupted", "finished", "before teabot"); fails on any other."""
    code, err, out, command = ending.code, ending.err, ending.out, ending.command
    assert code != 4, ending.words
    assert not (out.parent / "logs").exists(), ending.words  # no bug log
    assert not [name for name in written(out) + written(out.parent) if name.startswith(".teabot")], ending.words
    assert "episode.rrd" not in written(out) or code in (0, 1), ending.words  # never a complete-looking recording
    report_file = out / "report.json"
    report = json.loads(report_file.read_text()) if report_file.exists() else None
    if code == EXIT_BY_SIGNAL[ending.signal_name]:
        assert ending.sent and "Traceback" not in err, ending.words
        assert err.strip().splitlines()[-1].startswith(f"teabot {command}"), ending.words
        assert err.strip().splitlines()[-1].endswith(f": interrupted ({ending.signal_name})"), ending.words
        if report is not None:
            assert report["interrupted"] == ending.signal_name, (report, ending.words)
            assert report.get("ok", report.get("success")) is False, ending.words
            recording = report["recording"]
            if recording is not None:
                assert recording["complete"] is False and recording["path"].endswith("episode.rrd.partial")
        else:  # stopped before its arguments were checked (or a command that writes no report): nothing
            assert "episode.rrd.partial" not in written(out), ending.words
        if command == "demos":
            assert not out.exists(), ending.words  # the study is written whole or not at all
        if command == "experiment":
            assert "results.csv" not in written(out), ending.words  # the final table only when every cell is done
        return "interrupted"
    if code in (0, 1):
        if "Traceback" in err:  # CPython's own start (site's .pth files), before teabot's first line
            assert not teabot_code_ran(err) and not out.exists(), ending.words
            assert err.strip().splitlines()[-1].startswith("KeyboardInterrupt"), ending.words
            return "before teabot"
        if command in ("run", "execute"):
            assert report is not None and "interrupted" not in report, ending.words
            assert "episode.rrd" in written(out), ending.words
        if command == "demos":
            assert out.is_file(), ending.words
        if command == "experiment":
            assert "results.csv" in written(out), ending.words
        return "finished"
    assert code == -getattr(signal, ending.signal_name), ending.words  # died by the signal, before any handler
    assert not teabot_code_ran(err) and not out.exists(), ending.words
    return "before teabot"


def sweep(command: str, delays: list[float], tmp_path: Path, demos_file: Path) -> list[tuple[float, str, str]]:
    endings = []
    for index, delay in enumerate(delays):
        signal_name = ("SIGINT", "SIGTERM")[index % 2]
        folder = tmp_path / f"{command}-{index}"
        folder.mkdir()
        ending = interrupt_at(command, delay, signal_name, out_of(command, folder), demos_file)
        kind = judge(ending)
        if kind == "before teabot":
            assert delay <= 1.0, ending.words  # the interpreter's own start is well under a second
        endings.append((delay, signal_name, kind))
    return endings


@pytest.fixture(scope="module")
def demos_file(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("study") / "study.jsonl"
    subprocess.run([str(TEABOT), "demos", "--participants", "2", "--trials", "4", "--out", str(path)],
                   check=True, capture_output=True)
    return path


def test_the_console_script_is_the_launcher() -> None:
    """The sweep is of the installed console script: it must enter through teabot.launch (else reinstall)."""
    assert "teabot.launch" in TEABOT.read_text(), f"{TEABOT} predates teabot.launch: pip install -e ."


def test_a_signal_in_the_first_second_of_execute(tmp_path: Path, demos_file: Path) -> None:
    endings = sweep("execute", list(STARTUP_DELAYS), tmp_path, demos_file)
    kinds = [kind for _, _, kind in endings]
    assert "finished" not in kinds, endings
    assert kinds[-4:] == ["interrupted"] * 4, endings  # from 0.6 s on, always handled (only the interpreter start escapes)
    print(endings)


@pytest.mark.slow
@pytest.mark.parametrize("command", ["run", "execute", "demos", "learn", "experiment"])
def test_a_signal_at_any_moment_of_a_command(command: str, tmp_path: Path, demos_file: Path) -> None:
    """Delays from 0 to past the end of an uninterrupted run of the same command (timed first): 13
    delays, SIGINT and SIGTERM in turn, every one judged by :func:`judge`."""
    folder = tmp_path / "whole"
    folder.mkdir()
    began = time.monotonic()
    whole = start(command, out_of(command, folder), demos_file)
    _, err = whole.communicate(timeout=300)
    duration = time.monotonic() - began
    assert whole.returncode in (0, 1), err
    end = 1.5 * duration + 1.0  # past the end, also of a run slower than the timed one (the load varies)
    working = max(0.6 * duration, 0.5)  # how long it surely still works (a faster machine, a shorter run)
    inside = [round(0.2 + (working - 0.2) * step / 4, 2) for step in range(5)]
    late = [round(working + (end - working) * step / 6, 2) for step in range(1, 7)]
    endings = sweep(command, [0.0, 0.05, *inside, *late], tmp_path, demos_file)
    listing = f"{command}, {duration:.1f} s uninterrupted: " + ", ".join(f"{d:.2f} s {s} {k}" for d, s, k in endings)
    during = [kind for delay, _, kind in endings if 0.2 <= delay <= 0.5 * duration]
    assert len(during) >= 4 and set(during) == {"interrupted"}, listing  # while it works: always handled
    assert "finished" in [kind for _, _, kind in endings], listing  # the sweep went past the end
    print(listing)
