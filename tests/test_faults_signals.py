"""SIGINT and SIGTERM sent to real ``teabot`` processes at several moments (part of #17).

An interrupted ``run`` or ``execute`` exits 130 (SIGINT) or 143 (SIGTERM) with one line, writes
its report marked with the signal and what was done until then, and keeps the recording as
``episode.rrd.partial`` (never a complete-looking ``episode.rrd``); an interrupted
``demos --source sim`` writes nothing at all. No temporary file is left in any case.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import threading
from pathlib import Path

import pytest

EXIT_BY_SIGNAL = {"SIGINT": 130, "SIGTERM": 143}

# command -> (argv, the stdout lines (regexes) after which the signal is sent: the moments)
MOMENTS: dict[str, tuple[list[str], dict[str, str]]] = {
    "execute": (["execute", "--actions", "switch_kettle,add_water,add_milk"],
                {"opening": r"^seed 0, noise", "mid-episode": r"^switch_kettle\s+ok"}),
    "run": (["run", "--max-attempts", "1"], {"opening": r"^\[4/4\]", "mid-episode": r"^\s+switch_kettle\s"}),
    "demos": (["demos", "--source", "sim", "--participants", "1", "--trials", "3", "--noise", "0"],
              {"mid-study": r"^\s+p\S*: "}),
}


def as_from_a_terminal() -> None:
    """SIGINT as a terminal's Ctrl-C delivers it: a suite run in the background (``cmd &``) has SIGINT
    ignored, which a child inherits (and CPython then keeps ignored, as POSIX expects)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def interrupt(command: str, moment: str, signal_name: str, out: Path) -> tuple[int, str, list[str]]:
    """Start ``teabot command``, send ``signal_name`` once stdout shows ``moment``'s line; its exit
    code, its stderr and the stdout lines printed before the signal."""
    argv, moments = MOMENTS[command]
    env = {**os.environ, "MUJOCO_GL": "egl", "PYTHONUNBUFFERED": "1"}
    process = subprocess.Popen(
        [sys.executable, "-c", "import sys; from teabot.cli import main; sys.exit(main())", *argv, "--out", str(out)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, preexec_fn=as_from_a_terminal,
    )
    watchdog = threading.Timer(120, process.kill)  # a test that hangs fails instead
    watchdog.start()
    try:
        seen: list[str] = []
        assert process.stdout is not None
        for line in process.stdout:
            seen.append(line.rstrip("\n"))
            if re.search(moments[moment], line):
                process.send_signal(getattr(signal, signal_name))
                break
        _, err = process.communicate(timeout=100)
    finally:
        watchdog.cancel()
    return process.returncode, err, seen


def _check(command: str, moment: str, signal_name: str, tmp_path: Path) -> None:
    out = tmp_path / ("study.jsonl" if command == "demos" else "out")
    code, err, seen = interrupt(command, moment, signal_name, out)
    assert code == EXIT_BY_SIGNAL[signal_name], (code, err, seen)
    assert err.strip().splitlines()[-1] == f"teabot {command}: interrupted ({signal_name})", err
    assert "Traceback" not in err, err
    folder = out.parent if command == "demos" else out
    leftovers = [p.name for p in folder.iterdir() if p.name.startswith(".teabot")]
    assert not leftovers, leftovers
    if command == "demos":
        assert not out.exists()  # a study is written whole or not at all
        return
    report = json.loads((out / "report.json").read_text())
    assert report["interrupted"] == signal_name
    assert report.get("ok", report.get("success")) is False
    done = [line for line in seen if re.search(r"\s(ok|FAILED)\b", line)]
    assert len(report["executed"]) >= len(done)  # every action it printed is in the report
    recording = report["recording"]
    assert not (out / "episode.rrd").exists()  # never a complete-looking recording
    if recording is None:  # stopped before the recorder opened its file: there is none
        assert not (out / "episode.rrd.partial").exists() and moment == "opening"
        return
    assert recording["complete"] is False and recording["path"] == str(out / "episode.rrd.partial")
    assert recording["interrupted"] == signal_name and (out / "episode.rrd.partial").is_file()


@pytest.mark.parametrize("command, moment, signal_name", [
    ("execute", "mid-episode", "SIGINT"),
    ("run", "mid-episode", "SIGTERM"),
    ("demos", "mid-study", "SIGTERM"),
])
def test_an_interrupted_command_reports_and_loses_nothing(command: str, moment: str, signal_name: str,
                                                          tmp_path: Path) -> None:
    _check(command, moment, signal_name, tmp_path)


@pytest.mark.slow
@pytest.mark.parametrize("command, moment", [(c, m) for c, (_, moments) in MOMENTS.items() for m in moments])
@pytest.mark.parametrize("signal_name", ["SIGINT", "SIGTERM"])
def test_interrupts_at_every_moment(command: str, moment: str, signal_name: str, tmp_path: Path) -> None:
    _check(command, moment, signal_name, tmp_path)


@pytest.mark.parametrize("signal_name", ["SIGINT", "SIGTERM"])
def test_an_interrupt_inside_an_import_is_an_interrupt_not_a_bug(signal_name: str, monkeypatch, capsys) -> None:
    """A signal that lands while a C extension initialises comes out of the import as
    ``ImportError: initialization failed`` chained to the interrupt (seen with ``import mujoco``
    2.0 s into ``teabot run``): 130 or 143 and one line, never exit 4 and a bug log."""
    from teabot.cli import main
    from teabot.cli.commands import render
    from teabot.run.interrupts import Terminated

    def import_interrupted(args):  # what pybind11 raises when its module init is interrupted
        try:
            raise Terminated() if signal_name == "SIGTERM" else KeyboardInterrupt()
        except KeyboardInterrupt as interrupt:
            raise ImportError("initialization failed") from interrupt

    monkeypatch.setattr(render, "run", import_interrupted)
    code = main(["render", "--out", "unused.png"])
    err = capsys.readouterr().err
    assert code == EXIT_BY_SIGNAL[signal_name] and err == f"teabot render: interrupted ({signal_name})\n"


# The launcher in a fresh interpreter, its CLI import replaced by one a signal interrupts inside a
# class body: CPython turns the KeyboardInterrupt into ``RuntimeError: Error calling __set_name__``.
INTERRUPTED_CLASS_BODY = """
import sys, types
from teabot.run.interrupts import Terminated

def __getattr__(name):
    try:
        raise {interrupt}
    except KeyboardInterrupt as interrupt:
        raise RuntimeError("Error calling __set_name__ on 'cached_property' instance 'processor' in "
                           "'uname_result'") from interrupt

cli = types.ModuleType("teabot.cli")
cli.__getattr__ = __getattr__
sys.modules["teabot.cli"] = cli
from teabot import launch
sys.exit(launch.main(["execute", "--actions", "switch_kettle"]))
"""


@pytest.mark.parametrize("signal_name", ["SIGINT", "SIGTERM"])
def test_an_interrupt_inside_a_class_body_of_the_launchers_imports_is_an_interrupt(signal_name: str) -> None:
    """Ctrl-C 0.05 s into ``teabot execute`` once landed in ``import platform``'s class
    ``uname_result``: a ``RuntimeError`` chained to the interrupt, which the launcher let through as
    a traceback. It is 130 or 143 and one line, like every other interrupt."""
    interrupt = "Terminated()" if signal_name == "SIGTERM" else "KeyboardInterrupt()"
    result = subprocess.run([sys.executable, "-c", INTERRUPTED_CLASS_BODY.format(interrupt=interrupt)],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == EXIT_BY_SIGNAL[signal_name], result.stderr
    assert result.stderr == f"teabot execute: interrupted ({signal_name})\n"
