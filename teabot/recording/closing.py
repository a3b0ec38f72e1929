"""Ending a Rerun recording without ever waiting on a full disk, and saying how it ended.

Rerun writes a ``.rrd`` file from a thread of its own. When the disk fills (ENOSPC) or
fails (EIO) that thread stops; ``RecordingStream.flush()`` then either raises
``RuntimeError("File-writer thread shut down prematurely")`` or, without a timeout, can
wait for ever (the audit of #17: 8 hangs in 10 tries on a nearly full disk). So the end of
a recording is bounded here: the flush waits at most :data:`FLUSH_TIMEOUT_S`, the
``disconnect`` (which closes the file) runs on a daemon thread joined for as long, and
whatever failed comes back as a one-line reason instead of an exception — the episode's
report is still wanted when its recording is not.
"""

from __future__ import annotations

import errno
import os
import shutil
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

# Seconds a flush may take. A whole episode's flush takes well under a second (the data was
# sent in batches while the episode ran); a stalled one is a broken disk. Closing the file
# after a failed flush gets ABANDON_WAIT_S (it would hang there too, in the audit's tries).
FLUSH_TIMEOUT_S = 5.0
ABANDON_WAIT_S = 1.0


class Closable(Protocol):
    """What :func:`finish_stream` needs of a ``rerun.RecordingStream``."""

    def flush(self, *, timeout_sec: float) -> None: ...

    def disconnect(self) -> None: ...


def finish_stream(stream: Closable, folder: Path, timeout_s: float = FLUSH_TIMEOUT_S) -> str | None:
    """Flush ``stream`` and close its file, each bounded by ``timeout_s``; ``None`` when every
    byte reached the file, else why not (one line). ``folder`` is where the file is: a full
    disk is said by name (Rerun's own message only says that its writer stopped)."""
    error: str | None = None
    try:
        stream.flush(timeout_sec=timeout_s)
    except (RuntimeError, OSError) as exc:  # Rerun reports a dead file writer and its timeout as RuntimeError
        error = str(exc) or type(exc).__name__
    closing_error: list[str] = []

    def disconnect() -> None:
        try:
            stream.disconnect()
        except (RuntimeError, OSError) as exc:
            closing_error.append(str(exc) or type(exc).__name__)

    closer = threading.Thread(target=disconnect, name="teabot-recording-close", daemon=True)
    closer.start()
    closer.join(timeout_s if error is None else min(timeout_s, ABANDON_WAIT_S))
    if closer.is_alive():
        error = error or f"closing the file did not finish within {timeout_s:g} s"
    elif closing_error:
        error = error or closing_error[0]
    if error is not None:
        abandon(stream)
        error += disk_note(folder)
    return error


# Streams whose file could not be finished, kept referenced so that no finaliser waits on them.
_ABANDONED: list[Closable] = []


def abandon(stream: Closable) -> None:
    """Let the process end although ``stream``'s file writer is stuck: Rerun's exit hook
    (``rerun_shutdown``, which flushes every stream without a bound) would wait on it for ever,
    as would the stream's own finaliser; the hook is removed and the stream kept alive."""
    import rerun

    rerun.unregister_shutdown()
    _ABANDONED.append(stream)


def disk_note(folder: Path) -> str:
    """`` (the disk is full)`` when ``folder``'s filesystem has no space left, else ``""``."""
    try:
        free = shutil.disk_usage(folder).free
    except OSError:
        return ""
    return f" ({os.strerror(errno.ENOSPC)}: {folder} has {free} bytes free)" if free < 64 * 1024 else ""


@dataclass(frozen=True)
class RecordingStatus:
    """How a recording ended, for a report: the file that holds it, whether it is whole, why not.

    ``complete`` is true only for an episode that ran to its end and whose every byte was
    written; otherwise ``path`` is the ``.partial`` file, readable as far as it got."""

    path: Path
    complete: bool
    error: str | None = None
    interrupted: str | None = None  # the signal that stopped the episode ("SIGINT", "SIGTERM")

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"path": str(self.path), "complete": self.complete, "error": self.error}
        if self.interrupted is not None:
            out["interrupted"] = self.interrupted
        return out
