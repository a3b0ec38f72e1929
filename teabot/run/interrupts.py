"""SIGTERM handled like Ctrl-C, and which of the two stopped a run.

A run or an execution interrupted by either signal still writes its report, marked with the
signal, and keeps its recording as ``.partial`` (``teabot run``:
:func:`teabot.run.pipeline.write_interrupted_report`; ``teabot execute`` does the same):
:class:`Terminated` is a ``KeyboardInterrupt``, so every ``with`` block that cleans up after
Ctrl-C (the recorder's, the atomic writers') cleans up after it too.
"""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager
from typing import Iterator


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C's ``KeyboardInterrupt`` so that the same clean-up runs."""


def interruption(exc: BaseException) -> str:
    """The signal an interrupt came from, by name: ``SIGTERM`` for :class:`Terminated`, else ``SIGINT``."""
    return "SIGTERM" if isinstance(exc, Terminated) else "SIGINT"


def interrupt_within(exc: BaseException) -> KeyboardInterrupt | None:
    """The interrupt an exception wraps, if any: a Ctrl-C that lands while a C extension
    initialises (``import mujoco``) comes out as ``ImportError: initialization failed`` with the
    ``KeyboardInterrupt`` as its cause or context. ``None`` when no interrupt is in the chain."""
    seen: set[int] = set()
    current: BaseException | None = exc
    while current is not None and id(current) not in seen:
        if isinstance(current, KeyboardInterrupt):
            return current
        seen.add(id(current))
        current = current.__cause__ or current.__context__
    return None


class Signals:
    """The signals that :func:`sigterm_as_interrupt`'s handlers turned into an interrupt, in order:
    a C extension that catches the interrupt of its own initialisation and raises an ``ImportError``
    without chaining it (NumPy's ``PyCapsule_Import could not import module "datetime"``) was
    still stopped by a signal. A plain class: the launcher imports this module before its handlers
    exist, and ``dataclasses`` (with ``inspect``) would lengthen that window."""

    def __init__(self) -> None:
        self.received: list[str] = []

    def interrupt(self) -> KeyboardInterrupt | None:
        """The interrupt of the last signal received (``None``: none was)."""
        if not self.received:
            return None
        return Terminated() if self.received[-1] == "SIGTERM" else KeyboardInterrupt()


@contextmanager
def sigterm_as_interrupt() -> Iterator[Signals]:
    """Inside: SIGTERM raises :class:`Terminated`, SIGINT (unless ignored) ``KeyboardInterrupt``, each
    noted in the :class:`Signals` yielded (in the main thread; elsewhere a handler cannot be set)."""
    signals = Signals()
    if threading.current_thread() is not threading.main_thread():
        yield signals
        return

    def terminated(signum: int, frame: object) -> None:
        signals.received.append("SIGTERM")
        raise Terminated()

    def interrupted(signum: int, frame: object) -> None:
        signals.received.append("SIGINT")
        raise KeyboardInterrupt()

    previous = signal.signal(signal.SIGTERM, terminated)
    previous_int = signal.getsignal(signal.SIGINT)
    if previous_int is signal.default_int_handler:  # an ignored SIGINT (a background job) stays ignored
        signal.signal(signal.SIGINT, interrupted)
    try:
        yield signals
    finally:
        signal.signal(signal.SIGTERM, previous if previous is not None else signal.SIG_DFL)
        if previous_int is signal.default_int_handler:
            signal.signal(signal.SIGINT, previous_int)
