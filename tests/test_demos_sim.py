"""The ``sim`` source: trials executed on an environment, states read from it, failures kept."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from tasks import TEA_MADE, Trial, plan_study, read_demos, transition, write_demos
from teabot.primitives.outcome import NOT_POURED, Outcome
from teabot.run.sim_demonstrations import failed_actions, record_demonstration, simulate_study


class ScriptedPhysics:
    """A stand-in environment: actions work as the symbolic model says, except those told to fail.

    It logs the state it is in whenever it is asked to act, so a test can compare what
    the recorder wrote with what the environment really was.
    """

    def __init__(self, failing: set[str] = frozenset()) -> None:
        self.bits = (0,) * 6
        self.failing = failing
        self.before_each: list[tuple[int, ...]] = []
        self.noise_seen: list[float | None] = []

    def state(self) -> tuple[int, ...]:
        return self.bits

    def water_temperature(self) -> float | None:
        return 85.0 if self.bits[1] else None

    def execute(self, action: str, noise: float | None = None) -> Outcome:
        self.before_each.append(self.bits)
        self.noise_seen.append(noise)
        before = self.bits
        if action not in self.failing:
            self.bits = transition(self.bits, action)
        ok = action not in self.failing
        return Outcome(ok, None if ok else NOT_POURED, before, self.bits, 1.5)


def first_trial(**study: Any) -> Trial:
    return plan_study(participants=1, trials=1, seed=3, **study)[0]


def test_recorded_states_are_the_environments_and_noise_is_the_participants() -> None:
    trial = first_trial(hesitation=0.3)
    env = ScriptedPhysics()
    demo = record_demonstration(env, trial)
    assert demo.states == tuple(env.before_each)
    assert demo.final_state == env.state() == TEA_MADE
    assert env.noise_seen == [trial.noise] * len(trial.actions)
    assert demo.actions == trial.actions and demo.source == "sim" and demo.label == "correct"
    assert demo.meta["water_temperature"] == 85.0 and demo.meta["planned_label"] == "correct"


def test_a_failed_primitive_is_recorded_as_what_happened_not_what_was_meant(tmp_path: Path) -> None:
    trial = first_trial()
    env = ScriptedPhysics(failing={"add_milk"})
    demo = record_demonstration(env, trial)
    milk = demo.actions.index("add_milk")
    assert demo.steps[milk + 1].state == demo.steps[milk].state  # the bit stayed 0
    assert demo.final_state[2] == 0
    assert demo.label == "adversarial" and demo.meta["planned_label"] == "correct"
    assert failed_actions([demo]) == [(trial.id, "add_milk", NOT_POURED)]
    path = tmp_path / "sim.jsonl"
    write_demos(path, [demo])
    assert read_demos(path) == [demo]


def test_simulate_study_gives_each_trial_a_fresh_environment_seeded_by_the_trial() -> None:
    plan = plan_study(participants=2, trials=2, adversarial=1, seed=5)
    seeds: list[int] = []

    def make_env(seed: int) -> ScriptedPhysics:
        seeds.append(seed)
        return ScriptedPhysics()

    done: list[str] = []
    demos = simulate_study(plan, make_env=make_env, on_done=lambda d: done.append(d.id))
    assert seeds == [t.seed for t in plan] and done == [t.id for t in plan]
    assert [d.label for d in demos] == [t.label for t in plan]


# -- the real simulator --------------------------------------------------------------------


class Spy:
    """Wraps a real environment and reads its state right after each primitive."""

    def __init__(self, env: Any) -> None:
        self.env = env
        self.after_each: list[tuple[int, ...]] = []

    def state(self) -> tuple[int, ...]:
        return self.env.state()

    def water_temperature(self) -> float | None:
        return self.env.water_temperature()

    def execute(self, action: str, noise: float | None = None) -> Any:
        outcome = self.env.execute(action, noise=noise)
        self.after_each.append(self.env.state())
        return outcome


def _move_body_far_away(env: Any, body: str) -> None:
    """Put a free-floating prop out of every arm's reach: on the floor, 1.5 m to the side."""
    import mujoco

    floor = mujoco.mj_name2id(env.model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    joint = env.model.body_jntadr[mujoco.mj_name2id(env.model, mujoco.mjtObj.mjOBJ_BODY, body)]
    address, dof = env.model.jnt_qposadr[joint], env.model.jnt_dofadr[joint]
    env.data.qpos[address : address + 3] = [1.5, 1.5, env.data.geom_xpos[floor][2] + 0.05]
    env.data.qvel[dof : dof + 6] = 0.0
    mujoco.mj_forward(env.model, env.data)


def test_a_short_demonstration_records_the_physics_and_a_failure_as_it_happened() -> None:
    from teabot.primitives import Robot
    from teabot.world.env import TeaEnv

    trial = dataclasses.replace(first_trial(), actions=("switch_kettle", "add_teabag"), label="adversarial")
    env = TeaEnv(seed=trial.seed)
    Robot(env)  # the spy's env.execute performs through it
    _move_body_far_away(env, "teabag")  # add_teabag cannot succeed now
    spy = Spy(env)
    demo = record_demonstration(spy, trial)
    assert list(demo.states[1:]) + [demo.final_state] == spy.after_each
    assert demo.states[0] == (0, 0, 0, 0, 0, 0)
    assert demo.final_state[4] == 0  # the teabag bit stayed 0, as the physics says
    teabag = demo.meta["outcomes"][1]
    assert teabag["action"] == "add_teabag" and teabag["ok"] is False and teabag["reason"] == "unreachable"
    assert demo.label == "adversarial" and demo.source == "sim"


def test_a_recorded_demonstration_leaves_one_complete_rrd_per_demonstration(tmp_path: Path) -> None:
    plan = [dataclasses.replace(t, actions=("do_nothing",)) for t in plan_study(participants=1, trials=2, seed=1)]
    demos = simulate_study(plan, record_dir=tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p1-t01.rrd", "p1-t02.rrd"]  # no .partial left
    rerun = Path(sys.executable).with_name("rerun")
    if rerun.exists():
        verified = subprocess.run([str(rerun), "rrd", "verify", *map(str, sorted(tmp_path.iterdir()))],
                                  capture_output=True, text=True, timeout=120)
        assert verified.returncode == 0, verified.stderr
    assert [d.final_state for d in demos] == [(0, 0, 0, 0, 0, 0)] * 2


@pytest.mark.slow
def test_simulated_study_trials_make_tea_or_miss_what_was_left_out(tmp_path: Path) -> None:
    plan = plan_study(participants=3, trials=1, adversarial=1, seed=0)
    demos = simulate_study(plan)
    for trial, demo in zip(plan, demos):
        if trial.label == "correct":
            assert demo.final_state == TEA_MADE and demo.label == "correct", failed_actions([demo])
        else:
            assert demo.label == "adversarial"
    write_demos(tmp_path / "sim.jsonl", demos)
    assert read_demos(tmp_path / "sim.jsonl") == demos
