"""Benchmark the environments of teabot.envs against TeaEnv driven directly, in the same run.

- **control level**: the servo commands of a clean tea's primitives (recorded once, the first
  ``--ticks`` ticks: the kettle switched, the teabag carried, the water poured) are replayed
  from the same seed three ways: ``TeaEnv`` directly (write ``data.ctrl``, the grasp rule of
  :mod:`teabot.envs.hand` that the same physics needs, ``env.step(5)``, ``env.state()`` for the
  reward), the dm_env (``dm.control_environment().step``) and the Gymnasium env
  (``gym.make("teabot/TeaControl-v0").step``, with gymnasium's checker wrappers). Rate: steps
  (control ticks) per second.
- **task level**: the oracle's six primitives, ``env.execute(action)`` on ``TeaEnv`` against
  ``gym.make("teabot/Tea-v0").step(index)``. Rate: primitives per second.

The ways alternate within each of ``--repeats`` runs (load changes hit all of them); the
script prints medians per wall-clock second and per CPU second of this process, and the ratio
wrapper / direct (1.0: no cost; the target is >= 0.9).

    nice -n 10 .venv/bin/python scripts/bench_envs.py [--ticks 1500] [--repeats 5] [--task-repeats 3]
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Callable

import gymnasium as gym
import numpy as np

import teabot  # noqa: F401 - registers the ids
from tasks.task import ACTION_INDEX
from teabot import TeaEnv
from teabot.envs import dm
from teabot.envs.hand import GraspRule
from teabot.envs.scripted import script_episode

ORACLE = ("switch_kettle", "add_teabag", "add_water", "add_milk", "add_sugar", "stir")
SEED = 0


def timed(run: Callable[[], int]) -> tuple[float, float]:
    """(steps per wall second, steps per CPU second) of ``run`` (which returns its step count)."""
    wall, cpu = time.perf_counter(), time.process_time()
    steps = run()
    return steps / (time.perf_counter() - wall), steps / (time.process_time() - cpu)


def control_runs(commands: np.ndarray) -> dict[str, Callable[[], int]]:
    tea = TeaEnv(seed=SEED)
    rule = GraspRule(tea.model)
    dm_env = dm.control_environment(seed=SEED)
    gym_env = gym.make("teabot/TeaControl-v0")

    def direct() -> int:
        tea.reset(SEED)
        rule.reset()
        for command in commands:
            rule.before_tick(tea.data, command)
            tea.data.ctrl[:] = command
            tea.step(tea.steps_per_tick)
            rule.after_tick(tea.data)
            tea.state()
        return len(commands)

    def dm_loop() -> int:
        dm_env.task.next_seed = SEED
        dm_env.reset()
        for command in commands:
            dm_env.step(command)
        return len(commands)

    def gym_loop() -> int:
        gym_env.reset(seed=SEED)
        for command in commands:
            gym_env.step(command)
        return len(commands)

    return {"TeaEnv direct": direct, "dm_env": dm_loop, "gymnasium": gym_loop}


def task_runs() -> dict[str, Callable[[], int]]:
    tea = TeaEnv(seed=SEED)
    gym_env = gym.make("teabot/Tea-v0")

    def direct() -> int:
        tea.reset(SEED)
        for action in ORACLE:
            tea.execute(action)
        return len(ORACLE)

    def gym_loop() -> int:
        gym_env.reset(seed=SEED)
        for action in ORACLE:
            gym_env.step(ACTION_INDEX[action])
        return len(ORACLE)

    return {"TeaEnv direct": direct, "gymnasium": gym_loop}


def bench(title: str, runs: dict[str, Callable[[], int]], repeats: int, unit: str) -> None:
    samples: dict[str, list[tuple[float, float]]] = {name: [] for name in runs}
    for repeat in range(repeats):
        order = list(runs) if repeat % 2 == 0 else list(reversed(runs))
        for name in order:
            samples[name].append(timed(runs[name]))
    print(f"{title} ({repeats} runs, medians; {unit})")
    base = [statistics.median(s[i] for s in samples["TeaEnv direct"]) for i in (0, 1)]
    for name, values in samples.items():
        wall, cpu = (statistics.median(s[i] for s in values) for i in (0, 1))
        print(f"  {name:14s} {wall:9.1f} per wall s {cpu:9.1f} per CPU s   ratio to direct {wall / base[0]:.3f} wall, {cpu / base[1]:.3f} CPU")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--ticks", type=int, default=1500, help="control ticks replayed per run (default 1500: 30 s)")
    parser.add_argument("--repeats", type=int, default=5, help="runs of the control level (default 5)")
    parser.add_argument("--task-repeats", type=int, default=3, help="runs of the task level (default 3)")
    args = parser.parse_args()
    commands = script_episode(ORACLE, seed=SEED).commands[: args.ticks]
    bench(f"control level: {len(commands)} ticks of a clean tea", control_runs(commands), args.repeats, "control ticks")
    bench("task level: the oracle's 6 primitives", task_runs(), args.task_repeats, "primitives")


if __name__ == "__main__":
    main()
