"""The classic study as a library function: its cells journaled on an engine, then its files.

:func:`run_classic` is what ``teabot experiment classic`` (:mod:`teabot.cli.commands.experiment_classic`)
runs: the cells of :func:`teabot.experiments.classic.study.cells` on the engine of ``options``
(journaled in ``options.out``, ``resume``), then ``results.csv``, ``timings.csv``, ``returns.png``
(Fig. 3(a-b)) and ``fit_times.png`` (Fig. 3(c)) at once. ``options.source`` and ``cache`` do not
apply (there is no robot in these tasks).
"""

from __future__ import annotations

import dataclasses

from teabot.experiments.classic.study import ClassicStudy
from teabot.experiments.study_engine import StudyResults, SweepOptions, run_journaled

FILES = ("results.csv", "timings.csv", "returns.png", "fit_times.png")


def run_classic(study: ClassicStudy, options: SweepOptions) -> StudyResults:
    """``study`` on the engine of ``options``: bad input (engine, folder, journal) is a
    :class:`teabot.usage.UsageError` before any work; the journal goes once the files are written."""
    from teabot.experiments.cells import flatten
    from teabot.experiments.classic.plots import plot_fit_times, plot_returns
    from teabot.experiments.classic.study import COLUMNS, TIMING_COLUMNS, cells, fit_cell
    from teabot.run.output import check_writable_folder, csv_writer, write_results
    from teabot.usage import bad_input

    with bad_input():
        engine = options.engine()
        check_writable_folder(options.out, files=FILES)
        journal = options.journal("classic", dataclasses.asdict(study))
    rows = flatten(run_journaled(fit_cell, cells(study), engine, journal, f"classic {study.env}"))
    writers = {"results.csv": csv_writer(COLUMNS, only=True), "timings.csv": csv_writer(TIMING_COLUMNS, only=True),
               "returns.png": plot_returns, "fit_times.png": plot_fit_times}
    written = write_results(options.out, rows, writers)
    journal.remove()
    return StudyResults(rows, written)
