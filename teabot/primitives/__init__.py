"""The seven atomic actions of the tea task, performed by the simulated YuMi.

Each action is a primitive: a function of a :class:`~teabot.primitives.hand.Hand`
(the arm on the action's side, the motion layer, the noise) that chains the reusable
segments of :mod:`teabot.primitives.hand`. It reads every object pose off the
physics when it starts. :class:`~teabot.primitives.robot.Robot` (the owner of the motion
layer and of the memory of failed attempts) runs one with :meth:`Robot.execute` and returns an
:class:`~teabot.primitives.outcome.Outcome` whose ``ok`` the physics decides: the
action's bit went to 1 in ``env.state()`` and the primitive's own checks passed.
Physical failures never raise: the arm backs out of its contacts, sets down what it holds
where it was taken and returns to the "work" pose (:func:`~teabot.primitives.recovery.recover`);
when it cannot, the outcome's reason is ``stuck``. A retry (the same action from the same
state after it failed there) draws a different approach: the primitives read
:attr:`Hand.variant`. ``Robot(env)`` binds itself as the scene's actor, so ``env.execute``
performs through it.
"""

from __future__ import annotations

from teabot.primitives.outcome import Outcome
from teabot.primitives.robot import (
    BIT_NOT_SET, JOINT_SPEED_SCALE, MAX_ANGULAR_SPEED, PRIMITIVES, Robot, as_noise,
)
from teabot.primitives.hand import Hand

__all__ = ["BIT_NOT_SET", "JOINT_SPEED_SCALE", "MAX_ANGULAR_SPEED", "PRIMITIVES", "Hand", "Outcome", "Robot", "as_noise"]
