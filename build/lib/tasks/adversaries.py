"""Which demonstrations of a study go wrong, and how.

Two kinds of mistake (``docs/task.md``):

* ``missing`` — the paper's adversary: one or more ingredients left out, every other
  habit of the participant unchanged;
* ``cold`` — the water poured before the kettle boiled (the kettle switched on just
  after pouring instead of before).

Two ways to spread ``K`` of them over a study of ``P`` participants × ``T`` trials:

* ``random`` — ``K`` demonstrations drawn uniformly without replacement, each
  forgetting its own randomly drawn ingredients: the wrong ones rarely agree;
* ``systematic`` — whole participants go wrong, in a seeded order of participants, each
  always making the *same* mistake (forgetting the same ingredients), so the wrong
  demonstrations agree with each other. When ``K`` exceeds one participant's trials the
  next participant follows; the last one gets a random subset of its trials.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from tasks.task import INGREDIENT_ACTIONS

KINDS: tuple[str, ...] = ("missing", "cold")
SPREADS: tuple[str, ...] = ("random", "systematic")


@dataclass(frozen=True)
class Adversary:
    """The mistake one trial makes: ``kind`` and, for ``missing``, the ingredients ``left_out``."""

    kind: str
    left_out: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"adversarial kind must be one of {', '.join(KINDS)}, got {self.kind!r}")
        if (self.kind == "missing") != bool(self.left_out):
            raise ValueError("a 'missing' adversary leaves out at least one ingredient, a 'cold' one none")
        if not set(self.left_out) <= set(INGREDIENT_ACTIONS):
            raise ValueError(f"only ingredients can be left out, got {list(self.left_out)}")

    def to_meta(self) -> dict[str, object]:
        """The plain-JSON record of this mistake for a demonstration's ``meta``."""
        return {"kind": self.kind, "left_out": list(self.left_out)}


def adversary_count(adversarial: int | float, total: int) -> int:
    """``K`` as a count of ``total`` demonstrations: an int is a count ``0..total``, a float a fraction in [0, 1].

    A fraction rounds half up (``0.5`` of 3 is 2). Anything else is a ``ValueError``.
    """
    if isinstance(adversarial, bool) or not isinstance(adversarial, numbers.Real):
        raise ValueError(f"the adversarial count must be a number, got {adversarial!r}")
    if isinstance(adversarial, numbers.Integral):
        count = int(adversarial)
    else:
        if not 0.0 <= adversarial <= 1.0:
            raise ValueError(f"an adversarial fraction must lie in [0, 1], got {adversarial}")
        count = math.floor(adversarial * total + 0.5)
    if count < 0:
        raise ValueError(f"the adversarial count must be >= 0, got {count}")
    if count > total:
        raise ValueError(f"{count} adversarial demonstrations asked for, but the study has only {total}")
    return count


def assign_adversaries(
    participants: int,
    trials: int,
    count: int,
    *,
    rng: np.random.Generator,
    kind: str = "missing",
    spread: str = "random",
    missing: int = 1,
) -> dict[tuple[int, int], Adversary]:
    """Map ``(participant index, trial index)`` to its mistake for ``count`` of ``participants × trials``.

    ``missing`` is how many ingredients a ``missing`` adversary leaves out (1..4); every
    draw comes from ``rng``, so a seeded generator gives a reproducible assignment.
    """
    if kind not in KINDS:
        raise ValueError(f"adversarial kind must be one of {', '.join(KINDS)}, got {kind!r}")
    if spread not in SPREADS:
        raise ValueError(f"adversarial spread must be one of {', '.join(SPREADS)}, got {spread!r}")
    if not 1 <= missing <= len(INGREDIENT_ACTIONS):
        raise ValueError(f"a 'missing' adversary leaves out 1 to {len(INGREDIENT_ACTIONS)} ingredients, got {missing}")
    if not 0 <= count <= participants * trials:
        raise ValueError(f"{count} adversarial demonstrations asked for, but the study has only {participants * trials}")

    def mistake() -> Adversary:
        if kind == "cold":
            return Adversary("cold")
        picked = set(rng.choice(INGREDIENT_ACTIONS, size=missing, replace=False).tolist())
        return Adversary("missing", tuple(a for a in INGREDIENT_ACTIONS if a in picked))

    if spread == "random":
        picks = np.sort(rng.choice(participants * trials, size=count, replace=False))
        return {divmod(int(i), trials): mistake() for i in picks}

    assigned: dict[tuple[int, int], Adversary] = {}
    remaining = count
    for p in rng.permutation(participants):
        if remaining == 0:
            break
        habit = mistake()  # the same mistake every time: systematic adversaries agree
        n = min(trials, remaining)
        chosen = range(trials) if n == trials else np.sort(rng.choice(trials, size=n, replace=False))
        assigned.update({(int(p), int(t)): habit for t in chosen})
        remaining -= n
    return assigned
