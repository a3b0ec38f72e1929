"""How a sweep's robot cells scale: cells per second and speed-up at 1, 2, ... N local workers,
and Ray's overhead against the process pool on the same machine, measured in one run.

A robot cell is one demonstration performed by the simulated YuMi (what ``--source sim``
spends its time on: :func:`teabot.experiments.robot_loop.perform_trial`, a full tea, about
50 simulated seconds). The same ``--cells`` trials run at each worker count through
:func:`teabot.experiments.cells.run_cells` (nothing is cached: every cell performs its
trial); the pool's time includes starting its processes, Ray's excludes ``ray.init``
(printed apart) but includes its workers' first imports. Medians over ``--repeats``.

Targets (issue #13): speed-up >= 0.9 N at N workers for robot cells, Ray within 10 % of the
pool. On a machine shared with other work neither can be met honestly — the speed-up is
bounded by the cores nobody else is using — so the load average is printed beside them.

    .venv/bin/python scripts/bench_sweep.py [--cells 4] [--workers 1,2] [--repeats 1] [--no-ray]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time


def _time_cells(engine: object, trials: list, repeats: int) -> float:
    from teabot.experiments.cells import Cell, run_cells
    from teabot.experiments.robot_loop import code_version, perform_trial

    seconds = []
    cells = [Cell(("demo", i), (trial, code_version())) for i, trial in enumerate(trials)]
    for _ in range(repeats):
        started = time.perf_counter()
        run_cells(perform_trial, cells, engine)  # nothing cached: every cell performs its trial
        seconds.append(time.perf_counter() - started)
    return statistics.median(seconds)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", type=int, default=4, help="robot cells per measurement (default 4)")
    parser.add_argument("--workers", default=None, help="comma-separated worker counts (default 1 ... cores)")
    parser.add_argument("--repeats", type=int, default=1, help="measurements per configuration (median; default 1)")
    parser.add_argument("--no-ray", action="store_true", help="skip the Ray measurement")
    parser.add_argument("--no-nice", action="store_true", help="run at normal priority (default: nice 10)")
    args = parser.parse_args()
    if not args.no_nice:
        os.nice(10)
    from tasks import plan_study
    from teabot.experiments.cells import Engine, default_workers

    counts = [int(n) for n in args.workers.split(",")] if args.workers else list(range(1, default_workers() + 1))
    trials = plan_study(3, 12, seed=0, hesitation=0.2)[:args.cells]
    print(f"{args.cells} robot cells (full teas), {default_workers()} cores, load average "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())} at the start")
    pool: dict[int, float] = {}
    for n in counts:
        pool[n] = _time_cells(Engine("pool" if n > 1 else "serial", n), trials, args.repeats)
        rate = args.cells / pool[n]
        print(f"  {n} worker(s): {pool[n]:7.2f} s, {rate:.3f} cells/s, speed-up {pool[counts[0]] / pool[n] * counts[0]:.2f}"
              f" (target >= {0.9 * n:.1f})")
    if not args.no_ray:
        import ray

        n = counts[-1]
        started = time.perf_counter()
        engine = Engine("ray", n)
        engine.check_ray()  # ray.init: a local instance of n CPUs
        init = time.perf_counter() - started
        ray_seconds = _time_cells(engine, trials, args.repeats)
        ray.shutdown()
        print(f"  Ray, {n} CPUs: {ray_seconds:7.2f} s ({args.cells / ray_seconds:.3f} cells/s; ray.init {init:.1f} s "
              f"apart), {100 * (ray_seconds / pool[n] - 1):+.1f} % against the pool of {n} (target within 10 %)")
    print(f"load average at the end {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
