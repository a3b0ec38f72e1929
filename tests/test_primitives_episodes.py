"""The seven primitives on the simulated YuMi: the physics, not bookkeeping, decides.

Fast: two correct orders under the default noise, each step checked against the symbolic
model; cold water; do_nothing; a jug out of reach; an empty jug; a sugar cube that stays.
Slow: all 24 correct orders, and 100 noisy seeds (success >= 99 %).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from tasks.task import INGREDIENT_ACTIONS, TEA_MADE, transition
from teabot.world.env import TeaEnv
from teabot.primitives import Robot
from teabot.primitives.noise import DEFAULT_NOISE_SCALE
from teabot.state.readout import particle_bodies

HOT_C = 90.0


def correct_orders() -> list[tuple[str, ...]]:
    """Every correct order: the kettle switched before water, the ingredients in any order, stir last."""
    orders = []
    for ingredients in itertools.permutations(INGREDIENT_ACTIONS):
        orders.append(("switch_kettle", *ingredients, "stir"))
    return orders


def run_episode(seed: int, actions: tuple[str, ...], noise: float = DEFAULT_NOISE_SCALE) -> tuple[TeaEnv, list]:
    env = TeaEnv(seed=seed)
    Robot(env)  # env.execute performs through it
    return env, [env.execute(action, noise=noise) for action in actions]


def assert_tea_made(env: TeaEnv, actions: tuple[str, ...], outcomes: list) -> None:
    for action, outcome in zip(actions, outcomes):
        assert outcome.ok, f"{action} failed: {outcome.reason}"
        # Each primitive sets its own bit and no other (an ingredient clears `stirred`).
        assert outcome.state_after == transition(outcome.state_before, action), action
        assert outcome.sim_time > 0
    assert env.state() == TEA_MADE
    assert env.water_temperature() is not None and env.water_temperature() >= HOT_C


@pytest.mark.parametrize(
    "seed, order",
    [
        (0, ("switch_kettle", "add_teabag", "add_water", "add_milk", "add_sugar", "stir")),
        (1, ("switch_kettle", "add_milk", "add_sugar", "add_water", "add_teabag", "stir")),
    ],
)
def test_a_correct_order_makes_hot_tea(seed: int, order: tuple[str, ...]) -> None:
    env, outcomes = run_episode(seed, order)
    assert_tea_made(env, order, outcomes)


def test_water_poured_before_the_boil_is_cold() -> None:
    env = TeaEnv(seed=2)
    Robot(env)  # env.execute performs through it
    outcome = env.execute("add_water", noise=DEFAULT_NOISE_SCALE)
    assert outcome.ok, outcome.reason
    assert outcome.state_after == (0, 1, 0, 0, 0, 0)
    assert env.water_temperature() < HOT_C


def test_do_nothing_changes_nothing() -> None:
    env = TeaEnv(seed=3)
    Robot(env)  # env.execute performs through it
    env.execute("do_nothing")  # the props settle on the table
    qpos = env.data.qpos.copy()
    outcome = env.execute("do_nothing", noise=DEFAULT_NOISE_SCALE)
    assert outcome.ok and outcome.state_after == outcome.state_before == (0, 0, 0, 0, 0, 0)
    assert outcome.sim_time == pytest.approx(1.0, abs=0.05)
    assert np.max(np.abs(env.data.qpos - qpos)) < 2e-3


def _shift_free_bodies(env: TeaEnv, bodies: list[str] | np.ndarray, offset: np.ndarray) -> None:
    for body in bodies:
        body_id = env.model.body(body).id if isinstance(body, str) else int(body)
        adr = env.model.jnt_qposadr[env.model.body_jntadr[body_id]]
        env.data.qpos[adr : adr + 3] += offset


def test_a_jug_out_of_reach_fails_and_pours_nothing() -> None:
    env = TeaEnv(seed=4)
    Robot(env)  # env.execute performs through it
    jug_and_milk = ["milk_jug", *particle_bodies(env.model, "milk_")]
    _shift_free_bodies(env, jug_and_milk, np.array([0.35, 0.30, 0.0]))  # on the table, 0.9 m from the shoulder
    env.step(50)
    outcome = env.execute("add_milk")
    assert not outcome.ok
    assert outcome.reason == "unreachable"  # the IK cannot get there: nothing moved towards it
    assert outcome.state_after[2] == 0


def test_an_empty_jug_pours_no_milk() -> None:
    env = TeaEnv(seed=5)
    Robot(env)  # env.execute performs through it
    milk = particle_bodies(env.model, "milk_")
    for i, particle in enumerate(milk):  # out of the jug, in a row at the far edge of the table
        adr = env.model.jnt_qposadr[env.model.body_jntadr[particle]]
        env.data.qpos[adr : adr + 3] = (0.75, -0.6 + 0.012 * i, 0.006)
    env.step(50)
    outcome = env.execute("add_milk")
    assert not outcome.ok and outcome.reason == "nothing_poured"  # the jug held nothing: its own reason
    assert outcome.state_after[2] == 0


def test_a_sugar_cube_let_go_in_the_cup_stays_there() -> None:
    env = TeaEnv(seed=6)
    Robot(env)  # env.execute performs through it
    outcome = env.execute("add_sugar", noise=DEFAULT_NOISE_SCALE)
    assert outcome.ok, outcome.reason
    welds = [e for e in range(env.model.neq) if env.model.equality(e).name.startswith("grasp_")]
    assert not env.data.eq_active[welds].any(), "no grasp weld may stay active after the release"
    env.execute("do_nothing")
    env.execute("do_nothing")
    assert env.state()[3] == 1


@pytest.mark.slow
@pytest.mark.parametrize("order", correct_orders())
def test_every_correct_order_makes_hot_tea(order: tuple[str, ...]) -> None:
    env, outcomes = run_episode(sum(map(ord, "".join(order))) % 1000, order)
    assert_tea_made(env, order, outcomes)


@pytest.mark.slow
def test_success_rate_over_100_noisy_seeds() -> None:
    orders = correct_orders()
    successes = 0
    for seed in range(100):
        order = orders[seed % len(orders)]
        env, outcomes = run_episode(seed, order)
        successes += all(o.ok for o in outcomes) and env.state() == TEA_MADE
    assert successes >= 99
