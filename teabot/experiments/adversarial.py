"""``teabot experiment adversarial``: the paper's Fig. 8 — tea-making accuracy vs adversarial demonstrations.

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

Each study × learner is a cell (:mod:`teabot.experiments.cells`: ``--workers``, ``--ray``;
journaled, ``--resume``). With ``--source sim`` (:mod:`teabot.experiments.robot_loop`) the
demonstrations are the robot's and each plan is executed closed-loop on the scene of the
study's seed: ``tea_made`` (the physics) beside ``plan_ok`` (the symbolic model).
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

PARTICIPANTS, TRIALS = 3, 12
N_DEMOS = PARTICIPANTS * TRIALS
HESITATIONS = (0.0, 0.1, 0.2)
LEARNERS = ("rmaxent", "rmaxent-auto", "rmaxent-paper", "maxent", "maxent-paper", "bc")  # the default set
ACCURATE = 0.99  # "holds at full accuracy" in the printed summary
KEY_COLUMNS = ("spread", "kind", "hesitation", "seed", "n_adversarial", "learner")
COLUMNS = (*KEY_COLUMNS, "n_trusted", "precision", "recall", "plan_ok", "accuracy", "expected_accuracy")
SIM_COLUMNS = (*COLUMNS[:COLUMNS.index("plan_ok") + 1], "tea_made", *COLUMNS[COLUMNS.index("plan_ok") + 1:])
TIMING_COLUMNS = (*KEY_COLUMNS, "fit_seconds")


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("adversarial", help="Fig. 8: tea-making accuracy of R-MaxEnt, MaxEnt and BC vs the "
                                                "number of adversarial demonstrations",
                            description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, type=output_path, help="output directory (created if missing)")
    parser.add_argument("--seeds", type=int, default=3, help="studies per condition, seeds 0 ... N-1 (default 3)")
    parser.add_argument("--k-step", type=int, default=1, help="step in the number of adversarial demonstrations "
                                                             f"0, S, 2S, ... {N_DEMOS} (default 1)")
    parser.add_argument("--hesitation", default=",".join(str(h) for h in HESITATIONS),
                        help="comma-separated per-action hesitation rates (default 0.0,0.1,0.2)")
    parser.add_argument("--spread", default=",".join(SPREADS),
                        help="comma-separated spreads (default random,systematic)")
    parser.add_argument("--kind", choices=KINDS, default="missing",
                        help="missing: ingredients left out (the paper's, default); cold: water poured before it boiled")
    add_learners_argument(parser, LEARNERS)
    add_source_arguments(parser)
    add_engine_arguments(parser)
    parser.set_defaults(func=run)


@dataclass(frozen=True)
class Sweep:
    """What to run: every (spread, hesitation, seed, k) study and every learner on it."""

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
    def n_fits(self) -> int:
        return len(self.spreads) * len(self.hesitations) * self.seeds * len(self.ks) * len(self.learners)


def score(learner: Any, demos: Sequence[Any]) -> dict[str, Any]:
    """Detection, plan and per-step accuracy of a fitted learner on its study (see the module docstring)."""
    import numpy as np

    from tasks import ACTIONS
    from tasks.oracle import correct_actions
    from teabot.experiments.detection import detection_scores
    from teabot.run.learning import plan_makes_tea, plan_tea

    flags = detection_scores(learner.weights_, [demo.label for demo in demos])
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


def cells(sweep: Sweep, cache: Path | None = None) -> list[Cell]:
    """One cell per (spread, hesitation, seed, k, learner), in that order (the order of ``results.csv``);
    ``cache``: the robot's demonstrations (``--source sim``), else symbolic ones."""
    return [Cell(("fit", spread, hesitation, seed, k, name), (sweep, spread, hesitation, seed, k, name,
                                                              None if cache is None else str(cache)))
            for spread in sweep.spreads for hesitation in sweep.hesitations for seed in range(sweep.seeds)
            for k in sweep.ks for name in sweep.learners]


def study_design(sweep: Sweep, spread: str, hesitation: float, seed: int, k: int) -> dict[str, Any]:
    """The arguments of :func:`tasks.plan_study` / :func:`tasks.generate_study` for one study."""
    return dict(participants=PARTICIPANTS, trials=TRIALS, adversarial=k, kind=sweep.kind, spread=spread, seed=seed,
                hesitation=hesitation)


def fit_cell(args: tuple) -> list[dict[str, Any]]:
    """A cell: fit one learner on one study and score it (with the robot: also its policy table)."""
    from teabot.experiments.robot_loop import policy_cell, study_demonstrations
    from teabot.run.learning import fit_learner

    sweep, spread, hesitation, seed, k, name, cache = args
    design = study_design(sweep, spread, hesitation, seed, k)
    demos = study_demonstrations(design, cache)
    learner = fit_learner(contestant(name, N_DEMOS)(k, seed), demos)
    row = {"spread": spread, "kind": sweep.kind, "hesitation": hesitation, "seed": seed, "n_adversarial": k,
           "learner": name, **score(learner, demos)}
    return policy_cell(row, learner, cache)


def iter_rows(sweep: Sweep) -> Iterator[dict[str, Any]]:
    """One row per (spread, hesitation, seed, k, learner), in that order (symbolic, in this process)."""
    for cell in cells(sweep):
        yield from fit_cell(cell.args)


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


def plot(rows: Sequence[dict], path: Path) -> None:
    """Per spread (rows of panels: per-step accuracy, P(correct action), recall, plan success)
    and hesitation rate (columns), against k: the mean over seeds, ± 1 sd shaded, a style per learner."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from teabot.experiments.styles import plot_mean_band, wrapped

    spreads = list(dict.fromkeys(row["spread"] for row in rows))
    hesitations = list(dict.fromkeys(row["hesitation"] for row in rows))
    learners = list(dict.fromkeys(row["learner"] for row in rows))
    metrics = (("accuracy", "accuracy (%)"), ("expected_accuracy", "P(correct action) (%)"),
               ("recall", "recall (%)"), ("plan_ok", "plan makes tea (%)"))
    if "tea_made" in rows[0]:  # --source sim: what the robot's physics said of each plan
        metrics += (("tea_made", "robot made tea (%)"),)
    panels = [(spread, metric) for spread in spreads for metric in metrics]
    fig, axes = plt.subplots(len(panels), len(hesitations), figsize=(4.2 * len(hesitations), 2.6 * len(panels) + 0.8),
                             sharex=True, sharey=True, squeeze=False)
    for i, (spread, (metric, label)) in enumerate(panels):
        for j, hesitation in enumerate(hesitations):
            ax = axes[i][j]
            for n, learner in enumerate(learners):
                chosen = [row for row in rows if row["spread"] == spread and row["hesitation"] == hesitation
                          and row["learner"] == learner]
                ks = sorted({row["n_adversarial"] for row in chosen})
                plot_mean_band(ax, ks, [[row[metric] for row in chosen if row["n_adversarial"] == k] for k in ks],
                               n, learner, scale=100.0, dodge=0.12)
            ax.axvline(N_DEMOS / 2, color="grey", linestyle=":", linewidth=1)
            ax.set_title(f"{spread}, hesitation {hesitation:.0%}", fontsize=9)
            ax.set_ylim(-5, 105)
            ax.grid(alpha=0.3)
            if i == len(panels) - 1:
                ax.set_xlabel(f"number of adversarial demonstrations (of {N_DEMOS})")
            if j == 0:
                ax.set_ylabel(label, fontsize=9)
    handles, names = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, names, loc="lower center", ncol=min(len(learners), 6), fontsize=8, frameon=False)
    seeds = len({row["seed"] for row in rows})
    fig.suptitle(wrapped(f"Fig. 8, {rows[0]['kind']} mistakes: {seeds} seeds per point; M = 36 − k given except "
                         "'-auto' and the learners that weigh by themselves; recall is empty where nothing is "
                         "wrong (k = 0); shaded: ± 1 sd over seeds", 45 * len(hesitations)), fontsize=9)
    fig.tight_layout(rect=(0, 0.04, 1, 0.97))
    fig.savefig(path, dpi=100, format="png")
    plt.close(fig)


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


def run(args: argparse.Namespace) -> int:
    with bad_input():
        sweep = Sweep(seeds=args.seeds, k_step=args.k_step,
                      hesitations=comma_list(args.hesitation, float, "--hesitation"),
                      spreads=comma_list(args.spread, str, "--spread"), kind=args.kind,
                      learners=comma_list(args.learners, str, "--learners"))
    rows, written = run_tea_sweep(args, "adversarial", sweep, cells, fit_cell, study_design,
                                  (COLUMNS, SIM_COLUMNS, TIMING_COLUMNS), plot)
    print(summary(rows))
    print(f"wrote {', '.join(map(str, written))}")
    return EXIT_OK
