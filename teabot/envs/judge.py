"""Reward and termination of the tea task, read off the six bits (both levels share it).

The task's rules (``tasks.task.is_correct``): tea is correct when every bit is set at the end
(all four ingredients in, stirred last) and the water was hot whenever it went in. So:

* the cup is **spoiled for good** the moment water arrives in it (``cup_water`` rises from 0
  to 1) while the kettle's water is not hot: nothing the robot can do takes cold water out
  of a cup;
* **tea is made** when the bits read ``(1, 1, 1, 1, 1, 1)`` and the cup is not spoiled;
  reward 1 then (and only then), else 0;
* the episode **terminates** when tea is made, when the cup is spoiled, or (task level) when
  a primitive left the robot ``stuck`` (no later action can start).
"""

from __future__ import annotations

from typing import Sequence

from tasks.task import BIT_INDEX, TEA_MADE

WATER_HOT = BIT_INDEX["water_hot"]
CUP_WATER = BIT_INDEX["cup_water"]


class TeaJudge:
    """Follows the bits step by step and says what the rules make of them."""

    def __init__(self) -> None:
        self.reset((0, 0, 0, 0, 0, 0))

    def reset(self, state: Sequence[int]) -> None:
        """A new episode starting in ``state``."""
        self.state = tuple(int(b) for b in state)
        self.spoiled: str | None = None
        self.made = False
        self.stuck = False
        self.reward = 0.0

    def update(self, state: Sequence[int], *, water_hot_before: int | None = None, stuck: bool = False) -> None:
        """The bits after a step. ``water_hot_before`` is the kettle's bit when the water went in
        (default: the bit now; the task level passes the state before the primitive)."""
        state = tuple(int(b) for b in state)
        hot = state[WATER_HOT] if water_hot_before is None else int(water_hot_before)
        if self.spoiled is None and state[CUP_WATER] and not self.state[CUP_WATER] and not hot:
            self.spoiled = "cold water poured into the cup"
        just_made = state == TEA_MADE and self.spoiled is None and not self.made
        self.reward = 1.0 if just_made else 0.0
        self.made = self.made or just_made
        self.stuck = self.stuck or stuck
        self.state = state

    @property
    def terminated(self) -> bool:
        """Tea made, the cup spoiled, or the robot stuck."""
        return self.made or self.spoiled is not None or self.stuck

    def reason(self) -> str | None:
        """Why the episode terminated (``None`` while it goes on)."""
        if self.made:
            return "tea made"
        if self.spoiled is not None:
            return self.spoiled
        if self.stuck:
            return "the robot is stuck"
        return None
