"""What a correct demonstrator may do next: the yardstick of per-step accuracy (paper, VI-4).

The paper counts a learned action as right when it "infers the correct actions, i.e.
adding one of the four ingredients or performing the stir action". In a state, the
actions that move a correct demonstration forward are:

* ``switch_kettle`` while the water is not hot;
* an ingredient that is not in the cup yet — the water only once it is hot (cold water
  makes the demonstration wrong);
* ``stir`` once all four ingredients are in and the cup is not stirred.

A hesitation, an ingredient added twice or an early stir is not wrong in a
demonstration but is no progress either, so it does not count as a correct action. In
the finished state there is nothing left to do (the empty set).
"""

from __future__ import annotations

from typing import Sequence

from tasks.task import ACTION_BIT, BIT_INDEX, INGREDIENT_ACTIONS, validate_state


def correct_actions(state: Sequence[int]) -> frozenset[str]:
    """The actions a correct demonstrator could take in ``state`` (see the module docstring)."""
    bits = validate_state(state)
    hot = bits[BIT_INDEX["water_hot"]] == 1
    allowed = set() if hot else {"switch_kettle"}
    missing = [a for a in INGREDIENT_ACTIONS if bits[ACTION_BIT[a]] == 0]
    allowed.update(a for a in missing if a != "add_water" or hot)
    if not missing and bits[BIT_INDEX["stirred"]] == 0:
        allowed.add("stir")
    return frozenset(allowed)
