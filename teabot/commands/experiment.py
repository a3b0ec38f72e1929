"""``teabot experiment {adversarial,classic}``: the paper's studies, one module each.

Each study module in :mod:`teabot.experiments` exposes ``register(subparsers)`` like the
top-level commands do.
"""

from __future__ import annotations

import argparse
import importlib

STUDY_MODULES: tuple[str, ...] = (
    "teabot.experiments.adversarial",
    "teabot.experiments.classic",
)


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("experiment", help="reproduce the paper's experiments")
    studies = parser.add_subparsers(dest="study", required=True, parser_class=type(parser))
    for module_name in STUDY_MODULES:
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name == module_name:
                continue
            raise
        module.register(studies)
