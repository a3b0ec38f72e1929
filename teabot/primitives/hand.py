"""The reusable pieces every primitive is made of.

A manipulation is a chain of segments on one :class:`Hand` (an arm, the motion layer and
the noise): *approach* (over the target at transit height), *pre-grasp* (open, descend),
*grasp* (close, weld only if both fingers pinch), *lift*, *transport* (move the held
object to a pose), *tilt* (turn the held object about a fixed point, e.g. the spout tip),
*release* (let go, open) and *return* (rise, back to the "work" pose).

Poses are :class:`mink.SE3` in the world frame and are read off the physics when a
segment starts. A held object's pose follows from the TCP's by the grasp offset
``T_tcp_obj = T_tcp^-1 T_obj`` measured when the weld engaged, so moving the object to a
pose ``T*`` means moving the TCP to ``T* T_tcp_obj^-1``.

A segment that fails physically raises :class:`ActionFailed` with one of the reasons of
:mod:`teabot.primitives.outcome`; :meth:`teabot.primitives.Robot.execute` turns it into an outcome
after :func:`teabot.primitives.recovery.recover` has brought the robot back to a state the next action can start from:
out of the contacts it is in, what it holds set down upright where it was taken, the hand
open, the arm in the "work" pose (or, when that cannot be done, an outcome ``stuck``).

While a hand handles a prop (from the moment it reaches for it), the IK's stand-in for that
prop (:data:`teabot.props.IK_OBSTACLES`) is left out; the others keep the arm links
at a margin, and a held container (:data:`teabot.props.HELD_STAND_INS`) too.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Sequence

import mink
import numpy as np

from teabot import robot
from teabot.robot import grasp
from teabot.robot.motion.arm_motion import ArmMotion
from teabot.primitives.noise import MotionNoise
from teabot.primitives.outcome import GRASP_FAILED, GRASP_LOST, TIMEOUT
from teabot.props import CUP_INNER, SUGAR_BOWL, SUGAR_CUBES

if TYPE_CHECKING:
    from teabot.world.env import TeaEnv

# TCP height (world z, m) for moving between props with an empty hand: the pads' tips clear
# the tallest prop (the spoon in its holder, 0.19 m).
TRANSIT_Z = 0.25
# Speeds (m/s) of the TCP: free moves, moves near an object, contact moves.
FAST, CAREFUL, GENTLE = 0.60, 0.30, 0.06
# Tolerances (m) of the measured TCP: via points need not settle, grasp poses must.
VIA_TOLERANCE, PLACE_TOLERANCE = 0.012, 0.004
# Fraction of the waypoint noise applied where the hand meets an object (people aim
# carefully at what they are about to touch).
PRECISE_NOISE = 0.3
WORK_POSE_TOLERANCE = 0.05  # rad: an arm further than this from "work" is brought there first
CLOSED = grasp.CLOSED  # the finger-gap command that closes the hand (the primitives' own name for it)


# A retry draws the k-th of these multiples of a primitive's variation step (the first
# attempt the nominal approach).
VARIANTS = (0.0, 1.0, -1.0, 2.0, -2.0)


class ActionFailed(Exception):
    """A physical failure inside a primitive, named by one of the outcome reasons; ``detail``
    says more where the physics told more (the contact that stopped an arm)."""

    def __init__(self, reason: str, detail: str | None = None) -> None:
        super().__init__(reason if detail is None else f"{reason} ({detail})")
        self.reason = reason
        self.detail = detail


# --- poses read off the physics ---------------------------------------------------------


def _pose(position: np.ndarray, rotation_matrix: np.ndarray) -> mink.SE3:
    return mink.SE3.from_rotation_and_translation(
        mink.SO3.from_matrix(np.asarray(rotation_matrix).reshape(3, 3)), np.array(position, dtype=float)
    )


def body_pose(env: TeaEnv, name: str) -> mink.SE3:
    """World pose of a body, as the physics has it now."""
    body = env.data.body(name)
    return _pose(body.xpos, body.xmat)


def site_pose(env: TeaEnv, name: str) -> mink.SE3:
    """World pose of a site, as the physics has it now."""
    site = env.data.site(name)
    return _pose(site.xpos, site.xmat)


def cup_rim(env: TeaEnv) -> np.ndarray:
    """The centre of the cup's rim (world), from the ``cup_inner`` site."""
    inner = site_pose(env, CUP_INNER)
    half_height = env.model.site(CUP_INNER).size[1]
    return inner.translation() + inner.rotation().apply(np.array([0.0, 0.0, half_height]))


def with_translation(pose: mink.SE3, position: np.ndarray) -> mink.SE3:
    return mink.SE3.from_rotation_and_translation(pose.rotation(), np.asarray(position, dtype=float))


def raised(pose: mink.SE3, dz: float) -> mink.SE3:
    """``pose`` moved by ``dz`` along the world z axis."""
    return with_translation(pose, pose.translation() + np.array([0.0, 0.0, dz]))


def rotation_angle(a: mink.SO3, b: mink.SO3) -> float:
    """Angle (rad) of the rotation that takes ``a`` to ``b``."""
    return float(np.linalg.norm((a.inverse() @ b).log()))


def upright_tilt(pose: mink.SE3) -> float:
    """Angle (rad) between a body's z axis and the world's vertical."""
    return float(np.arccos(np.clip(pose.rotation().as_matrix()[2, 2], -1.0, 1.0)))


_HALF_TURN_ABOUT_Z = mink.SO3.from_z_radians(np.pi)


# --- the hand ---------------------------------------------------------------------------


@dataclass
class Hand:
    """One arm at work: the motion layer that drives it, and the noise of this execution."""

    env: TeaEnv
    motion: ArmMotion
    arm: str
    noise: MotionNoise
    home: mink.SE3 = field(default_factory=mink.SE3.identity)  # the TCP in "work" (set by start_at_work)
    held: str | None = None
    grasp_offset: mink.SE3 = field(default_factory=mink.SE3.identity)  # T_tcp_obj
    variant: int = 0  # 0 on a first attempt; k on the k-th retry of an action from one state
    held_from: mink.SE3 | None = None  # where the held object stood before it was lifted
    held_hover: float = TRANSIT_Z  # m above held_from the held object is carried back at
    handled: set[str] = field(default_factory=set)  # props this action reaches for (no IK margin)
    # Undoes what a primitive is in the middle of (e.g. tilts a container back upright);
    # recover() calls it first.
    unwind: Any = None

    def vary(self, step: float) -> float:
        """This attempt's multiple of ``step``: 0 on a first attempt, then +step, -step, ..."""
        return VARIANTS[self.variant % len(VARIANTS)] * step

    def handle(self, prop: str) -> None:
        """The hand reaches for ``prop``: the IK keeps no margin from it (nor, for a sugar
        cube, from the bowl it lies in)."""
        self.handled.add(prop)
        if prop in SUGAR_CUBES:
            self.handled.add(SUGAR_BOWL.name)

    # -- reading ------------------------------------------------------------------------

    def tcp(self) -> mink.SE3:
        """The measured TCP pose."""
        return site_pose(self.env, robot.tcp_site_name(self.arm))

    def top_down(self, frame: mink.SE3) -> mink.SE3:
        """The TCP pose that aligns the TCP with a grasp or press ``frame`` (z into the object,
        x the finger-closing direction). The gripper is symmetric under a half turn about its
        z axis, so the one of the two equivalent poses closest to the current one is taken."""
        current = self.tcp().rotation()
        turned = frame.rotation() @ _HALF_TURN_ABOUT_Z
        if rotation_angle(current, turned) < rotation_angle(current, frame.rotation()):
            return mink.SE3.from_rotation_and_translation(turned, frame.translation())
        return frame

    # -- moving -------------------------------------------------------------------------

    def move(self, target: mink.SE3, speed: float, *, precise: bool = False) -> None:
        """Move the TCP straight to ``target``; raise :class:`ActionFailed` if the motion layer
        cannot. ``precise`` moves (to or at an object) get less waypoint noise and must settle."""
        position = self.noise.waypoint(target.translation(), PRECISE_NOISE if precise else 1.0)
        self.motion.ignored_obstacles = frozenset(self.handled)
        self.motion.held_objects = {} if self.held is None else {self.arm: (self.held, self.grasp_offset)}
        result = self.motion.move_tcp(
            self.arm,
            position,
            target.rotation().as_matrix(),
            max_speed=self.noise.speed(speed),
            tolerance=PLACE_TOLERANCE if precise else VIA_TOLERANCE,
        )
        if not result.ok:
            raise ActionFailed(result.reason, result.contact)
        self.check_held()

    def push(self, target: mink.SE3, speed: float) -> None:
        """A contact move: towards ``target`` until it gets there or something stops it (the
        table, the cup's bottom, a button's end stop), where the motion layer's ``timeout``
        (the IK arrived, the arm did not) means "touched". Aimed precisely."""
        try:
            self.move(target, speed, precise=True)
        except ActionFailed as failure:
            if failure.reason != TIMEOUT:
                raise

    def move_held(self, object_target: mink.SE3, speed: float, *, precise: bool = False) -> None:
        """Move so that the held object reaches ``object_target``."""
        self.move(object_target @ self.grasp_offset.inverse(), speed, precise=precise)

    def set_gap(self, gap: float) -> None:
        result = self.motion.set_gripper(self.arm, gap)
        if not result.ok:
            raise ActionFailed(result.reason, result.contact)

    def wait(self, seconds: float) -> None:
        self.motion.hold(seconds)
        self.check_held()

    # -- holding ------------------------------------------------------------------------

    def check_held(self) -> None:
        """A held object must still touch a finger; if not, the weld lets go."""
        if self.held is not None and not grasp.touched(self.env.model, self.env.data, self.arm, self.held):
            self.let_go()
            raise ActionFailed(GRASP_LOST)

    def let_go(self) -> None:
        """Release the grasp weld (if any): from now on only the fingers touch the object."""
        if self.held is not None:
            self.env.grasps.release(self.env.data, self.arm, self.held)
            self.held = None


# --- segments ---------------------------------------------------------------------------


def start_at_work(hand: Hand) -> None:
    """Bring both arms to the "work" pose unless they are there (after a reset they are
    not), and remember where the TCP is in it (:func:`go_home` returns there)."""
    data = hand.env.data
    far = any(
        np.max(np.abs(data.ctrl[index.actuators] - robot.pose("work", arm))) > WORK_POSE_TOLERANCE
        for arm, index in hand.motion.arms.items()
    )
    if far:
        result = hand.motion.move_to_pose("work")
        if not result.ok:
            raise ActionFailed(result.reason, result.contact)
    hand.home = hand.tcp()


def approach(hand: Hand, frame: mink.SE3, clearance: float) -> mink.SE3:
    """Move, at transit height, over ``frame`` and down to ``clearance`` above it, the TCP
    already turned to grasp. Returns the TCP pose at the grasp (for :func:`pre_grasp`)."""
    goal = hand.top_down(frame)
    transit_z = max(TRANSIT_Z, hand.tcp().translation()[2])
    above = goal.translation() + np.array([0.0, 0.0, transit_z - goal.translation()[2]])
    hand.move(with_translation(goal, above), FAST)
    hand.move(raised(goal, clearance), FAST)
    return goal


def pre_grasp(hand: Hand, goal: mink.SE3, gap: float) -> None:
    """Open the fingers to ``gap`` and descend onto the grasp pose."""
    hand.set_gap(gap)
    hand.move(goal, CAREFUL, precise=True)


def take(hand: Hand, prop: str) -> None:
    """Close the fingers on ``prop``; the weld engages only if both fingers touch it."""
    hand.set_gap(CLOSED)
    if not hand.env.grasps.engage(hand.env.data, hand.arm, prop):
        raise ActionFailed(GRASP_FAILED)
    hand.held = prop
    hand.grasp_offset = hand.tcp().inverse() @ body_pose(hand.env, prop)


def pick(hand: Hand, prop: str, site: str, gap: float, clearance: float = 0.05, *,
         shift: Sequence[float] = (0.0, 0.0, 0.0), hover: float | None = None) -> mink.SE3:
    """Approach, pre-grasp and grasp ``prop`` at its grasp ``site`` (moved by ``shift``, m,
    in the site's frame: a retry grasps a little elsewhere); returns the prop's pose just
    before it was lifted (where it will be put back, carried ``hover`` above it; default:
    the transit height)."""
    hand.handle(prop)
    frame = site_pose(hand.env, site)
    frame = with_translation(frame, frame.translation() + frame.rotation().apply(np.asarray(shift, dtype=float)))
    goal = approach(hand, frame, clearance)
    pre_grasp(hand, goal, gap)
    take(hand, prop)
    original = body_pose(hand.env, prop)
    hand.held_from = original
    hand.held_hover = TRANSIT_Z - original.translation()[2] if hover is None else hover
    return original


def lift(hand: Hand, height: float) -> None:
    """Raise the TCP (and what it holds) straight up by ``height``."""
    hand.move(raised(hand.tcp(), height), CAREFUL)


def transport(hand: Hand, object_target: mink.SE3, *, speed: float = CAREFUL, precise: bool = False) -> None:
    """Carry the held object to ``object_target``."""
    hand.move_held(object_target, speed, precise=precise)


def tilt_about(
    hand: Hand,
    pivot: np.ndarray,
    axis: np.ndarray,
    start: mink.SE3,
    angles: Sequence[float],
    speed: float = CAREFUL,
) -> None:
    """Turn the held object, from its pose ``start``, about the world line through ``pivot``
    along ``axis`` to each of ``angles`` (rad) in turn, the TCP at ``speed``. A point of the
    object at ``pivot`` stays there: ``T(theta) = Rot(axis, theta) (start - pivot) + pivot``."""
    unit = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    for angle in angles:
        turn = mink.SO3.exp(unit * angle)
        rotation = turn @ start.rotation()
        position = pivot + turn.apply(start.translation() - pivot)
        transport(hand, mink.SE3.from_rotation_and_translation(rotation, position), speed=speed)


def lower_onto(hand: Hand, object_target: mink.SE3) -> None:
    """Lower the held object towards ``object_target`` until it touches down (a contact
    move, aimed precisely: a spoon goes back into a holder with 2 mm to spare)."""
    hand.push(object_target @ hand.grasp_offset.inverse(), CAREFUL)


def release(hand: Hand, gap: float) -> None:
    """Let go of the held object and open the fingers to ``gap``."""
    hand.let_go()
    hand.set_gap(gap)


def put_back(hand: Hand, original: mink.SE3, hover: float) -> None:
    """Carry the held object over ``original`` and lower it until it (nearly) stands there.

    The last few millimetres are a contact move: the object may touch down before the TCP
    reaches its target (its orientation is only within the IK's angle tolerance)."""
    transport(hand, raised(original, hover))
    lower_onto(hand, raised(original, 0.003))


def go_home(hand: Hand) -> None:
    """Rise to transit height, move the TCP to where it is in the "work" pose, and settle
    the arm into that pose in joint space (the IK may have ended in another elbow or wrist
    configuration; a joint-space move from far away could sweep the hand through a prop)."""
    tcp = hand.tcp()
    if tcp.translation()[2] < TRANSIT_Z - VIA_TOLERANCE:
        hand.move(with_translation(tcp, [*tcp.translation()[:2], TRANSIT_Z]), FAST)
    hand.move(hand.home, FAST)
    result = hand.motion.move_joints(hand.arm, robot.pose("work", hand.arm))
    if not result.ok:
        raise ActionFailed(result.reason, result.contact)
