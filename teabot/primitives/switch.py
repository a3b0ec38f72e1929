"""``switch_kettle``: press the kettle's button with the fingertips, wait for the boil.

The right hand closes its fingers into a flat pad, comes down over the button
(``kettle_switch``: the top face's centre, z the press direction) and pushes it
towards ``PRESS_DEPTH``, beyond the end stop (8 mm; the latch is at 5 mm), at a gentle
speed — the end stop halts the push, the arm's servo compliance keeps it a firm press —
then lifts off. Like a person who sees the kettle's light stay off, it presses again if
the switch did not latch (``PRESSES`` tries), and returns to the work pose. The aim is ``AIM_OUTWARD`` off the
button's centre, away from the kettle, so that the 22 mm pad keeps clear of the lid's rim.
The kettle's heater, not the primitive, decides whether the press switched it on: the
primitive waits, bounded, until the physics reports ``water_hot``. An empty kettle's
dry-boil guard keeps the switch from latching: ``kettle_empty``, without the wait.
"""

from __future__ import annotations

import numpy as np

from tasks.task import BIT_INDEX
from teabot.primitives.outcome import KETTLE_EMPTY, TIMEOUT
from teabot.props import KETTLE, KETTLE_SWITCH
from teabot.primitives.hand import (
    CLOSED,
    GENTLE,
    ActionFailed,
    Hand,
    approach,
    body_pose,
    go_home,
    raised,
    site_pose,
    start_at_work,
    with_translation,
)

PAD_OVERHANG = 0.0057  # m the finger pads reach beyond the TCP (pad tip 0.1357 m, TCP 0.13 m up the gripper)
PRESS_DEPTH = 0.011  # m below the button's rest position (3 mm beyond its end stop)
PRESSES = 2
AIM_OUTWARD = 0.004  # m
BOIL_POLL = 0.1  # s between readings of the state while waiting
BOIL_MARGIN = 3.0  # the wait is bounded by this many nominal boil times


def switch_kettle(hand: Hand) -> None:
    """Press the switch, return to the work pose and wait for the boil (at most
    ``BOIL_MARGIN`` times the kettle's nominal boil time, else :data:`TIMEOUT`)."""
    start_at_work(hand)
    hand.set_gap(CLOSED)
    button = site_pose(hand.env, KETTLE_SWITCH)
    press = button.rotation().as_matrix()[:, 2]
    outward = button.translation() - body_pose(hand.env, KETTLE.name).translation()
    outward[2] = 0.0
    outward /= np.linalg.norm(outward)
    touch = button.translation() + AIM_OUTWARD * outward - PAD_OVERHANG * press
    goal = approach(hand, with_translation(button, touch), clearance=0.03)
    for _ in range(PRESSES):
        hand.push(with_translation(goal, goal.translation() + PRESS_DEPTH * press), GENTLE)
        hand.move(raised(goal, 0.03), GENTLE)
        if hand.env.kettle.on_ or hand.env.kettle.hot:
            break
    go_home(hand)
    if not (hand.env.kettle.on_ or hand.env.kettle.hot) and not hand.env.kettle_holds_water:
        raise ActionFailed(KETTLE_EMPTY, "the switch did not latch: the kettle holds no water to heat")
    deadline = hand.env.sim_time + BOIL_MARGIN * hand.env.kettle.boil_time
    while not hand.env.state()[BIT_INDEX["water_hot"]]:
        if hand.env.sim_time >= deadline:
            raise ActionFailed(TIMEOUT)
        hand.wait(BOIL_POLL)
