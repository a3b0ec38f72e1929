"""Detection on recorded procedures: real people's step sequences (:mod:`tasks.procedures.recordings`).

Every activity of a recordings file is one study: each method is fitted on its recordings with
M = D − k given (``-auto``: not given), k the recordings labelled wrong, and scored against the
labels as on generated procedures (:func:`teabot.experiments.procedure_detection.scores`' flags
and continuous scores). An activity whose recordings are all right or all wrong is left out (there
is nothing to find, or nobody to trust). :func:`pooled` sums the activities: precision, recall and
F1 over all recordings; the mean over activities of AUROC, average precision, F1 and exact
detection; and the recall of each kind of mistake a wrong recording is labelled with.

:func:`run_recorded_detection` is the library function; ``teabot experiment recordings`` its command.
:func:`detect_activity` is the default detector alone on one activity, labels unread (``teabot detect``).
"""

from __future__ import annotations

import math
import time
from typing import Any, Sequence

import numpy as np

from tasks.procedures.recordings import RecordedStudy
from teabot.experiments.procedure_detection import SCORES, WITHOUT_M, method_names, new_learner

DEFAULT_METHODS: tuple[str, ...] = ("default", "default-auto", "invariants", "paper", "longest", "itlm")
COLUMNS: tuple[str, ...] = ("activity", "n_steps", "n_recordings", "k", "method", "n_flagged", "precision",
                            "recall", "f1", "exact", "auroc", "ap", "flagged", "fit_seconds")


def check_methods(methods: Sequence[str]) -> tuple[str, ...]:
    """``methods`` as a tuple, each a known one that needs no participants, else ``ValueError``."""
    known = [m for m in method_names() if m.partition("-")[0] not in WITHOUT_M]
    if not methods:
        raise ValueError("nothing to run: no methods")
    for method in methods:
        if method not in known:
            raise ValueError(f"unknown method {method!r} for recordings; known: {', '.join(known)}")
    return tuple(methods)


def activity_rows(study: RecordedStudy, methods: Sequence[str]) -> list[dict[str, Any]]:
    """One row per method on one activity (none when every recording is right, or every one wrong)."""
    from sklearn.metrics import average_precision_score, f1_score, precision_score, recall_score, roc_auc_score

    wrong = study.wrong
    n_demos, k = len(wrong), int(wrong.sum())
    if not 0 < k < n_demos:
        return []
    demos = study.arrays()
    rows = []
    for method in methods:
        base, _, auto = method.partition("-")
        learner = new_learner(base, study.n_steps, "auto" if auto else n_demos - k, 0)
        started = time.perf_counter()
        learner.fit(demos)
        weights = np.asarray(learner.weights_, dtype=float)
        flagged = weights < 0.5
        score = np.asarray(SCORES[base](learner) if base in SCORES else 1.0 - weights, dtype=float)
        rows.append({"activity": study.activity, "n_steps": study.n_steps, "n_recordings": n_demos, "k": k,
                     "method": method, "n_flagged": int(flagged.sum()),
                     "precision": float(precision_score(wrong, flagged)) if flagged.any() else math.nan,
                     "recall": float(recall_score(wrong, flagged)), "f1": float(f1_score(wrong, flagged)),
                     "exact": int(np.array_equal(flagged, wrong)),
                     "auroc": float(roc_auc_score(wrong, score)), "ap": float(average_precision_score(wrong, score)),
                     "flagged": " ".join(r.id for r, f in zip(study.recordings, flagged) if f),
                     "fit_seconds": time.perf_counter() - started})
    return rows


def run_recorded_detection(studies: Sequence[RecordedStudy], methods: Sequence[str]) -> list[dict[str, Any]]:
    """Every activity and every method on it: the rows of ``results.csv``."""
    methods = check_methods(methods)
    return [row for study in studies for row in activity_rows(study, methods)]


def pooled(studies: Sequence[RecordedStudy], rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per method, the activities summed (see the module docstring); ``recall_<kind>`` for every
    kind of mistake the wrong recordings are labelled with (``<kind>-only`` for those with that one alone)."""
    by_activity = {s.activity: s for s in studies}
    out = []
    for method in dict.fromkeys(r["method"] for r in rows):
        chosen = [r for r in rows if r["method"] == method]
        counts = {"tp": 0, "fp": 0, "fn": 0}
        kinds: dict[str, list[bool]] = {}
        for row in chosen:
            flagged = set(row["flagged"].split())
            for recording in by_activity[row["activity"]].recordings:
                hit = recording.id in flagged
                if hit or recording.wrong:
                    counts["tp" if recording.wrong and hit else "fp" if hit else "fn"] += 1
                if recording.wrong:
                    for kind in recording.kinds:
                        kinds.setdefault(kind, []).append(hit)
                    if len(recording.kinds) == 1:
                        kinds.setdefault(f"{recording.kinds[0]}-only", []).append(hit)
        tp, fp, fn = counts["tp"], counts["fp"], counts["fn"]
        precision = tp / (tp + fp) if tp + fp else math.nan
        recall = tp / (tp + fn) if tp + fn else math.nan
        out.append({"method": method, "activities": len(chosen), "precision": precision, "recall": recall,
                    "f1": 2 * tp / (2 * tp + fp + fn) if tp + fp + fn else math.nan,
                    **{f"mean_{m}": float(np.mean([r[m] for r in chosen])) for m in ("auroc", "ap", "f1", "exact")},
                    **{f"recall_{kind}": f"{sum(hits)}/{len(hits)}" for kind, hits in sorted(kinds.items())}})
    return out


def pooled_table(summary: Sequence[dict[str, Any]]) -> str:
    """The pooled summary as aligned text, one line per method."""
    kinds = sorted({key for row in summary for key in row if key.startswith("recall_")})
    head = f"{'method':<14} {'prec':>5} {'rec':>5} {'F1':>5} | {'AUROC':>5} {'AP':>5} {'F1':>5} {'exact':>5} | "
    lines = [head + " ".join(f"{k[7:]:>12}" for k in kinds)]
    for row in summary:
        lines.append(f"{row['method']:<14} {row['precision']:5.2f} {row['recall']:5.2f} {row['f1']:5.2f} | "
                     f"{row['mean_auroc']:5.2f} {row['mean_ap']:5.2f} {row['mean_f1']:5.2f} {row['mean_exact']:5.2f} | "
                     + " ".join(f"{row.get(k, ''):>12}" for k in kinds))
    return "\n".join(lines)


def detect_activity(study: RecordedStudy, n_trusted: int | str) -> dict[str, Any]:
    """The default detector on one activity's recordings, the labels never looked at: M =
    ``n_trusted`` or ``"auto"``. Per recording its verdict (``trusted``, ``flagged`` or ``unsure``),
    score (larger: more suspect), the step that makes it wrong (by name; ``None``: it only ends
    wrong) and the rules it breaks that every trusted one keeps."""
    from learners import wrong_steps
    from teabot.run.learning import describe_rule

    demos = study.arrays()
    learner = new_learner("default", study.n_steps, n_trusted, 0).fit(demos)
    weights = np.asarray(learner.weights_, dtype=float)
    named = wrong_steps(demos, weights, study.n_steps)
    unsure = set(learner.unsure_)
    recordings = []
    for d, recording in enumerate(study.recordings):
        verdict = "flagged" if weights[d] < 0.5 else "unsure" if d in unsure else "trusted"
        at = named[d]
        recordings.append({
            "id": recording.id, "verdict": verdict, "weight": float(weights[d]), "score": float(learner.scores_[d]),
            "wrong_step": None if at is None else {"index": int(at), "step": recording.steps[at] if at < len(
                recording.steps) else None},
            "reasons": [describe_rule(learner.rules_[r], study.step_names, study.step_names)
                        for r in learner.reasons_[d]]})
    return {"activity": study.activity, "n_recordings": len(demos), "n_steps": study.n_steps,
            "n_trusted": float(weights.sum()), "reading": learner.reading_, "recordings": recordings}
