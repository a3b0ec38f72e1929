"""The cell engines: serial, process pool and a local Ray instance give the same bytes; a killed sweep
resumes to the same file; foreign or corrupt journals and bad engine options are exit 2, nothing lost."""

from __future__ import annotations

import io
import json
import time
from pathlib import Path

import pytest

from teabot.cli import main
from teabot.experiments import study_engine
from teabot.experiments.cells import Cell, Engine, EngineError, run_cells
from teabot.experiments.journal import NAME, Journal
from teabot.experiments.progress import ProgressBar

# Four cells: both spreads x k in {0, 36} x one learner (two of them per study would double the cost).
SMALL = ["experiment", "adversarial", "--seeds", "1", "--k-step", "36", "--hesitation", "0.1",
         "--learners", "rmaxent"]


def _sweep(out: Path, *extra: str) -> int:
    return main([*SMALL, "--out", str(out), *extra])


@pytest.fixture(scope="module")
def serial_bytes(tmp_path_factory: pytest.TempPathFactory) -> bytes:
    out = tmp_path_factory.mktemp("serial") / "out"
    assert _sweep(out, "--workers", "1") == 0
    assert not (out / NAME).exists()  # the journal goes once the files are written
    return (out / "results.csv").read_bytes()


def test_process_pool_gives_the_serial_bytes(tmp_path: Path, serial_bytes: bytes) -> None:
    assert _sweep(tmp_path / "pool", "--workers", "2") == 0
    assert (tmp_path / "pool" / "results.csv").read_bytes() == serial_bytes
    timings = (tmp_path / "pool" / "timings.csv").read_text().splitlines()
    assert timings[0].endswith(",fit_seconds") and len(timings) == 1 + 4


def test_local_ray_gives_the_serial_bytes(tmp_path: Path, serial_bytes: bytes) -> None:
    ray = pytest.importorskip("ray")
    try:
        assert _sweep(tmp_path / "ray", "--ray", "--workers", "2") == 0
    finally:
        ray.shutdown()
    assert (tmp_path / "ray" / "results.csv").read_bytes() == serial_bytes


def test_a_killed_sweep_resumes_redoing_nothing_and_ends_with_the_same_file(
        tmp_path: Path, serial_bytes: bytes, monkeypatch: pytest.MonkeyPatch) -> None:
    out = tmp_path / "killed"
    appended = []
    real_append = Journal.append

    def append_then_die(self: Journal, key: tuple, result: object) -> None:
        real_append(self, key, result)
        appended.append(key)
        if len(appended) == 2:
            raise KeyboardInterrupt  # as if killed after two cells

    monkeypatch.setattr(Journal, "append", append_then_die)
    assert _sweep(out, "--workers", "1") == 130
    assert not (out / "results.csv").exists()
    assert len((out / NAME).read_text().splitlines()) == 1 + 2  # header and the two finished cells
    monkeypatch.setattr(Journal, "append", real_append)

    assert _sweep(out, "--workers", "1") == 2  # without --resume the unfinished journal is kept, not replaced
    fitted = []
    real_fit = study_engine.fit_cell
    monkeypatch.setattr(study_engine, "fit_cell", lambda args: fitted.append(args[1:6]) or real_fit(args))
    assert _sweep(out, "--workers", "1", "--resume") == 0
    assert len(fitted) == 2 and all(("fit", *cell) not in appended for cell in fitted)
    assert (out / "results.csv").read_bytes() == serial_bytes
    assert not (out / NAME).exists()


def _interrupted_journal(out: Path, monkeypatch: pytest.MonkeyPatch) -> bytes:
    def die(self: Journal, key: tuple, result: object) -> None:
        raise KeyboardInterrupt

    with monkeypatch.context() as patch:
        patch.setattr(Journal, "append", die)
        assert _sweep(out, "--workers", "1") == 130
    return (out / NAME).read_bytes()


def test_resume_on_another_sweeps_journal_is_exit_2_and_keeps_it(tmp_path: Path, capsys,
                                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    out = tmp_path / "other"
    before = _interrupted_journal(out, monkeypatch)
    capsys.readouterr()
    assert main([*SMALL, "--out", str(out), "--resume", "--hesitation", "0.2"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "another sweep" in err[0] and "hesitations" in err[0]
    assert main(["experiment", "detection", "--out", str(out), "--resume", "--seeds", "1"]) == 2
    assert "'adversarial' sweep" in capsys.readouterr().err
    assert (out / NAME).read_bytes() == before


@pytest.mark.parametrize("damage", [b'{"cell": ["fit", "random"\n', b"\n", b'{"cell": [], "rows": 1}\n',
                                    b'{"cell": "fit", "result": []}\n'])
def test_a_corrupt_journal_line_is_exit_2_and_the_journal_is_never_overwritten(
        tmp_path: Path, capsys, monkeypatch: pytest.MonkeyPatch, damage: bytes) -> None:
    out = tmp_path / "corrupt"
    damaged = _interrupted_journal(out, monkeypatch) + damage
    (out / NAME).write_bytes(damaged)
    capsys.readouterr()
    assert _sweep(out, "--resume", "--workers", "1") == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"{NAME}:2:" in err[0]
    assert (out / NAME).read_bytes() == damaged and not (out / "results.csv").exists()


@pytest.mark.parametrize("option, message", [(["--workers", "0"], "--workers must be a whole number >= 1"),
                                             (["--workers", "-3"], "--workers must be a whole number >= 1"),
                                             (["--ray", "127.0.0.1:1"], "cannot reach a Ray head"),
                                             (["--ray", "no-port-here:x"], "HOST:PORT"),
                                             (["--cache", "somewhere"], "goes with --source sim")])
def test_bad_engine_options_are_one_line_exit_2_with_nothing_written(tmp_path: Path, capsys, option: list[str],
                                                                    message: str) -> None:
    if "--ray" in option:  # the other options are checked without Ray
        pytest.importorskip("ray")
    started = time.perf_counter()
    assert _sweep(tmp_path / "never", *option) == 2
    assert time.perf_counter() - started < 10  # not Ray's minute of retries
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]
    assert not (tmp_path / "never").exists()


def _square(n: int) -> dict:
    return {"n": n, "square": n * n}


def test_results_come_back_in_cell_order_whatever_order_they_finish() -> None:
    cells = [Cell(("c", n), n) for n in (5, 3, 9, 1)]
    assert run_cells(_square, cells, Engine("pool", 2)) == [_square(n) for n in (5, 3, 9, 1)]
    with pytest.raises(ValueError, match="share a key"):
        run_cells(_square, [Cell(("c",), 1), Cell(("c",), 2)], Engine())
    with pytest.raises(EngineError):
        Engine("pool", 0)


def test_progress_is_a_line_every_few_percent_when_not_a_terminal() -> None:
    stream = io.StringIO()
    progress = ProgressBar(100, "sweep", stream=stream)
    progress.skip(10)
    for _ in range(90):
        progress.update()
    lines = stream.getvalue().splitlines()
    assert lines[0] == "sweep: 10 of 100 cells already done (journal)"
    assert 15 <= len(lines) <= 22 and lines[-1].startswith("sweep: 100/100 cells (100 %)") and "ETA" in lines[-1]


def test_journal_lines_are_whole_json(tmp_path: Path) -> None:
    with Journal(tmp_path, "x", {"a": (1, 2)}) as journal:
        journal.append(("fit", 1), [{"v": float("nan")}])
    lines = (tmp_path / NAME).read_text().splitlines()
    assert json.loads(lines[0])["params"] == {"a": [1, 2]} and json.loads(lines[1])["cell"] == ["fit", 1]
    resumed = Journal(tmp_path, "x", {"a": [1, 2]}, resume=True)
    assert list(resumed.finished) == [("fit", 1)]


def test_a_line_cut_short_by_a_kill_is_dropped_and_its_cell_runs_again(tmp_path: Path, serial_bytes: bytes,
                                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    out = tmp_path / "torn"
    journal = _interrupted_journal(out, monkeypatch)
    (out / NAME).write_bytes(journal + b'{"cell": ["fit", "random", 0.1, 0, 0, "rmax')  # no newline: torn
    assert _sweep(out, "--resume", "--workers", "1") == 0
    assert (out / "results.csv").read_bytes() == serial_bytes


def test_a_sweep_killed_by_sigkill_resumes_to_the_bytes_of_an_uninterrupted_one(tmp_path: Path) -> None:
    import signal
    import subprocess
    import sys

    sweep = ["experiment", "classic", "--env", "mountaincar", "--seeds", "1", "--adversarial", "0,1,2,3",
             "--episodes", "2", "--learners", "rmaxent,maxent,bc", "--workers", "1"]
    assert main([*sweep, "--out", str(tmp_path / "whole")]) == 0
    out = tmp_path / "killed"
    command = [sys.executable, "-c", "import sys; from teabot.cli import main; sys.exit(main(sys.argv[1:]))"]
    process = subprocess.Popen([*command, *sweep, "--out", str(out)],
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and process.poll() is None:
        if (out / NAME).exists() and (out / NAME).read_bytes().count(b"\n") >= 3:  # header + 2 cells
            break
        time.sleep(0.02)
    process.send_signal(signal.SIGKILL)
    process.wait()
    assert process.returncode == -signal.SIGKILL, "the sweep ended before it could be killed"
    assert not (out / "results.csv").exists()
    finished = (out / NAME).read_bytes().count(b"\n") - 1
    assert 2 <= finished < 12
    assert main([*sweep, "--out", str(out), "--resume"]) == 0
    assert (out / "results.csv").read_bytes() == (tmp_path / "whole" / "results.csv").read_bytes()
