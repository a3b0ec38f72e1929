"""The kettle's heating model on its own: latch, heat, boil, switch off, cool; particle temperatures."""

from __future__ import annotations

import math

import numpy as np
import pytest

from teabot.state.kettle import KettleHeater, ParticleTemperatures

DT = 0.02


def run(kettle: KettleHeater, seconds: float, depth: float = 0.0) -> None:
    for _ in range(round(seconds / DT)):
        kettle.update(depth, DT)


def test_a_press_past_the_latch_depth_heats_to_the_boil_then_switches_off() -> None:
    kettle = KettleHeater()
    run(kettle, 0.1, depth=0.004)
    assert not kettle.on_
    run(kettle, 0.1, depth=0.006)
    run(kettle, kettle.boil_time - 0.3)
    assert kettle.on_ and 80 < kettle.temperature_ < 100
    run(kettle, 0.5)
    assert not kettle.on_ and kettle.hot
    assert kettle.temperature_ == pytest.approx(100.0, abs=0.01)


def test_holding_the_button_down_does_not_restart_a_boiled_kettle() -> None:
    kettle = KettleHeater()
    run(kettle, kettle.boil_time + 1.0, depth=0.008)
    assert not kettle.on_
    run(kettle, 2.0, depth=0.008)
    assert not kettle.on_


def test_the_switch_latches_on_the_press_not_on_the_button_being_down() -> None:
    """The latch follows the button's rising edge: a button held down after the kettle switched
    itself off leaves it off while the water cools (a level-triggered latch would boil it again
    at once, holding it at 100 °C); releasing and pressing again switches it on."""
    kettle = KettleHeater()
    run(kettle, kettle.boil_time + 0.5, depth=0.008)  # pressed and held through the boil
    assert not kettle.on_ and kettle.temperature_ == pytest.approx(100.0, abs=0.05)
    run(kettle, 120.0, depth=0.008)  # still held down for two minutes
    assert not kettle.on_
    assert kettle.temperature_ == pytest.approx(20.0 + 80.0 * math.exp(-120.0 / kettle.cooling_time), abs=0.01)
    assert kettle.temperature_ < 98.0
    run(kettle, 0.1)  # released...
    run(kettle, DT, depth=0.006)  # ...and pressed again
    assert kettle.on_


def test_boiled_water_cools_by_newtons_law_and_stays_hot_for_minutes() -> None:
    kettle = KettleHeater()
    kettle.reset(temperature=100.0)
    run(kettle, 60.0)
    expected = 20.0 + 80.0 * math.exp(-60.0 / kettle.cooling_time)
    assert kettle.temperature_ == pytest.approx(expected, rel=1e-9)
    assert kettle.hot


def test_particles_follow_the_kettle_inside_and_cool_outside() -> None:
    particles = ParticleTemperatures(3)
    particles.update(np.array([True, True, False]), 100.0, DT)
    particles.update(np.array([True, False, False]), 100.0, 60.0)
    t = particles.temperatures_
    assert t[0] == 100.0 and t[2] == 20.0
    assert t[1] == pytest.approx(20.0 + 80.0 * math.exp(-60.0 / particles.cooling_time))
