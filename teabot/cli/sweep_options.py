"""The options every study command shares: ``--workers``, ``--ray``, ``--resume``; ``--source``,
``--cache``; ``--learners``; :func:`sweep_options`, which turns them into the library's
:class:`teabot.experiments.study_engine.SweepOptions`; and :func:`run_and_report`, what a study
command does once its study is built."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any, Callable, Sequence

from teabot.experiments.cells import default_workers
from teabot.experiments.study_engine import StudyResults, SweepOptions
from teabot.learner_names import CONTESTANTS
from teabot.usage import EXIT_OK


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


def add_learners_argument(parser: argparse.ArgumentParser, default: Sequence[str]) -> None:
    """A study's ``--learners``: comma-separated contestants or plug-ins."""
    parser.add_argument("--learners", default=",".join(default),
                        help=f"comma-separated learners: {', '.join(CONTESTANTS)} or module:callable plug-ins "
                             f"(docs/learners.md; default {','.join(default)})")


def add_tea_study_arguments(parser: argparse.ArgumentParser, learners: Sequence[str]) -> None:
    """What every tea study takes after its own options: ``--learners``, the source and the engine options."""
    add_learners_argument(parser, learners)
    add_source_arguments(parser)
    add_engine_arguments(parser)


def sweep_options(args: argparse.Namespace) -> SweepOptions:
    """The library's options from the parsed ``--out``, engine and (where the command has them) source options."""
    return SweepOptions(out=args.out, source=getattr(args, "source", "symbolic"), cache=getattr(args, "cache", None),
                        workers=args.workers, ray=args.ray, resume=args.resume)


def run_and_report(run: Callable[[Any, SweepOptions], StudyResults], study: Any, args: argparse.Namespace,
                   summary: Callable[[list[dict[str, Any]]], str]) -> int:
    """``run(study, options)``, then its table and the files it wrote on stdout; :data:`EXIT_OK`."""
    results = run(study, sweep_options(args))
    print(summary(results.rows))
    print(f"wrote {', '.join(map(str, results.written))}")
    return EXIT_OK
