"""The seven atomic actions of the tea task, performed by the simulated YuMi.

Each action is a primitive: a function of a :class:`~teabot.primitives.segments.Hand`
(the arm on the action's side, the motion layer, the noise) that chains the reusable
segments of :mod:`teabot.primitives.segments`. It reads every object pose off the
physics when it starts. :func:`execute` runs one and returns an
:class:`~teabot.primitives.outcome.Outcome` whose ``ok`` the physics decides: the
action's bit went to 1 in ``env.state()`` and the primitive's own checks passed.
Physical failures never raise: the arm backs out of its contacts, sets down what it holds
where it was taken and returns to the "work" pose (:func:`~teabot.primitives.recovery.recover`);
when it cannot, the outcome's reason is ``stuck``. A retry (the same action from the same
state after it failed there) draws a different approach: the primitives read
:attr:`Hand.variant`.
"""

from __future__ import annotations

import weakref
from typing import Any, Callable

import numpy as np

from tasks.task import ACTION_BIT, validate_action
from teabot.world.props import IK_OBSTACLES, PROP_MARGIN
from teabot.robot.motion.arm_motion import ArmMotion
from teabot.primitives.noise import MotionNoise
from teabot.primitives.drop import add_sugar, add_teabag
from teabot.primitives.idle import do_nothing
from teabot.primitives.outcome import (
    KNOCKED_OVER, NOT_IN_CUP, NOT_POURED, NOT_STIRRED, STUCK, TIMEOUT, UNSTABLE, Outcome,
)
from teabot.primitives.pour import add_milk, add_water
from teabot.primitives.recovery import recover
from teabot.primitives.sanity import NEEDS, STANDING, describe_lying, lying, new_warnings, unsound, warning_counts
from teabot.primitives.segments import ActionFailed, Hand
from teabot.primitives.stir import stir
from teabot.primitives.switch import switch_kettle

__all__ = ["PRIMITIVES", "Outcome", "execute"]

JOINT_SPEED_SCALE = 0.8  # of the fact-sheet joint speeds: brisk, still within the real robot's
MAX_ANGULAR_SPEED = 3.0  # rad/s of the TCP: a pour turns the container by up to 160 deg about z


# action -> (the arm that performs it, the primitive)
PRIMITIVES: dict[str, tuple[str, Callable[[Hand], None]]] = {
    "switch_kettle": ("r", switch_kettle),
    "add_water": ("r", add_water),
    "add_milk": ("l", add_milk),
    "add_sugar": ("l", add_sugar),
    "add_teabag": ("r", add_teabag),
    "stir": ("l", stir),
    "do_nothing": ("r", do_nothing),
}

# Why an action failed when every segment went through but its bit stayed 0.
BIT_NOT_SET: dict[str, str] = {
    "switch_kettle": TIMEOUT,
    "add_water": NOT_POURED,
    "add_milk": NOT_POURED,
    "add_sugar": NOT_IN_CUP,
    "add_teabag": NOT_IN_CUP,
    "stir": NOT_STIRRED,
}


# env -> the ArmMotion the primitives drive it with. Kept here, not on the environment (the
# world knows nothing of the primitives' motion layer), and weakly: the entry goes with its
# env (the ArmMotion reaches its env through a weak proxy, or the entry would keep it alive).
_MOTIONS: weakref.WeakKeyDictionary[Any, ArmMotion] = weakref.WeakKeyDictionary()
# env -> (sim time of its last action, {(state, action): failures there}): how many times
# an action has already failed from a state in this episode (a reset, which turns the clock
# back, forgets them).
_FAILURES: weakref.WeakKeyDictionary[Any, tuple[float, dict[tuple[tuple[int, ...], str], int]]] = (
    weakref.WeakKeyDictionary()
)


def _failures(env: Any) -> dict[tuple[tuple[int, ...], str], int]:
    time, failures = _FAILURES.get(env, (0.0, {}))
    if env.sim_time < time:
        failures = {}
    _FAILURES[env] = (env.sim_time, failures)
    return failures


def motion_for(env: Any) -> ArmMotion:
    """The motion layer the primitives drive ``env`` with: built on first use (about 8 ms:
    the IK's configuration, tasks and limits) and kept for as long as ``env`` lives. Each
    action resumes it from the servo targets in ``env.data.ctrl`` (every move starts from
    them), so nothing of one action's motion carries into the next."""
    motion = _MOTIONS.get(env)
    if motion is not None:
        motion.resume()
        return motion
    obstacles = tuple((o.body, o.shape, o.size, o.pos) for o in IK_OBSTACLES)
    motion = ArmMotion(weakref.proxy(env), speed_scale=JOINT_SPEED_SCALE, max_angular_speed=MAX_ANGULAR_SPEED,
                       obstacles=obstacles, obstacle_margin=PROP_MARGIN)
    _MOTIONS[env] = motion
    return motion


def motion_of(env: Any) -> ArmMotion | None:
    """The motion layer driving ``env``, if an action has run on it yet (for observers: builds nothing)."""
    return _MOTIONS.get(env)


def as_noise(noise: float | MotionNoise | None, rng: np.random.Generator) -> MotionNoise:
    """``None`` is the clean script; a number is the scale of a :class:`MotionNoise` on ``rng``."""
    if isinstance(noise, MotionNoise):
        return noise
    return MotionNoise(rng, scale=0.0 if noise is None else float(noise))


def execute(env: Any, action: str, noise: float | MotionNoise | None = None) -> Outcome:
    """Perform ``action`` in ``env`` with the robot and report what the physics did.

    ``noise``: ``None`` or 0 runs the clean script; a scale (>= 0) perturbs waypoints, speeds
    and pour angles (:class:`teabot.primitives.noise.MotionNoise`, drawing from ``env.rng``).
    Raises ``ValueError`` for an unknown action or a negative noise scale, never for a
    physical failure. Whatever the primitive reports, the outcome fails when MuJoCo warned
    during the action (``unstable``) or the action knocked a cup, kettle or jug over
    (``knocked_over``); an action whose props already lie on their side does not start
    (:mod:`teabot.primitives.sanity`).
    """
    validate_action(action)
    motion_noise = as_noise(noise, env.rng)
    motion = motion_for(env)
    arm, primitive = PRIMITIVES[action]
    state_before = env.state()
    failures = _failures(env)
    key = (tuple(state_before), action)
    hand = Hand(env, motion, arm, motion_noise, variant=failures.get(key, 0))
    start = env.sim_time
    reason: str | None = None
    detail: str | None = None
    fallen = lying(env, STANDING)  # NEEDS are among STANDING: the tilts are read once
    already_lying = {name: angle for name, angle in fallen.items() if name in NEEDS.get(action, ())}
    broken = unsound(env)
    if already_lying or broken:  # seen before moving: pushing into a cup on its side only shoves it about
        failures[key] = failures.get(key, 0) + 1
        _FAILURES[env] = (env.sim_time, failures)
        detail = broken if broken else describe_lying(already_lying, f"before {action} began")
        return Outcome(False, UNSTABLE if broken else KNOCKED_OVER, state_before, state_before, 0.0, detail)
    standing = [name for name in STANDING if name not in fallen]
    warnings_before = warning_counts(env)
    try:
        primitive(hand)
    except ActionFailed as failure:
        reason, detail = failure.reason, failure.detail
        stuck = recover(hand)
        if stuck is not None:
            first = reason if detail is None else f"{reason}: {detail}"
            reason, detail = STUCK, f"after {first}, {stuck}"
    state_after = env.state()
    if reason is None and action in ACTION_BIT and not state_after[ACTION_BIT[action]]:
        reason = BIT_NOT_SET[action]
    knocked = lying(env, tuple(standing))
    unstable = new_warnings(warnings_before, env)
    if unstable is not None:  # first: a state from an unstable simulation explains nothing else
        reason, detail = UNSTABLE, unstable + ("" if reason is None else f"; the action reported {reason}")
    elif knocked:
        first = "" if reason is None else f"; the action reported {reason}" + (f" ({detail})" if detail else "")
        reason, detail = KNOCKED_OVER, describe_lying(knocked, f"after {action}") + first
    if reason is not None:
        failures[key] = failures.get(key, 0) + 1
    _FAILURES[env] = (env.sim_time, failures)
    return Outcome(reason is None, reason, state_before, state_after, env.sim_time - start, detail)
