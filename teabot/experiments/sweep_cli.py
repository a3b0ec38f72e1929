"""The options every study shares (``--workers``, ``--ray``, ``--resume``; ``--source``, ``--cache``) and
the run of its cells: engine, journal and progress in one place (:func:`run_sweep`).

A study module gives its cells and their function; :func:`run_sweep` checks the engine and the
journal (bad input: exit 2, nothing written), runs what the journal lacks, and hands back the
results in cell order. The study then writes its final files atomically and calls
:func:`finish`, which removes the journal.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

from teabot.experiments.cells import Cell, Engine, default_workers, flatten, run_cells
from teabot.experiments.journal import Journal
from teabot.experiments.progress import Progress


def add_engine_arguments(parser: argparse.ArgumentParser) -> None:
    """``--workers N``, ``--ray [ADDRESS]`` and ``--resume``."""
    parser.add_argument("--workers", type=int, default=None,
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
    sys.stderr.write(f"{desc}: {len(cells)} cells on {engine.describe()}\n")
    with journal, Progress(len(cells), desc) as progress:
        return run_cells(function, cells, engine, journal, progress)


def finish(journal: Journal) -> None:
    """After the final files are written: the journal is no longer needed."""
    journal.remove()


def run_tea_sweep(args: argparse.Namespace, experiment: str, sweep: Any, make_cells: Callable[..., list[Cell]],
                  function: Callable[[Any], Any], design_of: Callable[..., dict[str, Any]],
                  columns: tuple[str, tuple[str, ...], tuple[str, ...]], plot: Callable[[Any, Path], None]
                  ) -> tuple[list[dict[str, Any]], list[Path]]:
    """A tea study end to end: engine, journal (bad input: exit 2, nothing written), with ``--source sim``
    the robot's demonstrations first (:func:`teabot.experiments.robot_loop.perform_demonstrations`), the
    study × learner cells, with the robot each plan's closed-loop episode (``tea_made``), then the final
    files at once: ``results.csv`` (``columns[0]``, or ``columns[1]`` with the robot), ``timings.csv``
    (``columns[2]``) and ``<experiment>.png``. ``design_of(*cell.args[1:-2])`` is a cell's study."""
    from teabot.usage import bad_input
    from teabot.run.output import check_writable_folder, csv_writer, write_results

    symbolic_columns, sim_columns, timing_columns = columns
    figure = f"{experiment}.png"
    sim = args.source == "sim"
    with bad_input():
        engine = engine_of(args)
        check_writable_folder(args.out, files=("results.csv", "timings.csv", figure))
        if args.cache is not None and not sim:
            raise ValueError("--cache holds the robot's demonstrations and episodes: it goes with --source sim")
        if sim:
            check_writable_folder(cache_of(args), "--cache")
        params = {**dataclasses.asdict(sweep), "source": args.source}
        if sim:
            from teabot.experiments.robot_loop import code_version

            params["code"] = code_version()  # a resumed sweep's demonstrations must be the same physics
        journal = open_journal(args, experiment, params)
    cache = cache_of(args) if sim else None
    if sim:
        from tasks import plan_study
        from teabot.experiments.robot_loop import perform_demonstrations

        designs = dict.fromkeys(tuple(design_of(sweep, *cell.args[1:-2]).items()) for cell in make_cells(sweep))
        performed = perform_demonstrations((plan_study(**dict(d)) for d in designs), cache, engine, experiment)
        sys.stderr.write(f"{experiment}: {performed} robot demonstrations performed, the rest from {cache}\n")
    rows = flatten(run_sweep(function, make_cells(sweep, cache), engine, journal, experiment))
    if sim:
        from teabot.experiments.robot_loop import closed_loop_outcomes

        outcomes = closed_loop_outcomes(((row["seed"], row["policy"]) for row in rows), cache, engine, experiment)
        for row in rows:
            row["tea_made"] = outcomes[(row["seed"], row["policy"])]["tea_made"]

    writers = {"results.csv": csv_writer(sim_columns if sim else symbolic_columns, only=True),  # no timings, tables
               "timings.csv": csv_writer(timing_columns, only=True), figure: plot}
    written = write_results(args.out, rows, writers)
    finish(journal)
    return rows, written
