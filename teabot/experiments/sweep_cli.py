"""The options every study shares (``--workers``, ``--ray``, ``--resume``; ``--source``, ``--cache``) and
the run of its cells: engine, journal and progress in one place (:func:`run_sweep`).

A study module gives its cells and their function; :func:`run_sweep` checks the engine and the
journal (bad input: exit 2, nothing written), runs what the journal lacks, and hands back the
results in cell order. The study then writes its final files atomically and calls
:func:`finish`, which removes the journal.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

from teabot.experiments.cells import Cell, Engine, default_workers, run_cells
from teabot.experiments.journal import Journal
from teabot.experiments.progress import Progress


def workers_value(text: str) -> int:
    """A ``--workers``: a whole number >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 1, got {value}")
    return value


def add_engine_arguments(parser: argparse.ArgumentParser) -> None:
    """``--workers N``, ``--ray [ADDRESS]`` and ``--resume``."""
    parser.add_argument("--workers", type=workers_value, default=None,
                        help=f"local worker processes, one cell each at a time (default: every core, "
                             f"{default_workers()} here; 1: this process)")
    parser.add_argument("--ray", nargs="?", const=None, default=False, metavar="ADDRESS",
                        help="run the cells as Ray tasks (pip install -e '.[ray]'): on the cluster at ADDRESS "
                             "(HOST:PORT, ray://HOST:PORT or auto), or without one on a local instance of "
                             "--workers CPUs")
    parser.add_argument("--resume", action="store_true",
                        help="continue the sweep whose journal is in --out (same parameters): finished cells "
                             "are not run again")


def add_source_arguments(parser: argparse.ArgumentParser) -> None:
    """``--source symbolic|sim`` and ``--cache DIR`` (the robot's demonstrations and episodes)."""
    parser.add_argument("--source", choices=("symbolic", "sim"), default="symbolic",
                        help="symbolic: the transition model (default); sim: demonstrations performed by the "
                             "simulated YuMi and every plan executed closed-loop on it (results gain tea_made)")
    parser.add_argument("--cache", type=Path, default=None,
                        help="folder of the robot's cached demonstrations and episodes, shared between sweeps "
                             "(default OUT/sim-cache)")


def engine_of(args: argparse.Namespace) -> Engine:
    """The engine the options ask for (raises :class:`teabot.experiments.cells.EngineError`, a ``ValueError``)."""
    return Engine.choose(args.workers, args.ray)


def cache_of(args: argparse.Namespace) -> Path:
    from teabot.experiments.robot_loop import CACHE_FOLDER

    return args.cache if getattr(args, "cache", None) is not None else args.out / CACHE_FOLDER


def open_journal(args: argparse.Namespace, experiment: str, params: Mapping[str, Any]) -> Journal:
    """The sweep's journal in ``--out`` (raises a :class:`teabot.experiments.journal.JournalError`)."""
    return Journal(args.out, experiment, params, resume=args.resume)


def run_sweep(function: Callable[[Any], Any], cells: Sequence[Cell], engine: Engine, journal: Journal,
              desc: str) -> list[Any]:
    """Every cell's result in cell order; finished ones journaled as they finish, progress on stderr."""
    if journal.resumed:
        sys.stderr.write(f"{desc}: resuming, {sum(c.key in journal.finished for c in cells)} of {len(cells)} "
                         "cells already done\n")
    with journal, Progress(len(cells), desc) as progress:
        return run_cells(function, cells, engine, journal, progress)


def finish(journal: Journal) -> None:
    """After the final files are written: the journal is no longer needed."""
    journal.remove()


def without(rows: Sequence[Mapping[str, Any]], *names: str) -> list[dict[str, Any]]:
    """The rows less the columns ``names`` (what a CSV does not hold)."""
    return [{k: v for k, v in row.items() if k not in names} for row in rows]
