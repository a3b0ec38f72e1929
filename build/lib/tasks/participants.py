"""Scripted demonstrators: people with habits, who script one trial at a time.

A :class:`Participant` makes tea its own way:

* **order** — the four ingredients in an order drawn from a Mallows model around its
  favourite order (:class:`tasks.orders.MallowsOrder`);
* **kettle** — when it switches the kettle on: ``"first"``, ``"before_water"`` (just in
  time), or right after a named ingredient (e.g. ``"add_teabag"``); always before the
  water, so when this trial's order puts the water first the kettle goes just before it;
* **extra stirring** — after each ingredient but the last it stirs with probability
  ``extra_stir`` (stirring last is part of the task and always happens);
* **hesitation** — before each action it hesitates (one ``do_nothing``) with
  probability ``hesitation``, independently, so a script of ``n`` actions holds
  ``Binomial(n, hesitation)`` hesitations;
* **motion tidiness** — ``motion_noise``, the scale handed to the simulated primitives
  (:class:`teabot.noise.MotionNoise`: 0 is the clean script, 1 an attentive human).

Each habit draws from its own child generator, so that leaving an ingredient out (an
adversarial trial) changes nothing else about the trial.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from tasks.orders import MallowsOrder
from tasks.task import INGREDIENT_ACTIONS

KETTLE_FIRST = "first"
KETTLE_JUST_IN_TIME = "before_water"
KETTLE_HABITS: tuple[str, ...] = (KETTLE_FIRST, KETTLE_JUST_IN_TIME) + tuple(
    a for a in INGREDIENT_ACTIONS if a != "add_water"
)


@dataclass(frozen=True)
class Script:
    """One trial as a participant means to do it.

    ``order`` is the ingredient order it drew (before anything was left out);
    ``actions`` the full action sequence, hesitations included.
    """

    order: tuple[str, ...]
    actions: tuple[str, ...]

    @property
    def hesitations(self) -> int:
        """How many ``do_nothing`` steps the script holds."""
        return self.actions.count("do_nothing")


@dataclass(frozen=True)
class Participant:
    """A demonstrator's habits (see the module docstring for what each one means)."""

    name: str
    favourite: tuple[str, ...]
    dispersion: float = 0.3
    kettle: str = KETTLE_FIRST
    hesitation: float = 0.05
    extra_stir: float = 0.0
    motion_noise: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "favourite", tuple(self.favourite))
        if not self.name:
            raise ValueError("a participant needs a name")
        if sorted(self.favourite) != sorted(INGREDIENT_ACTIONS):
            raise ValueError(
                f"favourite must order the four ingredients {', '.join(INGREDIENT_ACTIONS)}, got {list(self.favourite)}"
            )
        if self.kettle not in KETTLE_HABITS:
            raise ValueError(f"kettle habit must be one of {', '.join(KETTLE_HABITS)}, got {self.kettle!r}")
        for name in ("dispersion", "hesitation", "extra_stir"):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"{name} is a probability-like number in [0, 1], got {value}")
        if not (math.isfinite(self.motion_noise) and self.motion_noise >= 0.0):
            raise ValueError(f"motion_noise must be a finite number >= 0, got {self.motion_noise}")

    @property
    def order_model(self) -> MallowsOrder:
        """The distribution this participant's ingredient orders are drawn from."""
        return MallowsOrder(self.favourite, self.dispersion)

    def kettle_slot(self, order: tuple[str, ...]) -> int:
        """The index in ``order`` of the ingredient before which the kettle is switched on."""
        water = order.index("add_water")
        if self.kettle == KETTLE_FIRST:
            return 0
        if self.kettle == KETTLE_JUST_IN_TIME:
            return water
        return min(order.index(self.kettle) + 1, water)

    def script(
        self,
        rng: np.random.Generator,
        left_out: tuple[str, ...] = (),
        kettle_after_water: bool = False,
    ) -> Script:
        """Script one trial.

        ``left_out`` ingredients are forgotten and ``kettle_after_water`` switches the
        kettle on just after pouring (cold water): the two adversarial mistakes. Every
        other habit is the same as in a correct trial drawn from the same ``rng``.
        """
        order_rng, stir_rng, pause_rng = rng.spawn(3)
        order = tuple(self.order_model.sample(order_rng))
        kettle_at = order.index("add_water") + 1 if kettle_after_water else self.kettle_slot(order)
        # One draw per ingredient whether or not it is left out, so nothing else shifts.
        stirs_after = stir_rng.random(len(order)) < self.extra_stir
        plan: list[str] = []
        for k, ingredient in enumerate(order):
            if k == kettle_at:
                plan.append("switch_kettle")
            if ingredient in left_out:
                continue
            plan.append(ingredient)
            if k < len(order) - 1 and stirs_after[k]:
                plan.append("stir")
        if kettle_at == len(order):
            plan.append("switch_kettle")
        plan.append("stir")
        pauses = pause_rng.random(len(plan)) < self.hesitation
        actions = itertools.chain.from_iterable(
            ("do_nothing", a) if pause else (a,) for a, pause in zip(plan, pauses)
        )
        return Script(order=order, actions=tuple(actions))


# The paper's study had three people whose orders differed; these three disagree on
# four of the six ingredient pairs with each other.
PAPER_PARTICIPANTS: tuple[Participant, ...] = (
    Participant(  # teabag first, kettle on before anything else, tidy
        "p1", ("add_teabag", "add_water", "add_milk", "add_sugar"),
        dispersion=0.25, kettle=KETTLE_FIRST, hesitation=0.05, extra_stir=0.0, motion_noise=0.6,
    ),
    Participant(  # water first, stirs in between now and then, hesitant
        "p2", ("add_water", "add_sugar", "add_milk", "add_teabag"),
        dispersion=0.2, kettle=KETTLE_JUST_IN_TIME, hesitation=0.12, extra_stir=0.15, motion_noise=1.0,
    ),
    Participant(  # milk first, water last, the kettle once the sugar is in, less tidy
        "p3", ("add_milk", "add_sugar", "add_teabag", "add_water"),
        dispersion=0.4, kettle="add_sugar", hesitation=0.08, extra_stir=0.0, motion_noise=1.3,
    ),
)

# Extra participants are fixed people too (independent of a study's seed).
_POPULATION_SEED = 20_240_601


def make_participants(count: int) -> tuple[Participant, ...]:
    """``count`` participants: the paper's three, then people drawn from a fixed population.

    Extra participants take favourite orders that no earlier one has (while any are
    left of the 24), with habits drawn uniformly from plausible ranges.
    """
    if count < 1:
        raise ValueError(f"a study needs at least one participant, got {count}")
    chosen = list(PAPER_PARTICIPANTS[:count])
    taken = {p.favourite for p in chosen}
    fresh = [o for o in itertools.permutations(INGREDIENT_ACTIONS) if o not in taken]
    np.random.default_rng(_POPULATION_SEED).shuffle(fresh)
    for index in range(len(chosen), count):
        rng = np.random.default_rng((_POPULATION_SEED, index))
        chosen.append(
            Participant(
                f"p{index + 1}",
                fresh[(index - len(PAPER_PARTICIPANTS)) % len(fresh)],
                dispersion=float(rng.uniform(0.1, 0.5)),
                kettle=str(rng.choice(KETTLE_HABITS)),
                hesitation=float(rng.uniform(0.02, 0.15)),
                extra_stir=float(rng.uniform(0.0, 0.2)),
                motion_noise=float(rng.uniform(0.5, 1.3)),
            )
        )
    return tuple(chosen)
