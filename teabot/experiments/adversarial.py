"""The paper's Fig. 8 — tea-making accuracy vs adversarial demonstrations (``teabot experiment adversarial``).

For k = 0 … D adversarial demonstrations among D = 36 (3 participants × 12 trials,
:func:`tasks.generate_study`), both spreads (``random``: each wrong demonstration forgets
its own ingredient; ``systematic``: whole participants repeat one mistake) and each
hesitation rate, every learner is fitted and scored on:

* ``precision`` / ``recall`` of detection — a demonstration is flagged when its weight is
  below 0.5; the positives are the adversarial ones (empty when undefined);
* ``plan_ok`` — the plan from the empty cup makes correct tea (:func:`tasks.is_correct`);
* ``accuracy`` — per-step accuracy: at every state visited by the correct
  demonstrations, is the learned action one a correct demonstrator could take there
  (:func:`tasks.oracle.correct_actions`)? This is the paper's y-axis. The most likely
  action breaks ties toward the lowest index, which favours some actions (the kettle is
  action 0, stirring comes after the ingredients), so also
* ``expected_accuracy`` — the probability the policy puts on correct actions there,
  which no tie-break can flatter.

Learners: ``rmaxent`` (precedence features, hesitations skipped, M = D − k known; M = 1 when
every demonstration is adversarial), ``rmaxent-auto`` (the same, M estimated),
``rmaxent-paper`` (the paper's per-action TPG features, every step counted, M = D − k),
``maxent`` and ``maxent-paper`` (the same two feature sets, w ≡ 1), ``bc`` (the MLP); also
the peers and plug-ins of :mod:`teabot.experiments.contestants`. Writes ``results.csv`` and ``adversarial.png`` into ``--out`` (only once the whole sweep
has finished) and prints, per condition, up to which k each learner stays accurate.
``timings.csv`` holds each cell's ``fit_seconds`` (apart: ``results.csv`` is the same bytes on any machine).

Each study × learner is a cell of :mod:`teabot.experiments.study_engine` (engines, journal,
``--source sim``: the demonstrations are the robot's and each plan is executed closed-loop on
the scene of the study's seed, ``tea_made`` beside ``plan_ok``). From Python::

    run_adversarial(AdversarialStudy(seeds=1, k_step=18), SweepOptions(out=Path("runs/adv")))

``teabot experiment adversarial`` (:mod:`teabot.cli.commands.experiment_adversarial`) is its command.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar, Sequence

from tasks.adversaries import KINDS, SPREADS
from teabot.experiments.contestants import MAX_SEEDS, check_contestant
from teabot.experiments.study_engine import (StudyLayout, StudyResults, SweepOptions, TeaStudy, flag_scores,
                                             run_tea_study)

PARTICIPANTS, TRIALS = 3, 12
N_DEMOS = PARTICIPANTS * TRIALS
HESITATIONS = (0.0, 0.1, 0.2)
LEARNERS = ("rmaxent", "rmaxent-auto", "rmaxent-paper", "maxent", "maxent-paper", "bc")  # the default set
ACCURATE = 0.99  # "holds at full accuracy" in the printed summary
KEY_COLUMNS = ("spread", "kind", "hesitation", "seed", "n_adversarial", "learner")
COLUMNS = (*KEY_COLUMNS, "n_trusted", "precision", "recall", "plan_ok", "accuracy", "expected_accuracy")
SIM_COLUMNS = (*COLUMNS[:COLUMNS.index("plan_ok") + 1], "tea_made", *COLUMNS[COLUMNS.index("plan_ok") + 1:])
TIMING_COLUMNS = (*KEY_COLUMNS, "fit_seconds")
# The figure's rows (with the robot in the loop the engine adds ``tea_made``).
METRICS = (("accuracy", "accuracy"), ("expected_accuracy", "P(correct action)"), ("recall", "recall"),
           ("plan_ok", "plan makes tea"))

# The files and the figure: a grid of METRICS (rows) x (spread, hesitation) (columns), in per cent.
LAYOUT = StudyLayout("adversarial", COLUMNS, SIM_COLUMNS, TIMING_COLUMNS, k_column="n_adversarial",
                     condition_columns=("spread", "hesitation"), metrics=METRICS, scale=100.0)


@dataclass(frozen=True)
class AdversarialStudy(TeaStudy):
    """What to run: every (spread, hesitation, seed, k) study and every learner on it."""

    layout: ClassVar[StudyLayout] = LAYOUT

    seeds: int = 3
    k_step: int = 1
    hesitations: tuple[float, ...] = HESITATIONS
    spreads: tuple[str, ...] = SPREADS
    kind: str = "missing"
    learners: tuple[str, ...] = LEARNERS

    def __post_init__(self) -> None:
        if not 1 <= self.seeds <= MAX_SEEDS:
            raise ValueError(f"--seeds must be in 1 ... {MAX_SEEDS}, got {self.seeds}")
        if not 1 <= self.k_step <= N_DEMOS:
            raise ValueError(f"--k-step must be in 1 ... {N_DEMOS}, got {self.k_step}")
        for h in self.hesitations:
            if not 0.0 <= h <= 1.0:
                raise ValueError(f"a hesitation rate is a probability in [0, 1], got {h}")
        for spread in self.spreads:
            if spread not in SPREADS:
                raise ValueError(f"unknown spread {spread!r}; known: {', '.join(SPREADS)}")
        if self.kind not in KINDS:
            raise ValueError(f"unknown kind {self.kind!r}; known: {', '.join(KINDS)}")
        for learner in self.learners:
            check_contestant(learner)
        if not (self.hesitations and self.spreads and self.learners):
            raise ValueError("nothing to run: give at least one hesitation rate, spread and learner")

    @property
    def ks(self) -> list[int]:
        return sorted(set(range(0, N_DEMOS + 1, self.k_step)) | {N_DEMOS})

    @property
    def n_demos(self) -> int:
        return N_DEMOS

    def conditions(self) -> list[tuple[Any, ...]]:
        """(spread, hesitation, seed, k), in the order of ``results.csv``."""
        return [(spread, hesitation, seed, k) for spread in self.spreads for hesitation in self.hesitations
                for seed in range(self.seeds) for k in self.ks]

    def design(self, spread: str, hesitation: float, seed: int, k: int) -> dict[str, Any]:  # type: ignore[override]
        return dict(participants=PARTICIPANTS, trials=TRIALS, adversarial=k, kind=self.kind, spread=spread,
                    seed=seed, hesitation=hesitation)

    def score(self, condition: tuple[Any, ...], learner_name: str, learner: Any,
              demos: Sequence[Any]) -> dict[str, Any]:
        spread, hesitation, seed, k = condition
        return {"spread": spread, "kind": self.kind, "hesitation": hesitation, "seed": seed, "n_adversarial": k,
                "learner": learner_name, **score_learner(learner, demos)}

    def title(self, rows: Sequence[dict[str, Any]]) -> str:
        seeds = len({row["seed"] for row in rows})
        return (f"Fig. 8, {rows[0]['kind']} mistakes: {seeds} seeds per point; M = 36 − k given except '-auto' "
                "and the learners that weigh by themselves; recall is empty where nothing is wrong (k = 0); "
                "shaded: ± 1 sd over seeds")

    def summary(self, rows: Sequence[dict[str, Any]]) -> str:
        return summary(rows)


def score_learner(learner: Any, demos: Sequence[Any]) -> dict[str, Any]:
    """Detection, plan and per-step accuracy of a fitted learner on its study (see the module docstring)."""
    import numpy as np

    from tasks import ACTIONS
    from tasks.oracle import correct_actions
    from teabot.run.learning import plan_makes_tea, plan_tea

    flags = flag_scores(learner.weights_, [demo.label for demo in demos])
    visited = [state for demo in demos if demo.label == "correct" for state in demo.states if correct_actions(state)]
    accuracy = expected_accuracy = math.nan
    if visited:
        unique = sorted(set(visited))
        proba = learner.predict_proba(np.array(unique))
        right = np.array([[action in correct_actions(s) for action in ACTIONS] for s in unique])
        state_index = {s: i for i, s in enumerate(unique)}
        rows = [state_index[s] for s in visited]
        predicted = np.argmax(proba, axis=1)  # ties: the lowest index, as learner.predict
        accuracy = float(np.mean(right[rows, predicted[rows]]))
        expected_accuracy = float(np.mean(np.sum(proba * right, axis=1)[rows]))
    return {
        "n_trusted": float(getattr(learner, "n_trusted_", len(demos))),
        "precision": flags["precision"],
        "recall": flags["recall"],
        "plan_ok": int(plan_makes_tea(plan_tea(learner))),
        "accuracy": accuracy,
        "expected_accuracy": expected_accuracy,
        "fit_seconds": float(learner.fit_seconds_),
    }


def mean_curve(rows: Sequence[dict], column: str, **where: Any) -> tuple[list[int], list[float]]:
    """k and the mean of ``column`` over seeds (NaNs ignored) for the rows matching ``where``."""
    import numpy as np

    chosen = [row for row in rows if all(row[key] == value for key, value in where.items())]
    ks = sorted({row["n_adversarial"] for row in chosen})
    means = []
    for k in ks:
        values = [row[column] for row in chosen if row["n_adversarial"] == k and not math.isnan(row[column])]
        means.append(float(np.mean(values)) if values else math.nan)
    return ks, means


def summary(rows: Sequence[dict]) -> str:
    """Per condition and learner: the largest k up to which mean accuracy stays ≥ 99 %, mean
    accuracy, expected accuracy (P) and plan success for k < D/2 and for k ≥ D/2, mean
    recall for 0 < k < D/2 and, with the robot in the loop, teas it made for k < D/2 and k ≥ D/2."""
    import numpy as np

    lines = [f"{'condition':<26} {'learner':<14} {'holds to k':>10} {'acc<D/2':>8} {'acc>=D/2':>8} "
             f"{'P<D/2':>7} {'P>=D/2':>7} {'plan<D/2':>8} {'plan>=D/2':>9} {'recall<D/2':>10}"
             + (f" {'tea<D/2':>8} {'tea>=D/2':>8}" if "tea_made" in rows[0] else "")]
    conditions = dict.fromkeys((row["spread"], row["hesitation"]) for row in rows)
    for spread, hesitation in conditions:
        for learner in dict.fromkeys(row["learner"] for row in rows):
            where = {"spread": spread, "hesitation": hesitation, "learner": learner}
            ks, acc = mean_curve(rows, "accuracy", **where)
            _, expected = mean_curve(rows, "expected_accuracy", **where)
            _, plans = mean_curve(rows, "plan_ok", **where)
            _, recall = mean_curve(rows, "recall", **where)
            tea = mean_curve(rows, "tea_made", **where)[1] if "tea_made" in rows[0] else []  # the robot's physics
            holds = -1
            for k, a in zip(ks, acc):
                if not a >= ACCURATE:
                    break
                holds = k
            low = [i for i, k in enumerate(ks) if k < N_DEMOS / 2]
            high = [i for i, k in enumerate(ks) if k >= N_DEMOS / 2]

            def mean(values: list[float], idx: list[int]) -> float:
                picked = [values[i] for i in idx if not math.isnan(values[i])]
                return float(np.mean(picked)) if picked else math.nan

            lines.append(f"{spread + f' h={hesitation:.0%}':<26} {learner:<14} {holds:>10} "
                         f"{100 * mean(acc, low):>7.1f}% {100 * mean(acc, high):>7.1f}% "
                         f"{100 * mean(expected, low):>6.1f}% {100 * mean(expected, high):>6.1f}% "
                         f"{100 * mean(plans, low):>7.0f}% {100 * mean(plans, high):>8.0f}% "
                         f"{100 * mean(recall, [i for i in low if ks[i] > 0]):>9.0f}%"
                         + (f" {100 * mean(tea, low):>7.0f}% {100 * mean(tea, high):>7.0f}%" if tea else ""))
    return "\n".join(lines)


def run_adversarial(study: AdversarialStudy, options: SweepOptions) -> StudyResults:
    """The study on ``options`` (:func:`teabot.experiments.study_engine.run_tea_study`): its rows and files."""
    return run_tea_study(study, options)
