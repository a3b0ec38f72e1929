"""Benchmark a full tea episode on the simulated YuMi: speed, success, control overhead.

For each seed a fresh ``TeaEnv`` runs the six actions of a correct order with the motion
noise of ``--noise``. Every control tick is logged (servo targets, grasp welds and their
poses, gripper force limits, sleep policies): afterwards the same motion is replayed on a
fresh scene of the same seed with nothing but ``mujoco.mj_step`` — the physics cost of
exactly this episode without IK, primitives, heater, readout or observers. Printed:

- the median wall time of an episode and its simulated duration;
- the success rate (every action ok and the final state [1,1,1,1,1,1]);
- the median real-time factor (simulated s / wall s);
- the median ratio of the episode's wall time to the raw replay's (control overhead;
  1.0 would mean the control costs nothing).

    .venv/bin/python scripts/bench_episode.py [--seeds 5] [--noise 1.0] [--no-sleep]
"""

from __future__ import annotations

import argparse
import statistics
import time
from dataclasses import dataclass, field

import mujoco
import numpy as np

from tasks.task import TEA_MADE
from teabot import TeaEnv
from teabot.noise import DEFAULT_NOISE_SCALE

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


def replay_seconds(seed: int, sleep: bool, log: TickLog) -> float:
    """Wall seconds of raw ``mj_step`` for the logged episode, on a fresh scene of ``seed``."""
    env = TeaEnv(seed=seed, sleep=sleep)
    model, data, steps = env.model, env.data, env.steps_per_tick
    start = time.perf_counter()
    for ctrl, active, eq_data, forcerange, policy in zip(
        log.ctrl, log.eq_active, log.eq_data, log.forcerange, log.sleep_policy
    ):
        data.ctrl[:] = ctrl
        data.eq_active[:] = active
        model.eq_data[:] = eq_data
        model.actuator_forcerange[:] = forcerange
        model.tree_sleep_policy[:] = policy
        mujoco.mj_step(model, data, nstep=steps)
    return time.perf_counter() - start


def run(seed: int, noise: float, sleep: bool) -> tuple[bool, float, float, float]:
    """(success, simulated s, wall s, raw replay wall s) of one episode."""
    env = TeaEnv(seed=seed, sleep=sleep)
    log = TickLog()
    env.add_observer(log)
    start = time.perf_counter()
    outcomes = [env.execute(action, noise=noise) for action in EPISODE]
    wall = time.perf_counter() - start
    success = all(outcome.ok for outcome in outcomes) and env.state() == TEA_MADE
    return success, env.sim_time, wall, replay_seconds(seed, sleep, log)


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
        success, sim, wall, raw = run(seed, args.noise, args.sleep)
        rows.append((success, sim, wall, raw))
        print(f"seed {seed}: {'ok  ' if success else 'FAIL'} {sim:6.1f} s simulated in {wall:5.2f} s wall "
              f"({sim / wall:5.1f}x real time), raw mj_step replay {raw:5.2f} s, ratio {wall / raw:.2f}")
    successes, sims, walls, raws = zip(*rows)
    print(f"{args.seeds} episodes {' -> '.join(EPISODE)}, noise {args.noise:g}, sleep {'on' if args.sleep else 'off'}")
    print(f"median wall time {statistics.median(walls):.2f} s for {statistics.median(sims):.1f} simulated s")
    print(f"success rate {100.0 * sum(successes) / len(successes):.0f} %")
    print(f"median real-time factor {statistics.median(s / w for s, w in zip(sims, walls)):.1f}x")
    print(f"median wall / raw mj_step (same motion, replayed) {statistics.median(w / r for w, r in zip(walls, raws)):.2f}")


if __name__ == "__main__":
    main()
