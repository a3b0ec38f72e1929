"""What one executed action did, as the physics saw it."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

# Why an action failed. The physics decides; a primitive only names what it observed.
UNREACHABLE = "unreachable"  # the IK could not bring the hand within tolerance of a waypoint
GRASP_FAILED = "grasp_failed"  # the fingers closed without both touching the object
GRASP_LOST = "grasp_lost"  # the object left the hand while it was carried
SPILLED = "spilled"  # particles or an object ended up outside both container and cup
NOT_POURED = "not_poured"  # tilting the container put nothing into the cup
NOT_IN_CUP = "not_in_cup"  # a dropped object missed the cup
NOT_STIRRED = "not_stirred"  # the spoon's path did not complete a turn inside the cup
NOT_PUT_BACK = "not_put_back"  # the container was not standing upright where it was taken from
TIMEOUT = "timeout"  # a bounded wait (the kettle's boil) ran out
COLLISION = "collision"  # the motion layer stopped an arm: it touched the other arm, or an arm link (not the gripper) touched something
STUCK = "stuck"  # after a failure the robot could not get back to a state to start the next action from (detail: why, the contact)
NOTHING_POURED = "nothing_poured"  # the container held too little to pour (it was empty): nothing could reach the cup
KNOCKED_OVER = "knocked_over"  # a prop the action needs lies on its side: before it began, or knocked over by it (detail: which)
KETTLE_EMPTY = "kettle_empty"  # the kettle holds no water: its dry-boil guard keeps the switch from latching
UNSTABLE = "unstable"  # MuJoCo warned while the action ran (a NaN servo target, a blown-up step): nothing it shows can be trusted

REASONS: tuple[str, ...] = (
    UNREACHABLE,
    GRASP_FAILED,
    GRASP_LOST,
    SPILLED,
    NOT_POURED,
    NOT_IN_CUP,
    NOT_STIRRED,
    NOT_PUT_BACK,
    TIMEOUT,
    COLLISION,
    STUCK,
    NOTHING_POURED,
    KNOCKED_OVER,
    KETTLE_EMPTY,
    UNSTABLE,
)


@dataclass(frozen=True)
class Outcome:
    """The result of one primitive.

    ``ok`` is decided by the physics (the action's bit in ``env.state()`` went to 1, plus
    the primitive's sanity checks); ``reason`` is ``None`` when ``ok`` and one of
    :data:`REASONS` otherwise. ``sim_time`` is the simulated time the action took (s).
    ``detail`` says more about a failure where there is more to say: the contact that stopped
    an arm, and for :data:`STUCK` what failed first and what kept the robot from recovering.
    """

    ok: bool
    reason: str | None
    state_before: tuple[int, ...]
    state_after: tuple[int, ...]
    sim_time: float
    detail: str | None = None

    def __post_init__(self) -> None:
        if self.ok != (self.reason is None):
            raise ValueError(f"an outcome has a reason exactly when it failed (ok={self.ok}, reason={self.reason!r})")
        if self.reason is not None and self.reason not in REASONS:
            raise ValueError(f"unknown failure reason {self.reason!r}; known: {', '.join(REASONS)}")

    @property
    def stuck(self) -> bool:
        """The robot could not recover: no later action can start from here."""
        return self.reason == STUCK

    @property
    def unstable(self) -> bool:
        """The simulation warned during the action: the state it left is not to be acted on."""
        return self.reason == UNSTABLE

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (states as lists of ints; ``detail`` only when there is one)."""
        out = {
            "ok": self.ok,
            "reason": self.reason,
            "state_before": list(self.state_before),
            "state_after": list(self.state_after),
            "sim_time": round(float(self.sim_time), 4),
        }
        if self.detail is not None:
            out["detail"] = self.detail
        return out
