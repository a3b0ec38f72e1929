"""SIGTERM handled like Ctrl-C, which of the two stopped a run, and the report of a stopped run.

A run or an execution interrupted by either signal still writes its report, marked with the
signal, and keeps its recording as ``.partial`` (:func:`write_interrupted_report` for
``teabot run``; ``teabot execute`` does the same): :class:`Terminated` is a
``KeyboardInterrupt``, so every ``with`` block that cleans up after Ctrl-C (the recorder's,
the atomic writers') cleans up after it too.
"""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, Callable, Iterator


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C's ``KeyboardInterrupt`` so that the same clean-up runs."""


def interruption(exc: BaseException) -> str:
    """The signal an interrupt came from, by name: ``SIGTERM`` for :class:`Terminated`, else ``SIGINT``."""
    return "SIGTERM" if isinstance(exc, Terminated) else "SIGINT"


def _raise_terminated(signum: int, frame: object) -> None:
    raise Terminated()


@contextmanager
def sigterm_as_interrupt() -> Iterator[None]:
    """Inside: SIGTERM raises :class:`Terminated` (in the main thread; elsewhere a handler cannot be set)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous if previous is not None else signal.SIG_DFL)


@dataclass
class Progress:
    """What a run has done so far: what a report says when the run is interrupted."""

    demos: list[Any] | None = None
    learned: Any = None  # teabot.run.pipeline.Learned
    steps: list[Any] = field(default_factory=list)  # the executed steps (ExecutedStep)
    recorder: Any = None
    cleared: bool = False  # the out folder has been cleared of an earlier run's files
    reserve: Any = None  # teabot.run.output.SpaceReserve: room kept for the report

    def release(self) -> None:
        """Give back the room kept for the report (just before it is written)."""
        if self.reserve is not None:
            self.reserve.release()


def write_interrupted_report(
    config: Any, progress: Progress, clock: Any, signal_name: str, say: Callable[[str], None]
) -> None:
    """``report.json`` of a run stopped by ``signal_name``: ``success`` false, ``interrupted`` the signal,
    whatever was done (the demonstrations' labels, the weights, the executed steps) and the partial
    recording. The recorder has already closed (its ``with`` block ended) with the file kept as ``.partial``."""
    if config.out is None:
        return
    from teabot.run.closed_loop import ClosedLoopEpisode
    from teabot.run.output import clear_previous_run, write_report
    from teabot.run.pipeline import build_report

    if progress.recorder is not None and not progress.recorder.closed:  # stopped before its ``with`` began
        progress.recorder.close(complete=False)
    progress.release()
    if not progress.cleared:  # stopped before the episode began: no earlier run's files beside this report
        config.out.mkdir(parents=True, exist_ok=True)
        clear_previous_run(config.out)
    stop_reason = f"interrupted by {signal_name}"
    steps = progress.steps
    final = tuple(steps[-1].outcome.state_after) if steps else ()
    episode = ClosedLoopEpisode(steps=list(steps), final_state=final, success=False, stop_reason=stop_reason)
    if progress.demos is not None and progress.learned is not None:
        report = build_report(config, progress.demos, progress.learned, episode, progress.recorder, clock, signal_name)
    else:
        report = {"success": False, "stop_reason": stop_reason, "executed": [], "seed": config.seed,
                  "learner": config.learner, "recording": None,
                  "timings": {name: round(value, 4) for name, value in clock.seconds.items()}}
    partial = config.out / "episode.rrd.partial"
    if report.get("recording") is None and progress.cleared and partial.exists():  # stopped while the recorder opened
        from teabot.recording.closing import RecordingStatus

        report["recording"] = RecordingStatus(partial, complete=False, interrupted=signal_name).to_dict()
    report["interrupted"] = signal_name
    write_report(config.out, report)
    say(f"INTERRUPTED ({signal_name}) after {len(steps)} actions; report: {config.out / 'report.json'}")
