"""How well R-MaxEnt's ``n_trusted="auto"`` estimates M on the tea study (issue #5).

For k = 0 (seeds 0..N0-1) and k = 3, 6, 9, 12, 15 adversaries of 36 (random and systematic
spreads, seeds 0..N-1), fits the default learner of ``teabot learn`` and prints, per row,
the detection precision and recall (flagged = weight < 0.5), the mean |M̂ − (36 − k)|, the
false alarms in all and the runs that have any, and the median fit time.

Two estimators are compared, interleaved on the same studies:

- ``current``: :class:`learners.RMaxEnt` as it is (trust every demonstration within
  ``auto_tolerance`` nats/step of the median score of the most consistent half);
- ``forward``: an experiment, not in the library — start from the same half, then admit
  every outside demonstration within the same tolerance of the trusted ones' typical score
  under the model refitted on the trusted ones (features included), until none is admitted.

    .venv/bin/python scripts/eval_auto_m.py [--clean-seeds 20] [--seeds 10] [--tolerance 0.6]
"""

from __future__ import annotations

import argparse
import math
import time
from typing import Any, Callable, Sequence

import numpy as np

import learners
from learners.rmaxent import count_within_tolerance
from learners.solvers import fit_lambda
from tasks import generate_study
from teabot.run.learning import demo_arrays, make_learner

N_DEMOS = 36
ADVERSARY_COUNTS = (3, 6, 9, 12, 15)


class ForwardGrowthRMaxEnt(learners.RMaxEnt):
    """R-MaxEnt whose ``"auto"`` M grows the trusted half forward (the experiment above)."""

    def _fit(self, demos: Sequence[Any]) -> None:
        if self.n_trusted != "auto":
            super()._fit(demos)
            return
        started = time.perf_counter()
        demos, stacked = self._prepare(demos)
        n_demos = stacked.n_demos
        build = self._builder(demos, stacked)
        rng = np.random.default_rng(self.random_state)
        core_size = math.ceil(n_demos / 2)
        core = self._solve(build, n_demos, core_size, rng)
        trusted, problem, lam = core.weights > 0.5, core.problem, core.lam
        while True:
            scores = problem.demo_loglik(lam)
            typical = np.median(np.sort(scores[trusted])[::-1][:core_size])
            admitted = ~trusted & (scores >= typical - self.auto_tolerance)
            if not admitted.any():
                break
            trusted |= admitted
            w = trusted.astype(float)
            problem, _ = build(w)
            lam, _ = fit_lambda(problem, w, w.sum(), self.alpha)
        n_trusted = float(trusted.sum())
        self._store(self._solve(build, n_demos, n_trusted, rng), n_trusted, started)


def current_learner(tolerance: float) -> Any:
    return make_learner("rmaxent", n_trusted="auto", auto_tolerance=tolerance)


def forward_learner(tolerance: float) -> Any:
    reference = current_learner(tolerance)
    return ForwardGrowthRMaxEnt(**reference.__dict__)


def studies(clean_seeds: int, seeds: int) -> list[tuple[str, int, list, np.ndarray]]:
    """(spread, k, demonstration arrays, which are adversarial) for every row of the table."""
    rows = []
    for seed in range(clean_seeds):
        rows.append(("none", 0, demo_arrays(generate_study(adversarial=0, seed=seed)), np.zeros(N_DEMOS, bool)))
    for spread in ("random", "systematic"):
        for k in ADVERSARY_COUNTS:
            for seed in range(seeds):
                study = generate_study(adversarial=k, seed=seed, spread=spread)
                rows.append((spread, k, demo_arrays(study), np.array([d.label == "adversarial" for d in study])))
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clean-seeds", type=int, default=20)
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--tolerance", type=float, default=0.6)
    args = parser.parse_args()
    estimators: dict[str, Callable[[float], Any]] = {"current": current_learner, "forward": forward_learner}
    tallies: dict[tuple[str, str, int], list[tuple[int, int, int, float, float]]] = {}
    for spread, k, demos, adversarial in studies(args.clean_seeds, args.seeds):
        for name, make in estimators.items():  # interleaved: load changes hit both
            model = make(args.tolerance).fit(demos)
            flagged = model.weights_ < 0.5
            tallies.setdefault((name, spread, k), []).append((
                int((flagged & adversarial).sum()), int(flagged.sum()), int(adversarial.sum()),
                abs(model.n_trusted_ - (N_DEMOS - k)), model.fit_seconds_))
    print(f"auto_tolerance = {args.tolerance}; flagged = weight < 0.5; precision = 1 when nothing is flagged")
    print(f"{'estimator':9s} {'spread':10s} {'k':>2s} {'runs':>4s} {'precision':>9s} {'recall':>6s} "
          f"{'|dM|':>5s} {'FP':>3s} {'runs w/ FP':>10s} {'fit ms':>6s}")
    for (name, spread, k), runs in sorted(tallies.items(), key=lambda item: (item[0][1] != "none", item[0][1],
                                                                               item[0][2], item[0][0])):
        hits, flags, wrong = (sum(r[i] for r in runs) for i in range(3))
        precision = hits / flags if flags else 1.0
        recall = f"{hits / wrong:6.3f}" if wrong else f"{'-':>6s}"
        print(f"{name:9s} {spread:10s} {k:2d} {len(runs):4d} {precision:9.3f} {recall} "
              f"{np.mean([r[3] for r in runs]):5.2f} {flags - hits:3d} {sum(r[1] > r[0] for r in runs):10d} "
              f"{1e3 * np.median([r[4] for r in runs]):6.1f}")


if __name__ == "__main__":
    main()
