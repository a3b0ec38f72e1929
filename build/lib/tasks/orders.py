"""A person's preferred order of doing things: the Mallows model over permutations.

A Mallows model has a centre ``σ0`` (the favourite order) and a dispersion
``φ ∈ [0, 1]``; an order ``σ`` is drawn with probability

    P(σ) = φ^d(σ, σ0) / Z(φ),     Z(φ) = ∏_{i=1}^{n} (1 + φ + … + φ^{i-1}),

where ``d`` is the Kendall tau distance (the number of pairs the two orders disagree
on). ``φ = 0`` always gives the favourite, ``φ = 1`` every order equally often; in
between, orders one swap away from the favourite are ``φ`` times as likely as the
favourite, two swaps ``φ²``, and so on — a habit with occasional deviations.

Sampling is exact by repeated insertion (Doignon, Pekeč & Regenwetter 2004): insert
the centre's items one by one; item ``i`` (0-based) goes into slot ``j ∈ {0..i}`` of
the ``i`` already placed with probability ``∝ φ^(i-j)``, since it then comes before
exactly ``i - j`` items that precede it in the centre, each one discordant pair.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass
from typing import Hashable, Sequence

import numpy as np


def kendall_distance(order: Sequence[Hashable], reference: Sequence[Hashable]) -> int:
    """The number of pairs of items that ``order`` and ``reference`` put the other way round."""
    if Counter(order) != Counter(reference) or len(set(reference)) != len(reference):
        raise ValueError(f"{list(order)} is not a permutation of {list(reference)}")
    rank = {item: i for i, item in enumerate(reference)}
    ranks = [rank[item] for item in order]
    return sum(1 for i in range(len(ranks)) for j in range(i + 1, len(ranks)) if ranks[i] > ranks[j])


@dataclass(frozen=True)
class MallowsOrder:
    """Orders of ``centre``'s items, concentrated around ``centre`` with dispersion ``φ``."""

    centre: tuple[Hashable, ...]
    dispersion: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "centre", tuple(self.centre))
        if len(set(self.centre)) != len(self.centre):
            raise ValueError(f"the centre must not repeat an item: {list(self.centre)}")
        if not 0.0 <= self.dispersion <= 1.0:
            raise ValueError(f"Mallows dispersion must lie in [0, 1], got {self.dispersion}")

    def normaliser(self) -> float:
        """``Z(φ) = ∏_{i=1}^{n} Σ_{j<i} φ^j`` (so ``Z(1) = n!``)."""
        return math.prod(sum(self.dispersion**j for j in range(i)) for i in range(1, len(self.centre) + 1))

    def probability(self, order: Sequence[Hashable]) -> float:
        """``P(order) = φ^d(order, centre) / Z(φ)``."""
        distance = kendall_distance(order, self.centre)
        return self.dispersion**distance / self.normaliser()

    def sample(self, rng: np.random.Generator) -> tuple[Hashable, ...]:
        """One order, drawn exactly by repeated insertion."""
        order: list[Hashable] = []
        for i, item in enumerate(self.centre):
            weights = np.array([self.dispersion ** (i - j) for j in range(i + 1)])
            slot = int(rng.choice(i + 1, p=weights / weights.sum()))
            order.insert(slot, item)
        return tuple(order)
