"""Benchmark: how long the paper's 36-demonstration symbolic study takes to make, write and read.

Prints the median (and min/max) over repeats of: scripting the plan, generating the
symbolic demonstrations (plan included), writing the ``teabot-demo/1`` file and reading
it back strictly. Run: ``.venv/bin/python scripts/bench_demos.py [--repeats N]``.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path
from typing import Callable

from tasks import generate_study, plan_study, read_demos, write_demos

STUDY = {"participants": 3, "trials": 12, "adversarial": 12, "spread": "random"}


def timed(work: Callable[[int], object], repeats: int) -> list[float]:
    seconds = []
    for seed in range(repeats):
        started = time.perf_counter()
        work(seed)
        seconds.append(time.perf_counter() - started)
    return seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=30)
    repeats = parser.parse_args().repeats
    generate_study(**STUDY)  # warm-up: imports, first allocations
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "study.jsonl"
        demos = generate_study(**STUDY)
        write_demos(path, demos)
        rows = {
            "plan (36 trials)": timed(lambda seed: plan_study(**STUDY, seed=seed), repeats),
            "generate (36 symbolic demos)": timed(lambda seed: generate_study(**STUDY, seed=seed), repeats),
            "write_demos": timed(lambda seed: write_demos(path, demos), repeats),
            "read_demos (strict)": timed(lambda seed: read_demos(path), repeats),
        }
        size = path.stat().st_size
    print(f"{repeats} repeats, {STUDY}; file {size / 1024:.1f} KiB")
    for name, seconds in rows.items():
        ms = [1000 * s for s in seconds]
        print(f"  {name:<30} median {statistics.median(ms):7.2f} ms   (min {min(ms):.2f}, max {max(ms):.2f})")


if __name__ == "__main__":
    main()
