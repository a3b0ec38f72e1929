"""The ``teabot`` console script's entry point: the signal handlers first, everything else after.

:func:`teabot.cli.main` handles Ctrl-C and SIGTERM (exit 130 / 143, the report marked
interrupted), but a signal that lands while the command line's modules are still being imported
would come before it (a ``KeyboardInterrupt`` traceback, or death by SIGTERM). This module's
first statements set both signals, through the built-in ``_signal``, to end the process in one
line (nothing is done yet); then it imports the standard library's ``signal`` and teabot's leaf
:mod:`teabot.run.interrupts`, sets SIGTERM to raise like Ctrl-C and only then imports the CLI,
inside the handlers. A signal that lands after the command has finished (while the
interpreter shuts down) is ignored: the work is done and its report written.

What no entry point can cover is the interpreter's own start, before this module's first line.
"""

from __future__ import annotations

# The handlers come first, through the built-in _signal (importing the signal module and its
# enums takes milliseconds, a window a signal can land in); nothing is imported before them.
import _signal


def command_of(argv: "list[str]") -> str:
    """The subcommand ``argv`` names (its first word that is not an option), for the one-line message."""
    words = [word for word in argv if not word.startswith("-")]
    return f"teabot {words[0]}" if words and words[0].isidentifier() else "teabot"


def _stopped_early(signum: int, frame: object) -> None:
    """A signal while this module's own imports run, before :func:`main`'s handlers: nothing has been
    done or written yet, so the process ends at once, in the same one line and exit code."""
    import os
    import sys

    name = "SIGTERM" if signum == _signal.SIGTERM else "SIGINT"
    sys.stderr.write(f"{command_of(sys.argv[1:])}: interrupted ({name})\n")
    os._exit(128 + signum)


# SIGINT as the shell gave it: ignored in a background job, and then it stays ignored.
_SIGINT_AT_START = _signal.getsignal(_signal.SIGINT)
if _SIGINT_AT_START is _signal.default_int_handler:
    _signal.signal(_signal.SIGINT, _stopped_early)
_signal.signal(_signal.SIGTERM, _stopped_early)

import signal  # noqa: E402 - after the handlers above, as everything below
import sys  # noqa: E402
from typing import Sequence  # noqa: E402

from teabot.run.interrupts import interrupt_within, interruption, sigterm_as_interrupt  # noqa: E402


def stopped(argv: Sequence[str], interrupt: KeyboardInterrupt) -> int:
    """One line naming the signal; 130 (SIGINT) or 143 (SIGTERM)."""
    name = interruption(interrupt)
    sys.stderr.write(f"{command_of(argv)}: interrupted ({name})\n")
    return 128 + (signal.SIGTERM if name == "SIGTERM" else signal.SIGINT)


def main(argv: Sequence[str] | None = None) -> int:
    """``teabot``: :func:`teabot.cli.main` with SIGINT and SIGTERM handled from the first import on."""
    args = list(sys.argv[1:] if argv is None else argv)
    try:
        if _SIGINT_AT_START is signal.default_int_handler:  # Ctrl-C raises KeyboardInterrupt from here on
            signal.signal(signal.SIGINT, signal.default_int_handler)
        try:
            with sigterm_as_interrupt() as signals:
                from teabot.cli import main as cli_main

                code = cli_main(args)
        except Exception as exc:  # noqa: BLE001 - a signal inside an import can come out as another exception:
            # ImportError from a C extension's initialisation, RuntimeError from a class body's
            # __set_name__ (``import platform``'s ``uname_result``), the interrupt as its cause
            interrupt = interrupt_within(exc) or signals.interrupt()
            if interrupt is not None:
                return stopped(args, interrupt)
            if not isinstance(exc, ImportError):
                raise
            from teabot.usage import EXIT_BUG

            sys.stderr.write(f"teabot: the installation is broken: {type(exc).__name__}: {exc}\n")
            return EXIT_BUG
    except KeyboardInterrupt as interrupt:
        return stopped(args, interrupt)
    return code


def script() -> int:
    """The console script: :func:`main` on ``sys.argv``; once it has returned, SIGINT and SIGTERM are
    ignored (the command has finished and written what it writes; only the interpreter's shutdown is left)."""
    code = main()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    return code
