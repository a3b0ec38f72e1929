"""Detection on procedures nobody here designed: generated partial orders, mistakes each made differently.

For every study shape (steps n, demonstrations D), number k of wrong demonstrations, mistake
mixture and seed, a study is generated (:func:`tasks.procedures.generate_procedure_study`) and
every method is fitted on it with M = D − k given (``-auto``: not given). Scored against the labels:

* ``precision``, ``recall``, ``f1`` of the flags (weight below 0.5; empty where undefined),
  ``exact`` (the flagged set is the wrong set), ``auroc`` and ``ap`` (average precision) of the
  method's continuous score (:data:`SCORES`: 1 − weight unless the method has a finer one), all by
  scikit-learn's metrics;
* ``named`` — of the flagged wrong demonstrations, the share whose step named as wrong
  (:func:`learners.wrong_steps`, the rules of that method's trusted demonstrations) is the one at
  which the generator's mistake first shows (:attr:`tasks.procedures.Mistake.at`);
* ``edge_precision``, ``edge_recall``, ``edge_f1`` — the task graph that method's trusted
  demonstrations agree on (:func:`learners.learn_task_graph`, transitively reduced) against the
  generator's (its Hasse diagram).

``people``: ``few`` — a participant per six demonstrations, each with a habit of their own that
their trials vary around (the steps' order agrees within a participant); ``each`` — every
demonstration by its own participant (the order varies widely between people).

:func:`run_procedure_detection` is the library function; ``teabot experiment procedures`` its command.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np

from tasks.procedures import MISTAKE_KINDS, ProcedureStudy, ProcedureStudyDesign, generate_procedure_study
from teabot.experiments.cells import Cell, Engine, flatten, run_cells

MIXTURES: dict[str, tuple[str, ...]] = {
    "skip": ("skip", "skip-several"),
    "order": ("early", "late", "swap"),  # all keep the length
    "double": ("double",),
    "stop": ("stop",),
    "mixed": MISTAKE_KINDS,
    "compound": ("compound",),  # two mistakes in each wrong demonstration
}
_PRECEDENCE = dict(skip_idle_steps=True, model_termination=True)
# The methods, in the order the tables list them (their learners: :func:`new_learner`).
METHOD_NAMES: tuple[str, ...] = ("default", "invariants", "paper", "longest", "itlm", "em", "ileed", "surprise")


def new_learner(method: str, n: int, m: Any, seed: int) -> Any:
    """An unfitted learner of ``method`` for n steps, trusting M = ``m`` (or ``"auto"``). The
    learners (scipy, scikit-learn) are imported here, not with this module: ``teabot --help``
    reads this module's defaults and must stay instant."""
    import learners

    features = learners.PrecedenceFeatures(n)
    build: dict[str, Callable[[], Any]] = {
        "default": lambda: learners.RMaxEnt(features, n_trusted=m, detector="support", random_state=seed,
                                            **_PRECEDENCE),
        "invariants": lambda: learners.RMaxEnt(features, n_trusted=m, detector="invariants", random_state=seed,
                                               **_PRECEDENCE),
        "paper": lambda: learners.RMaxEnt(learners.TPGFeatures(n), n_trusted=m, detector="likelihood",
                                          random_state=seed),
        "longest": lambda: learners.LongestDemos(features, n_trusted=m, **_PRECEDENCE),
        "itlm": lambda: learners.TrimmedBC(features, n_trusted=m, **_PRECEDENCE),
        "em": lambda: learners.ExpertAdversaryEM(features, n_trusted=m, random_state=seed, **_PRECEDENCE),
        "ileed": lambda: learners.ILEED(features, random_state=seed, **_PRECEDENCE),
        "surprise": lambda: learners.SurpriseDetector(features, n_trusted=m, **_PRECEDENCE),
    }
    return build[method]()


# Methods that take no M: their "-auto" name is themselves.
WITHOUT_M = ("ileed",)
# The continuous score of a method (larger: more suspect), beyond 1 − weight.
SCORES: dict[str, Callable[[Any], np.ndarray]] = {
    "itlm": lambda learner: learner.demo_loss_,
    "longest": lambda learner: learner.scores_,
    "surprise": lambda learner: learner.scores_,
    "default": lambda learner: learner.scores_,
}
DEFAULT_METHODS = ("default", "default-auto", "invariants", "paper", "longest", "itlm", "em", "ileed", "surprise",
                   "surprise-auto")
DEFAULT_SHAPES = ((8, 12), (12, 24), (20, 40))
PEOPLE = ("few", "each")
DEFAULT_K_SHARES = (0.0, 0.25, 0.45, 0.6)
KEY_COLUMNS = ("people", "n_steps", "n_demos", "k", "mixture", "seed", "method")
METRICS = ("precision", "recall", "f1", "exact", "auroc", "ap", "named", "edge_precision", "edge_recall", "edge_f1")
COLUMNS = (*KEY_COLUMNS, "n_flagged", *METRICS, "fit_seconds")


def method_names() -> list[str]:
    return [*METHOD_NAMES, *(f"{m}-auto" for m in METHOD_NAMES if m not in WITHOUT_M)]


@dataclass(frozen=True)
class ProcedureStudyConfig:
    """``shapes`` (n, D) pairs, ``k_shares`` (k = round(share · D); 0 ≤ share ≤ 1), ``mixtures``
    (names of :data:`MIXTURES`), ``people`` (of :data:`PEOPLE`), ``seeds`` studies per cell from
    ``first_seed``, ``methods``."""

    shapes: tuple[tuple[int, int], ...] = DEFAULT_SHAPES
    k_shares: tuple[float, ...] = DEFAULT_K_SHARES
    mixtures: tuple[str, ...] = tuple(MIXTURES)
    seeds: int = 8
    first_seed: int = 0
    methods: tuple[str, ...] = DEFAULT_METHODS
    people: tuple[str, ...] = PEOPLE

    def __post_init__(self) -> None:
        for field_name in ("shapes", "k_shares", "mixtures", "methods", "people"):
            object.__setattr__(self, field_name, tuple(getattr(self, field_name)))
            if not getattr(self, field_name):
                raise ValueError(f"nothing to run: {field_name} is empty")
        if not 1 <= self.seeds <= 1000:
            raise ValueError(f"seeds must be in 1 ... 1000, got {self.seeds}")
        if self.first_seed < 0:
            raise ValueError(f"first_seed must be >= 0, got {self.first_seed}")
        for share in self.k_shares:
            if not 0.0 <= share <= 1.0:
                raise ValueError(f"a k share is a fraction of D in [0, 1], got {share}")
        for people in self.people:
            if people not in PEOPLE:
                raise ValueError(f"unknown people {people!r}; known: {', '.join(PEOPLE)}")
        for mixture in self.mixtures:
            if mixture not in MIXTURES:
                raise ValueError(f"unknown mixture {mixture!r}; known: {', '.join(MIXTURES)}")
        known = method_names()
        for method in self.methods:
            if method not in known:
                raise ValueError(f"unknown method {method!r}; known: {', '.join(known)}")
        for n_steps, n_demos in self.shapes:  # the study's own checks: n in 5 ... 30, D >= 1
            ProcedureStudyDesign(n_steps=n_steps, n_demos=n_demos)

    def studies(self) -> list[ProcedureStudyDesign]:
        """Every study, people by people, shape by shape, k by k, mixture by mixture, seed by seed
        (k = 0 once per shape and seed)."""
        designs = []
        for people in self.people:
            for n_steps, n_demos in self.shapes:
                for k in sorted({round(share * n_demos) for share in self.k_shares}):
                    for mixture in (self.mixtures if k else self.mixtures[:1]):
                        for seed in range(self.first_seed, self.first_seed + self.seeds):
                            designs.append(ProcedureStudyDesign(
                                n_steps=n_steps, n_demos=n_demos, n_wrong=k, mistakes=MIXTURES[mixture], seed=seed,
                                participants=n_demos if people == "each" else None))
        return designs


def people_name(design: ProcedureStudyDesign) -> str:
    return "each" if design.participants == design.n_demos else "few"


def mixture_name(design: ProcedureStudyDesign) -> str:
    if not design.n_wrong:
        return "none"
    return next(name for name, kinds in MIXTURES.items() if kinds == design.mistakes)


def make_method(name: str, n_steps: int, k: int, n_demos: int, seed: int) -> Any:
    """A fresh learner: method ``name`` (``-auto``: M not given) for a study with k wrong of D."""
    base, _, auto = name.partition("-")
    return new_learner(base, n_steps, "auto" if auto else max(n_demos - k, 1), seed)


def scores(study: ProcedureStudy, method: str, learner: Any) -> dict[str, float]:
    """The row's metrics for one fitted learner (see the module docstring)."""
    from sklearn.metrics import average_precision_score, f1_score, precision_score, recall_score, roc_auc_score

    wrong = study.wrong
    weights = np.asarray(learner.weights_, dtype=float)
    flagged = weights < 0.5
    base = method.partition("-")[0]
    score = np.asarray(SCORES[base](learner) if base in SCORES else 1.0 - weights, dtype=float)
    both = 0 < wrong.sum() < len(wrong)
    row = {"n_flagged": int(flagged.sum()),
           "precision": float(precision_score(wrong, flagged, zero_division=np.nan)) if flagged.any() else math.nan,
           "recall": float(recall_score(wrong, flagged, zero_division=np.nan)) if wrong.any() else math.nan,
           "f1": float(f1_score(wrong, flagged, zero_division=0.0)) if wrong.any() else math.nan,
           "exact": int(np.array_equal(flagged, wrong)),
           "auroc": float(roc_auc_score(wrong, score)) if both else math.nan,
           "ap": float(average_precision_score(wrong, score)) if both else math.nan}
    caught = np.flatnonzero(flagged & wrong)
    from learners import wrong_steps

    named = wrong_steps(study.arrays(), weights, study.design.n_steps)
    row["named"] = (float(np.mean([named[d] == study.demos[d].mistake.at for d in caught])) if len(caught)
                    else math.nan)
    row.update({f"edge_{name}": value for name, value in edge_scores_of(study, weights).items()})
    return row


def edge_scores_of(study: ProcedureStudy, weights: np.ndarray) -> dict[str, float]:
    """Precision, recall, F1 of the trusted demonstrations' task graph against the generator's."""
    from learners import edge_scores, learn_task_graph
    from learners.task_graph import transitive_reduction

    n = study.design.n_steps
    true = transitive_reduction([(b, s) for s in range(n) for b in study.graph.needs[s]], n)
    try:
        learned = learn_task_graph(study.arrays(), n, weights).edges
    except ValueError:  # nobody trusted: no graph
        return {"precision": math.nan, "recall": math.nan, "f1": math.nan}
    return edge_scores(learned, true)


def study_rows(design: ProcedureStudyDesign, methods: Sequence[str]) -> list[dict[str, Any]]:
    """One row per method on the study of ``design``."""
    study = generate_procedure_study(design)
    demos = study.arrays()
    rows = []
    for method in methods:
        learner = make_method(method, design.n_steps, design.n_wrong, design.n_demos, design.seed)
        started = time.perf_counter()
        learner.fit(demos, groups=study.groups) if method.startswith("ileed") else learner.fit(demos)
        row = {"people": people_name(design), "n_steps": design.n_steps, "n_demos": design.n_demos,
               "k": design.n_wrong,
               "mixture": mixture_name(design), "seed": design.seed, "method": method}
        row.update(scores(study, method, learner))
        row["fit_seconds"] = time.perf_counter() - started
        rows.append(row)
    return rows


def _study_rows(args: tuple[ProcedureStudyDesign, tuple[str, ...]]) -> list[dict[str, Any]]:
    return study_rows(*args)


def cells(config: ProcedureStudyConfig) -> list[Cell]:
    """One :class:`teabot.experiments.cells.Cell` per study of ``config`` (all its methods), in study order."""
    return [Cell(("study", people_name(d), d.n_steps, d.n_demos, d.n_wrong, mixture_name(d), d.seed),
                 (d, config.methods)) for d in config.studies()]


def run_procedure_detection(config: ProcedureStudyConfig, workers: int = 1) -> list[dict[str, Any]]:
    """Every study of ``config`` and every method on it: the rows of ``results.csv`` (in study order).
    The studies are cells on the engine the tea studies use (:class:`teabot.experiments.cells.Engine`:
    ``workers`` 1 is this process, more a local process pool); there is no journal (no resume)."""
    engine = Engine("pool" if workers > 1 else "serial", workers)
    return flatten(run_cells(_study_rows, cells(config), engine))


def _mean(values: Sequence[float]) -> float:
    kept = [v for v in values if not math.isnan(v)]
    return sum(kept) / len(kept) if kept else math.nan


def summarise(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per (n, D, k, mixture, method): the means over seeds of the metrics (NaNs left out)."""
    groups: dict[tuple, list[dict]] = {}
    for row in rows:
        groups.setdefault(tuple(row[c] for c in KEY_COLUMNS if c != "seed"), []).append(row)
    metrics = (*METRICS, "fit_seconds")
    return [{**dict(zip([c for c in KEY_COLUMNS if c != "seed"], key)), "studies": len(chosen),
             **{m: _mean([r[m] for r in chosen]) for m in metrics}} for key, chosen in groups.items()]


def summary_table(rows: Sequence[dict[str, Any]]) -> str:
    """The summary as aligned text, one line per (people, shape, k, mixture, method)."""
    head = f"{'people':<6} {'n':>3} {'D':>3} {'k':>3} {'mixture':<8} {'method':<14} {'prec':>5} {'rec':>5} " \
           f"{'F1':>5} {'exact':>5} {'AUROC':>5} {'AP':>5} {'named':>5} {'edgeF1':>6}"
    lines = [head]
    for s in summarise(rows):
        cells = " ".join("    -" if math.isnan(s[m]) else f"{s[m]:5.2f}"
                         for m in ("precision", "recall", "f1", "exact", "auroc", "ap", "named", "edge_f1"))
        lines.append(f"{s['people']:<6} {s['n_steps']:>3} {s['n_demos']:>3} {s['k']:>3} {s['mixture']:<8} "
                     f"{s['method']:<14} {cells}")
    return "\n".join(lines)
