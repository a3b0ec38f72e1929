"""``stir``: take the spoon from its holder, stir the cup, put the spoon back.

The hand takes the spoon's handle from above, draws it straight up out of the holder,
carries it over the cup with its tip ``TIP_CLEARANCE`` above the rim, dips the tip to
``TIP_DEPTH`` above the inner bottom and moves it round the cup's axis on a circle of
radius ``STIR_RADIUS`` for ``TURNS`` turns (the readout counts one; each waypoint placed
from the cup's current pose), then lifts it out,
carries it back over the holder and lowers it in where it was taken. The circle is
followed through ``POINTS_PER_TURN`` waypoints (a polygon inscribed in it).
"""

from __future__ import annotations

import math

import mink
import numpy as np

from teabot.primitives.outcome import NOT_PUT_BACK
from teabot.props import CUP_CENTER, SPOON, SPOON_TIP
from teabot.primitives.hand import (
    ActionFailed,
    Hand,
    cup_rim,
    go_home,
    pick,
    put_back,
    release,
    site_pose,
    start_at_work,
    transport,
    with_translation,
)

GRASP_GAP = 0.024  # m around the 8 mm handle
DRAW_OUT = 0.11  # m the spoon rises to leave its holder (tube top 0.08 m, tip at 0.01 m)
TIP_CLEARANCE = 0.025  # m of the tip above the rim while carried over the cup
# m of the tip above the cup's inner bottom while stirring: inside the cup, above the
# particles (the readout counts a splashed particle landing back as more liquid, which
# clears `stirred`).
TIP_DEPTH = 0.035
STIR_RADIUS = 0.016  # m: inside the 36 mm inner radius with the bowl's 7.5 mm half width to spare
TURNS = 2.0  # the readout needs one; the teabag in the way can hold the spoon back a little
POINTS_PER_TURN = 8
STIR_SPEED = 0.12  # m/s
PUT_BACK_TOLERANCE = 0.015  # m of the spoon tip from where it was taken
RETRY_GRASP_SHIFT = 0.004  # m along the handle (the grasp site's z), per retry variant (Hand.vary)


def stir(hand: Hand) -> None:
    """Take the spoon, stir the cup for ``TURNS`` turns, put the spoon back in its holder."""
    start_at_work(hand)
    env = hand.env
    original = pick(hand, SPOON.name, SPOON.grasp, GRASP_GAP, shift=(0.0, 0.0, hand.vary(RETRY_GRASP_SHIFT)),
                    hover=DRAW_OUT)
    tip = original.inverse() @ site_pose(env, SPOON_TIP)  # the tip in the spoon's frame

    def spoon_with_tip_at(point: np.ndarray) -> mink.SE3:
        return with_translation(original, point - original.rotation().apply(tip.translation()))

    tip_start = site_pose(env, SPOON_TIP).translation()
    transport(hand, spoon_with_tip_at(tip_start + [0.0, 0.0, DRAW_OUT]))
    rim = cup_rim(env)
    above_cup = rim + np.array([0.0, 0.0, TIP_CLEARANCE])
    transport(hand, spoon_with_tip_at(above_cup))
    phase = hand.noise.angle(0.0)
    for k in range(int(math.ceil(TURNS * POINTS_PER_TURN)) + 1):
        # Each waypoint is placed from where the cup is now: the spoon pushing the teabag
        # and the liquid around can nudge the cup.
        angle = phase + 2.0 * math.pi * k / POINTS_PER_TURN
        axis = site_pose(env, CUP_CENTER).translation()
        offset = np.array([STIR_RADIUS * math.cos(angle), STIR_RADIUS * math.sin(angle), TIP_DEPTH])
        hand.move_held(spoon_with_tip_at(axis + offset), STIR_SPEED)
    transport(hand, spoon_with_tip_at(above_cup))
    put_back(hand, original, hover=DRAW_OUT)
    release(hand, GRASP_GAP)
    go_home(hand)
    tip_now = site_pose(env, SPOON_TIP).translation()
    if np.linalg.norm(tip_now - tip_start) > PUT_BACK_TOLERANCE:
        raise ActionFailed(NOT_PUT_BACK)
