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
- **vectorised** (``--vector``): for N = 1, 2, 4 (``--num-envs``), ``gym.make_vec`` in both
  modes (``sync``: the sub-envs stepped one after another in this process; ``async``: one
  worker process each) against N single envs (``gym.make``) stepped one after another, the
  same control ticks (``--vector-ticks``) sent to every sub-env, sub-env i seeded ``SEED + i``.
  Rate: sub-env steps (control ticks) per wall-clock second (N per vector step; the workers'
  CPU time is not this process's, so no CPU figure), and the ratio to N single envs. With
  ``--vector-task``, the same at the task level (the oracle's six primitives).

Within each of ``--repeats`` runs the ways are interleaved step by step (each advances its own
environment through the same steps, the order rotating, every step timed on its own), so
that the load of other work on a shared machine hits them alike. The script prints medians
per wall-clock second and per CPU second of this process, and the ratio wrapper / direct
(1.0: no cost; the target is >= 0.9).

    nice -n 10 .venv/bin/python scripts/bench_envs.py [--ticks 1500] [--repeats 5] [--task-repeats 3]
    .venv/bin/python scripts/bench_envs.py --vector-only [--num-envs 1 2 4] [--vector-ticks 300] [--vector-task]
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
from teabot.primitives import Robot
from teabot.envs import dm
from teabot.envs.hand import GraspRule
from teabot.envs.scripted import script_episode

ORACLE = ("switch_kettle", "add_teabag", "add_water", "add_milk", "add_sugar", "stir")
SEED = 0


Step = Callable[[int], None]  # performs step i of a run
Way = tuple[Callable[[], None], Step]  # (reset, step)


def control_ways(commands: np.ndarray) -> dict[str, Way]:
    tea = TeaEnv(seed=SEED)
    rule = GraspRule(tea.model)
    dm_env = dm.control_environment(seed=SEED)
    gym_env = gym.make("teabot/TeaControl-v0")

    def direct_reset() -> None:
        tea.reset(SEED)
        rule.reset()

    def direct_step(i: int) -> None:
        rule.before_tick(tea.data, commands[i])
        tea.data.ctrl[:] = commands[i]
        tea.step(tea.steps_per_tick)
        rule.after_tick(tea.data)
        tea.state()

    def dm_reset() -> None:
        dm_env.task.next_seed = SEED
        dm_env.reset()

    return {
        "TeaEnv direct": (direct_reset, direct_step),
        "dm_env": (dm_reset, lambda i: dm_env.step(commands[i])),
        "gymnasium": (lambda: gym_env.reset(seed=SEED), lambda i: gym_env.step(commands[i])),
    }


def task_ways() -> dict[str, Way]:
    tea = TeaEnv(seed=SEED)
    Robot(tea)  # tea.execute performs through it
    gym_env = gym.make("teabot/Tea-v0")
    return {
        "TeaEnv direct": (lambda: tea.reset(SEED), lambda i: tea.execute(ORACLE[i])),
        "gymnasium": (lambda: gym_env.reset(seed=SEED), lambda i: gym_env.step(ACTION_INDEX[ORACLE[i]])),
    }


def vector_ways(level: str, n: int, steps: list) -> tuple[dict[str, Way], list]:
    """N single envs stepped one after another, ``make_vec`` sync and async: each ``step(i)``
    sends ``steps[i]`` to all N sub-envs. Returns the ways and the environments to close."""
    env_id = "teabot/TeaControl-v0" if level == "control" else "teabot/Tea-v0"
    singles = [gym.make(env_id) for _ in range(n)]
    vecs = {mode: gym.make_vec(env_id, num_envs=n, vectorization_mode=mode) for mode in ("sync", "async")}
    batches = [np.stack([a] * n) for a in steps]

    def singles_reset() -> None:
        for k, env in enumerate(singles):
            env.reset(seed=SEED + k)

    def singles_step(i: int) -> None:
        for env in singles:
            _, _, terminated, truncated, _ = env.step(steps[i])
            if terminated or truncated:  # as the vector envs autoreset
                env.reset()

    ways: dict[str, Way] = {f"{n} x single": (singles_reset, singles_step)}
    for mode, vec in vecs.items():
        ways[f"make_vec {mode}"] = ((lambda v=vec: v.reset(seed=SEED)), (lambda i, v=vec: v.step(batches[i])))
    return ways, [*singles, *vecs.values()]


def bench_vector(level: str, sizes: list[int], steps: list, repeats: int, unit: str) -> None:
    print(f"vectorised, {level} level: {len(steps)} steps per sub-env per run ({repeats} runs, medians; "
          f"sub-env {unit} per wall-clock second; ratio to N single envs stepped in turn)")
    print(f"  {'N':>2s}  {'way':16s} {'per wall s':>10s} {'ratio':>6s}")
    for n in sizes:
        ways, envs = vector_ways(level, n, steps)
        try:
            samples = [one_run(ways, len(steps), run) for run in range(repeats)]
        finally:
            for env in envs:
                env.close()
        rates = {name: n * statistics.median(s[name][0] for s in samples) for name in ways}
        base = rates[f"{n} x single"]
        for name, rate in rates.items():
            print(f"  {n:2d}  {name:16s} {rate:10.1f} {rate / base:6.3f}")


def one_run(ways: dict[str, Way], steps: int, run: int) -> dict[str, tuple[float, float]]:
    """Every way through the same ``steps`` steps, interleaved step by step (the order rotates),
    each step timed on its own: a change of load hits all ways alike. Returns
    ``{way: (steps per wall s, steps per CPU s)}``."""
    names = list(ways)
    wall = dict.fromkeys(names, 0.0)
    cpu = dict.fromkeys(names, 0.0)
    for reset, _ in ways.values():
        reset()
    for i in range(steps):
        shift = (i + run) % len(names)
        for name in names[shift:] + names[:shift]:
            step = ways[name][1]
            w, c = time.perf_counter(), time.process_time()
            step(i)
            cpu[name] += time.process_time() - c
            wall[name] += time.perf_counter() - w
    return {name: (steps / wall[name], steps / cpu[name]) for name in names}


def bench(title: str, ways: dict[str, Way], steps: int, repeats: int, unit: str) -> None:
    samples = [one_run(ways, steps, run) for run in range(repeats)]
    print(f"{title} ({repeats} runs, medians; {unit} per second)")
    base = [statistics.median(s["TeaEnv direct"][k] for s in samples) for k in (0, 1)]
    for name in ways:
        wall, cpu = (statistics.median(s[name][k] for s in samples) for k in (0, 1))
        print(f"  {name:14s} {wall:9.1f} per wall s {cpu:9.1f} per CPU s   ratio to direct {wall / base[0]:.3f} wall, {cpu / base[1]:.3f} CPU")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--ticks", type=int, default=1500, help="control ticks replayed per run (default 1500: 30 s)")
    parser.add_argument("--repeats", type=int, default=5, help="runs of the control level (default 5)")
    parser.add_argument("--task-repeats", type=int, default=3, help="runs of the task level (default 3)")
    parser.add_argument("--vector", action="store_true", help="also benchmark gym.make_vec (sync, async) against N single envs")
    parser.add_argument("--vector-only", action="store_true", help="only the make_vec benchmark")
    parser.add_argument("--num-envs", type=int, nargs="+", default=[1, 2, 4], help="the N of make_vec (default 1 2 4)")
    parser.add_argument("--vector-ticks", type=int, default=300, help="control ticks per sub-env per run (default 300)")
    parser.add_argument("--vector-repeats", type=int, default=5, help="runs of each N at the control level (default 5)")
    parser.add_argument("--vector-task", action="store_true", help="make_vec at the task level too (the oracle's primitives)")
    parser.add_argument("--vector-task-repeats", type=int, default=3, help="runs of each N at the task level (default 3)")
    args = parser.parse_args()
    if min(args.num_envs) < 1 or min(args.ticks, args.vector_ticks, args.repeats, args.task_repeats, args.vector_repeats,
                                     args.vector_task_repeats) < 1:
        parser.error("--num-envs, --ticks, --vector-ticks and the repeats must be whole numbers >= 1")
    commands = script_episode(ORACLE, seed=SEED).commands
    if not args.vector_only:
        ticks = commands[: args.ticks]
        bench(f"control level: {len(ticks)} ticks of a clean tea", control_ways(ticks), len(ticks), args.repeats,
              "control ticks")
        bench("task level: the oracle's 6 primitives", task_ways(), len(ORACLE), args.task_repeats, "primitives")
    if args.vector or args.vector_only:
        bench_vector("control", args.num_envs, list(commands[: args.vector_ticks]), args.vector_repeats, "control ticks")
        if args.vector_task:
            bench_vector("task", args.num_envs, [np.int64(ACTION_INDEX[a]) for a in ORACLE], args.vector_task_repeats,
                         "primitives")


if __name__ == "__main__":
    main()
