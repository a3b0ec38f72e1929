"""``do_nothing``: a hesitation — every servo target held for a moment, wherever the arms are."""

from __future__ import annotations

from teabot.primitives.hand import Hand

IDLE_SECONDS = 1.0  # how long do_nothing holds still


def do_nothing(hand: Hand) -> None:
    """Hold still for a moment (a hesitation), wherever the arms are."""
    hand.wait(IDLE_SECONDS)
