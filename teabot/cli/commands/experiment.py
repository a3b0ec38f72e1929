"""``teabot experiment {adversarial,detection,procedures,classic}``: the studies, one module each.

Each study module in :mod:`teabot.experiments` exposes ``register(subparsers)`` like the
top-level commands do.
"""

from __future__ import annotations

import argparse

from teabot.cli import register_modules

STUDY_MODULES: tuple[str, ...] = (
    "teabot.experiments.adversarial",
    "teabot.experiments.detection",
    "teabot.cli.commands.experiment_procedures",
    "teabot.experiments.classic.command",
)


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("experiment", help="reproduce the paper's experiments")
    studies = parser.add_subparsers(dest="study", required=True, parser_class=type(parser))
    register_modules(studies, STUDY_MODULES)
