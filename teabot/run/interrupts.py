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
