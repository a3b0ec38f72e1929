"""Benchmark a full tea episode on the simulated YuMi: speed, success, control overhead.

For each seed a fresh ``TeaEnv`` runs the six actions of a correct order with the motion
noise of ``--noise``. Every control tick is logged (servo targets, grasp welds and their
poses, gripper force limits, sleep policies): afterwards the same motion is replayed on a
fresh scene of the same seed with nothing but ``mujoco.mj_step`` — the physics cost of
exactly this episode without IK, primitives, heater, readout or observers. Printed:

- the median wall time of an episode and its simulated duration;
- the success rate (every action ok and the final state [1,1,1,1,1,1]);
- the median real-time factor (simulated s / wall s, and per CPU second of this process,
  which other work on a shared machine disturbs less);
- the median ratio of the episode's time to the raw replay's (control overhead; 1.0
  would mean the control costs nothing), by wall clock and by CPU time.

    .venv/bin/python scripts/bench_episode.py [--seeds 5] [--noise 1.0] [--no-sleep]
"""

from __future__ import annotations

import argparse
from statistics import median
import time
from dataclasses import dataclass, field

import mujoco
import numpy as np

from tasks.task import TEA_MADE
from teabot import TeaEnv
from teabot.primitives import Robot
from teabot.primitives.noise import DEFAULT_NOISE_SCALE

EPISODE = ("switch_kettle", "add_teabag", "add_water", "add_milk", "add_sugar", "stir")


@dataclass
class TickLog:
    """What the controller set at each control tick: enough to replay the physics."""

    ctrl: list[np.ndarray] = field(default_factory=list)
    eq_active: list[np.ndarray] = field(default_factory=list)
    eq_data: list[np.ndarray] = field(default_factory=list)
    forcerange: list[np.ndarray] = field(default_factory=list)
    sleep_policy: list[np.ndarray] = field(default_factory=list)

    def __call__(self, env: TeaEnv) -> None:
        self.ctrl.append(env.data.ctrl.copy())
        self.eq_active.append(env.data.eq_active.copy())
        self.eq_data.append(env.model.eq_data.copy())
        self.forcerange.append(env.model.actuator_forcerange.copy())
        self.sleep_policy.append(env.model.tree_sleep_policy.copy())


@dataclass(frozen=True)
class Timing:
    wall: float  # s
    cpu: float  # s of this process's CPU time

    @classmethod
    def since(cls, wall_start: float, cpu_start: float) -> Timing:
        return cls(time.perf_counter() - wall_start, time.process_time() - cpu_start)


def replay(seed: int, sleep: bool, log: TickLog) -> tuple[Timing, np.ndarray]:
    """Time of raw ``mj_step`` for the logged episode, on a fresh scene of ``seed``, and the
    final ``qpos`` (to check that the replay reproduced the episode)."""
    env = TeaEnv(seed=seed, sleep=sleep)
    model, data, steps = env.model, env.data, env.steps_per_tick
    wall_start, cpu_start = time.perf_counter(), time.process_time()
    for ctrl, active, eq_data, forcerange, policy in zip(
        log.ctrl, log.eq_active, log.eq_data, log.forcerange, log.sleep_policy
    ):
        data.ctrl[:] = ctrl
        data.eq_active[:] = active
        model.eq_data[:] = eq_data
        model.actuator_forcerange[:] = forcerange
        model.tree_sleep_policy[:] = policy
        mujoco.mj_step(model, data, nstep=steps)
    return Timing.since(wall_start, cpu_start), data.qpos.copy()


def run(seed: int, noise: float, sleep: bool) -> tuple[bool, float, Timing, Timing]:
    """(success, simulated s, episode time, raw replay time) of one episode."""
    env = TeaEnv(seed=seed, sleep=sleep)
    log = TickLog()
    env.add_observer(log)
    wall_start, cpu_start = time.perf_counter(), time.process_time()
    robot = Robot(env)
    outcomes = [robot.execute(action, noise=noise) for action in EPISODE]
    episode = Timing.since(wall_start, cpu_start)
    success = all(outcome.ok for outcome in outcomes) and env.state() == TEA_MADE
    raw, replay_qpos = replay(seed, sleep, log)
    divergence = float(np.max(np.abs(replay_qpos - env.data.qpos)))
    if divergence > 1e-3:
        print(f"  warning: the replay of seed {seed} diverged by {divergence:.3g} in qpos")
    return success, env.sim_time, episode, raw


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5, help="episodes, seeds 0 .. N-1 (default: 5)")
    parser.add_argument("--noise", type=float, default=DEFAULT_NOISE_SCALE, help="motion noise scale (default: 1)")
    parser.add_argument("--sleep", action=argparse.BooleanOptionalAction, default=True,
                        help="MuJoCo's sleeping islands (default: on)")
    args = parser.parse_args()
    if args.seeds < 1 or not args.noise >= 0:
        parser.error("--seeds must be >= 1 and --noise >= 0")
    rows = []
    for seed in range(args.seeds):
        success, sim, episode, raw = run(seed, args.noise, args.sleep)
        rows.append((success, sim, episode, raw))
        print(f"seed {seed}: {'ok  ' if success else 'FAIL'} {sim:6.1f} s simulated in {episode.wall:5.2f} s wall "
              f"({sim / episode.wall:5.1f}x real time; {sim / episode.cpu:5.1f}x per CPU s), raw mj_step replay "
              f"{raw.wall:5.2f} s, ratio {episode.wall / raw.wall:.2f} wall, {episode.cpu / raw.cpu:.2f} CPU")
    successes, sims, episodes, raws = zip(*rows)

    print(f"{args.seeds} episodes {' -> '.join(EPISODE)}, noise {args.noise:g}, sleep {'on' if args.sleep else 'off'}")
    print(f"median wall time {median([e.wall for e in episodes]):.2f} s for {median(sims):.1f} simulated s")
    print(f"success rate {100.0 * sum(successes) / len(successes):.0f} %")
    print(f"median real-time factor {median([s / e.wall for s, e in zip(sims, episodes)]):.1f}x wall, "
          f"{median([s / e.cpu for s, e in zip(sims, episodes)]):.1f}x per CPU s")
    print(f"median episode / raw mj_step replay of the same motion: "
          f"{median([e.wall / r.wall for e, r in zip(episodes, raws)]):.2f} wall, "
          f"{median([e.cpu / r.cpu for e, r in zip(episodes, raws)]):.2f} CPU")


if __name__ == "__main__":
    main()
