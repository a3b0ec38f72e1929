"""The one engine of the tea studies (``adversarial``, ``detection``): cells, fit, run, figure.

A study is a frozen dataclass subclassing :class:`TeaStudy`: its fields are the sweep's
parameters (the journal's header), and it says what varies (:meth:`TeaStudy.conditions`, one
tuple per study of demonstrations), how one study is generated (:meth:`TeaStudy.design`, the
arguments of :func:`tasks.generate_study`) and what a fitted learner scores on it
(:meth:`TeaStudy.score`). The engine does the rest the same way for every study:

* :func:`cells` — one :class:`teabot.experiments.cells.Cell` per condition × learner, keyed
  ``("fit", *condition, learner)``, in the order of ``results.csv``;
* :func:`fit_cell` — one cell: the study's demonstrations (symbolic, or the robot's from the
  cache), a fresh contestant fitted on them (M = D − k given unless ``-auto``), its row;
* :func:`run_tea_study` — the library function: engine, journal (``resume``), with
  ``source="sim"`` the robot's demonstrations first and each plan's closed-loop episode after
  (``tea_made``), then ``results.csv``, ``timings.csv`` and ``<name>.png`` at once;
* :func:`run_journaled` — cells on an engine, journaled as they finish, progress on stderr
  (the classic study uses it too);
* :func:`plot_grid` — the figure: a grid of metric (rows) × condition (columns) against k,
  the mean over seeds ± 1 sd shaded, one style per learner, one legend
  (:mod:`teabot.experiments.replot` draws it again from a ``results.csv``).

Bad input (parameters, engine, journal, folders) raises :class:`teabot.usage.UsageError`
before any work, as the command reports it (exit 2).
"""

from __future__ import annotations

import dataclasses
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, ClassVar, Iterator, Sequence

from teabot.experiments.cells import Cell, Engine, flatten, run_cells
from teabot.experiments.journal import Journal
from teabot.experiments.progress import ProgressBar

# The sources of demonstrations: the symbolic transition model, or the simulated robot.
SOURCES = ("symbolic", "sim")


@dataclass(frozen=True)
class SweepOptions:
    """Where and how a study runs: ``out`` (its files and journal), ``source`` (``symbolic`` or
    ``sim``), ``cache`` (the robot's demonstrations and episodes; default ``out/sim-cache``),
    ``workers`` (``None``: every core; 1: this process), ``ray`` (``False``: no Ray; ``None``: a
    local instance; an address), ``resume`` (continue the journal in ``out``)."""

    out: Path
    source: str = "symbolic"
    cache: Path | None = None
    workers: int | None = None
    ray: str | None | bool = False
    resume: bool = False

    @property
    def sim(self) -> bool:
        return self.source == "sim"

    def engine(self) -> Engine:
        """The engine these options ask for (raises :class:`teabot.experiments.cells.EngineError`)."""
        return Engine.choose(self.workers, self.ray)

    def cache_folder(self) -> Path:
        from teabot.experiments.robot_loop import CACHE_FOLDER

        return self.cache if self.cache is not None else self.out / CACHE_FOLDER

    def journal(self, experiment: str, params: dict[str, Any]) -> Journal:
        """The sweep's journal in ``out`` (raises a :class:`teabot.experiments.journal.JournalError`)."""
        return Journal(self.out, experiment, params, resume=self.resume)


@dataclass(frozen=True)
class StudyResults:
    """What a study gives back: its rows (those of ``results.csv``, with ``fit_seconds``) and the files written."""

    rows: list[dict[str, Any]]
    written: list[Path]


@dataclass(frozen=True)
class StudyLayout:
    """What a study's files and figure look like: ``name`` (the journal's experiment, the figure's
    file name), ``columns`` (``results.csv``; with the robot ``sim_columns``), ``timing_columns``
    (``timings.csv``), ``k_column`` (the figure's x-axis), ``condition_columns`` (the figure's columns:
    one per distinct value), ``metrics`` (the figure's rows: (column, label)), ``scale`` (100: per cent)."""

    name: str
    columns: tuple[str, ...]
    sim_columns: tuple[str, ...]
    timing_columns: tuple[str, ...]
    k_column: str
    condition_columns: tuple[str, ...]
    metrics: tuple[tuple[str, str], ...]
    scale: float = 1.0


class TeaStudy:
    """What a tea study says of itself; the engine's functions do the rest (see the module docstring).
    Its fields are the sweep's parameters; ``layout`` (a class attribute) its files and figure."""

    layout: ClassVar[StudyLayout]
    learners: tuple[str, ...]

    @property
    def n_demos(self) -> int:
        raise NotImplementedError

    def conditions(self) -> list[tuple[Any, ...]]:
        """One tuple per study of demonstrations, in the order of ``results.csv``."""
        raise NotImplementedError

    def design(self, *condition: Any) -> dict[str, Any]:
        """The arguments of :func:`tasks.plan_study` / :func:`tasks.generate_study` for one condition."""
        raise NotImplementedError

    def score(self, condition: tuple[Any, ...], learner_name: str, learner: Any,
              demos: Sequence[Any]) -> dict[str, Any]:
        """The row of one fitted learner on the study of ``condition`` (with ``fit_seconds``)."""
        raise NotImplementedError

    def title(self, rows: Sequence[dict[str, Any]]) -> str:
        """The figure's title."""
        raise NotImplementedError

    def summary(self, rows: Sequence[dict[str, Any]]) -> str:
        """The table the command prints."""
        raise NotImplementedError


def flag_scores(weights: Sequence[float], labels: Sequence[str | None]) -> dict[str, float]:
    """Precision, recall, F1, exactness and ROC AUC of the flags (weight below
    :data:`teabot.run.learning.TRUST_THRESHOLD`) against the labels (positive: ``"adversarial"``).
    Precision is NaN when nothing is flagged; recall and F1 when nothing is wrong; AUC (of
    1 − weight) when only one class is present."""
    import numpy as np

    from teabot.run.learning import TRUST_THRESHOLD

    wrong = np.array([label == "adversarial" for label in labels])
    flagged = np.asarray(weights) < TRUST_THRESHOLD
    hits = int(np.sum(flagged & wrong))
    precision = hits / flagged.sum() if flagged.any() else math.nan
    recall = hits / wrong.sum() if wrong.any() else math.nan
    if not wrong.any():
        f1 = math.nan
    elif hits == 0:
        f1 = 0.0
    else:
        f1 = 2 * precision * recall / (precision + recall)
    auc = math.nan
    if 0 < wrong.sum() < len(wrong):
        from sklearn.metrics import roc_auc_score

        auc = float(roc_auc_score(wrong, 1.0 - np.asarray(weights, dtype=float)))
    return {"precision": precision, "recall": recall, "f1": f1, "exact": int(np.array_equal(flagged, wrong)),
            "auc": auc}


def cells(study: TeaStudy, cache: Path | None = None) -> list[Cell]:
    """One cell per condition × learner, in that order (the order of ``results.csv``); ``cache``:
    the robot's demonstrations (``source="sim"``), else symbolic ones."""
    where = None if cache is None else str(cache)
    return [Cell(("fit", *condition, name), (study, *condition, name, where))
            for condition in study.conditions() for name in study.learners]


def fit_cell(args: tuple) -> list[dict[str, Any]]:
    """A cell: fit one learner on one study and score it (with the robot: also its policy table)."""
    from teabot.experiments.contestants import contestant
    from teabot.experiments.robot_loop import policy_cell, study_demonstrations
    from teabot.run.learning import fit_learner

    study, *condition, name, cache = args
    design = study.design(*condition)
    demos = study_demonstrations(design, cache)
    learner = fit_learner(contestant(name, study.n_demos)(design["adversarial"], design["seed"]), demos)
    return policy_cell(study.score(tuple(condition), name, learner, demos), learner, cache)


def iter_rows(study: TeaStudy) -> Iterator[dict[str, Any]]:
    """Every row of ``study``, in order: symbolic demonstrations, in this process, no journal."""
    for cell in cells(study):
        yield from fit_cell(cell.args)


def run_tea_study(study: TeaStudy, options: SweepOptions) -> StudyResults:
    """``study`` end to end (see the module docstring): checks first (bad input: a
    :class:`teabot.usage.UsageError`, nothing written), then the cells the journal lacks, then
    the final files at once; the journal is removed once they are written."""
    from teabot.run.output import check_writable_folder, csv_writer, write_results
    from teabot.usage import bad_input

    layout = study.layout
    figure = f"{layout.name}.png"
    sim = options.sim
    with bad_input():
        if options.source not in SOURCES:
            raise ValueError(f"unknown source {options.source!r}; known: {', '.join(SOURCES)}")
        engine = options.engine()
        check_writable_folder(options.out, files=("results.csv", "timings.csv", figure))
        if options.cache is not None and not sim:
            raise ValueError("--cache holds the robot's demonstrations and episodes: it goes with --source sim")
        if sim:
            check_writable_folder(options.cache_folder(), "--cache")
        params = {**dataclasses.asdict(study), "source": options.source}  # type: ignore[call-overload]
        if sim:
            from teabot.experiments.robot_loop import code_version

            params["code"] = code_version()  # a resumed sweep's demonstrations must be the same physics
        journal = options.journal(layout.name, params)
    cache = options.cache_folder() if sim else None
    if sim:
        from tasks import plan_study
        from teabot.experiments.robot_loop import perform_demonstrations

        designs = dict.fromkeys(tuple(study.design(*condition).items()) for condition in study.conditions())
        performed = perform_demonstrations((plan_study(**dict(d)) for d in designs), cache, engine, layout.name)
        sys.stderr.write(f"{layout.name}: {performed} robot demonstrations performed, the rest from {cache}\n")
    rows = flatten(run_journaled(fit_cell, cells(study, cache), engine, journal, layout.name))
    if sim:
        from teabot.experiments.robot_loop import closed_loop_outcomes

        outcomes = closed_loop_outcomes(((row["seed"], row["policy"]) for row in rows), cache, engine, layout.name)
        for row in rows:
            row["tea_made"] = outcomes[(row["seed"], row["policy"])]["tea_made"]

    writers = {"results.csv": csv_writer(layout.sim_columns if sim else layout.columns, only=True),  # no timings
               "timings.csv": csv_writer(layout.timing_columns, only=True),
               figure: lambda rows_, path: plot_grid(study, rows_, path)}
    written = write_results(options.out, rows, writers)
    journal.remove()
    return StudyResults(rows, written)


def run_journaled(function: Callable[[Any], Any], cells: Sequence[Cell], engine: Engine, journal: Journal,
                  desc: str) -> list[Any]:
    """Every cell's result in cell order (:func:`teabot.experiments.cells.run_cells`): those the journal
    holds are not run again, the others journaled as they finish, progress on stderr."""
    sys.stderr.write(f"{desc}: {len(cells)} cells on {engine.describe()}\n")
    with journal, ProgressBar(len(cells), desc) as progress:
        return run_cells(function, cells, engine, journal, progress)


def plot_grid(study: TeaStudy, rows: Sequence[dict[str, Any]], path: Path) -> None:
    """The study's figure: one row of panels per metric (``tea_made`` too when the robot was in the
    loop), one column per condition (each distinct value of ``layout.condition_columns``), each
    panel the metric against k for every learner — the mean over seeds, ± 1 sd shaded, one style
    per learner; one legend below the grid, the dotted line at k = D/2."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from teabot.experiments.styles import plot_mean_band, wrapped

    layout = study.layout
    k, scale = layout.k_column, layout.scale
    conditions = list(dict.fromkeys(tuple(row[c] for c in layout.condition_columns) for row in rows))
    learners = list(dict.fromkeys(row["learner"] for row in rows))
    metrics = layout.metrics + ((("tea_made", "robot made tea"),) if "tea_made" in rows[0] else ())
    n_demos = study.n_demos
    width = 2.3 * len(conditions) + 0.7
    fig, axes = plt.subplots(len(metrics), len(conditions), figsize=(width, 1.9 * len(metrics) + 1.6),
                             sharex=True, sharey=True, squeeze=False, layout="constrained")
    for j, condition in enumerate(conditions):
        in_condition = [row for row in rows if tuple(row[c] for c in layout.condition_columns) == condition]
        for i, (metric, label) in enumerate(metrics):
            ax = axes[i][j]
            for n, learner in enumerate(learners):
                chosen = [row for row in in_condition if row["learner"] == learner]
                ks = sorted({row[k] for row in chosen})
                plot_mean_band(ax, ks, [[row[metric] for row in chosen if row[k] == x] for x in ks], n, learner,
                               scale=scale, dodge=n_demos / 300)
            ax.axvline(n_demos / 2, color="grey", linestyle=":", linewidth=1)
            ax.set_ylim(-0.05 * scale, 1.05 * scale)
            ax.grid(alpha=0.3)
            ax.tick_params(labelsize=8)
            if i == 0:
                ax.set_title(", ".join(_shown(c, v) for c, v in zip(layout.condition_columns, condition)), fontsize=9)
            if i == len(metrics) - 1:
                ax.set_xlabel(f"wrong demonstrations k (of {n_demos})", fontsize=8)
            if j == 0:
                ax.set_ylabel(label + (" (%)" if scale == 100.0 else ""), fontsize=9)
    handles, names = axes[0][0].get_legend_handles_labels()
    per_row = max(1, min(len(learners), int(width / 1.25)))  # legend entries that fit across the figure
    fig.legend(handles, names, loc="outside lower center", ncol=per_row, fontsize=8, frameon=False)
    fig.suptitle(wrapped(study.title(rows), int(12 * width)), fontsize=9)
    fig.savefig(path, dpi=100, format="png")
    plt.close(fig)


def _shown(column: str, value: Any) -> str:
    """A condition's value as a panel's title names it (``hesitation 20%``; other values as they are)."""
    return f"hesitation {value:.0%}" if column == "hesitation" else str(value)
