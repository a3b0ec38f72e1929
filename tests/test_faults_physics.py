"""Physical faults, each outcome checked against what the physics shows (part of #17).

Empty containers, a cup or kettle knocked over, a NaN servo target and random actions: an
outcome is ``ok`` only when the physics shows the action done, and a failure names what the
physics shows (``nothing_poured``, ``kettle_empty``, ``knocked_over``, ``unstable``) — never
``ok`` by bookkeeping, never ``timeout`` for a cup on its side.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from tasks.task import ACTION_BIT, ACTIONS, BIT_INDEX
from teabot.primitives import Robot
from teabot.primitives.outcome import REASONS
from teabot.primitives.pour import where_the_liquid_is
from teabot.primitives.sanity import FALLEN_TILT, STANDING, tilt, warning_counts
from teabot.run.closed_loop import ClosedLoopExecutor
from teabot.state.readout import particle_bodies
from teabot.world.env import TeaEnv


def knock_over(env: TeaEnv, body: str, axis: tuple[float, float, float] = (1.0, 0.0, 0.0)) -> None:
    """Lay ``body`` on its side (a quarter turn about ``axis``) and let it settle."""
    adr = int(env.model.jnt_qposadr[env.model.body(body).jntadr[0]])
    turn, turned = np.zeros(4), np.zeros(4)
    mujoco.mju_axisAngle2Quat(turn, np.asarray(axis), math.pi / 2)
    mujoco.mju_mulQuat(turned, turn, env.data.qpos[adr + 3 : adr + 7].copy())
    env.data.qpos[adr + 3 : adr + 7] = turned
    env.data.qpos[adr + 2] += 0.06
    mujoco.mj_forward(env.model, env.data)
    env.step(500)
    assert tilt(env, body) > FALLEN_TILT


def empty_kettle(env: TeaEnv) -> None:
    """Every water particle out of the kettle, in a row at the far edge of the table."""
    for i, particle in enumerate(particle_bodies(env.model, "water_")):
        adr = env.model.jnt_qposadr[env.model.body_jntadr[particle]]
        env.data.qpos[adr : adr + 3] = (0.75, -0.6 + 0.012 * i, 0.006)
    env.step(50)


def test_a_second_pour_from_an_emptied_kettle_is_nothing_poured_though_the_bit_is_set() -> None:
    env = TeaEnv(seed=0)
    Robot(env)  # env.execute performs through it
    assert env.execute("switch_kettle").ok and env.execute("add_water").ok
    in_cup, in_kettle = (int(mask.sum()) for mask in where_the_liquid_is(env, "kettle"))
    assert in_kettle < env.readout.min_water  # the first pour left less than a pour moves
    outcome = env.execute("add_water")
    assert outcome.state_before[BIT_INDEX["cup_water"]] == 1  # the bit was already 1: checked all the same
    assert not outcome.ok and outcome.reason == "nothing_poured"
    assert f"the kettle held {in_kettle} water" in outcome.detail  # what the physics held, counted
    assert int(where_the_liquid_is(env, "kettle")[0].sum()) - in_cup < env.readout.min_water


def test_an_empty_kettle_switched_on_heats_nothing() -> None:
    env = TeaEnv(seed=1)
    Robot(env)  # env.execute performs through it
    empty_kettle(env)
    outcome = env.execute("switch_kettle")
    assert not outcome.ok and outcome.reason == "kettle_empty"
    assert env.state()[BIT_INDEX["water_hot"]] == 0 and not env.kettle.on_
    assert env.kettle.temperature_ < 25.0  # the guard kept the heater off: the physics shows no hot water
    assert outcome.sim_time < 15.0  # no wait for a boil that cannot come


def test_a_kettle_that_runs_dry_while_heating_switches_off() -> None:
    env = TeaEnv(seed=2)
    Robot(env)  # env.execute performs through it
    env.kettle.on_ = True  # as if switched on
    empty_kettle(env)
    env.step(100)
    assert not env.kettle.on_ and not env.kettle.hot


@pytest.mark.parametrize("body, action", [("cup", "add_water"), ("cup", "add_sugar"), ("cup", "stir"),
                                          ("kettle", "switch_kettle"), ("kettle", "add_water"),
                                          ("milk_jug", "add_milk")])
def test_an_action_whose_prop_lies_on_its_side_says_so_and_does_not_push_into_it(body: str, action: str) -> None:
    env = TeaEnv(seed=3)
    Robot(env)  # env.execute performs through it
    knock_over(env, body, (1.0, 0.0, 0.0) if body == "cup" else (0.0, 1.0, 0.0))
    where = env.data.body(body).xpos.copy()
    outcome = env.execute(action)
    assert not outcome.ok and outcome.reason == "knocked_over", outcome
    assert f"the {body.replace('_', ' ')} (tilted" in outcome.detail and f"before {action} began" in outcome.detail
    assert outcome.sim_time == 0.0 and np.allclose(env.data.body(body).xpos, where)  # nothing moved
    assert env.execute("do_nothing").ok  # an action that needs no prop still runs


def test_an_action_that_knocks_the_cup_over_has_failed_whatever_it_reported(monkeypatch: pytest.MonkeyPatch) -> None:
    """A primitive that shoves the cup over (a torque on it, through the physics): the outcome is
    ``knocked_over``, naming the cup and what the primitive itself reported."""
    import teabot.primitives as primitives

    def shove_the_cup(hand: object) -> None:
        env = hand.env  # type: ignore[attr-defined]
        cup = env.model.body("cup").id
        env.data.xfrc_applied[cup, 3:] = (0.0, 2.0, 0.0)
        env.step(100)
        env.data.xfrc_applied[cup] = 0.0
        env.step(250)

    monkeypatch.setitem(primitives.PRIMITIVES, "add_sugar", ("l", shove_the_cup))
    env = TeaEnv(seed=5)
    Robot(env)  # env.execute performs through it
    outcome = env.execute("add_sugar")
    assert tilt(env, "cup") > FALLEN_TILT  # the physics shows it on its side
    assert not outcome.ok and outcome.reason == "knocked_over", outcome
    assert outcome.detail.startswith("the cup (tilted") and "after add_sugar; the action reported not_in_cup" in outcome.detail


def test_a_nan_servo_target_fails_the_action_as_unstable_before_it_moves_and_ends_the_loop() -> None:
    env = TeaEnv(seed=4)
    Robot(env)  # env.execute performs through it
    env.data.ctrl[0] = float("nan")
    outcome = env.execute("switch_kettle")
    assert not outcome.ok and outcome.reason == "unstable" and outcome.detail.startswith("ctrl[0] is nan")
    assert outcome.sim_time == 0.0
    episode = ClosedLoopExecutor(lambda state: "switch_kettle").run(env)
    assert episode.stop_reason.startswith("unstable: the simulation warned during switch_kettle")
    assert len(episode.steps) == 1 and not episode.success


def test_mujoco_warnings_during_an_action_fail_it_as_unstable() -> None:
    """A velocity blown up mid-action (MuJoCo warns mjWARN_BADQACC or _BADQVEL and resets the state):
    whatever the primitive then reports, the outcome is ``unstable``, naming the warning."""
    env = TeaEnv(seed=4)
    Robot(env)  # env.execute performs through it
    cube = env.joint_dof_address(env.model.joint(env.model.body("sugar_cube_0").jntadr[0]).name)

    def blow_up(env: TeaEnv) -> None:
        if 0.3 < env.sim_time < 0.33:
            env.data.qvel[cube] = 1e12

    env.add_observer(blow_up)
    outcome = env.execute("do_nothing")
    assert not outcome.ok and outcome.reason == "unstable" and "mjWARN_BADQ" in outcome.detail  # ACC or VEL
    assert warning_counts(env).sum() > 0  # what MuJoCo itself counted


def _random_actions(n: int, seed: int) -> None:
    """``n`` random actions with noise on one scene: every outcome agrees with the physics."""
    rng = np.random.default_rng(seed)
    env = TeaEnv(seed=seed)
    Robot(env)  # env.execute performs through it
    for action in rng.choice(ACTIONS, size=n):
        warnings = warning_counts(env)
        outcome = env.execute(str(action), noise=1.0)
        assert outcome.state_after == env.state()  # the outcome's state is the physics' own
        assert outcome.reason is None or outcome.reason in REASONS
        if outcome.ok and action in ACTION_BIT:
            assert outcome.state_after[ACTION_BIT[action]] == 1, outcome
        raised = bool((warning_counts(env) - warnings).any())
        assert raised == (outcome.reason == "unstable"), outcome  # MuJoCo stays quiet unless the outcome says so
        if outcome.reason == "knocked_over":
            assert any(tilt(env, name) > FALLEN_TILT for name in STANDING)
        if outcome.reason == "kettle_empty":
            assert not env.kettle.on_ and not env.kettle_holds_water


def test_random_actions_agree_with_the_physics() -> None:
    _random_actions(8, seed=11)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [12, 13, 14])
def test_thirty_random_actions_agree_with_the_physics(seed: int) -> None:
    _random_actions(30, seed)


def lay_down(env: TeaEnv, body: str, where: tuple[float, float]) -> None:
    """Take ``body`` out of wherever it stands and lay it on the table at ``where``, on its side
    (its z axis horizontal), and let it settle: the physics, not a flag, has it lying."""
    adr = int(env.model.jnt_qposadr[env.model.body(body).jntadr[0]])
    quat = np.zeros(4)
    mujoco.mju_axisAngle2Quat(quat, np.array([0.0, 1.0, 0.0]), math.pi / 2)
    env.data.qpos[adr : adr + 3] = (*where, 0.03)
    env.data.qpos[adr + 3 : adr + 7] = quat
    env.data.qvel[env.model.jnt_dofadr[env.model.body(body).jntadr[0]] :][:6] = 0.0
    mujoco.mj_forward(env.model, env.data)
    env.step(500)
    assert tilt(env, body) > FALLEN_TILT


def test_a_spoon_lying_down_is_knocked_over_not_a_failed_grasp() -> None:
    """A spoon that lies on the table (not in its holder) cannot be taken by its handle from above:
    ``stir`` says the spoon lies on its side, read off its tilt, before it moves, and the closed
    loop reports that instead of ``grasp_failed`` (#26 item 3)."""
    env = TeaEnv(seed=3)
    Robot(env)  # env.execute performs through it
    lay_down(env, "spoon", (0.22, 0.22))
    where = env.data.body("spoon").xpos.copy()
    outcome = env.execute("stir")
    assert not outcome.ok and outcome.reason == "knocked_over", outcome
    assert outcome.detail.startswith("the spoon (tilted") and "before stir began" in outcome.detail, outcome
    assert outcome.sim_time == 0.0 and np.allclose(env.data.body("spoon").xpos, where)  # nothing moved
    episode = ClosedLoopExecutor(lambda state: "stir", max_attempts=2).run(env)
    assert [step.outcome.reason for step in episode.steps] == ["knocked_over"] * 2, episode.steps
    assert episode.stop_reason.startswith("gave up: stir tried 2 times") and "(knocked_over)" in episode.stop_reason
    assert not episode.success


def test_an_arm_pinned_by_a_contact_it_cannot_leave_is_stuck_and_the_loop_stops_on_it() -> None:
    """``stuck`` out of the physics (#26 item 4): the left arm's motors lose their torque (0.5 N m
    at each joint, the servo's force range) and its gravity compensation, as a drive fault
    would; it sinks under its own weight against the robot's body and cannot get off it. The
    action fails, the recovery cannot bring the arm back, the outcome is ``stuck`` naming the
    contacts, and the closed loop stops on it at once; every contact it names is in
    ``data.contact`` now."""
    from teabot.robot.model import ArmIndex
    from teabot.robot.motion.collisions import CollisionMonitor

    env = TeaEnv(seed=0)
    Robot(env)  # env.execute performs through it
    model = env.model
    for actuator in ArmIndex.from_model(model, "l").actuators:
        model.actuator_forcelimited[actuator] = 1
        model.actuator_forcerange[actuator] = (-0.5, 0.5)
    for body in range(model.nbody):
        name = model.body(body).name
        if name.endswith("_l") and ("link" in name or "gripper" in name):
            model.body_gravcomp[body] = 0.0
    episode = ClosedLoopExecutor(lambda state: "add_milk").run(env)
    assert len(episode.steps) == 1 and episode.steps[0].outcome.reason == "stuck", episode.steps
    assert episode.stop_reason.startswith("stuck: add_milk failed and the robot could not recover"), episode.stop_reason
    named = episode.stop_reason.split("in contact: ", 1)[1].rstrip(")").split(", ")
    assert named and all(" touches " in pair for pair in named), episode.stop_reason
    monitor = CollisionMonitor(model)
    now = {frozenset(monitor.describe(pair).split(" touches ")) for pair in monitor.contacts(env.data)}
    assert {frozenset(pair.split(" touches ")) for pair in named} <= now, (named, now)
    assert any(pair.split(" touches ")[0].endswith("_l") or pair.split(" touches ")[1].endswith("_l") for pair in named)
    assert not episode.success
