"""Where a demonstration's mistake happened: the labels that curation research scores against.

A study's adversarial trial records *what* went wrong (``meta["adversary"]``: the kind and,
for ``missing``, the ingredients left out; :mod:`tasks.adversaries`) and where its actions
depart from its correct twin, the same trial scripted without the mistake
(``meta["adversary"]["departs_at"]``, :mod:`tasks.study`). This module says *at which step*
the mistake happened:

* ``missing`` — the step a correct trial of the same participant would have spent adding the
  first forgotten ingredient: where the demonstration departs from its twin (the twin adds
  the ingredient there, after a hesitation perhaps; whatever the demonstration does there
  instead, the next ingredient, switching the kettle on or the closing stir, takes its place).
  The actions alone cannot tell it: "ingredient, kettle, ingredient" reads the same whether the
  forgotten one was due before or after the kettle.
* ``cold`` — the step that pours the water while the kettle is still off (the first
  ``add_water`` whose state before it has ``water_hot`` 0): from there on the tea is spoiled.

A correct trial has no mistake (``None``). For robot-performed demonstrations the step is
the planned mistake's; a primitive that failed is a different thing, told by the outcomes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

from tasks.demonstration import Demonstration
from tasks.task import BIT_INDEX, INGREDIENT_ACTIONS


@dataclass(frozen=True)
class Mistake:
    """A demonstration's planned mistake: ``kind`` (``"missing"``, ``"cold"`` or ``None`` for
    none), the ingredients ``left_out`` and ``step``, the index into ``demo.actions`` (``None``
    when there is no mistake)."""

    kind: str | None
    left_out: tuple[str, ...]
    step: int | None


NO_MISTAKE = Mistake(None, (), None)


def mistake_of(demo: Demonstration) -> Mistake:
    """The mistake ``demo`` was scripted to make, and the step at which it made it.

    Raises ``ValueError`` when the demonstration's meta names a mistake that its actions do
    not show (a left-out ingredient that was added, a cold kind whose water was hot)."""
    adversary = demo.meta.get("adversary")
    if not adversary:
        return NO_MISTAKE
    kind = adversary.get("kind")
    left_out = tuple(adversary.get("left_out", ()))
    if kind == "cold":
        return Mistake(kind, left_out, cold_pour_step(demo.actions, demo.states))
    if kind == "missing":
        return Mistake(kind, left_out, missing_step(demo.actions, adversary.get("departs_at"), left_out))
    raise ValueError(f"{demo.id}: unknown mistake kind {kind!r}")


def missing_step(actions: Sequence[str], departs_at: Any, left_out: Sequence[str]) -> int | None:
    """The step that took the place of the first forgotten ingredient: where the trial departs
    from its correct twin (``meta["adversary"]["departs_at"]``, recorded by the study's plan);
    ``None`` for a demonstration written before the plan recorded it."""
    if set(left_out) & set(actions):
        raise ValueError(f"left out {sorted(set(left_out) & set(actions))} but added")
    if departs_at is None:
        return None
    if isinstance(departs_at, bool) or not isinstance(departs_at, int) or not 0 <= departs_at < len(actions):
        raise ValueError(f"departs_at must be a step index 0..{len(actions) - 1}, got {departs_at!r}")
    return departs_at


def cold_pour_step(actions: Sequence[str], states: Sequence[Sequence[int]]) -> int:
    """The first ``add_water`` taken with the kettle off."""
    hot = BIT_INDEX["water_hot"]
    for i, (action, state) in enumerate(zip(actions, states)):
        if action == "add_water":
            if state[hot] == 0:
                return i
            break
    raise ValueError("a 'cold' mistake whose water was poured hot (or never)")


def episode_labels(demo: Demonstration, step_start_frames: Sequence[int] | None = None) -> dict[str, Any]:
    """The per-episode labels of a dataset: ``participant``, ``trial``, ``adversarial`` (the
    label: what the demonstration did), ``planned_adversarial`` (what its script meant; they differ
    where a robot's failed primitive spoiled a correct plan), ``mistake_kind``, ``left_out``, ``mistake_step`` and, given the frame at which each
    step began, ``mistake_frame``; ``None`` where there is no mistake."""
    mistake = mistake_of(demo)
    labels: dict[str, Any] = {
        "participant": demo.participant,
        "trial": demo.meta.get("trial"),
        "adversarial": demo.label == "adversarial",
        "planned_adversarial": demo.meta.get("planned_label", demo.label) == "adversarial",
        "mistake_kind": mistake.kind,
        "left_out": list(mistake.left_out),
        "mistake_step": mistake.step,
    }
    if step_start_frames is not None:
        labels["mistake_frame"] = None if mistake.step is None else int(step_start_frames[mistake.step])
    return labels
