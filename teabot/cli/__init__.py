"""The ``teabot`` command: a thin dispatcher over one module per subcommand.

Each module in :mod:`teabot.cli.commands` exposes ``register(subparsers)``, which adds its
parser and sets ``func(args) -> int``. Modules import their heavy dependencies
(MuJoCo, scipy, Rerun) inside ``func`` so that ``teabot --help`` stays instant.

Exit codes (:data:`EXIT_CODES`; ``teabot --help`` lists them):

- 0: done; 1: the physics said no (no tea, an action failed) — and nothing else;
- 2: bad input, a :class:`UsageError`: one line on stderr, never a traceback. A command
  turns the libraries' own ``ValueError`` into one only around the validation of its
  arguments (:func:`bad_input`);
- 3: an I/O failure (``OSError``: a full disk, EIO, a permission refused after the
  checks, a recording whose file could not be finished): one line naming the file;
- 4: a bug (any other exception): one line, and the traceback written to a log file whose
  path the line names (with ``--debug``, printed instead);
- 130 / 143: interrupted by SIGINT (Ctrl-C) / SIGTERM, which is handled like SIGINT: a run
  or an execution writes its report, marked interrupted, and keeps the partial recording.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import tempfile
import time
import traceback
from pathlib import Path
from typing import Any, Sequence

from teabot.run.interrupts import interrupt_within, interruption, sigterm_as_interrupt
from teabot.usage import (  # re-exported: the commands' exit codes and bad input live below the CLI
    EXIT_BUG, EXIT_CODES, EXIT_FAILED, EXIT_INTERRUPTED, EXIT_IO, EXIT_OK, EXIT_TERMINATED, EXIT_USAGE,
    UsageError, bad_input, comma_list, output_path, seed_value,
)
from teabot.versions import untested_mujoco, version_line

# The modules that register the subcommands, in the order ``teabot --help`` lists them.
COMMAND_MODULES: tuple[str, ...] = (
    "teabot.cli.commands.render",
    "teabot.cli.commands.execute",
    "teabot.cli.commands.demos",
    "teabot.cli.commands.learn",
    "teabot.cli.commands.detect",
    "teabot.cli.commands.run",
    "teabot.cli.commands.experiment",
)


def shown(text: str) -> str:
    """``text`` as it may be printed: itself when printable, else Python's escaped form (an id from a
    file could hold a newline or a terminal escape)."""
    return text if text.isprintable() else ascii(text)


class OneLineParser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose errors are a single line on stderr (exit 2)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        sys.exit(EXIT_USAGE)


def register_modules(sub: argparse._SubParsersAction, module_names: Sequence[str]) -> None:
    """Let each module in ``module_names`` add its parser to ``sub`` (``module.register(sub)``)."""
    for module_name in module_names:
        importlib.import_module(module_name).register(sub)


DEBUG_HELP = "print the traceback of an internal or I/O error on stderr (default: a log file for a bug)"


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
        prog="teabot",
        description="A simulated ABB YuMi learns to make tea from untrustworthy demonstrations (R-MaxEnt).",
        epilog="exit codes: " + "; ".join(f"{code} {meaning}" for code, meaning in EXIT_CODES.items()),
    )
    parser.add_argument("--debug", action="store_true", help=DEBUG_HELP)
    parser.add_argument("--version", action="version", version=version_line(),
                        help="print the versions of teabot, MuJoCo, mink, rerun-sdk, ... and the MuJoCo range tested")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=OneLineParser)
    register_modules(sub, COMMAND_MODULES)
    for command in sub.choices.values():  # ``teabot run --debug`` as well as ``teabot --debug run``
        command.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help=DEBUG_HELP)
    return parser


def io_failure(exc: OSError) -> str:
    """An ``OSError`` in one line: what failed on which file (``ENOSPC`` and the like by name)."""
    import errno

    code = f" [{errno.errorcode[exc.errno]}]" if exc.errno in errno.errorcode else ""
    what = exc.strerror or str(exc) or type(exc).__name__
    return f"{exc.filename}: {what}{code}" if exc.filename is not None else f"{what}{code}"


def bug_log(command: str) -> Path | None:
    """Write the current exception's traceback to a fresh log file; its path (``None`` if even that failed)."""
    name = f"teabot-{command}-{time.strftime('%Y%m%d-%H%M%S')}-{os.getpid()}.log"
    path = Path(os.environ.get("TEABOT_LOG_DIR") or tempfile.gettempdir()) / name
    try:
        path.write_text(traceback.format_exc())
    except OSError:
        return None
    return path


def recording_failed(command: str, status: Any, report: Path | None) -> int:
    """Say in one line that a recording (a :class:`teabot.recording.closing.RecordingStatus`) could not be
    written whole, where what there is of it lies and where the report is; :data:`EXIT_IO`."""
    where = f"; the report says so: {report}" if report is not None else ""
    sys.stderr.write(
        f"teabot {command}: I/O error: the recording could not be written whole ({status.error}); "
        f"what there is of it: {status.path}{where}\n"
    )
    return EXIT_IO


def interrupted(prefix: str, interrupt: KeyboardInterrupt) -> int:
    """Say in one line which signal stopped the command; its exit code (130 SIGINT, 143 SIGTERM)."""
    signal_name = interruption(interrupt)
    sys.stderr.write(f"{prefix}: interrupted ({signal_name})\n")
    return EXIT_TERMINATED if signal_name == "SIGTERM" else EXIT_INTERRUPTED


def main(argv: Sequence[str] | None = None) -> int:
    os.environ.setdefault("MUJOCO_GL", "egl")  # headless by default: the recorder and render draw offscreen
    parser = build_parser()
    args = parser.parse_args(argv)
    prefix = f"teabot {args.command}"
    untested = untested_mujoco()
    if untested is not None:
        sys.stderr.write(f"{prefix}: warning: {untested}\n")
    os.environ.setdefault("RUST_LOG", "off")  # Rerun's own log lines: a failed recording is reported in one line
    try:
        with sigterm_as_interrupt():
            return int(args.func(args))
    except UsageError as exc:
        sys.stderr.write(f"{prefix}: error: {exc}\n")
        return EXIT_USAGE
    except KeyboardInterrupt as exc:
        return interrupted(prefix, exc)
    except OSError as exc:
        if args.debug:
            traceback.print_exc()
        sys.stderr.write(f"{prefix}: I/O error: {io_failure(exc)}\n")
        return EXIT_IO
    except Exception as exc:  # noqa: BLE001 - anything else is a bug: one line, the traceback kept
        wrapped = interrupt_within(exc)
        if wrapped is not None:  # a signal that landed inside an import is an interrupt, not a bug
            return interrupted(prefix, wrapped)
        if args.debug:
            traceback.print_exc()
            where = "traceback above"
        else:
            log = bug_log(args.command)
            where = f"traceback in {log}" if log is not None else "rerun with --debug for the traceback"
        sys.stderr.write(f"{prefix}: internal error (a bug): {type(exc).__name__}: {shown(str(exc))[:300]}; {where}\n")
        return EXIT_BUG


if __name__ == "__main__":
    sys.exit(main())
