"""The stirring tracker: how far the spoon tip has gone around the cup's axis.

At each survey of the scene (every second control tick) it is given the spoon tip in the
cup's frame (or ``None`` when the tip is outside the cup's inner volume). While the tip is inside and at least ``min_radius`` off
the axis, the tracker adds the change of its polar angle θ = atan2(y, x), wrapped to
(−π, π], to an accumulator A. The cup counts as stirred once |A| ≥ ``full_turn`` (2π: one
turn, either way round), and stays stirred until an ingredient goes in: whenever the count
of any kind of thing in the cup (water or milk particles, sugar cubes, the teabag) exceeds
the most seen of that kind since the last reset, A and the stirred flag are cleared. Using
the high-water mark rather than any increase keeps a particle that the spoon splashes out
and back in from clearing the stir.
"""

from __future__ import annotations

import math
from typing import Sequence


class StirTracker:
    """Accumulated angle of the spoon tip around the cup axis since the last ingredient."""

    def __init__(self, full_turn: float = 2 * math.pi, min_radius: float = 0.005) -> None:
        self.full_turn = full_turn
        self.min_radius = min_radius
        self.reset()

    def reset(self, contents: Sequence[int] = ()) -> None:
        """Forget all stirring; ``contents`` are the counts now in the cup (none by default)."""
        self.angle_ = 0.0
        self.stirred_ = False
        self._last_theta: float | None = None
        self._most_contents = list(contents)

    def note_contents(self, contents: Sequence[int]) -> None:
        """Clear the stir if some kind of thing in the cup outnumbers its previous maximum."""
        if len(self._most_contents) != len(contents):
            self._most_contents = [0] * len(contents)
        if list(contents) == self._most_contents:  # the usual case: nothing new (this runs at every survey)
            return
        if any(now > most for now, most in zip(contents, self._most_contents)):
            self.angle_, self.stirred_ = 0.0, False
        self._most_contents = [max(now, most) for now, most in zip(contents, self._most_contents)]

    def stirred_with(self, contents: Sequence[int]) -> bool:
        """Whether the cup reads as stirred with ``contents`` in it: :attr:`stirred_`, unless some
        kind of thing outnumbers its maximum (what :meth:`note_contents` would clear). Changes nothing."""
        if not self.stirred_:
            return False
        if len(self._most_contents) != len(contents):
            return not any(contents)
        return not any(now > most for now, most in zip(contents, self._most_contents))

    def update(self, tip_in_cup: Sequence[float] | None) -> None:
        """Follow the tip, given as (x, y, z) in the cup frame, or ``None`` when not in the cup."""
        if tip_in_cup is None or math.hypot(tip_in_cup[0], tip_in_cup[1]) < self.min_radius:
            self._last_theta = None
            return
        theta = math.atan2(tip_in_cup[1], tip_in_cup[0])
        if self._last_theta is not None:
            self.angle_ += math.remainder(theta - self._last_theta, 2 * math.pi)
        self._last_theta = theta
        self.stirred_ = self.stirred_ or abs(self.angle_) >= self.full_turn
