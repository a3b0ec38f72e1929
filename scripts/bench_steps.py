"""Fit time and peak memory of the paper's set-up against the number of steps, sparse rows against dense.

The paper's learner (``RMaxEnt(TPGFeatures(n), detector="likelihood")``, M = D − k known) is
fitted on generated procedure studies (:func:`tasks.procedures.generate_procedure_study`:
n steps, D = 2n demonstrations, k = D/4 of them wrong, order mistakes) of n = 8, 12, 20 and 30
steps. Each fit runs twice in the same process: with the feature rows kept dense (the baseline:
:data:`learners.loglinear.SPARSE_MIN_ENTRIES` set out of reach) and as they are kept by default
(CSR once the rows are large and mostly zero). Printed per n: the median wall time over
``--repeats`` fits, the peak memory that Python's ``tracemalloc`` saw during one more fit (numpy
and scipy arrays included), the ratios dense / sparse, and whether both gave the same weights.

    .venv/bin/python scripts/bench_steps.py [--steps 8,12,20,30] [--repeats 3]
"""

from __future__ import annotations

import argparse
import statistics
import time
import tracemalloc
from typing import Any

import numpy as np

import learners
from learners import loglinear
from tasks.procedures import ProcedureStudyDesign, generate_procedure_study


def paper_learner(n_steps: int, n_trusted: int, seed: int) -> Any:
    """The paper's set-up, as ``teabot experiment procedures`` builds its ``paper`` method."""
    return learners.RMaxEnt(learners.TPGFeatures(n_steps), n_trusted=n_trusted, detector="likelihood",
                            random_state=seed)


def measure(demos: list, n_steps: int, n_trusted: int, seed: int, repeats: int) -> tuple[float, float, np.ndarray]:
    """Median seconds of ``repeats`` fits, the peak traced MiB of one more, and its weights."""
    times = []
    for _ in range(repeats):
        learner = paper_learner(n_steps, n_trusted, seed)
        started = time.perf_counter()
        learner.fit(demos)
        times.append(time.perf_counter() - started)
    tracemalloc.start()
    learner = paper_learner(n_steps, n_trusted, seed)
    learner.fit(demos)
    peak = tracemalloc.get_traced_memory()[1] / 2 ** 20
    tracemalloc.stop()
    return statistics.median(times), peak, np.asarray(learner.weights_)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", default="8,12,20,30", help="comma-separated numbers of steps (5 ... 30)")
    parser.add_argument("--repeats", type=int, default=3, help="timed fits per measurement (default 3)")
    parser.add_argument("--seed", type=int, default=11000, help="the studies' seed (default 11000)")
    args = parser.parse_args()
    sparse_min_entries = loglinear.SPARSE_MIN_ENTRIES
    print(f"{'n':>3} {'D':>4} {'dense s':>8} {'sparse s':>9} {'time x':>7} {'dense MiB':>10} {'sparse MiB':>11} "
          f"{'memory x':>9} {'same weights':>13}")
    for n_steps in (int(s) for s in args.steps.split(",")):
        n_demos = 2 * n_steps
        n_wrong = n_demos // 4
        study = generate_procedure_study(ProcedureStudyDesign(
            n_steps=n_steps, n_demos=n_demos, n_wrong=n_wrong, mistakes=("early", "late", "swap"), seed=args.seed))
        demos = study.arrays()
        try:
            loglinear.SPARSE_MIN_ENTRIES = np.iinfo(np.int64).max  # the baseline: dense rows
            dense_s, dense_mib, dense_w = measure(demos, n_steps, n_demos - n_wrong, args.seed, args.repeats)
        finally:
            loglinear.SPARSE_MIN_ENTRIES = sparse_min_entries
        sparse_s, sparse_mib, sparse_w = measure(demos, n_steps, n_demos - n_wrong, args.seed, args.repeats)
        print(f"{n_steps:>3} {n_demos:>4} {dense_s:>8.2f} {sparse_s:>9.2f} {dense_s / sparse_s:>7.1f} "
              f"{dense_mib:>10.0f} {sparse_mib:>11.0f} {dense_mib / sparse_mib:>9.1f} "
              f"{str(bool(np.array_equal(dense_w, sparse_w))):>13}")


if __name__ == "__main__":
    main()
