"""``teabot experiment {adversarial,detection,procedures,recordings,classic}``: the studies, one module each.

Each study's command module here exposes ``register(subparsers)`` like the top-level commands
do; the studies themselves are library functions in :mod:`teabot.experiments`.
"""

from __future__ import annotations

import argparse

from teabot.cli import register_modules

STUDY_MODULES: tuple[str, ...] = (
    "teabot.cli.commands.experiment_adversarial",
    "teabot.cli.commands.experiment_detection",
    "teabot.cli.commands.experiment_procedures",
    "teabot.cli.commands.experiment_recordings",
    "teabot.cli.commands.experiment_classic",
)


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("experiment", help="reproduce the paper's experiments")
    studies = parser.add_subparsers(dest="study", required=True, parser_class=type(parser))
    register_modules(studies, STUDY_MODULES)
