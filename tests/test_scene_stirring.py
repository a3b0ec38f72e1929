"""The stirring tracker on its own: angle around the axis, the full turn, the ingredient reset."""

from __future__ import annotations

import math

import pytest

from teabot.state.stirring import StirTracker


def circle(tracker: StirTracker, turns: float, radius: float = 0.015, steps_per_turn: int = 50, sign: int = 1) -> None:
    for i in range(round(turns * steps_per_turn) + 1):
        angle = sign * 2 * math.pi * i / steps_per_turn
        tracker.update((radius * math.cos(angle), radius * math.sin(angle), -0.02))


@pytest.mark.parametrize("sign", [1, -1])
def test_one_full_turn_either_way_stirs(sign: int) -> None:
    tracker = StirTracker()
    circle(tracker, 0.9, sign=sign)
    assert not tracker.stirred_
    circle(tracker, 0.2, sign=sign)
    assert tracker.stirred_


def test_back_and_forth_and_near_the_axis_do_not_count() -> None:
    tracker = StirTracker()
    for _ in range(10):
        circle(tracker, 0.4)
        circle(tracker, 0.4, sign=-1)
    circle(tracker, 3, radius=0.002)
    assert not tracker.stirred_


def test_leaving_the_cup_does_not_count_the_jump() -> None:
    tracker = StirTracker()
    circle(tracker, 0.5)
    tracker.update(None)
    tracker.update((0.015, 0.0, 0.0))
    assert tracker.angle_ == pytest.approx(math.pi, abs=1e-9)


def test_a_new_ingredient_clears_the_stir_but_a_returning_particle_does_not() -> None:
    tracker = StirTracker()
    tracker.note_contents((10, 0, 0, 0))
    circle(tracker, 1.1)
    assert tracker.stirred_
    tracker.note_contents((9, 0, 0, 0))
    tracker.note_contents((10, 0, 0, 0))
    assert tracker.stirred_
    tracker.note_contents((10, 0, 1, 0))
    assert not tracker.stirred_ and tracker.angle_ == 0.0
