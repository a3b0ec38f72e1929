"""Fit time of R-MaxEnt's two solvers against the number of demonstrations D.

The 36-demonstration study (3 participants × 12 trials, 6 adversarial) is tiled to
D = 36, 360, 3 600 and 36 000 demonstrations (M = 5D/6 trusted). For each D and each of two
set-ups — ``fig2``: the paper's problem exactly (per-action TPG features fitted once,
every step counted) and ``default``: the teabot default (precedence features rebuilt
from the weights, hesitations skipped, termination modelled) — it prints the median fit
time of the fast solver and of SLSQP over repeats, their ratio measured in the same run,
both objectives, and the fast solver's time per demonstration (constant or falling: at
most linear growth), then the targets of issue #11 against what was measured: D = 36 in
≤ 20 ms, D = 3 600 in ≤ 1 s, SLSQP at least 20× slower from D = 360 on, and the fast
objective never above SLSQP's on the paper's set-up.

SLSQP runs up to D = 360, and beyond only when the previous D's time grown with the cube
of D (its dense QP over K + D variables) predicts it finishes within a minute; otherwise its
column says "skipped".

    .venv/bin/python scripts/bench_learners.py [--sizes 36,360,3600,36000] [--repeats 5]
"""

from __future__ import annotations

import argparse
import statistics
import time

from tasks import generate_study
from teabot.run.learning import demo_arrays, make_learner

SQP_BUDGET_S = 60.0
TARGET_MS = {36: 20.0, 3600: 1000.0}
TARGET_RATIO, TARGET_RATIO_FROM = 20.0, 360
SQP_ALWAYS_UP_TO = 360
SETUPS = {
    "fig2": {"features": "tpg", "refit_features": False},
    "default": {"features": "precedence"},
}


def fit_times(demos: list, n_trusted: float, solver: str, options: dict, repeats: int) -> tuple[float, float]:
    """Median wall time of ``repeats`` fits and the objective reached."""
    times, objective = [], float("nan")
    for _ in range(repeats):
        learner = make_learner("rmaxent", n_trusted=n_trusted, solver=solver, **options)
        started = time.perf_counter()
        learner.fit(demos)
        times.append(time.perf_counter() - started)
        objective = learner.objective_
    return statistics.median(times), objective


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="36,360,3600,36000", help="comma-separated D, multiples of 36")
    parser.add_argument("--repeats", type=int, default=5, help="repeats per measurement at D <= 360 (default 5; "
                                                                "4x + 1 at D = 36, where a fit takes milliseconds); "
                                                                "3 above, 1 at 36 000")
    args = parser.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    study = demo_arrays(generate_study(adversarial=6, seed=0))
    print(f"{'setup':<8} {'D':>6} {'fast ms':>10} {'ms/demo':>8} {'SLSQP ms':>10} {'SLSQP/fast':>10} "
          f"{'obj fast':>10} {'obj SLSQP':>10}")
    checks: list[str] = []
    for name, options in SETUPS.items():
        previous: tuple[int, float] | None = None
        for size in sizes:
            demos = study * (size // len(study))
            n_trusted = size * 5 / 6
            repeats = (4 * args.repeats + 1 if size <= 36 else args.repeats) if size <= 360 else (
                3 if size < 36_000 else 1)
            fast_s, fast_obj = fit_times(demos, n_trusted, "fast", options, repeats)
            sqp = "skipped"
            predicted = None if previous is None else previous[1] * (size / previous[0]) ** 3
            if size <= SQP_ALWAYS_UP_TO or predicted is None or predicted < SQP_BUDGET_S:
                sqp_s, sqp_obj = fit_times(demos, n_trusted, "sqp", options, repeats if size <= 36 else 1)
                previous = (size, sqp_s)
                sqp = f"{1000 * sqp_s:>10.1f} {sqp_s / fast_s:>10.1f} {fast_obj:>10.5f} {sqp_obj:>10.5f}"
                if size >= TARGET_RATIO_FROM:
                    checks.append(_check(f"{name} D = {size}: SLSQP/fast {sqp_s / fast_s:.0f}x >= {TARGET_RATIO:.0f}x",
                                         sqp_s / fast_s >= TARGET_RATIO))
                if name == "fig2":
                    checks.append(_check(f"{name} D = {size}: fast objective {fast_obj:.9f} <= SLSQP's {sqp_obj:.9f}",
                                         fast_obj <= sqp_obj + 1e-9))
            else:
                sqp = f"{'skipped':>10} {'':>10} {fast_obj:>10.5f} {'':>10}"
            print(f"{name:<8} {size:>6} {1000 * fast_s:>10.1f} {1000 * fast_s / size:>8.3f} {sqp}", flush=True)
            if size in TARGET_MS:
                checks.append(_check(f"{name} D = {size}: fast {1000 * fast_s:.1f} ms <= {TARGET_MS[size]:.0f} ms",
                                     1000 * fast_s <= TARGET_MS[size]))
    print("\ntargets (issue #11):")
    for line in checks:
        print(f"  {line}")


def _check(what: str, holds: bool) -> str:
    return f"{'ok  ' if holds else 'MISS'} {what}"


if __name__ == "__main__":
    main()
