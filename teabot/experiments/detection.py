"""Does each learner flag exactly the wrong demonstrations? (``teabot experiment detection``)

For every kind of mistake (``missing``: an ingredient left out; ``cold``: water poured
before the kettle boiled), spread (``random`` or ``systematic``), hesitation rate, seed and
number k of wrong demonstrations, a study of ``--participants`` × ``--trials`` is generated
(:func:`tasks.generate_study`) and every learner is fitted on it. A demonstration is
flagged when its weight is below :data:`teabot.run.learning.TRUST_THRESHOLD`; scored against the labels
(:func:`teabot.experiments.study_engine.flag_scores`):

* ``precision``, ``recall``, ``f1`` of the flags (precision is empty when nothing is
  flagged, recall and F1 when there is nothing to find);
* ``exact`` — the flagged set is the set of wrong demonstrations (at k = 0: nothing flagged);
* ``auc`` — how well the weights *rank* the wrong demonstrations below the correct ones
  (ROC AUC of 1 − weight; empty when there is only one class): a learner whose weights never
  cross the threshold can still order them;
* ``plan_ok`` — the learner's plan from the empty cup makes correct tea.

Learners (:mod:`teabot.experiments.contestants`): ``rmaxent`` (the default: invariants of
the majority, M = D − k known), ``rmaxent-auto`` (the same, M not given), ``rmaxent-paper``
(the paper's Fig. 2: per-action TPG features, every step counted, likelihood weights,
M = D − k) and ``rmaxent-paper-auto``, the peers ``ileed``, ``em``, ``segments``, ``itlm``,
and any plug-in ``module:callable``; ``maxent`` and ``bc`` trust everyone.
Writes ``results.csv``, ``timings.csv`` (each cell's ``fit_seconds``) and ``detection.png`` into
``--out`` once the sweep has finished, and prints exact-detection rates and mean F1 per condition.
Cells, engines, journal and ``--source sim``: :mod:`teabot.experiments.study_engine`. From Python::

    run_detection(DetectionStudy(seeds=2, ks=(0, 3, 12)), SweepOptions(out=Path("runs/det")))

``teabot experiment detection`` (:mod:`teabot.cli.commands.experiment_detection`) is its command.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar, Sequence

from tasks.adversaries import KINDS, SPREADS
from teabot.experiments.contestants import MAX_SEEDS, check_contestant
from teabot.experiments.study_engine import (StudyLayout, StudyResults, SweepOptions, TeaStudy, flag_scores,
                                             run_tea_study)

DEFAULT_LEARNERS = ("rmaxent", "rmaxent-auto", "rmaxent-paper", "rmaxent-paper-auto")
DEFAULT_KS = (0, 1, 3, 6, 9, 12, 15, 17, 24)
KEY_COLUMNS = ("kind", "spread", "participants", "trials", "hesitation", "seed", "k", "learner")
COLUMNS = (*KEY_COLUMNS, "n_trusted", "precision", "recall", "f1", "exact", "auc", "plan_ok")
SIM_COLUMNS = (*COLUMNS, "tea_made")
TIMING_COLUMNS = (*KEY_COLUMNS, "fit_seconds")
# The figure's rows (with the robot in the loop the engine adds ``tea_made``).
METRICS = (("f1", "F1"), ("exact", "exact detection"), ("plan_ok", "plan makes tea"))

# The files and the figure: a grid of METRICS (rows) x (kind, spread) (columns).
LAYOUT = StudyLayout("detection", COLUMNS, SIM_COLUMNS, TIMING_COLUMNS, k_column="k",
                     condition_columns=("kind", "spread"), metrics=METRICS)


@dataclass(frozen=True)
class DetectionStudy(TeaStudy):
    """Every (kind, spread, hesitation, seed, k) study and every learner on it."""

    layout: ClassVar[StudyLayout] = LAYOUT

    seeds: int = 8
    first_seed: int = 0
    kinds: tuple[str, ...] = KINDS
    spreads: tuple[str, ...] = SPREADS
    hesitations: tuple[float, ...] = (0.1,)
    ks: tuple[int, ...] = DEFAULT_KS
    participants: int = 3
    trials: int = 12
    learners: tuple[str, ...] = DEFAULT_LEARNERS

    def __post_init__(self) -> None:
        checks = [(1 <= self.seeds <= MAX_SEEDS, f"--seeds must be in 1 ... {MAX_SEEDS}, got {self.seeds}"),
                  (self.first_seed >= 0, f"--first-seed must be >= 0, got {self.first_seed}"),
                  (self.participants >= 1, f"--participants must be >= 1, got {self.participants}"),
                  (self.trials >= 1, f"--trials must be >= 1, got {self.trials}"),
                  (all(0 <= k for k in self.ks), f"--k values must be >= 0, got {list(self.ks)}"),
                  (all(0.0 <= h <= 1.0 for h in self.hesitations),
                   f"a hesitation rate is a probability in [0, 1], got {list(self.hesitations)}")]
        checks += [(kind in KINDS, f"unknown kind {kind!r}; known: {', '.join(KINDS)}") for kind in self.kinds]
        checks += [(s in SPREADS, f"unknown spread {s!r}; known: {', '.join(SPREADS)}") for s in self.spreads]
        for ok, message in checks:
            if not ok:
                raise ValueError(message)
        for name in self.learners:
            check_contestant(name)
        if not (self.kinds and self.spreads and self.hesitations and self.learners and self.studied_ks):
            raise ValueError("nothing to run: give at least one kind, spread, hesitation rate, learner and k <= D")

    @property
    def n_demos(self) -> int:
        return self.participants * self.trials

    @property
    def studied_ks(self) -> list[int]:
        return sorted({k for k in self.ks if k <= self.n_demos})

    def conditions(self) -> list[tuple[Any, ...]]:
        """(kind, spread, hesitation, seed, k), in the order of ``results.csv``."""
        return [(kind, spread, hesitation, seed, k) for kind in self.kinds for spread in self.spreads
                for hesitation in self.hesitations for seed in range(self.first_seed, self.first_seed + self.seeds)
                for k in self.studied_ks]

    def design(self, kind: str, spread: str, hesitation: float, seed: int, k: int) -> dict[str, Any]:  # type: ignore[override]
        return dict(participants=self.participants, trials=self.trials, adversarial=k, kind=kind, spread=spread,
                    seed=seed, hesitation=hesitation)

    def score(self, condition: tuple[Any, ...], learner_name: str, learner: Any,
              demos: Sequence[Any]) -> dict[str, Any]:
        """Its flags (:func:`teabot.experiments.study_engine.flag_scores`) and its plan."""
        from teabot.run.learning import plan_makes_tea, plan_tea

        kind, spread, hesitation, seed, k = condition
        row = {"kind": kind, "spread": spread, "participants": self.participants, "trials": self.trials,
               "hesitation": hesitation, "seed": seed, "k": k, "learner": learner_name,
               "n_trusted": float(getattr(learner, "n_trusted_", len(demos)))}
        row.update(flag_scores(learner.weights_, [d.label for d in demos]))
        row["plan_ok"] = int(plan_makes_tea(plan_tea(learner)))
        row["fit_seconds"] = float(learner.fit_seconds_)
        return row

    def title(self, rows: Sequence[dict[str, Any]]) -> str:
        seeds = len({row["seed"] for row in rows})
        return (f"{seeds} seeds per point, {rows[0]['participants']} participants × {rows[0]['trials']} trials; "
                "M = D − k given except '-auto' (and the learners that weigh by themselves: ileed, segments, "
                "maxent, bc); shaded: ± 1 sd over seeds")

    def summary(self, rows: Sequence[dict[str, Any]]) -> str:
        return summary(rows)


def _mean(rows: Sequence[dict], column: str) -> float:
    values = [row[column] for row in rows if not math.isnan(row[column])]
    return sum(values) / len(values) if values else math.nan


def _select(rows: Sequence[dict], **where: Any) -> list[dict]:
    return [row for row in rows if all(row[key] == value for key, value in where.items())]


def summary(rows: Sequence[dict]) -> str:
    """Per kind, spread and learner: exact-detection rate / mean F1 at each k, and plan success for k < D/2."""
    ks = sorted({row["k"] for row in rows})
    n_demos = rows[0]["participants"] * rows[0]["trials"]
    lines = [f"{'kind':<8} {'spread':<11} {'learner':<19} " + " ".join(f"{'k=' + str(k):>9}" for k in ks)
             + f" {'plan<D/2':>8}",
             f"{'':<40} " + " ".join(f"{'ex% F1':>9}" for _ in ks)]
    for kind, spread in dict.fromkeys((row["kind"], row["spread"]) for row in rows):
        for learner in dict.fromkeys(row["learner"] for row in rows):
            chosen = _select(rows, kind=kind, spread=spread, learner=learner)
            cells = []
            for k in ks:
                at_k = _select(chosen, k=k)
                f1 = _mean(at_k, "f1")
                cells.append(f"{100 * _mean(at_k, 'exact'):>4.0f} " + ("  -" if math.isnan(f1) else f"{f1:.2f}"))
            plans = _mean([row for row in chosen if row["k"] < n_demos / 2], "plan_ok")
            lines.append(f"{kind:<8} {spread:<11} {learner:<19} " + " ".join(f"{c:>9}" for c in cells)
                         + f" {100 * plans:>7.0f}%")
    return "\n".join(lines)


def run_detection(study: DetectionStudy, options: SweepOptions) -> StudyResults:
    """The study on ``options`` (:func:`teabot.experiments.study_engine.run_tea_study`): its rows and files."""
    return run_tea_study(study, options)
