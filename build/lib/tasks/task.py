"""The symbolic tea-making task: six state bits, seven actions, and what they mean.

This is the contract of ``docs/task.md`` in code. Nothing here knows
about MuJoCo: the simulator reads the same bits off the physics, and the learners see
only integer states and action indices.
"""

from __future__ import annotations

from typing import Iterable, Sequence

BITS: tuple[str, ...] = (
    "water_hot",
    "cup_water",
    "cup_milk",
    "cup_sugar",
    "cup_teabag",
    "stirred",
)
ACTIONS: tuple[str, ...] = (
    "switch_kettle",
    "add_water",
    "add_milk",
    "add_sugar",
    "add_teabag",
    "stir",
    "do_nothing",
)
INGREDIENT_ACTIONS: tuple[str, ...] = ("add_water", "add_milk", "add_sugar", "add_teabag")

BIT_INDEX: dict[str, int] = {name: i for i, name in enumerate(BITS)}
ACTION_INDEX: dict[str, int] = {name: i for i, name in enumerate(ACTIONS)}

# The bit each action sets when it succeeds.
ACTION_BIT: dict[str, int] = {
    "switch_kettle": BIT_INDEX["water_hot"],
    "add_water": BIT_INDEX["cup_water"],
    "add_milk": BIT_INDEX["cup_milk"],
    "add_sugar": BIT_INDEX["cup_sugar"],
    "add_teabag": BIT_INDEX["cup_teabag"],
    "stir": BIT_INDEX["stirred"],
}

State = tuple[int, int, int, int, int, int]
EMPTY_CUP: State = (0, 0, 0, 0, 0, 0)
TEA_MADE: State = (1, 1, 1, 1, 1, 1)


def validate_state(state: Iterable[int]) -> State:
    """Return ``state`` as a 6-tuple of 0/1 ints, or raise ``ValueError`` saying why not."""
    values = tuple(state)
    if len(values) != len(BITS):
        raise ValueError(f"a state has {len(BITS)} bits, got {len(values)}: {list(values)}")
    for v in values:
        if isinstance(v, bool) or v not in (0, 1):
            raise ValueError(f"state bits must be 0 or 1, got {list(values)}")
    return tuple(int(v) for v in values)  # type: ignore[return-value]


def validate_action(action: str) -> str:
    """Return ``action`` if it is one of :data:`ACTIONS`, else raise ``ValueError``."""
    if not isinstance(action, str) or action not in ACTION_INDEX:
        raise ValueError(f"unknown action {action!r}; known: {', '.join(ACTIONS)}")
    return action


def transition(state: Sequence[int], action: str) -> State:
    """The state after ``action`` succeeds in ``state`` (the symbolic model).

    An action sets its own bit; anything that goes into the cup clears ``stirred``.
    ``do_nothing`` changes nothing. No rule of the task is checked: adding water
    before the kettle boiled still adds (cold) water.
    """
    bits = list(validate_state(state))
    validate_action(action)
    if action == "do_nothing":
        return tuple(bits)  # type: ignore[return-value]
    bits[ACTION_BIT[action]] = 1
    if action in INGREDIENT_ACTIONS:
        bits[BIT_INDEX["stirred"]] = 0
    return tuple(bits)  # type: ignore[return-value]


def is_terminal(state: Sequence[int]) -> bool:
    """True when the tea is made: every bit set."""
    return tuple(state) == TEA_MADE


def water_was_hot(states: Sequence[Sequence[int]], actions: Sequence[str]) -> bool:
    """True when every ``add_water`` in the sequence happened with the kettle boiled."""
    return all(
        s[BIT_INDEX["water_hot"]] == 1
        for s, a in zip(states, actions)
        if a == "add_water"
    )


def is_correct(states: Sequence[Sequence[int]], actions: Sequence[str], final_state: Sequence[int]) -> bool:
    """The correctness predicate of the task (paper, section VI).

    ``states[i]`` is observed before ``actions[i]``. Correct means: the final state is
    ``[1,1,1,1,1,1]`` (all four ingredients in, stirring last, since an ingredient
    clears ``stirred``) and the water was hot whenever it was poured.
    """
    return tuple(final_state) == TEA_MADE and water_was_hot(states, actions)


def rollout(actions: Iterable[str], start: Sequence[int] = EMPTY_CUP) -> list[State]:
    """The states the symbolic model visits: ``[s_0, s_1, ..., s_T]`` with ``s_{i+1} = transition(s_i, a_i)``.

    ``s_i`` is the state before ``actions[i]`` and ``s_T`` the state after the last one,
    so a sequence of ``T`` actions gives ``T + 1`` states.
    """
    states = [validate_state(start)]
    for action in actions:
        states.append(transition(states[-1], action))
    return states
