"""Benchmark the tea scene's physics: how many simulated seconds per wall-clock second.

For each setting (MuJoCo sleeping on and off) the full scene (robot holding its pose,
props, 56 liquid particles) is reset and stepped for ``--seconds`` simulated seconds,
``--repeats`` times, two ways:

- raw: ``mujoco.mj_step`` in one call of ``--seconds / timestep`` steps (the physical limit);
- env: ``TeaEnv.step`` one control tick at a time, with ``state()`` read every tick (the
  heater, particle temperatures, stirring tracker and readout on top of the physics).

It prints the median real-time factor (simulated s / wall s) of each, and their ratio
(the control and readout overhead; 1.0 means none). On a machine shared with other work the
wall clock also counts the time the process waited for a core, so the same factors are
printed per second of this process's CPU time too (``time.process_time``).

    .venv/bin/python scripts/bench_sim.py [--seconds 10] [--repeats 5]
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Callable

import mujoco

from teabot import TeaEnv


Factors = tuple[float, float]  # (sim s / wall s, sim s / CPU s)


def _timed(run: Callable[[], None], seconds: float) -> Factors:
    wall, cpu = time.perf_counter(), time.process_time()
    run()
    return seconds / (time.perf_counter() - wall), seconds / (time.process_time() - cpu)


def raw_factors(env: TeaEnv, seconds: float) -> Factors:
    env.reset(seed=0)
    steps = round(seconds / env.model.opt.timestep)
    return _timed(lambda: mujoco.mj_step(env.model, env.data, nstep=steps), seconds)


def env_factors(env: TeaEnv, seconds: float) -> Factors:
    env.reset(seed=0)

    def run() -> None:
        for _ in range(round(seconds / env.control_dt)):
            env.step(env.steps_per_tick)
            env.state()

    return _timed(run, seconds)


def medians(samples: list[Factors]) -> Factors:
    return statistics.median(s[0] for s in samples), statistics.median(s[1] for s in samples)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="simulated seconds per repeat (default: 10)")
    parser.add_argument("--repeats", type=int, default=5, help="repeats per measurement (default: 5)")
    args = parser.parse_args()
    print(
        f"tea scene, {args.repeats} x {args.seconds:g} simulated s each: median real-time factor, "
        "sim s per wall s (per CPU s)"
    )
    for sleep in (True, False):
        env = TeaEnv(seed=0, sleep=sleep)
        # Alternate the two, so that a change of load on a shared machine hits both alike.
        pairs = [(raw_factors(env, args.seconds), env_factors(env, args.seconds)) for _ in range(args.repeats)]
        raw, full = medians([p[0] for p in pairs]), medians([p[1] for p in pairs])
        print(
            f"sleep {'on ' if sleep else 'off'}: raw mj_step {raw[0]:6.1f}x ({raw[1]:6.1f}x)   "
            f"env.step + state() {full[0]:6.1f}x ({full[1]:6.1f}x)   "
            f"overhead ratio {raw[0] / full[0]:.2f} ({raw[1] / full[1]:.2f})"
        )


if __name__ == "__main__":
    main()
