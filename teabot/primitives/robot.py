"""The YuMi acting in one scene: :class:`Robot`, the owner of its motion layer and of its memory
of failed attempts, which performs an action and reports what the physics did.

One robot per :class:`~teabot.world.env.TeaEnv`: ``Robot(env)`` builds the motion layer at its
first action (about 8 ms: the IK's configuration, tasks and limits) and resumes it at every
later one from the servo targets in ``env.data.ctrl`` (every move starts from them), so nothing
of one action's motion carries into the next. It remembers how often an action has failed from a
state in this episode (a retry draws a different approach, :attr:`Hand.variant`) and forgets it
when the scene is reset (``env.resets`` counts the resets). Making a robot binds it as the scene's
actor (``env.actor``), so ``env.execute(action)`` performs through it and an observer such as the
recorder finds its motion layer; the world knows it only as something that executes.
"""

from __future__ import annotations

import weakref
from typing import TYPE_CHECKING, Callable

import numpy as np

from tasks.task import ACTION_BIT, validate_action
from teabot.primitives.drop import add_sugar, add_teabag
from teabot.primitives.idle import do_nothing
from teabot.primitives.noise import MotionNoise
from teabot.primitives.outcome import (
    KNOCKED_OVER, NOT_IN_CUP, NOT_POURED, NOT_STIRRED, STUCK, TIMEOUT, UNSTABLE, Outcome,
)
from teabot.primitives.pour import add_milk, add_water
from teabot.primitives.recovery import recover
from teabot.primitives.sanity import NEEDS, STANDING, describe_lying, lying, new_warnings, unsound, warning_counts
from teabot.primitives.hand import ActionFailed, Hand
from teabot.primitives.stir import stir
from teabot.primitives.switch import switch_kettle
from teabot.robot.motion.arm_motion import ArmMotion
from teabot.props import HELD_MARGIN, HELD_STAND_INS, IK_OBSTACLES, PROP_MARGIN

if TYPE_CHECKING:
    from teabot.world.env import TeaEnv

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

FailureKey = tuple[tuple[int, ...], str]  # (the state an action started from, the action)


def as_noise(noise: float | MotionNoise | None, rng: np.random.Generator) -> MotionNoise:
    """``None`` is the clean script; a number is the scale of a :class:`MotionNoise` on ``rng``."""
    if isinstance(noise, MotionNoise):
        return noise
    return MotionNoise(rng, scale=0.0 if noise is None else float(noise))


class Robot:
    """The YuMi in ``env``: its motion layer, its memory of failed attempts, and :meth:`execute`."""

    def __init__(self, env: TeaEnv) -> None:
        self.env = env
        self._motion: ArmMotion | None = None
        self._failures: dict[FailureKey, int] = {}
        self._episode = env.resets  # the episode the failures were counted in
        env.bind_actor(self)

    @property
    def motion(self) -> ArmMotion | None:
        """The motion layer, once an action has run (for observers such as the recorder: builds nothing)."""
        return self._motion

    def motion_for_action(self) -> ArmMotion:
        """The motion layer, resumed for a new action (built at the first one)."""
        if self._motion is not None:
            self._motion.resume()
            return self._motion
        obstacles = tuple((o.body, o.shape, o.size, o.pos, o.arms, o.quat) for o in IK_OBSTACLES)
        held = tuple((o.body, o.shape, o.size, o.pos, o.quat) for o in HELD_STAND_INS)
        # A weak proxy: the motion layer must not keep the scene alive (the scene holds this robot).
        self._motion = ArmMotion(weakref.proxy(self.env), speed_scale=JOINT_SPEED_SCALE,
                                 max_angular_speed=MAX_ANGULAR_SPEED, obstacles=obstacles, obstacle_margin=PROP_MARGIN,
                                 held=held, held_margin=HELD_MARGIN)
        return self._motion

    def failures(self) -> dict[FailureKey, int]:
        """How many times each action has failed from each state in this episode (a reset forgets them)."""
        if self.env.resets != self._episode:
            self._failures, self._episode = {}, self.env.resets
        return self._failures

    def execute(self, action: str, noise: float | MotionNoise | None = None) -> Outcome:
        """Perform ``action`` with the robot and report what the physics did.

        ``noise``: ``None`` or 0 runs the clean script; a scale (>= 0) perturbs waypoints, speeds
        and pour angles (:class:`teabot.primitives.noise.MotionNoise`, drawing from ``env.rng``).
        Raises ``ValueError`` for an unknown action or a negative noise scale, never for a
        physical failure. Whatever the primitive reports, the outcome fails when MuJoCo warned
        during the action (``unstable``) or the action knocked a cup, kettle or jug over
        (``knocked_over``); an action whose props already lie on their side does not start
        (:mod:`teabot.primitives.sanity`).
        """
        env = self.env
        validate_action(action)
        motion_noise = as_noise(noise, env.rng)
        motion = self.motion_for_action()
        arm, primitive = PRIMITIVES[action]
        state_before = env.state()
        failures = self.failures()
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
        return Outcome(reason is None, reason, state_before, state_after, env.sim_time - start, detail)
