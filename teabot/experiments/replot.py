"""Draw a tea study's figure again from its ``results.csv``, without fitting anything.

``scripts/replot.py STUDY RESULTS.csv OUT.png`` (``STUDY``: ``adversarial`` or ``detection``) draws what the sweep itself would have drawn from those rows
(:func:`teabot.experiments.study_engine.plot_grid`); the documentation's figures are made so,
from the results files named on their pages.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any, Sequence

from teabot.experiments.adversarial import AdversarialStudy
from teabot.experiments.detection import DetectionStudy
from teabot.experiments.study_engine import TeaStudy, plot_grid

STUDIES = ("adversarial", "detection")


def read_results(path: Path) -> list[dict[str, Any]]:
    """The rows of a ``results.csv`` with the values the sweep had: ints, floats (``nan`` too), strings."""
    with path.open() as handle:
        return [{key: _value(text) for key, text in row.items()} for row in csv.DictReader(handle)]


def _value(text: str) -> Any:
    for convert in (int, float):
        try:
            return convert(text)
        except ValueError:
            pass
    return text


def study_of(name: str, rows: Sequence[dict[str, Any]]) -> TeaStudy:
    """The study ``name`` whose figure the rows make (the shape of its studies read off the rows)."""
    if name == "adversarial":
        return AdversarialStudy(seeds=len({row["seed"] for row in rows}), kind=rows[0]["kind"])
    if name == "detection":
        return DetectionStudy(participants=rows[0]["participants"], trials=rows[0]["trials"])
    raise ValueError(f"unknown study {name!r}; known: {', '.join(STUDIES)}")


def replot(name: str, results: Path, out: Path) -> None:
    """The figure of study ``name`` from the rows in ``results``, written to ``out``."""
    rows = read_results(results)
    plot_grid(study_of(name, rows), rows, out)
