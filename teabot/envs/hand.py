"""The grasp assist at the control level: the same weld the primitives engage, by rule.

The primitives make a grasp firm by engaging the scene's weld when both fingers pinch a prop
(:mod:`teabot.robot.grasp`). At the control level nobody calls ``grasp.engage``: an action is
only servo targets and finger gaps. So the hand applies the primitives' own rule to the
commands, every control tick, in the order the primitives follow it:

* **let go** before a tick in which the commanded gap of a holding hand grows (the primitives'
  ``release``: ``let_go`` and then open);
* **take** when a hand that holds nothing has just been commanded to close (its gap command
  reached :data:`~teabot.primitives.segments.CLOSED` from above) and both its fingers touch a
  graspable prop: tried after that tick and after every following one until the fingers stop
  moving (the primitives' ``take``: close, and engage if pinched once the fingers stalled or
  arrived). Fingers that come down closed on something — the kettle's button — take nothing;
* **lose** a prop that neither finger has touched for :data:`LOST_TICKS` ticks in a row (the
  primitives' ``check_held``, which they run after every move rather than every tick).

Replaying the servo commands a primitive emitted therefore engages and releases the welds
at the ticks where the primitive did, and the physics runs the same.
"""

from __future__ import annotations

import mujoco
import numpy as np

from teabot.primitives.segments import CLOSED
from teabot.robot import grasp
from teabot.robot.model import ARMS, ArmIndex
from teabot.world.props import GRASPABLE

LOST_TICKS = 5  # 0.1 s without a finger on the held prop: it is gone
CLOSED_TOLERANCE = 1e-6  # m: a commanded gap this close to CLOSED is "fully closed"
STOPPED = 1e-4  # m per tick: fingers moving less than this have come to rest (set_gripper's stall test)


class GraspRule:
    """Engages and releases the grasp welds of both hands from the commands and the contacts."""

    def __init__(self, model: mujoco.MjModel) -> None:
        self.model = model
        self._gripper = {arm: ArmIndex.from_model(model, arm).gripper_actuator for arm in ARMS}
        self._index = {arm: ArmIndex.from_model(model, arm) for arm in ARMS}
        self.reset()

    def reset(self) -> None:
        """Nothing held (``TeaEnv.reset`` leaves every weld inactive)."""
        self.held: dict[str, str | None] = {arm: None for arm in ARMS}
        self._untouched = {arm: 0 for arm in ARMS}
        self._closing = {arm: False for arm in ARMS}  # a close command is in progress
        self._commanded = {arm: np.inf for arm in ARMS}  # the gap command of the last tick
        self._gap = {arm: np.nan for arm in ARMS}  # the measured gap after the last tick

    def before_tick(self, data: mujoco.MjData, command: np.ndarray) -> None:
        """A holding hand whose gap command opens lets go first."""
        for arm, actuator in self._gripper.items():
            prop = self.held[arm]
            if prop is not None and command[actuator] > data.ctrl[actuator]:
                grasp.release(self.model, data, arm, prop)
                self.held[arm] = None

    def after_tick(self, data: mujoco.MjData) -> None:
        """Take what a closed hand pinches; lose what no finger touches any more."""
        for arm, actuator in self._gripper.items():
            command, gap = float(data.ctrl[actuator]), self._index[arm].gripper_gap(data)
            if command <= CLOSED + CLOSED_TOLERANCE < self._commanded[arm]:
                self._closing[arm] = True
            moved = not abs(gap - self._gap[arm]) < STOPPED  # nan (first tick) counts as moving
            self._commanded[arm], self._gap[arm] = command, gap
            prop = self.held[arm]
            if prop is not None:
                if grasp.touched(self.model, data, arm, prop):
                    self._untouched[arm] = 0
                else:
                    self._untouched[arm] += 1
                    if self._untouched[arm] >= LOST_TICKS:
                        grasp.release(self.model, data, arm, prop)
                        self.held[arm] = None
                continue
            if not self._closing[arm] or command > CLOSED + CLOSED_TOLERANCE:
                self._closing[arm] = False
                continue
            for candidate in GRASPABLE:
                if not any(self.held[a] == candidate for a in ARMS) and grasp.engage(self.model, data, arm, candidate):
                    self.held[arm] = candidate
                    self._untouched[arm] = 0
                    break
            if self.held[arm] is not None or not moved:
                self._closing[arm] = False  # taken, or the fingers came to rest on nothing to take
