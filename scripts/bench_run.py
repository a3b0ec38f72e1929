"""Benchmark of ``teabot run``: wall time by stage, with and without the Rerun recording.

The recording is the full one (issue #15: contacts and forces, grasp welds, TCP trails and
IK targets, servo tracking, π(a | s) at every decision, the learner's bars and table, the
task state's detail, the camera's pinhole and its faster frames while something falls). The
run's process samples the physics and describes what to log; the writer process
(``teabot.recording.writer``) imports rerun-sdk, makes the archetypes, draws the camera and
writes the file, on the other core.

Runs the whole main job in-process (generate, fit, plan, execute closed-loop, report)
``--repeats`` times with recording and as many without, interleaved so that a busy
machine slows both alike, after one untimed run of each (so that neither side's median
holds the process's first imports; every recording still starts a writer process of its
own, which imports rerun-sdk and starts the software renderer beside the physics), and prints

- the median seconds of each stage (``generate``, ``fit``, ``plan``, ``execute``,
  ``record``) and of the whole run, with and without recording;
- the ratio of the medians of the whole run (target: recording costs <= 25 % extra), and
  the recorder's own time (its callbacks, its start and its close, which waits for the
  writer to finish the file, timed inside the recording runs) over the rest of those runs —
  the same figure without the noise of comparing two sets of runs on a shared machine;
- the same ratio in CPU seconds of the run's process and of the writer process (every
  thread: Rerun's encoder and the software renderer's workers too), which a busy machine
  distorts far less than wall time;
- the median size of ``episode.rrd`` per simulated minute;
- what the runs in one process leave out, as a user running ``teabot run`` in a fresh
  process sees it: the median wall time of ``--repeats`` fresh processes with and without
  recording (interleaved; imports, the writer's start and the exit included), and the
  seconds an interpreter spends importing rerun-sdk, which the writer pays beside the
  physics.

Usage: ``MUJOCO_GL=egl .venv/bin/python scripts/bench_run.py [--repeats 3] [--seed 0]``.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

from teabot.cli import main as teabot  # noqa: E402  (MUJOCO_GL must be set before MuJoCo loads)

STAGES = ("generate", "fit", "plan", "execute", "record")


def cpu_seconds() -> float:
    """CPU seconds of this process and of its children that ended (the writer process, once closed)."""
    times = os.times()
    return times.user + times.system + times.children_user + times.children_system


def one_run(seed: int, record: bool, out: Path) -> dict[str, float]:
    """One ``teabot run`` in this process; its stage timings, total wall time and recording size."""
    argv = ["run", "--seed", str(seed), "--out", str(out)] + ([] if record else ["--no-record"])
    started, cpu_started = time.perf_counter(), cpu_seconds()
    with contextlib.redirect_stdout(io.StringIO()):
        code = teabot(argv)
    total, cpu = time.perf_counter() - started, cpu_seconds() - cpu_started
    report = json.loads((out / "report.json").read_text())
    if code != 0:
        sys.exit(f"teabot run --seed {seed} did not make tea (exit {code}): {report['stop_reason']}")
    simulated = sum(step["sim_time"] for step in report["executed"])
    result = {stage: report["timings"].get(stage, 0.0) for stage in STAGES}
    result.update(total=total, cpu=cpu, simulated=simulated)
    if record:
        result["mb_per_sim_minute"] = (out / "episode.rrd").stat().st_size / 1e6 / (simulated / 60.0)
    return result


def fresh_process_seconds(seed: int, record: bool, out: Path) -> float:
    """Wall seconds of one ``teabot run`` in a fresh interpreter, from start to exit."""
    argv = [sys.executable, "-m", "teabot", "run", "--seed", str(seed), "--out", str(out)]
    started = time.perf_counter()
    subprocess.run(argv + ([] if record else ["--no-record"]), stdout=subprocess.DEVNULL, check=True)
    return time.perf_counter() - started


def rerun_import_seconds(repeats: int) -> float:
    """Median wall seconds a fresh interpreter takes to ``import rerun``, numpy and MuJoCo already loaded."""
    code = "import time, numpy, mujoco; t = time.perf_counter(); import rerun; print(time.perf_counter() - t)"
    seconds = [
        float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout)
        for _ in range(repeats)
    ]
    return statistics.median(seconds)


def median(runs: list[dict[str, float]], key: str) -> float:
    return statistics.median(run[key] for run in runs)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="runs with and without recording each (default 3)")
    parser.add_argument("--seed", type=int, default=0, help="seed of every run (default 0)")
    args = parser.parse_args()

    runs: dict[bool, list[dict[str, float]]] = {True: [], False: []}
    with tempfile.TemporaryDirectory() as tmp:
        for record in (False, True):
            one_run(args.seed, record, Path(tmp) / f"warm-up-{record}")
        for repeat in range(args.repeats):
            for record in (False, True):
                runs[record].append(one_run(args.seed, record, Path(tmp) / f"r{repeat}-{record}"))
        fresh: dict[bool, list[float]] = {True: [], False: []}
        for repeat in range(args.repeats):
            for record in (False, True):
                fresh[record].append(fresh_process_seconds(args.seed, record, Path(tmp) / f"p{repeat}-{record}"))

    print(f"teabot run --seed {args.seed}: median of {args.repeats} runs each, wall seconds")
    print(f"{'':>16}" + "".join(f"{stage:>10}" for stage in (*STAGES, "total")))
    for record, label in ((False, "no recording"), (True, "recording")):
        cells = "".join(f"{median(runs[record], key):10.3f}" for key in (*STAGES, "total"))
        print(f"{label:>16}{cells}")
    ratio = median(runs[True], "total") / median(runs[False], "total")
    simulated = median(runs[True], "simulated")
    print(f"recording / no recording (total wall time): {ratio:.3f} ({(ratio - 1) * 100:+.1f} %)")
    own = median(runs[True], "record") / (median(runs[True], "total") - median(runs[True], "record"))
    print(f"recorder's own time / the rest of the same runs: {own:.3f} (target <= 0.25)")
    cpu_ratio = median(runs[True], "cpu") / median(runs[False], "cpu")
    print(
        f"CPU seconds (both processes, all threads): {median(runs[False], 'cpu'):.2f} without, "
        f"{median(runs[True], 'cpu'):.2f} with recording, ratio {cpu_ratio:.3f}"
    )
    print(f"simulated episode: {simulated:.1f} s; real-time factor {simulated / median(runs[False], 'total'):.1f}x (whole run)")
    print(f"episode.rrd: {median(runs[True], 'mb_per_sim_minute'):.2f} MB per simulated minute")
    without, with_recording = statistics.median(fresh[False]), statistics.median(fresh[True])
    imported = rerun_import_seconds(args.repeats)
    print(
        f"fresh processes (imports and exit included): {without:.3f} s without, {with_recording:.3f} s with "
        f"recording ({(with_recording / without - 1) * 100:+.1f} %; target <= +25 %); importing rerun-sdk takes "
        f"{imported:.3f} s, in the writer process"
    )


if __name__ == "__main__":
    main()
