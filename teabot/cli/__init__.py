"""The ``teabot`` command: a thin dispatcher over one module per subcommand.

Each module in :mod:`teabot.cli.commands` exposes ``register(subparsers)``, which adds its
parser and sets ``func(args) -> int``. Modules import their heavy dependencies
(MuJoCo, scipy, Rerun) inside ``func`` so that ``teabot --help`` stays instant.

Bad input is a :class:`UsageError`: one line on stderr and exit code 2, never a traceback.
A command turns the libraries' own ``ValueError`` into one only around the validation of
its arguments (:func:`bad_input`); anywhere else an exception is a bug, reported with its
traceback and exit code 1.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator, Sequence

# The modules that register the subcommands, in the order ``teabot --help`` lists them.
COMMAND_MODULES: tuple[str, ...] = (
    "teabot.cli.commands.render",
    "teabot.cli.commands.execute",
    "teabot.cli.commands.demos",
    "teabot.cli.commands.learn",
    "teabot.cli.commands.run",
    "teabot.cli.commands.experiment",
)

EXIT_OK, EXIT_FAILED, EXIT_USAGE = 0, 1, 2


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


def shown(text: str) -> str:
    """``text`` as it may be printed: itself when printable, else Python's escaped form (an id from a
    file could hold a newline or a terminal escape)."""
    return text if text.isprintable() else ascii(text)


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


class OneLineParser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose errors are a single line on stderr (exit 2)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        sys.exit(EXIT_USAGE)


def register_modules(sub: argparse._SubParsersAction, module_names: Sequence[str]) -> None:
    """Let each module in ``module_names`` add its parser to ``sub`` (``module.register(sub)``)."""
    for module_name in module_names:
        importlib.import_module(module_name).register(sub)


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
        prog="teabot",
        description="A simulated ABB YuMi learns to make tea from untrustworthy demonstrations (R-MaxEnt).",
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=OneLineParser)
    register_modules(sub, COMMAND_MODULES)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    import os

    os.environ.setdefault("MUJOCO_GL", "egl")  # headless by default: the recorder and render draw offscreen
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except UsageError as exc:
        sys.stderr.write(f"teabot {args.command}: error: {exc}\n")
        return EXIT_USAGE
    except KeyboardInterrupt:
        sys.stderr.write("teabot: interrupted\n")
        return 130


if __name__ == "__main__":
    sys.exit(main())
