"""The ``teabot`` console script's entry point: the signal handlers first, everything else after.

:func:`teabot.cli.main` handles Ctrl-C and SIGTERM (exit 130 / 143, the report marked
interrupted), but a signal that lands while the command line's modules are still being imported
would come before it (a ``KeyboardInterrupt`` traceback, or death by SIGTERM). This module
imports nothing but the standard library's ``sys`` and teabot's leaf
:mod:`teabot.run.interrupts`; it sets SIGTERM to raise like Ctrl-C and only then imports the
CLI, inside the handlers. A signal that lands after the command has finished (while the
interpreter shuts down) is ignored: the work is done and its report written.

What no entry point can cover is the interpreter's own start, before this module's first line.
"""

from __future__ import annotations

import signal
import sys
from typing import Sequence

from teabot.run.interrupts import interrupt_within, interruption, sigterm_as_interrupt


def command_of(argv: Sequence[str]) -> str:
    """The subcommand ``argv`` names (its first word that is not an option), for the one-line message."""
    words = [word for word in argv if not word.startswith("-")]
    return f"teabot {words[0]}" if words and words[0].isidentifier() else "teabot"


def stopped(argv: Sequence[str], interrupt: KeyboardInterrupt) -> int:
    """One line naming the signal; 130 (SIGINT) or 143 (SIGTERM)."""
    name = interruption(interrupt)
    sys.stderr.write(f"{command_of(argv)}: interrupted ({name})\n")
    return 128 + (signal.SIGTERM if name == "SIGTERM" else signal.SIGINT)


def main(argv: Sequence[str] | None = None) -> int:
    """``teabot``: :func:`teabot.cli.main` with SIGINT and SIGTERM handled from the first import on."""
    args = list(sys.argv[1:] if argv is None else argv)
    try:
        try:
            with sigterm_as_interrupt() as signals:
                from teabot.cli import main as cli_main

                code = cli_main(args)
        except ImportError as exc:  # a signal inside a C extension's initialisation comes out as one
            interrupt = interrupt_within(exc) or signals.interrupt()
            if interrupt is None:
                from teabot.usage import EXIT_BUG

                sys.stderr.write(f"teabot: the installation is broken: {type(exc).__name__}: {exc}\n")
                return EXIT_BUG
            return stopped(args, interrupt)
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
