"""``add_water`` and ``add_milk``: take a spouted container, pour into the cup, put it back.

The hand grasps the container's bail bar from above, lifts it clear of the cup's rim and
turns it to the arm's pour heading ``HOVER`` above the pour pose, and brings the spout tip
to the pour point ``P`` above the cup, the container tilted ``PRE_TILT`` forward (the
liquid stays inside: with this much of it, it reaches the spout's window only beyond
about 85°). It then tilts on about the line through ``P`` along the container's own y
axis (the bar), so that the spout tip stays over the cup while the container turns,

    T(theta) = Rot(y, theta) (T_upright - P) + P,

holds at ``POUR_TILT`` (perturbed by the noise) while the particles run out, turns back
the same way and sets the container down where it was taken, upright. The physics decides
the rest: how many particles reach the cup (``cup_water`` / ``cup_milk``), whether the
container stands upright at home again. A pour is ``ok`` only when it brought at least as many
particles into the cup as make the bit, even if the bit was already 1; from a container
that held fewer it is ``nothing_poured``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import mink
import numpy as np

from tasks.task import BIT_INDEX
from teabot.primitives.outcome import NOTHING_POURED, NOT_POURED, NOT_PUT_BACK, SPILLED
from teabot.primitives.hand import (
    ActionFailed,
    Hand,
    body_pose,
    cup_rim,
    go_home,
    lift,
    pick,
    put_back,
    raised,
    release,
    site_pose,
    start_at_work,
    tilt_about,
    transport,
    upright_tilt,
    with_translation,
)
from teabot.props import KETTLE, MILK_JUG, PROP_BY_NAME
from teabot.state.readout import CylinderVolume, particle_bodies

if TYPE_CHECKING:
    from teabot.world.env import TeaEnv

LIFT = 0.13  # m: the container's base clears the cup's rim (0.081 m) with margin
POUR_HEIGHT = 0.025  # m of the pour point above the cup's rim
POUR_SETBACK = 0.02  # m of the pour point back from the cup's axis (the stream leaves the spout moving forward)
HOVER = 0.06  # m above the pour pose where the container turns to its pour heading
# The spout's heading (world yaw) while pouring, per arm: back towards the robot and out
# to the arm's own side, the container beyond the cup. There the wrist has the range to
# tilt past 110 deg (IK sweep over headings); pointing forward or sideways, j5 runs out
# at 50-80 deg, and the particles only reach the spout's window beyond about 85 deg. The left
# arm's is 5 deg nearer forward than the mirror image: at 120 deg its gripper passed through
# the handle of the spoon standing behind the cup (3 mm deep in layout 25); at 110 deg the
# wrist ran out of range at a noisy full tilt (~100 deg) in 7 % of noisy episodes.
POUR_HEADING = {"r": math.radians(-120.0), "l": math.radians(115.0)}
PRE_TILT = math.radians(30.0)
FLOW_TILT = math.radians(75.0)  # just before the liquid reaches the spout's window
POUR_TILT = math.radians(100.0)
TILT_STEP = math.radians(20.0)  # the tilt arc is followed in steps of at most this...
FLOW_STEP = math.radians(5.0)  # ...and of this while the liquid runs,
FLOW_SPEED = 0.05  # m/s of the TCP: slowly, so that the liquid comes as a stream, not a
# splash (a gush of 30 particles at once can throw a sugar cube out of the cup)
POUR_HOLD = 1.0  # s at full tilt
GRASP_GAP = 0.036  # m: the fingers straddle the 16 mm bar with 10 mm to spare each side
RELEASE_GAP = 0.036
PUT_BACK_TOLERANCE = 0.02  # m from where it was taken
UPRIGHT_TOLERANCE = math.radians(8.0)
LIQUID_BIT = {KETTLE.name: BIT_INDEX["cup_water"], MILK_JUG.name: BIT_INDEX["cup_milk"]}
# What a retry varies (multiples of these, see Hand.vary): the pour heading, and where along
# the bail bar (its y) the fingers take it.
RETRY_HEADING = math.radians(8.0)
RETRY_GRASP_SHIFT = 0.004  # m


def pour(hand: Hand, container: str) -> None:
    """Pour from ``container`` (``"kettle"`` or ``"milk_jug"``) into the cup and put it back."""
    start_at_work(hand)
    env = hand.env
    held_liquid = where_the_liquid_is(env, container)[1]  # what was in the container to begin with
    prop = PROP_BY_NAME[container]
    original = pick(hand, container, prop.grasp, GRASP_GAP, shift=(0.0, hand.vary(RETRY_GRASP_SHIFT), 0.0), hover=LIFT)
    spout = original.inverse() @ site_pose(env, prop.spout)  # spout in the container's frame
    lift(hand, LIFT)

    heading = POUR_HEADING[hand.arm] + math.copysign(1.0, POUR_HEADING[hand.arm]) * hand.vary(RETRY_HEADING)
    pivot, tilt_axis, spout_at_pivot = pour_geometry(env, heading, spout)
    full = hand.noise.angle(POUR_TILT)
    to_flow = arc(PRE_TILT, FLOW_TILT, TILT_STEP)
    flowing = arc(FLOW_TILT, full, FLOW_STEP)[1:]
    transport(hand, raised(spout_at_pivot, HOVER))

    def tilt_back() -> None:
        """Recovery in mid-pour: turn the container back upright about the same line, then
        up to where it turned to its pour heading."""
        now = upright_tilt(body_pose(env, container))
        if now > PRE_TILT:
            tilt_about(hand, pivot, tilt_axis, spout_at_pivot, arc(now, PRE_TILT, TILT_STEP)[1:])
        transport(hand, raised(spout_at_pivot, HOVER))

    hand.unwind = tilt_back
    tilt_about(hand, pivot, tilt_axis, spout_at_pivot, to_flow)
    tilt_about(hand, pivot, tilt_axis, spout_at_pivot, flowing, speed=FLOW_SPEED)
    hand.wait(hand.noise.duration(POUR_HOLD))
    tilt_about(hand, pivot, tilt_axis, spout_at_pivot, arc(full, PRE_TILT, TILT_STEP)[1:])
    transport(hand, raised(spout_at_pivot, HOVER))
    hand.unwind = None

    put_back(hand, original, hover=LIFT)
    release(hand, RELEASE_GAP)
    go_home(hand)
    now = body_pose(env, container)
    moved = np.linalg.norm(now.translation()[:2] - original.translation()[:2])
    if moved > PUT_BACK_TOLERANCE or upright_tilt(now) > UPRIGHT_TOLERANCE:
        raise ActionFailed(NOT_PUT_BACK)
    # Whether this pour moved liquid into the cup, whatever the bit said before it: a second
    # pour from an emptied kettle is not "ok" because the first one filled the cup.
    in_cup, in_container = where_the_liquid_is(env, container)
    poured = int((held_liquid & in_cup).sum())
    need = pour_needs(env, container)
    if poured < need or not env.state()[LIQUID_BIT[container]]:
        if int(held_liquid.sum()) < need:
            raise ActionFailed(NOTHING_POURED, f"the {container.replace('_', ' ')} held {int(held_liquid.sum())} "
                                               f"{prop.liquid.rstrip('_')} particles, a pour moves at least {need}")
        spilled = int((held_liquid & ~in_cup & ~in_container).sum())
        raise ActionFailed(SPILLED if spilled > poured else NOT_POURED, f"{poured} of {int(held_liquid.sum())} reached the cup")


def add_water(hand: Hand) -> None:
    """Pour water from the kettle into the cup."""
    pour(hand, KETTLE.name)


def add_milk(hand: Hand) -> None:
    """Pour milk from the jug into the cup."""
    pour(hand, MILK_JUG.name)


def arc(start: float, end: float, step: float) -> list[float]:
    """Angles from ``start`` to ``end`` (both included) at most ``step`` apart."""
    return list(np.linspace(start, end, int(math.ceil(abs(end - start) / step)) + 1))


def pour_geometry(env: TeaEnv, heading: float, spout: mink.SE3) -> tuple[np.ndarray, np.ndarray, mink.SE3]:
    """The pour point P (world), the tilt axis (world), and the upright container pose, spout
    along ``heading``, whose spout tip (``spout``: its pose in the container's frame) is at P.

    P lies ``POUR_HEIGHT`` above the cup's rim, ``POUR_SETBACK`` from the cup's axis back
    towards the container."""
    heading_direction = np.array([math.cos(heading), math.sin(heading), 0.0])
    pivot = cup_rim(env) + np.array([0.0, 0.0, POUR_HEIGHT]) - POUR_SETBACK * heading_direction
    upright = mink.SE3.from_rotation(mink.SO3.from_z_radians(heading))
    spout_at_pivot = with_translation(upright, pivot - upright.rotation().apply(spout.translation()))
    return pivot, upright.rotation().apply(np.array([0.0, 1.0, 0.0])), spout_at_pivot


def pour_needs(env: TeaEnv, container: str) -> int:
    """How many particles a pour must bring into the cup: as many as make the liquid's bit (25 %)."""
    return int(env.readout.min_water if container == KETTLE.name else env.readout.min_milk)


def where_the_liquid_is(env: TeaEnv, container: str) -> tuple[np.ndarray, np.ndarray]:
    """Masks over the container's particles: (in the cup, in the container)."""
    prop = PROP_BY_NAME[container]
    particles = env.data.xipos[particle_bodies(env.model, prop.liquid)]
    in_container = CylinderVolume(env.model, prop.inner).contains(env.data, particles)
    return env.readout.cup.contains(env.data, particles), in_container
