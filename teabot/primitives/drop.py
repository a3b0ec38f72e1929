"""``add_sugar`` and ``add_teabag``: pick a small object, carry it over the cup, let go.

The hand takes the object from above at its grasp site, lifts it to transit height,
carries it until the object's centre is ``DROP_HEIGHT`` above the cup's rim on the cup's
axis, opens, and withdraws. Gravity does the rest; the state readout (a sugar cube or the
teabag inside the cup's inner volume) says whether it landed.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from teabot.primitives.outcome import GRASP_FAILED
from teabot.primitives.hand import (
    FAST,
    TRANSIT_Z,
    ActionFailed,
    Hand,
    body_pose,
    cup_rim,
    go_home,
    lower_onto,
    pick,
    release,
    site_pose,
    start_at_work,
    transport,
    with_translation,
)
from teabot.props import SUGAR_BOWL, SUGAR_CUBES, TEABAG, grasp_site

if TYPE_CHECKING:
    from teabot.world.env import TeaEnv

# Height (m) of the object's origin relative to the cup's rim when it is let go. The sugar
# cube (origin at its centre) drops from above the rim: the gripper's base is wider than
# the cup. The teabag (origin at the bag's bottom) is flat and light, and the contacts are
# soft: dropped from the rim it would punch through the cup's 6 mm bottom, so it is lowered
# into the cup, the pads inside, the gripper's base just above the rim.
DROP_HEIGHT = {TEABAG.name: -0.045, "sugar": 0.03}
SETTLE = 0.4  # s for the object to fall and come to rest before the hand withdraws
GRIP_GAP = {TEABAG.name: 0.026, "sugar": 0.032}  # m: opening before the grasp (tag 6 mm, cube 16 mm)
RELEASE_GAP = 0.04


RETRY_GRASP_SHIFT = 0.003  # m along the grasp site's y, per retry variant (Hand.vary)


def sugar_cube_to_take(env: TeaEnv, variant: int = 0) -> str:
    """The cube still in the bowl closest to the bowl's centre (the easiest to pinch); a
    retry (``variant`` k) takes the next one out, round the cubes left."""
    bowl = site_pose(env, SUGAR_BOWL.inner).translation()
    radius = env.model.site(SUGAR_BOWL.inner).size[0]
    distance = {cube: float(np.linalg.norm(body_pose(env, cube).translation()[:2] - bowl[:2])) for cube in SUGAR_CUBES}
    in_bowl = [cube for cube in SUGAR_CUBES if distance[cube] < radius]
    if not in_bowl:  # nothing left to take
        raise ActionFailed(GRASP_FAILED)
    return sorted(in_bowl, key=distance.__getitem__)[variant % len(in_bowl)]


def drop_into_cup(hand: Hand, prop: str, gap: float, height: float) -> None:
    """Pick ``prop`` and let go of it with its origin ``height`` above the cup's rim."""
    start_at_work(hand)
    env = hand.env
    pick(hand, prop, grasp_site(prop), gap, shift=(0.0, hand.vary(RETRY_GRASP_SHIFT), 0.0))
    held = body_pose(env, prop)
    rise = TRANSIT_Z - hand.tcp().translation()[2]
    carried_z = held.translation()[2] + rise
    transport(hand, with_translation(held, [*held.translation()[:2], carried_z]), speed=FAST)
    over_cup = cup_rim(env) + np.array([0.0, 0.0, height])
    transport(hand, with_translation(held, [*over_cup[:2], carried_z]), speed=FAST)
    lower_onto(hand, with_translation(held, over_cup))
    release(hand, RELEASE_GAP)
    hand.wait(SETTLE)
    go_home(hand)


def add_teabag(hand: Hand) -> None:
    """Take the teabag by its tag and lower it into the cup."""
    drop_into_cup(hand, TEABAG.name, GRIP_GAP[TEABAG.name], DROP_HEIGHT[TEABAG.name])


def add_sugar(hand: Hand) -> None:
    """Take a sugar cube from the bowl and drop it into the cup."""
    drop_into_cup(hand, sugar_cube_to_take(hand.env, hand.variant), GRIP_GAP["sugar"], DROP_HEIGHT["sugar"])
