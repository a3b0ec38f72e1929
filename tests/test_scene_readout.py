"""The six bits follow the physics: things put in the cup, a pour, the switch, a stir.

Props are moved by driving their free joints (pose and matching velocity, step by step),
never by the robot and never by touching a flag: the readout must see it happen.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from teabot import TeaEnv
from teabot import props
from kinematic import UPRIGHT, Pose, drive, place, pour, water_in_kettle


@pytest.fixture(scope="module")
def shared_env() -> TeaEnv:
    return TeaEnv(seed=0)


@pytest.fixture()
def env(shared_env: TeaEnv) -> TeaEnv:
    shared_env.reset(seed=0)
    shared_env.step(seconds(shared_env, 0.3))  # let the particles settle
    return shared_env


def seconds(env: TeaEnv, duration: float) -> int:
    return round(duration / env.model.opt.timestep)


def press_switch(env: TeaEnv, force: float, duration: float = 0.3) -> float:
    """Push the kettle's button down with ``force`` N; return the deepest press (m)."""
    button = env.model.body("kettle_button").id
    adr = env.joint_qpos_address(props.KETTLE_BUTTON_JOINT)
    deepest = 0.0
    env.data.xfrc_applied[button, 2] = -force
    for _ in range(seconds(env, duration)):
        env.step(1)
        deepest = max(deepest, -float(env.data.qpos[adr]))
    env.data.xfrc_applied[button] = 0
    return deepest


def cup_point(env: TeaEnv, height: float, radius: float = 0.0, angle: float = 0.0) -> np.ndarray:
    """A point ``height`` above the cup's inner bottom, ``radius`` off its axis."""
    bottom, _ = env.site_pose(props.CUP_CENTER)
    return bottom + (radius * math.cos(angle), radius * math.sin(angle), height)


def test_teabag_in_the_cup_sets_only_cup_teabag(env: TeaEnv) -> None:
    place(env, "teabag", cup_point(env, 0.02))
    env.step(seconds(env, 1.0))
    assert env.state() == (0, 0, 0, 0, 1, 0)


def test_sugar_cube_in_the_cup_sets_only_cup_sugar(env: TeaEnv) -> None:
    place(env, "sugar_cube_1", cup_point(env, 0.03))
    env.step(seconds(env, 1.0))
    assert env.contents().sugar == 1
    assert env.state() == (0, 0, 0, 1, 0, 0)


@pytest.mark.parametrize("body", ["teabag", "sugar_cube_0"])
def test_a_drop_from_above_the_rim_lands_in_the_cup(env: TeaEnv, body: str) -> None:
    place(env, body, cup_point(env, 0.15))  # lands at about 1.7 m/s
    env.step(seconds(env, 1.0))
    assert sum(env.contents()) == 1
    assert env.body_pose(body)[0][2] > env.site_pose(props.CUP_CENTER)[0][2] - 0.001, "not through the bottom"


def test_things_next_to_the_cup_do_not_count(env: TeaEnv) -> None:
    cup, _ = env.body_pose("cup")
    place(env, "teabag", cup + (0.0, 0.08, 0.001))
    place(env, "sugar_cube_0", cup_point(env, props.CUP_INNER_HEIGHT + 0.02))  # above the rim
    env.step(1)
    assert env.state() == (0, 0, 0, 0, 0, 0)


@pytest.mark.parametrize(("container", "spout", "bit"), [("kettle", props.KETTLE_SPOUT, 1), ("milk_jug", props.MILK_JUG_SPOUT, 2)])
def test_tilting_a_container_over_the_cup_pours(env: TeaEnv, container: str, spout: str, bit: int) -> None:
    pour(env, container, spout, tilt_deg=20.0)  # well below the spout's 35° rise: nothing comes out
    assert env.contents() == (0, 0, 0, 0)
    env.reset(seed=0)
    env.step(seconds(env, 0.3))
    pour(env, container, spout)
    expected = [0] * 6
    expected[bit] = 1
    assert env.state() == tuple(expected)
    contents = env.contents()
    poured = contents.water if container == "kettle" else contents.milk
    assert poured >= 0.5 * (props.N_WATER if container == "kettle" else props.N_MILK)
    if container == "kettle":
        assert env.water_temperature() == pytest.approx(20.0, abs=0.5)  # cold: never switched on


def test_a_weak_press_does_not_switch_the_kettle_on(env: TeaEnv) -> None:
    deepest = press_switch(env, force=1.5)
    assert 0.001 < deepest < props.KETTLE_BUTTON_LATCH_DEPTH
    env.step(seconds(env, 1.0))
    assert not env.kettle.on_ and env.kettle.temperature_ == pytest.approx(20.0, abs=0.1)


def test_pressing_the_switch_boils_the_kettle_after_the_boil_time(env: TeaEnv) -> None:
    kettle_before, _ = env.body_pose("kettle")
    assert press_switch(env, force=6.0) >= props.KETTLE_BUTTON_LATCH_DEPTH
    pressed_at = env.sim_time
    assert np.linalg.norm(env.body_pose("kettle")[0] - kettle_before) < 0.002, "a press does not move the kettle"
    boil_time = env.kettle.boil_time
    env.step(seconds(env, boil_time - 0.5 - 0.3))
    assert env.kettle.on_ and env.state() == (0, 0, 0, 0, 0, 0)
    assert env.kettle.temperature_ < 90
    env.step(seconds(env, 1.0))
    assert env.state() == (1, 0, 0, 0, 0, 0)
    assert not env.kettle.on_, "the kettle switches itself off at the boil"
    assert env.sim_time - pressed_at > boil_time - 0.3
    assert env.kettle.temperature_ == pytest.approx(100.0, abs=0.1)
    assert abs(env.data.qpos[env.joint_qpos_address(props.KETTLE_BUTTON_JOINT)]) < 0.001, "button sprang back"
    assert np.allclose(env.water_temperatures.temperatures_[water_in_kettle(env)], 100.0, atol=0.1)
    # Poured after the boil, the water in the cup is hot.
    pour(env, "kettle", props.KETTLE_SPOUT)
    assert env.state() == (1, 1, 0, 0, 0, 0)
    assert env.water_temperature() > 95.0


def stir(env: TeaEnv, turns: float, period: float = 1.0) -> None:
    """Sweep the upright spoon's tip around the cup axis, 1.5 cm off it and 1 cm above the bottom."""
    centre = cup_point(env, 0.01)

    def pose_at(t: float) -> Pose:
        angle = 2 * math.pi * t / period
        return centre + (0.015 * math.cos(angle), 0.015 * math.sin(angle), 0.0), UPRIGHT

    drive(env, "spoon", pose_at, turns * period)


def test_stirring_sets_stirred_and_a_new_ingredient_clears_it(env: TeaEnv) -> None:
    stir(env, turns=0.6)
    assert env.state() == (0, 0, 0, 0, 0, 0)
    stir(env, turns=1.2)
    assert env.state() == (0, 0, 0, 0, 0, 1)
    place(env, "spoon", env.body_pose("spoon_holder")[0] + (0, 0, 0.0102))  # back in its holder
    env.step(seconds(env, 0.2))
    assert env.state() == (0, 0, 0, 0, 0, 1), "stirred stays set until something goes in"
    place(env, "sugar_cube_2", cup_point(env, 0.03))
    env.step(seconds(env, 0.6))
    assert env.state() == (0, 0, 0, 1, 0, 0)
    stir(env, turns=1.2)
    assert env.state() == (0, 0, 0, 1, 0, 1)


def test_moving_the_spoon_outside_the_cup_is_not_stirring(env: TeaEnv) -> None:
    cup, _ = env.body_pose("cup")
    above = cup + (0, 0, props.CUP_RIM_HEIGHT + 0.05)

    def pose_at(t: float) -> Pose:
        angle = 2 * math.pi * t
        return above + (0.015 * math.cos(angle), 0.015 * math.sin(angle), 0.0), UPRIGHT

    drive(env, "spoon", pose_at, 1.5)
    assert env.state() == (0, 0, 0, 0, 0, 0)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(5))
def test_tea_made_without_the_robot_reads_all_ones(shared_env: TeaEnv, seed: int) -> None:
    env = shared_env
    env.reset(seed=seed)
    env.step(seconds(env, 3.0))
    assert env.state() == (0, 0, 0, 0, 0, 0)
    press_switch(env, force=6.0)
    env.step(seconds(env, env.kettle.boil_time + 0.2))
    assert env.state() == (1, 0, 0, 0, 0, 0)
    pour(env, "kettle", props.KETTLE_SPOUT, put_back=True)
    pour(env, "milk_jug", props.MILK_JUG_SPOUT, put_back=True)
    place(env, "teabag", cup_point(env, 0.05))
    place(env, "sugar_cube_0", cup_point(env, 0.06, radius=0.015))
    env.step(seconds(env, 1.0))
    assert env.state() == (1, 1, 1, 1, 1, 0)
    stir(env, turns=1.3)
    assert env.state() == (1, 1, 1, 1, 1, 1)
    assert env.water_temperature() > 95.0


def test_the_ticks_batched_survey_agrees_with_the_volumes_one_by_one(env: TeaEnv) -> None:
    cup = env.site_pose("cup_center")[0]
    place(env, "teabag", cup + np.array([0.0, 0.0, 0.02]))
    model = env.model
    for body, offset in zip(env.readout.water, ([0.01, 0.0], [-0.01, 0.01], [0.0, -0.015])):
        joint = model.body_jntadr[body]  # the particles' free joints are unnamed
        adr, dof = model.jnt_qposadr[joint], model.jnt_dofadr[joint]
        env.data.qpos[adr : adr + 7] = np.r_[cup + np.array([*offset, 0.03]), UPRIGHT]
        env.data.qvel[dof : dof + 6] = 0
    env.step(seconds(env, 0.3))
    in_kettle, contents, tip = env.readout.survey(env.data)
    assert np.array_equal(in_kettle, water_in_kettle(env))
    assert contents == env.readout.contents(env.data)
    assert contents.water >= 3 and contents.teabag == 1 and not in_kettle.all()
    local = env.readout.cup.local(env.data, env.data.site_xpos[env.readout.spoon_tip])
    assert (tip is None) == (not env.readout.cup.holds(local)[0])
