"""Recovery after a failed primitive: back to a state the next action can start from.

:func:`recover` backs the arm out of the contacts it is in (a motion that leaves a contact
it started in is not stopped by it, see :mod:`teabot.robot.motion.collisions`), undoes what
the primitive was in the middle of (:attr:`Hand.unwind`: a pour tilts back), sets a held
object down upright where it was taken (never lets go of it over the cup), opens the hand
and returns to the "work" pose. When it cannot, it says why: the action's outcome is then
``stuck`` and the closed loop stops.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import mink
import numpy as np

from teabot import robot
from teabot.primitives.outcome import GRASP_FAILED
from teabot.primitives.hand import (
    CAREFUL,
    ActionFailed,
    Hand,
    body_pose,
    cup_rim,
    go_home,
    lower_onto,
    put_back,
    transport,
    with_translation,
)
from teabot.props import CUP

if TYPE_CHECKING:
    from teabot.world.env import TeaEnv

# Recovery. The hand backs away from the contacts it is in by this much (m), and a held
# object is set down no lower than this above where it was taken before the final descent.
BACK_AWAY = 0.03
# m from the cup's axis within which a held object is over the cup (never let go there).
OVER_CUP = CUP.footprint + 0.08


def contacts_of(hand: Hand) -> list[str]:
    """The forbidden contacts the hand's arm is in now, described."""
    monitor = hand.motion.collisions
    return [monitor.describe((own, other)) for _, own, other in monitor.arm_contacts(hand.env.data, hand.arm)]


def back_away(hand: Hand) -> bool:
    """If the arm is in forbidden contacts, move the TCP ``BACK_AWAY`` out of them (along the
    mean of the contact normals, pointing away from what the arm touches; straight up if
    that fails), orientation kept. Returns whether the arm is now out of contact."""
    data = hand.env.data
    found = hand.motion.collisions.arm_contacts(data, hand.arm)
    if not found:
        return True
    away = np.zeros(3)
    for i, own, _ in found:
        normal = data.contact.frame[i, :3]  # from geom 1 to geom 2
        away += -normal if int(data.contact.geom[i, 0]) == own else normal
    directions = [np.array([0.0, 0.0, 1.0])]
    if np.linalg.norm(away) > 1e-9:
        directions.insert(0, away / np.linalg.norm(away))
    for direction in directions:
        tcp = hand.tcp()
        try:
            hand.move(with_translation(tcp, tcp.translation() + BACK_AWAY * direction), CAREFUL)
        except ActionFailed:
            continue
        if not hand.motion.collisions.arm_contacts(data, hand.arm):
            return True
    return not hand.motion.collisions.arm_contacts(data, hand.arm)


def over_cup(env: TeaEnv, position: np.ndarray) -> bool:
    return float(np.linalg.norm(position[:2] - cup_rim(env)[:2])) < OVER_CUP


def set_down(hand: Hand) -> None:
    """Put the held object back where it was taken, upright: first turned upright where it
    is (raised to ``held_hover`` above its place's height if lower), then :func:`put_back`."""
    original = hand.held_from
    if original is None:
        raise ActionFailed(GRASP_FAILED, "no place to put it back")
    now = body_pose(hand.env, hand.held)
    yaw_now = float(np.arctan2(now.rotation().as_matrix()[1, 0], now.rotation().as_matrix()[0, 0]))
    matrix = original.rotation().as_matrix()
    yaw_original = float(np.arctan2(matrix[1, 0], matrix[0, 0]))
    upright = mink.SO3.from_z_radians(yaw_now - yaw_original) @ original.rotation()
    z = max(now.translation()[2], original.translation()[2] + hand.held_hover)
    transport(hand, mink.SE3.from_rotation_and_translation(upright, np.array([*now.translation()[:2], z])))
    put_back(hand, original, hover=hand.held_hover)


def recover(hand: Hand) -> str | None:
    """After a failure, bring the robot back to a state the next action can start from: out
    of the contacts it is in, what it was doing undone (:attr:`Hand.unwind`), what it holds
    set down upright where it was taken (never let go over the cup), the hand open, the arm
    back in the "work" pose. Returns ``None`` when that worked, else why not (the robot is
    then *stuck*: a contact it cannot leave, an object it cannot set down, a pose it cannot
    reach)."""
    env = hand.env
    back_away(hand)
    unwind, hand.unwind = hand.unwind, None
    if unwind is not None and hand.held is not None:
        try:
            unwind()
        except ActionFailed:
            back_away(hand)
    if hand.held is not None:
        try:
            set_down(hand)
        except ActionFailed as failure:
            back_away(hand)
            held = body_pose(env, hand.held).translation() if hand.held is not None else None
            if held is not None and over_cup(env, held):
                return f"cannot set the {hand.held} down ({failure}); holding it over the cup"
            if held is not None:  # as low as it goes where it is, then let go
                try:
                    lower_onto(hand, with_translation(body_pose(env, hand.held), [*held[:2], 0.0]))
                except ActionFailed:
                    pass
    hand.let_go()
    try:
        hand.set_gap(robot.GRIPPER_MAX_GAP / 2)
    except ActionFailed:
        pass
    last: ActionFailed | None = None
    for _ in range(2):
        try:
            go_home(hand)
            last = None
            break
        except ActionFailed as failure:
            last = failure
            back_away(hand)
    if last is not None:  # straight there in joint space, as the last resort
        result = hand.motion.move_joints(hand.arm, robot.pose("work", hand.arm))
        if result.ok:
            last = None
        else:
            last = ActionFailed(result.reason, result.contact)
    touching = contacts_of(hand)
    if last is not None or touching:
        why = [f"cannot return to the work pose ({last})"] if last is not None else []
        why += [f"in contact: {', '.join(touching)}"] if touching else []
        return "; ".join(why)
    return None
