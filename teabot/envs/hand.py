"""The grasp assist at the control level: the same weld the primitives engage, by their rule.

The primitives make a grasp firm by engaging the scene's weld when both fingers pinch a prop
(:mod:`teabot.robot.grasp`). At the control level nobody calls ``GraspWelds.engage``: an action is
only servo targets and finger gaps. So the hand applies the primitives' own rule to the
commands and the measured fingers, every control tick, at the moments the primitives apply it:

* **take** (the primitives' ``take``: close to :data:`~teabot.robot.grasp.CLOSED`,
  then engage if both fingers touch the prop): a close ends as ``ArmMotion.set_gripper`` ends
  it — the fingers *arrive* (within 1 mm of a CLOSED command), or they *stall* (3 ticks more
  than 1 mm short of the command without moving 0.1 mm; the command then goes to CLOSED for
  one more tick). At that tick a hand that holds nothing takes the graspable prop both its
  fingers touch, if any. Fingers already closed that come down on something (the kettle's
  button) end no close and take nothing;
* **let go** before a tick in which the gap command of a holding hand grows (the primitives'
  ``release``: ``let_go``, then open);
* **lose** a prop that neither finger has touched for :data:`LOST_TICKS` ticks in a row (the
  primitives' ``check_held``, which they run after every move rather than every tick).

Replaying the servo commands a primitive emitted therefore engages and releases the welds at
the ticks where the primitive did, and the physics runs the same way.
"""

from __future__ import annotations

import mujoco
import numpy as np

from teabot.robot import grasp
from teabot.robot.motion.arm_motion import GAP_TOLERANCE, STALL_TICKS, STOPPED  # set_gripper's stall test
from teabot.robot.model import ARMS, ArmIndex
from teabot.props import GRASPABLE

LOST_TICKS = 5  # 0.1 s without a finger on the held prop: it is gone
CLOSED_TOLERANCE = 1e-6  # m: a gap command this close to CLOSED is "closed"


class GraspRule:
    """Engages and releases the grasp welds of both hands from the commands and the contacts."""

    def __init__(self, model: mujoco.MjModel) -> None:
        self.model = model
        self.welds = grasp.GraspWelds(model)  # what engaging changed is kept here, given back on release
        self._index = {arm: ArmIndex.from_model(model, arm) for arm in ARMS}
        self.reset()

    def reset(self) -> None:
        """Nothing held (``TeaEnv.reset`` leaves every weld inactive)."""
        self.welds.reset()
        self.held: dict[str, str | None] = {arm: None for arm in ARMS}
        self._untouched = {arm: 0 for arm in ARMS}
        self._stalled = {arm: 0 for arm in ARMS}  # set_gripper's stall counter
        self._stall_seen = {arm: False for arm in ARMS}  # a stall last tick: this tick ends the close
        self._arrived = {arm: True for arm in ARMS}  # closed and at the command after the last tick
        self._gap = {arm: np.nan for arm in ARMS}  # the measured gap after the last tick

    def before_tick(self, data: mujoco.MjData, command: np.ndarray) -> None:
        """A holding hand whose gap command opens lets go first."""
        for arm, index in self._index.items():
            prop = self.held[arm]
            if prop is not None and command[index.gripper_actuator] > data.ctrl[index.gripper_actuator]:
                self.welds.release(data, arm, prop)
                self.held[arm] = None

    def after_tick(self, data: mujoco.MjData) -> None:
        """Take what a hand pinches at the end of a close; lose what no finger touches any more."""
        for arm, index in self._index.items():
            command, gap = float(data.ctrl[index.gripper_actuator]), index.gripper_gap(data)
            closed = command <= grasp.CLOSED + CLOSED_TOLERANCE
            arrived = closed and abs(gap - command) < GAP_TOLERANCE
            close_ended = (self._stall_seen[arm] and closed) or (arrived and not self._arrived[arm])
            lagging = abs(command - gap) > GAP_TOLERANCE
            stopped = abs(gap - self._gap[arm]) < STOPPED
            self._stalled[arm] = self._stalled[arm] + 1 if lagging and stopped else 0
            self._stall_seen[arm] = self._stalled[arm] >= STALL_TICKS
            if self._stall_seen[arm]:
                self._stalled[arm] = 0
            self._arrived[arm], self._gap[arm] = arrived, gap
            prop = self.held[arm]
            if prop is not None:
                self._follow(data, arm, prop)
            elif close_ended:
                self._take(data, arm)

    def _take(self, data: mujoco.MjData, arm: str) -> None:
        for candidate in GRASPABLE:
            if candidate not in self.held.values() and self.welds.engage(data, arm, candidate):
                self.held[arm] = candidate
                self._untouched[arm] = 0
                return

    def _follow(self, data: mujoco.MjData, arm: str, prop: str) -> None:
        if grasp.touched(self.model, data, arm, prop):
            self._untouched[arm] = 0
            return
        self._untouched[arm] += 1
        if self._untouched[arm] >= LOST_TICKS:
            self.welds.release(data, arm, prop)
            self.held[arm] = None
