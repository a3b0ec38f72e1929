"""Detection by the robust-imitation peers against R-MaxEnt on tea studies (a measurement, not the experiment).

For each kind ("missing", "cold"), spread ("random", "systematic") and number of adversaries
k in 6, 12, 17, 24, on 8 studies (seeds 1000 ...; 3 participants × 12 trials, D = 36), every
learner is fitted on the demonstrations (participants as ILEED's demonstrators); a
demonstration is flagged when its weight is below 0.5. Printed per cell: the mean F1 of the
flags against the labels and, in brackets, the mean ROC AUC of the weights (how well their
order separates adversaries, whatever the threshold). The learners with an M are given
M = D − k; all log-linear ones use R-MaxEnt's tea set-up (idle steps skipped, termination
modelled), the peers on ``--features`` (R-MaxEnt on its default, precedence features).

    .venv/bin/python scripts/peers_detection.py [--seeds 8] [--features precedence|state-action]
"""

from __future__ import annotations

import argparse
import time
from typing import Any, Callable

import numpy as np
from sklearn.metrics import f1_score, roc_auc_score

import learners
from tasks import ACTIONS, generate_study
from teabot.run.learning import TRUST_THRESHOLD, demo_arrays, make_learner

KINDS = ("missing", "cold")
SPREADS = ("random", "systematic")
KS = (6, 12, 17, 24)
D = 36
TEA = dict(skip_idle_steps=True, model_termination=True)


FEATURES = {"precedence": learners.PrecedenceFeatures, "state-action": learners.StateActionFeatures}
PEER_FEATURES = ["precedence"]


def _features() -> Any:
    return FEATURES[PEER_FEATURES[0]](len(ACTIONS))


LEARNERS: dict[str, Callable[[int, int], Any]] = {
    "rmaxent (M)": lambda m, seed: make_learner("rmaxent", n_trusted=m, seed=seed),
    "ileed": lambda m, seed: learners.ILEED(_features(), random_state=seed, **TEA),
    "mixture (M)": lambda m, seed: learners.ExpertAdversaryEM(_features(), n_trusted=m, random_state=seed, **TEA),
    "mixture (auto)": lambda m, seed: learners.ExpertAdversaryEM(_features(), random_state=seed, **TEA),
    "segments": lambda m, seed: learners.SegmentFilter(_features(), random_state=seed, **TEA),
    "trimmed (M)": lambda m, seed: learners.TrimmedBC(_features(), n_trusted=m, random_state=seed, **TEA),
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=8)
    parser.add_argument("--features", choices=sorted(FEATURES), default="precedence",
                        help="the peers' feature map (R-MaxEnt keeps its tea default)")
    args = parser.parse_args()
    seeds = range(1000, 1000 + args.seeds)
    PEER_FEATURES[0] = args.features
    print(f"peers on {args.features} features")
    started = time.perf_counter()
    seconds = {name: 0.0 for name in LEARNERS}
    for kind in KINDS:
        for spread in SPREADS:
            print(f"\n{kind}, {spread}: mean F1 of flags (weight < {TRUST_THRESHOLD}) [mean ROC AUC], {len(seeds)} seeds")
            print(f"{'learner':16s}" + "".join(f"{'k = ' + str(k):>16s}" for k in KS))
            cells: dict[str, list[str]] = {name: [] for name in LEARNERS}
            for k in KS:
                scores: dict[str, list[tuple[float, float]]] = {name: [] for name in LEARNERS}
                for seed in seeds:
                    demos = generate_study(participants=3, trials=12, adversarial=k, kind=kind, spread=spread,
                                           seed=seed)
                    arrays, groups = demo_arrays(demos), [d.participant for d in demos]
                    labels = np.array([d.label == "adversarial" for d in demos])
                    for name, make in LEARNERS.items():
                        learner = make(D - k, seed).fit(arrays, groups)
                        seconds[name] += learner.fit_seconds_
                        weights = learner.weights_
                        scores[name].append((f1_score(labels, weights < TRUST_THRESHOLD, zero_division=0),
                                             roc_auc_score(labels, -weights)))
                for name in LEARNERS:
                    f1, auc = np.mean(scores[name], axis=0)
                    cells[name].append(f"{f1:.2f} [{auc:.2f}]")
            for name in LEARNERS:
                print(f"{name:16s}" + "".join(f"{cell:>16s}" for cell in cells[name]))
    print("\nfit seconds in all: " + ", ".join(f"{name} {s:.1f}" for name, s in seconds.items())
          + f"; wall {time.perf_counter() - started:.0f} s")


if __name__ == "__main__":
    main()
