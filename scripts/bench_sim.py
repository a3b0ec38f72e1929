"""Benchmark the tea scene's physics: how many simulated seconds per wall-clock second.

For each setting (MuJoCo sleeping on and off) the full scene (robot holding its pose,
props, 56 liquid particles) is reset and stepped for ``--seconds`` simulated seconds,
``--repeats`` times, two ways:

- raw: ``mujoco.mj_step`` in one call of ``--seconds / timestep`` steps (the physical limit);
- env: ``TeaEnv.step`` one control tick at a time, with ``state()`` read every tick (the
  heater, particle temperatures, stirring tracker and readout on top of the physics).

It prints the median real-time factor (simulated s / wall s) of each, and their ratio
(the control and readout overhead; 1.0 means none).

    .venv/bin/python scripts/bench_sim.py [--seconds 10] [--repeats 5]
"""

from __future__ import annotations

import argparse
import statistics
import time

import mujoco

from teabot import TeaEnv


def raw_factor(env: TeaEnv, seconds: float) -> float:
    env.reset(seed=0)
    steps = round(seconds / env.model.opt.timestep)
    start = time.perf_counter()
    mujoco.mj_step(env.model, env.data, nstep=steps)
    return seconds / (time.perf_counter() - start)


def env_factor(env: TeaEnv, seconds: float) -> float:
    env.reset(seed=0)
    ticks = round(seconds / env.control_dt)
    start = time.perf_counter()
    for _ in range(ticks):
        env.step(env.steps_per_tick)
        env.state()
    return seconds / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="simulated seconds per repeat (default: 10)")
    parser.add_argument("--repeats", type=int, default=5, help="repeats per measurement (default: 5)")
    args = parser.parse_args()
    print(f"tea scene, {args.repeats} x {args.seconds:g} simulated s each, median real-time factor (sim s / wall s)")
    for sleep in (True, False):
        env = TeaEnv(seed=0, sleep=sleep)
        raw = statistics.median(raw_factor(env, args.seconds) for _ in range(args.repeats))
        full = statistics.median(env_factor(env, args.seconds) for _ in range(args.repeats))
        print(
            f"sleep {'on ' if sleep else 'off'}: raw mj_step {raw:7.1f}x   env.step + state() {full:7.1f}x   "
            f"overhead ratio {raw / full:.2f}"
        )


if __name__ == "__main__":
    main()
