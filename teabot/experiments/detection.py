"""``teabot experiment detection``: does each learner flag exactly the wrong demonstrations?

For every kind of mistake (``missing``: an ingredient left out; ``cold``: water poured
before the kettle boiled), spread (``random`` or ``systematic``), hesitation rate, seed and
number k of wrong demonstrations, a study of ``--participants`` × ``--trials`` is generated
(:func:`tasks.generate_study`) and every learner is fitted on it. A demonstration is
flagged when its weight is below :data:`teabot.run.learning.TRUST_THRESHOLD`; scored against the labels:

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
Cells, engines, journal and ``--source sim`` as in :mod:`teabot.experiments.adversarial`.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterator, Sequence

from tasks.adversaries import KINDS, SPREADS
from teabot.usage import EXIT_OK, bad_input, comma_list, output_path
from teabot.experiments.contestants import MAX_SEEDS, add_learners_argument, check_contestant, contestant
from teabot.experiments.cells import Cell
from teabot.experiments.sweep_cli import add_engine_arguments, add_source_arguments, run_tea_sweep

DEFAULT_LEARNERS = ("rmaxent", "rmaxent-auto", "rmaxent-paper", "rmaxent-paper-auto")
DEFAULT_KS = (0, 1, 3, 6, 9, 12, 15, 17, 24)
KEY_COLUMNS = ("kind", "spread", "participants", "trials", "hesitation", "seed", "k", "learner")
COLUMNS = (*KEY_COLUMNS, "n_trusted", "precision", "recall", "f1", "exact", "auc", "plan_ok")
SIM_COLUMNS = (*COLUMNS, "tea_made")
TIMING_COLUMNS = (*KEY_COLUMNS, "fit_seconds")


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("detection", help="how exactly each learner flags the wrong demonstrations",
                            description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, type=output_path, help="output directory (created if missing)")
    parser.add_argument("--seeds", type=int, default=8, help="studies per condition (default 8)")
    parser.add_argument("--first-seed", type=int, default=0, help="seeds FIRST ... FIRST + N - 1 (default 0)")
    parser.add_argument("--kinds", default=",".join(KINDS), help="comma-separated mistakes (default missing,cold)")
    parser.add_argument("--spreads", default=",".join(SPREADS), help="comma-separated spreads (default random,systematic)")
    parser.add_argument("--hesitation", default="0.1", help="comma-separated hesitation rates (default 0.1)")
    parser.add_argument("--k", default=",".join(map(str, DEFAULT_KS)),
                        help=f"comma-separated numbers of wrong demonstrations (default {','.join(map(str, DEFAULT_KS))}: "
                             "k = D is left out by default, with no correct demonstration there is nothing to "
                             "detect; values above D are left out)")
    parser.add_argument("--participants", type=int, default=3, help="participants per study (default 3)")
    parser.add_argument("--trials", type=int, default=12, help="trials per participant (default 12)")
    add_learners_argument(parser, DEFAULT_LEARNERS)
    add_source_arguments(parser)
    add_engine_arguments(parser)
    parser.set_defaults(func=run)


@dataclass(frozen=True)
class DetectionSweep:
    """Every (kind, spread, hesitation, seed, k) study and every learner on it."""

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

    @property
    def n_fits(self) -> int:
        return (len(self.kinds) * len(self.spreads) * len(self.hesitations) * self.seeds * len(self.studied_ks)
                * len(self.learners))


def detection_scores(weights: Sequence[float], labels: Sequence[str | None]) -> dict[str, float]:
    """Precision, recall, F1 and exactness of the flags (weight below the threshold) against the labels."""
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


def cells(sweep: DetectionSweep, cache: Path | None = None) -> list[Cell]:
    """One cell per (kind, spread, hesitation, seed, k, learner), in that order (that of ``results.csv``)."""
    return [Cell(("fit", kind, spread, hesitation, seed, k, name),
                 (sweep, kind, spread, hesitation, seed, k, name, None if cache is None else str(cache)))
            for kind in sweep.kinds for spread in sweep.spreads for hesitation in sweep.hesitations
            for seed in range(sweep.first_seed, sweep.first_seed + sweep.seeds) for k in sweep.studied_ks
            for name in sweep.learners]


def study_design(sweep: DetectionSweep, kind: str, spread: str, hesitation: float, seed: int, k: int) -> dict:
    """The arguments of :func:`tasks.plan_study` / :func:`tasks.generate_study` for one study."""
    return dict(participants=sweep.participants, trials=sweep.trials, adversarial=k, kind=kind, spread=spread,
                seed=seed, hesitation=hesitation)


def fit_cell(args: tuple) -> list[dict[str, Any]]:
    """A cell: fit one learner on one study and score its flags and plan (with the robot: its policy table)."""
    from teabot.experiments.robot_loop import policy_cell, study_demonstrations
    from teabot.run.learning import fit_learner, plan_makes_tea, plan_tea

    sweep, kind, spread, hesitation, seed, k, name, cache = args
    design = study_design(sweep, kind, spread, hesitation, seed, k)
    demos = study_demonstrations(design, cache)
    learner = fit_learner(contestant(name, sweep.n_demos)(k, seed), demos)
    row = {"kind": kind, "spread": spread, "participants": sweep.participants, "trials": sweep.trials,
           "hesitation": hesitation, "seed": seed, "k": k, "learner": name,
           "n_trusted": float(getattr(learner, "n_trusted_", len(demos)))}
    row.update(detection_scores(learner.weights_, [d.label for d in demos]))
    row["plan_ok"] = int(plan_makes_tea(plan_tea(learner)))
    row["fit_seconds"] = float(learner.fit_seconds_)
    return policy_cell(row, learner, cache)


def iter_rows(sweep: DetectionSweep) -> Iterator[dict[str, Any]]:
    """One row per (kind, spread, hesitation, seed, k, learner), in that order (symbolic, in this process)."""
    for cell in cells(sweep):
        yield from fit_cell(cell.args)


def _mean(rows: Sequence[dict], column: str) -> float:
    values = [row[column] for row in rows if not math.isnan(row[column])]
    return sum(values) / len(values) if values else math.nan


def _select(rows: Sequence[dict], **where: Any) -> list[dict]:
    return [row for row in rows if all(row[key] == value for key, value in where.items())]


def plot(rows: Sequence[dict], path: Path) -> None:
    """Per (kind, spread): F1, exact detection and plan success against k, the mean over seeds
    with ± one standard deviation shaded; one style per learner, one legend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from teabot.experiments.styles import plot_mean_band, wrapped

    conditions = list(dict.fromkeys((row["kind"], row["spread"]) for row in rows))
    learners = list(dict.fromkeys(row["learner"] for row in rows))
    n_demos = rows[0]["participants"] * rows[0]["trials"]
    seeds = len({row["seed"] for row in rows})
    metrics = (("f1", "F1"), ("exact", "exact detection"), ("plan_ok", "plan makes tea"))
    if "tea_made" in rows[0]:  # --source sim: what the robot's physics said of each plan
        metrics += (("tea_made", "robot made tea"),)
    fig, axes = plt.subplots(len(metrics), len(conditions), figsize=(3.6 * len(conditions), 2.6 * len(metrics) + 0.8),
                             sharex=True, sharey=True, squeeze=False)
    for j, (kind, spread) in enumerate(conditions):
        for i, (metric, label) in enumerate(metrics):
            ax = axes[i][j]
            for n, learner in enumerate(learners):
                chosen = _select(rows, kind=kind, spread=spread, learner=learner)
                ks = sorted({row["k"] for row in chosen})
                plot_mean_band(ax, ks, [[row[metric] for row in _select(chosen, k=k)] for k in ks], n, learner,
                               dodge=0.2)
            ax.axvline(n_demos / 2, color="grey", linestyle=":", linewidth=1)
            ax.set_ylim(-0.05, 1.05)
            ax.grid(alpha=0.3)
            if i == 0:
                ax.set_title(f"{kind}, {spread}", fontsize=10)
            if i == len(metrics) - 1:
                ax.set_xlabel(f"wrong demonstrations k (of {n_demos})")
            if j == 0:
                ax.set_ylabel(label)
    handles, names = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, names, loc="lower center", ncol=min(len(learners), 6), fontsize=8, frameon=False)
    fig.suptitle(wrapped(f"{seeds} seeds per point, {rows[0]['participants']} participants × {rows[0]['trials']} "
                         "trials; M = D − k given except '-auto' (and the learners that weigh by themselves: ileed, "
                         "segments, maxent, bc); shaded: ± 1 sd over seeds", 40 * len(conditions)), fontsize=9)
    fig.tight_layout(rect=(0, 0.06, 1, 0.95))
    fig.savefig(path, dpi=110, format="png")
    plt.close(fig)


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


def run(args: argparse.Namespace) -> int:
    with bad_input():
        sweep = DetectionSweep(seeds=args.seeds, first_seed=args.first_seed,
                               kinds=comma_list(args.kinds, str, "--kinds"),
                               spreads=comma_list(args.spreads, str, "--spreads"),
                               hesitations=comma_list(args.hesitation, float, "--hesitation"),
                               ks=comma_list(args.k, int, "--k"), participants=args.participants,
                               trials=args.trials, learners=comma_list(args.learners, str, "--learners"))
    rows, written = run_tea_sweep(args, "detection", sweep, cells, fit_cell, study_design,
                                  (COLUMNS, SIM_COLUMNS, TIMING_COLUMNS), plot)
    print(summary(rows))
    print(f"wrote {', '.join(map(str, written))}")
    return EXIT_OK
