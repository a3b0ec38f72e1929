"""How a command ends, and the bad input that ends it with 2: the exit codes, :class:`UsageError`
and the argument types every command line shares.

Below the CLI so that the studies' own command lines (:mod:`teabot.experiments`) use them
without importing the CLI; :mod:`teabot.cli` re-exports every name.
"""

from __future__ import annotations

import argparse
import signal
from contextlib import contextmanager
from pathlib import Path
from typing import Callable, Iterator, TypeVar

T = TypeVar("T")

EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_IO, EXIT_BUG = 0, 1, 2, 3, 4
EXIT_INTERRUPTED, EXIT_TERMINATED = 128 + signal.SIGINT, 128 + signal.SIGTERM  # the shell's convention
EXIT_CODES: dict[int, str] = {
    EXIT_OK: "done",
    EXIT_FAILED: "the physics said no: no tea, or an action failed",
    EXIT_USAGE: "bad input (one line on stderr, nothing written)",
    EXIT_IO: "an I/O failure: full disk, EIO, ... (one line naming the file)",
    EXIT_BUG: "a bug in teabot (one line; the traceback in the log file it names, or on stderr with --debug)",
    EXIT_INTERRUPTED: "interrupted by SIGINT (Ctrl-C); a run's report says so",
    EXIT_TERMINATED: "terminated by SIGTERM, handled like SIGINT",
}


class UsageError(Exception):
    """Bad input from the user: reported in one line, exit code 2."""


@contextmanager
def bad_input(*errors: type[Exception]) -> Iterator[None]:
    """Inside: a ``ValueError`` (or one of ``errors``) raised by a library about the user's
    input is a :class:`UsageError` with the same message. Wrap argument validation only."""
    try:
        yield
    except errors or (ValueError,) as exc:
        raise UsageError(str(exc)) from None


def seed_value(text: str) -> int:
    """A ``--seed``: a whole number >= 0 (numpy's seeds are)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 0, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {value}")
    return value


def output_path(text: str) -> Path:
    """An ``--out`` value: any path but the empty one (which would mean the current folder)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("must name a file or folder, got an empty path")
    return Path(text)


def comma_list(text: str, convert: Callable[[str], T], option: str) -> tuple[T, ...]:
    """``"a, b,c"`` as ``(convert("a"), convert("b"), convert("c"))``; a part ``convert`` refuses
    is a :class:`UsageError` naming ``option``."""
    try:
        return tuple(convert(part.strip()) for part in text.split(",") if part.strip())
    except ValueError:
        raise UsageError(f"{option} must be a comma-separated list, got {text!r}") from None
